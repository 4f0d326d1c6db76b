#pragma once
/// \file mesh_builder.h
/// Building blocks for closed, outward-oriented procedural meshes: planar 2D meshes (star-shaped
/// polygons, rectangles, rectangles with a round hole) welded together and extruded into prisms.
/// std + Eigen only. Lengths are in the caller's unit (the procedural models use metres).

#include <Eigen/Core>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// A planar triangle mesh in the z = 0 plane, triangles counter-clockwise seen from +z.
struct PlanarMesh {
  std::vector<Eigen::Vector3f> vertices;  ///< z is 0
  std::vector<Eigen::Vector3i> triangles;
};

/// Star-shaped polygon (counter-clockwise, every boundary point visible from `center`) meshed
/// with concentric rings; boundary edges are split to at most `spacing`. Returns an empty mesh if
/// some triangle would be inverted (the polygon is not star-shaped about `center`).
PlanarMesh starPolygonMesh(const std::vector<Eigen::Vector2f>& polygon,
                           const Eigen::Vector2f& center, float spacing);

/// Axis-aligned rectangle [lo, hi] as a regular grid with cells of at most `spacing`.
PlanarMesh rectangleMesh(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float spacing);

/// Rectangle [lo, hi] with a round hole of `hole_radius` at its centre. Its border is sampled
/// exactly like rectangleMesh() with the same bounds, so the two weld edge to edge.
PlanarMesh rectangleWithHoleMesh(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi,
                                 float hole_radius, float spacing);

/// Appends `part` to `into` and merges vertices closer than `tolerance` (shared borders).
void weldInto(PlanarMesh& into, const PlanarMesh& part, float tolerance = 1e-6f);

/// Prism of the planar mesh from z0 to z1 (z1 > z0): top and bottom copies plus side walls along
/// the boundary (outer border and holes), walls split into layers of at most `spacing`. Closed
/// and outward-oriented when the planar mesh is a manifold disc with holes.
TriangleMesh extrudePlanarMesh(const PlanarMesh& planar, float z0, float z1, float spacing);

/// The mesh with every vertex mapped by the rigid (or mirror-free) transform T.
TriangleMesh transformedMesh(const TriangleMesh& mesh, const Eigen::Matrix4f& T);

/// All parts in one mesh, one connected component each.
TriangleMesh concatenateMeshes(const std::vector<TriangleMesh>& parts);

/// Box of `size`, centred on the z axis, standing on z = 0.
TriangleMesh makeBox(const Eigen::Vector3f& size, float spacing);

/// Cylinder of `radius` and `height` around the z axis, standing on z = 0.
TriangleMesh makeCylinder(float radius, float height, float spacing);

/// Rigid transform from a translation and roll-pitch-yaw angles (radians, applied x, then y, then
/// z: R = Rz(yaw) * Ry(pitch) * Rx(roll)).
Eigen::Matrix4f poseFromXyzRpy(const Eigen::Vector3f& xyz, const Eigen::Vector3f& rpy);

}  // namespace pcl_spinrec
