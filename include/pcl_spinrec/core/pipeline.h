#pragma once
/// \file pipeline.h
/// The recognition chain of paper Fig. 3 on the core types: surfaces -> averaged normals (§4.2)
/// -> uniform samples (§4.3 fast marching on meshes, Poisson-disk on point clouds) -> Johnson
/// spin images stored as Haar MRR (§3.1, §4.4) -> coarse-to-fine correspondences -> grouping ->
/// verification (Eq. 2) -> instances. std + Eigen only; ICP refinement and PCL types are the
/// adapter's (pcl_spinrec/recognition/recognizer.h).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pcl_spinrec/core/execution_context.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/resource_guard.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Uniform samples of a surface: positions, unit normals and, for mesh input, the triangle each
/// sample lies in (-1 for point-cloud input).
struct SurfaceSamples : OrientedPoints {
  std::vector<int> triangles;
};

/// Parameters of the whole chain. Every length default derives from the sampling interval d.
/// Threads, seed, memory budget and cancellation are the ExecutionContext's
/// (execution_context.h), passed to the stages beside these.
struct PipelineParams {
  /// d (input units): spacing of the samples and spin-image bin size. 0 = derived: the larger of
  /// the scene's point spacing (the median distance of a scene point to its nearest neighbour,
  /// mesh vertices and cloud points alike: medianNeighborSpacing()) and the model's bounding-box
  /// diagonal / `interval_divisor`, so that a spin image (16 d wide) covers about a quarter of
  /// the object whatever the scanner resolution. (A scan mesh's median edge is no measure of
  /// it: where the beam grazes a surface, as on the floor of a TLS scan, the edges along the
  /// beam are stretched by 1 / sin of the grazing angle and make the median.)
  float sampling_interval = 0.f;
  float interval_divisor = 60.f;
  /// §4.2 normal averaging: `normal_averaging_iterations` passes (0 = none), each replacing a
  /// normal by the normalised sum of the normals within `normal_averaging_radius_factor` × d.
  /// The averaging runs on the uniform samples, so that it smooths at the same physical scale on
  /// the model and on the scene (on the meshes' one-rings, as §4.2 states it, the scale follows
  /// each mesh's own resolution, and a CAD model with triangles three times as large as the
  /// scan's comes out with other normals at corresponding points than the scan).
  /// A factor of 0 averages on the mesh one-rings instead (the paper's literal reading).
  int normal_averaging_iterations = 1;
  float normal_averaging_radius_factor = 1.6f;
  int image_width = 16;         ///< W (power of two, Johnson layout, MRR)
  float bin_size_factor = 1.f;  ///< b = factor × d (J&H: b ≈ mesh resolution)
  /// Support angle A_s (degrees): a point contributes when its normal is within A_s of the
  /// oriented point's. J&H use 60 for free-form shapes; CAD objects are made of faces meeting at
  /// 90 degrees, and with A_s below 90 every spin image of a box-like part sees only its own flat
  /// face. 100 keeps the adjacent faces and drops the back faces, which a scan never sees.
  float support_angle_deg = 100.f;
  int min_support_points = 8;  ///< fewer points in the support: no image for that sample
  /// A model mesh made of several closed parts (a CAD assembly exported as touching or
  /// interpenetrating solids) has faces inside the object: the face a part stands on, the
  /// plate face under it, a pin's shank in its hole. No scan sees them, yet their samples would
  /// add to every spin image around them and, at half a d from an outer face of opposite
  /// normal, spoil the averaged normals. With this on, model samples inside another closed part
  /// (tested d/4 outside their own surface) are dropped before the normals are averaged. No
  /// effect on one-part models.
  bool drop_enclosed_model_samples = true;
  /// A spin image whose weight lies almost entirely (more than this fraction) in the three rows
  /// around beta = 0 describes a flat support: every point of a plane has that same image, so it
  /// only makes ambiguous matches (J&H; what §4.5's planar filter removes at the scene level).
  /// Such samples get no image (they still take part in verification). 1 = keep all.
  float max_planar_fraction = 0.95f;
  int coarse_level = 2;  ///< §4.4 level L of the coarse comparison (0 = off)
  /// §3.2: spin images are computed for all model samples and for this seeded random fraction
  /// of the scene samples (every scene sample still takes part in verification).
  float scene_image_fraction = 0.5f;
  /// §4.5 planar-region filter: scene samples in a planar region larger than the model's
  /// largest one get no spin image (they still take part in verification). Needs a scene mesh
  /// and a model mesh; otherwise it passes everything and says so in the result.
  bool planar_filter = false;
  /// One-ring normal averaging passes on the scene mesh before its planar regions are found
  /// (§4.2 before §4.5; a count): with raw scan normals, range noise splits every plane into
  /// clusters of single vertices, and more passes let larger planes form.
  int planar_averaging_iterations = 5;
  RecognitionParams recognition;  ///< sampling_interval is set from d

