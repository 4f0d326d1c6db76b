#pragma once
/// \file mesh_winding.h
/// Consistent triangle winding: a mesh whose neighbouring triangles disagree on orientation gives
/// vertex normals that cancel, so loading fixes the winding before computing normals.
/// std + Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// What makeWindingConsistent() changed.
struct WindingReport {
  std::size_t triangles_flipped = 0;  ///< triangles whose corner order was reversed
  std::size_t patches = 0;            ///< patches connected across manifold edges
  /// Manifold edges where the two triangles still disagree (non-orientable surface, e.g. a
  /// Möbius strip); 0 on an orientable mesh.
  std::size_t conflicting_edges = 0;
};

/// Makes the winding consistent within each patch of triangles connected across manifold edges
/// (edges with exactly two triangles; non-manifold edges are not crossed). Two triangles agree
/// when they traverse their shared edge in opposite directions. A breadth-first search from each
/// patch's first triangle decides the flips; the patch then keeps whichever orientation the
/// majority of its triangles had in the input, so a mostly consistent file changes little.
WindingReport makeWindingConsistent(std::vector<Eigen::Vector3i>& triangles);

/// Reverses the corner order of every triangle in the components c with flip[c] != 0 and rebuilds
/// the mesh (normals are recomputed when the input had them).
TriangleMesh flipComponents(const TriangleMesh& mesh, const std::vector<char>& flip);

/// Per component, the area-weighted sum of face_normal . (viewpoint - centroid): positive when
/// the component faces the viewpoint on balance.
std::vector<double> componentFacing(const TriangleMesh& mesh, const Eigen::Vector3f& viewpoint);

}  // namespace pcl_spinrec
