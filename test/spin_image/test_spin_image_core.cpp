// Spin image core (paper §3.1, Eq. (1)): hand-computed bilinear cases, geometric properties,
// bad input, and the grid batch against a brute-force support search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "pcl_spinrec/core/haar.h"
#include "pcl_spinrec/core/spin_image.h"
#include "surfaces.h"

namespace pcl_spinrec {
namespace {

using test::OrientedPoints;

SpinImageParams johnson(int width, float bin, float angle = 180) {
  SpinImageParams p;
  p.image_width = width;
  p.bin_size = bin;
  p.support_angle_deg = angle;
  p.min_support_points = 1;
  return p;
}

SpinImageParams pclLayout(int width, float bin, float angle = 90) {
  SpinImageParams p = johnson(width, bin, angle);
  p.layout = SpinImageLayout::kPcl;
  return p;
}

// Support within the support sphere, by brute force (the oracle for the grid).
OrientedPoints supportOf(const OrientedPoints& s, const Eigen::Vector3f& p, double radius) {
  OrientedPoints out;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if ((s.points[i] - p).squaredNorm() < static_cast<float>(radius * radius)) {
      out.points.push_back(s.points[i]);
      out.normals.push_back(s.normals[i]);
    }
  }
  return out;
}

std::vector<float> image(const OrientedPoints& s, std::size_t i, const SpinImageParams& params,
                         bool* ok = nullptr) {
  const OrientedPoints sup = supportOf(s, s.points[i], params.supportRadius());
  std::vector<float> out(params.descriptorSize(), 0.f);
  const bool done = computeSpinImage(s.points[i], s.normals[i],
                                     {sup.points.data(), sup.normals.data(), sup.points.size()},
                                     params, out.data());
  if (ok) *ok = done;
  return out;
}

TEST(SpinImageCore, JohnsonBilinearWeightsHandComputed) {
  const SpinImageParams params = johnson(4, 1.f);
  // alpha = 1.25, beta = 0.5: u = 1.25, v = 0.5 + W/2 = 2.5 -> nodes rows 2-3, cols 1-2.
  const std::vector<Eigen::Vector3f> pts = {{1.25f, 0.f, 0.5f}};
  const std::vector<Eigen::Vector3f> nrm = {{0.f, 0.f, 1.f}};
  std::vector<float> out(16, -1.f);
  ASSERT_TRUE(computeSpinImage(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(),
                               {pts.data(), nrm.data(), 1}, params, out.data()));
  std::vector<float> expected(16, 0.f);
  expected[2 * 4 + 1] = 0.75f * 0.5f;
  expected[2 * 4 + 2] = 0.25f * 0.5f;
  expected[3 * 4 + 1] = 0.75f * 0.5f;
  expected[3 * 4 + 2] = 0.25f * 0.5f;
  for (int k = 0; k < 16; ++k) EXPECT_FLOAT_EQ(out[k], expected[k]) << "bin " << k;
}

TEST(SpinImageCore, PclBilinearWeightsHandComputed) {
  const SpinImageParams params = pclLayout(2, 1.f);  // 3 x 5 lattice, beta offset +2
  // alpha = 0.5, beta = -0.25: alpha_bin 0, beta_bin floor(-0.25) + 2 = 1, a = 0.5, b = 0.75.
  const std::vector<Eigen::Vector3f> pts = {{0.f, 0.5f, -0.25f}};
  const std::vector<Eigen::Vector3f> nrm = {{0.f, 0.f, 1.f}};
  std::vector<float> out(15, -1.f);
  ASSERT_TRUE(computeSpinImage(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(),
                               {pts.data(), nrm.data(), 1}, params, out.data()));
  std::vector<float> expected(15, 0.f);
  expected[0 * 5 + 1] = 0.5f * 0.25f;
  expected[1 * 5 + 1] = 0.5f * 0.25f;
  expected[0 * 5 + 2] = 0.5f * 0.75f;
  expected[1 * 5 + 2] = 0.5f * 0.75f;
  float sum = 0;
  for (int k = 0; k < 15; ++k) {
    EXPECT_FLOAT_EQ(out[k], expected[k]) << "bin " << k;
    sum += out[k];
  }
  EXPECT_FLOAT_EQ(sum, 1.f);
}

TEST(SpinImageCore, InteriorPointWeightsSumToOne) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const SpinImageParams params = johnson(8, 0.5f);
  for (int trial = 0; trial < 100; ++trial) {
    // Keep alpha < (W-1) b = 3.5 and |beta| < (W/2 - 1) b = 1.5 so that all four nodes exist.
    const float alpha = u(rng) * 3.4f, beta = (u(rng) - 0.5f) * 2.9f;
    const std::vector<Eigen::Vector3f> pts = {{alpha, 0.f, beta}};
    const std::vector<Eigen::Vector3f> nrm = {Eigen::Vector3f::UnitZ()};
    std::vector<float> out(64);
    ASSERT_TRUE(computeSpinImage(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(),
                                 {pts.data(), nrm.data(), 1}, params, out.data()));
    float sum = 0;
    int nonzero = 0;
    for (float v : out) {
      sum += v;
      nonzero += v > 0;
    }
    EXPECT_NEAR(sum, 1.f, 1e-6f);
    EXPECT_LE(nonzero, 4);
  }
}

