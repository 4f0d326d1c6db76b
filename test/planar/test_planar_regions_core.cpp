// Core planar-region filter (paper §4.5): normal k-means, planar regions, S_m and the filter.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "planar_test_meshes.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

using test::BoxScene;
using test::makeBoxScene;
using test::Soup;
constexpr double kPi = 3.14159265358979323846;

double angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(static_cast<double>(a.normalized().dot(b.normalized())), -1.0, 1.0)) *
         180.0 / kPi;
}

TEST(FibonacciSphere, UnitAndEvenlySpread) {
  const std::vector<Eigen::Vector3f> seeds = fibonacciSphere(80);
  ASSERT_EQ(seeds.size(), 80u);
  double min_nearest = 180.0, max_nearest = 0.0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_NEAR(seeds[i].norm(), 1.f, 1e-6f);
    double nearest = 180.0;
    for (std::size_t j = 0; j < seeds.size(); ++j)
      if (i != j) nearest = std::min(nearest, angleDeg(seeds[i], seeds[j]));
    min_nearest = std::min(min_nearest, nearest);
    max_nearest = std::max(max_nearest, nearest);
  }
  // 80 caps of equal area have an angular diameter of ~25.7°: the lattice is near that.
  EXPECT_GT(min_nearest, 18.0);
  EXPECT_LT(max_nearest, 30.0);
  EXPECT_TRUE(fibonacciSphere(0).empty());
}

TEST(ClusterNormals, ParamsValidated) {
  NormalClusteringParams p;
  EXPECT_TRUE(p.validate());
  std::string why;
  p.num_seeds = 0;
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("num_seeds"), std::string::npos);
  p = {};
  p.merge_angle_deg = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(p.validate());
  p = {};
  p.max_iterations = 0;
  EXPECT_FALSE(p.validate());
  const NormalClusters c = clusterNormals({Eigen::Vector3f::UnitZ()}, p);
  EXPECT_EQ(c.labels, std::vector<int>{-1});
  EXPECT_TRUE(c.directions.empty());
}

TEST(ClusterNormals, NonFiniteAndZeroNormalsUnlabelled) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> normals = {Eigen::Vector3f(0, 0, 2),
                                                Eigen::Vector3f(nan, 0, 1), Eigen::Vector3f::Zero(),
                                                Eigen::Vector3f(0, 0, 1)};
  const NormalClusters c = clusterNormals(normals);
  EXPECT_EQ(c.labels, (std::vector<int>{0, -1, -1, 0}));
  ASSERT_EQ(c.directions.size(), 1u);
  EXPECT_NEAR(angleDeg(c.directions[0], Eigen::Vector3f::UnitZ()), 0.0, 1e-3);
  EXPECT_EQ(c.sizes, std::vector<std::size_t>{2});
  EXPECT_TRUE(c.converged);
}

