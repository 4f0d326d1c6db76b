#pragma once
/// \file cases.h
/// The inputs of one measurement: one or more cases (model, scene, ground truth), built from a
/// task's "dataset": a simulated preset ("sim"), a scene of the generalization benchmark
/// ("generalization"), or real data ("milk", "chef", "bunny", "ycb").
#include <Eigen/Core>
#include <string>
#include <vector>

#include "evaluation/ground_truth.h"
#include "harness/common.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::bench {

using evaluation::TruthPose;

struct Case {
  std::string name;
  SurfaceInput model, scene;
  std::vector<TruthPose> truth;
  Poses symmetries;  ///< of the model (identity alone when empty)
  /// "pose": translation and rotation within tolerance; "centroid": the model centroid within
  /// max_t (symmetric objects, YCB); "none": no ground truth (chef), reports the model fraction
  /// within 3 mm of the scene.
  std::string metric = "pose";
  double max_t = 0.005, max_r = 2.0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  /// "adds" (generalization suite): found when ADD-S <= adds_fraction x diameter. `ignored`
  /// instances (too little of them seen to count) neither count as missed nor make a matching
  /// instance false (BOP's rule). `adds_points`: the model surface sampled for ADD-S.
  std::vector<TruthPose> ignored;
  std::vector<Eigen::Vector3f> adds_points;
  double diameter = 0.0, adds_fraction = 0.1;
  std::string object;          ///< pool name of the model (generalization suite)
  json info = json::object();  ///< per-case facts for the report
};

/// The cases of `task` appended to `cases`; false with `why` when an input cannot be built or
/// read, or the data set is unknown.
bool loadCases(const json& task, std::vector<Case>& cases, std::string* why);

}  // namespace pcl_spinrec::bench
