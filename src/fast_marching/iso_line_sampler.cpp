#include "iso_line_sampler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace pcl_spinrec::detail {
namespace {

int edgeIndex(const Eigen::Vector3i& tri, int u, int v) {
  for (int k = 0; k < 3; ++k) {
    const int p = tri[k];
    const int q = tri[(k + 1) % 3];
    if ((p == u && q == v) || (p == v && q == u)) return k;
  }
  return -1;
}

}  // namespace

Eigen::Vector3f interpolateNormal(const TriangleMesh& mesh,
                                  const std::vector<Eigen::Vector3f>& vertex_normals, int t,
                                  const Eigen::Vector3f& p) {
  // §4.3: area-coordinate interpolation of the (averaged) vertex normals of the triangle.
  const Eigen::Vector3i& tri = mesh.triangles()[t];
  const Eigen::Vector3d p0 = mesh.vertices()[tri[0]].cast<double>();
  const Eigen::Vector3d e1 = mesh.vertices()[tri[1]].cast<double>() - p0;
  const Eigen::Vector3d e2 = mesh.vertices()[tri[2]].cast<double>() - p0;
  const Eigen::Vector3d q = p.cast<double>() - p0;
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
  const double dq1 = q.dot(e1), dq2 = q.dot(e2);
  const double denom = d11 * d22 - d12 * d12;
  Eigen::Vector3d weights(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
  if (denom > 0.0) {
    weights[1] = std::clamp((d22 * dq1 - d12 * dq2) / denom, 0.0, 1.0);
    weights[2] = std::clamp((d11 * dq2 - d12 * dq1) / denom, 0.0, 1.0 - weights[1]);
    weights[0] = 1.0 - weights[1] - weights[2];
  }
  Eigen::Vector3d blend = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3f& n = vertex_normals[tri[k]];
    if (n.allFinite()) blend += weights[k] * n.cast<double>();
  }
  const double len = blend.norm();
  if (len > 1e-12) return (blend / len).cast<float>();
  return mesh.faceNormal(t);
}

IsoLineSampler::IsoLineSampler(const TriangleMesh& mesh, const std::vector<double>& times,
                               const std::vector<Eigen::Vector3f>& vertex_normals,
                               const std::vector<std::uint8_t>& usable_triangles, double interval,
                               std::vector<std::int64_t>& visit_base)
    : mesh_(mesh),
      times_(times),
      normals_(vertex_normals),
      usable_(usable_triangles),
      interval_(interval),
      visit_base_(visit_base) {}

bool IsoLineSampler::levelRange(int t, long& lo, long& hi) const {
  // A vertex is "above" level L = n·d when its time is >= L; triangle t carries level n when it
  // has corners on both sides: tmin < n·d <= tmax. The strict/loose split makes every crossing
  // lie on exactly two edges even when a level passes through a vertex.
  if (!usable_[t]) return false;
  const Eigen::Vector3i& tri = mesh_.triangles()[t];
  const double t0 = times_[tri[0]], t1 = times_[tri[1]], t2 = times_[tri[2]];
  if (!std::isfinite(t0) || !std::isfinite(t1) || !std::isfinite(t2)) return false;
  const double tmin = std::min({t0, t1, t2});
  const double tmax = std::max({t0, t1, t2});
  // resampleMesh() refuses components this long; the test keeps the conversions below defined.
  if (!(tmax / interval_ < 4e18)) return false;
  lo = std::max(1L, static_cast<long>(std::floor(tmin / interval_)) + 1);
  while (lo > 1 && static_cast<double>(lo - 1) * interval_ > tmin) --lo;
  while (static_cast<double>(lo) * interval_ <= tmin) ++lo;
  hi = static_cast<long>(std::floor(tmax / interval_));
  while (static_cast<double>(hi + 1) * interval_ <= tmax) ++hi;
  while (hi >= lo && static_cast<double>(hi) * interval_ > tmax) --hi;
  return hi >= lo;
}

bool IsoLineSampler::crossingEdges(int t, long n, int& k0, int& k1) const {
  const Eigen::Vector3i& tri = mesh_.triangles()[t];
  const double level = static_cast<double>(n) * interval_;
  int found = 0;
  for (int k = 0; k < 3; ++k) {
    const bool above_p = times_[tri[k]] >= level;
    const bool above_q = times_[tri[(k + 1) % 3]] >= level;
    if (above_p == above_q) continue;
    (found == 0 ? k0 : k1) = k;
    ++found;
  }
  return found == 2;
}

Eigen::Vector3f IsoLineSampler::crossingPoint(int t, int k, long n) const {
  // §4.3: p = α p_i + (1 − α) p_j, α = (n·d − t_j)/(t_i − t_j) with t_j < n·d <= t_i. The ends are
  // ordered by index so both triangles of an edge produce the bit-identical point.
  const Eigen::Vector3i& tri = mesh_.triangles()[t];
  int i = tri[k], j = tri[(k + 1) % 3];
  if (times_[i] < times_[j]) std::swap(i, j);
  const double level = static_cast<double>(n) * interval_;
  const double alpha = (level - times_[j]) / (times_[i] - times_[j]);
  const Eigen::Vector3d p = alpha * mesh_.vertices()[i].cast<double>() +
                            (1.0 - alpha) * mesh_.vertices()[j].cast<double>();
  return p.cast<float>();
}

