// pcl_spinrec_geodesic_accuracy: error statistics of the fast marching geodesics (paper §4.3,
// Kimmel & Sethian 1998) and uniformity of the resampling, on meshes with exact answers.
//
// Without arguments it runs the synthetic suite of the tests: a flat jittered grid full of
// obtuse triangles (vs Euclidean distance, with and without the unfolding), an icosphere and a
// UV sphere (vs great circles), a plane with a hole (vs the shortest path around it), and the
// 12x density-varying plane resampled at d. With --mesh it also reports a file: geodesic
// symmetry error |t_a(b) - t_b(a)| / t over random vertex pairs (no exact oracle exists) and
// the resampling count, packing constant and nearest-neighbour spacing.
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../test/fast_marching/fm_test_meshes.h"
#include "pcl_spinrec/core/fast_marching.h"
#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace po = boost::program_options;
using pcl_spinrec::FastMarchingParams;
using pcl_spinrec::TriangleMesh;
using pcl_spinrec::test::ErrorStats;

namespace {

void printRow(const char* name, const TriangleMesh& mesh, const ErrorStats& e) {
  std::printf("  %-34s %8zu tri  %5.1f%% obtuse  mean %6.3f%%  max %6.3f%%  (%zu vertices)\n", name,
              mesh.numTriangles(), 100.0 * pcl_spinrec::test::obtuseFraction(mesh), 100.0 * e.mean,
              100.0 * e.max, e.count);
}

ErrorStats flatErrors(const TriangleMesh& mesh, int source, bool unfold) {
  FastMarchingParams params;
  params.unfold_obtuse = unfold;
  const auto field = pcl_spinrec::geodesicDistances(mesh, {source}, params);
  const Eigen::Vector3f s = mesh.vertices()[source];
  return pcl_spinrec::test::relativeErrors(
      mesh, field, [&](const Eigen::Vector3f& p) { return (p - s).norm(); },
      5.0 * mesh.resolution());
}

ErrorStats sphereErrors(const TriangleMesh& mesh, int source, bool unfold) {
  FastMarchingParams params;
  params.unfold_obtuse = unfold;
  const auto field = pcl_spinrec::geodesicDistances(mesh, {source}, params);
  const Eigen::Vector3f s = mesh.vertices()[source].normalized();
  const double r = mesh.vertices()[source].norm();
  return pcl_spinrec::test::relativeErrors(
      mesh, field,
      [&](const Eigen::Vector3f& p) {
        return r * std::acos(std::clamp(static_cast<double>(s.dot(p.normalized())), -1.0, 1.0));
      },
      1e-6);
}

struct Spacing {
  double mean = 0.0, cv = 0.0;
};

Spacing nearestNeighbourSpacing(const std::vector<Eigen::Vector3f>& points) {
  Spacing s;
  if (points.size() < 2) return s;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  pcl::Indices index(2);
  std::vector<float> sq(2);
  std::vector<double> nn;
  for (const auto& p : *cloud)
    if (tree.nearestKSearch(p, 2, index, sq) == 2) nn.push_back(std::sqrt(sq[1]));
  for (double x : nn) s.mean += x;
  s.mean /= static_cast<double>(nn.size());
  double var = 0.0;
  for (double x : nn) var += (x - s.mean) * (x - s.mean);
  s.cv = std::sqrt(var / static_cast<double>(nn.size())) / s.mean;
  return s;
}

void printResampling(const char* name, const TriangleMesh& mesh, float d, int threads) {
  pcl_spinrec::ResampleParams params;
  params.sampling_interval = d;
  pcl_spinrec::ExecutionContext ctx;
  ctx.num_threads = threads;
  const auto start = std::chrono::steady_clock::now();
  const pcl_spinrec::ResampleResult r = pcl_spinrec::resampleMesh(mesh, params, ctx);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!r.ok) {
    std::printf("  %s: %s\n", name, r.error.c_str());
    return;
  }
  const Spacing s = nearestNeighbourSpacing(r.points);
  const double c = mesh.totalArea() / (static_cast<double>(d) * d * r.points.size());
  std::printf(
      "  %-34s d = %g: %zu samples, packing c = area/(n d^2) = %.3f, NN spacing mean %.3f d, "
      "CV %.3f, %zu components (%zu below d), %.2f s\n",
      name, d, r.points.size(), c, s.mean / d, s.cv, r.components_processed,
      r.components_below_interval, seconds);
}

