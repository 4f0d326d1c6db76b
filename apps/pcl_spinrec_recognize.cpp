// pcl_spinrec_recognize: finds a model mesh in a scene scan.
//
// This build runs the stages that exist so far on a built-in scene (--demo): the recognition
// stages (spin-image matching, grouping, verification) are not in it yet, and the app says so.
#include <pcl/point_types.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/filters/normal_averaging.h"
#include "pcl_spinrec/version.h"

namespace po = boost::program_options;
using pcl_spinrec::TriangleMesh;

namespace {

// A torus (major radius R, minor radius r, metres) with scan-like noise on its vertices.
TriangleMesh makeNoisyTorus(float major, float minor, int nu, int nv, float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, sigma);
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (int i = 0; i < nu; ++i) {
    const float u = 2.f * static_cast<float>(M_PI) * i / nu;
    for (int j = 0; j < nv; ++j) {
      const float w = 2.f * static_cast<float>(M_PI) * j / nv;
      const float radial = major + (minor + noise(rng)) * std::cos(w);
      v.emplace_back(radial * std::cos(u), radial * std::sin(u), minor * std::sin(w));
    }
  }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j;
      const int c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      t.emplace_back(a, b, c);
      t.emplace_back(a, c, d);
    }
  return TriangleMesh(std::move(v), std::move(t));
}

double meanNormalErrorDeg(const TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& normals,
                          float major) {
  double sum = 0.0;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3f& p = mesh.vertices()[i];
    const Eigen::Vector3f ring = Eigen::Vector3f(p.x(), p.y(), 0.f).normalized() * major;
    const Eigen::Vector3f truth = (p - ring).normalized();
    sum += std::acos(std::min(1.f, std::abs(normals[i].dot(truth)))) * 180.0 / M_PI;
  }
  return sum / normals.size();
}

int runDemo(int threads) {
  const auto start = std::chrono::steady_clock::now();
  auto mesh = std::make_shared<TriangleMesh>(makeNoisyTorus(0.3f, 0.1f, 240, 80, 0.002f, 42));
  std::printf(
      "built-in demo: noisy torus mesh, %zu vertices, %zu triangles, %d component(s), "
      "resolution %.4f m\n",
      mesh->numVertices(), mesh->numTriangles(), mesh->numComponents(), mesh->resolution());
  mesh->computeVertexNormals();

  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  for (std::size_t i = 0; i < mesh->numVertices(); ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = mesh->vertices()[i];
    p.getNormalVector3fMap() = mesh->normals()[i];
    cloud->push_back(p);
  }
  std::printf("normal averaging (paper §4.2), mean normal error vs the true torus:\n");
  std::printf("  iterations 0: %.2f deg\n", meanNormalErrorDeg(*mesh, mesh->normals(), 0.3f));
  for (int k : {1, 2, 4}) {
    pcl_spinrec::NormalAveraging<pcl::PointNormal> averaging;
    averaging.setInputCloud(cloud);
    averaging.setInputMesh(mesh);
    averaging.setIterations(k);
    averaging.setNumberOfThreads(threads);
    pcl::PointCloud<pcl::PointNormal> out;
    averaging.filter(out);
    std::vector<Eigen::Vector3f> normals;
    for (const auto& p : out) normals.push_back(p.getNormalVector3fMap());
    std::printf("  iterations %d: %.2f deg\n", k, meanNormalErrorDeg(*mesh, normals, 0.3f));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "done in %.2f s. Not yet in this build: uniform resampling, spin images, "
      "matching, grouping, verification; no object is recognized yet.\n",
      seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description options("pcl_spinrec_recognize options");
  options.add_options()("help,h", "print this help")(
      "demo", "run the built-in demo (no input files needed)")(
      "threads", po::value<int>()->default_value(0), "OpenMP threads (0 = all cores)")(
      "version", "print the library version");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "pcl_spinrec_recognize: " << e.what() << " (see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  if (vm.count("version")) {
    std::cout << "pcl_spinrec " << pcl_spinrec::version() << "\n";
    return 0;
  }
  if (vm.count("demo")) return runDemo(vm["threads"].as<int>());
  std::cerr << "pcl_spinrec_recognize: give --demo (model/scene recognition is not in this "
               "build yet; see --help)\n";
  return 2;
}
