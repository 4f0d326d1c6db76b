#pragma once
/// \file recognizer.h
/// The whole recognition chain of paper Fig. 3 for PCL users: model and scene as meshes or point
/// clouds in, every instance's pose out. Runs the core pipeline (pcl_spinrec/core/pipeline.h) and
/// refines each verified pose with PCL's point-to-plane ICP (the "modified ICP" the paper cites).
///
/// \code
///   pcl_spinrec::Recognizer recognizer;            // defaults derive from the scene spacing
///   recognizer.setModel(model_surface);            // SurfaceInput: mesh or cloud with normals
///   recognizer.setScene(scene_surface);
///   pcl_spinrec::RecognizerResult r = recognizer.recognize();
///   for (const auto& instance : r.instances) use(instance.T_scene_model);
/// \endcode

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/mesh/organized_mesh.h"

namespace pcl_spinrec {

/// A model or scene surface: a triangle mesh (preferred: resampled by fast marching) or, when the
/// mesh is empty, a point cloud with unit normals (resampled by Poisson-disk selection).
struct SurfaceInput {
  TriangleMesh mesh;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
  std::string description;  ///< e.g. the file and what was done to it, for messages
  /// Scanner position (scene frame) when known: normals face it, and verification rejects poses
  /// that the scanner saw through (free-space test). Set from a PCD VIEWPOINT.
  std::optional<Eigen::Vector3f> viewpoint;
  /// What was subtracted from the file's coordinates to make them floats (loadSurface() of a
  /// scanner format or an ASCII cloud, MeshLoadReport::shift; zero otherwise): a point of the
  /// file's frame is a point of this surface + shift, in double precision. Poses found in this
  /// surface's frame move back by adding it to their translation.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();

