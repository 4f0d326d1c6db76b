#pragma once
// Random stand-ins for spin images, for the comparison's tests.

#include <random>

#include "pcl_spinrec/core/similarity.h"

namespace pcl_spinrec::test {

/// Sparse non-negative images, like spin images: about `fill` of the bins have data.
inline ImageMatrix randomImages(int rows, int bins, float fill, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  ImageMatrix m(rows, bins);
  for (int i = 0; i < rows; ++i)
    for (int k = 0; k < bins; ++k) m(i, k) = u(rng) < fill ? 0.1f + 5.f * u(rng) : 0.f;
  return m;
}

/// 2x2 block sums of width x width images: a stand-in for the level-1 Haar approximation.
inline ImageMatrix blockSums(const ImageMatrix& images, int width) {
  const int w2 = width / 2;
  ImageMatrix out = ImageMatrix::Zero(images.rows(), w2 * w2);
  for (int i = 0; i < images.rows(); ++i)
    for (int r = 0; r < width; ++r)
      for (int c = 0; c < width; ++c) out(i, (r / 2) * w2 + c / 2) += images(i, r * width + c);
  return out;
}

}  // namespace pcl_spinrec::test
