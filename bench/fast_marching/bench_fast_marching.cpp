// FastMarchingResampler on a dense synthetic scan mesh (issue 4, "Performance"), next to
// pcl::UniformSampling and pcl::VoxelGrid on the same input in the same run.
//
// Input: a terrestrial scan (scanner at the origin, 1.5 m above a floor; a wall 7 m ahead, two
// spheres and a cylinder) ray-cast on an azimuth x elevation grid with 0.5 mm range noise and
// triangulated as a range image without jump edges: ~3.6M vertices / ~7M triangles by default,
// vertex spacing 1.3 mm near to 9 mm far. Paper's case 3 resampled such a scene at d = 4 mm.
// Counters: samples, and the nearest-neighbour spacing of the output (mean / d and coefficient
// of variation, the uniformity the paper's resampling is for). Only the filter call is timed.
//
// Run:  /usr/bin/time -v bench_fast_marching            (peak memory: "Maximum resident set")
//       bench_fast_marching --benchmark_filter=FastMarching --columns=1100 --rows=800 (smaller)
// The output count grows with the scene's area over d², not with the rays: a coarser scan
// needs a coarser d as well (--interval=D, metres), or the resampler upsamples it.
#include <benchmark/benchmark.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pcl_spinrec/filters/fast_marching_resampler.h"

