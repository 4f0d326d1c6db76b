#include "pcl_spinrec/core/symmetry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/recognition.h"

namespace pcl_spinrec {

Poses findModelSymmetries(const TriangleMesh& model, float spacing, float tolerance) {
  Poses out;
  out.push_back(Eigen::Matrix4f::Identity());
  if (!(spacing > 0.f) || !(tolerance > 0.f) || model.empty()) return out;
  ResampleParams rp;
  rp.sampling_interval = spacing;
  const ResampleResult samples = resampleMesh(model, rp);
  if (!samples.ok || samples.points.size() < 10) return out;
  Eigen::Vector3f lo = samples.points.front(), hi = lo;
  for (const auto& p : samples.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f centre = 0.5f * (lo + hi);
  const PointGrid grid(samples.points, std::max(tolerance, spacing));
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Matrix4f S = Eigen::Matrix4f::Identity();
    S.topLeftCorner<3, 3>() =
        Eigen::AngleAxisf(static_cast<float>(M_PI), Eigen::Vector3f::Unit(axis)).toRotationMatrix();
    S.topRightCorner<3, 1>() = centre - S.topLeftCorner<3, 3>() * centre;
    std::size_t near = 0;
    for (const auto& p : samples.points) {
      const Eigen::Vector3f q = S.topLeftCorner<3, 3>() * p + S.topRightCorner<3, 1>();
      near += grid.nearestWithin(q, tolerance) >= 0;
    }
    if (static_cast<double>(near) >= 0.98 * static_cast<double>(samples.points.size()))
      out.push_back(S);
  }
  return out;
}

void symmetricPoseError(const Eigen::Matrix4f& estimate, const Eigen::Matrix4f& truth,
                        const Poses& symmetries, double* rotation_deg, double* translation) {
  double best_r = rotationDifferenceDeg(estimate, truth);
  double best_t = translationDifference(estimate, truth);
  for (const auto& S : symmetries) {
    const Eigen::Matrix4f alt = truth * S;
    const double r = rotationDifferenceDeg(estimate, alt), t = translationDifference(estimate, alt);
    if (r < best_r - 1e-9 || (std::abs(r - best_r) <= 1e-9 && t < best_t)) {
      best_r = r;
      best_t = t;
    }
  }
  if (rotation_deg) *rotation_deg = best_r;
  if (translation) *translation = best_t;
}

}  // namespace pcl_spinrec