  bool validate(std::string* why = nullptr) const;
};

/// One stage's wall time.
struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

struct PipelineResult {
  bool ok = false;                ///< false: bad parameters or input (see `reason`)
  RecognitionResult recognition;  ///< instances (poses before any ICP), counts, reason
  SurfaceSamples model_samples;   ///< in model coordinates
  SurfaceSamples scene_samples;   ///< in scene coordinates
  float sampling_interval = 0.f;  ///< d actually used
  std::size_t model_images = 0;   ///< valid model spin images
  std::size_t scene_images = 0;   ///< valid scene spin images
  std::size_t model_samples_enclosed =
      0;                              ///< dropped (PipelineParams::drop_enclosed_model_samples)
  std::vector<StageTime> timings;     ///< in execution order
  std::vector<std::string> warnings;  ///< e.g. inconsistent units
  /// Planar filter (PipelineParams::planar_filter): fraction of the scene samples it removed
  /// from the spin-image comparison, and why it passed everything when it did.
  double planar_removed_fraction = 0.0;
  std::string planar_filter_note;
  std::string reason;      ///< why there is no instance / why !ok
  bool cancelled = false;  ///< stopped by ExecutionContext::cancel (ok is false)
};

/// Samples that fast marching at interval d gives on `area` of surface (one per d^2; iso-lines
/// d apart, samples d apart along them). Infinite when d is not > 0.
double estimateMeshSamples(double area, float d);

/// Bytes of the chain's own buffers for `model_samples` model and `scene_samples` scene samples:
/// samples (with their copies), spin images and comparison matrices of all model samples and
/// the scene_image_fraction of the scene samples, the distribution-sample similarity matrices,
/// the grouping's pair matrices (max_correspondences^2).
double estimatePipelineBytes(double model_samples, double scene_samples,
                             const PipelineParams& params);

/// checkMemoryBudget() of estimatePipelineBytes() against ctx.max_memory_bytes; `detail`
/// says where the sample counts come from (e.g. "d = 1e-09 on 12 m^2 of scene").
bool checkPipelineMemory(double model_samples, double scene_samples, const PipelineParams& params,
                         const ExecutionContext& ctx, const std::string& detail, std::string* why);

/// Default d from the scene resolution and model size (see PipelineParams::sampling_interval).
float defaultSamplingInterval(float scene_resolution, const Eigen::Vector3f& model_extent,
                              float interval_divisor);

/// Size of the axis-aligned bounding box of the finite points (zero when there is none).
Eigen::Vector3f boundingExtent(const std::vector<Eigen::Vector3f>& points);

/// Warnings that model and scene are probably in different units: a model larger than the
/// whole scene, or one spanning fewer than 4 sampling intervals d. Empty when neither holds.
std::vector<std::string> unitWarnings(const Eigen::Vector3f& model_extent,
                                      const Eigen::Vector3f& scene_extent, float d);

/// Median distance to the nearest other point over at most `max_samples` evenly spaced points.
float medianNeighborSpacing(const std::vector<Eigen::Vector3f>& points,
                            std::size_t max_samples = 4000);

/// §4.2 + §4.3: averages the mesh's vertex normals (`averaging_iterations` times) and resamples
/// it at interval d by fast marching. Empty samples and `error` on failure.
SurfaceSamples sampleMesh(const TriangleMesh& mesh, float d, int averaging_iterations,
                          int num_threads, std::string* error = nullptr,
                          float averaging_radius = 0.f);

/// The model's samples as the chain takes them: sampleMesh() at d, then (when
/// params.drop_enclosed_model_samples) removeEnclosedSamples(), then the averaging of
/// params.normal_averaging_*, with ctx.num_threads threads. `enclosed` (optional) receives how
/// many were removed.
SurfaceSamples sampleModelMesh(const TriangleMesh& model, float d, const PipelineParams& params,
                               const ExecutionContext& ctx, std::string* error = nullptr,
                               std::size_t* enclosed = nullptr);
/// Removes the samples that lie inside a closed connected component of `mesh` other than their
/// own (the point d/4 along the sample's normal is tested, by the parity of three axis rays).
/// Needs `samples.triangles` (the triangle of `mesh` each sample lies in). Returns how many were
/// removed; meshes of one component are left alone.
std::size_t removeEnclosedSamples(const TriangleMesh& mesh, SurfaceSamples& samples, float d,
                                  int num_threads = 0);