bool IsoLineSampler::takeSegment(int t, long n) {
  long lo = 0, hi = -1;
  if (!levelRange(t, lo, hi) || n < lo || n > hi) return false;
  auto flag = visited_.begin() + (visit_base_[t] + (n - lo));
  if (*flag) return false;
  *flag = 1;
  return true;
}

void IsoLineSampler::walk(int from, int exit_edge, long n, int stop_at,
                          std::vector<Eigen::Vector3f>& points, std::vector<int>& tris,
                          bool& closed) {
  int previous = from;
  int cur = mesh_.triangleNeighbors(from)[exit_edge];
  while (cur >= 0) {
    if (cur == stop_at) {
      closed = true;
      return;
    }
    const Eigen::Vector3i& prev_tri = mesh_.triangles()[previous];
    const int entry =
        edgeIndex(mesh_.triangles()[cur], prev_tri[exit_edge], prev_tri[(exit_edge + 1) % 3]);
    int k0 = -1, k1 = -1;
    if (entry < 0 || !crossingEdges(cur, n, k0, k1) || (k0 != entry && k1 != entry)) return;
    if (!takeSegment(cur, n)) return;
    exit_edge = k0 == entry ? k1 : k0;
    points.push_back(crossingPoint(cur, exit_edge, n));
    tris.push_back(cur);
    previous = cur;
    cur = mesh_.triangleNeighbors(cur)[exit_edge];
  }
}

void IsoLineSampler::trace(int t0, long n, std::vector<Eigen::Vector3f>& points,
                           std::vector<int>& tris, bool& closed) {
  // Marching triangles: the segment of level n in t0 continues through the neighbour across
  // each of its two crossing edges until the line closes or leaves the usable surface.
  int k0 = -1, k1 = -1;
  points.clear();
  tris.clear();
  closed = false;
  if (!crossingEdges(t0, n, k0, k1)) return;
  points = {crossingPoint(t0, k0, n), crossingPoint(t0, k1, n)};
  tris = {t0};
  walk(t0, k1, n, t0, points, tris, closed);
  if (closed) return;
  std::vector<Eigen::Vector3f> back_points;
  std::vector<int> back_tris;
  bool unused = false;
  walk(t0, k0, n, t0, back_points, back_tris, unused);
  if (back_points.empty()) return;
  std::reverse(back_points.begin(), back_points.end());
  std::reverse(back_tris.begin(), back_tris.end());
  back_points.insert(back_points.end(), points.begin(), points.end());
  back_tris.insert(back_tris.end(), tris.begin(), tris.end());
  points.swap(back_points);
  tris.swap(back_tris);
}

void IsoLineSampler::samplePolyline(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<int>& tris, bool closed,
                                    ComponentSamples& out) {
  // §4.3: samples every d of arc length. On open lines the leftover length carries over to the
  // next line, so the expected count is (total line length)/d ≈ area/d². A closed line gets
  // round(L/d) samples spaced evenly, so the seam leaves no short gap.
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    length += static_cast<double>((points[i + 1] - points[i]).norm());
  double spacing = interval_;
  double next = carry_;
  std::size_t budget = static_cast<std::size_t>(-1);
  if (closed) {
    budget = static_cast<std::size_t>(std::max(1L, std::lround(length / interval_)));
    spacing = length / static_cast<double>(budget);
    next = 0.5 * spacing;
  }
  std::size_t emitted = 0;
  for (std::size_t i = 0; i + 1 < points.size() && emitted < budget; ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d step = points[i + 1].cast<double>() - p;
    const double seg = step.norm();
    while (next <= seg && emitted < budget) {
      const Eigen::Vector3f q = (seg > 0.0 ? p + (next / seg) * step : p).cast<float>();
      out.points.push_back(q);
      out.normals.push_back(interpolateNormal(mesh_, normals_, tris[i], q));
      out.triangles.push_back(tris[i]);
      ++emitted;
      next += spacing;
    }
    next -= seg;
  }
  if (!closed) carry_ = next;
}

void IsoLineSampler::sample(const std::vector<int>& triangles, ComponentSamples& out) {
  std::int64_t total = 0;
  for (int t : triangles) {
    long lo = 0, hi = -1;
    visit_base_[t] = total;
    if (levelRange(t, lo, hi)) total += hi - lo + 1;
  }
  visited_.assign(static_cast<std::size_t>(total), 0);
  carry_ = 0.5 * interval_;
  std::vector<Eigen::Vector3f> points;
  std::vector<int> tris;
  for (int t : triangles) {
    long lo = 0, hi = -1;
    if (!levelRange(t, lo, hi)) continue;
    for (long n = lo; n <= hi; ++n) {
      if (!takeSegment(t, n)) continue;
      bool closed = false;
      trace(t, n, points, tris, closed);
      if (points.size() < 2) continue;
      samplePolyline(points, tris, closed, out);
      ++out.iso_lines;
    }
  }
  visited_.clear();
  visited_.shrink_to_fit();
}

}  // namespace pcl_spinrec::detail
