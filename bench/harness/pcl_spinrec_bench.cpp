// pcl_spinrec_bench: the evaluation harness of issue 9. Runs a named suite (paper_table1,
// paper_table2, ablation, real, real_bunny, real_bunny_6_10, components) at a size (smoke or full)
// and writes <out>/<suite>.json, <out>/<suite>.md and gnuplot data files <out>/<suite>_*.dat.
//
// Every measurement (one data set x one method) runs in a child process (this program again,
// with --task): the parent reads the child's JSON from a pipe, takes its peak memory from
// wait4()'s rusage, and kills it at the time limit (reported as a time-out, never shrunk). A child
// prepares the inputs once and runs the method --runs times; times are medians. Peak memory of a
// child includes its inputs: the "inputs" task of each data set measures that baseline alone.
//
// Usage: pcl_spinrec_bench --suite S [--size smoke|full] [--out DIR] [--runs N] [--threads T]
//                          [--timeout SEC] [--budget SEC] [--gbench-dir DIR]
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "evaluation/datasets.h"
#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/core/verification.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/benchmark_scenes.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "pcl_spinrec/version.h"
#include "peers/opencv_ppf.h"
#include "peers/pcl_peers.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace pcl_spinrec;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string dataDir() {
  const char* env = std::getenv("PCL_SPINREC_DATA_DIR");
  return env && *env ? std::string(env) : std::string(PCL_SPINREC_DATA_DIR);
}
std::string dataPath(const std::string& rel) { return (fs::path(dataDir()) / rel).string(); }

// ---------------------------------------------------------------------------------------------
// Inputs of one measurement: one or more cases (model, scene, ground truth).

using evaluation::TruthPose;

struct Case {
  std::string name;
  SurfaceInput model, scene;
  std::vector<TruthPose> truth;
  Poses symmetries;  ///< of the model (identity alone when empty)
  /// "pose": translation and rotation within tolerance; "centroid": the model centroid within
  /// max_t (symmetric objects, YCB); "none": no ground truth (chef), reports the model fraction
  /// within 3 mm of the scene.
  std::string metric = "pose";
  double max_t = 0.005, max_r = 2.0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  /// "adds" (generalization suite): found when ADD-S <= adds_fraction x diameter. `ignored`
  /// instances (too little of them seen to count) neither count as missed nor make a matching
  /// instance false (BOP's rule). `adds_points`: the model surface sampled for ADD-S.
  std::vector<TruthPose> ignored;
  std::vector<Eigen::Vector3f> adds_points;
  double diameter = 0.0, adds_fraction = 0.1;
  std::string object;          ///< pool name of the model (generalization suite)
  json info = json::object();  ///< per-case facts for the report
};

bool fail(std::string* why, const std::string& m) {
  *why = m;
  return false;
}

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
  cases.push_back(std::move(c));
  return true;
}

/// A scene of the generalization benchmark (simulation/benchmark_scenes.h): one case per query
/// model. A target instance counts when at least kMinVisibleFraction of the points it would
/// get alone in the scene are seen (BOP's visible fraction) and it has kMinScanPoints points.
constexpr double kMinVisibleFraction = 0.25;
constexpr std::size_t kMinScanPoints = 300;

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
    const auto it = std::find_if(benchmarkObjectPool().begin(), benchmarkObjectPool().end(),
                                 [&](const BenchmarkObject& o) { return o.name == name; });
    const std::string key = benchmarkModelKey(*it);
    Case c;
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
    c.adds_points = evaluation::addsSurfacePoints(c.model.mesh, options.num_threads);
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
    cases.push_back(std::move(c));
  }
  return true;
}