  bool isMesh() const { return !mesh.empty(); }
  bool empty() const { return mesh.empty() && (!cloud || cloud->empty()); }
  /// Finite positions of the surface (mesh vertices or cloud points).
  std::vector<Eigen::Vector3f> positions() const;
  /// Mesh median edge, or the cloud's median nearest-neighbour spacing (input units).
  float resolution() const;
};

/// Builds a SurfaceInput from a point cloud: organized clouds (height > 1) are triangulated as a
/// grid (jump edges dropped), unorganized ones keep their normals, or get them from
/// pcl::NormalEstimationOMP (k nearest neighbours) oriented toward the cloud's sensor origin, or,
/// when `has_viewpoint` is false (the file gives none, as a PLY of points), toward the view
/// direction estimateViewDirection() finds (a single-view scan). Returns false with a message
/// when nothing usable remains.
bool surfaceFromCloud(const pcl::PointCloud<pcl::PointNormal>& cloud, bool has_normals,
                      SurfaceInput& out, std::string* error = nullptr, int normal_k = 16,
                      int num_threads = 0, bool has_viewpoint = true);

/// What a surface file holds: a scan (normals toward the scanner) or a whole-object model
/// (normals outward).
enum class SurfaceRole { kScene, kModel };

/// Loads a surface from any file the mesh loader reads (PLY, OBJ, STL, OFF, VTK, PCD) or an
/// ASCII cloud (.xyz, .pts, .txt; loadPointCloud()); point clouds without faces or grid become
/// cloud surfaces (see surfaceFromCloud()). `normal_k`: neighbours for the normals of a cloud
/// without normals. A model cloud without normals and without a sensor position (`role`
/// kModel; XYZ, PTS, TXT or a PLY of points, e.g. YCB's points.xyz) gets them by PCA turned away
/// from its centroid (a whole object seen from all sides); a PCD's face its VIEWPOINT.
bool loadSurface(const std::string& path, SurfaceInput& out, std::string* error = nullptr,
                 int num_threads = 0, int normal_k = 16, SurfaceRole role = SurfaceRole::kScene);

/// How loadSurface() reads a scanner format (PTX, E57, LAS) or an ASCII cloud:
/// MeshLoadOptions::scan / shift and CloudLoadOptions::scan / shift (mesh_io.h).
struct SurfaceLoadOptions {
  /// The scan of a PTX or E57 file with several (0 = the first); -1: the only one, or (a cloud)
  /// all.
  int scan = -1;
  /// Subtracted from the file's coordinates in double precision (unset: automatic).
  std::optional<Eigen::Vector3d> shift;
  /// The sensor position in the file's coordinates (before the shift), overriding the file's
  /// (PCD VIEWPOINT, PTX or E57 scanner position) or giving one it lacks (LAS, PLY, ASCII):
  /// normals are oriented toward it and SurfaceInput::viewpoint is set to it (shifted).
  std::optional<Eigen::Vector3d> viewpoint;
  /// An organized binary PCD: only this block of its grid, read without the rest of the file
  /// (MeshLoadOptions::grid_window). Any other file is then refused, never read whole.
  std::optional<GridWindow> grid_window;
  /// With grid_window: MeshLoadOptions::grid_keep_box (lo, hi corners in the file's coordinates).
  std::optional<std::pair<Eigen::Vector3f, Eigen::Vector3f>> grid_keep_box;
  /// Organized grids: MeshLoadOptions::grid_max_spacing (metres, 0 = every grid point meshed).
  float grid_max_spacing = 0.f;
};

/// Keeps the part of `s` inside the box [lo, hi] (inclusive; the surface's own, shifted frame):
/// the triangles with all three corners inside, with the vertices they use in order of first use
/// and their normals, or the cloud points inside. The --crop of the app and the tiles of a
/// campaign.
void cropSurface(SurfaceInput& s, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi);

/// loadSurface() with `options` for the scanner formats.
bool loadSurface(const std::string& path, SurfaceInput& out, const SurfaceLoadOptions& options,
                 std::string* error = nullptr, int num_threads = 0, int normal_k = 16,
                 SurfaceRole role = SurfaceRole::kScene);

struct RecognizerParams {
  PipelineParams pipeline;  ///< sampling, spin images, matching, grouping, verification
  /// How the run executes, set once and passed to every stage: `num_threads` OpenMP threads
  /// (0 = all cores; at most kMaxThreads; results do not depend on it), `seed` of every random
  /// choice (same seed, same result; part of a prepared model's record), `max_memory_bytes`
  /// budget (0 = half of the physical memory; a run that would exceed it is refused with a
  /// reason naming it), `cancel` flag (set: the run stops at the next check, cancelled). Its
  /// `progress` is used unless Recognizer::setProgressCallback() gave one.
  ExecutionContext execution;
  bool icp = true;              ///< refine every verified pose with point-to-plane ICP
  int icp_max_iterations = 30;  ///< at most 10000 (a bound, so that a run always ends)
  /// Pairs farther apart than this are rejected by ICP (input units; 0 = 2 d).
  float icp_max_distance = 0.f;
  /// A model sample is an inlier of the final pose when a scene sample lies within this
  /// distance (input units; 0 = d).
  float inlier_distance = 0.f;
  /// Two instances of a solid object cannot lie with their model centroids closer than the
  /// distance from the centroid to the model's surface (its nearest model sample), so two
  /// final poses that close are one instance found twice, e.g. a box and a turn of it that
  /// covers part of the same faces; like two that share most scene inliers, they are merged
  /// into the one with more inliers at its ICP-refined pose. This factor scales that distance
  /// (0 = off: merged by shared inliers only). Objects whose centroid lies outside their
  /// surface and that can nest (stacked bowls) would be merged too: set 0 for those.
  float merge_centroid_factor = 1.f;
  /// An instance is dropped when, at its final pose, more than this fraction of its scene
  /// inliers have scan surface continuing their plane beyond the posed model
  /// (surfaceContinuation(), core/verification.h: the pose lies in a larger surface, e.g. a
  /// part's flat face laid into a box face, a wall or the floor). The inliers are the scene
  /// samples within inlier_distance of a posed model sample whose normals are not opposite
  /// (more than 135 degrees apart): the floor under a part's bottom face is touched, not
  /// explained, and goes on beyond it in any scan. 1 = off. Chosen on the generalization
  /// benchmark's tuning split (docs/results.md): 0.03 keeps every true instance found there,
  /// 0.02 drops one.
  float max_surface_continuation = 0.03f;
  /// Neighbours for the normals of unorganized clouds without normals: what loadSurface() and
  /// surfaceFromCloud() take (the app passes it on; the Recognizer gets surfaces with normals).
  int normal_k = 16;
  /// A model given as an unorganized cloud sparser than d leaves gaps in its samples, and its
  /// spin images then miss surface that a scan of the object shows (a cloud of a few thousand
  /// clustered points, as object scans of RGB-D datasets come, gives at d a fraction of the
  /// samples the object's area holds). When the median sample has fewer than this many other
  /// samples within 2 d (a count; a uniform sampling of a surface at d has 5 to 7), the model's
  /// surface is reconstructed (pcl::Poisson, octree cells about d, oriented
  /// outward, parts farther than 3 d from every point cut off) and sampled by fast marching as a
  /// mesh model is. Needs normals that face outward consistently (a complete object model).
  /// 0 = never: the cloud's points are sampled as they are.
  int sparse_model_min_neighbors = 4;
  /// §4.2 averages normals so that they are alike at the same place on the model and on the
  /// scan. A scan much rougher than the model (noisier, or with its edges rounded by the
  /// sensor, as a structured-light depth frame has) gets extra averaging of the model samples'
  /// normals: one more pass at a time while the model's normal roughness (median angle between
  /// a sample's normal and its neighbours' mean) is below `model_roughness_ratio` × the scan's,
  /// at most `max_extra_model_averaging` passes (a count; 0 = off). `model_roughness_ratio` is
  /// a ratio of the two roughness angles. The roughness of each model and scan of the tests and
  /// benchmarks is in docs/results.md.
  int max_extra_model_averaging = 2;
  float model_roughness_ratio = 0.5f;