namespace {

float g_interval = 0.004f;  // d, metres (paper's case 3); --interval=D
int g_columns = 2300;       // azimuth samples over 90°; --columns=N
int g_rows = 1700;          // elevation samples over 75°; --rows=N

// Nearest hit of the ray o + s·dir (s > 0) with the scene, metres; nullopt on a miss.
std::optional<float> castRay(const Eigen::Vector3d& dir) {
  double best = std::numeric_limits<double>::infinity();
  auto take = [&](double s) {
    if (s > 1e-6 && s < best) best = s;
  };
  if (dir.z() < 0.0) take(-1.5 / dir.z());  // floor z = -1.5
  if (dir.x() > 0.0) {                      // wall x = 7, |y| <= 7, z <= 2
    const double s = 7.0 / dir.x();
    const Eigen::Vector3d p = s * dir;
    if (std::abs(p.y()) <= 7.0 && p.z() <= 2.0) take(s);
  }
  for (const auto& [centre, radius] : {std::pair{Eigen::Vector3d(3.0, -1.0, -1.0), 0.5},
                                       std::pair{Eigen::Vector3d(4.5, 1.5, -0.8), 0.7}}) {
    const double b = dir.dot(centre);
    const double disc = b * b - (centre.squaredNorm() - radius * radius);
    if (disc >= 0.0) take(b - std::sqrt(disc));
  }
  {  // vertical cylinder at (2.5, 1.2), radius 0.3, z in [-1.5, 0]
    const Eigen::Vector2d c(2.5, 1.2), d2 = dir.head<2>();
    const double a = d2.squaredNorm(), b = d2.dot(c), disc = b * b - a * (c.squaredNorm() - 0.09);
    if (a > 0.0 && disc >= 0.0) {
      const double s = (b - std::sqrt(disc)) / a;
      const double z = s * dir.z();
      if (z >= -1.5 && z <= 0.0) take(s);
    }
  }
  if (!std::isfinite(best)) return std::nullopt;
  return static_cast<float>(best);
}

struct ScanMesh {
  std::shared_ptr<const pcl_spinrec::TriangleMesh> mesh;
  pcl::PointCloud<pcl::PointXYZ>::Ptr vertices{new pcl::PointCloud<pcl::PointXYZ>};
  double build_seconds = 0.0;
};

const ScanMesh& scanMesh() {
  static const ScanMesh scan = [] {
    const auto start = std::chrono::steady_clock::now();
    ScanMesh out;
    const int cols = g_columns, rows = g_rows;
    const double az_step = (M_PI / 2.0) / cols, el_step = (75.0 * M_PI / 180.0) / rows;
    std::mt19937 rng(4);
    std::normal_distribution<float> noise(0.f, 0.0005f);
    std::vector<int> id(static_cast<std::size_t>(cols) * rows, -1);
    std::vector<float> range(id.size(), 0.f);
    std::vector<Eigen::Vector3f> v;
    for (int r = 0; r < rows; ++r) {
      const double el = -60.0 * M_PI / 180.0 + r * el_step;
      for (int c = 0; c < cols; ++c) {
        const double az = -M_PI / 4.0 + c * az_step;
        const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
        const auto hit = castRay(dir);
        if (!hit) continue;
        const float s = *hit + noise(rng);
        id[static_cast<std::size_t>(r) * cols + c] = static_cast<int>(v.size());
        range[static_cast<std::size_t>(r) * cols + c] = s;
        v.push_back(s * dir.cast<float>());
      }
    }
    // Range-image triangulation; edges longer than 12 grid steps at that range are jump edges.
    std::vector<Eigen::Vector3i> t;
    const float step = static_cast<float>(std::max(az_step, el_step));
    auto ok = [&](int a, int b, float s) { return (v[a] - v[b]).norm() < 12.f * step * s; };
    auto add = [&](int a, int b, int c) {
      if (a < 0 || b < 0 || c < 0) return;
      const float s = std::max({v[a].norm(), v[b].norm(), v[c].norm()});
      if (ok(a, b, s) && ok(b, c, s) && ok(c, a, s)) t.emplace_back(a, b, c);
    };
    for (int r = 0; r + 1 < rows; ++r)
      for (int c = 0; c + 1 < cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * cols + c;
        add(id[i], id[i + 1], id[i + cols + 1]);
        add(id[i], id[i + cols + 1], id[i + cols]);
      }
    for (const auto& p : v) out.vertices->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    out.mesh = std::make_shared<const pcl_spinrec::TriangleMesh>(std::move(v), std::move(t));
    out.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }();
  return scan;
}

// Mean nearest-neighbour spacing (in units of d) and its coefficient of variation.
template <typename PointT>
void addSpacingCounters(benchmark::State& state, const pcl::PointCloud<PointT>& points) {
  state.counters["samples"] = static_cast<double>(points.size());
  if (points.size() < 2) return;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  pcl::Indices index(2);
  std::vector<float> sq(2);
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (const auto& p : *cloud) {
    if (tree.nearestKSearch(p, 2, index, sq) < 2) continue;
    const double x = std::sqrt(static_cast<double>(sq[1]));
    sum += x;
    sum2 += x * x;
    ++n;
  }
  const double mean = sum / static_cast<double>(n);
  const double var = std::max(0.0, sum2 / static_cast<double>(n) - mean * mean);
  state.counters["nn_mean_over_d"] = mean / g_interval;
  state.counters["nn_cv"] = std::sqrt(var) / mean;
}

void addInputCounters(benchmark::State& state) {
  const ScanMesh& scan = scanMesh();
  state.counters["in_vertices"] = static_cast<double>(scan.mesh->numVertices());
  state.counters["in_triangles"] = static_cast<double>(scan.mesh->numTriangles());
}

void BM_FastMarchingResampler(benchmark::State& state) {
  const ScanMesh& scan = scanMesh();
  pcl::PointCloud<pcl::PointNormal> out;
  for (auto _ : state) {
    pcl_spinrec::FastMarchingResampler<pcl::PointNormal> resampler;
    resampler.setInputMesh(scan.mesh);
    resampler.setSamplingInterval(g_interval);
    resampler.filter(out);
    benchmark::DoNotOptimize(out.data());
  }
  addInputCounters(state);
  state.counters["mesh_build_s"] = scan.build_seconds;
  addSpacingCounters(state, out);
}

// PCL's grid filters index voxels with 32-bit ints; the scene at d = 4 mm has more cells than
// that, so both run per slab of 256 cells along x. Slab borders are multiples of d, which are
// also voxel borders of the unsplit grid, so the result equals one run without overflow.
template <typename Filter>
void gridFilterInSlabs(const pcl::PointCloud<pcl::PointXYZ>& in, Filter& filter,
                       pcl::PointCloud<pcl::PointXYZ>& out) {
  std::map<long, pcl::PointCloud<pcl::PointXYZ>::Ptr> slabs;
  for (const auto& p : in) {
    const long cell = static_cast<long>(std::floor(p.x / g_interval));
    const long slab = cell >= 0 ? cell / 256 : (cell - 255) / 256;
    auto& cloud = slabs[slab];
    if (!cloud) cloud.reset(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->push_back(p);
  }
  out.clear();
  pcl::PointCloud<pcl::PointXYZ> part;
  for (auto& [slab, cloud] : slabs) {
    filter.setInputCloud(cloud);
    filter.filter(part);
    out += part;
  }
}

void BM_PclUniformSampling(benchmark::State& state) {
  const ScanMesh& scan = scanMesh();
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    pcl::UniformSampling<pcl::PointXYZ> filter;
    filter.setRadiusSearch(g_interval);
    gridFilterInSlabs(*scan.vertices, filter, out);
    benchmark::DoNotOptimize(out.data());
  }
  addInputCounters(state);
  addSpacingCounters(state, out);
}

void BM_PclVoxelGrid(benchmark::State& state) {
  const ScanMesh& scan = scanMesh();
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    pcl::VoxelGrid<pcl::PointXYZ> filter;
    filter.setLeafSize(g_interval, g_interval, g_interval);
    gridFilterInSlabs(*scan.vertices, filter, out);
    benchmark::DoNotOptimize(out.data());
  }
  addInputCounters(state);
  addSpacingCounters(state, out);
}

BENCHMARK(BM_FastMarchingResampler)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PclUniformSampling)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PclVoxelGrid)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--columns=", 10) == 0) g_columns = std::atoi(argv[i] + 10);
    if (std::strncmp(argv[i], "--rows=", 7) == 0) g_rows = std::atoi(argv[i] + 7);
    if (std::strncmp(argv[i], "--interval=", 11) == 0)
      g_interval = std::strtof(argv[i] + 11, nullptr);
  }
  if (g_columns < 2 || g_rows < 2 || !(g_interval > 0.f)) {
    std::fprintf(stderr, "bench_fast_marching: --columns and --rows need >= 2, --interval > 0\n");
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