TEST(SpinImageCore, PlaneGivesSingleRow) {
  OrientedPoints plane = test::bumpySurface(30, 0.02f, 0.f);
  for (const SpinImageParams& params : {johnson(8, 0.02f), johnson(16, 0.01f)}) {
    bool ok = false;
    const std::vector<float> img = image(plane, 15 * 30 + 15, params, &ok);
    ASSERT_TRUE(ok);
    const int w = params.image_width;
    for (int r = 0; r < w; ++r) {
      for (int c = 0; c < w; ++c) {
        if (r == w / 2) continue;
        EXPECT_EQ(img[r * w + c], 0.f) << "row " << r << " col " << c;
      }
    }
    float row_sum = 0;
    for (int c = 0; c < w; ++c) row_sum += img[(w / 2) * w + c];
    EXPECT_GT(row_sum, 10.f);
  }
}

TEST(SpinImageCore, BetaSymmetryOnMirrorSymmetricSurface) {
  // Points and their mirror images through the plane z = 0; origin at 0 with normal +z.
  OrientedPoints half = test::bumpySurface(24, 0.02f, 0.03f);
  OrientedPoints s;
  s.points.push_back(Eigen::Vector3f::Zero());
  s.normals.push_back(Eigen::Vector3f::UnitZ());
  for (std::size_t i = 0; i < half.points.size(); ++i) {
    const Eigen::Vector3f q = half.points[i] + Eigen::Vector3f(0.001f, 0.002f, 0.04f);
    const Eigen::Vector3f n = half.normals[i];
    s.points.push_back(q);
    s.normals.push_back(n);
    s.points.push_back({q.x(), q.y(), -q.z()});
    s.normals.push_back({n.x(), n.y(), -n.z()});
  }
  {
    const SpinImageParams params = johnson(16, 0.02f);  // signed angles: test disabled
    const std::vector<float> img = image(s, 0, params);
    float max_v = *std::max_element(img.begin(), img.end());
    ASSERT_GT(max_v, 0.f);
    for (int k = 1; k < 8; ++k)
      for (int c = 0; c < 16; ++c)
        EXPECT_NEAR(img[(8 + k) * 16 + c], img[(8 - k) * 16 + c], 1e-5f * max_v);
  }
  {
    const SpinImageParams params = pclLayout(8, 0.02f, 60);  // |cos| is mirror symmetric
    const std::vector<float> img = image(s, 0, params);
    float max_v = *std::max_element(img.begin(), img.end());
    ASSERT_GT(max_v, 0.f);
    for (int r = 0; r <= 8; ++r)
      for (int k = 1; k <= 8; ++k)
        EXPECT_NEAR(img[r * 17 + 8 + k], img[r * 17 + 8 - k], 1e-5f * max_v);
  }
}

