#pragma once
/// \file methods.h
/// The methods a task runs on a case: ours (the Recognizer), the core chain from samples
/// (paper Table 2), PCL's pipelines a user would pick instead (peers/pcl_peers.h) and OpenCV's
/// point-pair features (peers/opencv_ppf.h). Each returns what it found and what it took.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "harness/cases.h"
#include "harness/common.h"

namespace pcl_spinrec::bench {

struct Found {
  std::vector<Eigen::Matrix4f> poses;  ///< best first
  std::vector<int> support;
  std::vector<double> scores;  ///< the method's own confidence per pose (ours: Eq. 2 score)
  /// Ours: per pose, what the scan shows along the scanner's lines of sight to the posed model
  /// samples and how much of its scan support better poses already hold (the evidence a
  /// visibility-aware verification and a competition for scan points would use; not timed).
  std::vector<json> features;
  /// Per target of the case (core, and ours on its first run; empty otherwise): correspondences
  /// whose scene sample lies on that target (within 2 d of its model samples posed by the ground
  /// truth), and those of them whose model sample the ground truth maps within 2 d of the scene
  /// sample (up to the model's symmetries): the counts of paper Table 2.
  std::vector<int> on_target, correct;
  /// Ours (first run): per target, what the verification stages make of the true pose itself
  /// (Eq. (2) valid fraction and normal spread, lines of sight, surface continuation): tells a
  /// target that no hypothesis reached from one that the tests would reject.
  std::vector<json> truth_features;
  double seconds = 0.0;
  json stages = json::object(), counts = json::object(), params = json::object();
  std::string reason;
};

struct MethodSpec {
  std::string method;  ///< ours, ours_parts, core, cg_hough, cg_gc, fpfh, ppf, inputs
  json variant = json::object();
  int threads = 0;
  std::uint64_t seed = 1;
};

/// One run of method `m` on case `c`; `with_features`: ours also records Found::features (the
/// first run only: the report keeps that run's instances).
Found runMethod(const MethodSpec& m, const Case& c, bool with_features);

/// Ours: the Recognizer with RecognizerParams{} and `m`'s variant (methods_ours.cpp).
Found runOurs(const MethodSpec& m, const Case& c, bool with_features);
/// Ours as a parts list (ours_parts): one PartsList run with every case's model against their
/// common scene (the cases of one generalization scene or of the YCB frame); one Found per case,
/// its seconds the run's divided by the number of models. False with `why` when the cases do not
/// share one scene (methods_ours.cpp).
bool runOursParts(const MethodSpec& m, const std::vector<Case>& cases, std::vector<Found>& out,
                  std::string* why);
/// The core chain (no ICP) from samples (methods_ours.cpp).
Found runCore(const MethodSpec& m, const Case& c);
/// PCL's correspondence grouping (cg_hough, cg_gc) or FPFH + prerejective RANSAC (fpfh)
/// (methods_pcl.cpp).
Found runPclPeer(const MethodSpec& m, const Case& c);
/// OpenCV's PPF detector, or a "not built" reason without OpenCV (methods_pcl.cpp).
Found runPpf(const MethodSpec& m, const Case& c);

}  // namespace pcl_spinrec::bench
