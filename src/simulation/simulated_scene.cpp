#include "pcl_spinrec/simulation/simulated_scene.h"

#include <pcl/io/pcd_io.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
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

namespace {

/// The models, the objects (random placements resolved) and the simulator of a scene, and the
/// scanner after `options`: everything up to the ray casting, shared by simulateScene() and
/// streamSimulatedScene().
struct PreparedSimulation {
  std::vector<SceneObjectSpec> objects;
  std::vector<std::string> keys;  // model key per object
  ScanSimulator simulator;
};

bool prepareSimulation(const SceneDescription& scene, const SimulationOptions& options,
                       SimulatedScene& result, PreparedSimulation& prepared, std::string* why) {
  if (!options.validate(why)) return false;
  result.name = scene.name;
  result.scanner = scene.scanner.scaledResolution(options.resolution_factor);
  result.scanner.seed = options.seed;
  result.scanner.num_threads = options.num_threads;
  if (options.noise_sigma >= 0.0) result.scanner.range_noise_sigma = options.noise_sigma;
  if (!result.scanner.validate(why)) return false;
  if (!scene.meshing.validate(why)) return false;

  prepared.objects = scene.objects;
  for (const auto& o : prepared.objects) {
    if (!buildModel(scene, o, result.models, why)) return false;
    prepared.keys.push_back(modelKey(o));
  }
  if (!placeRandomObjects(scene, options, result.models, prepared.objects, prepared.keys, why))
    return false;
  if (prepared.objects.empty()) return fail(why, "scene '" + scene.name + "' has no objects");
  for (std::size_t i = 0; i < prepared.objects.size(); ++i)
    prepared.simulator.addInstance(result.models.at(prepared.keys[i]),
                                   prepared.objects[i].T_scene_model,
                                   prepared.objects[i].role == "target");
  result.T_scene_scanner = result.scanner.T_scene_scanner;
  result.sensor_origin = result.scanner.T_scene_scanner.topRightCorner<3, 1>();
  return true;
}

/// After the scan: the ground truth of each object from its scan statistics, and the warnings
/// about the grid's counts; false (with *why) for a scan without returns.
bool finishTruth(const SceneDescription& scene, const PreparedSimulation& prepared,
                 const std::vector<InstanceScanStats>& stats, SimulatedScene& result,
                 std::string* why) {
  if (result.grid.returns == 0)
    return fail(why, "scene '" + scene.name +
                         "' yields no returns (all rays missed or were out of "
                         "range)");
  if (result.grid.backface_hits * 2 > result.grid.returns)
    result.warnings.push_back(
        "scanner appears to be inside geometry: " + std::to_string(result.grid.backface_hits) +
        " of " + std::to_string(result.grid.returns) + " returns hit the inside of a model");
  const auto& objects = prepared.objects;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    InstanceTruth t;
    t.label = static_cast<int>(i);
    t.name = objects[i].name;
    t.model = prepared.keys[i];
    t.role = objects[i].role;
    t.T_scene_model = objects[i].T_scene_model;
    t.scan_points = stats[i].points;
    t.unoccluded_points = stats[i].unoccluded_points;
    t.visible_fraction = stats[i].visibleFraction();
    result.truth.push_back(t);
  }
  return true;
}

void warnInvisibleTargets(SimulatedScene& result) {
  for (const auto& t : result.truth)
    if (t.role == "target" && t.scan_points == 0)
      result.warnings.push_back("target '" + t.name + "' is not visible in the scan");
}

bool simulateSceneUnguarded(const SceneDescription& scene, const SimulationOptions& options,
                            SimulatedScene& out, std::string* why,
                            const SimulationProgress& progress) {
  SimulatedScene result;
  PreparedSimulation prepared;
  if (!prepareSimulation(scene, options, result, prepared, why)) return false;
  std::vector<InstanceScanStats> stats;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (!prepared.simulator.scan(result.scanner, result.grid, &stats, why, progress)) return false;
  const auto t1 = Clock::now();
  result.scan_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (!finishTruth(scene, prepared, stats, result, why)) return false;

  ScanMesh mesh = meshScanGrid(result.grid, scene.meshing);
  result.mesh_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  result.scan_mesh = std::move(mesh.mesh);
  result.scan_mesh.computeVertexNormals();  // triangles are wound toward the scanner
  result.scan_mesh_labels = std::move(mesh.vertex_label);
  result.organized = toOrganizedCloud(result.grid, result.T_scene_scanner);
  result.labels = result.grid.labels;
  for (int label : result.scan_mesh_labels)
    if (label >= 0) ++result.truth[label].scan_mesh_vertices;
  warnInvisibleTargets(result);
  out = std::move(result);
  return true;
}

/// The 16 bytes a point of scan.pcd's binary body: x y z (float), label (uint32).
void appendLabelledPoint(const Eigen::Vector3f& p, int label, std::vector<char>& bytes) {
  const std::uint32_t l = label >= 0 ? static_cast<std::uint32_t>(label) : 0xffffffffu;
  char record[16];
  std::memcpy(record, p.data(), 12);
  std::memcpy(record + 12, &l, 4);
  bytes.insert(bytes.end(), record, record + 16);
}