TEST(SpinImageCore, RigidMotionInvariance) {
  const OrientedPoints s = test::bumpySurface(40, 0.02f, 0.08f);
  std::mt19937 rng(42);
  // Bin sizes are chosen so that no grid point lies exactly on a lattice border: there PCL's
  // layout is discontinuous by definition (a point at alpha = W*b - eps gets full weight on the
  // outer node, one at W*b none), and float rounding of the motion decides which side it is on.
  for (const SpinImageParams& params :
       {johnson(16, 0.02f, 60), pclLayout(8, 0.0255f, 60), johnson(8, 0.03f, 180)}) {
    for (int trial = 0; trial < 4; ++trial) {
      const OrientedPoints moved = test::transformed(s, test::randomMotion(rng));
      for (std::size_t i : {std::size_t{820}, std::size_t{400}, std::size_t{1234}}) {
        bool ok_a = false, ok_b = false;
        const std::vector<float> a = image(s, i, params, &ok_a);
        const std::vector<float> b = image(moved, i, params, &ok_b);
        ASSERT_TRUE(ok_a && ok_b);
        const float max_v = *std::max_element(a.begin(), a.end());
        float max_diff = 0;
        for (std::size_t k = 0; k < a.size(); ++k)
          max_diff = std::max(max_diff, std::abs(a[k] - b[k]));
        EXPECT_LE(max_diff, 1e-4f * max_v) << "point " << i << " trial " << trial;
      }
    }
  }
}

TEST(SpinImageCore, SmallerSupportAngleNeverAddsWeight) {
  const OrientedPoints s = test::bumpySurface(40, 0.02f, 0.15f);  // strongly curved
  for (std::size_t i : {std::size_t{820}, std::size_t{300}}) {
    std::vector<float> previous;
    for (float angle : {180.f, 120.f, 90.f, 60.f, 45.f, 20.f, 5.f}) {
      const std::vector<float> img = image(s, i, johnson(16, 0.02f, angle));
      if (!previous.empty()) {
        for (std::size_t k = 0; k < img.size(); ++k) EXPECT_LE(img[k], previous[k]) << angle;
      }
      previous = img;
    }
  }
}

TEST(SpinImageCore, BadInputGivesFalse) {
  const OrientedPoints s = test::bumpySurface(10, 0.02f, 0.f);
  const SupportSet support{s.points.data(), s.normals.data(), s.points.size()};
  SpinImageParams params = johnson(8, 0.02f);
  std::vector<float> out(64);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(computeSpinImage(s.points[0], {nan, 0, 1}, support, params, out.data()));
  EXPECT_FALSE(computeSpinImage(s.points[0], Eigen::Vector3f::Zero(), support, params, out.data()));
  params.min_support_points = 101;  // 100 points given
  EXPECT_FALSE(computeSpinImage(s.points[0], s.normals[0], support, params, out.data()));
  params.min_support_points = 100;
  EXPECT_TRUE(computeSpinImage(s.points[0], s.normals[0], support, params, out.data()));
  // Every support normal opposite to n: nothing passes the support angle -> no image.
  std::vector<Eigen::Vector3f> flipped(s.normals.size(), -Eigen::Vector3f::UnitZ());
  params.min_support_points = 1;
  params.support_angle_deg = 60;
  EXPECT_FALSE(computeSpinImage(s.points[0], s.normals[0],
                                {s.points.data(), flipped.data(), s.points.size()}, params,
                                out.data()));
}

TEST(SpinImageCore, ValidateNamesTheParameter) {
  std::string why;
  SpinImageParams p = johnson(12, 0.1f);
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("power of two"), std::string::npos) << why;
  p.store_mrr = false;
  EXPECT_TRUE(p.validate(&why)) << why;  // plain Johnson images need no power of two
  p = johnson(16, 0.f);
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("bin_size"), std::string::npos) << why;
  p = pclLayout(7, 0.1f);
  EXPECT_TRUE(p.validate(&why)) << why;
  EXPECT_EQ(p.descriptorSize(), 8 * 15);
  p.support_angle_deg = 0;
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("support_angle_deg"), std::string::npos) << why;
  EXPECT_EQ(spinImageParamsForSize(153).layout, SpinImageLayout::kPcl);
  EXPECT_EQ(spinImageParamsForSize(153).image_width, 8);
  EXPECT_EQ(spinImageParamsForSize(256).image_width, 16);
  EXPECT_EQ(spinImageParamsForSize(100).image_width, 0);
}

