// Fast marching geodesics (Kimmel & Sethian 1998) against exact oracles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "fm_test_meshes.h"
#include "pcl_spinrec/core/fast_marching.h"

namespace pcl_spinrec {
namespace {

using test::ErrorStats;

TEST(KimmelSethianUpdate, ReproducesCausalPlanarWavesAndFallsBackOtherwise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int causal = 0, non_causal = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector2d pa(0.0, 0.0), pb(1.0, 0.0);
    const Eigen::Vector2d pc(unit(rng) * 1.4 - 0.2, 0.2 + unit(rng));
    if ((pa - pc).dot(pb - pc) <= 0.0) continue;  // acute corner at C only
    const double phi = 0.1 + unit(rng) * (M_PI - 0.2);
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));  // front moves from AB toward C
    const double ta = dir.dot(pa) + 3.0, tb = dir.dot(pb) + 3.0, tc = dir.dot(pc) + 3.0;
    const double a = (pb - pc).norm(), b = (pa - pc).norm();
    const double cos_c = (pa - pc).dot(pb - pc) / (a * b);
    const double got = kimmelSethianUpdate(ta, tb, a, b, cos_c);
    // The characteristic through C meets the line AB at x = C.x - C.y·dir.x/dir.y.
    const double foot = pc.x() - pc.y() * dir.x() / dir.y();
    const double edge_path = std::min(ta + b, tb + a);
    if (foot > 0.01 && foot < 0.99) {
      ++causal;
      EXPECT_NEAR(got, tc, 1e-9) << "trial " << trial;
    } else if (foot < -0.01 || foot > 1.01) {
      ++non_causal;
      EXPECT_NEAR(got, edge_path, 1e-9) << "trial " << trial;
    }
    EXPECT_LE(got, edge_path + 1e-12);
    // Symmetric in the roles of A and B.
    EXPECT_NEAR(kimmelSethianUpdate(tb, ta, b, a, cos_c), got, 1e-12);
  }
  EXPECT_GT(causal, 300);
  EXPECT_GT(non_causal, 100);
}

TEST(KimmelSethianUpdate, ObtuseCornerUsesEdgePaths) {
  // Without unfolding an obtuse corner cannot take the planar update.
  EXPECT_DOUBLE_EQ(kimmelSethianUpdate(0.0, 0.1, 1.0, 1.0, -0.5), std::min(0.0 + 1.0, 0.1 + 1.0));
}

// Flat jittered grid, source in the middle: the geodesic distance is the Euclidean one.
struct FlatCase {
  TriangleMesh mesh = test::jitteredGrid(60, 60, 1.f, 0.3f, 42);
  int source = 30 * 61 + 30;
  ErrorStats errors(bool unfold) const {
    FastMarchingParams params;
    params.unfold_obtuse = unfold;
    const auto field = geodesicDistances(mesh, {source}, params);
    const Eigen::Vector3f s = mesh.vertices()[source];
    return test::relativeErrors(
        mesh, field, [&](const Eigen::Vector3f& p) { return (p - s).norm(); },
        5.0 * mesh.resolution());
  }
};

TEST(GeodesicDistances, FlatObtuseMeshWithUnfoldingIsWithinOnePercent) {
  FlatCase flat;
  const double obtuse = test::obtuseFraction(flat.mesh);
  EXPECT_GT(obtuse, 0.4) << "the test mesh must be dominated by obtuse triangles";
  const ErrorStats e = flat.errors(true);
  std::cout << "flat jittered grid (" << 100.0 * obtuse << "% obtuse), unfolding: mean rel. error "
            << 100.0 * e.mean << "%, max " << 100.0 * e.max << "% over " << e.count
            << " vertices\n";
  EXPECT_GT(e.count, 2000u);
  EXPECT_LE(e.mean, 0.01);
  EXPECT_LE(e.max, 0.03);
}

TEST(GeodesicDistances, WithoutUnfoldingTheSameMeshIsMeasurablyWorse) {
  FlatCase flat;
  const ErrorStats with = flat.errors(true);
  const ErrorStats without = flat.errors(false);
  std::cout << "flat jittered grid without unfolding: mean " << 100.0 * without.mean << "%, max "
            << 100.0 * without.max << "% (with: mean " << 100.0 * with.mean << "%, max "
            << 100.0 * with.max << "%)\n";
  EXPECT_GT(without.mean, 2.0 * with.mean);
  EXPECT_GT(without.max, with.max);
}

