// Geometric-consistency grouping, rigid pose from correspondences, Eq. (2) verification, and
// the recognition driver's merging, on synthetic oriented points with known poses.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "pcl_spinrec/core/grouping.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/verification.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

Eigen::Matrix4f randomPose(std::mt19937& rng, float max_translation) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::uniform_real_distribution<float> u(-max_translation, max_translation);
  const Eigen::Quaternionf q(g(rng), g(rng), g(rng), g(rng));
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return T;
}

OrientedPoints transformed(const OrientedPoints& in, const Eigen::Matrix4f& T) {
  OrientedPoints out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    out.points.push_back(T.topLeftCorner<3, 3>() * in.points[i] + T.topRightCorner<3, 1>());
    out.normals.push_back(T.topLeftCorner<3, 3>() * in.normals[i]);
  }
  return out;
}

// Samples of a bumpy closed surface (an icosphere with radius varying by direction).
OrientedPoints bumpySamples(float radius) {
  TriangleMesh sphere = test::makeIcosphere(radius, 3);
  for (auto& p : sphere.mutableVertices()) {
    const Eigen::Vector3f u = p.normalized();
    p = u * radius * (1.f + 0.25f * std::sin(3.f * u.x()) * std::cos(2.f * u.y()));
  }
  sphere.computeVertexNormals();
  return {sphere.vertices(), sphere.normals()};
}

double poseError(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b, double* rot_deg) {
  const Eigen::Matrix3f r = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  *rot_deg = std::acos(std::clamp((r.trace() - 1.f) / 2.f, -1.f, 1.f)) * 180.0 / M_PI;
  return (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm();
}

TEST(RigidTransform, RecoversPoseFromNoisyCorrespondences) {
  std::mt19937 rng(2);
  std::normal_distribution<float> noise(0.f, 0.001f);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix4f T = randomPose(rng, 2.f);
    std::vector<Eigen::Vector3f> src, dst;
    std::uniform_real_distribution<float> u(-0.2f, 0.2f);
    for (int i = 0; i < 30; ++i) {
      src.emplace_back(u(rng), u(rng), u(rng));
      dst.push_back(T.topLeftCorner<3, 3>() * src.back() + T.topRightCorner<3, 1>() +
                    Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
    }
    Eigen::Matrix4f estimate;
    ASSERT_TRUE(estimateRigidTransform(src, dst, estimate));
    double rot;
    EXPECT_LT(poseError(T, estimate, &rot), 1e-3);
    EXPECT_LT(rot, 0.5);
  }
  // Collinear points do not fix a rotation.
  std::vector<Eigen::Vector3f> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  Eigen::Matrix4f estimate;
  EXPECT_FALSE(estimateRigidTransform(line, line, estimate));
}

TEST(Grouping, FindsTheTruePoseAndDropsOutliers) {
  std::mt19937 rng(4);
  const OrientedPoints model = bumpySamples(0.1f);
  const Eigen::Matrix4f T = randomPose(rng, 1.f);
  const OrientedPoints scene = transformed(model, T);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(model.size()) - 1);
  std::vector<SimilarityCorrespondence> correspondences;
  std::vector<char> is_outlier;
  for (int k = 0; k < 120; ++k) {
    const int m = pick(rng);
    const bool outlier = k % 3 == 0;  // a third are wrong
    correspondences.push_back({m, outlier ? pick(rng) : m, 1.f});
    is_outlier.push_back(outlier && correspondences.back().scene != m);
  }
  GroupingParams params;
  params.resolution = 0.01f;
  const GroupingResult result = groupCorrespondences(correspondences, model, scene, params);
  ASSERT_FALSE(result.groups.empty()) << result.reason;
  const CorrespondenceGroup& best = result.groups.front();
  double rot;
  EXPECT_LT(poseError(T, best.T_scene_model, &rot), 1e-4);
  EXPECT_LT(rot, 0.05);
  int outliers_in_best = 0;
  for (int m : best.members) outliers_in_best += is_outlier[m];
  EXPECT_EQ(outliers_in_best, 0);
  EXPECT_GE(best.members.size(), 60u);
  // Spin-map coordinates are rigid invariants.
  const Eigen::Vector2f a = spinMapCoordinates(model.points[0], model.normals[0], model.points[9]);
  const Eigen::Vector2f b = spinMapCoordinates(scene.points[0], scene.normals[0], scene.points[9]);
  EXPECT_LT((a - b).norm(), 1e-5f);
}

