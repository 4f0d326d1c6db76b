#pragma once
/// \file planar_regions.h
/// Planar-region point filtering (paper §4.5): k-means of vertex normals on the unit sphere per
/// connected mesh (Step 2.1-2.5), planar regions as connected triangles whose three vertices share
/// a cluster (Step 3), and the filter that drops scene samples lying in a region larger than the
/// model's largest planar region (S_i > S_m: the object cannot be there). std + Eigen only.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pcl_spinrec/core/execution_context.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// `count` unit vectors spread evenly over the sphere (Fibonacci lattice: equal-area latitude
/// bands, golden-angle longitudes). Deterministic. Empty for count <= 0.
std::vector<Eigen::Vector3f> fibonacciSphere(int count);

/// Options of clusterNormals() (paper §4.5, Step 2).
struct NormalClusteringParams {
  int num_seeds = 80;            ///< Step 2.1: initial clusters (Fibonacci-sphere seeds), >= 1
  float merge_angle_deg = 1.0f;  ///< Step 2.4: t, seeds closer than this (degrees) merge; [0, 180)
  int max_iterations = 200;      ///< bound on the Step 2.2-2.5 loop (>= 1); see converged
  /// The loop runs on at most this many normals of a component, evenly strided in index order
  /// (scan meshes: spread over the grid); afterwards every normal goes to the nearest final seed
  /// once. 0 = all normals (the paper's loop exactly). A 200k-vertex scan component needs ~150
  /// passes; on 32768 normals they cost a seventh.
  int max_cluster_normals = 32768;

  /// True when the options are usable; otherwise `why` (if given) says what is wrong.
  bool validate(std::string* why = nullptr) const;
};

/// Clusters of a set of unit normals.
struct NormalClusters {
  std::vector<int> labels;                  ///< cluster of each normal; -1 for a non-finite one
  std::vector<Eigen::Vector3f> directions;  ///< unit seed vector of each cluster
  std::vector<std::size_t> sizes;           ///< members of each cluster (all > 0)
  int iterations = 0;                       ///< assignment passes run
  bool converged = false;                   ///< assignments stopped changing (Step 2.3)
};

/// k-means of `normals` on the sphere (paper §4.5 Step 2): seeds from fibonacciSphere(); each
/// normal goes to the seed with the largest dot product (Step 2.2); when no assignment changed
/// the loop ends (Step 2.3), else seeds become the normalised means of their members, empty
/// clusters are dropped and seeds closer than merge_angle_deg are merged (Step 2.4) before the
/// next assignment (Step 2.5); see max_cluster_normals for large sets. Assignments use exact
/// bounds on the angles (Hamerly) to skip seeds, so they equal the brute-force loop's.
/// Deterministic and independent of the thread count (ctx.num_threads OpenMP threads of the
/// assignment step; 0 = OpenMP's default). Normals need not be unit length (they are
/// normalised); non-finite or zero ones get label -1. Invalid params or context give an empty
/// result (labels all -1).
NormalClusters clusterNormals(const std::vector<Eigen::Vector3f>& normals,
                              const NormalClusteringParams& params = {},
                              const ExecutionContext& ctx = ExecutionContext());

/// Options of extractPlanarRegions().
struct PlanarRegionParams {
  NormalClusteringParams clustering;  ///< Step 2 (run once per connected mesh, Step 1)

  bool validate(std::string* why = nullptr) const { return clustering.validate(why); }
};

/// Planar regions of a mesh (paper §4.5 Step 1-3). Cluster ids are global over the mesh (the
/// clusters of each connected component are numbered after those of the previous components).
struct PlanarRegions {
  bool ok = false;                                  ///< false: invalid params (see error)
  std::string error;                                ///< why, when !ok
  std::vector<int> vertex_clusters;                 ///< per vertex; -1: no finite normal / isolated
  std::vector<Eigen::Vector3f> cluster_directions;  ///< unit mean normal of each cluster
  std::vector<int> cluster_components;              ///< connected component of each cluster
  std::vector<int> triangle_regions;          ///< per triangle; -1: corners in different clusters
  std::vector<double> region_areas;           ///< S_i (input units squared)
  std::vector<int> region_clusters;           ///< cluster shared by each region's vertices
  std::vector<std::size_t> region_triangles;  ///< triangles in each region
  int max_iterations_used = 0;                ///< most k-means passes any component needed
  std::size_t unconverged_components = 0;     ///< components that hit max_iterations
  std::vector<std::string> warnings;          ///< e.g. unconverged components

  int numClusters() const { return static_cast<int>(cluster_directions.size()); }
  std::size_t numRegions() const { return region_areas.size(); }
  /// The largest region area (input units squared), 0 when there is no region.
  double largestRegionArea() const;
};

