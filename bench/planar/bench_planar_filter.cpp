// Planar-region filter (paper §4.5, issue 7 "Performance") on the simulated case 3 office.
//
// Input: simulatePreset("case3") at --resolution=F (SimulationOptions::resolution_factor,
// default 0.5: a quarter of the paper's rays), scan-mesh normals averaged twice (§4.2, as the
// pipeline does), resampled at the pipeline's default d (resolveParameters()); the model is
// the force-feedback device. Timed: the whole filter (scene regions + model S_m + sample
// selection) and its parts. Counters: samples, fraction removed, regions and clusters, S_m and
// how many of the device's own samples were removed (ground truth; must be 0).
// With --recognition the pipeline's recognizeSamples() runs with all scene samples and with the
// kept ones only (a stand-in for the Recognizer hook: there verification also loses the removed
// samples), reporting time, spin-image comparisons (model images x scene images) and instances.
//
// Run:  bench_planar_filter                           (filter only, resolution 0.5)
//       bench_planar_filter --resolution=1            (the preset's full resolution)
//       bench_planar_filter --resolution=0.25 --recognition
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace {

using namespace pcl_spinrec;
using Clock = std::chrono::steady_clock;

double g_resolution = 0.5;
bool g_recognition = false;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Case3 {
  TriangleMesh scene;  // scan mesh with averaged normals
  TriangleMesh model;  // the force-feedback device, outward normals
  SurfaceSamples samples;
  std::vector<char> on_device;  // per sample, from the ground-truth vertex labels
  Eigen::Matrix4f T_scene_device = Eigen::Matrix4f::Identity();  // ground truth
  float d = 0.f;
  double simulate_seconds = 0.0, prepare_seconds = 0.0;
  bool ok = false;
};

const Case3& case3() {
  static const Case3 data = [] {
    Case3 out;
    SimulatedScene sim;
    SimulationOptions options;
    options.resolution_factor = g_resolution;
    std::string why;
    auto start = Clock::now();
    if (!simulatePreset("case3", options, sim, &why)) {
      std::fprintf(stderr, "case3 simulation failed: %s\n", why.c_str());
      return out;
    }
    out.simulate_seconds = secondsSince(start);
    int device_label = -1;
    for (const InstanceTruth& t : sim.truth)
      if (t.name == "device") {
        device_label = t.label;
        out.model = sim.models.at(t.model);
        out.T_scene_device = t.T_scene_model;
      }
    start = Clock::now();
    out.scene = sim.scan_mesh;
    NormalAveragingParams averaging;
    averaging.iterations = 2;
    out.scene.setNormals(averageNormals(out.scene, averaging).normals);
    const PipelineParams defaults;
    out.d = resolveParameters(SurfaceRef{&out.model}, SurfaceRef{&out.scene}, out.model.vertices(),
                              out.scene.vertices(), defaults, ExecutionContext())
                .d;
    out.samples = sampleMesh(out.scene, out.d, 0, 0, &why);
    out.prepare_seconds = secondsSince(start);
    out.on_device.resize(out.samples.size(), 0);
    for (std::size_t i = 0; i < out.samples.size(); ++i) {
      const int v = out.scene.triangles()[out.samples.triangles[i]][0];
      out.on_device[i] = sim.scan_mesh_labels[v] == device_label;
    }
    out.ok = device_label >= 0 && !out.samples.points.empty();
    return out;
  }();
  return data;
}

void addSceneCounters(benchmark::State& state, const Case3& c) {
  state.counters["resolution_factor"] = g_resolution;
  state.counters["scene_vertices"] = static_cast<double>(c.scene.numVertices());
  state.counters["scene_triangles"] = static_cast<double>(c.scene.numTriangles());
  state.counters["components"] = c.scene.numComponents();
  state.counters["d_mm"] = 1000.0 * c.d;
  state.counters["samples"] = static_cast<double>(c.samples.size());
  state.counters["simulate_s"] = c.simulate_seconds;
  state.counters["average+resample_s"] = c.prepare_seconds;
}

void BM_PlanarRegionFilter(benchmark::State& state) {
  const Case3& c = case3();
  if (!c.ok) {
    state.SkipWithError("no case3 scene");
    return;
  }
  PlanarFilterResult result;
  for (auto _ : state) {
    result = planarRegionFilter(c.scene, c.samples.triangles, c.model);
    benchmark::DoNotOptimize(result.kept.data());
  }
  addSceneCounters(state, c);
  std::size_t device_samples = 0, device_removed = 0;
  for (std::size_t i = 0; i < c.on_device.size(); ++i) device_samples += c.on_device[i];
  for (const int i : result.removed) device_removed += c.on_device[i];
  state.counters["removed_fraction"] = result.removed_fraction();
  state.counters["S_m_m2"] = result.max_region_area;
  state.counters["removed_regions"] = static_cast<double>(result.removed_regions);
  state.counters["device_samples"] = static_cast<double>(device_samples);
  state.counters["device_removed"] = static_cast<double>(device_removed);
}
BENCHMARK(BM_PlanarRegionFilter)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_SceneRegions(benchmark::State& state) {
  const Case3& c = case3();
  if (!c.ok) {
    state.SkipWithError("no case3 scene");
    return;
  }
  PlanarRegions regions;
  for (auto _ : state) {
    regions = extractPlanarRegions(c.scene);
    benchmark::DoNotOptimize(regions.region_areas.data());
  }
  addSceneCounters(state, c);
  state.counters["clusters"] = regions.numClusters();
  state.counters["regions"] = static_cast<double>(regions.numRegions());
  state.counters["largest_region_m2"] = regions.largestRegionArea();
  state.counters["unconverged"] = static_cast<double>(regions.unconverged_components);
  state.counters["max_iterations"] = regions.max_iterations_used;
}
BENCHMARK(BM_SceneRegions)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_ModelPlanarArea(benchmark::State& state) {
  const Case3& c = case3();
  if (!c.ok) {
    state.SkipWithError("no case3 scene");
    return;
  }
  ModelPlanarArea s;
  for (auto _ : state) {
    s = modelPlanarArea(c.model);
    benchmark::DoNotOptimize(s);
  }
  state.counters["model_triangles"] = static_cast<double>(c.model.numTriangles());
  state.counters["S_m_m2"] = s.area;
  state.counters["region_area_m2"] = s.region_area;
  state.counters["flat_patch_m2"] = s.flat_patch_area;
}
BENCHMARK(BM_ModelPlanarArea)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// recognizeSamples() with every scene sample (arg 0) or only the filter's kept ones (arg 1).
void BM_Recognition(benchmark::State& state) {
  const Case3& c = case3();
  if (!c.ok) {
    state.SkipWithError("no case3 scene");
    return;
  }
  const bool filtered = state.range(0) == 1;
  SurfaceSamples model = sampleMesh(c.model, c.d, 2, 0);
  SurfaceSamples scene = c.samples;
  double filter_seconds = 0.0;
  if (filtered) {
    const auto start = Clock::now();
    const PlanarFilterResult r = planarRegionFilter(c.scene, c.samples.triangles, c.model);
    filter_seconds = secondsSince(start);
    SurfaceSamples kept;
    for (const int i : r.kept) {
      kept.points.push_back(c.samples.points[i]);
      kept.normals.push_back(c.samples.normals[i]);
      kept.triangles.push_back(c.samples.triangles[i]);
    }
    scene = std::move(kept);
  }
  PipelineResult result;
  for (auto _ : state) result = recognizeSamples(model, scene, c.d, PipelineParams());
  addSceneCounters(state, c);
  state.counters["filter_s"] = filter_seconds;
  state.counters["scene_samples_used"] = static_cast<double>(scene.size());
  state.counters["model_images"] = static_cast<double>(result.model_images);
  state.counters["scene_images"] = static_cast<double>(result.scene_images);
  state.counters["comparisons"] =
      static_cast<double>(result.model_images) * static_cast<double>(result.scene_images);
  state.counters["instances"] = static_cast<double>(result.recognition.instances.size());
  // Pose error of the best instances against the device's ground truth.
  for (std::size_t k = 0; k < result.recognition.instances.size() && k < 3; ++k) {
    const Eigen::Matrix4f T =
        c.T_scene_device.inverse() * result.recognition.instances[k].T_scene_model;
    const Eigen::Matrix3f R = T.block<3, 3>(0, 0);
    const float cos_angle = std::clamp((R.trace() - 1.f) / 2.f, -1.f, 1.f);
    state.counters["inst" + std::to_string(k) + "_err_mm"] = 1000.0 * T.block<3, 1>(0, 3).norm();
    state.counters["inst" + std::to_string(k) + "_err_deg"] = std::acos(cos_angle) * 180.0 / M_PI;
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--resolution=", 13) == 0) g_resolution = std::atof(argv[i] + 13);
    if (std::strcmp(argv[i], "--recognition") == 0) g_recognition = true;
  }
  if (!(g_resolution > 0.0)) return 2;
  if (g_recognition)
    benchmark::RegisterBenchmark("BM_Recognition/unfiltered", BM_Recognition)
        ->Arg(0)
        ->Unit(benchmark::kSecond)
        ->UseRealTime()
        ->Iterations(1);
  if (g_recognition)
    benchmark::RegisterBenchmark("BM_Recognition/filtered", BM_Recognition)
        ->Arg(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime()
        ->Iterations(1);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