// ExecutionContext::num_threads (set from --threads): the groups, their order and poses are the
// same with 1 and 2 threads, and an out-of-range count is refused by name.
TEST(Grouping, SameGroupsWithOneAndTwoThreads) {
  std::mt19937 rng(7);
  const OrientedPoints model = bumpySamples(0.1f);
  const OrientedPoints scene = transformed(model, randomPose(rng, 1.f));
  std::uniform_int_distribution<int> pick(0, static_cast<int>(model.size()) - 1);
  std::vector<SimilarityCorrespondence> correspondences;
  for (int k = 0; k < 150; ++k) {
    const int m = pick(rng);
    correspondences.push_back({m, k % 2 == 0 ? pick(rng) : m, 1.f});
  }
  GroupingParams params;
  params.resolution = 0.01f;
  ExecutionContext ctx;
  ctx.num_threads = 1;
  const GroupingResult one = groupCorrespondences(correspondences, model, scene, params, ctx);
  ctx.num_threads = 2;
  const GroupingResult two = groupCorrespondences(correspondences, model, scene, params, ctx);
  ASSERT_FALSE(one.groups.empty()) << one.reason;
  ASSERT_EQ(one.groups.size(), two.groups.size());
  for (std::size_t g = 0; g < one.groups.size(); ++g) {
    EXPECT_EQ(one.groups[g].members, two.groups[g].members) << "group " << g;
    EXPECT_TRUE(one.groups[g].T_scene_model == two.groups[g].T_scene_model) << "group " << g;
  }
  ctx.num_threads = -1;
  EXPECT_NE(
      groupCorrespondences(correspondences, model, scene, params, ctx).reason.find("num_threads"),
      std::string::npos);
}

TEST(Grouping, TooFewCorrespondencesGiveAReason) {
  const OrientedPoints model = bumpySamples(0.1f);
  GroupingParams params;
  params.resolution = 0.01f;
  const GroupingResult result =
      groupCorrespondences({{0, 0, 1.f}, {1, 1, 1.f}}, model, model, params);
  EXPECT_TRUE(result.groups.empty());
  EXPECT_FALSE(result.reason.empty());
  params.resolution = 0.f;
  EXPECT_NE(groupCorrespondences({}, model, model, params).reason.find("resolution"),
            std::string::npos);
}

TEST(PointGrid, RadiusSearchMatchesBruteForce) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> points(3000);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  const PointGrid grid(points, 0.1f);
  std::vector<int> found;
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    for (float radius : {0.05f, 0.1f, 0.25f}) {
      grid.radiusSearch(query, radius, found);
      std::vector<int> expected;
      for (int i = 0; i < 3000; ++i)
        if ((points[i] - query).norm() <= radius) expected.push_back(i);
      EXPECT_EQ(found, expected);
      // forEachWithin(): the same points, each once, with their squared distances.
      std::vector<int> visited;
      grid.forEachWithin(query, radius, [&](int i, float d2) {
        visited.push_back(i);
        EXPECT_EQ(d2, (points[i] - query).squaredNorm());
      });
      std::sort(visited.begin(), visited.end());
      EXPECT_EQ(visited, found);
      float d;
      const int nearest = grid.nearestWithin(query, radius, &d);
      if (expected.empty()) {
        EXPECT_EQ(nearest, -1);
      } else {
        float best = 1e9f;
        for (int i : expected) best = std::min(best, (points[i] - query).norm());
        EXPECT_FLOAT_EQ(d, best);
      }
    }
  }
}