// The paper's loop written plainly (brute-force assignment, no bounds): the oracle for the
// accelerated clusterNormals().
std::vector<int> bruteForceClusters(const std::vector<Eigen::Vector3f>& normals, int num_seeds,
                                    double merge_deg, int max_iterations) {
  std::vector<Eigen::Vector3f> seeds = fibonacciSphere(num_seeds);
  std::vector<int> labels(normals.size()), previous(normals.size(), -1);
  const double cos_merge = std::cos(merge_deg * kPi / 180.0);
  for (int it = 0; it < max_iterations; ++it) {
    for (std::size_t i = 0; i < normals.size(); ++i) {
      int best = 0;
      for (int s = 1; s < static_cast<int>(seeds.size()); ++s)
        if (seeds[s].dot(normals[i]) > seeds[best].dot(normals[i])) best = s;
      labels[i] = best;
    }
    if (labels == previous) break;
    std::vector<Eigen::Vector3d> sum(seeds.size(), Eigen::Vector3d::Zero());
    std::vector<std::size_t> count(seeds.size(), 0);
    for (std::size_t i = 0; i < normals.size(); ++i) {
      sum[labels[i]] += normals[i].cast<double>();
      ++count[labels[i]];
    }
    std::vector<int> into(seeds.size(), -1), kept;
    std::vector<Eigen::Vector3d> dir(seeds.size());
    for (std::size_t s = 0; s < seeds.size(); ++s) {
      if (count[s] == 0) continue;
      dir[s] = sum[s].norm() > 1e-9 * count[s] ? Eigen::Vector3d(sum[s].normalized())
                                               : seeds[s].cast<double>();
      for (const int j : kept)
        if (dir[j].dot(dir[s]) > cos_merge) {
          into[s] = j;
          break;
        }
      if (into[s] < 0) {
        into[s] = static_cast<int>(s);
        kept.push_back(static_cast<int>(s));
      } else {
        sum[into[s]] += sum[s];
        count[into[s]] += count[s];
        if (sum[into[s]].norm() > 1e-9 * count[into[s]]) dir[into[s]] = sum[into[s]].normalized();
      }
    }
    std::vector<int> compact(seeds.size(), -1);
    std::vector<Eigen::Vector3f> next;
    for (const int s : kept) {
      compact[s] = static_cast<int>(next.size());
      next.push_back(dir[s].cast<float>().normalized());
    }
    for (std::size_t i = 0; i < normals.size(); ++i) previous[i] = compact[into[labels[i]]];
    seeds = next;
  }
  return labels;  // indices of the last seeds (the library drops empty ones: compare partitions)
}

TEST(ClusterNormals, EqualsBruteForceLoop) {
  // Noisy normals around a few directions plus uniform ones: many boundary crossings.
  std::mt19937 rng(3);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::vector<Eigen::Vector3f> normals;
  const Eigen::Vector3f centres[] = {Eigen::Vector3f::UnitZ(),
                                     Eigen::Vector3f(1, 1, 0).normalized(),
                                     Eigen::Vector3f(-0.3f, 0.2f, -1.f).normalized()};
  for (int i = 0; i < 6000; ++i) {
    const Eigen::Vector3f noise(gauss(rng), gauss(rng), gauss(rng));
    normals.push_back(i % 4 == 3 ? noise.normalized()
                                 : (centres[i % 3] + 0.15f * noise).normalized());
  }
  for (const int max_iterations : {1, 3, 10, 200}) {
    NormalClusteringParams p;
    p.max_iterations = max_iterations;
    p.merge_angle_deg = 3.f;
    const NormalClusters fast = clusterNormals(normals, p);
    const std::vector<int> slow = bruteForceClusters(normals, 80, 3.0, max_iterations);
    // Same partition: label pairs map one to one.
    std::vector<int> map(200, -1);
    bool same = true;
    for (std::size_t i = 0; i < normals.size() && same; ++i) {
      if (map[slow[i]] < 0) map[slow[i]] = fast.labels[i];
      same = map[slow[i]] == fast.labels[i];
    }
    EXPECT_TRUE(same) << "max_iterations " << max_iterations;
    std::set<int> distinct(slow.begin(), slow.end());
    EXPECT_EQ(distinct.size(), fast.directions.size());
  }
}

// Two normals symmetric about the bisector of two neighbouring seeds, `degrees` apart: the first
// assignment puts them in different clusters, so only the merge step (Step 2.4) can join them.
std::pair<Eigen::Vector3f, Eigen::Vector3f> straddlingNormals(double degrees) {
  const std::vector<Eigen::Vector3f> seeds = fibonacciSphere(80);
  const Eigen::Vector3f a = seeds[40];
  int b = -1;
  for (int j = 0; j < 80; ++j)
    if (j != 40 && (b < 0 || a.dot(seeds[j]) > a.dot(seeds[b]))) b = j;
  const Eigen::Vector3f bisector = (a + seeds[b]).normalized();
  const Eigen::Vector3f axis = a.cross(seeds[b]).normalized();
  const float half = static_cast<float>(degrees * kPi / 360.0);
  return {Eigen::AngleAxisf(-half, axis) * bisector, Eigen::AngleAxisf(half, axis) * bisector};
}

