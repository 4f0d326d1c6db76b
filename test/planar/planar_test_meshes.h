#pragma once
// Procedural meshes for the planar-region tests (std + Eigen only).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::test {

/// Vertices and triangles before they become a TriangleMesh.
struct Soup {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;

  /// Appends a (nu x nv)-cell grid spanning origin + [0,1]·u + [0,1]·v, counter-clockwise seen
  /// from u × v.
  void addGrid(const Eigen::Vector3f& origin, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
               int nu, int nv) {
    const int base = static_cast<int>(vertices.size());
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i)
        vertices.push_back(origin + u * (static_cast<float>(i) / static_cast<float>(nu)) +
                           v * (static_cast<float>(j) / static_cast<float>(nv)));
    auto id = [&](int i, int j) { return base + j * (nu + 1) + i; };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      }
  }

  /// Appends the six faces of an axis-aligned box [lo, lo + size], outward, `cells` cells along
  /// each edge. The faces are separate grids: weld() joins them at the edges.
  void addBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& size, int cells) {
    const Eigen::Vector3f x(size.x(), 0.f, 0.f), y(0.f, size.y(), 0.f), z(0.f, 0.f, size.z());
    addGrid(lo, y, x, cells, cells);      // bottom, -z
    addGrid(lo + z, x, y, cells, cells);  // top, +z
    addGrid(lo, x, z, cells, cells);      // front, -y
    addGrid(lo + y, z, x, cells, cells);  // back, +y
    addGrid(lo, z, y, cells, cells);      // left, -x
    addGrid(lo + x, y, z, cells, cells);  // right, +x
  }

  TriangleMesh mesh() const { return TriangleMesh(vertices, triangles); }

  /// Merges coincident vertices (a watertight box instead of six loose faces).
  TriangleMesh weldedMesh() const {
    std::vector<Eigen::Vector3f> v = vertices;
    std::vector<Eigen::Vector3i> t = triangles;
    mergeCoincidentVertices(v, t, 1e-6f);
    return TriangleMesh(std::move(v), std::move(t));
  }
};

// A box on a large floor in front of a wall; the model is the box (paper Fig. 8 in miniature).
struct BoxScene {
  TriangleMesh scene;
  TriangleMesh model;
  int box_first_triangle = 0;  // scene triangles from here on are the box's
};

inline BoxScene makeBoxScene() {
  BoxScene out;
  const Eigen::Vector3f lo(1.8f, 1.8f, 0.f), size(0.4f, 0.3f, 0.5f);
  Soup model;
  model.addBox(lo, size, 8);
  out.model = model.weldedMesh();
  Soup scene;
  scene.addGrid(Eigen::Vector3f::Zero(), Eigen::Vector3f(4.f, 0.f, 0.f),
                Eigen::Vector3f(0.f, 4.f, 0.f), 40, 40);  // floor z = 0, 16 m²
  scene.addGrid(Eigen::Vector3f(0.f, 4.f, 0.f), Eigen::Vector3f(4.f, 0.f, 0.f),
                Eigen::Vector3f(0.f, 0.f, 2.5f), 40, 25);  // wall y = 4, facing -y, 10 m²
  out.box_first_triangle = static_cast<int>(scene.triangles.size());
  const int base = static_cast<int>(scene.vertices.size());
  scene.vertices.insert(scene.vertices.end(), out.model.vertices().begin(),
                        out.model.vertices().end());
  for (const Eigen::Vector3i& t : out.model.triangles())
    scene.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  out.scene = scene.mesh();
  return out;
}

}  // namespace pcl_spinrec::test
