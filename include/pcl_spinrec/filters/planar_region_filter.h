#pragma once
/// \file planar_region_filter.h
/// pcl::FilterIndices adapter of the planar-region point filter (paper §4.5).

#include <pcl/filters/filter_indices.h>

#include <limits>
#include <memory>
#include <vector>

#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Removes the scene points that lie in a planar region larger than the model's largest one
/// (paper §4.5: where S_m < S_i the object cannot be, so those points need no spin-image
/// comparison). Regions are connected triangles of the scene mesh whose three vertices share a
/// k-means cluster of vertex normals (80 Fibonacci seeds, seeds closer than 1° merged).
///
/// Inputs: the input cloud (any points on the scene), the scene mesh (setSceneMesh()) and which
/// triangle each input point lies in: setSampleTriangles() with FastMarchingResampler's
/// getSampleTriangles() for resampled scenes; without it, a cloud of exactly the mesh's vertices
/// is filtered vertex-wise (a vertex goes when one of its triangles is in a removed region).
/// S_m comes from setModelMesh() (modelPlanarArea()) or setModelPlanarArea().
///
/// PCL contract: setIndices() restricts the candidates, setNegative(true) returns the removed
/// points instead, getRemovedIndices() (with the constructor's extract_removed_indices = true)
/// gives the complement, setKeepOrganized() works as for every FilterIndices.
///
/// Bad input never throws: without a scene mesh (a point-cloud scene) or without S_m the filter
/// says so with PCL_WARN and passes every point through; a sample-triangle list of the wrong
/// size or naming triangles outside the mesh gives PCL_ERROR and passes everything through.
template <typename PointT>
class PlanarRegionFilter : public pcl::FilterIndices<PointT> {
 public:
  using Ptr = std::shared_ptr<PlanarRegionFilter<PointT>>;
  using ConstPtr = std::shared_ptr<const PlanarRegionFilter<PointT>>;
  using PointCloud = typename pcl::FilterIndices<PointT>::PointCloud;

  explicit PlanarRegionFilter(bool extract_removed_indices = false)
      : pcl::FilterIndices<PointT>(extract_removed_indices) {
    this->filter_name_ = "PlanarRegionFilter";
  }

  /// The scene mesh (shared, not copied). Its vertex normals are used when it has them (e.g.
  /// after NormalAveraging, §4.2); regions are recomputed on the next filter() call.
  void setSceneMesh(const std::shared_ptr<const TriangleMesh>& mesh);
  std::shared_ptr<const TriangleMesh> getSceneMesh() const { return scene_; }
  /// Scene triangle of each input point (-1: none, kept). Empty: the input is the mesh vertices.
  void setSampleTriangles(std::vector<int> triangles) { sample_triangles_ = std::move(triangles); }
  const std::vector<int>& getSampleTriangles() const { return sample_triangles_; }

  /// The model: S_m = modelPlanarArea(model).area, computed here (the model is not kept).
  void setModelMesh(const TriangleMesh& model);
  /// S_m directly (input units squared); regions with a larger area are removed.
  void setModelPlanarArea(double area) {
    model_area_ = area;
    area_given_ = true;
  }
  /// S_m in use (NaN until a model or an area is set).
  double getModelPlanarArea() const { return model_area_; }

  /// Step 2.1: number of seed directions (default 80).
  void setNumberOfSeeds(int seeds);
  int getNumberOfSeeds() const { return params_.clustering.num_seeds; }
  /// Step 2.4: merge angle t in degrees (default 1).
  void setMergeAngle(float degrees);
  float getMergeAngle() const { return params_.clustering.merge_angle_deg; }
  /// Upper bound on the k-means iterations (default 100).
  void setMaxIterations(int iterations);
  int getMaxIterations() const { return params_.clustering.max_iterations; }
  /// OpenMP threads of the clustering (0 = OpenMP's default).
  void setNumberOfThreads(int threads);
  int getNumberOfThreads() const { return context_.num_threads; }
  const PlanarRegionParams& getParams() const { return params_; }

  /// Scene regions of the last filter() call: per-vertex clusters, per-triangle region labels
  /// (-1: none), region areas S_i. Empty before filter() or without a mesh.
  const PlanarRegions& getRegions() const { return regions_; }
  /// Region of input point i in the last filter() call's order (-1: none or unknown).
  const std::vector<int>& getPointRegions() const { return point_regions_; }
  /// Counts and the removed fraction of the last filter() call (over the candidate indices).
  const PlanarFilterResult& getLastResult() const { return last_; }

 protected:
  void applyFilter(pcl::Indices& indices) override;

 private:
  void passThrough(pcl::Indices& indices);

  PlanarRegionParams params_;
  ExecutionContext context_;  ///< threads of the clustering
  std::shared_ptr<const TriangleMesh> scene_;
  std::vector<int> sample_triangles_;
  double model_area_ = std::numeric_limits<double>::quiet_NaN();
  bool area_given_ = false;  ///< setModelPlanarArea() was called (an invalid value is an error)
  PlanarRegions regions_;
  bool regions_valid_ = false;
  std::vector<int> point_regions_;
  PlanarFilterResult last_;
};

}  // namespace pcl_spinrec

#ifdef PCL_NO_PRECOMPILE
#include "pcl_spinrec/filters/impl/planar_region_filter.hpp"
#endif
