#pragma once
/// \file ground_truth.h
/// Ground truth as the data sets and the simulator give it, and the one-to-one matching of
/// found instances to it: one copy for the tests, the benchmark harness and the app's --gt.

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pcl_spinrec::evaluation {

/// One true instance: its name, the model it is an instance of (empty when the source does not
/// say), and the pose that moves the model into the scene.
struct TruthPose {
  std::string name;
  std::string model;
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();
};

/// ground_truth.json as pcl_spinrec_simulate_scan writes it: "instances" with "T_scene_model"
/// (4 rows of 4, or 16 numbers row by row). Keeps those with role "target" (or without a role)
/// and, when `model_name` is not empty, whose "model" is `model_name` (or that name no model).
/// False with `why` naming the file (and the instance) when the file cannot be read, is not
/// JSON, has no "instances" array or an instance has no 4x4 pose.
bool loadGroundTruthJson(const std::string& path, const std::string& model_name,
                         std::vector<TruthPose>& out, std::string* why);

/// A pose table: per line a name and the 16 entries of a 4x4 matrix row by row (the Stanford
/// bunny scans' gt_model_T_scan.txt). Lines that are not a name and 16 numbers are skipped.
/// False with `why` when the file cannot be read or holds no pose.
bool readPoseTable(const std::string& path, std::map<std::string, Eigen::Matrix4f>& out,
                   std::string* why);

/// YCB-Video's pose list (gt_poses_NNNNNN.txt): per line the class id, the object name and the
/// 12 entries of the 3x4 pose [R | t] row by row; '#' starts a comment line. `model` is the
/// object name. False with `why` when the file cannot be read or holds no pose.
bool readYcbPoses(const std::string& path, std::vector<TruthPose>& out, std::string* why);

/// `within(k, g, &error)`: true when found instance k lies within the tolerance of true
/// instance g, with a non-negative error (smaller is closer) in `error`.
using WithinTolerance = std::function<bool(std::size_t k, std::size_t g, double* error)>;

/// One-to-one matching of `instances` found instances (in their order, best first) to `truths`
/// true ones: each instance takes the closest true instance within tolerance that no earlier
/// instance took. Returns, per found instance, the index of its true instance or -1 (false).
std::vector<int> matchInstances(std::size_t instances, std::size_t truths,
                                const WithinTolerance& within);

/// Counts of a matching: true instances found, missed, and found instances that match none.
struct MatchCounts {
  int found = 0;
  int missed = 0;
  int false_instances = 0;
};

/// The counts of `truth_of_instance` (matchInstances()) against `truths` true instances.
MatchCounts countMatches(const std::vector<int>& truth_of_instance, std::size_t truths);

}  // namespace pcl_spinrec::evaluation
