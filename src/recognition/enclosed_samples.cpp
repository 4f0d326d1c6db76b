// Samples of a multi-part model that lie inside another part (see pipeline.h,
// removeEnclosedSamples()).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec {
namespace {

/// The triangles of one closed part projected along one axis, bucketed in a 2D grid of their
/// projected bounding boxes; counts the crossings of an axis-parallel ray.
class AxisRayCounter {
 public:
  /// `lo`, `hi`: the part's bounding box.
  AxisRayCounter(const TriangleMesh& mesh, const std::vector<int>& triangles, int axis,
                 const Eigen::Vector3f& lo, const Eigen::Vector3f& hi)
      : mesh_(&mesh), u_((axis + 1) % 3), v_((axis + 2) % 3), w_(axis), lo_(lo[u_], lo[v_]) {
    // About as many cells as triangles, at most 256 a side.
    const Eigen::Vector2f extent =
        (Eigen::Vector2f(hi[u_], hi[v_]) - lo_).cwiseMax(Eigen::Vector2f::Constant(1e-12f));
    const float cells = std::clamp(std::sqrt(float(triangles.size())), 1.f, 256.f);
    cell_ = std::max(extent.x(), extent.y()) / cells;
    nu_ = std::max(1, int(std::ceil(extent.x() / cell_)));
    nv_ = std::max(1, int(std::ceil(extent.y() / cell_)));
    buckets_.resize(std::size_t(nu_) * nv_);
    for (int t : triangles) {
      Eigen::Vector2f a = Eigen::Vector2f::Constant(std::numeric_limits<float>::max()), b = -a;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& p = mesh.vertices()[mesh.triangles()[t][k]];
        a = a.cwiseMin(Eigen::Vector2f(p[u_], p[v_]));
        b = b.cwiseMax(Eigen::Vector2f(p[u_], p[v_]));
      }
      const int u0 = cellU(a.x()), u1 = cellU(b.x()), v0 = cellV(a.y()), v1 = cellV(b.y());
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) buckets_[std::size_t(v) * nu_ + u].push_back(t);
    }
  }

  /// Triangles crossed by the ray from q (inside the part's box) towards +axis.
  int crossings(const Eigen::Vector3f& q) const {
    const float qu = q[u_], qv = q[v_];
    int count = 0;
    for (int t : buckets_[std::size_t(cellV(qv)) * nu_ + cellU(qu)]) {
      const Eigen::Vector3i& f = mesh_->triangles()[t];
      const Eigen::Vector3f& a = mesh_->vertices()[f[0]];
      const Eigen::Vector3f& b = mesh_->vertices()[f[1]];
      const Eigen::Vector3f& c = mesh_->vertices()[f[2]];
      // Barycentric coordinates of (qu, qv) in the projected triangle.
      const float e0 = edge(b, c, qu, qv), e1 = edge(c, a, qu, qv), e2 = edge(a, b, qu, qv);
      const float area = e0 + e1 + e2;
      if (area == 0.f) continue;  // seen edge-on
      const bool inside = area > 0.f ? (e0 >= 0.f && e1 >= 0.f && e2 >= 0.f)
                                     : (e0 <= 0.f && e1 <= 0.f && e2 <= 0.f);
      if (!inside) continue;
      const float w = (e0 * a[w_] + e1 * b[w_] + e2 * c[w_]) / area;
      if (w > q[w_]) ++count;
    }
    return count;
  }

 private:
  float edge(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float qu, float qv) const {
    return (b[u_] - a[u_]) * (qv - a[v_]) - (b[v_] - a[v_]) * (qu - a[u_]);
  }
  int cellU(float x) const { return std::clamp(int((x - lo_.x()) / cell_), 0, nu_ - 1); }
  int cellV(float y) const { return std::clamp(int((y - lo_.y()) / cell_), 0, nv_ - 1); }

  const TriangleMesh* mesh_;
  int u_, v_, w_;
  Eigen::Vector2f lo_;
  float cell_ = 1.f;
  int nu_ = 1, nv_ = 1;
  std::vector<std::vector<int>> buckets_;
};

