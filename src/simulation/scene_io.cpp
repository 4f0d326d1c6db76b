// File side of the simulator: external model meshes, ground_truth.json, atomic writes.
#include <pcl/io/pcd_io.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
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

}  // namespace

bool loadModelFile(const std::string& path, float scale, TriangleMesh& out, std::string* why) {
  if (!fs::exists(path)) return fail(why, "model file '" + path + "' does not exist");
  if (!(scale > 0.f)) return fail(why, "model scale must be > 0");
  // Closed components outward: the simulator counts hits on inner faces to detect a scanner
  // inside geometry.
  MeshLoadOptions options;
  options.orientation = MeshLoadOptions::NormalOrientation::kOutward;
  TriangleMesh loaded;
  if (!loadMesh(path, loaded, options, nullptr, why)) return false;
  std::vector<Eigen::Vector3f> vertices = loaded.vertices();
  for (auto& v : vertices) v *= scale;
  out = TriangleMesh(std::move(vertices), loaded.triangles());
  out.setNormals(loaded.normals());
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
  if (scene.streamed)  // streamSimulatedScene(): the grid only
    j["scan_mesh"] = nullptr;
  else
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
    if (!scene.streamed) i["scan_mesh_vertices"] = t.scan_mesh_vertices;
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

bool isSimulatedScanFormat(const std::string& format) {
  return format == "ptx" || format == "e57" || format == "las";
}

bool writeSimulatedScan(const SimulatedScene& scene, const std::string& path, std::string* why) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext.empty() || !isSimulatedScanFormat(ext.substr(1)))
    return fail(why, "'" + path + "': a simulated scan is written as .ptx, .e57 or .las, not '" +
                         ext + "'");
  if (!scene.organized)
    return fail(why, "'" + path + "': scene '" + scene.name +
                         "' holds no grid (it was streamed to disk: convert its scan.pcd)");
  const pcl::PointCloud<pcl::PointXYZ>& grid = *scene.organized;
  std::vector<Eigen::Vector3d> points;
  points.reserve(grid.size());
  for (const auto& q : grid) points.push_back(q.getVector3fMap().cast<double>());
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  // The float rotation re-orthonormalised in double (the writers check rigidity to 1e-9).
  const Eigen::Matrix3d rotation = scene.T_scene_scanner.topLeftCorner<3, 3>().cast<double>();
  pose.topLeftCorner<3, 3>() = Eigen::Quaterniond(rotation).normalized().toRotationMatrix();
  pose.topRightCorner<3, 1>() = scene.sensor_origin.cast<double>();
  if (ext == ".ptx") {
    PtxScan scan;
    scan.columns = grid.width;
    scan.rows = grid.height;
    scan.points = std::move(points);
    scan.scanner = pose.topRightCorner<3, 1>();
    scan.registration = pose;
    return savePTX(path, {scan}, why);
  }
  if (ext == ".e57") {
    E57Scan scan;
    scan.name = scene.name;
    scan.columns = grid.width;
    scan.rows = grid.height;
    scan.points = std::move(points);
    scan.pose = pose;
    return saveE57(path, {scan}, {}, why);
  }
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Eigen::Vector3d& p) { return !p.allFinite(); }),
               points.end());
  return saveLAS(path, points, 1e-4, nullptr, why);  // .las: the returns only
}

bool writeSimulatedScene(const SimulatedScene& scene, const SimulationOptions& options,
                         const std::string& dir, std::string* why,
                         const std::vector<std::string>& scan_formats) {
  for (const std::string& format : scan_formats)
    if (!isSimulatedScanFormat(format))
      return fail(why, "unknown scan format '" + format + "' (ptx, e57 or las)");
  if (!scene.organized || scene.streamed)
    return fail(why, "scene '" + scene.name +
                         "' holds no grid (streamSimulatedScene() has written it already)");
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "models", ec);
  if (ec) return fail(why, "cannot create '" + dir + "': " + ec.message());
  const fs::path root(dir);
  if (!saveMeshPLY((root / "scan_mesh.ply").string(), scene.scan_mesh, true, why)) return false;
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
  for (const std::string& format : scan_formats)
    if (!writeSimulatedScan(scene, (root / ("scan." + format)).string(), why)) return false;
  return writeSimulatedSceneExtras(scene, options, dir, why);
}

bool writeSimulatedSceneExtras(const SimulatedScene& scene, const SimulationOptions& options,
                               const std::string& dir, std::string* why) {
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root / "models", ec);
  if (ec) return fail(why, "cannot create '" + dir + "': " + ec.message());
  for (const auto& [name, mesh] : scene.models) {
    if (!saveMeshPLY((root / "models" / (name + ".ply")).string(), mesh, true, why)) return false;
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
