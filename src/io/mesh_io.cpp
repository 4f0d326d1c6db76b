#include "pcl_spinrec/mesh/mesh_io.h"

#include <pcl/conversions.h>

namespace pcl_spinrec {

pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh) {
  pcl::PointCloud<pcl::PointNormal> cloud;
  cloud.resize(mesh.numVertices());
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    cloud[v].getVector3fMap() = mesh.vertices()[v];
    if (mesh.hasNormals()) cloud[v].getNormalVector3fMap() = mesh.normals()[v];
  }
  pcl::PolygonMesh out;
  pcl::toPCLPointCloud2(cloud, out.cloud);
  out.polygons.resize(mesh.numTriangles());
  for (std::size_t t = 0; t < mesh.numTriangles(); ++t) {
    const auto& tri = mesh.triangles()[t];
    out.polygons[t].vertices = {static_cast<pcl::index_t>(tri[0]), static_cast<pcl::index_t>(tri[1]),
                                static_cast<pcl::index_t>(tri[2])};
  }
  return out;
}

}  // namespace pcl_spinrec
