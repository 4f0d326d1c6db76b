#include "pcl_spinrec/simulation/mesh_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace pcl_spinrec {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

int segmentsFor(float length, float spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-4f)));
}

float signedArea2(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Joins two closed, counter-clockwise rings (inner first) by advancing along whichever ring's
// next point comes first in the shared boundary parameter u in [0, 1).
void zipRings(const std::vector<int>& inner, const std::vector<float>& u_inner,
              const std::vector<int>& outer, const std::vector<float>& u_outer,
              std::vector<Eigen::Vector3i>& triangles) {
  const std::size_t na = inner.size(), nb = outer.size();
  std::size_t i = 0, j = 0;
  while (i < na || j < nb) {
    const float next_a = i < na ? (i + 1 < na ? u_inner[i + 1] : 1.f) : 2.f;
    const float next_b = j < nb ? (j + 1 < nb ? u_outer[j + 1] : 1.f) : 2.f;
    if (next_a <= next_b) {
      triangles.emplace_back(inner[i % na], outer[j % nb], inner[(i + 1) % na]);
      ++i;
    } else {
      triangles.emplace_back(inner[i % na], outer[j % nb], outer[(j + 1) % nb]);
      ++j;
    }
  }
}

// Points of a rectangle's border, counter-clockwise from corner lo, each side split into the
// same number of segments rectangleMesh() uses.
std::vector<Eigen::Vector2f> rectangleBorder(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi,
                                             float spacing) {
  const int nx = segmentsFor(hi.x() - lo.x(), spacing);
  const int ny = segmentsFor(hi.y() - lo.y(), spacing);
  std::vector<Eigen::Vector2f> border;
  auto lerp = [](float a, float b, int k, int n) { return a + (b - a) * k / n; };
  for (int k = 0; k < nx; ++k) border.emplace_back(lerp(lo.x(), hi.x(), k, nx), lo.y());
  for (int k = 0; k < ny; ++k) border.emplace_back(hi.x(), lerp(lo.y(), hi.y(), k, ny));
  for (int k = 0; k < nx; ++k) border.emplace_back(lerp(hi.x(), lo.x(), k, nx), hi.y());
  for (int k = 0; k < ny; ++k) border.emplace_back(lo.x(), lerp(hi.y(), lo.y(), k, ny));
  return border;
}

}  // namespace

PlanarMesh starPolygonMesh(const std::vector<Eigen::Vector2f>& polygon,
                           const Eigen::Vector2f& center, float spacing) {
  PlanarMesh out;
  if (polygon.size() < 3 || !(spacing > 0.f)) return out;
  // Boundary resampled to <= spacing, with its arc-length parameter u in [0, 1).
  std::vector<Eigen::Vector2f> border;
  std::vector<float> u_border;
  float perimeter = 0.f, max_radius = 0.f;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    perimeter += (polygon[(k + 1) % polygon.size()] - polygon[k]).norm();
    max_radius = std::max(max_radius, (polygon[k] - center).norm());
  }
  float walked = 0.f;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Eigen::Vector2f a = polygon[k], b = polygon[(k + 1) % polygon.size()];
    const float len = (b - a).norm();
    const int n = segmentsFor(len, spacing);
    for (int s = 0; s < n; ++s) {
      border.push_back(a + (b - a) * (static_cast<float>(s) / n));
      u_border.push_back((walked + len * s / n) / perimeter);
    }
    walked += len;
  }
  auto borderAt = [&](float u) {  // point of the resampled border at parameter u
    const auto it = std::upper_bound(u_border.begin(), u_border.end(), u);
    const std::size_t k1 = static_cast<std::size_t>(it - u_border.begin()) % border.size();
    const std::size_t k0 = (k1 + border.size() - 1) % border.size();
    const float u0 = u_border[k0], u1 = k1 == 0 ? 1.f : u_border[k1];
    const float t = u1 > u0 ? (u - u0) / (u1 - u0) : 0.f;
    return Eigen::Vector2f(border[k0] + (border[k1] - border[k0]) * t);
  };

  // Rings at radii fractions l / L; inner rings get proportionally fewer points.
  const int rings = segmentsFor(max_radius, spacing);
  out.vertices.emplace_back(center.x(), center.y(), 0.f);
  std::vector<int> prev = {0};
  std::vector<float> u_prev = {0.f};
  for (int l = 1; l <= rings; ++l) {
    const float s = static_cast<float>(l) / rings;
    std::vector<int> ring;
    std::vector<float> u_ring;
    if (l == rings) {
      u_ring = u_border;
    } else {
      const int n = std::max(3, static_cast<int>(std::lround(border.size() * s)));
      for (int k = 0; k < n; ++k) u_ring.push_back(static_cast<float>(k) / n);
    }
    for (float u : u_ring) {
      const Eigen::Vector2f p =
          l == rings ? border[ring.size()] : Eigen::Vector2f(center + (borderAt(u) - center) * s);
      ring.push_back(static_cast<int>(out.vertices.size()));
      out.vertices.emplace_back(p.x(), p.y(), 0.f);
    }
    if (l == 1) {
      for (std::size_t k = 0; k < ring.size(); ++k)
        out.triangles.emplace_back(0, ring[k], ring[(k + 1) % ring.size()]);
    } else {
      zipRings(prev, u_prev, ring, u_ring, out.triangles);
    }
    prev = std::move(ring);
    u_prev = std::move(u_ring);
  }
  for (const auto& t : out.triangles) {
    if (!(signedArea2(out.vertices[t[0]], out.vertices[t[1]], out.vertices[t[2]]) > 0.f))
      return PlanarMesh{};
  }
  return out;
}