// Fuzz regression (test/fuzz/regressions/fuzz_recognizer/): cell indices beyond the int range
// were converted with overflow (undefined; on x86 they became INT_MIN), so a query box from
// inside the range to beyond it was empty and missed a point at distance 0.
TEST(PointGrid, FindsPointsBeyondTheIntCellRange) {
  const float x = 2147483648.f;  // 2^31 cells of size 1; floats are 256 apart here
  const std::vector<Eigen::Vector3f> points = {{x, 0.f, 0.f}, {0.f, 0.f, 0.f}};
  const PointGrid grid(points, 1.f);
  std::vector<int> found;
  grid.radiusSearch(Eigen::Vector3f(x, 0.f, 0.f), 256.f, found);
  EXPECT_EQ(found, std::vector<int>{0});
  float d = -1.f;
  EXPECT_EQ(grid.nearestWithin(Eigen::Vector3f(x, 0.f, 0.f), 256.f, &d), 0);
  EXPECT_EQ(d, 0.f);
  grid.radiusSearch(Eigen::Vector3f(-x, 0.f, 0.f), 256.f, found);
  EXPECT_TRUE(found.empty());
}

// A radius far above the cell size (here 10^7 cells per axis) used to walk every cell of the
// query box, a hang; it now tests the points directly, with the same answer as brute force.
TEST(PointGrid, HugeRadiusMatchesBruteForceWithoutWalkingCells) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> points(200);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  points.emplace_back(1e30f, 0.f, 0.f);
  const PointGrid grid(points, 1e-3f);
  std::vector<int> found;
  for (float radius : {1.5f, 1e4f, std::numeric_limits<float>::infinity()}) {
    const Eigen::Vector3f query(0.5f, 0.f, 0.f);
    grid.radiusSearch(query, radius, found);
    std::vector<int> expected;
    for (int i = 0; i < static_cast<int>(points.size()); ++i)
      if ((points[i] - query).squaredNorm() <= radius * radius) expected.push_back(i);
    EXPECT_EQ(found, expected) << "radius " << radius;
    float d = 0.f;
    const int nearest = grid.nearestWithin(query, radius, &d);
    ASSERT_GE(nearest, 0);
    for (const auto& p : points) EXPECT_LE(d, (p - query).norm());
  }
}

// Fuzz regression (test/fuzz/regressions/fuzz_recognizer/sample_cloud_cell_overflow): the
// Poisson-disk cell index of a point 1e13 intervals out overflowed int (undefined; the sanitizer
// build stops on the neighbouring-cell arithmetic). Far points are sampled like near ones.
TEST(SampleCloud, PointsFarBeyondTheIntCellRangeAreSampled) {
  const std::vector<Eigen::Vector3f> points = {
      {0.f, 0.f, 0.f}, {1e13f, 0.f, 0.f}, {1e13f, 0.f, 0.5f}, {-1e13f, 3e13f, 0.f}};
  const std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::UnitZ());
  const SurfaceSamples s = sampleCloud(points, normals, 1.f, 1);
  // The two points 0.5 apart are one sample; the other two are their own.
  EXPECT_EQ(s.points.size(), 3u);
  for (const auto& p : s.points) EXPECT_TRUE(p.allFinite());
}