  bool validate(std::string* why = nullptr) const;
};

/// A recognized instance with its refined pose (pcl_spinrec/core/stages.h).
using RecognizerInstance = RefinedInstance;

struct RecognizerResult {
  bool ok = false;                            ///< false: bad parameters or input (see reason)
  std::vector<RecognizerInstance> instances;  ///< best first
  PipelineResult pipeline;                    ///< samples, counts, timings of the core stages
  std::vector<StageTime> timings;             ///< all stages including ICP
  std::vector<std::string> warnings;
  std::string reason;  ///< why there is no instance (or why !ok)
  /// The model cloud was too sparse for d and its surface was reconstructed
  /// (RecognizerParams::sparse_model_min_neighbors); `model_note` says how.
  bool model_reconstructed = false;
  std::string model_note;  ///< how the model surface was prepared, when it was not used as given
  int extra_model_averaging = 0;  ///< RecognizerParams::max_extra_model_averaging passes done
  /// Instances dropped by RecognizerParams::max_surface_continuation.
  int rejected_continuation = 0;
  /// Normal roughness (degrees) of the model samples before those passes and of the scene
  /// samples (-1: not measured, the extra averaging being off).
  double model_roughness_deg = -1.0, scene_roughness_deg = -1.0;
  bool cancelled = false;  ///< stopped by params.execution.cancel (ok is false)
  /// The prepared model of an earlier recognize() (or of setPreparedModel()) was used: no
  /// model resampling, and only spin images of a level not built before.
  bool model_reused = false;
  /// Time spent on the model in this call: its resampling (0 when reused) and the spin images
  /// of its level (0 when they were built before). Part of the "resampling" and "spin images"
  /// timings.
  double model_preparation_seconds = 0.0;
};

/// The chain of Fig. 3 with one parameter struct: the stages of pcl_spinrec/core/stages.h with
/// PCL's Poisson (sparse model clouds) and point-to-plane ICP. The model is prepared once and
/// kept: a later recognize() with another scene (setScene()) reuses it when the resolved d and
/// the model's parameters (modelParameterRecord()) are the same. Not thread-safe; recognize()
/// uses params.execution.num_threads threads inside.
class Recognizer {
 public:
  Recognizer() = default;
  explicit Recognizer(const RecognizerParams& params) : params_(params) {}

  void setParams(const RecognizerParams& params) { params_ = params; }
  const RecognizerParams& params() const { return params_; }
  void setModel(SurfaceInput model) {
    model_ = std::move(model);
    prepared_.reset();
    prepared_record_.clear();
  }
  void setScene(SurfaceInput scene) {
    scene_ = std::make_shared<const SurfaceInput>(std::move(scene));
  }
  /// The scene shared with other recognizers (e.g. the models of a PartsList): not copied.
  void setScene(std::shared_ptr<const SurfaceInput> scene) {
    scene_ = scene ? std::move(scene) : std::make_shared<const SurfaceInput>();
  }
  /// Progress reports of recognize() (replaces params().execution.progress when not empty).
  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }

  /// Runs everything. Never throws; bad input gives ok = false and a reason.
  RecognizerResult recognize() const;

  /// resolveParameters() for the model and scene set: the d and guards recognize() will use.
  ResolvedParameters resolve() const;