/// `iterations` passes of normal averaging over the samples: each normal becomes the normalised
/// sum of the normals of the samples within `radius` (itself included). Normals whose sum
/// vanishes are kept.
void averageSampleNormals(OrientedPoints& samples, float radius, int iterations, int num_threads);

/// Uniform samples of a point cloud with normals at spacing d: points are visited in a seeded
/// random order and kept when no kept point lies within d (Poisson-disk), then each kept normal
/// is the average of the input normals within d (oriented like the kept one). Non-finite
/// points or normals are skipped.
SurfaceSamples sampleCloud(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<Eigen::Vector3f>& normals, float d,
                           std::uint64_t seed);

/// Spin images (Johnson layout) of samples[indices[i]] over all `samples`, as fine (row-major
/// W×W) and, when coarse_level > 0, coarse (level-L block means) image matrices. `kept`
/// receives the indices whose image is valid (rows of the matrices, in order). ctx.num_threads
/// threads; false with cancelledReason() in `error` when ctx.cancel is set.
bool computeSampleImages(const OrientedPoints& samples, const std::vector<int>& indices,
                         const PipelineParams& params, float d, ImageMatrix& fine,
                         ImageMatrix& coarse, std::vector<int>& kept, std::string* error,
                         const ExecutionContext& ctx = ExecutionContext());

/// For a single-view scan whose file gives no sensor position (e.g. a PLY of points): the unit
/// direction toward the sensor, from unoriented normals (any sign). The axis is the principal
/// direction of the normals (a scan sees surfaces facing it); of its two senses, the one that
/// makes the normals spread apart between neighbouring points (outward normals of the outside of
/// things, which is what a scan sees). Zero when there are fewer than 3 finite normals. A
/// heuristic for object scans: a scan from inside a concave room would fool it, so give the
/// sensor position when the format has one (PCD VIEWPOINT, PTX, E57).
Eigen::Vector3f estimateViewDirection(const std::vector<Eigen::Vector3f>& points,
                                      const std::vector<Eigen::Vector3f>& normals);

/// The scene samples that get a spin image: a random `scene_image_fraction` of 0..scene_size-1
/// (at least one when scene_size > 0) drawn with ctx.seed, sorted.
std::vector<int> sceneImageIndices(std::size_t scene_size, const PipelineParams& params,
                                   const ExecutionContext& ctx);

/// Comparison matrices from stored spin images (`count` descriptors of width² values each,
/// Haar MRR when `mrr`, else plain row-major images, as SpinImageMRR writes them): row r of
/// `fine` is the plain image of descriptor `rows[r]`, row r of `coarse` its level-`coarse_level`
/// block means (coarse_level 0: `coarse` is left with one zero column). Descriptors with a
/// non-finite value, without any weight, or flat (more than `max_planar_fraction` of the weight
/// in the three middle rows: a point in a plane, see PipelineParams) are skipped. False with
/// `error` when width is not a power of two or coarse_level leaves less than a 2×2 image.
/// `num_threads` (0 = all cores) OpenMP threads; the result does not depend on it.
bool comparisonImages(const float* descriptors, std::size_t count, int width, bool mrr,
                      int coarse_level, float max_planar_fraction, ImageMatrix& fine,
                      ImageMatrix& coarse, std::vector<int>& rows, std::string* error = nullptr,
                      int num_threads = 0);

/// Recognition from samples (both already at interval d): the stages of stages.h from the spin
/// images on (the guards of resolveParameters(), spin images, matchModel(); no refinement).
/// `result` holds the samples given.
/// `scene_image_candidates` (optional, ascending sample indices): the scene samples that may get
/// a spin image (e.g. those the planar filter kept); the seeded fraction is drawn from them.
/// `ctx`: threads, seed, memory budget, cancel flag and progress of the run.
PipelineResult recognizeSamples(SurfaceSamples model, SurfaceSamples scene, float d,
                                const PipelineParams& params,
                                const ExecutionContext& ctx = ExecutionContext(),
                                const std::vector<int>* scene_image_candidates = nullptr);

/// The §4.5 filter for the pipeline: the scene samples (indices) outside planar regions of
/// `scene_mesh` larger than `model_mesh`'s largest, with the removed fraction and a note when it
/// passed everything. `scene_samples` must come from `scene_mesh` (sampleMesh()).
std::vector<int> planarFilterCandidates(const TriangleMesh& scene_mesh,
                                        const SurfaceSamples& scene_samples,
                                        const TriangleMesh& model_mesh, double* removed_fraction,
                                        std::string* note, int num_threads = 0,
                                        int averaging_iterations = 5);

}  // namespace pcl_spinrec
