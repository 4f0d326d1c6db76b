#pragma once
/// \file parts_list.h
/// Several models against one scan in one run (paper §1's parts list of an environment): each
/// model is recognized with the Recognizer's chain, the scene is resampled and its spin images
/// built once per distinct sampling interval d, the images of all models of one d are compared
/// with the scene's in one stacked pass (findCorrespondencesStacked()), and the instances of
/// all models then compete for the scan's surface, so that two models fitted to the same scan
/// points are not both reported.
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

#include <functional>
#include <memory>
#include <string>
#include <utility>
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
  /// is re-scored on the surface it claims (its scene inliers, counted on the finest
  /// preparation's samples: claimSceneSamples()) that no better instance (of any model) holds,
  /// its score times the fraction of its claim still free, and dropped when that falls below the
  /// verification's acceptance (recognizer.pipeline.recognition.verification
  /// .min_valid_fraction). False: every model's instances are reported as found alone. On the
  /// generalization benchmark's scenes run as parts lists it drops no instance (tuning and
  /// evaluation split alike: their false instances lie on clutter, docs/results.md), so the
  /// split neither argues for nor against it; on by default because two models' instances on
  /// the same scan points cannot both be there.
  bool compete = true;
  /// The models of one scene preparation compare their spin images with the scene's in one
  /// pass (findCorrespondencesStacked(): the scene side built once, one work list for the
  /// threads); each model's correspondences are exactly those it gets compared alone. False:
  /// one comparison per model (for timing the two against each other).
  bool stack_comparisons = true;

  bool validate(std::string* why = nullptr) const;
};

/// One model's outcome in a parts list.
struct PartsListModelResult {
  std::string name;
  /// The model's recognition (instances best first, after the competition). Its
  /// pipeline.scene_samples is empty: scene_samples[scene] of the PartsListResult holds them.
  RecognizerResult result;
  int scene = -1;  ///< index of the scene preparation used (PartsListResult::scene_d)
  /// Per instance of result.instances: the fraction of its claimed samples held by a better
  /// instance of any model when it was kept (0 for the best).
  std::vector<float> shared_fraction;
  /// Per instance of result.instances: the samples of the reference preparation
  /// (PartsListResult::reference_scene) it claims, sorted. With the competition no sample is
  /// claimed by two instances (of any models): an instance keeps the ones no better instance
  /// holds.
  std::vector<std::vector<int>> claimed_samples;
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
  /// Per scene preparation: the models whose images were compared with it in one stacked pass
  /// (0 or 1: compared on their own) and that pass's time (seconds, 0 without one).
  std::vector<int> stacked_models;
  std::vector<double> stacked_seconds;
  /// The finest preparation (smallest d): the scan surface every model's claims are counted on
  /// (PartsListModelResult::claimed_samples); -1 when no preparation ran.
  int reference_scene = -1;
  bool cancelled = false;
};

/// The parameter record a prepared model is kept with (Recognizer::modelRecord()).
using ModelRecord = std::vector<std::pair<std::string, std::string>>;

/// Where prepared models are kept between runs (the app's --model-cache files, a database, ...).
struct PreparedModelStore {
  /// Model m's prepared model for the parameter record its d resolved to: true with `out` set,
  /// or left null to prepare it anew; false with `why` stops the run (e.g. a kept model that
  /// does not fit these parameters).
  std::function<bool(std::size_t m, const ModelRecord& record, std::shared_ptr<PreparedModel>& out,
                     std::string* why)>
      load;
  /// After model m's run, its prepared model (loaded or new) and its record, to keep. False
  /// with `why` stops the run.
  std::function<bool(std::size_t m, const PreparedModel& model, const ModelRecord& record,
                     std::string* why)>
      save;
};

/// Recognizes a list of models in one scan. Not thread-safe; recognize() runs the models one
/// after another, each on params.recognizer.execution.num_threads threads (the stacked
/// comparison of one preparation's models on those threads too). Each model keeps its
/// prepared model across recognize() calls (see Recognizer).
class PartsList {
 public:
  PartsList() = default;
  explicit PartsList(const PartsListParams& params) : params_(params) {}

  void setParams(const PartsListParams& params) { params_ = params; }
  const PartsListParams& params() const { return params_; }
  /// Adds a model; `name` is how results and messages refer to it. `sampling_interval` > 0
  /// gives this model its d (input units) instead of the parameters' (e.g. the d it resolved to
  /// on a whole scan, for a tile of that scan); 0 = the parameters'. A negative or non-finite
  /// one gives that model a result with ok = false and the reason.
  void addModel(const std::string& name, SurfaceInput model, float sampling_interval = 0.f);
  std::size_t size() const { return models_.size(); }
  void setScene(SurfaceInput scene) {
    scene_ = std::make_shared<const SurfaceInput>(std::move(scene));
  }
  /// Progress reports of every model's run (see Recognizer::setProgressCallback()).
  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }
  /// Prepared models read before and kept after each model's run (none by default).
  void setPreparedModelStore(PreparedModelStore store) { store_ = std::move(store); }

  /// Runs every model. Never throws: bad parameters, no model or no scene give ok = false and a
  /// reason. A model whose d does not resolve (e.g. over the memory budget) has a result with
  /// ok = false and the reason naming it; a model that finds nothing, or whose samples fail, an
  /// ok result with a reason; neither stops the others.
  PartsListResult recognize() const;

 private:
  /// The comparisons of the models of one scene preparation (`group`, each at level
  /// levels[g] >= 0) in one stacked pass: stacked_of[g] indexes `stacked` (-1: compared on its
  /// own). Fewer than two models with images: nothing stacked. False with `why` over the memory
  /// budget or on cancellation.
  bool stackComparisons(const std::vector<int>& group, const std::vector<int>& levels,
                        const PreparedScene& scene, const std::vector<ResolvedParameters>& resolved,
                        std::vector<CorrespondenceResult>& stacked, std::vector<int>& stacked_of,
                        std::string* why) const;

  PartsListParams params_;
  std::vector<std::string> names_;
  std::vector<float> intervals_;  ///< per model: its own d, or 0
  std::vector<std::unique_ptr<Recognizer>> models_;
  std::shared_ptr<const SurfaceInput> scene_;
  ProgressCallback progress_;
  PreparedModelStore store_;
};

/// The preparation whose samples claims are counted on: the smallest d (the first of equal
/// ones); -1 for none.
int referencePreparation(const std::vector<float>& scene_d);

/// Each instance's claim on the scan surface, as samples of the reference preparation
/// (referencePreparation()): a reference sample is claimed when its nearest sample of the
/// instance's own preparation (within that preparation's d) is one of the instance's
/// scene_inliers (which index `scene_samples[models[m].scene]`). Sets claimed_samples; claims
/// of different instances may overlap. Returns the reference preparation.
int claimSceneSamples(std::vector<PartsListModelResult>& models,
                      const std::vector<SurfaceSamples>& scene_samples,
                      const std::vector<float>& scene_d);

/// The competition of PartsListParams::compete over finished results: the claims of
/// claimSceneSamples(), then the instances of all models best score first, each re-scored on
/// its claimed samples that no kept instance holds (score times that free fraction) and dropped
/// below `min_score`; a kept instance's claimed_samples become its free ones. Sets
/// shared_fraction, claimed_samples and dropped_by_competition. Returns the reference
/// preparation.
int competeForScanPoints(std::vector<PartsListModelResult>& models,
                         const std::vector<SurfaceSamples>& scene_samples,
                         const std::vector<float>& scene_d, float min_score);

}  // namespace pcl_spinrec
