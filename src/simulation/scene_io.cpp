// File side of the simulator: loading external model meshes, ground_truth.json, atomic writes.
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_lib_io.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// Object File Format (the CGAL parts): "OFF", counts, vertices, then "n i0 ... i(n-1)" faces.
bool readOff(const std::string& path, std::vector<Eigen::Vector3f>& vertices,
             std::vector<Eigen::Vector3i>& triangles, std::string* why) {
  std::ifstream in(path);
  if (!in) return fail(why, "cannot open model file '" + path + "'");
  std::stringstream clean;  // without comments
  for (std::string line; std::getline(in, line);) clean << line.substr(0, line.find('#')) << '\n';
  std::string magic;
  long nv = 0, nf = 0, ne = 0;
  if (!(clean >> magic) || magic.find("OFF") == std::string::npos || !(clean >> nv >> nf >> ne) ||
      nv < 0 || nf < 0)
    return fail(why, "'" + path + "' is not an OFF file (bad header)");
  vertices.resize(nv);
  for (auto& v : vertices)
    if (!(clean >> v.x() >> v.y() >> v.z())) return fail(why, "'" + path + "': truncated vertices");
  for (long f = 0; f < nf; ++f) {
    int n = 0;
    if (!(clean >> n) || n < 3) return fail(why, "'" + path + "': bad face " + std::to_string(f));
    std::vector<int> ids(n);
    for (int& id : ids)
      if (!(clean >> id)) return fail(why, "'" + path + "': truncated faces");
    for (int k = 1; k + 1 < n; ++k) triangles.emplace_back(ids[0], ids[k], ids[k + 1]);
  }
  return true;
}

bool readWithPcl(const std::string& path, std::vector<Eigen::Vector3f>& vertices,
                 std::vector<Eigen::Vector3i>& triangles, std::string* why) {
  pcl::PolygonMesh mesh;
  if (pcl::io::loadPolygonFile(path, mesh) <= 0 && mesh.polygons.empty())
    return fail(why, "cannot read model file '" + path + "'");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(mesh.cloud, cloud);
  for (const auto& p : cloud.points) vertices.push_back(p.getVector3fMap());
  for (const auto& poly : mesh.polygons)
    for (std::size_t k = 1; k + 1 < poly.vertices.size(); ++k)
      triangles.emplace_back(static_cast<int>(poly.vertices[0]), static_cast<int>(poly.vertices[k]),
                             static_cast<int>(poly.vertices[k + 1]));
  return true;
}

nlohmann::json matrixJson(const Eigen::Matrix4f& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(static_cast<double>(T(r, c)));
    rows.push_back(row);
  }
  return rows;
}

// Writes through `write(tmp_path)` then renames onto `path` (atomic on one file system).
template <typename Writer>
bool writeAtomically(const fs::path& path, Writer write, std::string* why) {
  const fs::path tmp = path.string() + ".partial";
  if (!write(tmp.string())) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    return fail(why, "cannot write '" + path.string() + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return fail(why, "cannot rename '" + tmp.string() + "': " + ec.message());
  return true;
}

bool savePly(const TriangleMesh& mesh, const std::string& path) {
  return pcl::io::savePLYFileBinary(path, toPolygonMesh(mesh)) == 0;
}

}  // namespace

bool loadModelFile(const std::string& path, float scale, TriangleMesh& out, std::string* why) {
  if (!fs::exists(path)) return fail(why, "model file '" + path + "' does not exist");
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const bool ok = ext == ".off" ? readOff(path, vertices, triangles, why)
                                : readWithPcl(path, vertices, triangles, why);
  if (!ok) return false;
  for (auto& v : vertices) v *= scale;
  cleanTriangleSoup(vertices, triangles);
  mergeCoincidentVertices(vertices, triangles, 0.f);
  if (triangles.empty()) return fail(why, "model file '" + path + "' has no valid triangles");
  out = TriangleMesh(std::move(vertices), std::move(triangles));
  return true;
}