  /// The scene set, resampled at `resolved.d` with its spin images (prepareSceneSamples(),
  /// buildSceneImages()): one preparation that recognizeOnScene() runs on, and that several
  /// models resolved to the same d may share (PartsList). The §4.5 planar filter, when on,
  /// compares with this recognizer's model, so a scene filtered for one model is not shared.
  /// False with `why` on cancellation or when fewer than 3 samples or no image result.
  bool prepareScene(const ResolvedParameters& resolved, PreparedScene& out, std::string* why) const;
  /// recognize() on a scene of prepareScene() at the same d: the scene is not resampled and its
  /// images not rebuilt; `scene` is left as it was (its roughness measured when it was not).
  /// The result's scene samples are empty (they are `scene`'s), its "resampling" time is the
  /// model's only.
  RecognizerResult recognizeOnScene(const ResolvedParameters& resolved, PreparedScene& scene) const;
  /// recognizeOnScene() in two steps, so that several models' images can be compared with the
  /// scene in one pass (PartsList, findCorrespondencesStacked()). beginOnScene() prepares the
  /// model and the level of it the scene asks for, with that level's spin images, and returns
  /// the level's index in preparedModel()->levels; -1 when `result` is final already (refused,
  /// or ok without anything to match). finishOnScene() runs the rest on that level with
  /// `found`, the comparison of its images (rows of the level's `fine`) with the scene's (null:
  /// compared there), and completes `result`.
  int beginOnScene(const ResolvedParameters& resolved, PreparedScene& scene,
                   RecognizerResult& result) const;
  void finishOnScene(const ResolvedParameters& resolved, PreparedScene& scene, int level,
                     const CorrespondenceResult* found, RecognizerResult& result) const;

  /// The model prepared by the last recognize() (null before), e.g. to save it
  /// (savePreparedModel()) with modelRecord(preparedModel()->d).
  std::shared_ptr<PreparedModel> preparedModel() const { return prepared_; }
  /// Uses `model` (of the model set with setModel(), e.g. loaded with loadPreparedModel()) for
  /// the scenes whose resolved d and parameters give `record`; others prepare the model anew.
  void setPreparedModel(std::shared_ptr<PreparedModel> model,
                        std::vector<std::pair<std::string, std::string>> record);
  /// The parameter record of a model prepared at interval d with these parameters.
  std::vector<std::pair<std::string, std::string>> modelRecord(float d) const;
  /// Prepares the model set with setModel() before any scene, to save it (preparedModel(),
  /// modelRecord(preparedModel()->d)): resampled at `d` (0: the d the model alone resolves to,
  /// from its size; a scan whose point spacing is larger resolves to that instead, and then
  /// prepares the model anew) with every level a scene can ask for (0 to
  /// max_extra_model_averaging extra averaging passes) and their spin images. False with `why`
  /// for bad parameters, a model without samples or on cancellation.
  bool prepareModel(float d, std::string* why);

 private:
  /// params_.execution with progress_ (when set).
  ExecutionContext context() const;
  ResolvedParameters resolveFor(const SurfaceRef& scene) const;
  bool modelFor(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                RecognizerResult& result, std::string* why) const;
  /// The model level the scene asks for, with its spin images (and the scene's when not
  /// `shared`); -1 with `result` final when there is nothing to match. `shared`: the scene's
  /// images are built and its samples stay in `scene` (recognizeOnScene()); otherwise the
  /// images are built here and the samples move into the result (in match()).
  int prepareMatching(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                      PreparedScene& scene, double resample_seconds, bool shared,
                      RecognizerResult& result) const;
  /// Correspondences (or `found`), grouping, verification and refinement on `level`.
  RecognizerResult& match(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                          PreparedScene& scene, int level, bool shared,
                          const CorrespondenceResult* found, RecognizerResult& result) const;
  /// The checks and the model preparation recognize() and recognizeOnScene() start with; false
  /// with `result` final (refused, or ok without an instance) when there is nothing to match.
  bool start(const ResolvedParameters& resolved, const ExecutionContext& ctx,
             RecognizerResult& result) const;
  static RecognizerResult refuseWith(RecognizerResult result, const std::string& reason,
                                     bool cancelled);

  RecognizerParams params_;
  SurfaceInput model_;
  std::shared_ptr<const SurfaceInput> scene_ = std::make_shared<const SurfaceInput>();
  ProgressCallback progress_;
  /// The prepared model and the record it was prepared with (kept across recognize() calls).
  mutable std::shared_ptr<PreparedModel> prepared_;
  mutable std::vector<std::pair<std::string, std::string>> prepared_record_;
};

/// Point-to-plane ICP (pcl::IterativeClosestPointWithNormals) of `model` samples onto `scene`
/// samples from `initial`; pairs beyond `max_distance` are rejected. Returns the refined pose
/// and sets *converged.
Eigen::Matrix4f refinePoseICP(const OrientedPoints& model, const OrientedPoints& scene,
                              const Eigen::Matrix4f& initial, float max_distance,
                              int max_iterations, bool* converged = nullptr);

}  // namespace pcl_spinrec
