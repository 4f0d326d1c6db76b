#include "harness/cases.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "evaluation/datasets.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/simulation/benchmark_scenes.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec::bench {
namespace {

bool simCases(const json& task, std::vector<Case>& cases, std::string* why) {
  SimulationOptions options;
  options.seed = task.value("seed", 1);
  options.resolution_factor = task.value("resolution_factor", 1.0);
  options.num_threads = task.value("threads", 0);
  SimulatedScene sim;
  const std::string preset = task.at("preset");
  const auto t0 = Clock::now();
  if (!simulatePreset(preset, options, sim, why)) return false;
  std::fprintf(stderr, "  simulated %s (x%.2f): %zu scan vertices in %.1f s\n", preset.c_str(),
               options.resolution_factor, sim.scan_mesh.numVertices(), since(t0));
  const std::string model = task.at("model");
  if (!sim.models.count(model)) return fail(why, "preset " + preset + " has no model " + model);
  Case c;
  c.name = preset;
  c.model.mesh = sim.models.at(model);
  c.model.description = model;
  c.scene.mesh = std::move(sim.scan_mesh);
  c.scene.viewpoint = sim.sensor_origin;
  for (const auto& t : sim.truth)
    if (t.role == "target" && t.model == model) c.truth.push_back({t.name, model, t.T_scene_model});
  c.symmetries = evaluation::modelSymmetries(c.model.mesh);
  c.max_t = 0.005;
  c.max_r = 2.0;
  const std::size_t first = cases.size();
  cases.push_back(std::move(c));
  // "absent_models": objects of the generalization pool that the scene does not hold, one case
  // each on the same scan (every instance of theirs is false): a parts list of the preset's
  // model and those (method ours_parts), or the same models one at a time (ours).
  for (const auto& name : task.value("absent_models", std::vector<std::string>{})) {
    const auto it = std::find_if(benchmarkObjectPool().begin(), benchmarkObjectPool().end(),
                                 [&](const BenchmarkObject& o) { return o.name == name; });
    if (it == benchmarkObjectPool().end())
      return fail(why, "absent_models: '" + name + "' is not an object of the generalization pool");
    Case a;
    a.name = preset + "/" + name;
    if (!buildBenchmarkObject(*it, dataDir(), a.model.mesh, why)) return false;
    a.model.description = name;
    a.scene = cases[first].scene;
    a.symmetries = evaluation::modelSymmetries(a.model.mesh);
    a.max_t = cases[first].max_t;
    a.max_r = cases[first].max_r;
    cases.push_back(std::move(a));
  }
  return true;
}

/// A scene of the generalization benchmark (simulation/benchmark_scenes.h): one case per query
/// model. A target instance counts when at least kMinVisibleFraction of the points it would
/// get alone in the scene are seen (BOP's visible fraction) and it has kMinScanPoints points.
constexpr double kMinVisibleFraction = 0.25;
constexpr std::size_t kMinScanPoints = 300;

/// The case of query model `name` in the simulated benchmark scene `sim` of `bs`.
bool generalizationCase(const BenchmarkScene& bs, int seed, const SimulatedScene& sim,
                        const std::string& name, int threads, Case& c, std::string* why) {
  const auto it = std::find_if(benchmarkObjectPool().begin(), benchmarkObjectPool().end(),
                               [&](const BenchmarkObject& o) { return o.name == name; });
  const std::string key = benchmarkModelKey(*it);
  c.name = "scene_" + std::to_string(seed) + "/" + name;
  c.object = name;
  c.metric = "adds";
  if (sim.models.count(key))
    c.model.mesh = sim.models.at(key);
  else if (!buildBenchmarkObject(*it, dataDir(), c.model.mesh, why))
    return false;
  c.model.description = name;
  c.scene.mesh = sim.scan_mesh;
  c.scene.viewpoint = sim.sensor_origin;
  json instances = json::array();
  for (const auto& t : sim.truth) {
    if (t.role != "target" || t.model != key) continue;
    const bool counts =
        t.visible_fraction >= kMinVisibleFraction && t.scan_points >= kMinScanPoints;
    (counts ? c.truth : c.ignored).push_back({t.name, key, t.T_scene_model});
    instances.push_back({{"name", t.name},
                         {"counts", counts},
                         {"visible_fraction", t.visible_fraction},
                         {"scan_points", t.scan_points}});
  }
  c.symmetries = evaluation::modelSymmetries(c.model.mesh);
  c.adds_points = evaluation::addsSurfacePoints(c.model.mesh, threads);
  c.diameter = evaluation::diameterOf(c.adds_points);
  c.info = {{"split", bs.split},
            {"scene_seed", seed},
            {"object", name},
            {"distance_m", bs.distance},
            {"point_spacing_m", bs.point_spacing},
            {"noise_profile", bs.noise_profile},
            {"scene_vertices", sim.scan_mesh.numVertices()},
            {"instances", instances},
            {"diameter_m", c.diameter}};
  return true;
}

bool generalizationCases(const json& task, std::vector<Case>& cases, std::string* why) {
  const int seed = task.at("scene_seed");
  BenchmarkScene bs;
  if (!makeBenchmarkScene(seed, dataDir(), bs, why)) return false;
  SimulationOptions options;
  options.seed = static_cast<std::uint64_t>(seed);
  options.resolution_factor = task.value("resolution_factor", 1.0);
  options.num_threads = task.value("threads", 0);
  SimulatedScene sim;
  const auto t0 = Clock::now();
  if (!simulateScene(bs.description, options, sim, why)) return false;
  std::fprintf(stderr,
               "  simulated benchmark scene %d (%s, %.1f m, %.1f mm, %s): %zu vertices in %.1f s\n",
               seed, bs.split.c_str(), bs.distance, 1000.0 * bs.point_spacing,
               bs.noise_profile.c_str(), sim.scan_mesh.numVertices(), since(t0));
  for (const std::string& name : bs.queries) {
    Case c;
    if (!generalizationCase(bs, seed, sim, name, options.num_threads, c, why)) return false;
    cases.push_back(std::move(c));
  }
  return true;
}

bool milkCases(int threads, std::vector<Case>& cases, std::string* why) {
  Case c;
  c.name = "milk";
  if (!loadSurface(dataPath("pcl/milk.pcd"), c.model, why, threads) ||
      !loadSurface(dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), c.scene, why, threads))
    return false;
  c.truth.push_back({"milk", "milk", Eigen::Matrix4f::Identity()});
  c.max_t = 0.002;
  c.max_r = 1.0;
  cases.push_back(std::move(c));
  return true;
}