PlanarMesh rectangleMesh(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float spacing) {
  PlanarMesh out;
  const int nx = segmentsFor(hi.x() - lo.x(), spacing);
  const int ny = segmentsFor(hi.y() - lo.y(), spacing);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      out.vertices.emplace_back(lo.x() + (hi.x() - lo.x()) * i / nx,
                                lo.y() + (hi.y() - lo.y()) * j / ny, 0.f);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      out.triangles.emplace_back(a, b, d);
      out.triangles.emplace_back(a, d, c);
    }
  }
  return out;
}

PlanarMesh rectangleWithHoleMesh(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi,
                                 float hole_radius, float spacing) {
  PlanarMesh out;
  const Eigen::Vector2f c = (lo + hi) / 2.f;
  const float half_min = std::min(hi.x() - lo.x(), hi.y() - lo.y()) / 2.f;
  if (!(hole_radius > 0.f && hole_radius < half_min)) return rectangleMesh(lo, hi, spacing);
  const std::vector<Eigen::Vector2f> border = rectangleBorder(lo, hi, spacing);
  const int n = static_cast<int>(border.size());
  // Layers from the circle (l = 0) to the border (l = L), each with one point per border point on
  // the same ray from the centre, so the annulus is a quad strip.
  const int layers = segmentsFor(half_min - hole_radius, spacing);
  for (int l = 0; l <= layers; ++l) {
    const float t = static_cast<float>(l) / layers;
    for (const auto& q : border) {
      const Eigen::Vector2f on_circle = c + (q - c).normalized() * hole_radius;
      const Eigen::Vector2f p = on_circle + (q - on_circle) * t;
      out.vertices.emplace_back(p.x(), p.y(), 0.f);
    }
  }
  for (int l = 0; l < layers; ++l) {
    for (int k = 0; k < n; ++k) {
      const int a = l * n + k, b = l * n + (k + 1) % n, a2 = a + n, b2 = b + n;
      out.triangles.emplace_back(a, a2, b2);
      out.triangles.emplace_back(a, b2, b);
    }
  }
  return out;
}

void weldInto(PlanarMesh& into, const PlanarMesh& part, float tolerance) {
  const int offset = static_cast<int>(into.vertices.size());
  into.vertices.insert(into.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles)
    into.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  mergeCoincidentVertices(into.vertices, into.triangles, tolerance);
}