double greatCircle(const Eigen::Vector3f& s, const Eigen::Vector3f& p, double r) {
  const double c = std::clamp(static_cast<double>(s.normalized().dot(p.normalized())), -1.0, 1.0);
  return r * std::acos(c);
}

TEST(GeodesicDistances, SphereMatchesGreatCircles) {
  for (int kind = 0; kind < 2; ++kind) {
    const TriangleMesh mesh = kind == 0 ? test::icoSphere(4, 1.f) : test::uvSphere(48, 96, 1.f);
    const int source = kind == 0 ? 0 : 1 + 20 * 96;  // a vertex off the poles for the UV sphere
    const auto field = geodesicDistances(mesh, {source});
    const Eigen::Vector3f s = mesh.vertices()[source];
    const ErrorStats e = test::relativeErrors(
        mesh, field, [&](const Eigen::Vector3f& p) { return greatCircle(s, p, 1.0); }, 1e-6);
    std::cout << (kind == 0 ? "icosphere" : "uv sphere") << " (" << mesh.numTriangles()
              << " triangles, " << 100.0 * test::obtuseFraction(mesh)
              << "% obtuse): mean rel. error " << 100.0 * e.mean << "%, max " << 100.0 * e.max
              << "%\n";
    EXPECT_LE(e.mean, 0.02);
    for (float t : field) EXPECT_TRUE(std::isfinite(t));
  }
}

// Segment a-b passes through the open square (lo, hi)²?
bool crossesSquare(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double lo, double hi) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    if (std::abs(d[axis]) < 1e-15) {
      if (a[axis] <= lo || a[axis] >= hi) return false;
      continue;
    }
    double u = (lo - a[axis]) / d[axis], w = (hi - a[axis]) / d[axis];
    if (u > w) std::swap(u, w);
    t0 = std::max(t0, u);
    t1 = std::min(t1, w);
  }
  return t1 - t0 > 1e-9;
}

TEST(GeodesicDistances, HoleIsWalkedAround) {
  // 40×40 grid with the cells [15, 25)² removed; the oracle is the shortest path around the
  // square (straight, or through one or two of its corners).
  const TriangleMesh mesh = test::jitteredGrid(
      40, 40, 1.f, 0.25f, 3, [](int i, int j) { return i >= 15 && i < 25 && j >= 15 && j < 25; });
  const int source = 20 * 41 + 5;
  const Eigen::Vector2d s = mesh.vertices()[source].head<2>().cast<double>();
  const std::vector<Eigen::Vector2d> corners{{15, 15}, {25, 15}, {25, 25}, {15, 25}};
  auto oracle = [&](const Eigen::Vector3f& p3) {
    const Eigen::Vector2d p = p3.head<2>().cast<double>();
    if (!crossesSquare(s, p, 15, 25)) return (p - s).norm();
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      if (crossesSquare(s, corners[i], 15, 25)) continue;
      if (!crossesSquare(corners[i], p, 15, 25))
        best = std::min(best, (corners[i] - s).norm() + (p - corners[i]).norm());
      for (int j : {(i + 1) % 4, (i + 3) % 4})
        if (!crossesSquare(corners[j], p, 15, 25))
          best = std::min(best, (corners[i] - s).norm() + 10.0 + (p - corners[j]).norm());
    }
    return best;
  };
  const auto field = geodesicDistances(mesh, {source});
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    const bool isolated = mesh.vertexTriangles(static_cast<int>(v)).empty();  // inside the hole
    EXPECT_EQ(std::isinf(field[v]), isolated);
    EXPECT_EQ(std::isinf(oracle(mesh.vertices()[v])), isolated);
  }
  const ErrorStats e = test::relativeErrors(mesh, field, oracle, 5.0);
  std::cout << "grid with a hole: mean rel. error " << 100.0 * e.mean << "%, max " << 100.0 * e.max
            << "%\n";
  EXPECT_LE(e.mean, 0.02);
  EXPECT_LE(e.max, 0.06);
  // Straight behind the hole the path detours by 2·√(15² + 5²) − 30 ≈ 1.6.
  const int behind = 20 * 41 + 35;
  EXPECT_GT(field[behind], (mesh.vertices()[behind] - mesh.vertices()[source]).norm() + 1.2f);
}