bool chefCases(int threads, std::vector<Case>& cases, std::string* why) {
  Case c;
  c.name = "chef_rs1";
  if (!loadSurface(dataPath("pcl/chef.pcd"), c.model, why, threads) ||
      !loadSurface(dataPath("pcl/rs1.pcd"), c.scene, why, threads))
    return false;
  c.metric = "none";
  cases.push_back(std::move(c));
  return true;
}

bool bunnyCases(const json& task, int threads, std::vector<Case>& cases, std::string* why) {
  std::map<std::string, Eigen::Matrix4f> truth;
  if (!evaluation::readPoseTable(dataPath("stanford_bunny_scans/gt_model_T_scan.txt"), truth, why))
    return false;
  SurfaceInput model;
  if (!loadSurface(dataPath("stanford_bunny_scans/reconstruction/bun_zipper.ply"), model, why,
                   threads))
    return false;
  // "first" (0-based) and "limit": a range of the scans, in the ground-truth file's order.
  const int first = task.value("first", 0);
  const int limit = task.value("limit", 0);
  int index = -1;
  for (const auto& [name, T_model_scan] : truth) {
    if (++index < first) continue;
    if (limit > 0 && static_cast<int>(cases.size()) >= limit) break;
    Case c;
    c.name = "bunny/" + name;
    c.model = model;
    if (!loadSurface(dataPath("stanford_bunny_scans/data/" + name), c.scene, why, threads))
      return false;
    c.truth.push_back({name, "bunny", T_model_scan.inverse()});
    c.max_t = 0.003;
    c.max_r = 2.0;
    cases.push_back(std::move(c));
  }
  return true;
}

bool ycbCases(int threads, std::vector<Case>& cases, std::string* why) {
  const std::string dir = dataPath("ycb_video_rgbd_frame000002/");
  pcl::PointCloud<pcl::PointNormal> grid;
  if (!evaluation::loadYcbFrameGrid(dir + "scene_000002_cloud.ply", grid, why)) return false;
  SurfaceInput scene;
  if (!surfaceFromCloud(grid, false, scene, why)) return false;
  std::vector<TruthPose> poses;
  if (!evaluation::readYcbPoses(dir + "gt_poses_000002.txt", poses, why)) return false;
  for (const TruthPose& t : poses) {
    Case c;
    c.name = "ycb/" + t.name;
    if (!evaluation::loadYcbModel(dir + "models/" + t.name + "/points.xyz", c.model, c.centroid,
                                  why, threads))
      return false;
    c.scene = scene;
    c.truth.push_back(t);
    c.metric = "centroid";
    c.max_t = 0.01;
    cases.push_back(std::move(c));
  }
  return true;
}

bool realCases(const json& task, std::vector<Case>& cases, std::string* why) {
  const std::string set = task.at("dataset");
  const int threads = task.value("threads", 0);
  if (set == "milk") return milkCases(threads, cases, why);
  if (set == "chef") return chefCases(threads, cases, why);
  if (set == "bunny") return bunnyCases(task, threads, cases, why);
  if (set == "ycb") return ycbCases(threads, cases, why);
  return fail(why, "unknown data set '" + set + "'");
}

}  // namespace

bool loadCases(const json& task, std::vector<Case>& cases, std::string* why) {
  const std::string dataset = task.at("dataset");
  if (dataset == "sim") return simCases(task, cases, why);
  if (dataset == "generalization") return generalizationCases(task, cases, why);
  return realCases(task, cases, why);
}

}  // namespace pcl_spinrec::bench
