#pragma once
// Small procedural meshes shared by the tests (std + Eigen only).

#include <Eigen/Core>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::test {

/// nx x ny vertex grid in the z = 0 plane, spacing h (two triangles per cell).
TriangleMesh makeGridMesh(int nx, int ny, float h);

/// Equilateral triangular lattice in the z = 0 plane, nx x ny vertices, edge h: every interior
/// vertex has exactly 6 neighbours at distance h (its one-ring equals a radius-h neighbourhood).
TriangleMesh makeTriangularLattice(int nx, int ny, float h);

/// Icosphere of the given radius, `subdivisions` times subdivided (20 * 4^s triangles), outward.
TriangleMesh makeIcosphere(float radius, int subdivisions);

}  // namespace pcl_spinrec::test
