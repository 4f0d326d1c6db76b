#pragma once
/// \file mesh_conversions.h
/// TriangleMesh <-> pcl::PolygonMesh and pcl::PointCloud<pcl::PointNormal> + polygons.

#include <pcl/PolygonMesh.h>
#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// TriangleMesh -> pcl::PolygonMesh (vertices as PointNormal when the mesh has normals, else
/// PointXYZ), one 3-vertex polygon per triangle in the same order.
pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh);

/// pcl::PolygonMesh -> TriangleMesh. Polygons with more than three corners are fan-triangulated;
/// the soup is cleaned (cleanTriangleSoup(): non-finite vertices, out-of-range indices,
/// degenerate and duplicate triangles are dropped and counted in *report). Vertex normals come
/// from the cloud's normal_x/y/z fields when every kept vertex has a finite, non-zero one
/// (normalised), else they are computed (area-weighted). Coincident vertices are not merged.
TriangleMesh fromPolygonMesh(const pcl::PolygonMesh& polygon_mesh,
                             MeshCleanReport* report = nullptr);

/// Cloud + polygons -> TriangleMesh, with the same cleaning and normal rule as fromPolygonMesh().
TriangleMesh fromCloudAndPolygons(const pcl::PointCloud<pcl::PointNormal>& cloud,
                                  const std::vector<pcl::Vertices>& polygons,
                                  MeshCleanReport* report = nullptr);

/// Mesh vertices -> cloud (width = numVertices(), height = 1). Normals are copied when the mesh
/// has them, else NaN; curvature is 0. is_dense is false when any coordinate or normal is NaN.
void toCloud(const TriangleMesh& mesh, pcl::PointCloud<pcl::PointNormal>& cloud);

/// The triangles as pcl::Vertices polygons (for fromCloudAndPolygons()'s inverse).
std::vector<pcl::Vertices> toPolygons(const TriangleMesh& mesh);

}  // namespace pcl_spinrec
