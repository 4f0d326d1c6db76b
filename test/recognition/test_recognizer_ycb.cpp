// The YCB-Video frame 000002 (issue 6 quality target: >= 3 of the 4 objects within 1 cm,
// symmetry-aware for the can). The
// models are 2621-point clouds sparser than d, so their surfaces are reconstructed
// (RecognizerParams::sparse_model_min_neighbors), and the reconstructions are much smoother
// than the depth frame, so their normals get extra averaging
// (RecognizerParams::max_extra_model_averaging). This test pins the count reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"
#include "support/ycb_frame.h"

namespace pcl_spinrec {
namespace {

const char* const kDir = "ycb_video_rgbd_frame000002/";

/// The frame as a meshed surface and its ground-truth poses; false with `error` otherwise.
bool loadFrame(SurfaceInput& scene, std::vector<evaluation::TruthPose>& poses, std::string* error) {
  pcl::PointCloud<pcl::PointNormal> grid;
  if (!test::loadYcbFrameGrid(grid)) {
    *error = "the YCB frame grid could not be read";
    return false;
  }
  return surfaceFromCloud(grid, false, scene, error) &&
         evaluation::readYcbPoses(test::dataPath(std::string(kDir) + "gt_poses_000002.txt"), poses,
                                  error);
}

TEST(RecognizerYcb, FindsThreeOfTheFourObjectsInTheClutteredFrame) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  SurfaceInput scene;
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(loadFrame(scene, poses, &error)) << error;
  int objects = 0, found = 0, placed = 0, false_instances = 0;
  for (const evaluation::TruthPose& object : poses) {
    const std::string& name = object.name;
    const Eigen::Matrix4f& truth = object.T_scene_model;
    ++objects;
    // The model: surface points, normals by PCA turned outward (away from the centroid).
    SurfaceInput model;
    Eigen::Vector3f centroid;
    ASSERT_TRUE(evaluation::loadYcbModel(
        test::dataPath(std::string(kDir) + "models/" + name + "/points.xyz"), model, centroid,
        &error, 2))
        << error;
    const evaluation::PoseDistance distance(model.positions(), truth);

    RecognizerParams params;
    params.execution.num_threads = 2;
    Recognizer recognizer(params);
    recognizer.setModel(model);
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    ASSERT_TRUE(r.ok) << name << ": " << r.reason;
    EXPECT_TRUE(r.model_reconstructed) << name << ": " << r.model_note;
    // Found: ADD (the YCB-Video measure: mean distance of the model's points between the found
    // and the true pose) within 1 cm; for the can, symmetric about its axis, ADD-S (the distance
    // of each found model point to the nearest truly posed one), which leaves its turn about the
    // axis free.
    // Placed: the model centroid within 1 cm of the true one, whatever the orientation (the
    // measure this test used before it asked for ADD). Other instances are false, and so is
    // every instance within 1 cm of the truth but the first (the object found twice: without
    // RecognizerParams::merge_centroid_factor the sugar box comes out twice, turned by 108
    // degrees and right).
    const bool symmetric = name == "002_master_chef_can";
    const Eigen::Vector3f at = (truth * centroid.homogeneous()).head<3>();
    bool hit = false, near = false;
    int at_truth = 0;  // instances within 1 cm: more than one is the object found twice
    for (const auto& inst : r.instances) {
      const float e = ((inst.T_scene_model * centroid.homogeneous()).head<3>() - at).norm();
      const double add = distance.add(inst.T_scene_model);
      const double adds = distance.adds(inst.T_scene_model);
      const bool right = (symmetric ? adds : add) <= 0.01;
      if (right || e <= 0.01f)
        ++at_truth;
      else
        ++false_instances;
      hit = hit || right;
      near = near || right || e <= 0.01f;
      std::printf(
          "%s: instance %.1f mm from the truth (centroid), turned %.1f deg, ADD %.1f mm, "
          "ADD-S %.1f mm, score %.3f, surface continuation %.4f\n",
          name.c_str(), 1000.f * e, rotationDifferenceDeg(inst.T_scene_model, truth), 1000.0 * add,
          1000.0 * adds, inst.score, inst.surface_continuation);
    }
    found += hit;
    placed += near;
    false_instances += std::max(0, at_truth - 1);
    std::printf("%s: %s (%zu instances) %s\n", name.c_str(),
                hit ? "found" : (near ? "placed, wrong orientation" : "missed"), r.instances.size(),
                r.reason.c_str());
  }
  std::printf(
      "YCB frame 000002: %d of %d found (ADD / ADD-S for the can), %d placed within 1 cm, "
      "%d other instances\n",
      found, objects, placed, false_instances);
  EXPECT_EQ(objects, 4);
  // Reached: 3 of 4 by ADD (the sugar box, the pitcher; the can by ADD-S), all 4 placed (the
  // meat can turned by 179 degrees, ADD-S 2 mm); target 3 of 4.
  EXPECT_GE(found, 3);
  EXPECT_GE(placed, 4);
  // Reached: 1 (an instance 27 cm from the pitcher, score 0.19, its scan surface continuing
  // beyond it at 2.3% of its inliers, under RecognizerParams::max_surface_continuation 0.03);
  // target 0.
  EXPECT_LE(false_instances, 1);
}

// The sugar box is a box to spin images: its half turn about the long axis fits the frame's
// points as well as the right pose, and by the pairs within d / 3 of the scene surface slightly
// better. The scanner tells them apart: the half turn puts model surface where the camera saw
// the table behind it. RecognitionParams::symmetry_see_through_check keeps the turn from
// replacing a pose it sees through more than; without it the box comes out at its half turn.
TEST(RecognizerYcb, TheSugarBoxHalfTurnSeesThroughMoreAndIsNotTaken) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  SurfaceInput scene;
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(loadFrame(scene, poses, &error)) << error;
  const auto box = std::find_if(poses.begin(), poses.end(), [](const evaluation::TruthPose& p) {
    return p.name == "004_sugar_box";
  });
  ASSERT_NE(box, poses.end());
  SurfaceInput model;
  Eigen::Vector3f centroid;
  ASSERT_TRUE(evaluation::loadYcbModel(
      test::dataPath(std::string(kDir) + "models/004_sugar_box/points.xyz"), model, centroid,
      &error, 2))
      << error;
  const evaluation::PoseDistance distance(model.positions(), box->T_scene_model);
  // The smallest ADD and ADD-S (m) over the instances, with the check on or off.
  auto bestErrors = [&](bool check) {
    RecognizerParams params;
    params.execution.num_threads = 2;
    params.pipeline.recognition.symmetry_see_through_check = check;
    Recognizer recognizer(params);
    recognizer.setModel(model);
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    EXPECT_TRUE(r.ok) << r.reason;
    std::pair<double, double> best(1e9, 1e9);
    for (const auto& inst : r.instances) {
      const double add = distance.add(inst.T_scene_model), adds = distance.adds(inst.T_scene_model);
      best = {std::min(best.first, add), std::min(best.second, adds)};
      std::printf(
          "sugar box, check %d: turned %.1f deg from the truth, ADD %.1f mm, ADD-S %.1f mm\n",
          check, rotationDifferenceDeg(inst.T_scene_model, box->T_scene_model), 1000.0 * add,
          1000.0 * adds);
    }
    return best;
  };
  // With the check: the right pose. Without: the box is still placed on its points (ADD-S within
  // 1 cm), but turned (ADD beyond it), so the check is what tells the two apart.
  const auto with = bestErrors(true), without = bestErrors(false);
  EXPECT_LE(with.first, 0.01);
  EXPECT_LE(without.second, 0.01);
  EXPECT_GT(without.first, 0.01);
}

}  // namespace
}  // namespace pcl_spinrec