bool realCases(const json& task, std::vector<Case>& cases, std::string* why) {
  const std::string set = task.at("dataset");
  const int threads = task.value("threads", 0);
  if (set == "milk") {
    Case c;
    c.name = "milk";
    if (!loadSurface(dataPath("pcl/milk.pcd"), c.model, why, threads) ||
        !loadSurface(dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), c.scene, why, threads))
      return false;
    c.truth.push_back({"milk", "milk", Eigen::Matrix4f::Identity()});
    c.max_t = 0.002;
    c.max_r = 1.0;
    cases.push_back(std::move(c));
  } else if (set == "chef") {
    Case c;
    c.name = "chef_rs1";
    if (!loadSurface(dataPath("pcl/chef.pcd"), c.model, why, threads) ||
        !loadSurface(dataPath("pcl/rs1.pcd"), c.scene, why, threads))
      return false;
    c.metric = "none";
    cases.push_back(std::move(c));
  } else if (set == "bunny") {
    std::map<std::string, Eigen::Matrix4f> truth;
    if (!evaluation::readPoseTable(dataPath("stanford_bunny_scans/gt_model_T_scan.txt"), truth,
                                   why))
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
  } else if (set == "ycb") {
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
  } else {
    return fail(why, "unknown data set '" + set + "'");
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Methods.

struct Found {
  std::vector<Eigen::Matrix4f> poses;  ///< best first
  std::vector<int> support;
  std::vector<double> scores;  ///< the method's own confidence per pose (ours: Eq. 2 score)
  /// Ours: per pose, what the scan shows along the scanner's lines of sight to the posed model
  /// samples and how much of its scan support better poses already hold (the evidence a
  /// visibility-aware verification and a competition for scan points would use; not timed).
  std::vector<json> features;
  /// Per target of the case (core method only; empty otherwise): correspondences whose scene
  /// sample lies on that target (within 2 d of its model samples posed by the ground truth),
  /// and those of them whose model sample the ground truth maps within 2 d of the scene sample
  /// (up to the model's symmetries): the counts of paper Table 2.
  std::vector<int> on_target, correct;
  /// Ours (first run): per target, what the verification stages make of the true pose itself
  /// (Eq. (2) valid fraction and normal spread, lines of sight, surface continuation): tells a
  /// target that no hypothesis reached from one that the tests would reject.
  std::vector<json> truth_features;
  double seconds = 0.0;
  json stages = json::object(), counts = json::object(), params = json::object();
  std::string reason;
};

peers::Cloud::Ptr positionsCloud(const SurfaceInput& s, bool with_normals) {
  peers::Cloud::Ptr c(new peers::Cloud);
  if (s.isMesh()) {
    TriangleMesh m = s.mesh;
    if (!m.hasNormals()) m.computeVertexNormals();
    for (std::size_t i = 0; i < m.numVertices(); ++i) {
      pcl::PointNormal p;
      p.getVector3fMap() = m.vertices()[i];
      p.getNormalVector3fMap() = with_normals ? m.normals()[i] : Eigen::Vector3f::Zero();
      c->push_back(p);
    }
  } else {
    for (const auto& q : *s.cloud) {
      pcl::PointNormal p = q;
      if (!with_normals) p.getNormalVector3fMap().setZero();
      c->push_back(p);
    }
  }
  return c;
}

/// The model as a PCL user would feed it to a peer: its points with outward normals; a mesh
/// (a CAD model has few vertices) is sampled uniformly at `spacing` first.
peers::Cloud::Ptr peerModel(const SurfaceInput& model, float spacing, int threads) {
  if (!model.isMesh()) return positionsCloud(model, true);
  TriangleMesh m = model.mesh;
  if (!m.hasNormals()) {
    m.computeVertexNormals();
    m.orientOutward();
  }
  std::string why;
  const SurfaceSamples s = sampleMesh(m, spacing, 0, threads, &why);
  peers::Cloud::Ptr c(new peers::Cloud);
  for (std::size_t i = 0; i < s.size(); ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = s.points[i];
    p.getNormalVector3fMap() = s.normals[i];
    c->push_back(p);
  }
  return c;
}

/// cloudResolution() of a tutorial's data file (0 when it cannot be read): the peers' lengths
/// are the tutorial's scaled by (our data's resolution / this).
double tutorialResolution(const std::string& rel) {
  static std::map<std::string, double> cache;
  if (!cache.count(rel)) {
    peers::Cloud::Ptr c(new peers::Cloud);
    cache[rel] = pcl::io::loadPCDFile(dataPath(rel), *c) == 0 ? peers::cloudResolution(c) : 0.0;
  }
  return cache[rel];
}

json pairsJson(const std::vector<std::pair<std::string, double>>& v) {
  json j = json::object();
  for (const auto& [k, x] : v) j[k] = x;
  return j;
}

/// Samples of a scene mesh without resampling: its vertices, normals averaged on them as the
/// pipeline averages its samples.
SurfaceSamples rawSamples(const TriangleMesh& mesh, float d, const PipelineParams& p) {
  TriangleMesh m = mesh;
  if (!m.hasNormals()) m.computeVertexNormals();
  SurfaceSamples s;
  s.points = m.vertices();
  s.normals = m.normals();
  s.triangles.assign(s.points.size(), -1);
  averageSampleNormals(s, p.normal_averaging_radius_factor * d, p.normal_averaging_iterations,
                       p.num_threads);
  return s;
}

struct MethodSpec {
  std::string method;  ///< ours, core, cg_hough, cg_gc, fpfh, inputs
  json variant = json::object();
  int threads = 0;
  std::uint64_t seed = 1;
};

/// Defaults with a variant's overrides: the suites' ablations, and one-off sweeps through
/// `pcl_spinrec_bench --task '{..., "variant": {"support_angle_deg": 60}}'`.
RecognizerParams oursParams(const MethodSpec& m) {
  RecognizerParams p;
  p.pipeline.num_threads = m.threads;
  p.pipeline.seed = m.seed;
  const json& v = m.variant;
  if (v.contains("normal_averaging_iterations"))
    p.pipeline.normal_averaging_iterations = v["normal_averaging_iterations"];
  if (v.contains("coarse_level")) p.pipeline.coarse_level = v["coarse_level"];
  if (v.contains("planar_filter")) p.pipeline.planar_filter = v["planar_filter"];
  if (v.contains("max_planar_fraction")) p.pipeline.max_planar_fraction = v["max_planar_fraction"];
  if (v.contains("support_angle_deg")) p.pipeline.support_angle_deg = v["support_angle_deg"];
  if (v.contains("image_width")) p.pipeline.image_width = v["image_width"];
  if (v.contains("min_consistent_fraction"))
    p.pipeline.recognition.grouping.min_consistent_fraction = v["min_consistent_fraction"];
  if (v.contains("sampling_interval")) p.pipeline.sampling_interval = v["sampling_interval"];
  if (v.contains("max_correspondences"))
    p.pipeline.recognition.correspondences.max_correspondences = v["max_correspondences"];
  if (v.contains("rank_balanced_share"))
    p.pipeline.recognition.correspondences.rank_balanced_share = v["rank_balanced_share"];
  if (v.contains("merge_centroid_factor")) p.merge_centroid_factor = v["merge_centroid_factor"];
  if (v.contains("sparse_model_min_neighbors"))
    p.sparse_model_min_neighbors = v["sparse_model_min_neighbors"];
  if (v.contains("min_valid_fraction"))
    p.pipeline.recognition.verification.min_valid_fraction = v["min_valid_fraction"];
  if (v.contains("scene_image_fraction"))
    p.pipeline.scene_image_fraction = v["scene_image_fraction"];
  if (v.contains("max_surface_continuation"))
    p.max_surface_continuation = v["max_surface_continuation"];
  RecognitionParams& rp = p.pipeline.recognition;
  if (v.contains("line_of_sight_test")) rp.line_of_sight_test = v["line_of_sight_test"];
  if (v.contains("line_of_sight_max_see_through"))
    rp.line_of_sight_max_see_through = v["line_of_sight_max_see_through"];
  if (v.contains("max_free_space_violations"))
    rp.verification.max_free_space_violations = v["max_free_space_violations"];
  if (v.contains("min_normal_spread")) rp.verification.min_normal_spread = v["min_normal_spread"];
  if (v.contains("max_hypotheses")) rp.max_hypotheses = v["max_hypotheses"];
  if (v.contains("line_of_sight_refine")) rp.line_of_sight_refine = v["line_of_sight_refine"];
  if (v.contains("symmetry_extent_tolerance"))
    rp.symmetry_extent_tolerance = v["symmetry_extent_tolerance"];
  if (v.contains("symmetry_min_gain")) rp.symmetry_min_gain = v["symmetry_min_gain"];
  if (v.contains("relative_similarity"))
    rp.correspondences.relative_similarity = v["relative_similarity"];
  if (v.contains("max_extra_model_averaging"))
    p.max_extra_model_averaging = v["max_extra_model_averaging"];
  if (v.contains("drop_enclosed_model_samples"))
    p.pipeline.drop_enclosed_model_samples = v["drop_enclosed_model_samples"];
  return p;
}

/// Found::on_target and Found::correct from the chain's correspondences (not timed).
void countTargetCorrespondences(const Case& c, const PipelineResult& r, float d, Found& f) {
  const auto& ms = r.model_samples.points;
  const auto& ss = r.scene_samples.points;
  const float radius = 2.f * d;
  const Poses symmetries = c.symmetries.empty() ? Poses{Eigen::Matrix4f::Identity()} : c.symmetries;
  for (const TruthPose& t : c.truth) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr posed(new pcl::PointCloud<pcl::PointXYZ>);
    posed->reserve(ms.size());
    for (const auto& p : ms) {
      const Eigen::Vector3f q =
          t.T_scene_model.topLeftCorner<3, 3>() * p + t.T_scene_model.topRightCorner<3, 1>();
      posed->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
    int on = 0, correct = 0;
    if (!posed->empty()) {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(posed);
      pcl::Indices k(1);
      std::vector<float> d2(1);
      for (const auto& m : r.recognition.matches) {
        const Eigen::Vector3f& s = ss[static_cast<std::size_t>(m.scene)];
        if (tree.nearestKSearch(pcl::PointXYZ(s.x(), s.y(), s.z()), 1, k, d2) != 1 ||
            d2[0] > radius * radius)
          continue;
        ++on;
        const Eigen::Vector4f mp = ms[static_cast<std::size_t>(m.model)].homogeneous();
        for (const auto& sym : symmetries)
          if (((t.T_scene_model * sym * mp).head<3>() - s).norm() <= radius) {
            ++correct;
            break;
          }
      }
    }
    f.on_target.push_back(on);
    f.correct.push_back(correct);
  }
}

/// The verification parameters of run `r` of ours on case `c` (its d and the scanner position).
VerificationParams verificationOf(const RecognizerResult& r, const RecognizerParams& p,
                                  const Case& c) {
  VerificationParams vp = p.pipeline.recognition.verification;
  vp.resolution = r.pipeline.sampling_interval;
  vp.has_viewpoint = c.scene.viewpoint.has_value();
  if (vp.has_viewpoint) vp.viewpoint = *c.scene.viewpoint;
  return vp;
}

/// Found::features of our instances: the line-of-sight counts of each final pose
/// (Verifier::lineOfSight() on all its Eq. (2) matches), its verified normal spread, and the
/// fraction of its scene inliers that a better instance already holds.
std::vector<json> instanceFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                   const Case& c) {
  std::vector<json> out;
  if (r.instances.empty()) return out;
  const Verifier verifier(r.pipeline.model_samples, r.pipeline.scene_samples,
                          verificationOf(r, p, c));
  std::set<int> held;  // scene inliers of the better instances
  for (const auto& inst : r.instances) {
    const auto pairs = verifier.matchAll(inst.T_scene_model);
    const LineOfSight sight = verifier.lineOfSight(inst.T_scene_model, pairs);
    const VerificationResult v = verifier.verify(inst.T_scene_model, pairs);
    const SurfaceContinuation continuation = verifier.continuation(inst.T_scene_model, pairs);
    std::size_t shared = 0;
    for (int s : inst.scene_inliers) shared += held.count(s);
    held.insert(inst.scene_inliers.begin(), inst.scene_inliers.end());
    out.push_back(
        {{"model_samples", r.pipeline.model_samples.size()},
         {"matched_all", pairs.size()},
         {"facing", sight.facing},
         {"facing_matched", sight.matched},
         {"surface_behind", sight.surface_behind},
         {"occluded", sight.occluded},
         {"unseen", sight.unseen},
         {"normal_spread", v.normal_spread},
         {"inlier_fraction", inst.inlier_fraction},
         {"scene_inliers", inst.scene_inliers.size()},
         {"matched_scene_samples", continuation.inliers},
         {"bordering", continuation.bordering},
         {"continued", continuation.continued},
         {"shared_with_better",
          inst.scene_inliers.empty()
              ? 0.0
              : static_cast<double>(shared) / static_cast<double>(inst.scene_inliers.size())}});
  }
  return out;
}

/// Found::truth_features: the verifier of `r`'s samples on each true pose of `c`.
std::vector<json> truthFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                const Case& c) {
  std::vector<json> out;
  if (r.pipeline.model_samples.size() == 0 || r.pipeline.scene_samples.size() == 0) return out;
  const Verifier verifier(r.pipeline.model_samples, r.pipeline.scene_samples,
                          verificationOf(r, p, c));
  for (const TruthPose& t : c.truth) {
    const auto pairs = verifier.matchAll(t.T_scene_model);
    const VerificationResult v = verifier.verify(t.T_scene_model, pairs);
    const LineOfSight sight = verifier.lineOfSight(v.T_scene_model, v.pairs);
    const SurfaceContinuation continuation = verifier.continuation(v.T_scene_model, v.pairs);
    out.push_back({{"accepted", v.accepted},
                   {"valid_fraction", v.valid_fraction},
                   {"pairs", v.pairs.size()},
                   {"normal_spread", v.normal_spread},
                   {"free_space_violations", v.free_space_violations},
                   {"facing", sight.facing},
                   {"facing_matched", sight.matched},
                   {"surface_behind", sight.surface_behind},
                   {"occluded", sight.occluded},
                   {"unseen", sight.unseen},
                   {"continuation", continuation.fraction()}});
  }
  return out;
}

