#include "pcl_spinrec/simulation/simulated_scene.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <new>

#include "pcl_spinrec/simulation/counter_rng.h"
#include "pcl_spinrec/simulation/mesh_builder.h"

namespace pcl_spinrec {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// Key of an object's mesh in SimulatedScene::models: one entry per distinct mesh.
std::string modelKey(const SceneObjectSpec& o) {
  if (o.model == "file") return std::filesystem::path(o.file).stem().string();
  const bool default_args = (o.args.size.array() == 0.f).all() && o.args.length == 0.f &&
                            o.args.radius == 0.f && o.args.spacing == 0.f;
  return default_args ? o.model : o.model + "_" + o.name;
}

bool buildModel(const SceneDescription& scene, const SceneObjectSpec& o,
                std::map<std::string, TriangleMesh>& models, std::string* why) {
  const std::string key = modelKey(o);
  if (models.count(key)) return true;
  TriangleMesh mesh;
  if (o.model == "file") {
    std::filesystem::path path(o.file);
    if (scene.files_from_data_dir && scene.base_dir.empty() && path.is_relative())
      return fail(why, "scene '" + scene.name + "' reads '" + o.file +
                           "' from the shared data folder (\"files_from\": \"data_dir\"): set "
                           "SceneDescription::base_dir to it (pcl_spinrec_simulate_scan "
                           "--data-dir DIR or PCL_SPINREC_DATA_DIR)");
    if (path.is_relative() && !scene.base_dir.empty())
      path = std::filesystem::path(scene.base_dir) / path;
    if (!loadModelFile(path.string(), o.scale, mesh, why)) return false;
  } else if (!makeProceduralModel(o.model, o.args, mesh, why)) {
    return false;
  }
  if (!mesh.hasNormals()) mesh.computeVertexNormals();  // procedural: closed and outward
  models.emplace(key, std::move(mesh));
  return true;
}

// Horizontal footprint [lo, hi] of a mesh under T (metres), and its lowest z.
void footprint(const TriangleMesh& mesh, const Eigen::Matrix4f& T, Eigen::Vector3f& lo,
               Eigen::Vector3f& hi) {
  lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  hi = -lo;
  for (const auto& v : mesh.vertices()) {
    const Eigen::Vector3f p = T.topLeftCorner<3, 3>() * v + T.topRightCorner<3, 1>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

struct Footprint {
  Eigen::Vector2f lo, hi;
};

bool overlaps(const Footprint& a, const Footprint& b, float gap) {
  return a.lo.x() < b.hi.x() + gap && b.lo.x() < a.hi.x() + gap && a.lo.y() < b.hi.y() + gap &&
         b.lo.y() < a.hi.y() + gap;
}

// Upright random poses (yaw only) resting on the region's floor, away from every footprint so
// far. Deterministic in (placement seed, simulation seed).
// Each copy's model key is appended to `keys` (parallel to `objects`): a copy is renamed
// (name_0, name_1, ...), and a procedural model with its own arguments is keyed by the spec's
// name.
bool placeRandomObjects(const SceneDescription& scene, const SimulationOptions& options,
                        std::map<std::string, TriangleMesh>& models,
                        std::vector<SceneObjectSpec>& objects, std::vector<std::string>& keys,
                        std::string* why) {
  std::vector<Footprint> taken;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const SceneObjectSpec& o = objects[i];
    if (o.role == "background") continue;
    Eigen::Vector3f lo, hi;
    footprint(models.at(keys[i]), o.T_scene_model, lo, hi);
    taken.push_back({lo.head<2>(), hi.head<2>()});
  }
  const std::uint64_t seed = mix64(scene.placement_seed) ^ options.seed;
  std::uint64_t draw = 0;
  for (std::size_t s = 0; s < scene.random_objects.size(); ++s) {
    const RandomPlacementSpec& spec = scene.random_objects[s];
    if (!buildModel(scene, spec.object, models, why)) return false;
    const std::string key = modelKey(spec.object);
    const TriangleMesh& mesh = models.at(key);
    for (int c = 0; c < spec.count; ++c) {
      bool placed = false;
      for (int attempt = 0; attempt < 500 && !placed; ++attempt, ++draw) {
        const float yaw = static_cast<float>(6.283185307179586 * counterUniform(seed, draw, 0));
        Eigen::Matrix4f T = poseFromXyzRpy(Eigen::Vector3f::Zero(), {0.f, 0.f, yaw});
        Eigen::Vector3f lo, hi;
        footprint(mesh, T, lo, hi);
        const Eigen::Vector2f x_lo = spec.region_min.head<2>() - lo.head<2>();
        const Eigen::Vector2f x_hi = spec.region_max.head<2>() - hi.head<2>();
        if (!(x_hi.array() >= x_lo.array()).all()) continue;
        const Eigen::Vector2f u(static_cast<float>(counterUniform(seed, draw, 1)),
                                static_cast<float>(counterUniform(seed, draw, 2)));
        const Eigen::Vector2f xy = x_lo + (x_hi - x_lo).cwiseProduct(u);
        const Footprint f{lo.head<2>() + xy, hi.head<2>() + xy};
        bool free = true;
        for (const auto& t : taken) free = free && !overlaps(f, t, spec.min_gap);
        if (!free) continue;
        T.topRightCorner<3, 1>() << xy.x(), xy.y(), spec.region_min.z() - lo.z();
        SceneObjectSpec o = spec.object;
        o.name = spec.object.name + "_" + std::to_string(c);
        o.T_scene_model = T;
        objects.push_back(o);
        keys.push_back(key);
        taken.push_back(f);
        placed = true;
      }
      if (!placed)
        return fail(why, "random_objects[" + std::to_string(s) + "]: could not place copy " +
                             std::to_string(c) + " without overlap in 500 attempts");
    }
  }
  return true;
}

}  // namespace

bool SimulationOptions::validate(std::string* why) const {
  if (!(resolution_factor > 0.0) || !std::isfinite(resolution_factor))
    return fail(why, "resolution_factor must be > 0");
  if (!std::isfinite(noise_sigma)) return fail(why, "noise_sigma must be finite");
  if (num_threads < 0) return fail(why, "num_threads must be >= 0");
  return true;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toOrganizedCloud(const ScanGrid& grid,
                                                     const Eigen::Matrix4f& T_scene_scanner) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->width = static_cast<std::uint32_t>(grid.width);
  cloud->height = static_cast<std::uint32_t>(grid.height);
  cloud->points.resize(grid.points.size());
  for (std::size_t k = 0; k < grid.points.size(); ++k)
    cloud->points[k].getVector3fMap() = grid.points[k];
  cloud->is_dense = grid.returns == grid.points.size();
  cloud->sensor_origin_ << grid.origin, 0.f;
  cloud->sensor_orientation_ =
      Eigen::Quaternionf(Eigen::Matrix3f(T_scene_scanner.topLeftCorner<3, 3>()));
  return cloud;
}

static bool simulateSceneUnguarded(const SceneDescription& scene, const SimulationOptions& options,
                                   SimulatedScene& out, std::string* why,
                                   const SimulationProgress& progress) {
  if (!options.validate(why)) return false;
  SimulatedScene result;
  result.name = scene.name;
  result.scanner = scene.scanner.scaledResolution(options.resolution_factor);
  result.scanner.seed = options.seed;
  result.scanner.num_threads = options.num_threads;
  if (options.noise_sigma >= 0.0) result.scanner.range_noise_sigma = options.noise_sigma;
  if (!result.scanner.validate(why)) return false;
  if (!scene.meshing.validate(why)) return false;

  std::vector<SceneObjectSpec> objects = scene.objects;
  std::vector<std::string> keys;  // model key per object
  for (const auto& o : objects) {
    if (!buildModel(scene, o, result.models, why)) return false;
    keys.push_back(modelKey(o));
  }
  if (!placeRandomObjects(scene, options, result.models, objects, keys, why)) return false;
  if (objects.empty()) return fail(why, "scene '" + scene.name + "' has no objects");

  ScanSimulator simulator;
  for (std::size_t i = 0; i < objects.size(); ++i)
    simulator.addInstance(result.models.at(keys[i]), objects[i].T_scene_model,
                          objects[i].role == "target");
  std::vector<InstanceScanStats> stats;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (!simulator.scan(result.scanner, result.grid, &stats, why, progress)) return false;
  const auto t1 = Clock::now();
  result.scan_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (result.grid.returns == 0)
    return fail(why, "scene '" + scene.name +
                         "' yields no returns (all rays missed or were out of "
                         "range)");
  if (result.grid.backface_hits * 2 > result.grid.returns)
    result.warnings.push_back(
        "scanner appears to be inside geometry: " + std::to_string(result.grid.backface_hits) +
        " of " + std::to_string(result.grid.returns) + " returns hit the inside of a model");

  ScanMesh mesh = meshScanGrid(result.grid, scene.meshing);
  result.mesh_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  result.scan_mesh = std::move(mesh.mesh);
  result.scan_mesh.computeVertexNormals();  // triangles are wound toward the scanner
  result.scan_mesh_labels = std::move(mesh.vertex_label);
  result.T_scene_scanner = result.scanner.T_scene_scanner;
  result.sensor_origin = result.grid.origin;
  result.organized = toOrganizedCloud(result.grid, result.T_scene_scanner);
  result.labels = result.grid.labels;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    InstanceTruth t;
    t.label = static_cast<int>(i);
    t.name = objects[i].name;
    t.model = keys[i];
    t.role = objects[i].role;
    t.T_scene_model = objects[i].T_scene_model;
    t.scan_points = stats[i].points;
    t.unoccluded_points = stats[i].unoccluded_points;
    t.visible_fraction = stats[i].visibleFraction();
    result.truth.push_back(t);
  }
  for (int label : result.scan_mesh_labels)
    if (label >= 0) ++result.truth[label].scan_mesh_vertices;
  for (const auto& t : result.truth)
    if (t.role == "target" && t.scan_points == 0)
      result.warnings.push_back("target '" + t.name + "' is not visible in the scan");
  out = std::move(result);
  return true;
}

bool simulateScene(const SceneDescription& scene, const SimulationOptions& options,
                   SimulatedScene& out, std::string* why, const SimulationProgress& progress) {
  try {
    return simulateSceneUnguarded(scene, options, out, why, progress);
  } catch (const std::bad_alloc&) {
    return fail(
        why, "out of memory simulating scene '" + scene.name + "' (lower the resolution factor)");
  }
}

bool simulatePreset(const std::string& preset, const SimulationOptions& options,
                    SimulatedScene& out, std::string* why, const SimulationProgress& progress) {
  SceneDescription scene;
  if (!loadPreset(preset, scene, why)) return false;
  return simulateScene(scene, options, out, why, progress);
}

}  // namespace pcl_spinrec
