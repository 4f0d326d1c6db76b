#pragma once
/// \file normal_averaging.h
/// pcl::Filter adapter of the normal averaging stage (paper §4.2).

#include <pcl/filters/filter.h>
#include <pcl/search/search.h>

#include <memory>

#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Replaces every normal by the normalised sum of its neighbours' normals, `setIterations(k)`
/// times (paper §4.2). Neighbours are the mesh one-ring when a mesh is given with
/// setInputMesh() (its vertices must be the input cloud's points, in order), else a radius or
/// k-nearest-neighbour search through setSearchMethod() (a KdTree is made when none is set).
/// Positions are untouched; NaN normals stay NaN and are skipped as neighbours.
///
/// PointT must carry xyz and normal_x/y/z (pcl::PointNormal, pcl::PointXYZRGBNormal, ...).
/// The output holds the points selected by setIndices() (all by default); neighbourhoods are
/// searched in the whole input cloud.
template <typename PointT>
class NormalAveraging : public pcl::Filter<PointT> {
 public:
  using Ptr = std::shared_ptr<NormalAveraging<PointT>>;
  using ConstPtr = std::shared_ptr<const NormalAveraging<PointT>>;
  using PointCloud = typename pcl::Filter<PointT>::PointCloud;
  using SearchPtr = typename pcl::search::Search<PointT>::Ptr;

  NormalAveraging() { this->filter_name_ = "NormalAveraging"; }

  /// Number of averaging steps (>= 0; 0 copies the input).
  void setIterations(int iterations) { params_.iterations = iterations; }
  int getIterations() const { return params_.iterations; }
  /// Whether a point's own normal is part of its neighbourhood (default true, see core docs).
  void setIncludeSelf(bool include_self) { params_.include_self = include_self; }
  bool getIncludeSelf() const { return params_.include_self; }

  /// Use the one-rings of this mesh as neighbourhoods (its vertex count must match the input).
  void setInputMesh(const std::shared_ptr<const TriangleMesh>& mesh) { mesh_ = mesh; }
  std::shared_ptr<const TriangleMesh> getInputMesh() const { return mesh_; }

  /// Neighbourhood search when no mesh is set: exactly one of radius (input units) or k.
  void setRadiusSearch(double radius) { radius_ = radius; }
  double getRadiusSearch() const { return radius_; }
  void setKSearch(int k) { k_ = k; }
  int getKSearch() const { return k_; }
  void setSearchMethod(const SearchPtr& tree) { tree_ = tree; }
  SearchPtr getSearchMethod() const { return tree_; }

  /// OpenMP threads (0 = all cores).
  void setNumberOfThreads(int threads) { threads_ = threads; }

 protected:
  void applyFilter(PointCloud& output) override;

 private:
  bool buildGraph(NeighborGraph& graph);

  NormalAveragingParams params_;
  std::shared_ptr<const TriangleMesh> mesh_;
  SearchPtr tree_;
  double radius_ = 0.0;
  int k_ = 0;
  int threads_ = 0;
};

}  // namespace pcl_spinrec

#ifdef PCL_NO_PRECOMPILE
#include "pcl_spinrec/filters/impl/normal_averaging.hpp"
#endif
