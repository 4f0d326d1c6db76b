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

/// The instances found, their poses and the stage times (`total` seconds), on stdout.
void printTable(const RecognizerResult& r, double total);

/// Found / missed / false against the ground truth (printed), for result.json.
nlohmann::json evaluateTruth(const RecognizerResult& r,
                             const std::vector<evaluation::TruthPose>& truth,
                             const Poses& symmetries);

/// result.json of scene `si`; `evaluation` is evaluateTruth()'s object, or null.
nlohmann::json resultJson(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                          const RecognizerParams& params_used, const ModelCache& cache,
                          double total, const nlohmann::json& evaluation);

}  // namespace pcl_spinrec::app