/// Planar regions of `mesh` (paper §4.5): Step 1 splits it into connected components
/// (TriangleMesh::vertexComponents()), Step 2 clusters each component's vertex normals
/// (clusterNormals()), Step 3 grows regions over triangles whose three vertices share a cluster,
/// connected across edges. Uses the mesh's vertex normals when it has them (e.g. averaged, §4.2),
/// else area-weighted vertex normals. Deterministic (ctx.num_threads threads of the clustering).
/// Never throws.
PlanarRegions extractPlanarRegions(const TriangleMesh& mesh, const PlanarRegionParams& params = {},
                                   const ExecutionContext& ctx = ExecutionContext());

/// How the model's S_m was found.
struct ModelPlanarArea {
  double area = 0.0;              ///< S_m used by the filter (input units squared)
  double region_area = 0.0;       ///< largest region of extractPlanarRegions() (paper's S_m)
  double flat_patch_area = 0.0;   ///< largest edge-connected patch of coplanar faces
  std::size_t model_regions = 0;  ///< regions found on the model
};

/// S_m of a model: the larger of the paper's largest planar region and the largest patch of
/// edge-connected triangles whose face normals lie within params.clustering.merge_angle_deg of the
/// patch's first triangle. The second term matters for coarse CAD meshes: a box of 12 triangles
/// has corner vertex normals only, so no triangle has three vertices in one cluster and the
/// paper's S_m would be 0 although each face is a plane (nothing smaller than a triangle is
/// "planar", so S_m is at least the largest triangle). Scene regions can only be compared with an
/// S_m that does not underestimate the model's planes. 0 only for a model without triangles.
ModelPlanarArea modelPlanarArea(const TriangleMesh& model, const PlanarRegionParams& params = {},
                                const ExecutionContext& ctx = ExecutionContext());

/// Which scene samples the filter keeps.
struct PlanarFilterResult {
  bool ok = false;                    ///< false: inconsistent input (see reason); everything kept
  bool filtered = false;              ///< false: pass-through (no triangles, S_m = 0, error)
  std::vector<int> kept;              ///< sample indices kept, ascending
  std::vector<int> removed;           ///< sample indices in regions with S_i > S_m, ascending
  double max_region_area = 0.0;       ///< S_m the regions were compared with
  std::size_t removed_regions = 0;    ///< regions with S_i > S_m
  std::size_t untracked_samples = 0;  ///< samples without a triangle (-1), always kept
  double removed_fraction() const;    ///< removed / (kept + removed); 0 when there is no sample
  std::string reason;                 ///< why nothing was filtered, when !filtered
};

/// The §4.5 filter on resampled scene samples: sample i lies in scene triangle
/// `sample_triangles[i]` (ResampleResult::triangles, SurfaceSamples::triangles) and is removed
/// when that triangle belongs to a region of `scene_regions` whose area exceeds
/// `max_region_area` (S_m < S_i). Samples with triangle -1 are kept. Pass-through (everything
/// kept, filtered = false, `reason` says why) when no sample has a triangle (point-cloud scene:
/// regions need a mesh), when S_m <= 0 or non-finite (a model without triangles bounds nothing),
/// or, with ok = false, when a triangle index is outside the regions' mesh.
PlanarFilterResult filterSamplesByPlanarRegions(const PlanarRegions& scene_regions,
                                                const std::vector<int>& sample_triangles,
                                                double max_region_area);

/// Same filter on the mesh vertices themselves: vertex v is removed when one of its triangles
/// belongs to a removed region. `scene` must be the mesh the regions were computed on.
PlanarFilterResult filterVerticesByPlanarRegions(const TriangleMesh& scene,
                                                 const PlanarRegions& scene_regions,
                                                 double max_region_area);

/// Everything in one call: regions of `scene`, S_m of `model` (modelPlanarArea()), the samples
/// to keep. This is what the recognition pipeline calls before spin images are compared.
PlanarFilterResult planarRegionFilter(const TriangleMesh& scene,
                                      const std::vector<int>& sample_triangles,
                                      const TriangleMesh& model,
                                      const PlanarRegionParams& params = {},
                                      const ExecutionContext& ctx = ExecutionContext());

/// An 8-bit RGB colour.
using Rgb = std::array<std::uint8_t, 3>;

/// Colours of a region picture (paper Fig. 8): each region a distinct colour from a fixed
/// palette (by region id), triangles outside any region grey, and when `max_region_area` >= 0
/// the removed regions (S_i > S_m) red. One colour per triangle.
std::vector<Rgb> regionTriangleColors(const PlanarRegions& regions, double max_region_area = -1.0);

/// Writes `mesh` as a binary little-endian PLY with per-face and per-vertex colours of
/// regionTriangleColors() (a vertex takes the colour of its first triangle in a region, else
/// grey). Atomic (temporary file renamed). False with `error` on a size mismatch or I/O error.
bool savePlanarRegionsPLY(const std::string& path, const TriangleMesh& mesh,
                          const PlanarRegions& regions, double max_region_area = -1.0,
                          std::string* error = nullptr);

}  // namespace pcl_spinrec