TEST(SpinImageCore, BatchMatchesBruteForceAndIsThreadIndependent) {
  OrientedPoints s = test::bumpySurface(40, 0.02f, 0.08f);
  s.points[7] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> keys, key_normals;
  for (std::size_t i = 0; i < s.points.size(); i += 13) {
    keys.push_back(s.points[i]);
    key_normals.push_back(s.normals[i]);
  }
  keys.push_back({5.f, 5.f, 5.f});  // far away: no support
  key_normals.push_back(Eigen::Vector3f::UnitZ());
  OrientedPoints finite;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!s.points[i].allFinite()) continue;
    finite.points.push_back(s.points[i]);
    finite.normals.push_back(s.normals[i]);
  }
  for (SpinImageParams params : {johnson(16, 0.02f, 60), pclLayout(8, 0.02f, 60)}) {
    params.min_support_points = 16;
    ExecutionContext one, two;
    one.num_threads = 1;
    two.num_threads = 2;
    const SpinImageBatchResult r1 =
        computeSpinImages(s.points, s.normals, keys, key_normals, params, {}, one);
    const SpinImageBatchResult r2 =
        computeSpinImages(s.points, s.normals, keys, key_normals, params, {}, two);
    ASSERT_TRUE(r1.ok) << r1.error;
    ASSERT_TRUE(r2.ok) << r2.error;
    EXPECT_EQ(r1.valid, r2.valid);
    ASSERT_EQ(r1.descriptors.size(), r2.descriptors.size());
    EXPECT_EQ(0, std::memcmp(r1.descriptors.data(), r2.descriptors.data(),
                             r1.descriptors.size() * sizeof(float)));
    EXPECT_EQ(r1.num_invalid, 1u);
    EXPECT_FALSE(r1.valid.back());
    EXPECT_TRUE(std::isnan(r1.descriptors.back()));
    const int size = params.descriptorSize();
    for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
      const OrientedPoints sup = supportOf(finite, keys[k], params.supportRadius());
      std::vector<float> expected(size);
      const bool ok = computeSpinImage(keys[k], key_normals[k],
                                       {sup.points.data(), sup.normals.data(), sup.points.size()},
                                       params, expected.data());
      ASSERT_EQ(ok, r1.valid[k] == 1) << "keypoint " << k;
      if (!ok) continue;
      if (params.layout == SpinImageLayout::kJohnson) haarForward2D(expected.data(), 16);
      const float max_v = *std::max_element(expected.begin(), expected.end());
      for (int b = 0; b < size; ++b)
        EXPECT_NEAR(r1.descriptors[k * size + b], expected[b], 1e-6f * max_v) << k << "," << b;
    }
    // Streamed in blocks of 5: the same descriptors and validity, handed over in order, and
    // nothing stored in the result.
    SpinImageBatchOptions streamed;
    streamed.block_size = 5;
    std::vector<float> joined;
    std::vector<std::uint8_t> joined_valid;
    std::size_t next = 0;
    streamed.on_block = [&](std::size_t first, std::size_t count, const float* d,
                            const std::uint8_t* v) {
      EXPECT_EQ(first, next);
      EXPECT_LE(count, 5u);
      next = first + count;
      joined.insert(joined.end(), d, d + count * size);
      joined_valid.insert(joined_valid.end(), v, v + count);
      return true;
    };
    const SpinImageBatchResult rs =
        computeSpinImages(s.points, s.normals, keys, key_normals, params, streamed, two);
    ASSERT_TRUE(rs.ok) << rs.error;
    EXPECT_TRUE(rs.descriptors.empty());
    EXPECT_EQ(rs.num_invalid, r1.num_invalid);
    EXPECT_EQ(next, keys.size());
    EXPECT_EQ(joined_valid, r1.valid);
    ASSERT_EQ(joined.size(), r1.descriptors.size());
    EXPECT_EQ(0, std::memcmp(joined.data(), r1.descriptors.data(), joined.size() * sizeof(float)));
    // A consumer that stops the batch gets a result that says so.
    int calls = 0;
    streamed.on_block = [&](std::size_t, std::size_t, const float*, const std::uint8_t*) {
      return ++calls < 2;
    };
    const SpinImageBatchResult stopped =
        computeSpinImages(s.points, s.normals, keys, key_normals, params, streamed, two);
    EXPECT_FALSE(stopped.ok);
    EXPECT_EQ(stopped.error, "stopped by on_block");
    EXPECT_EQ(calls, 2);
  }
}

