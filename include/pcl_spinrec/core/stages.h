#pragma once
/// \file stages.h
/// The recognition chain of paper Fig. 3 as explicit stages, each `inputs -> function -> result`:
///
///   resolveParameters()  d, the guards (memory budget, grid extent) and the unit warnings, once
///   prepareModel()       -> PreparedModel: samples, averaged normals, spin images + MRR
///   prepareScene()       -> PreparedScene: samples, §4.5 planar filter, the scene's spin images
///   matchModel()         correspondences, grouping, verification, the first merge
///                        (recognizeInstances(), pcl_spinrec/core/recognition.h)
///   refineInstances()    pose refinement (ICP, injected: the core stays PCL-free), final
///                        inliers, the merge of instances that refinement made one
///
/// A PreparedModel depends on the model and the parameters only (not on the scene), so one can be
/// kept for many scenes or saved (savePreparedModel()). The extra model averaging of
/// RecognizerParams::max_extra_model_averaging depends on the scene's roughness: the prepared
/// model holds one level per number of extra passes, each built the first time a scene needs it.
/// Every stage takes the run's ExecutionContext (threads, seed, memory budget, cancel flag,
/// progress; execution_context.h) beside its parameters, which hold only what a user tunes.
/// std + Eigen only; pcl_spinrec::Recognizer (recognition/recognizer.h) runs these stages.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pcl_spinrec/core/execution_context.h"
#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec {

/// A surface as the core stages read it (not owned): a triangle mesh when `mesh` is set and not
/// empty, else oriented points (`points`, `normals` of the same size).
struct SurfaceRef {
  const TriangleMesh* mesh = nullptr;
  const std::vector<Eigen::Vector3f>* points = nullptr;
  const std::vector<Eigen::Vector3f>* normals = nullptr;

  bool isMesh() const { return mesh && !mesh->empty(); }
  /// Cloud points (0 for a mesh).
  std::size_t cloudSize() const { return !isMesh() && points ? points->size() : 0; }
};

/// The default sampling interval keeps a scene mesh at no more than this many samples (area /
/// d^2): a larger scene gets the d that gives this many, with a warning, so that a run with the
/// defaults stays within a few GiB and about a minute on two cores (roughly 0.5 GiB and 10 s per
/// million scene samples). A d the caller sets is used as it is.
constexpr double kMaxDefaultSceneSamples = 5e6;

/// Result of resolveParameters(): the sampling interval d and everything derived from it.
struct ResolvedParameters {
  bool ok = false;
  std::string reason;  ///< why not ok (names the parameter)
  float d = 0.f;       ///< sampling interval used (input units)
  /// medianNeighborSpacing() of the scene positions (input units) when d was derived from it;
  /// 0 when PipelineParams::sampling_interval gave d.
  float scene_spacing = 0.f;
  Eigen::Vector3f model_extent = Eigen::Vector3f::Zero(), scene_extent = Eigen::Vector3f::Zero();
  std::vector<std::string> warnings;  ///< unitWarnings()
  /// `params` as the stages take them: recognition.sampling_interval = d and the scanner position
  /// of the scene when the parameters gave none.
  PipelineParams pipeline;
};

/// The one place that derives d (PipelineParams::sampling_interval, 0 = defaultSamplingInterval()
/// of the scene's point spacing, medianNeighborSpacing() of `scene_positions`, and the model's
/// extent, raised for a scene mesh larger than kMaxDefaultSceneSamples samples) and checks the run
/// against the memory budget (estimatePipelineBytes() of the samples expected at d: surface area /
/// d^2 of a mesh, the points of a cloud) and the sample grids' extent (2^20 cells of d per axis).
/// `model_positions` / `scene_positions`: the finite points of the surfaces (mesh vertices or
/// cloud points). `ctx` is validated here too (its thread count) and gives the memory budget.
/// The default d of resolveParameters() from the scene's statistics alone, for a scene too large
/// to hold (the tiles of a scan): params.sampling_interval when set, else
/// defaultSamplingInterval(scene_spacing, model_extent, params.interval_divisor) raised to
/// sqrt(scene_mesh_area / kMaxDefaultSceneSamples) when that is larger (`scene_mesh_area` 0 for a
/// cloud; `raised`, when given, gets the warning resolveParameters() gives then, or is cleared).
float sceneSamplingInterval(float scene_spacing, double scene_mesh_area,
                            const Eigen::Vector3f& model_extent, const PipelineParams& params,
                            std::string* raised = nullptr);

