#include "pcl_spinrec/mesh/mesh_conversions.h"

#include <pcl/conversions.h>

#include <cmath>
#include <limits>

#include "cloud_fields.h"

namespace pcl_spinrec {
namespace {

// Shared by fromPolygonMesh() and fromCloudAndPolygons(): fan-triangulates, cleans, and keeps
// the given normals when every kept vertex has a usable one.
TriangleMesh buildMesh(std::vector<Eigen::Vector3f> vertices, std::vector<Eigen::Vector3f> normals,
                       const std::vector<pcl::Vertices>& polygons, MeshCleanReport* report) {
  std::vector<Eigen::Vector3i> triangles;
  triangles.reserve(polygons.size());
  std::size_t short_polygons = 0;
  for (const auto& polygon : polygons) {
    const auto& idx = polygon.vertices;
    if (idx.size() < 3) {
      ++short_polygons;
      continue;
    }
    auto narrow = [](pcl::index_t i) {
      return i > std::numeric_limits<int>::max() ? -1 : static_cast<int>(i);
    };
    for (std::size_t k = 1; k + 1 < idx.size(); ++k)
      triangles.emplace_back(narrow(idx[0]), narrow(idx[k]), narrow(idx[k + 1]));
  }
  // cleanTriangleSoup() drops non-finite vertices keeping the order of the others; the normals
  // follow the same selection.
  if (!normals.empty()) {
    std::size_t kept = 0;
    for (std::size_t v = 0; v < vertices.size(); ++v)
      if (vertices[v].allFinite()) normals[kept++] = normals[v];
    normals.resize(kept);
  }
  MeshCleanReport clean = cleanTriangleSoup(vertices, triangles);
  clean.degenerate_triangles += short_polygons;
  if (report) *report = clean;
  TriangleMesh mesh(std::move(vertices), std::move(triangles));
  bool usable = !normals.empty();
  for (auto& n : normals) {
    const float len = n.norm();
    if (!(len > 0.f) || !std::isfinite(len)) {
      usable = false;
      break;
    }
    n /= len;
  }
  if (usable)
    mesh.setNormals(std::move(normals));
  else
    mesh.computeVertexNormals();
  return mesh;
}

}  // namespace

pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh) {
  pcl::PolygonMesh out;
  if (mesh.hasNormals()) {
    pcl::PointCloud<pcl::PointNormal> cloud;
    toCloud(mesh, cloud);
    pcl::toPCLPointCloud2(cloud, out.cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.resize(mesh.numVertices());
    for (std::size_t v = 0; v < mesh.numVertices(); ++v)
      cloud[v].getVector3fMap() = mesh.vertices()[v];
    pcl::toPCLPointCloud2(cloud, out.cloud);
  }
  out.polygons = toPolygons(mesh);
  return out;
}

std::vector<pcl::Vertices> toPolygons(const TriangleMesh& mesh) {
  std::vector<pcl::Vertices> polygons(mesh.numTriangles());
  for (std::size_t t = 0; t < mesh.numTriangles(); ++t) {
    const auto& tri = mesh.triangles()[t];
    polygons[t].vertices = {static_cast<pcl::index_t>(tri[0]), static_cast<pcl::index_t>(tri[1]),
                            static_cast<pcl::index_t>(tri[2])};
  }
  return polygons;
}

TriangleMesh fromPolygonMesh(const pcl::PolygonMesh& polygon_mesh, MeshCleanReport* report) {
  std::vector<float> x, y, z, nx, ny, nz;
  const auto& blob = polygon_mesh.cloud;
  if (!io_detail::readFloatField(blob, "x", x) || !io_detail::readFloatField(blob, "y", y) ||
      !io_detail::readFloatField(blob, "z", z)) {
    if (report) *report = MeshCleanReport{};
    return TriangleMesh();
  }
  std::vector<Eigen::Vector3f> vertices(x.size()), normals;
  for (std::size_t i = 0; i < x.size(); ++i) vertices[i] = Eigen::Vector3f(x[i], y[i], z[i]);
  if (io_detail::readFloatField(blob, "normal_x", nx) &&
      io_detail::readFloatField(blob, "normal_y", ny) &&
      io_detail::readFloatField(blob, "normal_z", nz)) {
    normals.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) normals[i] = Eigen::Vector3f(nx[i], ny[i], nz[i]);
  }
  return buildMesh(std::move(vertices), std::move(normals), polygon_mesh.polygons, report);
}

TriangleMesh fromCloudAndPolygons(const pcl::PointCloud<pcl::PointNormal>& cloud,
                                  const std::vector<pcl::Vertices>& polygons,
                                  MeshCleanReport* report) {
  std::vector<Eigen::Vector3f> vertices(cloud.size()), normals(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    vertices[i] = cloud[i].getVector3fMap();
    normals[i] = cloud[i].getNormalVector3fMap();
  }
  return buildMesh(std::move(vertices), std::move(normals), polygons, report);
}

void toCloud(const TriangleMesh& mesh, pcl::PointCloud<pcl::PointNormal>& cloud) {
  cloud.clear();
  cloud.resize(mesh.numVertices());  // width = size, height = 1
  const float nan = std::numeric_limits<float>::quiet_NaN();
  bool dense = true;
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    auto& p = cloud[v];
    p.getVector3fMap() = mesh.vertices()[v];
    p.getNormalVector3fMap() =
        mesh.hasNormals() ? mesh.normals()[v] : Eigen::Vector3f::Constant(nan);
    p.curvature = 0.f;
    dense = dense && p.getVector3fMap().allFinite() && p.getNormalVector3fMap().allFinite();
  }
  cloud.is_dense = dense;
}

}  // namespace pcl_spinrec
