// findModelSymmetries() / symmetricPoseError(): symmetry-aware pose errors (issue 6 tests).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/simulation/procedural_models.h"

namespace pcl_spinrec {
namespace {

TEST(ModelSymmetries, TheCartonHasFourTheJigOne) {
  const TriangleMesh carton = makeCarton(0.01f), jig = makeJig(0.003f);
  const float cs = boundingExtent(carton.vertices()).norm() / 150.f;
  const float js = boundingExtent(jig.vertices()).norm() / 150.f;
  // A 500 x 150 x 130 mm box with symmetric V seams: the three half turns about its axes.
  EXPECT_EQ(findModelSymmetries(carton, cs, cs).size(), 4u);
  // The jig's upper step is off-centre: no turn maps it onto itself.
  EXPECT_EQ(findModelSymmetries(jig, js, js).size(), 1u);
}

TEST(ModelSymmetries, PoseErrorIsTheSmallestOverTheSymmetries) {
  const TriangleMesh carton = makeCarton(0.01f);
  const float cs = boundingExtent(carton.vertices()).norm() / 150.f;
  const Poses sym = findModelSymmetries(carton, cs, cs);
  ASSERT_EQ(sym.size(), 4u);
  Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
  truth.topLeftCorner<3, 3>() =
      Eigen::AngleAxisf(0.4f, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  truth.topRightCorner<3, 1>() = Eigen::Vector3f(1.f, 2.f, 0.f);
  double r = 0.0, t = 0.0;
  // The truth turned by a symmetry is no error...
  symmetricPoseError(truth * sym[2], truth, sym, &r, &t);
  EXPECT_LT(r, 0.05);  // acos near 1 in float: round-off of about 0.01 degrees
  EXPECT_LT(t, 1e-5);
  // ...without the symmetries it is a half turn.
  symmetricPoseError(truth * sym[2], truth, {}, &r, &t);
  EXPECT_NEAR(r, 180.0, 1e-2);
  // A pose off by 5 degrees about x stays 5 degrees off.
  Eigen::Matrix4f off = truth;
  off.topLeftCorner<3, 3>() *=
      Eigen::AngleAxisf(0.0872665f, Eigen::Vector3f::UnitX()).toRotationMatrix();
  symmetricPoseError(off, truth, sym, &r, &t);
  EXPECT_NEAR(r, 5.0, 1e-2);
}

}  // namespace
}  // namespace pcl_spinrec
