#pragma once
/// \file parts_run.h
/// pcl_spinrec_recognize with several models (--model repeated, --models LIST): every model in
/// one run per scene (pcl_spinrec::PartsList), each model's result files in DIR/<model name>/
/// (as a one-model run writes them), DIR/result.json listing every model's instances and the scene
/// preparations (docs/app.md).

#include <string>
#include <vector>

#include "command_line.h"
#include "progress.h"
#include "scene_run.h"

namespace pcl_spinrec::app {

/// One model of a parts list.
struct PartsModel {
  std::string path;   ///< the file
  std::string name;   ///< the list's name, or the file's stem (made unique with _2, _3, ...)
  std::string where;  ///< "--model" or "LIST line N": where it was given, for messages
  double scale = 1.0;
  SurfaceInput surface;
  /// Its sampling interval d (0 = the parameters'): a campaign's tile gets the d the model
  /// resolved to on the whole scan.
  float interval = 0.f;
};

/// `s` with every coordinate multiplied by `scale` (> 0; a uniform scale keeps the normals).
void scaleSurface(SurfaceInput& s, double scale);

/// Models of a --models file: 'PATH [NAME [SCALE]]' per line, paths relative to the file, blank
/// lines and # comments skipped. False with *why naming the file and line of the first bad one.
/// A folder instead: every model file in it (by extension, in name order), named by its stem.
bool readPartsList(const std::string& list, std::vector<PartsModel>& out, std::string* why);

/// Every --model, then the --models list, read (and scaled) before any work: kContinue, or the
/// exit code of the first missing, unreadable or empty model (named with its file and line).
int loadPartsModels(const CommandLine& cl, const RecognizerParams& params,
                    std::vector<PartsModel>& out);

/// How recognizePartsScenes() uses its model cache folder.
enum class ModelCacheUse {
  /// --model-cache: a file is read before the model's first scene (one that does not fit these
  /// parameters stops the run) and written when the model was built or gained levels.
  kReadWrite,
  /// A campaign's tasks (pcl_spinrec_campaign): a file that fits the d the model resolves to is
  /// read; one that does not (a coarser scan gave another d) is left alone and the model
  /// prepared anew; nothing is written (the campaign's first rank prepared the files).
  kReadIfFits,
};

/// Every scene in turn (read when its turn comes) with all models: the table per model on
/// stdout, the files with --out. The exit code of the run: found (any instance), none, usage,
/// interrupted.
/// With `cache_dir` (--model-cache), each model's prepared model is read from (and, with
/// kReadWrite, written to) `cache_dir/<model name>.spinrec-model`.
int recognizePartsScenes(std::vector<PartsModel>& models, std::vector<SceneInput>& scenes,
                         const SceneRun& run, Progress& progress, const std::string& cache_dir,
                         ModelCacheUse cache_use = ModelCacheUse::kReadWrite);

}  // namespace pcl_spinrec::app