/// With the variant key "diagnose_groups": per target, the pose hypotheses of `r`'s own
/// correspondences (hypothesize() again on its samples, as the run grouped them) that lie near
/// the true pose (model centre within 10% of the diameter, rotation within 15 degrees, up to the
/// model's symmetries), their rank, size, correct members and what verification makes of them.
void diagnoseGroups(const RecognizerResult& r, const RecognizerParams& p, const Case& c,
                    std::vector<json>& truth_features) {
  const auto& model = r.pipeline.model_samples;
  const auto& scene = r.pipeline.scene_samples;
  const float d = r.pipeline.sampling_interval;
  const auto& matches = r.pipeline.recognition.matches;
  if (model.size() < 3 || matches.size() < 3 || truth_features.size() != c.truth.size()) return;
  RecognitionParams rp = p.pipeline.recognition;
  rp.sampling_interval = d;
  rp.correspondences.similarity.num_threads = p.pipeline.num_threads;
  Hypotheses hyp;
  RecognitionResult scratch;
  if (!hypothesize(matches, model, scene, rp, hyp, scratch)) return;
  const Verifier verifier(model, scene, verificationOf(r, p, c));
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& q : model.points) centre += q;
  centre /= static_cast<float>(model.size());
  const Poses symmetries = c.symmetries.empty() ? Poses{Eigen::Matrix4f::Identity()} : c.symmetries;
  for (std::size_t g = 0; g < c.truth.size(); ++g) {
    const Eigen::Matrix4f& Tt = c.truth[g].T_scene_model;
    int near = 0, accepted = 0, best_rank = -1, best_size = 0, best_correct = 0;
    float best_valid = 0.f, best_spread = 0.f;
    int best_fsv = -1;
    for (std::size_t k = 0; k < hyp.representatives.size(); ++k) {
      const int h = hyp.representatives[k];
      const Eigen::Matrix4f& T = hyp.groups.groups[h].T_scene_model;
      bool is_near = false;
      for (const auto& sym : symmetries) {
        const Eigen::Matrix4f Ts = Tt * sym;
        const float dc = ((T.topLeftCorner<3, 3>() * centre + T.topRightCorner<3, 1>()) -
                          (Ts.topLeftCorner<3, 3>() * centre + Ts.topRightCorner<3, 1>()))
                             .norm();
        if (dc <= 0.1 * c.diameter && rotationDifferenceDeg(T, Ts) <= 15.0) is_near = true;
      }
      if (!is_near) continue;
      ++near;
      const VerificationResult v = verifier.verify(T, hyp.seeds[h]);
      accepted += v.accepted;
      if (best_rank < 0 || v.valid_fraction > best_valid) {
        best_valid = v.valid_fraction;
        best_spread = v.normal_spread;
        best_fsv = v.free_space_violations;
        if (best_rank < 0) best_rank = static_cast<int>(k);
        best_size = static_cast<int>(hyp.groups.groups[h].members.size());
        best_correct = 0;
        for (int m : hyp.groups.groups[h].members) {
          const Eigen::Vector4f mp = model.points[matches[m].model].homogeneous();
          for (const auto& sym : symmetries)
            if (((Tt * sym * mp).head<3>() - scene.points[matches[m].scene]).norm() <= 2.f * d) {
              ++best_correct;
              break;
            }
        }
      }
    }
    truth_features[g]["groups"] = {{"representatives", hyp.representatives.size()},
                                   {"near", near},
                                   {"near_accepted", accepted},
                                   {"first_near_rank", best_rank},
                                   {"best_valid_fraction", best_valid},
                                   {"best_normal_spread", best_spread},
                                   {"best_free_space_violations", best_fsv},
                                   {"best_size", best_size},
                                   {"best_correct_members", best_correct}};
  }
}

/// One run of method `m` on case `c`; `with_features`: ours also records Found::features (the
/// first run only: the report keeps that run's instances).
Found runMethod(const MethodSpec& m, const Case& c, bool with_features) {
  Found f;
  if (m.method == "ours") {
    RecognizerParams p = oursParams(m);
    Recognizer recognizer(p);
    recognizer.setModel(c.model);
    recognizer.setScene(c.scene);
    const auto t0 = Clock::now();
    const RecognizerResult r = recognizer.recognize();
    f.seconds = since(t0);
    for (const auto& i : r.instances) {
      f.poses.push_back(i.T_scene_model);
      f.support.push_back(i.correspondences);
      f.scores.push_back(i.score);
    }
    if (with_features) {
      f.features = instanceFeatures(r, p, c);
      f.truth_features = truthFeatures(r, p, c);
      countTargetCorrespondences(c, r.pipeline, r.pipeline.sampling_interval, f);
      if (m.variant.value("diagnose_groups", false)) diagnoseGroups(r, p, c, f.truth_features);
    }
    for (const auto& s : r.timings) f.stages[s.stage] = s.seconds;
    f.counts = {{"d", r.pipeline.sampling_interval},
                {"model_samples", r.pipeline.model_samples.size()},
                {"scene_samples", r.pipeline.scene_samples.size()},
                {"model_images", r.pipeline.model_images},
                {"scene_images", r.pipeline.scene_images},
                {"correspondences", r.pipeline.recognition.correspondences},
                {"groups", r.pipeline.recognition.groups},
                {"comparison_gflop", r.pipeline.recognition.comparison_flops * 1e-9},
                {"model_reconstructed", r.model_reconstructed},
                {"extra_model_averaging", r.extra_model_averaging}};
    f.params = {{"defaults", "RecognizerParams{} (pcl_spinrec " PCL_SPINREC_VERSION_STRING ")"},
                {"variant", m.variant},
                {"threads", m.threads}};
    f.reason = r.ok ? r.reason : "not ok: " + r.reason;
    return f;
  }
  if (m.method == "core") {
    // The core chain (no ICP) from samples: uniform samples of model and scene, or the scene's
    // raw mesh vertices ("resample": false), as paper Table 2 compares them.
    RecognizerParams rp = oursParams(m);
    PipelineParams p = rp.pipeline;
    if (c.scene.viewpoint) {
      p.recognition.verification.has_viewpoint = true;
      p.recognition.verification.viewpoint = *c.scene.viewpoint;
    }
    if (!c.model.isMesh() || !c.scene.isMesh()) {
      f.reason = "the core variant needs meshes";
      return f;
    }
    const auto t0 = Clock::now();
    const ResolvedParameters resolved =
        resolveParameters(SurfaceRef{&c.model.mesh}, SurfaceRef{&c.scene.mesh},
                          c.model.mesh.vertices(), c.scene.mesh.vertices(), p, contextOf(p));
    if (!resolved.ok) {
      f.reason = "not ok: " + resolved.reason;
      return f;
    }
    const float d = resolved.d;
    TriangleMesh model = c.model.mesh;
    if (!model.hasNormals()) {
      model.computeVertexNormals();
      model.orientOutward();
    }
    std::string why;
    SurfaceSamples ms = sampleMesh(model, d, p.normal_averaging_iterations, p.num_threads, &why,
                                   p.normal_averaging_radius_factor * d);
    const bool resample = m.variant.value("resample", true);
    SurfaceSamples ss = resample
                            ? sampleMesh(c.scene.mesh, d, p.normal_averaging_iterations,
                                         p.num_threads, &why, p.normal_averaging_radius_factor * d)
                            : rawSamples(c.scene.mesh, d, p);
    const double t_sample = since(t0);
    const std::size_t n_scene = ss.size(), n_model = ms.size();
    const PipelineResult r = recognizeSamples(std::move(ms), std::move(ss), d, p);
    const double t_chain = since(t0);
    countTargetCorrespondences(c, r, d, f);
    f.seconds = t_chain;
    f.stages["samples"] = t_sample;
    for (const auto& s : r.timings) f.stages[s.stage] = s.seconds;
    for (const auto& i : r.recognition.instances) {
      f.poses.push_back(i.T_scene_model);
      f.support.push_back(static_cast<int>(i.correspondences.size()));
    }
    f.counts = {{"d", d},
                {"model_samples", n_model},
                {"scene_samples", n_scene},
                {"scene_images", r.scene_images},
                {"correspondences", r.recognition.correspondences},
                {"groups", r.recognition.groups}};
    f.params = {{"defaults", "PipelineParams{} via recognizeSamples (no ICP)"},
                {"variant", m.variant},
                {"threads", m.threads}};
    f.reason = r.ok ? r.recognition.reason : "not ok: " + r.reason;
    return f;
  }
  if (m.method == "cg_hough" || m.method == "cg_gc" || m.method == "fpfh") {
    // Inputs as a PCL user has them: the scene's points, the model's points (CAD meshes sampled
    // at the scene's resolution) with outward normals. Preparation is not timed.
    const float r_scene = c.scene.resolution();
    const peers::Cloud::Ptr model = peerModel(c.model, r_scene, m.threads);
    const peers::Cloud::Ptr scene = positionsCloud(c.scene, false);
    // Scene normals: PCL's viewpoint rule where the file gives the sensor; else (PLY scans) they
    // are turned like ours, so that no peer loses on orientation alone.
    const peers::Cloud::Ptr oriented =
        c.scene.viewpoint ? peers::Cloud::Ptr() : positionsCloud(c.scene, true);
    const Eigen::Vector3f vp = c.scene.viewpoint.value_or(Eigen::Vector3f::Zero());
    const double r_model = peers::cloudResolution(model);
    peers::PeerResult pr;
    if (m.method == "fpfh") {
      peers::PrerejectiveParams pp;
      const double r_chef = tutorialResolution("pcl/chef.pcd");
      if (r_chef > 0.0) pp.leaf = 0.005 * r_model / r_chef;
      pp.seed = static_cast<unsigned>(m.seed);
      // Variants (a sweep on the generalization suite's tuning split): the leaf as a factor of
      // the scaled tutorial's, the inlier fraction a pose needs.
      pp.leaf *= m.variant.value("leaf_factor", 1.0);
      pp.inlier_fraction = m.variant.value("inlier_fraction", pp.inlier_fraction);
      pr = peers::prerejective(model, scene, vp, m.threads, pp, oriented);
      f.params = pairsJson(pr.parameters);
      f.params["leaf_rule"] = "0.005 m x model resolution / chef.pcd resolution";
      f.params["chef_resolution"] = r_chef;
    } else {
      peers::CgParams cp;
      cp.tutorial_resolution = tutorialResolution("pcl/milk.pcd");
      // Variants (a sweep on the generalization suite's tuning split): the scene keypoint
      // spacing and the grouping size as factors of the tutorial's, the SHOT match distance and
      // the grouping threshold as values.
      const json& v = m.variant;
      cp.scene_ss *= v.value("scene_ss_factor", 1.0);
      cp.cg_size *= v.value("cg_size_factor", 1.0);
      cp.cg_thresh = v.value("cg_thresh", cp.cg_thresh);
      cp.match_max_sq_dist = v.value("match_max_sq_dist", cp.match_max_sq_dist);
      pr = peers::correspondenceGrouping(model, scene, vp, r_model, m.method == "cg_hough",
                                         m.threads, cp, oriented);
      f.params = pairsJson(pr.parameters);
      f.params["scale_rule"] = "tutorial lengths x model resolution / milk.pcd resolution";
      f.params["milk_resolution"] = cp.tutorial_resolution;
    }
    f.params["model_points"] = model->size();
    f.params["scene_points"] = scene->size();
    f.params["threads"] = m.threads;
    f.params["scene_normals"] = c.scene.viewpoint ? "recomputed, toward the file's viewpoint"
                                                  : "recomputed, oriented like ours";
    f.seconds = pr.seconds;
    for (const auto& i : pr.instances) {
      f.poses.push_back(i.T_scene_model);
      f.support.push_back(i.support);
    }
    // Hough / GC return clusters unsorted: best (most correspondences) first, as ours.
    std::vector<std::size_t> order(f.poses.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return f.support[a] > f.support[b]; });
    std::vector<Eigen::Matrix4f> poses;
    std::vector<int> support;
    for (std::size_t i : order) {
      poses.push_back(f.poses[i]);
      support.push_back(f.support[i]);
    }
    f.poses = poses;
    f.support = support;
    // Their confidence: the correspondences (CG) or inliers (FPFH) behind the pose.
    f.scores.assign(support.begin(), support.end());
    f.stages = pairsJson(pr.stages);
    f.counts = pairsJson(pr.counts);
    return f;
  }
  if (m.method == "ppf") {
    // OpenCV's PPF: the model as the other peers get it, the scene's points with their normals
    // (toward the scanner: a TLS mesh has them; a cloud's are PCA normals turned like ours).
    if (!peers::ppfAvailable()) {
      f.reason = "not built: no OpenCV surface_matching (libopencv-contrib-dev)";
      return f;
    }
    const peers::Cloud::Ptr model = peerModel(c.model, c.scene.resolution(), m.threads);
    const peers::Cloud::Ptr scene = positionsCloud(c.scene, true);
    const peers::PeerResult pr = peers::ppfMatch(model, scene, m.threads);
    f.seconds = pr.seconds;
    for (const auto& i : pr.instances) {
      f.poses.push_back(i.T_scene_model);
      f.support.push_back(i.support);
      f.scores.push_back(i.support);  // votes
    }
    f.params = pairsJson(pr.parameters);
    f.params["model_points"] = model->size();
    f.params["scene_points"] = scene->size();
    f.params["threads"] = m.threads;
    f.stages = pairsJson(pr.stages);
    f.counts = pairsJson(pr.counts);
    return f;
  }
  f.reason = "unknown method " + m.method;
  return f;
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

