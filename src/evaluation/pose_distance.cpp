#include "evaluation/pose_distance.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec::evaluation {

struct PoseDistance::Nearest {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

namespace {

Eigen::Vector3f moved(const Eigen::Matrix4f& T, const Eigen::Vector3f& p) {
  return T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
}

}  // namespace

PoseDistance::PoseDistance(std::vector<Eigen::Vector3f> model_points, const Eigen::Matrix4f& T_true)
    : points_(std::move(model_points)), T_true_(T_true), nearest_(new Nearest) {
  if (points_.empty()) return;
  pcl::PointCloud<pcl::PointXYZ>::Ptr posed(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : points_) {
    const Eigen::Vector3f q = moved(T_true_, p);
    posed->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  nearest_->tree.setInputCloud(posed);
}

PoseDistance::~PoseDistance() = default;
PoseDistance::PoseDistance(PoseDistance&&) noexcept = default;
PoseDistance& PoseDistance::operator=(PoseDistance&&) noexcept = default;

double PoseDistance::add(const Eigen::Matrix4f& T) const {
  if (points_.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& p : points_) sum += (moved(T, p) - moved(T_true_, p)).norm();
  return sum / static_cast<double>(points_.size());
}

double PoseDistance::adds(const Eigen::Matrix4f& T) const {
  if (points_.empty()) return 0.0;
  double sum = 0.0;
  pcl::Indices k(1);
  std::vector<float> d2(1);
  for (const auto& p : points_) {
    const Eigen::Vector3f q = moved(T, p);
    nearest_->tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, k, d2);
    sum += std::sqrt(static_cast<double>(d2[0]));
  }
  return sum / static_cast<double>(points_.size());
}

std::vector<Eigen::Vector3f> addsSurfacePoints(const TriangleMesh& mesh, int num_threads) {
  const float extent = boundingExtent(mesh.vertices()).norm();
  std::string why;
  const SurfaceSamples s = sampleMesh(mesh, extent / 60.f, 0, num_threads, &why);
  return s.points.empty() ? mesh.vertices() : s.points;
}

double diameterOf(const std::vector<Eigen::Vector3f>& points) {
  double d2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j)
      d2 = std::max(d2, static_cast<double>((points[i] - points[j]).squaredNorm()));
  return std::sqrt(d2);
}

Poses modelSymmetries(const TriangleMesh& mesh) {
  const float spacing = boundingExtent(mesh.vertices()).norm() / 150.f;
  return findModelSymmetries(mesh, spacing, spacing);
}

}  // namespace pcl_spinrec::evaluation