void runSuite(int threads) {
  std::printf("geodesic error vs exact distances (relative, beyond 5 edge lengths on planes):\n");
  const TriangleMesh flat = pcl_spinrec::test::jitteredGrid(200, 200, 1.f, 0.3f, 42);
  const int centre = 100 * 201 + 100;
  printRow("flat jittered grid, unfolding", flat, flatErrors(flat, centre, true));
  printRow("flat jittered grid, no unfolding", flat, flatErrors(flat, centre, false));
  const TriangleMesh ico = pcl_spinrec::test::icoSphere(5, 1.f);
  printRow("icosphere, unfolding", ico, sphereErrors(ico, 0, true));
  const TriangleMesh uv = pcl_spinrec::test::uvSphere(96, 192, 1.f);
  printRow("uv sphere, unfolding", uv, sphereErrors(uv, 1 + 40 * 192, true));
  printRow("uv sphere, no unfolding", uv, sphereErrors(uv, 1 + 40 * 192, false));
  std::printf("uniform resampling (paper §4.3):\n");
  const TriangleMesh wall = pcl_spinrec::test::scanDensityPlane(2.f, 7.f, 1.f, 0.015f);
  printResampling("plane, vertex density 12x varying", wall, 0.1f, threads);
  printResampling("plane, vertex density 12x varying", wall, 0.03f, threads);
  printResampling("icosphere", ico, 0.02f, threads);
}

// Symmetry of the distance field over random vertex pairs of one component.
void runFile(const std::string& path, float d, int pairs, unsigned seed, int threads) {
  TriangleMesh mesh;
  std::string error;
  pcl_spinrec::MeshLoadReport report;
  if (!pcl_spinrec::loadMesh(path, mesh, {}, &report, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return;
  }
  std::printf("%s: %zu vertices, %zu triangles, %d components, area %g, resolution %g\n",
              path.c_str(), mesh.numVertices(), mesh.numTriangles(), mesh.numComponents(),
              mesh.totalArea(), mesh.resolution());
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(mesh.numVertices()) - 1);
  double sum = 0.0, worst = 0.0;
  int used = 0;
  for (int i = 0; i < pairs * 20 && used < pairs; ++i) {
    const int a = pick(rng), b = pick(rng);
    if (a == b || mesh.vertexComponents()[a] != mesh.vertexComponents()[b]) continue;
    if (mesh.vertexTriangles(a).empty()) continue;
    const float ab = pcl_spinrec::geodesicDistances(mesh, {a})[b];
    const float ba = pcl_spinrec::geodesicDistances(mesh, {b})[a];
    if (!std::isfinite(ab) || !std::isfinite(ba) || ab < 5.f * mesh.resolution()) continue;
    const double e = std::abs(ab - ba) / (0.5 * (ab + ba));
    sum += e;
    worst = std::max(worst, e);
    ++used;
  }
  if (used > 0)
    std::printf("  geodesic symmetry error over %d pairs: mean %.3f%%, max %.3f%%\n", used,
                100.0 * sum / used, 100.0 * worst);
  if (!(d > 0.f)) d = static_cast<float>(std::sqrt(mesh.totalArea() / 5000.0));
  printResampling("resampling", mesh, d, threads);
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description options(
      "pcl_spinrec_geodesic_accuracy: fast marching geodesic error and resampling uniformity");
  std::string mesh_path;
  float interval = 0.f;
  int pairs = 20, threads = 0;
  unsigned seed = 1;
  options.add_options()("help,h", "this text")("mesh", po::value(&mesh_path),
                                               "also report this mesh (PLY, OBJ, STL, OFF, VTK)")(
      "interval,d", po::value(&interval),
      "sampling interval for --mesh (input units; default: "
      "5000 samples' worth of its area)")("pairs", po::value(&pairs)->default_value(20),
                                          "vertex pairs for the symmetry error")(
      "seed", po::value(&seed)->default_value(1), "seed of the vertex pairs")(
      "threads", po::value(&threads)->default_value(0), "OpenMP threads (0 = default)")(
      "skip-suite", "do not run the synthetic suite");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n" << options << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  if (!vm.count("skip-suite")) runSuite(threads);
  if (!mesh_path.empty()) runFile(mesh_path, interval, pairs, seed, threads);
  return 0;
}