TriangleMesh extrudePlanarMesh(const PlanarMesh& planar, float z0, float z1, float spacing) {
  const int n = static_cast<int>(planar.vertices.size());
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  for (const auto& v : planar.vertices) vertices.emplace_back(v.x(), v.y(), z1);  // top: [0, n)
  for (const auto& v : planar.vertices) vertices.emplace_back(v.x(), v.y(), z0);  // bottom: [n, 2n)
  for (const auto& t : planar.triangles) {
    triangles.push_back(t);
    triangles.emplace_back(t[0] + n, t[2] + n, t[1] + n);
  }
  // Boundary edges: directed edges whose reverse is not in the mesh. Interior lies on the left.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : planar.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  const int layers = segmentsFor(z1 - z0, spacing);
  std::map<int, std::vector<int>> columns;  // boundary vertex -> its vertices from z0 up to z1
  auto column = [&](int v) -> const std::vector<int>& {
    auto it = columns.find(v);
    if (it != columns.end()) return it->second;
    std::vector<int> col(layers + 1);
    col[0] = v + n;
    col[layers] = v;
    for (int l = 1; l < layers; ++l) {
      col[l] = static_cast<int>(vertices.size());
      vertices.emplace_back(planar.vertices[v].x(), planar.vertices[v].y(),
                            z0 + (z1 - z0) * l / layers);
    }
    return columns.emplace(v, std::move(col)).first->second;
  };
  for (const auto& [edge, count] : directed) {
    if (directed.count({edge.second, edge.first})) continue;
    const std::vector<int> a = column(edge.first);
    const std::vector<int>& b = column(edge.second);
    // Outward normal (dy, -dx) = (b - a) x z: the quad a0 b0 b1 a1 is counter-clockwise outside.
    for (int l = 0; l < layers; ++l) {
      triangles.emplace_back(a[l], b[l], b[l + 1]);
      triangles.emplace_back(a[l], b[l + 1], a[l + 1]);
    }
  }
  return TriangleMesh(std::move(vertices), std::move(triangles));
}

TriangleMesh transformedMesh(const TriangleMesh& mesh, const Eigen::Matrix4f& T) {
  std::vector<Eigen::Vector3f> vertices = mesh.vertices();
  for (auto& v : vertices) v = T.topLeftCorner<3, 3>() * v + T.topRightCorner<3, 1>();
  return TriangleMesh(std::move(vertices), mesh.triangles());
}

TriangleMesh concatenateMeshes(const std::vector<TriangleMesh>& parts) {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  for (const auto& part : parts) {
    const int offset = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), part.vertices().begin(), part.vertices().end());
    for (const auto& t : part.triangles())
      triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  }
  return TriangleMesh(std::move(vertices), std::move(triangles));
}

TriangleMesh makeBox(const Eigen::Vector3f& size, float spacing) {
  const Eigen::Vector2f half = size.head<2>() / 2.f;
  return extrudePlanarMesh(rectangleMesh(-half, half, spacing), 0.f, size.z(), spacing);
}

TriangleMesh makeCylinder(float radius, float height, float spacing) {
  const int n = std::max(12, segmentsFor(kTwoPi * radius, spacing));
  std::vector<Eigen::Vector2f> polygon;
  for (int k = 0; k < n; ++k)
    polygon.emplace_back(radius * std::cos(kTwoPi * k / n), radius * std::sin(kTwoPi * k / n));
  return extrudePlanarMesh(starPolygonMesh(polygon, Eigen::Vector2f::Zero(), spacing), 0.f, height,
                           spacing);
}

Eigen::Matrix4f poseFromXyzRpy(const Eigen::Vector3f& xyz, const Eigen::Vector3f& rpy) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() = (Eigen::AngleAxisf(rpy.z(), Eigen::Vector3f::UnitZ()) *
                             Eigen::AngleAxisf(rpy.y(), Eigen::Vector3f::UnitY()) *
                             Eigen::AngleAxisf(rpy.x(), Eigen::Vector3f::UnitX()))
                                .toRotationMatrix();
  T.topRightCorner<3, 1>() = xyz;
  return T;
}

}  // namespace pcl_spinrec
