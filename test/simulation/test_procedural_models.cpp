// Procedural models: closed, outward-oriented, at the paper's Table 1 sizes.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_spinrec/simulation/mesh_builder.h"
#include "pcl_spinrec/simulation/procedural_models.h"
#include "sim_test_helpers.h"

namespace pcl_spinrec {
namespace {

Eigen::Vector3f extent(const TriangleMesh& m) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& v : m.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return hi - lo;
}

// Every component closed, edge-manifold, and of positive volume (outward normals).
void expectClosedOutward(const TriangleMesh& m) {
  ASSERT_GT(m.numTriangles(), 0u);
  EXPECT_EQ(m.numBoundaryEdges(), 0u);
  EXPECT_EQ(m.numNonManifoldEdges(), 0u);
  for (int c = 0; c < m.numComponents(); ++c)
    EXPECT_TRUE(m.isComponentClosed(c)) << "component " << c;
  TriangleMesh copy = m;
  EXPECT_EQ(copy.orientOutward(), 0u) << "some component is inside-out";
  EXPECT_GT(test::signedVolume(m), 0.0);
}

TEST(ProceduralModels, EveryNamedModelIsClosedAndOutward) {
  for (const auto& name : proceduralModelNames()) {
    SCOPED_TRACE(name);
    ProceduralModelArgs args;
    if (name == "box" || name == "room") args.size = {2.f, 1.5f, 1.f};
    TriangleMesh m;
    ASSERT_TRUE(makeProceduralModel(name, args, m));
    expectClosedOutward(m);
  }
}

TEST(ProceduralModels, CartonHasPaperSizeAndIsNotAPlainBox) {
  const TriangleMesh m = makeCarton();
  EXPECT_TRUE(extent(m).isApprox(Eigen::Vector3f(0.5f, 0.15f, 0.13f), 1e-4f))
      << extent(m).transpose();
  EXPECT_EQ(m.numComponents(), 1);
  // Not a plain box: the 4 mm bevels (4 triangles of 4 x 4 mm / 2) and the two V seams (6 mm wide,
  // 2 mm deep) cut the 150 x 130 mm cross-section; the prism volume follows exactly.
  const double section = 0.15 * 0.13 - 4 * 0.5 * 0.004 * 0.004 - 2 * 0.5 * 0.006 * 0.002;
  EXPECT_NEAR(test::signedVolume(m), 0.5 * section, 1e-4 * 0.5 * section);
  bool seam = false;  // a vertex at the bottom of the top seam, 2 mm below the top face
  for (const auto& v : m.vertices())
    seam = seam || (std::abs(v.z() - 0.128f) < 1e-5f && std::abs(v.y()) < 1e-5f);
  EXPECT_TRUE(seam);
  // Table 1: 4.7k vertices; within a factor of two.
  EXPECT_GT(m.numVertices(), 2350u);
  EXPECT_LT(m.numVertices(), 9400u);
}

TEST(ProceduralModels, JigPlateHasTwoThroughHoles) {
  const TriangleMesh m = makeJig();
  EXPECT_TRUE(extent(m).isApprox(Eigen::Vector3f(0.12f, 0.04f, 0.024f), 1e-4f))
      << extent(m).transpose();
  // Component 0 is the plate: Euler characteristic V - E + F = 2 - 2g with genus 2.
  std::size_t v = 0, f = 0;
  for (std::size_t k = 0; k < m.numVertices(); ++k) v += m.vertexComponents()[k] == 0;
  for (std::size_t k = 0; k < m.numTriangles(); ++k) f += m.triangleComponents()[k] == 0;
  const long chi = static_cast<long>(v) - static_cast<long>(3 * f / 2) + static_cast<long>(f);
  EXPECT_EQ(chi, -2);
  EXPECT_EQ(m.numComponents(), 5);   // plate, two steps, two bosses
  EXPECT_GT(m.numVertices(), 750u);  // Table 1: 1.5k
  EXPECT_LT(m.numVertices(), 3000u);
}

TEST(ProceduralModels, ForceFeedbackDeviceIsAboutTwoHundredMillimetres) {
  const TriangleMesh m = makeForceFeedbackDevice();
  const Eigen::Vector3f e = extent(m);
  EXPECT_NEAR(e.x(), 0.2f, 0.04f);
  EXPECT_NEAR(e.y(), 0.18f, 0.02f);
  EXPECT_NEAR(e.z(), 0.17f, 0.03f);
  EXPECT_EQ(m.numComponents(), 5);    // base, turret, two links, stylus
  EXPECT_GT(m.numVertices(), 2050u);  // Table 1: 4.1k
  EXPECT_LT(m.numVertices(), 8200u);
}

TEST(MeshBuilder, StarPolygonRejectsNonStarShapedInput) {
  // An L whose kernel (the points that see the whole polygon) is the square [0, 1]^2.
  const std::vector<Eigen::Vector2f> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_TRUE(starPolygonMesh(l, {1.8f, 0.3f}, 0.25f).triangles.empty());  // cannot see (0, 2)
  const PlanarMesh ok = starPolygonMesh(l, {0.5f, 0.5f}, 0.25f);
  ASSERT_FALSE(ok.triangles.empty());
  double area = 0.0;
  for (const auto& t : ok.triangles) {
    const Eigen::Vector3f a = ok.vertices[t[0]], b = ok.vertices[t[1]], c = ok.vertices[t[2]];
    area += 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
  }
  EXPECT_NEAR(area, 3.0, 1e-5);
}

TEST(MeshBuilder, WeldedCellsExtrudeToOneClosedSolid) {
  PlanarMesh p = rectangleWithHoleMesh({0, 0}, {1, 1}, 0.3f, 0.1f);
  weldInto(p, rectangleMesh({1, 0}, {2, 1}, 0.1f));
  const TriangleMesh m = extrudePlanarMesh(p, 0.f, 0.5f, 0.1f);
  expectClosedOutward(m);
  EXPECT_EQ(m.numComponents(), 1);
  const double expected = (2.0 - 3.14159265 * 0.09) * 0.5;
  EXPECT_NEAR(test::signedVolume(m), expected, 0.01 * expected);  // polygonal hole: ~0.3% off
}

}  // namespace
}  // namespace pcl_spinrec
