#pragma once
/// \file fast_marching_resampler.h
/// pcl::Filter adapter of the uniform mesh resampling stage (paper §4.3).

#include <pcl/PolygonMesh.h>
#include <pcl/filters/filter.h>

#include <memory>
#include <vector>

#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Creates new points (as pcl::VoxelGrid does) spread uniformly over a triangle mesh: fast
/// marching geodesics from one vertex per connected component, equidistant lines t = n·d and
/// samples every d of arc length along them (paper §4.3). Normals are the barycentric blend of
/// the mesh's vertex normals (area-weighted face normals when the mesh has none); each output
/// point's triangle is in getSampleTriangles().
///
/// The mesh is the input: setInputMesh() also sets the filter's input cloud to an empty cloud
/// (it only carries the header into the output), so `filter()` needs no setInputCloud().
/// setIndices() has no effect. PointT must have xyz; normal_x/y/z are written when it has them
/// (curvature is set to 0). The output is unorganized (height 1) and dense.
///
/// Bad input: d <= 0 or non-finite gives PCL_ERROR and an empty output; no mesh gives
/// PCL_ERROR and an empty output; components smaller than d give PCL_WARN and
/// setMinSamplesPerComponent() samples each. Degenerate triangles and isolated vertices are
/// skipped and counted in getLastResult().
template <typename PointT>
class FastMarchingResampler : public pcl::Filter<PointT> {
 public:
  using Ptr = std::shared_ptr<FastMarchingResampler<PointT>>;
  using ConstPtr = std::shared_ptr<const FastMarchingResampler<PointT>>;
  using PointCloud = typename pcl::Filter<PointT>::PointCloud;

  FastMarchingResampler() { this->filter_name_ = "FastMarchingResampler"; }

  /// The mesh to resample (shared, not copied).
  void setInputMesh(const std::shared_ptr<const TriangleMesh>& mesh);
  /// A pcl::PolygonMesh, converted with fromPolygonMesh() (polygons fan-triangulated, invalid
  /// faces dropped; vertex normals from the cloud when it has them).
  void setInputMesh(const pcl::PolygonMesh& mesh);
  std::shared_ptr<const TriangleMesh> getInputMesh() const { return mesh_; }

  /// d, input units: spacing of the equidistant lines and of the samples along them.
  void setSamplingInterval(float d) { params_.sampling_interval = d; }
  float getSamplingInterval() const { return params_.sampling_interval; }
  /// Samples a component smaller than d still yields (default 1; 0 drops such components).
  void setMinSamplesPerComponent(int n) { params_.min_samples_per_component = n; }
  int getMinSamplesPerComponent() const { return params_.min_samples_per_component; }
  /// Unfolding of obtuse triangles in the fast marching (default true; false only to compare).
  void setUnfoldObtuse(bool unfold) { params_.unfold_obtuse = unfold; }
  bool getUnfoldObtuse() const { return params_.unfold_obtuse; }
  /// Weld bit-identical vertices before marching (default true; see ResampleParams).
  void setWeldCoincidentVertices(bool weld) { params_.weld_coincident_vertices = weld; }
  bool getWeldCoincidentVertices() const { return params_.weld_coincident_vertices; }
  /// OpenMP threads over components (0 = OpenMP's default).
  void setNumberOfThreads(int threads) { context_.num_threads = threads; }
  int getNumberOfThreads() const { return context_.num_threads; }

  /// Index (into the input mesh's triangles) of the triangle each output point lies in.
  const std::vector<int>& getSampleTriangles() const { return sample_triangles_; }
  /// Counts of the last filter() call (skipped components, degenerate triangles, warnings...);
  /// its points/normals/triangles are moved out and empty.
  const ResampleResult& getLastResult() const { return last_; }

 protected:
  void applyFilter(PointCloud& output) override;

 private:
  ResampleParams params_;
  ExecutionContext context_;  ///< threads of resampleMesh()
  std::shared_ptr<const TriangleMesh> mesh_;
  std::vector<int> sample_triangles_;
  ResampleResult last_;
};

}  // namespace pcl_spinrec

#ifdef PCL_NO_PRECOMPILE
#include "pcl_spinrec/filters/impl/fast_marching_resampler.hpp"
#endif