std::string groundTruthJson(const SimulatedScene& scene, const SimulationOptions& options) {
  nlohmann::json j;
  j["units"] = "m";
  j["scene"] = scene.name;
  j["seed"] = options.seed;
  j["resolution_factor"] = options.resolution_factor;
  j["noise_sigma"] = scene.scanner.range_noise_sigma;
  j["sensor_origin"] = {scene.sensor_origin.x(), scene.sensor_origin.y(), scene.sensor_origin.z()};
  j["T_scene_scanner"] = matrixJson(scene.T_scene_scanner);
  j["grid"] = {{"width", scene.grid.width},
               {"height", scene.grid.height},
               {"rays", scene.grid.rays},
               {"returns", scene.grid.returns},
               {"misses", scene.grid.misses},
               {"out_of_range", scene.grid.out_of_range},
               {"grazing_dropouts", scene.grid.grazing_dropouts}};
  j["scan_mesh"] = {{"file", "scan_mesh.ply"},
                    {"vertices", scene.scan_mesh.numVertices()},
                    {"triangles", scene.scan_mesh.numTriangles()}};
  j["organized_cloud"] = "scan.pcd";
  nlohmann::json instances = nlohmann::json::array();
  for (const auto& t : scene.truth) {
    nlohmann::json i;
    i["label"] = t.label;
    i["name"] = t.name;
    i["model"] = t.model;
    i["model_file"] = "models/" + t.model + ".ply";
    i["role"] = t.role;
    i["T_scene_model"] = matrixJson(t.T_scene_model);
    i["scan_points"] = t.scan_points;
    i["scan_mesh_vertices"] = t.scan_mesh_vertices;
    if (std::isfinite(t.visible_fraction)) {
      i["unoccluded_points"] = t.unoccluded_points;
      i["visible_fraction"] = t.visible_fraction;
    } else {
      i["visible_fraction"] = nullptr;
    }
    instances.push_back(i);
  }
  j["instances"] = instances;
  j["warnings"] = scene.warnings;
  return j.dump(2) + "\n";
}

bool writeSimulatedScene(const SimulatedScene& scene, const SimulationOptions& options,
                         const std::string& dir, std::string* why) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "models", ec);
  if (ec) return fail(why, "cannot create '" + dir + "': " + ec.message());
  const fs::path root(dir);
  if (!writeAtomically(
          root / "scan_mesh.ply", [&](const std::string& p) { return savePly(scene.scan_mesh, p); },
          why))
    return false;
  pcl::PointCloud<pcl::PointXYZL> labelled;
  labelled.width = scene.organized->width;
  labelled.height = scene.organized->height;
  labelled.resize(scene.organized->size());
  for (std::size_t k = 0; k < labelled.size(); ++k) {
    labelled[k].getVector3fMap() = (*scene.organized)[k].getVector3fMap();
    labelled[k].label =
        scene.labels[k] >= 0 ? static_cast<std::uint32_t>(scene.labels[k]) : 0xffffffffu;
  }
  labelled.is_dense = scene.organized->is_dense;
  labelled.sensor_origin_ = scene.organized->sensor_origin_;
  labelled.sensor_orientation_ = scene.organized->sensor_orientation_;
  if (!writeAtomically(
          root / "scan.pcd",
          [&](const std::string& p) { return pcl::io::savePCDFileBinary(p, labelled) == 0; }, why))
    return false;
  for (const auto& [name, mesh] : scene.models) {
    if (!writeAtomically(
            root / "models" / (name + ".ply"),
            [&](const std::string& p) { return savePly(mesh, p); }, why))
      return false;
  }
  // Last, so its presence means the set is complete.
  const std::string truth = groundTruthJson(scene, options);
  return writeAtomically(
      root / "ground_truth.json",
      [&](const std::string& p) {
        std::ofstream f(p, std::ios::binary);
        f << truth;
        return static_cast<bool>(f.flush());
      },
      why);
}

}  // namespace pcl_spinrec
