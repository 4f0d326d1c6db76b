#pragma once
/// \file report.h
/// What pcl_spinrec_recognize reports of one scene: the table on stdout, the comparison with
/// the ground truth, and result.json (docs/result_schema.json).

#include <nlohmann/json.hpp>
#include <vector>

#include "evaluation/ground_truth.h"
#include "model_cache.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "scene_run.h"

namespace pcl_spinrec::app {

/// A 4x4 matrix as four rows.
nlohmann::json matrixJson(const Eigen::Matrix4f& T);

/// A pose of the shifted frame (SurfaceInput::shift) as four rows in the file's frame: the
/// translation plus `shift`, in double precision.
nlohmann::json matrixJson(const Eigen::Matrix4f& T, const Eigen::Vector3d& shift);

/// One instance as result.json lists it: pose (4x4 and axis-angle) in the scene file's frame
/// (the scene's `shift` added back), score, inliers, ...
nlohmann::json instanceJson(const RefinedInstance& inst,
                            const Eigen::Vector3d& shift = Eigen::Vector3d::Zero());

/// [x, y, z] of a shift, for result.json's scene_shift.
nlohmann::json shiftJson(const Eigen::Vector3d& shift);

/// The instances found, their poses and the stage times (`total` seconds), on stdout.
void printTable(const RecognizerResult& r, double total,
                const Eigen::Vector3d& shift = Eigen::Vector3d::Zero());

/// instances.txt: a `# N instance(s) ...` line, then each instance's 4x4 pose (model -> scene)
/// in the scene file's frame (`shift` added back), four lines of four numbers after a
/// `# instance K score S` line, the matrix form CloudCompare's and PCL's transform tools take.
std::string instancesText(const RecognizerResult& r, const Eigen::Vector3d& shift);

/// Found / missed / false against the ground truth (printed), for result.json.
nlohmann::json evaluateTruth(const RecognizerResult& r,
                             const std::vector<evaluation::TruthPose>& truth,
                             const Poses& symmetries);

/// result.json of scene `si`; `evaluation` is evaluateTruth()'s object, or null.
nlohmann::json resultJson(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                          const RecognizerParams& params_used, const ModelCache& cache,
                          double total, const nlohmann::json& evaluation);

}  // namespace pcl_spinrec::app