int nearestSeed(const Eigen::Vector3f& n) {
  const std::vector<Eigen::Vector3f> seeds = fibonacciSphere(80);
  int best = 0;
  for (int s = 1; s < 80; ++s)
    if (seeds[s].dot(n) > seeds[best].dot(n)) best = s;
  return best;
}

TEST(ClusterNormals, MergeThresholdOnNormalSets) {
  for (const double degrees : {0.5, 5.0}) {
    const auto [n1, n2] = straddlingNormals(degrees);
    ASSERT_NE(nearestSeed(n1), nearestSeed(n2)) << "the two normals must start in two clusters";
    std::vector<Eigen::Vector3f> normals(100, n1);
    normals.insert(normals.end(), 60, n2);
    const NormalClusters c = clusterNormals(normals);
    EXPECT_TRUE(c.converged);
    EXPECT_EQ(c.directions.size(), degrees < 1.0 ? 1u : 2u) << degrees << "°";
    NormalClusteringParams capped;  // the loop on 40 strided normals, then one assignment
    capped.max_cluster_normals = 40;
    const NormalClusters c40 = clusterNormals(normals, capped);
    EXPECT_EQ(c40.directions.size(), c.directions.size());
    EXPECT_EQ(c40.labels, c.labels);
    NormalClusteringParams no_merge;
    no_merge.merge_angle_deg = 0.f;
    EXPECT_EQ(clusterNormals(normals, no_merge).directions.size(), 2u);
  }
}

// One connected mesh: a grid folded along a hinge so its two halves have normals n1 and n2.
TriangleMesh foldedPlane(const Eigen::Vector3f& n1, const Eigen::Vector3f& n2) {
  const Eigen::Vector3f hinge = n1.cross(n2).normalized();
  const Eigen::Vector3f w1 = n1.cross(hinge), w2 = n2.cross(hinge);
  Soup soup;
  soup.addGrid(Eigen::Vector3f::Zero(), hinge, w1, 10, 10);   // normal hinge × w1 = n1
  soup.addGrid(Eigen::Vector3f::Zero(), -w2, hinge, 10, 10);  // normal -w2 × hinge = n2
  TriangleMesh mesh = soup.weldedMesh();
  mesh.computeVertexNormals();
  return mesh;
}

TEST(PlanarRegions, MergeThresholdOnFoldedPlane) {
  for (const double degrees : {0.5, 5.0}) {
    const auto [n1, n2] = straddlingNormals(degrees);
    const TriangleMesh mesh = foldedPlane(n1, n2);
    ASSERT_EQ(mesh.numComponents(), 1);
    ASSERT_LT(angleDeg(mesh.faceNormal(0), n1), 0.01);
    ASSERT_LT(angleDeg(mesh.faceNormal(static_cast<int>(mesh.numTriangles()) - 1), n2), 0.01);
    const PlanarRegions regions = extractPlanarRegions(mesh);
    ASSERT_TRUE(regions.ok);
    EXPECT_EQ(regions.numClusters(), degrees < 1.0 ? 1 : 2) << degrees << "°";
    // 0.5°: the whole fold is one planar region; 5°: one region per half.
    EXPECT_EQ(regions.numRegions(), degrees < 1.0 ? 1u : 2u);
    EXPECT_NEAR(std::accumulate(regions.region_areas.begin(), regions.region_areas.end(), 0.0),
                degrees < 1.0 ? 2.0 : 2.0 - 0.1, 0.1 + 1e-4);
  }
}

TEST(PlanarRegions, LooseCubeHasSixClustersAndSixFaceRegions) {
  Soup soup;
  soup.addBox(Eigen::Vector3f::Zero(), Eigen::Vector3f(1.f, 1.f, 1.f), 8);
  const TriangleMesh cube = soup.mesh();  // STL-like: six faces that share no vertex
  const PlanarRegions regions = extractPlanarRegions(cube);
  ASSERT_TRUE(regions.ok);
  EXPECT_EQ(regions.numClusters(), 6);
  ASSERT_EQ(regions.numRegions(), 6u);
  for (const double area : regions.region_areas) EXPECT_NEAR(area, 1.0, 1e-5);
  EXPECT_DOUBLE_EQ(regions.largestRegionArea(), regions.region_areas[0]);
}

