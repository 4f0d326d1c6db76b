// SpinImageMRR vs pcl::SpinImageEstimation on the milk scene (issue 3, "Performance").
// Same input, same parameters (PCL layout, W = 8, r = 3 cm, support cos 0.5), same run.
// Run (about 4 minutes on 2 cores):
//   bench_spin_image --benchmark_repetitions=3 --benchmark_min_time=0.01
//                    --benchmark_report_aggregates_only=true   (one command line)
// Compare medians. "Time" is wall time (meaningful only on an otherwise idle machine); "CPU" is
// Google Benchmark's CPU time of the benchmark thread, so for threads:2 it leaves out the
// second OpenMP thread's work, while for threads:1 and for PCL it is the whole work.
#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/spin_image.h>
#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "pcl_spinrec/features/spin_image_mrr.h"

namespace {

constexpr double kRadius = 0.03;     // metres, as pcl_notes §1.3h timed PCL
constexpr double kSupportCos = 0.5;  // PCL's test value; exercises the normals
constexpr long kAllKeypoints = -1;

struct Scene {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::Normal>::Ptr normals{new pcl::PointCloud<pcl::Normal>};
  bool ok = false;
};

// The milk scene without its NaN pixels (~241k points), with OMP normals (k = 10 as in PCL's
// recognition test). Computed once.
const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    const std::string path =
        std::string(PCL_SPINREC_DATA_DIR) + "/pcl/milk_cartoon_all_small_clorox.pcd";
    pcl::PointCloud<pcl::PointXYZ> raw;
    if (pcl::io::loadPCDFile(path, raw) != 0) return out;
    pcl::Indices kept;
    pcl::removeNaNFromPointCloud(raw, *out.cloud, kept);
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(2);
    ne.setInputCloud(out.cloud);
    ne.setKSearch(10);
    ne.compute(*out.normals);
    // Keep only points whose normal is finite so both classes see the same valid input.
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    for (std::size_t i = 0; i < out.cloud->size(); ++i) {
      if (!pcl::isFinite((*out.normals)[i])) continue;
      cloud->push_back((*out.cloud)[i]);
      normals->push_back((*out.normals)[i]);
    }
    out.cloud = cloud;
    out.normals = normals;
    out.ok = true;
    std::fprintf(stderr, "milk scene: %zu finite points with normals\n", out.cloud->size());
    return out;
  }();
  return s;
}

pcl::IndicesPtr keypoints(long count) {
  const std::size_t n = scene().cloud->size();
  pcl::IndicesPtr idx(new pcl::Indices);
  const std::size_t k = count == kAllKeypoints ? n : static_cast<std::size_t>(count);
  for (std::size_t i = 0; i < k; ++i) idx->push_back(static_cast<int>(i * n / k));
  return idx;
}

void BM_PclSpinImageEstimation(benchmark::State& state) {
  if (!scene().ok) return state.SkipWithError("milk scene not found");
  const pcl::IndicesPtr idx = keypoints(state.range(0));
  pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, pcl::Histogram<153>> est(8, kSupportCos, 0);
  est.setInputCloud(scene().cloud);
  est.setInputNormals(scene().normals);
  est.setIndices(idx);
  est.setRadiusSearch(kRadius);
  pcl::PointCloud<pcl::Histogram<153>> out;
  for (auto _ : state) {
    // Feature::initCompute rebuilds the KdTree each compute(); so does ours with its grid.
    est.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
    est.compute(out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(idx->size()));
}

template <typename Out>
void runOurs(benchmark::State& state, bool kdtree) {
  if (!scene().ok) return state.SkipWithError("milk scene not found");
  const pcl::IndicesPtr idx = keypoints(state.range(0));
  pcl_spinrec::SpinImageMRR<pcl::PointXYZ, pcl::Normal, Out> est;
  est.setInputCloud(scene().cloud);
  est.setInputNormals(scene().normals);
  est.setIndices(idx);
  est.setRadiusSearch(kRadius);
  est.setSupportAngleCos(kSupportCos);
  est.setNumberOfThreads(static_cast<unsigned>(state.range(1)));
  pcl::PointCloud<Out> out;
  for (auto _ : state) {
    if (kdtree)
      est.setSearchMethod(
          pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
    est.compute(out);
    benchmark::DoNotOptimize(out.data());
  }
  if (out.size() != idx->size()) state.SkipWithError("compute failed");
  state.SetItemsProcessed(state.iterations() * static_cast<long>(idx->size()));
}

void BM_SpinImageMRR_Pcl153(benchmark::State& state) {
  runOurs<pcl_spinrec::SpinImage153>(state, false);
}
void BM_SpinImageMRR_Pcl153_KdTree(benchmark::State& state) {
  runOurs<pcl_spinrec::SpinImage153>(state, true);
}
// Johnson 16 x 16 with MRR, same support radius (b = r / (16 sqrt 1.25)).
void BM_SpinImageMRR_Johnson256(benchmark::State& state) {
  runOurs<pcl_spinrec::SpinImageMRR256>(state, false);
}

}  // namespace

BENCHMARK(BM_PclSpinImageEstimation)
    ->ArgName("keypoints")
    ->Arg(10000)
    ->Arg(kAllKeypoints)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SpinImageMRR_Pcl153)
    ->ArgNames({"keypoints", "threads"})
    ->ArgsProduct({{10000, kAllKeypoints}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SpinImageMRR_Pcl153_KdTree)
    ->ArgNames({"keypoints", "threads"})
    ->ArgsProduct({{10000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SpinImageMRR_Johnson256)
    ->ArgNames({"keypoints", "threads"})
    ->ArgsProduct({{10000, kAllKeypoints}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
