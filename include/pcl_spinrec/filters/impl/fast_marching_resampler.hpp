#pragma once

#include <pcl/point_types.h>

#include <string>
#include <utility>

#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/mesh/mesh_conversions.h"

namespace pcl_spinrec {

template <typename PointT>
void FastMarchingResampler<PointT>::setInputMesh(const std::shared_ptr<const TriangleMesh>& mesh) {
  mesh_ = mesh;
  // pcl::Filter::filter() refuses to run without an input cloud; the mesh is the real input.
  auto placeholder = std::make_shared<PointCloud>();
  if (this->input_) placeholder->header = this->input_->header;
  this->setInputCloud(placeholder);
}

template <typename PointT>
void FastMarchingResampler<PointT>::setInputMesh(const pcl::PolygonMesh& mesh) {
  setInputMesh(std::make_shared<const TriangleMesh>(fromPolygonMesh(mesh)));
  auto placeholder = std::make_shared<PointCloud>();
  placeholder->header = mesh.header;
  this->setInputCloud(placeholder);
}

template <typename PointT>
void FastMarchingResampler<PointT>::applyFilter(PointCloud& output) {
  const char* name = "[pcl_spinrec::FastMarchingResampler::applyFilter]";
  output.clear();
  output.width = output.height = 0;
  output.is_dense = true;
  sample_triangles_.clear();
  last_ = ResampleResult();
  std::string why;
  if (!mesh_) {
    PCL_ERROR("%s no input mesh; call setInputMesh() first\n", name);
    return;
  }
  if (!params_.validate(&why) || !context_.validate(&why)) {
    PCL_ERROR("%s %s\n", name, why.c_str());
    return;
  }
  ResampleResult result = resampleMesh(*mesh_, params_, context_);
  if (!result.ok) {
    PCL_ERROR("%s %s\n", name, result.error.c_str());
    return;
  }
  for (const std::string& warning : result.warnings) PCL_WARN("%s %s\n", name, warning.c_str());

  output.resize(result.points.size());
  for (std::size_t i = 0; i < result.points.size(); ++i) {
    PointT& p = output[i];
    p.getVector3fMap() = result.points[i];
    if constexpr (pcl::traits::has_normal_v<PointT>) p.getNormalVector3fMap() = result.normals[i];
    if constexpr (pcl::traits::has_curvature_v<PointT>) p.curvature = 0.f;
  }
  output.width = static_cast<std::uint32_t>(output.size());
  output.height = 1;
  output.is_dense = true;
  sample_triangles_ = std::move(result.triangles);
  result.points.clear();
  result.normals.clear();
  result.triangles.clear();
  last_ = std::move(result);
}

}  // namespace pcl_spinrec