ResolvedParameters resolveParameters(const SurfaceRef& model, const SurfaceRef& scene,
                                     const std::vector<Eigen::Vector3f>& model_positions,
                                     const std::vector<Eigen::Vector3f>& scene_positions,
                                     const PipelineParams& params, const ExecutionContext& ctx);

/// Replaces a sparse model cloud by a surface: from the cloud's oriented points at interval d,
/// a mesh and a note saying how it was made; false with `why` when it cannot. (The PCL adapter
/// gives pcl::Poisson, recognizer.h.)
using SurfaceReconstructor = std::function<bool(
    const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
    float d, TriangleMesh& mesh, std::string* note, std::string* why)>;

/// What prepareModel() needs beyond the pipeline parameters.
struct ModelPreparationParams {
  /// RecognizerParams::sparse_model_min_neighbors (the Recognizer sets it from there; the
  /// default is that one's): a model cloud whose median sample has fewer other samples within
  /// 2 d is reconstructed as a surface (0 = never).
  int sparse_model_min_neighbors = 4;
  SurfaceReconstructor reconstruct;  ///< empty: sparse clouds are used as they are
};

/// The model as the matching stage takes it, independent of any scene.
struct PreparedModel {
  /// One number of extra normal-averaging passes (RecognizerParams::max_extra_model_averaging):
  /// the samples with their normals after those passes, their roughness, their spin images.
  struct Level {
    SurfaceSamples samples;
    double roughness_deg = -1.0;  ///< normalRoughnessDeg() (-1: no sample has a neighbour)
    bool roughness_measured = false;
    bool has_images = false;
    ImageMatrix fine, coarse;       ///< comparison images (rows: image_points)
    std::vector<int> image_points;  ///< sample of each image row
    double seconds = 0.0;           ///< time spent building this level
  };
  float d = 0.f;  ///< sampling interval the model was prepared at
  /// The reconstruction of a sparse model cloud (empty otherwise: the model mesh is the
  /// caller's). The §4.5 planar filter compares the scene with the surface sampled.
  TriangleMesh mesh;
  bool reconstructed = false;
  std::string note;                   ///< how the surface was prepared, when not as given
  std::vector<std::string> warnings;  ///< e.g. a reconstruction that failed
  std::size_t enclosed = 0;   ///< samples dropped (PipelineParams::drop_enclosed_model_samples)
  std::vector<Level> levels;  ///< levels[k]: k extra passes; levels[0] always present
  /// Of the samples (the same points on every level): centroid, largest and smallest distance
  /// of a sample from it (the merge of RecognizerParams::merge_centroid_factor).
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float radius = 0.f, centroid_clearance = 0.f;
  double seconds_sampling = 0.0;  ///< resampling (and any reconstruction) time
};

/// Sets model.center, radius and centroid_clearance from its samples' points (none: zeros).
void measureModelExtent(const std::vector<Eigen::Vector3f>& points, PreparedModel& model);

/// Resamples the model at `d` (mesh: fast marching, enclosed samples dropped, §4.2 averaging;
/// cloud: Poisson-disk, reconstructed first when sparse): level 0's samples. The spin images are
/// built by ensureModelLevel(), for the level a scene needs. False with `why` (and `out` partly
/// filled) when fewer than 3 samples result or on cancellation (ctx.cancelled()).
bool prepareModel(const SurfaceRef& model, float d, const PipelineParams& params,
                  const ModelPreparationParams& mp, const ExecutionContext& ctx, PreparedModel& out,
                  std::string* why);

