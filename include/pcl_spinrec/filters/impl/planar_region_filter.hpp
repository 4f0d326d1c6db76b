#pragma once

#include <pcl/console/print.h>

#include <cmath>
#include <string>
#include <utility>

#include "pcl_spinrec/filters/planar_region_filter.h"

namespace pcl_spinrec {

template <typename PointT>
void PlanarRegionFilter<PointT>::setSceneMesh(const std::shared_ptr<const TriangleMesh>& mesh) {
  scene_ = mesh;
  regions_valid_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::setModelMesh(const TriangleMesh& model) {
  model_area_ = modelPlanarArea(model, params_, context_).area;
  area_given_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::setNumberOfSeeds(int seeds) {
  params_.clustering.num_seeds = seeds;
  regions_valid_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::setMergeAngle(float degrees) {
  params_.clustering.merge_angle_deg = degrees;
  regions_valid_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::setMaxIterations(int iterations) {
  params_.clustering.max_iterations = iterations;
  regions_valid_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::setNumberOfThreads(int threads) {
  context_.num_threads = threads;
  regions_valid_ = false;
}

template <typename PointT>
void PlanarRegionFilter<PointT>::passThrough(pcl::Indices& indices) {
  const pcl::Indices& candidates = *this->indices_;
  if (this->negative_) {
    indices.clear();
    if (this->extract_removed_indices_) *this->removed_indices_ = candidates;
  } else {
    indices = candidates;
    this->removed_indices_->clear();
  }
}

template <typename PointT>
void PlanarRegionFilter<PointT>::applyFilter(pcl::Indices& indices) {
  const char* name = "[pcl_spinrec::PlanarRegionFilter::applyFilter]";
  indices.clear();
  this->removed_indices_->clear();
  last_ = PlanarFilterResult();
  const std::size_t num_points = this->input_->size();
  point_regions_.assign(num_points, -1);
  std::string why;
  if (!params_.validate(&why) || !context_.validate(&why)) {
    PCL_ERROR("%s %s; passing all points through\n", name, why.c_str());
    last_.reason = why;
    passThrough(indices);
    return;
  }
  if (!scene_ || scene_->empty()) {
    PCL_WARN(
        "%s no scene mesh: planar regions need triangles (a point-cloud scene cannot be "
        "filtered); passing all points through\n",
        name);
    last_.ok = true;
    last_.reason = "no scene mesh";
    passThrough(indices);
    return;
  }
  if (area_given_ && !(std::isfinite(model_area_) && model_area_ > 0.0)) {
    PCL_ERROR(
        "%s setModelPlanarArea: the area must be finite and > 0, got %g; passing all points "
        "through\n",
        name, model_area_);
    last_.ok = false;
    last_.reason = "invalid model planar area";
    passThrough(indices);
    return;
  }
  if (!(std::isfinite(model_area_) && model_area_ > 0.0)) {
    PCL_WARN(
        "%s no model planar area S_m (call setModelMesh() or setModelPlanarArea() with a "
        "positive area); passing all points through\n",
        name);
    last_.ok = true;
    last_.reason = "no model planar area";
    passThrough(indices);
    return;
  }
  const bool vertex_mode = sample_triangles_.empty();
  if (vertex_mode ? num_points != scene_->numVertices() : sample_triangles_.size() != num_points) {
    PCL_ERROR("%s the input has %zu points but %s %zu; passing all points through\n", name,
              num_points, vertex_mode ? "the scene mesh has" : "setSampleTriangles() gave",
              vertex_mode ? scene_->numVertices() : sample_triangles_.size());
    last_.reason = "input size mismatch";
    passThrough(indices);
    return;
  }
  if (!regions_valid_) {
    regions_ = extractPlanarRegions(*scene_, params_, context_);
    regions_valid_ = regions_.ok;
    for (const std::string& warning : regions_.warnings) PCL_WARN("%s %s\n", name, warning.c_str());
  }

  // Per candidate: the core filter on the candidates' triangles (or on every vertex).
  const pcl::Indices& candidates = *this->indices_;
  std::vector<char> keep(candidates.size(), 1);
  if (vertex_mode) {
    last_ = filterVerticesByPlanarRegions(*scene_, regions_, model_area_);
    std::vector<char> removed_vertex(num_points, 0);
    for (const int v : last_.removed) removed_vertex[v] = 1;
    for (std::size_t i = 0; i < candidates.size(); ++i) keep[i] = !removed_vertex[candidates[i]];
    for (std::size_t v = 0; v < num_points; ++v) {
      for (const int t : scene_->vertexTriangles(static_cast<int>(v))) {
        if (regions_.triangle_regions[t] < 0) continue;
        point_regions_[v] = regions_.triangle_regions[t];
        break;
      }
    }
  } else {
    std::vector<int> triangles(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i)
      triangles[i] = sample_triangles_[candidates[i]];
    last_ = filterSamplesByPlanarRegions(regions_, triangles, model_area_);
    for (const int i : last_.removed) keep[i] = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const int t = triangles[i];
      if (t >= 0 && static_cast<std::size_t>(t) < regions_.triangle_regions.size())
        point_regions_[candidates[i]] = regions_.triangle_regions[t];
    }
  }
  if (!last_.ok) {
    PCL_ERROR("%s %s; passing all points through\n", name, last_.reason.c_str());
    passThrough(indices);
    return;
  }

  indices.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const bool take = this->negative_ ? !keep[i] : static_cast<bool>(keep[i]);
    if (take)
      indices.push_back(candidates[i]);
    else if (this->extract_removed_indices_)
      this->removed_indices_->push_back(candidates[i]);
  }
}

}  // namespace pcl_spinrec
