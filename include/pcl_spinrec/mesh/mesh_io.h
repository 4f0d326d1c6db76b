#pragma once
/// \file mesh_io.h
/// Loading meshes and clouds into TriangleMesh; conversions to and from pcl::PolygonMesh.

#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// TriangleMesh -> pcl::PolygonMesh (vertices as PointNormal when the mesh has normals).
pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh);

}  // namespace pcl_spinrec
