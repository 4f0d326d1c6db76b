#pragma once
/// \file ycb_frame.h
/// The YCB-Video frame 000002 of ../shared/data as the tests read it: its points on their
/// 640 x 480 pixel grid (the reader is the evaluation library's; tests that include this link
/// it: pcl_spinrec_add_test(... EVALUATION)).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstdio>
#include <string>
#include <vector>

#include "evaluation/datasets.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/recognition.h"
#include "support/test_data.h"

namespace pcl_spinrec::test {

/// The frame's folder under the data folder.
inline const char* ycbFrameDir() { return "ycb_video_rgbd_frame000002/"; }

/// scene_000002_cloud.ply on its pixel grid, NaN where the frame has no depth. False (with the
/// reason in `why` when given) when the file is missing or damaged.
inline bool loadYcbFrameGrid(pcl::PointCloud<pcl::PointNormal>& grid, std::string* why = nullptr) {
  return evaluation::loadYcbFrameGrid(
      dataPath(std::string(ycbFrameDir()) + "scene_000002_cloud.ply"), grid, why);
}

/// How the instances found for one object compare with its true pose: found by ADD within
/// 1 cm (YCB-Video's measure: the mean distance of the model's points between the found and
/// the true pose; ADD-S, the distance of each found model point to the nearest truly posed one,
/// for the chef can, symmetric about its axis, which leaves its turn free); placed with the model
/// centroid within 1 cm of the true one, whatever the orientation; at_truth: instances found or
/// placed (more than one is the object found twice); the others are false.
struct YcbTally {
  bool found = false, placed = false;
  int at_truth = 0, false_instances = 0;
};

/// YcbTally of the instances at `poses` (with their `scores`) of object `name`; prints one line
/// per instance.
inline YcbTally tallyYcbInstances(const std::string& name,
                                  const std::vector<Eigen::Matrix4f>& poses,
                                  const std::vector<float>& scores,
                                  const evaluation::PoseDistance& distance,
                                  const Eigen::Matrix4f& truth, const Eigen::Vector3f& centroid) {
  YcbTally t;
  const bool symmetric = name == "002_master_chef_can";
  const Eigen::Vector3f at = (truth * centroid.homogeneous()).head<3>();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Matrix4f& T = poses[k];
    const float e = ((T * centroid.homogeneous()).head<3>() - at).norm();
    const double add = distance.add(T), adds = distance.adds(T);
    const bool right = (symmetric ? adds : add) <= 0.01;
    if (right || e <= 0.01f)
      ++t.at_truth;
    else
      ++t.false_instances;
    t.found = t.found || right;
    t.placed = t.placed || right || e <= 0.01f;
    std::printf(
        "%s: instance %.1f mm from the truth (centroid), turned %.1f deg, ADD %.1f mm, "
        "ADD-S %.1f mm, score %.3f\n",
        name.c_str(), 1000.f * e, rotationDifferenceDeg(T, truth), 1000.0 * add, 1000.0 * adds,
        k < scores.size() ? scores[k] : -1.f);
  }
  return t;
}

}  // namespace pcl_spinrec::test