bool streamSceneUnguarded(const SceneDescription& scene, const SimulationOptions& options,
                          const std::string& dir, SimulatedScene& result, std::string* why,
                          const SimulationProgress& progress, int band_rows) {
  if (band_rows < 1) return fail(why, "band_rows must be >= 1");
  PreparedSimulation prepared;
  if (!prepareSimulation(scene, options, result, prepared, why)) return false;
  const int w = result.scanner.width(), h = result.scanner.height();
  const std::size_t cells = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (cells > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return fail(why, "scene '" + scene.name + "': " + std::to_string(cells) +
                         " rays are more than a PCD file's POINTS can hold (2^31 - 1); lower "
                         "the resolution factor");
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(dir) / "models", ec);
  if (ec) return fail(why, "cannot create '" + dir + "': " + ec.message());

  const std::string path = (std::filesystem::path(dir) / "scan.pcd").string();
  const std::string partial = path + ".partial";
  // PCL's own header for this cloud (as savePCDFileBinary writes it); an empty cloud of the
  // grid's shape gives every line but POINTS.
  pcl::PointCloud<pcl::PointXYZL> shape;
  shape.width = static_cast<std::uint32_t>(w);
  shape.height = static_cast<std::uint32_t>(h);
  shape.sensor_origin_ << result.sensor_origin, 0.f;
  shape.sensor_orientation_ =
      Eigen::Quaternionf(Eigen::Matrix3f(result.T_scene_scanner.topLeftCorner<3, 3>()));
  std::string header = pcl::PCDWriter::generateHeader(shape);
  header = header.substr(0, header.rfind("POINTS ")) + "POINTS " + std::to_string(cells) +
           "\nDATA binary\n";
  std::ofstream file(partial, std::ios::binary | std::ios::trunc);
  file << header;

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<InstanceScanStats> stats(prepared.objects.size());
  ScanGrid& total = result.grid;
  total.width = w;
  total.height = h;
  std::vector<char> bytes;
  ScanGrid band;
  for (int row = 0; row < h && file; row += band_rows) {
    const int end = std::min(h, row + band_rows);
    if (!prepared.simulator.scanRows(result.scanner, row, end, band, why)) {
      file.close();
      std::filesystem::remove(partial, ec);
      return false;
    }
    bytes.clear();
    bytes.reserve(band.points.size() * 16);
    for (std::size_t k = 0; k < band.points.size(); ++k) {
      appendLabelledPoint(band.points[k], band.labels[k], bytes);
      if (band.labels[k] >= 0) ++stats[band.labels[k]].points;
    }
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    total.origin = band.origin;
    total.azimuth_step = band.azimuth_step;
    total.elevation_step = band.elevation_step;
    total.rays += band.rays;
    total.returns += band.returns;
    total.misses += band.misses;
    total.out_of_range += band.out_of_range;
    total.grazing_dropouts += band.grazing_dropouts;
    total.backface_hits += band.backface_hits;
    if (progress) progress(0.95 * end / h);
  }
  file.close();
  if (!file) {
    std::filesystem::remove(partial, ec);
    return fail(why, "cannot write '" + path + "'");
  }
  if (!prepared.simulator.unoccludedStats(result.scanner, stats, why)) {
    std::filesystem::remove(partial, ec);
    return false;
  }
  if (progress) progress(1.0);
  result.scan_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  result.streamed = true;
  if (!finishTruth(scene, prepared, stats, result, why)) {
    std::filesystem::remove(partial, ec);
    return false;
  }
  warnInvisibleTargets(result);
  std::filesystem::rename(partial, path, ec);
  if (ec) return fail(why, "cannot rename '" + partial + "': " + ec.message());
  return writeSimulatedSceneExtras(result, options, dir, why);
}

}  // namespace

bool simulateScene(const SceneDescription& scene, const SimulationOptions& options,
                   SimulatedScene& out, std::string* why, const SimulationProgress& progress) {
  try {
    return simulateSceneUnguarded(scene, options, out, why, progress);
  } catch (const std::bad_alloc&) {
    return fail(
        why, "out of memory simulating scene '" + scene.name + "' (lower the resolution factor)");
  }
}

bool streamSimulatedScene(const SceneDescription& scene, const SimulationOptions& options,
                          const std::string& dir, SimulatedScene& summary, std::string* why,
                          const SimulationProgress& progress, int band_rows) {
  try {
    summary = SimulatedScene{};
    return streamSceneUnguarded(scene, options, dir, summary, why, progress, band_rows);
  } catch (const std::bad_alloc&) {
    return fail(why, "out of memory streaming scene '" + scene.name + "'");
  }
}

bool simulatePreset(const std::string& preset, const SimulationOptions& options,
                    SimulatedScene& out, std::string* why, const SimulationProgress& progress) {
  SceneDescription scene;
  if (!loadPreset(preset, scene, why)) return false;
  return simulateScene(scene, options, out, why, progress);
}

}  // namespace pcl_spinrec
