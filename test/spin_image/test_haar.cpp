// Haar MRR (paper §4.4): orthonormality, ordering of the flat MRR, level reconstruction and
// level correlation, against direct computations on the images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pcl_spinrec/core/haar.h"

namespace pcl_spinrec {
namespace {

std::vector<float> randomImage(int width, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> image(static_cast<std::size_t>(width) * width);
  for (float& v : image) v = u(rng) < 0.3f ? 0.f : u(rng);  // sparse, like spin images
  return image;
}

// Block sums over 2^level x 2^level blocks: the reference for LL_level.
std::vector<double> blockSums(const std::vector<float>& image, int width, int level) {
  const int side = width >> level;
  const int block = 1 << level;
  std::vector<double> sums(static_cast<std::size_t>(side) * side, 0.0);
  for (int r = 0; r < width; ++r)
    for (int c = 0; c < width; ++c) sums[(r / block) * side + c / block] += image[r * width + c];
  return sums;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa += a[i];
    sb += b[i];
    sab += a[i] * b[i];
    saa += a[i] * a[i];
    sbb += b[i] * b[i];
  }
  return (n * sab - sa * sb) / std::sqrt((n * saa - sa * sa) * (n * sbb - sb * sb));
}

TEST(Haar, HandComputedTwoByTwo) {
  std::vector<float> image = {1, 2, 3, 4};
  ASSERT_TRUE(haarForward2D(image.data(), 2));
  EXPECT_FLOAT_EQ(image[0], 5.f);   // LL = (1+2+3+4)/2
  EXPECT_FLOAT_EQ(image[1], -1.f);  // HL = (1-2+3-4)/2
  EXPECT_FLOAT_EQ(image[2], -2.f);  // LH = (1+2-3-4)/2
  EXPECT_FLOAT_EQ(image[3], 0.f);   // HH = (1-2-3+4)/2
}

TEST(Haar, RejectsWidthsThatAreNotPowersOfTwo) {
  std::vector<float> image(36, 1.f);
  EXPECT_FALSE(haarForward2D(image.data(), 6));
  EXPECT_FALSE(haarInverse2D(image.data(), 6));
  EXPECT_EQ(image[0], 1.f);
  EXPECT_FALSE(reconstructLevel(image.data(), 8, 4, image.data()));  // level > log2(8)
  EXPECT_FALSE(isPowerOfTwo(0));
  EXPECT_TRUE(isPowerOfTwo(1));
  EXPECT_EQ(haarLevels(16), 4);
  EXPECT_EQ(mrrPrefixSize(16, 2), 16);
}

TEST(Haar, RoundTripAndParseval) {
  std::mt19937 rng(7);
  for (int width : {1, 2, 4, 8, 16, 32}) {
    for (int trial = 0; trial < 5; ++trial) {
      const std::vector<float> image = randomImage(width, rng);
      std::vector<float> mrr = image;
      ASSERT_TRUE(haarForward2D(mrr.data(), width));
      double e_image = 0, e_mrr = 0, max_abs = 0;
      for (std::size_t i = 0; i < image.size(); ++i) {
        e_image += double(image[i]) * image[i];
        e_mrr += double(mrr[i]) * mrr[i];
        max_abs = std::max(max_abs, double(std::abs(image[i])));
      }
      EXPECT_NEAR(e_mrr, e_image, 1e-6 * e_image) << "width " << width;
      std::vector<float> back = mrr;
      ASSERT_TRUE(haarInverse2D(back.data(), width));
      for (std::size_t i = 0; i < image.size(); ++i)
        EXPECT_NEAR(back[i], image[i], 1e-6 * std::max(max_abs, 1.0)) << "width " << width;
    }
  }
}

TEST(Haar, PrefixIsTheLevelApproximation) {
  std::mt19937 rng(11);
  const int width = 16;
  const std::vector<float> image = randomImage(width, rng);
  std::vector<float> mrr = image;
  ASSERT_TRUE(haarForward2D(mrr.data(), width));
  double total = 0;
  for (float v : image) total += v;
  EXPECT_NEAR(mrr[0], total / width, 1e-5);  // LL_J = sum / 2^J
  for (int level = 0; level <= haarLevels(width); ++level) {
    const std::vector<double> sums = blockSums(image, width, level);
    std::vector<float> ll(sums.size()), mean(sums.size());
    ASSERT_TRUE(reconstructApproximation(mrr.data(), width, level, ll.data()));
    ASSERT_TRUE(reconstructLevel(mrr.data(), width, level, mean.data()));
    const double scale = 1.0 / (1 << level);  // orthonormal scale of LL_L
    for (std::size_t k = 0; k < sums.size(); ++k) {
      EXPECT_NEAR(ll[k], sums[k] * scale, 1e-5) << "level " << level;
      EXPECT_NEAR(mean[k], sums[k] * scale * scale, 1e-6) << "level " << level;
    }
    // The prefix alone determines LL_L: changing any later coefficient leaves it unchanged.
    std::vector<float> altered = mrr;
    for (std::size_t k = mrrPrefixSize(width, level); k < altered.size(); ++k) altered[k] += 3.f;
    std::vector<float> ll_altered(sums.size());
    ASSERT_TRUE(reconstructApproximation(altered.data(), width, level, ll_altered.data()));
    EXPECT_EQ(ll_altered, ll);
  }
}

TEST(Haar, PrefixDotProductsAndLevelCorrelation) {
  std::mt19937 rng(3);
  const int width = 16;
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<float> a = randomImage(width, rng);
    const std::vector<float> b = randomImage(width, rng);
    std::vector<float> ma = a, mb = b;
    ASSERT_TRUE(haarForward2D(ma.data(), width));
    ASSERT_TRUE(haarForward2D(mb.data(), width));
    for (int level = 0; level < haarLevels(width); ++level) {
      const std::vector<double> sa = blockSums(a, width, level);
      const std::vector<double> sb = blockSums(b, width, level);
      const double scale = 1.0 / (1 << level);
      double dot_images = 0, dot_prefix = 0;
      for (std::size_t k = 0; k < sa.size(); ++k) dot_images += sa[k] * sb[k] * scale * scale;
      for (int k = 0; k < mrrPrefixSize(width, level); ++k) dot_prefix += double(ma[k]) * mb[k];
      EXPECT_NEAR(dot_prefix, dot_images, 1e-4 * std::abs(dot_images)) << "level " << level;
      // Pearson R of the block-averaged images, from the prefixes only.
      const double r = levelCorrelation(ma.data(), mb.data(), width, level);
      EXPECT_NEAR(r, pearson(sa, sb), 1e-5) << "level " << level;
    }
    EXPECT_NEAR(levelCorrelation(ma.data(), ma.data(), width, 0), 1.0, 1e-9);
  }
}

TEST(Haar, ConstantImageHasZeroCorrelation) {
  std::vector<float> flat(64, 2.f), other(64, 0.f);
  other[5] = 1.f;
  ASSERT_TRUE(haarForward2D(flat.data(), 8));
  ASSERT_TRUE(haarForward2D(other.data(), 8));
  EXPECT_EQ(levelCorrelation(flat.data(), other.data(), 8, 0), 0.0);
}

}  // namespace
}  // namespace pcl_spinrec
