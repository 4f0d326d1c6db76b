#pragma once
// Private to the fast_marching stage: equidistant lines t = n·d of an arrival-time field and
// samples every d of arc length along them (paper §4.3).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::detail {

/// Samples of one connected component.
struct ComponentSamples {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<int> triangles;
  std::size_t iso_lines = 0;
};

/// Unit normal at `p` inside triangle t: barycentric blend of the vertex normals (§4.3), the
/// face normal when the blend vanishes.
Eigen::Vector3f interpolateNormal(const TriangleMesh& mesh,
                                  const std::vector<Eigen::Vector3f>& vertex_normals, int t,
                                  const Eigen::Vector3f& p);

/// Traces the iso-lines of one component. The per-triangle scratch arrays are shared between
/// components (each writes only its own triangles), so memory stays O(V + T + samples).
class IsoLineSampler {
 public:
  IsoLineSampler(const TriangleMesh& mesh, const std::vector<double>& times,
                 const std::vector<Eigen::Vector3f>& vertex_normals,
                 const std::vector<std::uint8_t>& usable_triangles, double interval,
                 std::vector<std::int64_t>& visit_base);

  /// Samples the iso-lines crossing the given triangles (one component) into `out`.
  void sample(const std::vector<int>& triangles, ComponentSamples& out);

 private:
  bool levelRange(int t, long& lo, long& hi) const;
  bool crossingEdges(int t, long n, int& k0, int& k1) const;
  Eigen::Vector3f crossingPoint(int t, int k, long n) const;
  bool takeSegment(int t, long n);
  void trace(int t0, long n, std::vector<Eigen::Vector3f>& points, std::vector<int>& tris,
             bool& closed);
  void walk(int from, int exit_edge, long n, int stop_at, std::vector<Eigen::Vector3f>& points,
            std::vector<int>& tris, bool& closed);
  void samplePolyline(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& tris,
                      bool closed, ComponentSamples& out);

  const TriangleMesh& mesh_;
  const std::vector<double>& times_;
  const std::vector<Eigen::Vector3f>& normals_;
  const std::vector<std::uint8_t>& usable_;
  double interval_;
  std::vector<std::int64_t>& visit_base_;
  std::vector<std::uint8_t> visited_;  // one flag per (triangle, level) segment of the component
  double carry_ = 0.0;                 // arc length to the next sample on open lines
};

}  // namespace pcl_spinrec::detail