/// Level `level` of `model`: built from the level below by one more averaging pass (with its
/// roughness) when not yet there, and its spin images when `with_images`. False with `why` on
/// failure.
bool ensureModelLevel(PreparedModel& model, int level, bool with_images,
                      const PipelineParams& params, const ExecutionContext& ctx, std::string* why);

/// normalRoughnessDeg() of level `level`'s samples, measured the first time it is asked for.
double modelRoughness(PreparedModel& model, int level);

/// The scene as the matching stage takes it.
struct PreparedScene {
  float d = 0.f;
  SurfaceSamples samples;
  double roughness_deg = -1.0;  ///< normalRoughnessDeg() of the samples (-1: not measured)
  bool planar_filter_run = false;
  /// The samples the planar filter kept (ascending; all when it passed everything).
  std::vector<int> candidates;
  double planar_removed_fraction = 0.0;  ///< PipelineParams::planar_filter
  std::string planar_note;
  std::vector<std::string> warnings;  ///< e.g. a planar filter that could not run
  ImageMatrix fine, coarse;
  std::vector<int> image_points;
  double seconds_sampling = 0.0, seconds_planar = 0.0, seconds_images = 0.0;
};

/// Resamples the scene at d (mesh: fast marching with §4.2 averaging; cloud: Poisson-disk), runs
/// the §4.5 planar filter when asked (against `model_mesh`, the model surface that was sampled;
/// null for a cloud), leaves the images for buildSceneImages(). False with `why` when fewer
/// than 3 samples result or on cancellation.
bool prepareSceneSamples(const SurfaceRef& scene, const TriangleMesh* model_mesh, float d,
                         const PipelineParams& params, const ExecutionContext& ctx,
                         PreparedScene& out, std::string* why);

/// Spin images of the seeded scene_image_fraction of the scene samples (of those the planar
/// filter kept). False with `why` on failure.
bool buildSceneImages(PreparedScene& scene, const PipelineParams& params,
                      const ExecutionContext& ctx, std::string* why);

/// Normal roughness of samples at interval d: the median angle (degrees) between a sample's
/// normal and the mean normal of the other samples within 1.5 d, over at most 20000 evenly
/// spaced samples; -1 without any neighbour.
double normalRoughnessDeg(const OrientedPoints& samples, float d);

/// Correspondences, grouping, verification and the first merge of `level` of the model against
/// the scene (recognizeInstances()). `params` as resolveParameters() returned them. `found`: the
/// comparison of the level's images with the scene's done already (findCorrespondencesStacked()
/// of a parts list), used instead of comparing; null: compared here.
RecognitionResult matchModel(const PreparedModel::Level& level, const PreparedScene& scene,
                             const PipelineParams& params, const ExecutionContext& ctx,
                             const CorrespondenceResult* found = nullptr);

/// Refines `initial` by aligning `model` samples to `scene` samples (pairs farther than
/// `max_distance` rejected, at most `max_iterations`); sets *converged. The PCL adapter gives
/// point-to-plane ICP (refinePoseICP(), recognizer.h).
using PoseRefiner = std::function<Eigen::Matrix4f(
    const OrientedPoints& model, const OrientedPoints& scene, const Eigen::Matrix4f& initial,
    float max_distance, int max_iterations, bool* converged)>;

