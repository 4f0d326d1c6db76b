#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <string>

#include "pcl_spinrec/core/resource_guard.h"
#include "pcl_spinrec/filters/normal_averaging.h"

namespace pcl_spinrec {

template <typename PointT>
bool NormalAveraging<PointT>::buildGraph(NeighborGraph& graph) {
  const auto& cloud = *this->input_;
  if (mesh_) {
    if (mesh_->numVertices() != cloud.size()) {
      PCL_ERROR(
          "[pcl_spinrec::NormalAveraging::applyFilter] the input mesh has %zu vertices but "
          "the input cloud has %zu points; they must be the same points in the same order\n",
          mesh_->numVertices(), cloud.size());
      return false;
    }
    graph = NeighborGraph::fromMesh(*mesh_);
    return true;
  }
  if (!std::isfinite(radius_) || radius_ < 0.0) {
    PCL_ERROR(
        "[pcl_spinrec::NormalAveraging::applyFilter] setRadiusSearch: the radius must be finite "
        "and >= 0, got %g\n",
        radius_);
    return false;
  }
  if (k_ < 0 || (k_ > 0 && static_cast<std::size_t>(k_) >= cloud.size())) {
    PCL_ERROR(
        "[pcl_spinrec::NormalAveraging::applyFilter] setKSearch: k must be in [1, number of "
        "points - 1 = %zu], got %d\n",
        cloud.size() > 0 ? cloud.size() - 1 : 0, k_);
    return false;
  }
  if ((radius_ > 0.0) == (k_ > 0)) {
    PCL_ERROR(
        "[pcl_spinrec::NormalAveraging::applyFilter] set exactly one of setRadiusSearch "
        "(> 0, got %g) or setKSearch (> 0, got %d), or give a mesh with setInputMesh\n",
        radius_, k_);
    return false;
  }
  if (!tree_) tree_.reset(new pcl::search::KdTree<PointT>(false));
  tree_->setInputCloud(this->input_);
  graph.offsets.assign(1, 0);
  graph.indices.clear();
  pcl::Indices neighbors;
  std::vector<float> distances;
  std::vector<int> list;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    list.clear();
    if (pcl::isFinite(cloud[i])) {
      if (radius_ > 0.0)
        tree_->radiusSearch(cloud[i], radius_, neighbors, distances);
      else
        tree_->nearestKSearch(cloud[i], k_ + 1, neighbors, distances);  // +1: the point itself
      for (auto j : neighbors)
        if (static_cast<std::size_t>(j) != i) list.push_back(static_cast<int>(j));
    }
    graph.addNode(list);
  }
  return true;
}

template <typename PointT>
void NormalAveraging<PointT>::applyFilter(PointCloud& output) {
  std::string why;
  NeighborGraph graph;
  if (threads_ < 0 || threads_ > kMaxThreads)
    why = "setNumberOfThreads: num_threads must be in [0, " + std::to_string(kMaxThreads) +
          "], got " + std::to_string(threads_);
  if (!why.empty() || !params_.validate(&why) || !buildGraph(graph)) {
    if (!why.empty()) PCL_ERROR("[pcl_spinrec::NormalAveraging::applyFilter] %s\n", why.c_str());
    output.clear();
    output.width = output.height = 0;
    return;
  }
  const auto& cloud = *this->input_;
  std::vector<Eigen::Vector3f> normals(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) normals[i] = cloud[i].getNormalVector3fMap();
  const NormalAveragingResult averaged = averageNormals(normals, graph, params_, threads_);

  const auto& indices = *this->indices_;
  output.resize(indices.size());
  bool dense = true;
  for (std::size_t i = 0; i < indices.size(); ++i) {
    output[i] = cloud[indices[i]];
    output[i].getNormalVector3fMap() = averaged.normals[indices[i]];
    dense = dense && pcl::isFinite(output[i]) && averaged.normals[indices[i]].allFinite();
  }
  if (indices.size() == cloud.size() && cloud.height > 1) {
    output.width = cloud.width;
    output.height = cloud.height;
  } else {
    output.width = static_cast<std::uint32_t>(indices.size());
    output.height = 1;
  }
  output.is_dense = dense;
}

}  // namespace pcl_spinrec
