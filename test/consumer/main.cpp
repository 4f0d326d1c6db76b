// Built against the install tree by scripts/test.sh: proves find_package(pcl_spinrec) works.
#include <pcl/PolygonMesh.h>

#include <cstdio>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/version.h"

int main() {
  const pcl_spinrec::TriangleMesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  const pcl::PolygonMesh polygon_mesh = pcl_spinrec::toPolygonMesh(mesh);
  if (polygon_mesh.polygons.size() != 1 || mesh.numComponents() != 1) {
    std::fprintf(stderr, "consumer: unexpected mesh conversion result\n");
    return 1;
  }
  std::printf("consumer: pcl_spinrec %s linked; 1 triangle converted\n", pcl_spinrec::version());
  return 0;
}
