#include "pcl_spinrec/core/haar.h"

#include <cmath>
#include <vector>

namespace pcl_spinrec {

bool isPowerOfTwo(int width) { return width >= 1 && (width & (width - 1)) == 0; }

int haarLevels(int width) {
  int levels = 0;
  while ((1 << levels) < width) ++levels;
  return levels;
}

int mrrPrefixSize(int width, int level) {
  const int side = width >> level;
  return side * side;
}

namespace {

// One analysis step (§4.4): the side x side image `in` (row-major) becomes LL (written row-major
// to `ll`, (side/2)^2 values) and the HL, LH, HH bands written consecutively to `details`.
void analyse(const float* in, int side, float* ll, float* details) {
  const int half = side / 2;
  const int band = half * half;
  for (int r = 0; r < half; ++r) {
    for (int c = 0; c < half; ++c) {
      const float a = in[(2 * r) * side + 2 * c];
      const float b = in[(2 * r) * side + 2 * c + 1];
      const float cc = in[(2 * r + 1) * side + 2 * c];
      const float d = in[(2 * r + 1) * side + 2 * c + 1];
      const int k = r * half + c;
      ll[k] = 0.5f * (a + b + cc + d);
      details[k] = 0.5f * (a - b + cc - d);
      details[band + k] = 0.5f * (a + b - cc - d);
      details[2 * band + k] = 0.5f * (a - b - cc + d);
    }
  }
}

// Inverse of analyse(): LL of side/2 plus the three bands -> the side x side image `out`.
void synthesise(const float* ll, const float* details, int side, float* out) {
  const int half = side / 2;
  const int band = half * half;
  for (int r = 0; r < half; ++r) {
    for (int c = 0; c < half; ++c) {
      const int k = r * half + c;
      const float s = ll[k];
      const float hl = details[k];
      const float lh = details[band + k];
      const float hh = details[2 * band + k];
      out[(2 * r) * side + 2 * c] = 0.5f * (s + hl + lh + hh);
      out[(2 * r) * side + 2 * c + 1] = 0.5f * (s - hl + lh - hh);
      out[(2 * r + 1) * side + 2 * c] = 0.5f * (s + hl - lh - hh);
      out[(2 * r + 1) * side + 2 * c + 1] = 0.5f * (s - hl - lh + hh);
    }
  }
}

// Inverts the prefix of `mrr` describing LL_level into `out` ((width>>level)^2 values).
void invertPrefix(const float* mrr, int width, int level, float* out) {
  const int target = width >> level;
  std::vector<float> current(1, mrr[0]);
  std::vector<float> next;
  // Level j bands start at offset (W >> j)^2 and are 3 (W >> j)^2 long (see the header).
  for (int side = 2; side <= target; side *= 2) {
    const int half = side / 2;
    next.resize(static_cast<std::size_t>(side) * side);
    synthesise(current.data(), mrr + half * half, side, next.data());
    current.swap(next);
  }
  for (std::size_t i = 0; i < current.size(); ++i) out[i] = current[i];
}

}  // namespace

bool haarForward2D(float* image, int width) {
  if (!isPowerOfTwo(width)) return false;
  const int n = width * width;
  std::vector<float> work(image, image + n);
  std::vector<float> ll(static_cast<std::size_t>(n) / 4 + 1);
  // Coarsest-last: the level-j bands of side s = W >> j go to offset s^2 of the flat MRR, so the
  // finest bands (j = 1) fill the tail and each coarser step writes in front of them.
  for (int side = width; side >= 2; side /= 2) {
    const int half = side / 2;
    analyse(work.data(), side, ll.data(), image + half * half);
    work.assign(ll.begin(), ll.begin() + half * half);
  }
  image[0] = work[0];
  return true;
}

bool haarInverse2D(float* mrr, int width) {
  if (!isPowerOfTwo(width)) return false;
  std::vector<float> image(static_cast<std::size_t>(width) * width);
  invertPrefix(mrr, width, 0, image.data());
  for (std::size_t i = 0; i < image.size(); ++i) mrr[i] = image[i];
  return true;
}

bool reconstructApproximation(const float* mrr, int width, int level, float* out) {
  if (!isPowerOfTwo(width) || level < 0 || level > haarLevels(width)) return false;
  invertPrefix(mrr, width, level, out);
  return true;
}

bool reconstructLevel(const float* mrr, int width, int level, float* out) {
  if (!reconstructApproximation(mrr, width, level, out)) return false;
  // LL_L = block sum / 2^L and a block holds 4^L pixels, so the mean is LL_L / 2^L.
  const float scale = 1.0f / static_cast<float>(1 << level);
  const int n = mrrPrefixSize(width, level);
  for (int i = 0; i < n; ++i) out[i] *= scale;
  return true;
}

double levelCorrelation(const float* mrr_a, const float* mrr_b, int width, int level) {
  // In the Haar domain the prefix's first value carries the mean (sum of LL_L = mrr[0] * side)
  // and the rest is orthogonal to the constant image, so R(LL_L(a), LL_L(b)) is the cosine of
  // the prefixes without their first value.
  const int n = mrrPrefixSize(width, level);
  double ab = 0, aa = 0, bb = 0;
  for (int i = 1; i < n; ++i) {
    ab += static_cast<double>(mrr_a[i]) * mrr_b[i];
    aa += static_cast<double>(mrr_a[i]) * mrr_a[i];
    bb += static_cast<double>(mrr_b[i]) * mrr_b[i];
  }
  if (aa <= 0 || bb <= 0) return 0;
  return ab / std::sqrt(aa * bb);
}

}  // namespace pcl_spinrec