/// The defaults are the values the Recognizer used before these were named (not chosen on the
/// generalization benchmark's tuning split yet).
struct RefineParams {
  bool refine = true;                 ///< RecognizerParams::icp
  int max_iterations = 30;            ///< RecognizerParams::icp_max_iterations
  float max_distance = 0.f;           ///< resolved RecognizerParams::icp_max_distance (> 0)
  float inlier_distance = 0.f;        ///< resolved RecognizerParams::inlier_distance (> 0)
  float merge_centroid_factor = 1.f;  ///< RecognizerParams::merge_centroid_factor
  /// A refined pose is kept unless its inliers fall below this fraction of the unrefined
  /// pose's (refinement that slid off the object).
  double min_inlier_retention = 0.95;
  /// Refinement starts from the model samples verification matched (the visible part) when
  /// there are at least this many; otherwise from all model samples.
  int min_visible_samples = 10;
  /// Two final instances whose scene inliers overlap by more than this fraction of the
  /// smaller set are one (the one with more inliers stays).
  float merge_shared_fraction = 0.5f;
  /// Instances whose scene inliers continue their plane beyond the posed model above this
  /// fraction are dropped (surfaceContinuation() at d = the prepared model's; 1 = off):
  /// RecognizerParams::max_surface_continuation, whose default this is.
  float max_surface_continuation = 0.03f;
};

/// `rp` with its derived lengths filled in for sampling interval `d`: max_distance 0 -> 2 d,
/// inlier_distance 0 -> d (the one place they are derived).
RefineParams resolvedRefineParams(RefineParams rp, float d);

/// A recognized instance after refinement.
struct RefinedInstance {
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< final pose (model -> scene)
  Eigen::Matrix4f T_before_icp = Eigen::Matrix4f::Identity();   ///< pose from verification
  float score = 0.f;            ///< verified fraction of the model samples (Eq. 2 spreading)
  float inlier_fraction = 0.f;  ///< model samples within inlier_distance of the scene, final pose
  int inliers = 0;              ///< that count
  float rms = 0.f;              ///< RMS distance of those inliers (input units)
  bool icp_converged = false;
  int correspondences = 0;         ///< size of the correspondence group the hypothesis came from
  std::vector<int> scene_inliers;  ///< scene samples matched by the inliers (sorted, unique)
  /// surfaceContinuation().fraction() over those at the final pose (-1: not measured).
  float surface_continuation = -1.f;
};

/// Refines every instance of `found` (when rp.refine and a refiner is given), measures its final
/// inliers, drops those whose scan surface continues beyond them (rp.max_surface_continuation;
/// counted in *rejected_continuation when given), merges instances that are one (shared scene
/// inliers, centroids closer than merge_centroid_factor x the model's centroid clearance) and
/// sorts by score, best first. Empty with *cancelled set when ctx is cancelled.
std::vector<RefinedInstance> refineInstances(const PreparedModel& model,
                                             const OrientedPoints& model_samples,
                                             const OrientedPoints& scene_samples,
                                             const RecognitionResult& found, const RefineParams& rp,
                                             const PoseRefiner& refiner,
                                             const ExecutionContext& ctx, bool* cancelled,
                                             int* rejected_continuation = nullptr);

/// The parameters a prepared model depends on, as `key value` lines (d, the resampling,
/// averaging and spin-image parameters, the seed (ctx.seed) and the sparse-cloud threshold):
/// what a model cache file records and compares.
std::vector<std::pair<std::string, std::string>> modelParameterRecord(
    float d, const PipelineParams& params, const ModelPreparationParams& mp,
    const ExecutionContext& ctx);

/// Writes `model` to a versioned binary file that records `record` (modelParameterRecord()) and
/// `source` (e.g. the model file and its content hash). False with `why` on an I/O error.
bool savePreparedModel(const std::string& path, const PreparedModel& model,
                       const std::vector<std::pair<std::string, std::string>>& record,
                       const std::string& source, std::string* why);

/// Reads a file of savePreparedModel(). Refuses (false, `why` naming the file and what differs)
/// a file that is truncated or damaged, of another format version, from another model
/// (`source`), or whose parameter record differs from `record` (the first parameter that
/// differs, with both values).
bool loadPreparedModel(const std::string& path,
                       const std::vector<std::pair<std::string, std::string>>& record,
                       const std::string& source, PreparedModel& model, std::string* why);

}  // namespace pcl_spinrec