double fractionWithin(const SurfaceInput& model, const SurfaceInput& scene,
                      const Eigen::Matrix4f& T, float radius) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr s(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : scene.positions()) s->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(s);
  const std::vector<Eigen::Vector3f> mp = model.positions();
  std::vector<int> k(1);
  std::vector<float> d2(1);
  int near = 0;
  for (const auto& p : mp) {
    const Eigen::Vector3f q = T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
    near += tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, k, d2) == 1 &&
            d2[0] <= radius * radius;
  }
  return mp.empty() ? 0.0 : static_cast<double>(near) / static_cast<double>(mp.size());
}

json evaluate(const Case& c, const Found& f) {
  json e;
  e["instances"] = f.poses.size();
  if (c.metric == "none") {
    e["found"] = nullptr;
    e["fraction_within_3mm"] =
        f.poses.empty() ? 0.0 : fractionWithin(c.model, c.scene, f.poses.front(), 0.003f);
    return e;
  }
  std::vector<TruthPose> all_truth = c.truth;
  all_truth.insert(all_truth.end(), c.ignored.begin(), c.ignored.end());
  std::vector<evaluation::PoseDistance> distances;  // "adds": against each true pose
  if (c.metric == "adds")
    for (const TruthPose& t : all_truth) distances.emplace_back(c.adds_points, t.T_scene_model);
  auto within = [&](double dt, double dr) {
    return c.metric == "adds" ? dt <= c.adds_fraction * c.diameter : dt <= c.max_t && dr <= c.max_r;
  };
  // dt: ADD-S for "adds", else the translation (of the centroid for "centroid"); dr: the
  // symmetry-aware rotation error (0 for "centroid").
  auto error = [&](const Eigen::Matrix4f& est, std::size_t g, double* dt, double* dr) {
    const TruthPose& t = all_truth[g];
    if (c.metric == "adds") {
      *dt = distances[g].adds(est);
      double t_err = 0.0;
      symmetricPoseError(est, t.T_scene_model, c.symmetries, dr, &t_err);
    } else if (c.metric == "centroid") {
      const Eigen::Vector4f h(c.centroid.x(), c.centroid.y(), c.centroid.z(), 1.f);
      *dt = (est * h - t.T_scene_model * h).norm();
      *dr = 0.0;
    } else {
      symmetricPoseError(est, t.T_scene_model, c.symmetries, dr, dt);
    }
  };
  const std::vector<int> truth_of = evaluation::matchInstances(
      f.poses.size(), c.truth.size(), [&](std::size_t k, std::size_t g, double* dt) {
        double dr = 0.0;
        error(f.poses[k], g, dt, &dr);
        return within(*dt, dr);
      });
  std::vector<int> match_of_truth(c.truth.size(), -1);
  for (std::size_t k = 0; k < truth_of.size(); ++k)
    if (truth_of[k] >= 0)
      match_of_truth[static_cast<std::size_t>(truth_of[k])] = static_cast<int>(k);
  const int found = evaluation::countMatches(truth_of, c.truth.size()).found;
  // Each instance: true (matched a counted target), ignored (on a target too hidden to count),
  // or false; with its score, for precision-recall.
  int ignored = 0;
  json detections = json::array();
  for (std::size_t k = 0; k < f.poses.size(); ++k) {
    std::string label = "false";
    if (std::find(match_of_truth.begin(), match_of_truth.end(), static_cast<int>(k)) !=
        match_of_truth.end()) {
      label = "true";
    } else {
      for (std::size_t g = c.truth.size(); g < all_truth.size(); ++g) {
        double dt = 0, dr = 0;
        error(f.poses[k], g, &dt, &dr);
        if (within(dt, dr)) {
          label = "ignored";
          ++ignored;
          break;
        }
      }
    }
    detections.push_back(
        {{"score", k < f.scores.size() ? f.scores[k] : static_cast<double>(f.support[k])},
         {"label", label}});
    if (k < f.features.size()) detections.back()["features"] = f.features[k];
  }
  json per = json::array();
  for (std::size_t g = 0; g < c.truth.size(); ++g) {
    // The matched instance, or else the nearest one (by translation), to show how far off.
    int k = match_of_truth[g];
    double dt = -1, dr = -1;
    if (k >= 0) {
      error(f.poses[k], g, &dt, &dr);
    } else {
      for (std::size_t i = 0; i < f.poses.size(); ++i) {
        double t = 0, r = 0;
        error(f.poses[i], g, &t, &r);
        if (dt < 0 || t < dt) {
          dt = t;
          dr = r;
          k = static_cast<int>(i);
        }
      }
    }
    per.push_back({{"truth", c.truth[g].name},
                   {"found", match_of_truth[g] >= 0},
                   {"instance", k},
                   {"support", k >= 0 ? f.support[k] : 0},
                   {"translation_error", dt},
                   {"rotation_error_deg", dr}});
    if (c.metric == "adds" && dt >= 0.0) per.back()["adds_over_diameter"] = dt / c.diameter;
    if (g < f.on_target.size()) {
      per.back()["correspondences_on_target"] = f.on_target[g];
      per.back()["correspondences_correct"] = f.correct[g];
    }
    if (g < f.truth_features.size()) per.back()["truth_pose"] = f.truth_features[g];
  }
  e["found"] = found;
  e["missed"] = static_cast<int>(c.truth.size()) - found;
  e["false"] = static_cast<int>(f.poses.size()) - found - ignored;
  e["ignored"] = ignored;
  e["targets"] = per;
  e["detections"] = detections;
  if (c.metric == "adds")
    e["tolerance"] = {{"metric", "adds"},
                      {"adds_fraction_of_diameter", c.adds_fraction},
                      {"diameter", c.diameter}};
  else
    e["tolerance"] = {{"metric", c.metric}, {"translation", c.max_t}, {"rotation_deg", c.max_r}};
  return e;
}

/// The child: prepares the cases of `task`, runs the method `runs` times, prints one JSON line.
int runTask(const std::string& text) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  json task = json::parse(text);
  std::vector<Case> cases;
  std::string why;
  const auto t0 = Clock::now();
  const std::string dataset = task.at("dataset");
  const bool ok = dataset == "sim"              ? simCases(task, cases, &why)
                  : dataset == "generalization" ? generalizationCases(task, cases, &why)
                                                : realCases(task, cases, &why);
  json out;
  out["input_seconds"] = since(t0);
  if (!ok) {
    out["error"] = why;
    std::cout << out.dump() << std::endl;
    return 3;
  }
  MethodSpec m;
  m.method = task.at("method");
  m.variant = task.value("variant", json::object());
  m.threads = task.value("threads", 0);
  m.seed = task.value("seed", 1);
  json per_case = json::array();
  if (m.method != "inputs") {
    const int runs = task.value("runs", 3);
    for (const auto& c : cases) {
      json runs_j = json::array();
      json first;
      for (int r = 0; r < runs; ++r) {
        std::fprintf(stderr, "  %s %s run %d/%d ...\n", c.name.c_str(), m.method.c_str(), r + 1,
                     runs);
        const Found f = runMethod(m, c, r == 0);
        json rj = {{"seconds", f.seconds}, {"stages", f.stages}};
        if (r == 0) {
          first = {{"evaluation", evaluate(c, f)},
                   {"info", c.info},
                   {"counts", f.counts},
                   {"params", f.params},
                   {"reason", f.reason}};
          // Every reported pose, row-major (the before/after comparisons of a refactoring:
          // scripts/compare_poses.py).
          json poses = json::array();
          for (const auto& T : f.poses) {
            json row = json::array();
            for (int i = 0; i < 4; ++i)
              for (int j = 0; j < 4; ++j) row.push_back(T(i, j));
            poses.push_back(row);
          }
          first["poses"] = poses;
        } else {
          // Deterministic for a seed: later runs must find the same instances.
          rj["instances"] = f.poses.size();
        }
        runs_j.push_back(rj);
        // Partial report after every run: a time-out keeps what was measured.
        json partial = out;
        partial["cases"] = per_case;
        json cur = first;
        cur["case"] = c.name;
        cur["runs"] = runs_j;
        partial["cases"].push_back(cur);
        partial["partial"] = true;
        std::cout << partial.dump() << std::endl;
      }
      first["case"] = c.name;
      first["runs"] = runs_j;
      per_case.push_back(first);
    }
  }
  out["cases"] = per_case;
  std::cout << out.dump() << std::endl;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// The parent: suites, child processes, aggregation, reports.

