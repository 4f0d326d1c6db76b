// Benchmarks of the recognition stages (issue 6, "Performance"):
// - the all-pairs spin-image comparison's achieved GFLOP/s next to Eigen's SGEMM rate on the
//   same tile shape, measured in the same run (goal: >= 50% of SGEMM);
// - coarse-to-fine correspondence search (candidate fraction 0.2) against full resolution;
// - a parts list's ten models compared in one stacked pass against one comparison per model;
// - end to end on simulated paper case 1 (goal <= 10 s on 2 cores; paper 175 s), per stage.
// Run: build/bench/recognition/bench_recognition --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <random>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/similarity.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

// Random sparse 16x16 "spin images": about 40% of the bins empty, as real ones.
ImageMatrix randomImages(int rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> value(0.f, 10.f);
  std::bernoulli_distribution empty(0.4);
  ImageMatrix m(rows, 256);
  for (int r = 0; r < rows; ++r)
    for (int b = 0; b < 256; ++b) m(r, b) = empty(rng) ? 0.f : value(rng);
  return m;
}

// Eigen's single-precision GEMM on the comparison's tile shape, (256 x 256) times (256 x 512),
// with arg threads (Eigen parallelises one product with OpenMP).
void BM_EigenSgemmTile(benchmark::State& state) {
  const ImageMatrix a = randomImages(256, 1), b = randomImages(512, 2);
  Eigen::MatrixXf c(256, 512);
  const int previous = Eigen::nbThreads();
  Eigen::setNbThreads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    c.noalias() = a * b.transpose();
    benchmark::DoNotOptimize(c.data());
  }
  Eigen::setNbThreads(previous);
  const double flops = 2.0 * 256 * 512 * 256;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EigenSgemmTile)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

// All model x scene similarities (six products per tile plus the per-pair C), threads = arg.
void BM_SimilarityAllPairs(benchmark::State& state) {
  const ImageMatrix model = randomImages(1024, 3), scene = randomImages(4096, 4);
  SimilarityParams params;
  params.lambda = 3.f;
  ExecutionContext ctx;
  ctx.num_threads = static_cast<int>(state.range(0));
  double flops = 0.0;
  double checksum = 0.0;
  for (auto _ : state) {
    flops = forEachSimilarityTile(
        model, scene, params, [&](int, int, const ImageMatrix& tile) { checksum += tile(0, 0); },
        ctx);
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["Mpairs/s"] =
      benchmark::Counter(1024.0 * 4096.0 * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimilarityAllPairs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Correspondence search, coarse to fine (level-2 block means, 20% candidates) vs full.
void BM_Correspondences(benchmark::State& state) {
  const bool coarse_to_fine = state.range(0) != 0;
  const ImageMatrix model = randomImages(1024, 5), scene = randomImages(8192, 6);
  ImageMatrix mc(model.rows(), 16), sc(scene.rows(), 16);
  for (const auto& [fine, coarse] : {std::pair<const ImageMatrix*, ImageMatrix*>{&model, &mc},
                                     std::pair<const ImageMatrix*, ImageMatrix*>{&scene, &sc}})
    for (Eigen::Index r = 0; r < fine->rows(); ++r)
      for (int b = 0; b < 16; ++b) {
        const int by = b / 4, bx = b % 4;
        float sum = 0.f;
        for (int y = 0; y < 4; ++y)
          for (int x = 0; x < 4; ++x) sum += (*fine)(r, (4 * by + y) * 16 + 4 * bx + x);
        (*coarse)(r, b) = sum / 16.f;
      }
  CorrespondenceParams params;
  params.candidate_fraction = coarse_to_fine ? 0.2f : 1.f;
  std::size_t fine_pairs = 0;
  for (auto _ : state) {
    const CorrespondenceResult r = findCorrespondences(model, scene, coarse_to_fine ? &mc : nullptr,
                                                       coarse_to_fine ? &sc : nullptr, params);
    fine_pairs = r.fine_pairs;
    benchmark::DoNotOptimize(r.correspondences.data());
  }
  state.counters["fine_pairs"] = static_cast<double>(fine_pairs);
}
BENCHMARK(BM_Correspondences)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// A parts list's comparison: ten models of 64 to 694 random 16x16 images against 8192 scene
// images at full resolution, all ten in one stacked pass (stacked:1, findCorrespondencesStacked())
// or one findCorrespondences() per model (stacked:0). GFLOP/s over every product of the
// comparison (the distribution sample's too), next to BM_EigenSgemmTile's.
void BM_StackedCorrespondences(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool stacked = state.range(1) != 0;
  std::vector<ImageMatrix> models;
  for (int k = 0; k < 10; ++k)
    models.push_back(randomImages(64 + 70 * k, 100 + static_cast<std::uint64_t>(k)));
  const ImageMatrix scene = randomImages(8192, 7);
  CorrespondenceParams params;
  params.candidate_fraction = 1.f;
  ExecutionContext ctx;
  ctx.num_threads = threads;
  std::vector<ModelImageSet> sets;
  for (const ImageMatrix& m : models) sets.push_back({&m, nullptr});
  double flops = 0.0;
  std::size_t found = 0;
  for (auto _ : state) {
    flops = 0.0;
    found = 0;
    if (stacked) {
      for (const CorrespondenceResult& r :
           findCorrespondencesStacked(sets, scene, nullptr, params, ctx)) {
        flops += r.flops;
        found += r.correspondences.size();
      }
    } else {
      for (const ImageMatrix& m : models) {
        const CorrespondenceResult r = findCorrespondences(m, scene, nullptr, nullptr, params, ctx);
        flops += r.flops;
        found += r.correspondences.size();
      }
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["correspondences"] = static_cast<double>(found);
}
BENCHMARK(BM_StackedCorrespondences)
    ->ArgNames({"threads", "stacked"})
    ->Args({2, 1})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// End to end on simulated case 1 (the scan is simulated once, outside the timing).
void BM_Case1EndToEnd(benchmark::State& state) {
  static SimulatedScene scene;
  static bool ready = false;
  if (!ready) {
    std::string why;
    SimulationOptions options;
    if (!simulatePreset("case1", options, scene, &why)) {
      state.SkipWithError(why.c_str());
      return;
    }
    ready = true;
  }
  SurfaceInput model, scan;
  model.mesh = scene.models.at("carton");
  scan.mesh = scene.scan_mesh;
  RecognizerParams params;
  params.icp = false;  // the core chain's stages only
  RecognizerResult rr;
  for (auto _ : state) {
    Recognizer recognizer(params);  // (a new one each time: the model is prepared every time)
    recognizer.setModel(model);
    recognizer.setScene(scan);
    rr = recognizer.recognize();
    benchmark::DoNotOptimize(rr.instances.data());
  }
  const PipelineResult& r = rr.pipeline;
  for (const auto& t : rr.timings) state.counters[t.stage + " s"] = t.seconds;
  state.counters["scene samples"] = static_cast<double>(r.scene_samples.size());
  state.counters["model samples"] = static_cast<double>(r.model_samples.size());
  state.counters["instances"] = static_cast<double>(r.recognition.instances.size());
  state.counters["GFLOP/s compare"] =
      r.recognition.seconds_correspondences > 0.0
          ? r.recognition.comparison_flops * 1e-9 / r.recognition.seconds_correspondences
          : 0.0;
}
BENCHMARK(BM_Case1EndToEnd)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace pcl_spinrec

BENCHMARK_MAIN();
