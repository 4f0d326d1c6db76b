// The generalization benchmark's scenes (simulation/benchmark_scenes.h): the pool and its fixed
// split, the scene rules the issue sets (2-5 targets of the scene's split, some twice, upright
// and lying, scanner at 1.5-8 m), determinism, refusals.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <set>

#include "pcl_spinrec/simulation/benchmark_scenes.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

const BenchmarkObject& poolObject(const std::string& name) {
  const auto& pool = benchmarkObjectPool();
  return *std::find_if(pool.begin(), pool.end(),
                       [&](const BenchmarkObject& o) { return o.name == name; });
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(BenchmarkScenes, PoolHasTwoDisjointHalvesOfAtLeastSixObjects) {
  std::map<std::string, int> per_split;
  std::set<std::string> names;
  for (const auto& o : benchmarkObjectPool()) {
    EXPECT_TRUE(o.split == "tuning" || o.split == "evaluation") << o.name << ": " << o.split;
    EXPECT_TRUE(names.insert(o.name).second) << "pool name twice: " << o.name;
    ++per_split[o.split];
  }
  EXPECT_GE(names.size(), 12u);
  EXPECT_GE(per_split["tuning"], 6);
  EXPECT_GE(per_split["evaluation"], 6);
}

TEST(BenchmarkScenes, SeedsOneToThirtyTuneAndThirtyOneToSixtyEvaluate) {
  EXPECT_EQ(benchmarkSplitOfSeed(1), "tuning");
  EXPECT_EQ(benchmarkSplitOfSeed(30), "tuning");
  EXPECT_EQ(benchmarkSplitOfSeed(31), "evaluation");
  EXPECT_EQ(benchmarkSplitOfSeed(60), "evaluation");
  for (int bad : {0, 61, -3}) {
    EXPECT_EQ(benchmarkSplitOfSeed(bad), "");
    BenchmarkScene scene;
    std::string why;
    EXPECT_FALSE(makeBenchmarkScene(bad, test::dataPath(""), scene, &why));
    EXPECT_NE(why.find("outside 1-60"), std::string::npos) << why;
  }
}

TEST(BenchmarkScenes, FileObjectsAreScaledToTheirSize) {
  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/meshes/fandisk.off");
  for (const char* name : {"fandisk", "rabbit", "gearwheel"}) {
    const BenchmarkObject& o = poolObject(name);
    TriangleMesh mesh;
    std::string why;
    ASSERT_TRUE(buildBenchmarkObject(o, test::dataPath(""), mesh, &why)) << why;
    Eigen::Vector3f lo = mesh.vertices().front(), hi = lo;
    for (const auto& v : mesh.vertices()) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    EXPECT_NEAR((hi - lo).maxCoeff(), o.size, 1e-4f * o.size) << name;
    EXPECT_TRUE(mesh.hasNormals()) << name;
  }
}

TEST(BenchmarkScenes, EveryScenePlacesItsSplitsObjectsAsTheIssueSays) {
  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/meshes/fandisk.off");
  std::map<std::string, std::set<std::string>> targets_of_split;
  int twice = 0, lying = 0, upright = 0;
  for (int seed = 1; seed <= 60; ++seed) {
    BenchmarkScene scene;
    std::string why;
    ASSERT_TRUE(makeBenchmarkScene(seed, test::dataPath(""), scene, &why)) << seed << ": " << why;
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(scene.split, benchmarkSplitOfSeed(seed));
    EXPECT_GE(scene.targets.size(), 2u);
    EXPECT_LE(scene.targets.size(), 5u);
    EXPECT_GE(scene.distance, 1.5f);
    EXPECT_LE(scene.distance, 8.f);
    EXPECT_GE(scene.point_spacing, 0.003f);
    EXPECT_LE(scene.point_spacing, 0.006f);
    std::set<std::string> distinct(scene.targets.begin(), scene.targets.end());
    twice += distinct.size() < scene.targets.size();
    for (const auto& t : scene.targets) {
      EXPECT_EQ(poolObject(t).split, scene.split) << t;
      targets_of_split[scene.split].insert(t);
    }
    for (const auto& d : scene.distractors) {
      EXPECT_EQ(poolObject(d).split, scene.split) << d;
      EXPECT_FALSE(distinct.count(d)) << d << " is both target and distractor";
    }
    // Queries: each target object once, then one object of the split absent from the scene.
    ASSERT_EQ(scene.queries.size(), distinct.size() + 1);
    for (std::size_t k = 0; k + 1 < scene.queries.size(); ++k)
      EXPECT_TRUE(distinct.count(scene.queries[k])) << scene.queries[k];
    const std::string& absent = scene.queries.back();
    EXPECT_EQ(poolObject(absent).split, scene.split);
    EXPECT_FALSE(distinct.count(absent) || contains(scene.distractors, absent)) << absent;
    // Targets stand upright (the model's z up) or lie on a side (its z horizontal).
    for (const auto& o : scene.description.objects) {
      if (o.role != "target") continue;
      const float up = o.T_scene_model(2, 2);
      EXPECT_TRUE(std::abs(up - 1.f) < 1e-5f || std::abs(up) < 1e-5f) << o.name << " " << up;
      (std::abs(up - 1.f) < 1e-5f ? upright : lying)++;
    }
    // The scanner's window holds the region in front of it.
    const ScannerParams& sc = scene.description.scanner;
    EXPECT_LT(sc.azimuth_min_deg, 0.0);
    EXPECT_GT(sc.azimuth_max_deg, 0.0);
    EXPECT_LT(sc.elevation_min_deg, 0.0);
    EXPECT_NEAR(sc.azimuth_step_deg * 3.14159265 / 180.0 * scene.distance, scene.point_spacing,
                1e-6);
  }
  // Over each split's 30 scenes, every object of the split is a target at least once.
  for (const auto& o : benchmarkObjectPool())
    EXPECT_TRUE(targets_of_split[o.split].count(o.name)) << o.name << " is never a target";
  EXPECT_GT(twice, 5) << "scenes with an object twice";
  EXPECT_GT(lying, 20);
  EXPECT_GT(upright, 20);
}

TEST(BenchmarkScenes, TheSameSeedGivesTheSameScene) {
  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/meshes/fandisk.off");
  BenchmarkScene a, b, c;
  ASSERT_TRUE(makeBenchmarkScene(37, test::dataPath(""), a));
  ASSERT_TRUE(makeBenchmarkScene(37, test::dataPath(""), b));
  ASSERT_TRUE(makeBenchmarkScene(38, test::dataPath(""), c));
  ASSERT_EQ(a.description.objects.size(), b.description.objects.size());
  for (std::size_t k = 0; k < a.description.objects.size(); ++k) {
    EXPECT_EQ(a.description.objects[k].name, b.description.objects[k].name);
    EXPECT_EQ(a.description.objects[k].T_scene_model, b.description.objects[k].T_scene_model);
  }
  EXPECT_EQ(a.description.scanner.azimuth_step_deg, b.description.scanner.azimuth_step_deg);
  EXPECT_EQ(a.queries, b.queries);
  EXPECT_NE(a.distance, c.distance);
}

TEST(BenchmarkScenes, MissingDataFolderIsAnErrorNamingTheFile) {
  // Seed 1's first object is drawn from the tuning split; any file object fails without data.
  std::string why;
  int failures = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    BenchmarkScene scene;
    if (!makeBenchmarkScene(seed, "/nonexistent/data", scene, &why)) {
      ++failures;
      EXPECT_NE(why.find("/nonexistent/data/"), std::string::npos) << why;
    }
  }
  EXPECT_GT(failures, 0);
}

}  // namespace
}  // namespace pcl_spinrec
