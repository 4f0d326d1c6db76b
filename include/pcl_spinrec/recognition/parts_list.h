#pragma once
/// \file parts_list.h
/// Several models against one scan in one run (paper §1's parts list of an environment): each
/// model is recognized with the Recognizer's chain, the scene is resampled and its spin images
/// built once per distinct sampling interval d, and the instances of all models then compete
/// for the scan's surface, so that two models fitted to the same scan points are not both
/// reported.
///
/// \code
///   pcl_spinrec::PartsList parts;                  // PartsListParams{}: the Recognizer's defaults
///   parts.addModel("bracket", bracket_surface);    // SurfaceInput: mesh or cloud with normals
///   parts.addModel("flange", flange_surface);
///   parts.setScene(scan_surface);
///   pcl_spinrec::PartsListResult r = parts.recognize();
///   for (const auto& m : r.models)
///     for (const auto& instance : m.result.instances) use(m.name, instance.T_scene_model);
/// \endcode

#include <memory>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec {

struct PartsListParams {
  /// Every model's parameters. With pipeline.sampling_interval 0 each model resolves its own d
  /// (Recognizer::resolve(): the scan's point spacing or the model's size, whichever is larger).
  RecognizerParams recognizer;
  /// Models whose own d lies within this factor (a ratio >= 1) of the smallest d of a group use
  /// that smallest d and share one scene preparation: a finer d only adds samples to a model, and
  /// each spin image bin (one d wide) then differs from the model's own by at most this factor.
  /// 1 (the default) = only models of the same d share, and each model keeps its own d: its
  /// result is then the one it gets alone, before the competition. Where the scan's point
  /// spacing sets d (a TLS scan of parts much smaller than the scan), all models share it.
  /// Chosen on the generalization benchmark's tuning split (docs/results.md): 1.25 shares more
  /// (55 scene preparations for 30 scenes instead of 70) at the same recall with more false
  /// instances.
  float share_d_factor = 1.f;
  /// Instances compete for the scan's surface, best score first over all models: an instance
  /// is re-scored on the scene inliers that no better instance (of any model) holds, its score
  /// times the fraction of its inliers still free, and dropped when that falls below the
  /// verification's acceptance (recognizer.pipeline.recognition.verification
  /// .min_valid_fraction). False: every model's instances are reported as found alone. On the
  /// generalization benchmark's scenes run as parts lists it drops no instance (tuning and
  /// evaluation split alike: their false instances lie on clutter, docs/results.md), so the
  /// split neither argues for nor against it; on by default because two models' instances on
  /// the same scan points cannot both be there.
  bool compete = true;

  bool validate(std::string* why = nullptr) const;
};

/// One model's outcome in a parts list.
struct PartsListModelResult {
  std::string name;
  /// The model's recognition (instances best first, after the competition). Its
  /// pipeline.scene_samples is empty: scene_samples[scene] of the PartsListResult holds them.
  RecognizerResult result;
  int scene = -1;  ///< index of the scene preparation used (PartsListResult::scene_d)
  /// Per instance of result.instances: the fraction of its scene inliers held by a better
  /// instance of any model when it was kept (0 for the best).
  std::vector<float> shared_fraction;
  /// Instances dropped by the competition (their re-scored score below the acceptance).
  int dropped_by_competition = 0;
};

struct PartsListResult {
  bool ok = false;     ///< false: bad parameters or input, or cancelled (see reason)
  std::string reason;  ///< why not ok
  std::vector<PartsListModelResult> models;  ///< in the order they were added
  /// One entry per scene preparation (resampling and spin images): its d, its samples and its
  /// time (seconds).
  std::vector<float> scene_d;
  std::vector<SurfaceSamples> scene_samples;
  std::vector<double> scene_seconds;
  bool cancelled = false;
};

/// Recognizes a list of models in one scan. Not thread-safe; recognize() runs the models one
/// after another, each on params.recognizer.execution.num_threads threads. Each model keeps its
/// prepared model across recognize() calls (see Recognizer).
class PartsList {
 public:
  PartsList() = default;
  explicit PartsList(const PartsListParams& params) : params_(params) {}

  void setParams(const PartsListParams& params) { params_ = params; }
  const PartsListParams& params() const { return params_; }
  /// Adds a model; `name` is how results and messages refer to it.
  void addModel(const std::string& name, SurfaceInput model);
  std::size_t size() const { return models_.size(); }
  void setScene(SurfaceInput scene) {
    scene_ = std::make_shared<const SurfaceInput>(std::move(scene));
  }
  /// Progress reports of every model's run (see Recognizer::setProgressCallback()).
  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }

  /// Runs every model. Never throws: bad parameters, no model or no scene give ok = false and a
  /// reason. A model whose d does not resolve (e.g. over the memory budget) has a result with
  /// ok = false and the reason naming it; a model that finds nothing, or whose samples fail, an
  /// ok result with a reason; neither stops the others.
  PartsListResult recognize() const;

 private:
  PartsListParams params_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<Recognizer>> models_;
  std::shared_ptr<const SurfaceInput> scene_;
  ProgressCallback progress_;
};

/// The competition of PartsListParams::compete over finished results: `models[m].result`'s
/// instances of all models, best score first, each re-scored on the scene inliers no kept
/// instance holds and dropped below `min_score`. `scene_samples[models[m].scene]` are the
/// samples an instance's scene_inliers index. Instances of one preparation share a sample when
/// they hold the same index; of two preparations (d1, d2) when the samples lie within
/// max(d1, d2) / sqrt(2). Sets shared_fraction and dropped_by_competition.
void competeForScanPoints(std::vector<PartsListModelResult>& models,
                          const std::vector<SurfaceSamples>& scene_samples,
                          const std::vector<float>& scene_d, float min_score);

}  // namespace pcl_spinrec