TEST(Verification, AcceptsTheTruePoseAndRejectsAWrongOne) {
  std::mt19937 rng(9);
  const OrientedPoints model = bumpySamples(0.1f);
  const Eigen::Matrix4f T = randomPose(rng, 1.f);
  // Scene: the visible half of the transformed model plus random clutter.
  OrientedPoints scene;
  const OrientedPoints moved = transformed(model, T);
  for (std::size_t i = 0; i < moved.size(); ++i)
    if (model.points[i].x() > 0.f) {
      scene.points.push_back(moved.points[i]);
      scene.normals.push_back(moved.normals[i]);
    }
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  for (int k = 0; k < 2000; ++k) {
    scene.points.emplace_back(u(rng), u(rng), u(rng));
    scene.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
  }
  const float d = 0.1f * 0.2f;  // icosphere level 3 edge ~ 0.2 r
  VerificationParams params;
  params.resolution = d;
  params.min_valid_fraction = 0.3f;
  const Verifier verifier(model, scene, params);

  // One correct seed pair spreads over the visible half.
  int seed_model = 0;
  while (model.points[seed_model].x() <= 0.5f * 0.1f) ++seed_model;
  int seed_scene = 0;
  while ((scene.points[seed_scene] - moved.points[seed_model]).norm() > 1e-6f) ++seed_scene;
  Eigen::Matrix4f perturbed = T;
  perturbed.topRightCorner<3, 1>() += Eigen::Vector3f(0.3f * d, 0.f, 0.f);
  const VerificationResult good = verifier.verify(perturbed, {{seed_model, seed_scene}});
  EXPECT_TRUE(good.accepted);
  EXPECT_GT(good.valid_fraction, 0.4f);
  // Half is visible; hidden model samples within the Eq. (2) threshold (2 d) of the visible
  // rim also find partners, which adds a band of about 0.1-0.2 of the sphere.
  EXPECT_LT(good.valid_fraction, 0.75f);
  double rot;
  EXPECT_LT(poseError(T, good.T_scene_model, &rot), 0.1 * d);  // refinement removed the offset

  const Eigen::Matrix4f wrong = randomPose(rng, 1.f);
  const VerificationResult bad = verifier.verify(wrong, {{seed_model, seed_scene}});
  EXPECT_FALSE(bad.accepted);
}

}  // namespace
}  // namespace pcl_spinrec