struct ChildResult {
  bool timed_out = false;
  int status = 0;
  double seconds = 0.0;
  double peak_mib = 0.0;
  json output;
};

ChildResult runChild(const std::vector<std::string>& args, double timeout_s) {
  ChildResult res;
  int fd[2];
  if (pipe(fd) != 0) {
    res.status = -1;
    return res;
  }
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fd[1]);
  std::string text;
  char buf[65536];
  for (;;) {
    const double left = timeout_s - since(t0);
    if (left <= 0) {
      kill(pid, SIGKILL);
      res.timed_out = true;
      break;
    }
    pollfd p{fd[0], POLLIN, 0};
    const int n = poll(&p, 1, static_cast<int>(std::min(left, 1.0) * 1000) + 1);
    if (n > 0) {
      const ssize_t got = read(fd[0], buf, sizeof buf);
      if (got <= 0) break;
      text.append(buf, static_cast<std::size_t>(got));
    }
  }
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  res.seconds = since(t0);
  res.peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kB on Linux
  res.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  // The last complete JSON line (a killed child may leave a partial one after it).
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;
    try {
      res.output = json::parse(line);
    } catch (const std::exception&) {
    }
  }
  return res;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Job {
  std::string label;  ///< row label (method / variant)
  json task;
  std::string baseline;  ///< label of the row its time ratio is against ("" = none)
};

struct Options {
  std::string suite, size = "smoke", out = "bench/results", gbench_dir;
  int runs = 0, threads = 2;
  double timeout = 0, budget = 0;
  double peer_timeout = 0;  ///< limit of a peer's measurement (they can take very long)
  /// generalization suite: its methods (default ours and PCL's three; "ppf" = OpenCV's PPF) and
  /// scene seeds (default 1-60; smoke 1 and 31).
  std::vector<std::string> methods;
  std::vector<int> seeds;
  std::string from_json;          ///< rewrite the reports of this earlier run's JSON, run nothing
  json variant = json::object();  ///< generalization suite: parameter overrides for every job
};

json simTask(const std::string& preset, const std::string& model, double factor) {
  return {{"dataset", "sim"}, {"preset", preset}, {"model", model}, {"resolution_factor", factor}};
}

const char* kPeerNames[] = {"cg_hough", "cg_gc", "fpfh"};

/// Ours first for every data set (the rows that matter most get the suite's budget first),
/// then the peers.
void addOurs(std::vector<Job>& jobs, const std::string& prefix, const json& base) {
  json t = base;
  t["method"] = "inputs";
  jobs.push_back({prefix + "inputs", t, ""});
  t["method"] = "ours";
  jobs.push_back({prefix + "ours", t, ""});
}
void addPeers(std::vector<Job>& jobs, const std::string& prefix, const json& base) {
  json t = base;
  for (const char* p : kPeerNames) {
    t["method"] = p;
    jobs.push_back({prefix + p, t, prefix + "ours"});
  }
}

/// The peers' parameters on the generalization suite, as chosen on its tuning split (scenes
/// 1-30) by the sweep of docs/results.md (`--variant`): the variant with the highest average
/// precision there. Lengths are factors of the tutorials' scaled ones (runMethod()). CG + Hough
/// and FPFH + prerejective keep their tutorials' parameters: no variant tried did better.
const std::map<std::string, json> kGeneralizationPeerVariants = {
    {"cg_gc", {{"match_max_sq_dist", 0.5}, {"scene_ss_factor", 0.33}}}};

std::vector<Job> suiteJobs(const Options& o) {
  const bool full = o.size == "full";
  std::vector<Job> jobs;
  if (o.suite == "paper_table1") {
    const double f = full ? 1.0 : 0.15;
    const std::vector<std::pair<std::string, json>> sets = {
        {"case1/", simTask("case1", "carton", f)},
        {"case2/", simTask("case2", "jig", f)},
        {"case3/", simTask("case3", "force_feedback_device", full ? 1.0 : 0.1)}};
    // Per case ours then the peers: the peers of case 1 and 2 run in the same suite even when
    // case 3 (4.8M scan vertices) uses up the budget.
    for (const auto& [prefix, t] : sets) {
      addOurs(jobs, prefix, t);
      addPeers(jobs, prefix, t);
    }
  } else if (o.suite == "paper_table2") {
    json t = simTask("distance_sweep", "force_feedback_device", full ? 1.0 : 0.25);
    t["method"] = "inputs";
    jobs.push_back({"inputs", t, ""});
    t["method"] = "core";
    t["variant"] = {{"resample", true}};
    jobs.push_back({"with_sampling", t, ""});
    t["variant"] = {{"resample", false}};
    jobs.push_back({"without_sampling", t, "with_sampling"});
  } else if (o.suite == "ablation") {
    json t = simTask("case1", "carton", full ? 1.0 : 0.15);
    t["method"] = "inputs";
    jobs.push_back({"inputs", t, ""});
    t["method"] = "ours";
    jobs.push_back({"default", t, ""});
    const std::vector<std::pair<std::string, json>> variants = {
        {"no_normal_averaging", {{"normal_averaging_iterations", 0}}},
        {"no_mrr (full-resolution comparison)", {{"coarse_level", 0}}},
        {"no_flat_image_filter", {{"max_planar_fraction", 1.0}}},
        {"with_planar_filter (4.5)", {{"planar_filter", true}}}};
    for (const auto& [name, v] : variants) {
      t["variant"] = v;
      jobs.push_back({name, t, "default"});
    }
    t["method"] = "core";
    t["variant"] = {{"resample", true}};
    jobs.push_back({"core_with_resampling", t, ""});
    t["variant"] = {{"resample", false}};
    jobs.push_back({"core_without_resampling", t, "core_with_resampling"});
  } else if (o.suite == "real") {
    // The PCL milk pair, chef in the UWA scan, the YCB-Video frame; the 10 bunny scans are the
    // real_bunny suites (with PCL's FPFH at 13 s a scan, all four methods on all ten scans
    // would take 11 minutes, over the 10 a suite may take).
    std::vector<std::pair<std::string, json>> sets = {{"milk/", {{"dataset", "milk"}}}};
    if (full) {
      sets.push_back({"chef/", {{"dataset", "chef"}}});
      sets.push_back({"ycb/", {{"dataset", "ycb"}}});
    }
    for (const auto& [prefix, t] : sets) {
      addOurs(jobs, prefix, t);
      addPeers(jobs, prefix, t);
    }
  } else if (o.suite == "generalization") {
    // simulation/benchmark_scenes.h: seeds 1-30 the tuning split, 31-60 the evaluation split;
    // smoke: one scene of each at half the angular resolution. Ours on every scene first, then
    // each peer on every scene (so that a budget cut takes peers' rows, not ours).
    std::vector<int> seeds = o.seeds;
    if (seeds.empty())
      for (int k = 1; k <= 60; ++k)
        if (full || k == 1 || k == 31) seeds.push_back(k);
    std::vector<std::string> methods = o.methods;
    if (methods.empty()) {
      methods.push_back("ours");
      for (const char* p : kPeerNames) methods.push_back(p);
    }
    for (const auto& m : methods)
      for (int k : seeds) {
        const std::string prefix = "scene_" + std::to_string(k) + "/";
        json t = {{"dataset", "generalization"},
                  {"scene_seed", k},
                  {"resolution_factor", full ? 1.0 : 0.5},
                  {"method", m}};
        const auto tuned = kGeneralizationPeerVariants.find(m);
        if (!o.variant.empty())
          t["variant"] = o.variant;
        else if (tuned != kGeneralizationPeerVariants.end())
          t["variant"] = tuned->second;
        jobs.push_back({prefix + m, t, m == "ours" ? "" : prefix + "ours"});
      }
  } else if (o.suite == "real_bunny" || o.suite == "real_bunny_6_10") {
    // The Stanford bunny scans 1-5 (real_bunny) and 6-10 (real_bunny_6_10) of
    // gt_model_T_scan.txt; smoke: the first scan of each half.
    const bool second = o.suite == "real_bunny_6_10";
    const json t = {{"dataset", "bunny"}, {"first", second ? 5 : 0}, {"limit", full ? 5 : 1}};
    addOurs(jobs, "bunny/", t);
    addPeers(jobs, "bunny/", t);
  }
  return jobs;
}

std::string fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