// The flat pre-test: on a plane with a bumpy strip, the keypoints far from the strip have flat
// images and are skipped before their image is built; every other keypoint's image is the same
// as without the pre-test, and no image that is not flat is lost.
TEST(SpinImageCore, FlatPreTestSkipsOnlyFlatSupports) {
  OrientedPoints s;
  const int n = 80;
  const float h = 0.01f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float x = (i - n / 2) * h, y = (j - n / 2) * h;
      const bool bumpy = x > 0.1f;
      const float a = 0.04f;
      s.points.emplace_back(x, y, bumpy ? a * std::sin(20 * x) * std::cos(15 * y) : 0.f);
      const float fx = bumpy ? 20 * a * std::cos(20 * x) * std::cos(15 * y) : 0.f;
      const float fy = bumpy ? -15 * a * std::sin(20 * x) * std::sin(15 * y) : 0.f;
      s.normals.push_back(Eigen::Vector3f(-fx, -fy, 1).normalized());
    }
  std::vector<Eigen::Vector3f> keys, key_normals;
  for (std::size_t i = 0; i < s.points.size(); i += 7) {
    keys.push_back(s.points[i]);
    key_normals.push_back(s.normals[i]);
  }
  SpinImageParams params = johnson(16, 0.01f, 100);
  params.store_mrr = false;
  const float fraction = 0.95f;
  SpinImageBatchOptions plain, skipping;
  skipping.skip_flat_fraction = fraction;
  const SpinImageBatchResult all =
      computeSpinImages(s.points, s.normals, keys, key_normals, params, plain);
  const SpinImageBatchResult kept =
      computeSpinImages(s.points, s.normals, keys, key_normals, params, skipping);
  ASSERT_TRUE(all.ok) << all.error;
  ASSERT_TRUE(kept.ok) << kept.error;
  const int size = params.descriptorSize();
  int skipped = 0, flat_kept = 0, shaped = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const float* image = all.descriptors.data() + k * size;
    if (!all.valid[k]) {
      EXPECT_FALSE(kept.valid[k]) << k;
      continue;
    }
    double total = 0, flat = 0;
    for (int b = 0; b < size; ++b) {
      total += image[b];
      if (b / 16 >= 7 && b / 16 <= 9) flat += image[b];
    }
    const bool is_flat = flat > fraction * total;
    if (!kept.valid[k]) {
      EXPECT_TRUE(is_flat) << "keypoint " << k << " skipped with flat fraction " << flat / total;
      ++skipped;
      continue;
    }
    (is_flat ? flat_kept : shaped) += 1;
    EXPECT_EQ(0, std::memcmp(image, kept.descriptors.data() + k * size, size * sizeof(float))) << k;
  }
  EXPECT_GT(skipped, 200);
  EXPECT_GT(shaped, 100);
  EXPECT_EQ(kept.num_invalid, all.num_invalid + static_cast<std::size_t>(skipped));
  (void)flat_kept;  // flat within the margin: computed, left to the caller's test
  SpinImageBatchOptions bad;
  bad.skip_flat_fraction = 0.f;
  const SpinImageBatchResult refused =
      computeSpinImages(s.points, s.normals, keys, key_normals, params, bad);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("skip_flat_fraction"), std::string::npos);
}