TEST(PlanarRegions, WeldedCubeHasSixFaceRegions) {
  constexpr int kCells = 10;
  constexpr double kCell = 0.1;
  Soup soup;
  soup.addBox(Eigen::Vector3f::Zero(), Eigen::Vector3f(1.f, 1.f, 1.f), kCells);
  const TriangleMesh cube = soup.weldedMesh();
  ASSERT_EQ(cube.numComponents(), 1);
  const PlanarRegions regions = extractPlanarRegions(cube);
  ASSERT_TRUE(regions.ok);
  // Edge and corner vertices have blended normals and form clusters of their own (6 faces +
  // 12 edges + 8 corners), but only the six faces hold planar regions: each the face minus the
  // strip of triangles touching its edges.
  EXPECT_EQ(regions.numClusters(), 26);
  ASSERT_EQ(regions.numRegions(), 6u);
  std::set<int> face_clusters;
  std::set<int> axes;
  for (std::size_t r = 0; r < 6; ++r) {
    EXPECT_NEAR(regions.region_areas[r], std::pow((kCells - 2) * kCell, 2), 1e-5);
    const int cluster = regions.region_clusters[r];
    face_clusters.insert(cluster);
    const Eigen::Vector3f& d = regions.cluster_directions[cluster];
    int axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    EXPECT_GT(std::abs(d[axis]), 0.9999f);
    axes.insert(axis * 2 + (d[axis] > 0.f ? 1 : 0));
  }
  EXPECT_EQ(face_clusters.size(), 6u);
  EXPECT_EQ(axes.size(), 6u);  // ±x, ±y, ±z
}

TEST(PlanarRegions, SphereHasBoundedClustersAndNoLargeRegion) {
  const TriangleMesh sphere = test::makeIcosphere(1.f, 4);  // 5120 triangles
  const PlanarRegions regions = extractPlanarRegions(sphere);
  ASSERT_TRUE(regions.ok);
  EXPECT_LE(regions.numClusters(), 80);
  EXPECT_GE(regions.numClusters(), 60);  // k-means keeps the seeds spread, no collapse (80 here)
  ASSERT_GT(regions.numRegions(), 0u);
  // 80 equal caps would each hold 1/80 of the sphere: no region may approach a big plane.
  EXPECT_LT(regions.largestRegionArea(), 0.05 * sphere.totalArea());
  EXPECT_EQ(regions.unconverged_components, 0u);
}

TEST(PlanarRegions, DeterministicAndThreadIndependent) {
  TriangleMesh sphere = test::makeIcosphere(1.f, 4);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 0.05f);
  for (Eigen::Vector3f& v : sphere.mutableVertices())
    v += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
  const PlanarRegionParams params;
  ExecutionContext one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  const PlanarRegions a = extractPlanarRegions(sphere, params, one);
  const PlanarRegions b = extractPlanarRegions(sphere, params, two);
  const PlanarRegions c = extractPlanarRegions(sphere, params, two);
  EXPECT_EQ(a.vertex_clusters, b.vertex_clusters);
  EXPECT_EQ(a.triangle_regions, b.triangle_regions);
  EXPECT_EQ(a.region_areas, b.region_areas);
  EXPECT_EQ(b.triangle_regions, c.triangle_regions);
}

TEST(PlanarRegions, EmptyMeshAndInvalidParams) {
  const PlanarRegions empty = extractPlanarRegions(TriangleMesh());
  EXPECT_TRUE(empty.ok);
  EXPECT_EQ(empty.numRegions(), 0u);
  EXPECT_EQ(empty.largestRegionArea(), 0.0);
  PlanarRegionParams bad;
  bad.clustering.num_seeds = -3;
  const PlanarRegions r = extractPlanarRegions(test::makeIcosphere(1.f, 1), bad);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("num_seeds"), std::string::npos);
}