/// The components suite: the Google Benchmark binaries, their JSON, one table.
int runComponents(const Options& o, json& report, std::string& md) {
  const bool full = o.size == "full";
  struct Bin {
    std::string dir, name, filter;
    std::vector<std::string> args;
  };
  // Smoke: the smallest inputs of each (the fast-marching scan at 400 x 300 rays, with d scaled
  // like the ray spacing, 2300 / 400 x 4 mm: the output count goes with area / d²).
  const std::vector<Bin> bins = {
      {"spin_image",
       "bench_spin_image",
       full ? "." : "Estimation/keypoints:10000|Pcl153/keypoints:10000/threads:2",
       {}},
      {"fast_marching", "bench_fast_marching", ".",
       full ? std::vector<std::string>{}
            : std::vector<std::string>{"--columns=400", "--rows=300", "--interval=0.023"}},
      {"recognition",
       "bench_recognition",
       full ? "EigenSgemm|SimilarityAllPairs|Correspondences" : "EigenSgemm|SimilarityAllPairs",
       {}}};
  md += "| benchmark | real time (median) | unit | counters |\n|---|---:|---|---|\n";
  json all = json::array();
  for (const auto& b : bins) {
    const std::string exe = (fs::path(o.gbench_dir) / b.dir / b.name).string();
    if (!fs::exists(exe)) {
      md += "| " + b.name + " | not built | | |\n";
      continue;
    }
    const std::string json_path = (fs::path(o.out) / ("components_" + b.name + ".json")).string();
    std::vector<std::string> args = {exe,
                                     "--benchmark_filter=" + b.filter,
                                     "--benchmark_repetitions=3",
                                     "--benchmark_report_aggregates_only=true",
                                     "--benchmark_out_format=json",
                                     "--benchmark_out=" + json_path};
    args.insert(args.end(), b.args.begin(), b.args.end());
    std::fprintf(stderr, "components: %s\n", b.name.c_str());
    const ChildResult r = runChild(args, o.timeout);
    std::ifstream in(json_path);
    json j;
    try {
      in >> j;
    } catch (const std::exception&) {
      md += "| " + b.name + " | " + (r.timed_out ? "time-out" : "failed") + " | | |\n";
      continue;
    }
    for (const auto& bm : j["benchmarks"]) {
      if (bm.value("aggregate_name", "") != "median") continue;
      std::string counters;
      for (auto it = bm.begin(); it != bm.end(); ++it) {
        static const std::vector<std::string> skip = {"name",
                                                      "run_name",
                                                      "run_type",
                                                      "repetitions",
                                                      "threads",
                                                      "aggregate_name",
                                                      "real_time",
                                                      "cpu_time",
                                                      "time_unit",
                                                      "iterations",
                                                      "family_index",
                                                      "per_family_instance_index",
                                                      "repetition_index",
                                                      "aggregate_unit"};
        if (std::find(skip.begin(), skip.end(), it.key()) != skip.end()) continue;
        if (it->is_number()) counters += it.key() + "=" + fmt("%.4g", it->get<double>()) + " ";
      }
      md += "| " + bm["name"].get<std::string>() + " | " +
            fmt("%.4g", bm["real_time"].get<double>()) + " | " + bm.value("time_unit", "") + " | " +
            counters + "|\n";
      all.push_back(bm);
    }
    report["peak_mib"][b.name] = r.peak_mib;
  }
  report["benchmarks"] = all;
  return 0;
}

/// The row's cases by name (empty when the row did not run).
std::map<std::string, json> casesOf(const json& row) {
  std::map<std::string, json> out;
  if (row.contains("cases"))
    for (const auto& c : row["cases"]) out[c["case"].get<std::string>()] = c;
  return out;
}

std::string methodOf(const std::string& label) {
  const auto slash = label.rfind('/');
  return slash == std::string::npos ? label : label.substr(slash + 1);
}

/// gnuplot data: <suite>_time.dat (case x method median seconds, "?" = missing) and
/// <suite>_stages.dat (our stages per case), plus the suite's own comparison tables in `md`.
/// Average precision of detections (score, true?) against `positives` targets: the area under
/// the precision-recall curve with precision made monotone (PASCAL VOC's all-points rule).
/// Writes the curve's points into `curve` (recall, precision), best score first.
double averagePrecision(std::vector<std::pair<double, bool>> detections, int positives,
                        std::vector<std::pair<double, double>>* curve) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> recall, precision;
  int tp = 0, fp = 0;
  for (const auto& [score, is_true] : detections) {
    (is_true ? tp : fp)++;
    recall.push_back(positives > 0 ? static_cast<double>(tp) / positives : 0.0);
    precision.push_back(static_cast<double>(tp) / (tp + fp));
  }
  if (curve) {
    curve->clear();
    for (std::size_t i = 0; i < recall.size(); ++i) curve->push_back({recall[i], precision[i]});
  }
  for (std::size_t i = precision.size(); i-- > 1;)
    precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double ap = 0.0, last = 0.0;
  for (std::size_t i = 0; i < recall.size(); ++i) {
    ap += (recall[i] - last) * precision[i];
    last = recall[i];
  }
  return ap;
}

/// The generalization suite's tables: per split and method (recall, false instances per scene,
/// average precision, median time), per object, and the precision-recall curves
/// (generalization_pr_<split>.dat, one gnuplot block per method).
void writeGeneralization(const Options& o, const json& rows, std::string& md) {
  struct Tally {
    int targets = 0, found = 0, false_instances = 0, cases = 0;
    std::set<int> scenes;
    std::vector<std::pair<double, bool>> detections;
    std::vector<double> seconds;
  };
  std::vector<std::string> methods;
  std::map<std::string, std::map<std::string, Tally>> by_split, by_object;  // method -> key
  std::map<std::string, std::string> split_of_object;
  for (const auto& row : rows) {
    const std::string m = methodOf(row["label"]);
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
    if (!row.contains("cases")) continue;
    for (const auto& c : row["cases"]) {
      const json& e = c["evaluation"];
      const json& info = c["info"];
      const std::string split = info["split"], object = info["object"];
      split_of_object[object] = split;
      for (Tally* t : {&by_split[m][split], &by_object[m][object]}) {
        t->targets += e["found"].get<int>() + e["missed"].get<int>();
        t->found += e["found"].get<int>();
        t->false_instances += e["false"].get<int>();
        t->cases += 1;
        t->scenes.insert(info["scene_seed"].get<int>());
        t->seconds.push_back(c["median_s"]);
        for (const auto& d : e["detections"])
          if (d["label"] != "ignored") t->detections.push_back({d["score"], d["label"] == "true"});
      }
    }
  }
  auto pct = [](int a, int b) {
    return b > 0 ? fmt("%.1f", 100.0 * a / b) + "%" : std::string("-");
  };
  md +=
      "\n## Generalization: recall and false instances per split\n\n"
      "A target counts when >= 25% of the points it would get alone are seen and it has >= 300 "
      "scan points; found: ADD-S <= 10% of the object's diameter (BOP). An instance on a target "
      "that does not count is neither found nor false. False instances per scene: over the "
      "scenes in which the method ran (every query model of the scene, one of them absent from "
      "it). AP: area under the precision-recall curve over the method's own instance score "
      "(ours: the verification score; PCL's CG: correspondences in the cluster; FPFH: inliers).\n\n"
      "| split | method | scenes | targets | found | recall | false | false / scene | AP | median "
      "s per model |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const std::string split : {"tuning", "evaluation"}) {
    // One gnuplot block per method: a header line ("recall" and the method), then the curve.
    std::ofstream pr(fs::path(o.out) / ("generalization_pr_" + split + ".dat"));
    for (const auto& m : methods) {
      if (!by_split[m].count(split)) {
        md += "| " + split + " | " + m + " | 0 | | | not run | | | | |\n";
        continue;
      }
      const Tally& t = by_split[m][split];
      std::vector<std::pair<double, double>> curve;
      const double ap = averagePrecision(t.detections, t.targets, &curve);
      const double scenes = static_cast<double>(t.scenes.size());
      md += "| " + split + " | " + m + " | " + std::to_string(t.scenes.size()) + " | " +
            std::to_string(t.targets) + " | " + std::to_string(t.found) + " | " +
            pct(t.found, t.targets) + " | " + std::to_string(t.false_instances) + " | " +
            fmt("%.2f", t.false_instances / scenes) + " | " + fmt("%.3f", ap) + " | " +
            fmt("%.2f", median(t.seconds)) + " |\n";
      pr << "recall " << m << '\n';
      for (const auto& [r, p] : curve) pr << r << ' ' << p << '\n';
      pr << "\n\n";
    }
  }
  md +=
      "\n## Generalization per object\n\nfound / targets (false instances) per method; the "
      "false ones include those in scenes where the object is absent.\n\n| split | object |";
  for (const auto& m : methods) md += " " + m + " |";
  md += "\n|---|---|";
  for (std::size_t k = 0; k < methods.size(); ++k) md += "---:|";
  md += "\n";
  for (const std::string split : {"tuning", "evaluation"})
    for (const auto& [object, sp] : split_of_object) {
      if (sp != split) continue;
      md += "| " + split + " | " + object + " |";
      for (const auto& m : methods) {
        if (!by_object[m].count(object)) {
          md += " - |";
          continue;
        }
        const Tally& t = by_object[m][object];
        md += " " + std::to_string(t.found) + " / " + std::to_string(t.targets) + " (" +
              std::to_string(t.false_instances) + ") |";
      }
      md += "\n";
    }
}