struct ClosedPart {
  int component = -1;
  Eigen::Vector3f lo, hi;
  std::vector<AxisRayCounter> rays;  // along x, y, z

  /// Inside by the parity of the crossings of three axis rays (two of three odd: one ray
  /// grazing an edge or a vertex may count a crossing twice).
  bool contains(const Eigen::Vector3f& q) const {
    if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) return false;
    int odd = 0;
    for (const auto& r : rays) odd += r.crossings(q) % 2;
    return odd >= 2;
  }
};

}  // namespace

std::size_t removeEnclosedSamples(const TriangleMesh& mesh, SurfaceSamples& samples, float d,
                                  int num_threads) {
  if (mesh.numComponents() < 2 || !(d > 0.f) || samples.triangles.size() != samples.size())
    return 0;
  const std::vector<int>& component_of = mesh.triangleComponents();
  std::vector<std::vector<int>> triangles_of(static_cast<std::size_t>(mesh.numComponents()));
  for (std::size_t t = 0; t < mesh.numTriangles(); ++t)
    triangles_of[static_cast<std::size_t>(component_of[t])].push_back(static_cast<int>(t));
  std::vector<ClosedPart> parts;
  for (int c = 0; c < mesh.numComponents(); ++c) {
    if (!mesh.isComponentClosed(c) || triangles_of[c].size() < 4) continue;
    ClosedPart part;
    part.component = c;
    part.lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    part.hi = -part.lo;
    for (int t : triangles_of[c])
      for (int k = 0; k < 3; ++k) {
        part.lo = part.lo.cwiseMin(mesh.vertices()[mesh.triangles()[t][k]]);
        part.hi = part.hi.cwiseMax(mesh.vertices()[mesh.triangles()[t][k]]);
      }
    for (int axis = 0; axis < 3; ++axis)
      part.rays.emplace_back(mesh, triangles_of[c], axis, part.lo, part.hi);
    parts.push_back(std::move(part));
  }
  if (parts.empty()) return 0;

  // A sample is tested a quarter of d outside its own surface (along its triangle's normal): a face
  // pressed against another part's face (a step standing on a plate) then tests inside that part,
  // while two parts' faces flush side by side test outside both.
  const float offset = 0.25f * d;
  const auto n = static_cast<std::int64_t>(samples.size());
  std::vector<char> enclosed(samples.size(), 0);
#pragma omp parallel for schedule(dynamic, 256) \
    num_threads(num_threads > 0 ? num_threads : omp_get_max_threads())
  for (std::int64_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int t = samples.triangles[k];
    if (t < 0 || static_cast<std::size_t>(t) >= component_of.size()) continue;
    const int own = component_of[static_cast<std::size_t>(t)];
    // The side is the sample's own triangle's (the samples' interpolated normals are not: the
    // resampler welds the coincident vertices of touching parts, so at a contact one part's
    // vertex normals stand for both).
    Eigen::Vector3f side = mesh.faceNormal(t);
    if (mesh.hasNormals()) {
      const Eigen::Vector3i& f = mesh.triangles()[static_cast<std::size_t>(t)];
      const Eigen::Vector3f vertex_side =
          mesh.normals()[f[0]] + mesh.normals()[f[1]] + mesh.normals()[f[2]];
      if (side.dot(vertex_side) < 0.f) side = -side;
    }
    const Eigen::Vector3f q = samples.points[k] + offset * side;
    for (const auto& part : parts)
      if (part.component != own && part.contains(q)) {
        enclosed[k] = 1;
        break;
      }
  }
  std::size_t kept = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (enclosed[k]) continue;
    samples.points[kept] = samples.points[k];
    samples.normals[kept] = samples.normals[k];
    samples.triangles[kept] = samples.triangles[k];
    ++kept;
  }
  const std::size_t removed = samples.size() - kept;
  samples.points.resize(kept);
  samples.normals.resize(kept);
  samples.triangles.resize(kept);
  return removed;
}

}  // namespace pcl_spinrec