TEST(ModelPlanarArea, CoarseBoxUsesItsFlatFaces) {
  Soup soup;
  soup.addBox(Eigen::Vector3f::Zero(), Eigen::Vector3f(0.4f, 0.3f, 0.5f), 1);
  const TriangleMesh box = soup.weldedMesh();  // 8 vertices, 12 triangles
  ASSERT_EQ(box.numVertices(), 8u);
  const ModelPlanarArea s = modelPlanarArea(box);
  EXPECT_EQ(s.model_regions, 0u);  // every vertex normal is a corner blend
  EXPECT_EQ(s.region_area, 0.0);
  EXPECT_NEAR(s.flat_patch_area, 0.4 * 0.5, 1e-6);  // the largest face
  EXPECT_DOUBLE_EQ(s.area, s.flat_patch_area);
  EXPECT_EQ(modelPlanarArea(TriangleMesh()).area, 0.0);
}

TEST(PlanarRegionFilterCore, BoxOnFloorBeforeWall) {
  const BoxScene s = makeBoxScene();
  ResampleParams rp;
  rp.sampling_interval = 0.05f;
  const ResampleResult samples = resampleMesh(s.scene, rp);
  ASSERT_TRUE(samples.ok);
  std::size_t box_samples = 0;
  for (const int t : samples.triangles) box_samples += t >= s.box_first_triangle ? 1 : 0;
  ASSERT_GT(box_samples, 100u);
  ASSERT_GT(samples.triangles.size(), box_samples + 5000u);

  const PlanarFilterResult r = planarRegionFilter(s.scene, samples.triangles, s.model);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.filtered) << r.reason;
  // S_m is the box's largest face, 0.4 x 0.5 (a flat patch at least as large as its region).
  EXPECT_NEAR(r.max_region_area, 0.4 * 0.5, 1e-6);
  EXPECT_EQ(r.removed_regions, 2u);  // floor and wall
  for (const int i : r.removed) EXPECT_LT(samples.triangles[i], s.box_first_triangle);
  for (const int i : r.kept) EXPECT_GE(samples.triangles[i], s.box_first_triangle);
  EXPECT_EQ(r.kept.size(), box_samples);
  EXPECT_EQ(r.kept.size() + r.removed.size(), samples.triangles.size());
  EXPECT_NEAR(r.removed_fraction(),
              1.0 - static_cast<double>(box_samples) / samples.triangles.size(), 1e-12);

  // The vertex-wise variant on the same scene: floor and wall vertices go, box vertices stay.
  const PlanarRegions regions = extractPlanarRegions(s.scene);
  const PlanarFilterResult v = filterVerticesByPlanarRegions(s.scene, regions, r.max_region_area);
  ASSERT_TRUE(v.ok);
  EXPECT_EQ(v.kept.size(), s.model.numVertices());
  EXPECT_EQ(v.removed.size(), s.scene.numVertices() - s.model.numVertices());
}

// The same scene with scanner-like range noise (σ = 5 mm across 100 mm cells on the floor and
// the wall, 2 mm on the box) and §4.2 normal averaging: floor and wall still go (at least 98%;
// all of them at this seed) and the box stays.
TEST(PlanarRegionFilterCore, BoxOnFloorBeforeWallWithNoise) {
  const BoxScene s = makeBoxScene();
  std::vector<Eigen::Vector3f> vertices = s.scene.vertices();
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 1.f);
  const std::size_t first_box_vertex = vertices.size() - s.model.numVertices();
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const float sigma = v < first_box_vertex ? 0.005f : 0.002f;
    vertices[v] += sigma * Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
  }
  TriangleMesh noisy(vertices, s.scene.triangles());
  NormalAveragingParams averaging;
  averaging.iterations = 2;
  noisy.setNormals(averageNormals(noisy, averaging).normals);
  ResampleParams rp;
  rp.sampling_interval = 0.05f;
  const ResampleResult samples = resampleMesh(noisy, rp);
  ASSERT_TRUE(samples.ok);
  const PlanarFilterResult r = planarRegionFilter(noisy, samples.triangles, s.model);
  ASSERT_TRUE(r.filtered) << r.reason;
  std::size_t planes = 0, planes_removed = 0;
  for (const int t : samples.triangles) planes += t < s.box_first_triangle ? 1 : 0;
  for (const int i : r.removed) {
    EXPECT_LT(samples.triangles[i], s.box_first_triangle) << "a box sample was removed";
    ++planes_removed;
  }
  EXPECT_GT(static_cast<double>(planes_removed) / static_cast<double>(planes), 0.98);
}