void writeSuiteExtras(const Options& o, const json& rows, std::string& md) {
  if (o.suite == "generalization") {
    writeGeneralization(o, rows, md);
    return;
  }
  std::vector<std::string> methods, case_names;
  std::map<std::string, std::map<std::string, double>> t;  // case -> method -> s
  std::map<std::string, json> stages;                      // case -> stages of ours/default
  for (const auto& row : rows) {
    const std::string m = methodOf(row["label"]);
    if (m == "inputs") continue;
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
    for (const auto& [name, c] : casesOf(row)) {
      if (std::find(case_names.begin(), case_names.end(), name) == case_names.end())
        case_names.push_back(name);
      t[name][m] = c["median_s"];
      if (m == "ours" || m == "default" || m == "with_sampling") stages[name] = c["median_stages"];
    }
  }
  // Cases of rows that did not run still get a line (all "?").
  std::ofstream td(fs::path(o.out) / (o.suite + "_time.dat"));
  td << "case";
  for (const auto& m : methods) td << ' ' << '"' << m << '"';
  td << '\n';
  for (const auto& cn : case_names) {
    td << '"' << cn << '"';
    for (const auto& m : methods) {
      const auto it = t[cn].find(m);
      td << ' ' << (it == t[cn].end() ? std::string("?") : fmt("%.4f", it->second));
    }
    td << '\n';
  }
  std::vector<std::string> stage_names;
  for (const auto& [cn, st] : stages)
    for (auto it = st.begin(); it != st.end(); ++it)
      if (std::find(stage_names.begin(), stage_names.end(), it.key()) == stage_names.end())
        stage_names.push_back(it.key());
  std::ofstream sd(fs::path(o.out) / (o.suite + "_stages.dat"));
  sd << "case";
  for (const auto& s : stage_names) sd << " \"" << s << '"';
  sd << '\n';
  for (const auto& cn : case_names) {
    if (!stages.count(cn)) continue;
    sd << '"' << cn << '"';
    for (const auto& s : stage_names)
      sd << ' ' << (stages[cn].contains(s) ? fmt("%.4f", stages[cn][s].get<double>()) : "0");
    sd << '\n';
  }

  if (o.suite == "paper_table1") {
    struct Paper {
      std::string c, found;
      double seconds;
    };
    const std::vector<Paper> paper = {
        {"case1", "2 of 4", 175}, {"case2", "1 of 1", 559}, {"case3", "1 of 1", 780}};
    md +=
        "\n## Next to the paper (Table 1; Core 2 Quad 2.4 GHz)\n\n| case | paper found | paper "
        "time s | method | found | time s | paper / ours time "
        "|\n|---|---|---:|---|---|---:|---:|\n";
    for (const auto& p : paper)
      for (const auto& row : rows) {
        const std::string label = row["label"];
        if (label.rfind(p.c + "/", 0) != 0 || methodOf(label) == "inputs") continue;
        const auto cs = casesOf(row);
        std::string found = row.value("status", std::string("?")), time = "-", ratio = "-";
        if (cs.count(p.c)) {
          const json& e = cs.at(p.c)["evaluation"];
          found = std::to_string(e["found"].get<int>()) + " of " +
                  std::to_string(e["found"].get<int>() + e["missed"].get<int>()) + " (" +
                  std::to_string(e["false"].get<int>()) + " false)";
          const double s = cs.at(p.c)["median_s"];
          time = fmt("%.2f", s);
          ratio = fmt("%.1f", p.seconds / s);
        }
        md += "| " + p.c + " | " + p.found + " | " + fmt("%.0f", p.seconds) + " | " +
              methodOf(label) + " | " + found + " | " + time + " | " + ratio + " |\n";
      }
  }
  if (o.suite == "ablation") {
    md +=
        "\n## Next to the paper (§5.2-5.3)\n\nPaper: the coarse-to-fine MRR comparison took 18.7% "
        "of the time of the full-resolution one; point filtering brought the time to 63%. Here: "
        "each variant's time over the default's (same run) in the `x baseline` column below; "
        "`no_mrr` over `default` is the inverse of the paper's 18.7% (i.e. 5.3 there), "
        "`with_planar_filter` over `default` compares with 0.63. The comparison stage alone: "
        "ablation_stages.dat / .png.\n";
  }
  if (o.suite == "paper_table2") {
    const int before[] = {71, 51, 88, 25, 0, 1}, after[] = {385, 245, 215, 260, 142, 68};
    std::map<std::string, json> with, without;
    for (const auto& row : rows) {
      const auto cs = casesOf(row);
      if (!cs.count("distance_sweep")) continue;
      auto& dst = row["label"] == "with_sampling" ? with : without;
      for (const auto& tj : cs.at("distance_sweep")["evaluation"]["targets"])
        dst[tj["truth"].get<std::string>()] = tj;
    }
    md +=
        "\n## Next to the paper (Table 2)\n\nOurs: recognized or not, then the correspondences "
        "of the whole scene (the capped list grouping starts from) whose scene point lies on "
        "that device (within 2 d of its model samples posed by the ground truth) / of those, the "
        "correct ones (the ground truth maps their model point within 2 d of the scene point). "
        "The paper counts correspondences to the object.\n\n| distance | paper before "
        "sampling | paper after | ours without sampling: recognized, on device / correct | ours "
        "with sampling: recognized, on device / correct |\n|---|---:|---:|---|---|\n";
    std::ofstream dd(fs::path(o.out) / "paper_table2_distance.dat");
    dd << "distance paper_before paper_after ours_without ours_with found_without found_with "
          "on_without on_with\n";
    for (int k = 0; k < 6; ++k) {
      const std::string name = "device_" + std::to_string(k + 2) + "m";
      auto cell = [&](std::map<std::string, json>& m, int* correct, int* on, int* found) {
        *correct = *on = *found = 0;
        if (!m.count(name)) return std::string("not run");
        const json& tj = m[name];
        *found = tj["found"].get<bool>();
        *on = tj.value("correspondences_on_target", 0);
        *correct = tj.value("correspondences_correct", 0);
        return std::string(*found ? "yes" : "no") + ", " + std::to_string(*on) + " / " +
               std::to_string(*correct);
      };
      int c_wo = 0, c_w = 0, o_wo = 0, o_w = 0, f_wo = 0, f_w = 0;
      const std::string t_wo = cell(without, &c_wo, &o_wo, &f_wo),
                        t_w = cell(with, &c_w, &o_w, &f_w);
      md += "| " + std::to_string(k + 2) + " m | " + std::to_string(before[k]) + " | " +
            std::to_string(after[k]) + " | " + t_wo + " | " + t_w + " |\n";
      dd << k + 2 << ' ' << before[k] << ' ' << after[k] << ' ' << c_wo << ' ' << c_w << ' ' << f_wo
         << ' ' << f_w << ' ' << o_wo << ' ' << o_w << '\n';
    }
    md += "\nPaper: recognized up to 6 m with sampling, up to 4 m without.\n";
  }
}

