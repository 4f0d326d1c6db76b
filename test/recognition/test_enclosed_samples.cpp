// Model samples inside another part of a multi-part model (removeEnclosedSamples, issue 6).
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/simulation/mesh_builder.h"

namespace pcl_spinrec {
namespace {

constexpr float kD = 0.002f;  // sampling interval

TriangleMesh movedBy(const TriangleMesh& part, float x, float y, float z) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topRightCorner<3, 1>() = Eigen::Vector3f(x, y, z);
  return transformedMesh(part, T);
}

SurfaceSamples samplesOf(TriangleMesh mesh) {
  mesh.computeVertexNormals();
  mesh.orientOutward();
  std::string why;
  SurfaceSamples s = sampleMesh(mesh, kD, 0, 1, &why);
  EXPECT_GT(s.size(), 100u) << why;
  return s;
}

bool inBox(const Eigen::Vector3f& p, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
           float margin) {
  return (p.array() > lo.array() + margin).all() && (p.array() < hi.array() - margin).all();
}

TEST(EnclosedSamples, OnePartKeepsEverySample) {
  const TriangleMesh box = makeBox({0.1f, 0.1f, 0.02f}, 0.005f);
  SurfaceSamples s = samplesOf(box);
  const std::size_t before = s.size();
  EXPECT_EQ(removeEnclosedSamples(box, s, kD), 0u);
  EXPECT_EQ(s.size(), before);
}

// A plate 100 x 100 x 20 mm, a 40 mm block standing on it and a 10 mm pin through it: the
// block's bottom, the plate's top under the block, the pin inside the plate and the plate's
// faces across the pin are inside another part; everything else is outside.
TEST(EnclosedSamples, AssemblyLosesExactlyItsInnerFaces) {
  TriangleMesh assembly = concatenateMeshes(
      {makeBox({0.1f, 0.1f, 0.02f}, 0.005f),                                  // z 0 .. 0.02
       movedBy(makeBox({0.04f, 0.04f, 0.02f}, 0.005f), 0.02f, 0.f, 0.02f),    // z 0.02 .. 0.04
       movedBy(makeCylinder(0.005f, 0.04f, 0.002f), -0.025f, 0.f, -0.01f)});  // z -0.01 .. 0.03
  ASSERT_EQ(assembly.numComponents(), 3);
  SurfaceSamples s = samplesOf(assembly);
  const SurfaceSamples all = s;
  const std::size_t removed = removeEnclosedSamples(assembly, s, kD);
  ASSERT_EQ(s.size() + removed, all.size());

  const Eigen::Vector3f plate_lo(-0.05f, -0.05f, 0.f), plate_hi(0.05f, 0.05f, 0.02f);
  const Eigen::Vector3f block_lo(0.f, -0.02f, 0.02f), block_hi(0.04f, 0.02f, 0.04f);
  auto inPin = [](const Eigen::Vector3f& p, float margin) {
    return std::hypot(p.x() + 0.025f, p.y()) < 0.005f - margin && p.z() > -0.01f + margin &&
           p.z() < 0.03f - margin;
  };
  // Hidden: on the block/plate contact, or inside the plate (pin shank), or inside the pin.
  auto hidden = [&](const Eigen::Vector3f& p) {
    const bool contact = std::abs(p.z() - 0.02f) < 1e-4f && p.x() > kD && p.x() < 0.04f - kD &&
                         std::abs(p.y()) < 0.02f - kD;
    const bool shank = inBox(p, plate_lo, plate_hi, 0.5f * kD) &&
                       std::abs(std::hypot(p.x() + 0.025f, p.y()) - 0.005f) < 1e-4f;
    return contact || shank || inPin(p, 0.5f * kD) ||
           (inBox(p, {-0.031f, -0.006f, -1e-4f}, {-0.019f, 0.006f, 0.0201f}, 0.f) &&
            inPin(p + Eigen::Vector3f(0.f, 0.f, p.z() < 0.01f ? 1e-3f : -1e-3f), 0.5f * kD));
  };
  // Clearly outside: at least a d from every other part's surface.
  auto outer = [&](const Eigen::Vector3f& p) {
    const float pin_r = std::hypot(p.x() + 0.025f, p.y());
    const bool near_pin = pin_r < 0.005f + kD && p.z() > -0.01f - kD && p.z() < 0.03f + kD;
    const bool near_block = inBox(p, block_lo, block_hi, -kD);
    const bool inside_plate = inBox(p, plate_lo, plate_hi, 0.5f * kD);
    return !near_pin && !near_block && !inside_plate;
  };
  std::size_t expected_hidden = 0, outer_samples = 0;
  for (const auto& p : all.points) {
    expected_hidden += hidden(p);
    outer_samples += outer(p);
  }
  std::size_t kept_hidden = 0, kept_outer = 0;
  for (const auto& p : s.points) {
    kept_hidden += hidden(p);
    kept_outer += outer(p);
  }
  std::printf(
      "  %zu samples, %zu removed; hidden by geometry %zu (kept %zu), outer %zu (kept %zu)\n",
      all.size(), removed, expected_hidden, kept_hidden, outer_samples, kept_outer);
  EXPECT_GT(expected_hidden, 500u);
  EXPECT_EQ(kept_hidden, 0u);
  EXPECT_EQ(kept_outer, outer_samples);
}

// Two blocks side by side, touching along one face: the touching faces go, the flush tops stay.
TEST(EnclosedSamples, FlushNeighboursKeepTheirSharedTopPlane) {
  TriangleMesh pair =
      concatenateMeshes({movedBy(makeBox({0.04f, 0.04f, 0.02f}, 0.005f), -0.02f, 0.f, 0.f),
                         movedBy(makeBox({0.04f, 0.04f, 0.02f}, 0.005f), 0.02f, 0.f, 0.f)});
  SurfaceSamples s = samplesOf(pair);
  std::size_t tops = 0, contact = 0;
  for (const auto& p : s.points) {
    // (the seam x = 0 itself, where both tops end, is on both parts' boundary)
    tops += std::abs(p.z() - 0.02f) < 1e-4f && std::abs(p.x()) > 0.25f * kD;
    contact +=
        std::abs(p.x()) < 1e-4f && p.z() > kD && p.z() < 0.02f - kD && std::abs(p.y()) < 0.02f - kD;
  }
  ASSERT_GT(contact, 50u);
  EXPECT_GT(removeEnclosedSamples(pair, s, kD), contact - 1);
  std::size_t tops_after = 0, contact_after = 0;
  for (const auto& p : s.points) {
    tops_after += std::abs(p.z() - 0.02f) < 1e-4f && std::abs(p.x()) > 0.25f * kD;
    contact_after +=
        std::abs(p.x()) < 1e-4f && p.z() > kD && p.z() < 0.02f - kD && std::abs(p.y()) < 0.02f - kD;
  }
  EXPECT_EQ(tops_after, tops);
  EXPECT_EQ(contact_after, 0u);
}

}  // namespace
}  // namespace pcl_spinrec