namespace pcl_spinrec {
namespace {

// Samples of the square [-h, h]^2 in the plane x = x0, spacing d, normals toward -x.
OrientedPoints squareFacingMinusX(float x0, float h, float d) {
  OrientedPoints out;
  for (float y = -h; y <= h + 1e-6f; y += d)
    for (float z = -h; z <= h + 1e-6f; z += d) {
      out.points.emplace_back(x0, y, z);
      out.normals.emplace_back(-1.f, 0.f, 0.f);
    }
  return out;
}

// The whole-ray test of a candidate instance: a scanner at the origin, a 1 m wall at x = 2 and
// a 0.2 m square model facing the scanner, placed on, in front of, behind and beside the wall.
TEST(Verification, LineOfSightTellsSeenThroughFromHidden) {
  const float d = 0.02f;
  const OrientedPoints wall = squareFacingMinusX(2.f, 0.5f, d);
  const OrientedPoints model = squareFacingMinusX(0.f, 0.1f, d);
  VerificationParams params;
  params.resolution = d;
  params.has_viewpoint = true;
  const Verifier verifier(model, wall, params);
  auto at = [](float x, float y) {
    Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
    T.topRightCorner<3, 1>() = Eigen::Vector3f(x, y, 0.f);
    return T;
  };
  const int n = static_cast<int>(model.size());

  const LineOfSight on = verifier.lineOfSight(at(2.f, 0.f), verifier.matchAll(at(2.f, 0.f)));
  EXPECT_EQ(on.facing, n);
  EXPECT_EQ(on.matched, n);
  EXPECT_EQ(on.violations(), 0);

  // Half a metre in front of the wall: the scanner saw the wall through it.
  const LineOfSight front = verifier.lineOfSight(at(1.5f, 0.f), verifier.matchAll(at(1.5f, 0.f)));
  EXPECT_EQ(front.matched, 0);
  EXPECT_EQ(front.surface_behind, n);
  EXPECT_EQ(front.violations(), n);

  // Behind the wall: hidden, no evidence against it.
  const LineOfSight behind = verifier.lineOfSight(at(2.5f, 0.f), verifier.matchAll(at(2.5f, 0.f)));
  EXPECT_EQ(behind.occluded, n);
  EXPECT_EQ(behind.violations(), 0);

  // Beside the wall, where the scanner saw nothing at all.
  const LineOfSight open = verifier.lineOfSight(at(2.f, 1.f), verifier.matchAll(at(2.f, 1.f)));
  EXPECT_EQ(open.unseen, n);
  EXPECT_EQ(open.violations(), n);

  // Stopping early: the counts stop just past the limit.
  const LineOfSight stopped =
      verifier.lineOfSight(at(1.5f, 0.f), verifier.matchAll(at(1.5f, 0.f)), 10);
  EXPECT_EQ(stopped.violations(), 11);

  // Without the scanner position there is nothing to test.
  params.has_viewpoint = false;
  const Verifier blind(model, wall, params);
  EXPECT_EQ(blind.lineOfSight(at(1.5f, 0.f), {}).facing, 0);
}

// The surface-continuation test: a 0.2 m square model laid into a 1 m wall is matched by a
// patch of the wall, which goes on flat beyond the model's outline; the same square standing
// 0.2 m in front of the wall (the front face of a box) ends where the model ends.
TEST(Verification, ContinuationTellsAPatchOfALargerSurfaceFromAnObject) {
  const float d = 0.02f;
  OrientedPoints scene = squareFacingMinusX(2.f, 0.5f, d);
  const OrientedPoints front = squareFacingMinusX(1.8f, 0.1f, d);
  scene.points.insert(scene.points.end(), front.points.begin(), front.points.end());
  scene.normals.insert(scene.normals.end(), front.normals.begin(), front.normals.end());
  const OrientedPoints model = squareFacingMinusX(0.f, 0.1f, d);
  VerificationParams params;
  params.resolution = d;
  const Verifier verifier(model, scene, params);
  auto at = [](float x) {
    Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
    T(0, 3) = x;
    return T;
  };
  const int n = static_cast<int>(model.size());  // 11 x 11

  const SurfaceContinuation in_wall = verifier.continuation(at(2.f), verifier.matchAll(at(2.f)));
  EXPECT_EQ(in_wall.inliers, n);
  // Bordering: the outline (4 x 11 - 4 corners counted once = 40) and the ring inside it (32),
  // which has the wall's row just outside the model within 2 d. Continued: the outline only
  // (for the inner ring, that row lies within 1.5 d of the model).
  EXPECT_EQ(in_wall.bordering, 72);
  EXPECT_EQ(in_wall.continued, 40);
  EXPECT_GT(in_wall.fraction(), 0.3f);

  const SurfaceContinuation box = verifier.continuation(at(1.8f), verifier.matchAll(at(1.8f)));
  EXPECT_EQ(box.inliers, n);
  EXPECT_EQ(box.continued, 0);  // the wall behind is 10 d off the face's plane
  EXPECT_EQ(box.fraction(), 0.f);

  const SurfaceContinuation none = verifier.continuation(at(1.f), verifier.matchAll(at(1.f)));
  EXPECT_EQ(none.inliers, 0);
  EXPECT_EQ(none.fraction(), 0.f);
}

TEST(UnitWarnings, NameTheLikelyUnitMixUp) {
  const Eigen::Vector3f metre_scene(10.f, 8.f, 3.f), mm_model(500.f, 130.f, 150.f);
  EXPECT_TRUE(unitWarnings(Eigen::Vector3f(0.5f, 0.13f, 0.15f), metre_scene, 0.01f).empty());
  const auto too_large = unitWarnings(mm_model, metre_scene, 0.01f);
  ASSERT_EQ(too_large.size(), 1u);
  EXPECT_NE(too_large[0].find("same units"), std::string::npos);
  // ... with what to do, naming the app's options.
  EXPECT_NE(too_large[0].find("--model-scale 0.001, or --model-units mm --scene-units m"),
            std::string::npos)
      << too_large[0];
  // A model in metres in a scene whose interval d came from millimetres.
  const auto too_small = unitWarnings(Eigen::Vector3f(0.5f, 0.13f, 0.15f), mm_model, 4.f);
  ASSERT_EQ(too_small.size(), 1u);
  EXPECT_NE(too_small[0].find("--model-scale 1000"), std::string::npos) << too_small[0];
  const std::vector<Eigen::Vector3f> points = {
      {0, 0, 0}, {1, 2, 3}, {std::nanf(""), 0, 0}, {-1, 0, 1}};
  EXPECT_TRUE(boundingExtent(points).isApprox(Eigen::Vector3f(2, 2, 3)));
  EXPECT_TRUE(boundingExtent({}).isZero());
}

}  // namespace
}  // namespace pcl_spinrec
