// Ray throughput of the scan simulator and the full-size presets' scan-mesh vertex counts.
//
//   bench_scan_simulator --benchmark_filter=RayThroughput   (issue 5 target: >= 2 M rays/s)
//   bench_scan_simulator --benchmark_filter=Preset          (vertex counts vs paper Table 1)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "pcl_spinrec/simulation/scan_simulator.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace {

using namespace pcl_spinrec;

// The procedural objects of a preset in one simulator (no visibility tracking: rays only).
bool loadSimulator(const std::string& preset, ScanSimulator& sim, ScannerParams& scanner) {
  SceneDescription scene;
  if (!loadPreset(preset, scene)) return false;
  for (const auto& o : scene.objects) {
    TriangleMesh mesh;
    if (!makeProceduralModel(o.model, o.args, mesh)) return false;
    sim.addInstance(mesh, o.T_scene_model, false);
  }
  scanner = scene.scanner;
  return true;
}

// One panoramic case3 scan per iteration at the preset's default angular step (3000 x 1167 rays).
void BM_RayThroughput(benchmark::State& state) {
  ScanSimulator sim;
  ScannerParams scanner;
  if (!loadSimulator("case3", sim, scanner)) {
    state.SkipWithError("cannot load preset case3");
    return;
  }
  scanner.num_threads = static_cast<int>(state.range(0));
  ScanGrid grid;
  std::string why;
  if (!sim.scan(scanner, grid, nullptr, &why)) {  // builds the BVH outside the timed loop
    state.SkipWithError(why.c_str());
    return;
  }
  for (auto _ : state) {
    sim.scan(scanner, grid);
    benchmark::DoNotOptimize(grid.points.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(grid.rays));
  state.counters["rays"] = static_cast<double>(grid.rays);
  state.counters["returns"] = static_cast<double>(grid.returns);
}
BENCHMARK(BM_RayThroughput)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A whole preset at full resolution (models, scan, visibility rays, meshing): the scan-mesh
// vertex count to compare with paper Table 1 (case1 141k, case2 81k, case3 3.7M vertices).
void BM_Preset(benchmark::State& state, const std::string& preset) {
  SimulationOptions options;
  SimulatedScene scene;
  for (auto _ : state) {
    std::string why;
    if (!simulatePreset(preset, options, scene, &why)) {
      state.SkipWithError(why.c_str());
      return;
    }
  }
  state.counters["scan_mesh_vertices"] = static_cast<double>(scene.scan_mesh.numVertices());
  state.counters["scan_mesh_triangles"] = static_cast<double>(scene.scan_mesh.numTriangles());
  state.counters["rays"] = static_cast<double>(scene.grid.rays);
}
BENCHMARK_CAPTURE(BM_Preset, case1, std::string("case1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Preset, case2, std::string("case2"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Preset, case3, std::string("case3"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Preset, distance_sweep, std::string("distance_sweep"))
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
