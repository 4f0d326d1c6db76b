#pragma once
/// \file model_cache.h
/// --model-cache of pcl_spinrec_recognize: the prepared model (samples, spin images) kept in
/// DIR/<model name>.spinrec-model, read before the first scene when it fits, written after the
/// last when it was built.

#include <cstddef>
#include <memory>
#include <string>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::app {

/// --model-cache: the prepared model's file for this model.
struct ModelCache {
  bool enabled = false;
  std::string file, source;
  bool tried = false, loaded = false;
  double load_seconds = 0.0;
  bool saved = false;                  ///< written in this run (a parts list: after a scene)
  std::size_t levels_with_images = 0;  ///< when loaded or saved
};

/// Creates `dir` and names the cache file of `model_path` in it (enables `cache`): `name` (the
/// file's stem when empty) + ".spinrec-model". The cache records the file's path and content
/// hash, and a `scale` other than 1 applied to it.
bool openModelCache(const std::string& dir, const std::string& model_path, ModelCache& cache,
                    std::string* why, const std::string& name = "", double scale = 1.0);

/// Number of the levels of `m` with spin images.
std::size_t levelsWithImages(const PreparedModel& m);

/// Before the first scene: the cached model, when the file exists (refused with the reason when
/// it does not fit: truncated, other version, other model or parameters).
bool loadModelCache(Recognizer& recognizer, ModelCache& cache, std::string* why);

/// Prepares `model` before any scene (Recognizer::prepareModel() at
/// params.pipeline.sampling_interval: 0 = the d it resolves to alone) and writes it to
/// `cache.file` through a staged temporary, so a run that stops leaves no half file. `prepared`
/// gets the model. False with *why.
bool prepareModelFile(const SurfaceInput& model, const RecognizerParams& params,
                      const ModelCache& cache, std::shared_ptr<PreparedModel>& prepared,
                      std::string* why);

/// After the last scene: the prepared model written to the cache unless it came from there
/// unchanged.
bool saveModelCache(const Recognizer& recognizer, const ModelCache& cache, std::string* why);

}  // namespace pcl_spinrec::app