TEST(PlanarRegionFilterCore, PassThroughCases) {
  const BoxScene s = makeBoxScene();
  const PlanarRegions regions = extractPlanarRegions(s.scene);
  // Point-cloud scene: samples without source triangles.
  const PlanarFilterResult cloud = filterSamplesByPlanarRegions(regions, {-1, -1, -1}, 0.1);
  EXPECT_TRUE(cloud.ok);
  EXPECT_FALSE(cloud.filtered);
  EXPECT_EQ(cloud.kept, (std::vector<int>{0, 1, 2}));
  EXPECT_NE(cloud.reason.find("triangle mesh"), std::string::npos);
  // A model without planar area (no triangles): S_m = 0 bounds nothing.
  const PlanarFilterResult no_model = planarRegionFilter(s.scene, {0, 1, 2}, TriangleMesh());
  EXPECT_TRUE(no_model.ok);
  EXPECT_FALSE(no_model.filtered);
  EXPECT_EQ(no_model.kept.size(), 3u);
  EXPECT_NE(no_model.reason.find("S_m"), std::string::npos);
  // Triangle indices of another mesh.
  const PlanarFilterResult wrong =
      filterSamplesByPlanarRegions(regions, {0, static_cast<int>(s.scene.numTriangles())}, 0.1);
  EXPECT_FALSE(wrong.ok);
  EXPECT_EQ(wrong.kept.size(), 2u);
  EXPECT_TRUE(wrong.removed.empty());
  // Mixed: a sample without triangle is kept, one on the floor removed.
  const PlanarFilterResult mixed = filterSamplesByPlanarRegions(regions, {-1, 0}, 0.1);
  EXPECT_TRUE(mixed.filtered);
  EXPECT_EQ(mixed.kept, std::vector<int>{0});
  EXPECT_EQ(mixed.removed, std::vector<int>{1});
  EXPECT_EQ(mixed.untracked_samples, 1u);
  // Vertex filter on a mesh the regions do not belong to.
  EXPECT_FALSE(filterVerticesByPlanarRegions(s.model, regions, 0.1).ok);
}

TEST(PlanarRegionColors, RemovedRegionsRedAndPlyWritten) {
  const BoxScene s = makeBoxScene();
  const PlanarRegions regions = extractPlanarRegions(s.scene);
  const double s_m = modelPlanarArea(s.model).area;
  const std::vector<Rgb> colors = regionTriangleColors(regions, s_m);
  ASSERT_EQ(colors.size(), s.scene.numTriangles());
  const Rgb red{214, 39, 40};
  EXPECT_EQ(colors[0], red);                                                     // floor
  EXPECT_NE(colors[static_cast<std::size_t>(s.box_first_triangle) + 100], red);  // box face
  EXPECT_NE(regionTriangleColors(regions)[0], red);  // no threshold: region colours only

  const std::string path = ::testing::TempDir() + "planar_regions_test.ply";
  std::string error;
  ASSERT_TRUE(savePlanarRegionsPLY(path, s.scene, regions, s_m, &error)) << error;
  std::ifstream file(path, std::ios::binary);
  ASSERT_TRUE(file);
  std::string line, header;
  while (std::getline(file, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("element vertex " + std::to_string(s.scene.numVertices())),
            std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(s.scene.numTriangles())),
            std::string::npos);
  const std::streampos body = file.tellg();
  file.seekg(0, std::ios::end);
  EXPECT_EQ(static_cast<std::size_t>(file.tellg() - body),
            s.scene.numVertices() * 15 + s.scene.numTriangles() * 16);
  std::remove(path.c_str());
  EXPECT_FALSE(savePlanarRegionsPLY(path, s.model, regions, s_m, &error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace pcl_spinrec