TEST(SpinImageCore, BatchFindsEverySupportPointInVolumesAndWalls) {
  // The grid's ball query on a volumetric cloud plus a tall vertical wall (many cells per grid
  // column), against the brute-force support: same images, same support counts.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  OrientedPoints s;
  for (int i = 0; i < 3000; ++i) {
    s.points.emplace_back(u(rng), u(rng), u(rng));
    s.normals.push_back(Eigen::Vector3f(u(rng), u(rng), 1.f).normalized());
  }
  for (int i = 0; i < 3000; ++i) {
    s.points.emplace_back(0.31f, u(rng), 5.f * u(rng));  // wall 3 units tall
    s.normals.push_back(Eigen::Vector3f::UnitX());
  }
  std::vector<Eigen::Vector3f> keys, key_normals;
  for (std::size_t i = 0; i < s.points.size(); i += 61) {
    keys.push_back(s.points[i]);
    key_normals.push_back(s.normals[i]);
  }
  for (SpinImageParams params : {johnson(8, 0.02f, 180), pclLayout(8, 0.015f, 90)}) {
    params.min_support_points = 100;  // the wall alone has fewer: the count matters
    const SpinImageBatchResult r =
        computeSpinImages(s.points, s.normals, keys, key_normals, params);
    ASSERT_TRUE(r.ok) << r.error;
    const int size = params.descriptorSize();
    std::size_t valid = 0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const OrientedPoints sup = supportOf(s, keys[k], params.supportRadius());
      std::vector<float> expected(size);
      const bool ok = computeSpinImage(keys[k], key_normals[k],
                                       {sup.points.data(), sup.normals.data(), sup.points.size()},
                                       params, expected.data());
      ASSERT_EQ(ok, r.valid[k] == 1) << "keypoint " << k << ", support " << sup.points.size();
      if (!ok) continue;
      ++valid;
      if (params.layout == SpinImageLayout::kJohnson) haarForward2D(expected.data(), 8);
      const float max_v = *std::max_element(expected.begin(), expected.end());
      for (int b = 0; b < size; ++b)
        ASSERT_NEAR(r.descriptors[k * size + b], expected[b], 1e-5f * max_v) << k << "," << b;
    }
    EXPECT_GT(valid, keys.size() / 4);  // the test is not vacuous
    EXPECT_LT(valid, keys.size());      // and the count threshold bites
  }
}

TEST(SpinImageCore, BatchRejectsARadiusTooSmallForTheLattice) {
  const OrientedPoints s = test::bumpySurface(10, 0.02f, 0.f);
  const SpinImageParams params = johnson(16, 0.02f);
  SpinImageBatchOptions options;
  options.search_radius = 0.5 * params.supportRadius();
  const SpinImageBatchResult r =
      computeSpinImages(s.points, s.normals, s.points, s.normals, params, options);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("search_radius"), std::string::npos) << r.error;
  SpinImageParams bad = params;
  bad.bin_size = -1;
  EXPECT_FALSE(computeSpinImages(s.points, s.normals, s.points, s.normals, bad).ok);
}

TEST(SpinImageCore, SamplingIntervalOfAGrid) {
  const OrientedPoints s = test::bumpySurface(50, 0.01f, 0.f);
  EXPECT_NEAR(estimateSamplingInterval(s.points), 0.01, 1e-6);
  EXPECT_EQ(estimateSamplingInterval({}), 0.0);
}

// Fuzz regression (test/fuzz/regressions/fuzz_spin_image/): points whose only distinct
// neighbour is far away made the expanding-ring search walk O(maxRing^3) empty cells (here
// 1700 cells along x: ~10^9 lookups per sample, hours; without the fix this test hits the
// ctest timeout). The search now tests every point once the ring lookups outnumber them; the
// answer is the same exact nearest distinct neighbour.
TEST(SpinImageCore, SamplingIntervalOfCoincidentPointsAndAFarOneIsFast) {
  std::vector<Eigen::Vector3f> points(5000, Eigen::Vector3f::Zero());
  points.back() = Eigen::Vector3f(1.f, 0.f, 0.f);
  // Every sample but the far point has its nearest distinct neighbour at distance 1.
  EXPECT_DOUBLE_EQ(estimateSamplingInterval(points), 1.0);
}

}  // namespace
}  // namespace pcl_spinrec