TEST(GeodesicDistances, NonManifoldEdgeGivesEachFlapItsOwnDistances) {
  // Three planar flaps (10×10 grids) share the edge x = 0, z ∈ [0, 10]. With the source on the
  // shared edge, every flap must carry exactly the field of a single flap marched alone.
  const int n = 10;
  auto build = [&](int flaps) {
    std::vector<Eigen::Vector3f> v;
    std::vector<Eigen::Vector3i> t;
    for (int z = 0; z <= n; ++z) v.emplace_back(0.f, 0.f, static_cast<float>(z));
    for (int flap = 0; flap < flaps; ++flap) {
      const double angle = 2.0 * M_PI * flap / 3.0;
      const Eigen::Vector3f dir(std::cos(angle), std::sin(angle), 0.f);
      const int base = static_cast<int>(v.size());
      for (int x = 1; x <= n; ++x)
        for (int z = 0; z <= n; ++z)
          v.push_back(static_cast<float>(x) * dir + Eigen::Vector3f(0.f, 0.f, z));
      auto id = [&](int x, int z) { return x == 0 ? z : base + (x - 1) * (n + 1) + z; };
      for (int x = 0; x < n; ++x)
        for (int z = 0; z < n; ++z) {
          t.emplace_back(id(x, z), id(x + 1, z), id(x + 1, z + 1));
          t.emplace_back(id(x, z), id(x + 1, z + 1), id(x, z + 1));
        }
    }
    return TriangleMesh(v, t);
  };
  const TriangleMesh fan = build(3);
  const TriangleMesh flap = build(1);
  ASSERT_EQ(fan.numNonManifoldEdges(), static_cast<std::size_t>(n));
  const auto fan_field = geodesicDistances(fan, {5});  // the middle of the shared edge
  const auto flap_field = geodesicDistances(flap, {5});
  const std::size_t per_flap = flap.numVertices() - (n + 1);
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t i = 0; i < flap.numVertices(); ++i) {
      const std::size_t j = i <= static_cast<std::size_t>(n) ? i : i + f * per_flap;
      EXPECT_NEAR(fan_field[j], flap_field[i], 1e-5f) << "flap " << f << " vertex " << i;
    }
}

TEST(GeodesicDistances, UnreachableVerticesAreInfiniteAndBadSourcesIgnored) {
  const TriangleMesh a = test::jitteredGrid(5, 5, 1.f, 0.f, 1);
  TriangleMesh two = test::concatenate(a, a, Eigen::Vector3f(100, 0, 0));
  std::vector<Eigen::Vector3f> v = two.vertices();
  v.emplace_back(-5.f, -5.f, 0.f);  // an isolated vertex
  const TriangleMesh mesh(v, two.triangles());
  const auto field = geodesicDistances(mesh, {0, -3, 1000000});
  ASSERT_EQ(field.size(), mesh.numVertices());
  for (std::size_t i = 0; i < mesh.numVertices(); ++i) {
    if (mesh.vertexComponents()[i] == mesh.vertexComponents()[0])
      EXPECT_TRUE(std::isfinite(field[i]));
    else
      EXPECT_TRUE(std::isinf(field[i]));
  }
  EXPECT_EQ(field[0], 0.f);
  EXPECT_TRUE(geodesicDistances(TriangleMesh(), {0}).empty());
  FastMarchingParams bad;
  bad.max_unfold_steps = 0;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_FALSE(why.empty());
}

TEST(GeodesicDistances, SeveralSourcesGiveTheNearestOne) {
  const TriangleMesh mesh = test::jitteredGrid(30, 30, 1.f, 0.3f, 9);
  const int s1 = 5 * 31 + 5, s2 = 25 * 31 + 20;
  const auto both = geodesicDistances(mesh, {s1, s2});
  const auto one = geodesicDistances(mesh, {s1});
  const auto two = geodesicDistances(mesh, {s2});
  // Where the two fronts meet, the joint march mixes them in one planar update, so it is only
  // close to (not exactly) the minimum of the two single-source fields: within a quarter edge.
  double worst = 0.0;
  for (std::size_t i = 0; i < both.size(); ++i)
    worst = std::max(worst, static_cast<double>(std::abs(both[i] - std::min(one[i], two[i]))));
  std::cout << "two sources vs min of single fields: worst " << worst / mesh.resolution()
            << " edge lengths\n";
  EXPECT_LT(worst, 0.25 * mesh.resolution());
  EXPECT_EQ(both[s1], 0.f);
  EXPECT_EQ(both[s2], 0.f);
}

}  // namespace
}  // namespace pcl_spinrec
