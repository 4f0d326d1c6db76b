#pragma once
/// \file mesh_resampling.h
/// Uniform point sampling of a triangle mesh on equidistant geodesic lines (paper §4.3):
/// fast marching from one vertex per connected component, iso-lines at t = n·d, samples every d
/// of arc length along each line, normals interpolated from the vertex normals. std + Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pcl_spinrec/core/execution_context.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Options of resampleMesh().
struct ResampleParams {
  float sampling_interval = 0.f;  ///< d, input units: spacing of the iso-lines and of the
                                  ///< samples along them. Required, finite and > 0.
  /// Samples every component yields at least (a component whose geodesic extent is below d
  /// still gets its source vertex; more come from farthest-point picks among its vertices).
  /// 0 drops such components. Default 1.
  int min_samples_per_component = 1;
  bool unfold_obtuse = true;  ///< see FastMarchingParams::unfold_obtuse
  /// Weld exactly coincident vertices before marching when the mesh has several components (STL
  /// style soups would otherwise fall apart into one component per triangle). Default true.
  bool weld_coincident_vertices = true;

  /// True when the options are usable; otherwise `why` (if given) says what is wrong.
  bool validate(std::string* why = nullptr) const;
};

/// Samples and what was skipped. points[i], normals[i] and triangles[i] belong together.
struct ResampleResult {
  std::vector<Eigen::Vector3f> points;        ///< on the surface (input units)
  std::vector<Eigen::Vector3f> normals;       ///< unit; barycentric blend of the vertex normals
  std::vector<int> triangles;                 ///< index of the triangle each sample lies in
  std::size_t components_processed = 0;       ///< components with at least one usable triangle
  std::size_t components_below_interval = 0;  ///< components whose geodesic extent is < d
  std::size_t skipped_components = 0;         ///< components without a usable triangle
  std::size_t skipped_degenerate = 0;         ///< zero-area triangles (not sampled)
  std::size_t isolated_vertices = 0;          ///< vertices used by no triangle (ignored)
  std::size_t welded_vertices = 0;            ///< coincident vertices welded before marching
  std::size_t iso_lines = 0;                  ///< polylines traced (open and closed)
  double max_geodesic_extent = 0.0;           ///< largest arrival time seen (input units)
  bool ok = false;                            ///< false when the params were invalid
  std::string error;                          ///< why, when !ok
  std::vector<std::string> warnings;          ///< e.g. components smaller than d
};

/// Uniform resampling of `mesh` at interval `params.sampling_interval` (paper §4.3). Uses the
/// mesh's vertex normals when it has them (e.g. after normal averaging, §4.2), else area-weighted
/// vertex normals computed on the side. Expected count ≈ area / d² (one sample per d × d cell
/// of the iso-line grid). Deterministic: the source of each component is its lowest usable
/// vertex, and results do not depend on the thread count. Never throws.
/// `ctx`: ctx.num_threads OpenMP threads over components (0 = OpenMP's default); the memory
/// budget of the samples (ctx.max_memory_bytes): a mesh whose area / d^2 samples would exceed it
/// is refused before marching.
ResampleResult resampleMesh(const TriangleMesh& mesh, const ResampleParams& params,
                            const ExecutionContext& ctx = ExecutionContext());

}  // namespace pcl_spinrec