int runSuite(const Options& o, const std::string& self) {
  fs::create_directories(o.out);
  const auto t_suite = Clock::now();
  json report;
  report["suite"] = o.suite;
  report["size"] = o.size;
  report["version"] = PCL_SPINREC_VERSION_STRING;
  report["threads"] = o.threads;
  report["runs"] = o.runs;
  report["timeout_s"] = o.timeout;
  report["budget_s"] = o.budget;
  report["peer_timeout_s"] = o.peer_timeout;
  {
    std::ifstream cpu("/proc/cpuinfo");
    std::string line;
    while (std::getline(cpu, line))
      if (line.rfind("model name", 0) == 0) {
        report["cpu"] = line.substr(line.find(':') + 2);
        break;
      }
    report["hardware_threads"] = std::thread::hardware_concurrency();
  }
  std::string md = "# Suite " + o.suite + " (" + o.size + ")\n\n";
  if (o.suite == "components")
    md += "pcl_spinrec " PCL_SPINREC_VERSION_STRING ", " + report.value("cpu", std::string("?")) +
          ": the Google Benchmark binaries of bench/, median of 3 repetitions each.\n\n";
  else
    md += "pcl_spinrec " PCL_SPINREC_VERSION_STRING ", " + report.value("cpu", std::string("?")) +
          ", " + std::to_string(o.threads) + " threads, median of " + std::to_string(o.runs) +
          " runs per row; peak memory = max RSS of the row's child process (inputs included: "
          "see the `inputs` rows).\n\n";
  if (o.suite == "components") {
    runComponents(o, report, md);
  } else {
    const std::vector<Job> jobs = suiteJobs(o);
    if (jobs.empty()) {
      std::cerr << "pcl_spinrec_bench: unknown suite '" << o.suite
                << "' (paper_table1, paper_table2, ablation, real, real_bunny, real_bunny_6_10, "
                   "generalization, components)\n";
      return 2;
    }
    json rows = json::array();
    std::map<std::string, std::map<std::string, double>> time_of;  // label -> case -> median
    if (!o.from_json.empty()) {
      // Only the reports again, from an earlier run's JSON (its rows, machine and version).
      std::ifstream in(o.from_json);
      json old;
      try {
        in >> old;
        rows = old.at("rows");
      } catch (const std::exception& e) {
        std::cerr << "pcl_spinrec_bench: --from-json " << o.from_json << ": " << e.what() << "\n";
        return 2;
      }
      for (const char* k : {"version", "cpu", "threads", "runs", "suite_seconds"})
        if (old.contains(k)) report[k] = old[k];
      report["rewritten_from"] = o.from_json;
    }
    for (const auto& job : o.from_json.empty() ? jobs : std::vector<Job>{}) {
      json task = job.task;
      task["runs"] = o.runs;
      task["threads"] = o.threads;
      task["seed"] = 1;
      json row = {{"label", job.label}, {"task", task}, {"baseline", job.baseline}};
      const double left = o.budget - since(t_suite);
      if (left < 5.0) {
        row["status"] = "not run: suite budget of " + fmt("%.0f", o.budget) + " s used up";
        rows.push_back(row);
        std::fprintf(stderr, "%s: skipped (suite budget)\n", job.label.c_str());
        continue;
      }
      const std::string method = job.task.value("method", std::string());
      const bool peer = method.rfind("cg_", 0) == 0 || method == "fpfh" || method == "ppf";
      const double limit = std::min(peer ? o.peer_timeout : o.timeout, left);
      std::fprintf(stderr, "%s (limit %.0f s)\n", job.label.c_str(), limit);
      const ChildResult r = runChild({self, "--task", task.dump()}, limit);
      row["wall_s"] = r.seconds;
      row["peak_mib"] = r.peak_mib;
      const bool partial = r.output.is_object() && r.output.value("partial", false);
      if (r.timed_out && (!partial || !r.output.contains("cases"))) {
        row["status"] = "time-out after " + fmt("%.0f", limit) + " s";
      } else if (r.output.is_null()) {
        row["status"] = "failed (exit " + std::to_string(r.status) + ")";
      } else if (r.output.contains("error")) {
        row["status"] = "error: " + r.output["error"].get<std::string>();
      } else {
        row["status"] = r.timed_out ? "time-out after " + fmt("%.0f", limit) +
                                          " s: the runs it finished are reported"
                                    : std::string("ok");
        row["input_seconds"] = r.output["input_seconds"];
        json cases = r.output["cases"];
        for (auto& c : cases) {
          std::vector<double> t;
          bool same = true;
          const int n0 = c["evaluation"]["instances"];
          for (const auto& run : c["runs"]) {
            t.push_back(run["seconds"]);
            if (run.contains("instances") && run["instances"] != n0) same = false;
          }
          c["median_s"] = median(t);
          c["min_s"] = *std::min_element(t.begin(), t.end());
          c["max_s"] = *std::max_element(t.begin(), t.end());
          c["deterministic"] = same;
          // Median of each stage.
          json stages = json::object();
          for (auto it = c["runs"][0]["stages"].begin(); it != c["runs"][0]["stages"].end(); ++it) {
            std::vector<double> s;
            for (const auto& run : c["runs"])
              if (run["stages"].contains(it.key())) s.push_back(run["stages"][it.key()]);
            stages[it.key()] = median(s);
          }
          c["median_stages"] = stages;
          time_of[job.label][c["case"]] = c["median_s"];
        }
        row["cases"] = cases;
      }
      rows.push_back(row);
    }
    // Ratios against the baseline row of the same run.
    for (auto& row : rows) {
      if (!row.contains("cases") || row["baseline"] == "") continue;
      const auto& base = time_of[row["baseline"].get<std::string>()];
      for (auto& c : row["cases"]) {
        const auto it = base.find(c["case"].get<std::string>());
        if (it != base.end() && it->second > 0.0)
          c["time_ratio_vs_baseline"] = c["median_s"].get<double>() / it->second;
      }
    }
    report["rows"] = rows;
    writeSuiteExtras(o, rows, md);

    // Markdown.
    md +=
        "\n## All rows\n\n"
        "| case | method | found | missed | false | errors (mm / deg) per target | time s "
        "(median, min-max) | x baseline | peak MiB | note |\n"
        "|---|---|---:|---:|---:|---|---:|---:|---:|---|\n";
    for (const auto& row : rows) {
      const std::string label = row["label"];
      if (!row.contains("cases") || row["cases"].empty()) {
        if (row["status"] == "ok")
          md += "| | " + label + " | | | | inputs only (" +
                fmt("%.1f", row.value("input_seconds", 0.0)) + " s) | | | " +
                fmt("%.0f", row.value("peak_mib", 0.0)) + " | |\n";
        else
          md += "| | " + label + " | | | | | " + row["status"].get<std::string>() + " | | " +
                fmt("%.0f", row.value("peak_mib", 0.0)) + " | |\n";
        continue;
      }
      for (const auto& c : row["cases"]) {
        const json& e = c["evaluation"];
        std::string errs;
        if (e.contains("targets")) {
          for (const auto& t : e["targets"]) {
            const double dt = t["translation_error"], dr = t["rotation_error_deg"];
            errs +=
                (t["found"].get<bool>() ? "" : "~") +
                (dt < 0 ? std::string("none") : fmt("%.1f", 1000 * dt) + "/" + fmt("%.1f", dr)) +
                " ";
          }
        } else if (e.contains("fraction_within_3mm")) {
          errs =
              "model within 3 mm: " + fmt("%.1f", 100.0 * e["fraction_within_3mm"].get<double>()) +
              "%";
        }
        const auto num = [&](const char* k) {
          return e.contains(k) && e[k].is_number() ? std::to_string(e[k].get<int>())
                                                   : std::string("-");
        };
        std::string note = c.value("reason", std::string());
        if (!c.value("deterministic", true)) note += " (runs differ)";
        if (c["runs"].size() < static_cast<std::size_t>(o.runs))
          note = std::to_string(c["runs"].size()) + " of " + std::to_string(o.runs) +
                 " runs before the time limit; " + note;
        if (note.size() > 60) note = note.substr(0, 57) + "...";
        md += "| " + c["case"].get<std::string>() + " | " + label + " | " + num("found") + " | " +
              num("missed") + " | " + num("false") + " | " + errs + "| " +
              fmt("%.2f", c["median_s"].get<double>()) + " (" +
              fmt("%.2f", c["min_s"].get<double>()) + "-" + fmt("%.2f", c["max_s"].get<double>()) +
              ") | " +
              (c.contains("time_ratio_vs_baseline")
                   ? fmt("%.2f", c["time_ratio_vs_baseline"].get<double>())
                   : std::string("")) +
              " | " + fmt("%.0f", row.value("peak_mib", 0.0)) + " | " + note + " |\n";
      }
    }
    md +=
        "\nErrors: " +
        std::string(o.suite == "generalization" ? "ADD-S (mm)" : "translation (mm)") +
        " / rotation (deg) of the instance matched to each target, "
        "symmetry-aware; `~` marks a target not found, with the nearest instance's error; `none`: "
        "no instance at all. x baseline: median time over the baseline row's (ours, or the "
        "default variant) in this run. Parameters of every row: in " +
        o.suite + ".json (rows[].cases[].params).\n";
  }
  if (o.from_json.empty()) report["suite_seconds"] = since(t_suite);
  md +=
      "\nSuite wall time: " + fmt("%.0f", report.value("suite_seconds", since(t_suite))) + " s.\n";
  const fs::path jp = fs::path(o.out) / (o.suite + ".json");
  const fs::path mp = fs::path(o.out) / (o.suite + ".md");
  std::ofstream(jp) << report.dump(1) << "\n";
  std::ofstream(mp) << md;
  std::fprintf(stderr, "wrote %s and %s (%.0f s)\n", jp.c_str(), mp.c_str(), since(t_suite));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--task") {
    try {
      return runTask(argv[2]);
    } catch (const std::exception& e) {
      std::cout << json({{"error", std::string("exception: ") + e.what()}}).dump() << std::endl;
      return 3;
    }
  }
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "pcl_spinrec_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--suite")
      o.suite = value();
    else if (a == "--size")
      o.size = value();
    else if (a == "--out")
      o.out = value();
    else if (a == "--runs")
      o.runs = std::stoi(value());
    else if (a == "--threads")
      o.threads = std::stoi(value());
    else if (a == "--timeout")
      o.timeout = std::stod(value());
    else if (a == "--budget")
      o.budget = std::stod(value());
    else if (a == "--peer-timeout")
      o.peer_timeout = std::stod(value());
    else if (a == "--from-json")
      o.from_json = value();
    else if (a == "--variant") {
      try {
        o.variant = json::parse(value());
      } catch (const std::exception& e) {
        std::cerr << "pcl_spinrec_bench: --variant: not JSON (" << e.what() << ")\n";
        return 2;
      }
    } else if (a == "--gbench-dir")
      o.gbench_dir = value();
    else if (a == "--methods" || a == "--seeds") {
      std::stringstream list(value());
      std::string item;
      while (std::getline(list, item, ',')) {
        if (a == "--methods") {
          const std::vector<std::string> known = {"ours", "cg_hough", "cg_gc", "fpfh", "ppf"};
          if (std::find(known.begin(), known.end(), item) == known.end()) {
            std::cerr << "pcl_spinrec_bench: --methods: unknown method '" << item
                      << "' (ours, cg_hough, cg_gc, fpfh, ppf)\n";
            return 2;
          }
          o.methods.push_back(item);
        } else {
          const int seed = std::atoi(item.c_str());
          if (benchmarkSplitOfSeed(seed).empty()) {
            std::cerr << "pcl_spinrec_bench: --seeds: '" << item
                      << "' is not a benchmark scene seed (1-60)\n";
            return 2;
          }
          o.seeds.push_back(seed);
        }
      }
    } else {
      std::cerr << "pcl_spinrec_bench: unknown option '" << a
                << "'\nusage: pcl_spinrec_bench --suite S [--size smoke|full] [--out DIR] "
                   "[--runs N] [--threads T] [--timeout S] [--budget S] [--peer-timeout S] "
                   "[--gbench-dir DIR] [--methods M,M,...] [--seeds K,K,...] [--from-json FILE] "
                   "[--variant JSON]\n";
      return 2;
    }
  }
  if (o.suite.empty() || (o.size != "smoke" && o.size != "full")) {
    std::cerr << "pcl_spinrec_bench: give --suite and --size smoke|full\n";
    return 2;
  }
  // Smoke checks that it runs, not speed. The generalization suite's times are medians over its
  // 60 scenes, one run each.
  if (o.runs <= 0) o.runs = o.size == "full" && o.suite != "generalization" ? 3 : 1;
  if (o.timeout <= 0) o.timeout = o.size == "full" ? 300 : 60;
  if (o.budget <= 0) o.budget = o.size != "full" ? 120 : o.suite == "generalization" ? 5400 : 590;
  // A peer's job may take as long as ours (PCL's FPFH on five bunny scans: 3 x 5 x 13 s).
  if (o.peer_timeout <= 0) o.peer_timeout = o.size == "full" ? 300 : 60;
  if (o.threads <= 0) {
    std::cerr << "pcl_spinrec_bench: --threads must be >= 1\n";
    return 2;
  }
  return runSuite(o, fs::read_symlink("/proc/self/exe").string());
}
