#pragma once
/// \file haar.h
/// Orthonormal 2-D Haar transform of 2^k x 2^k images, stored as the multiresolution
/// representation (MRR) of paper §4.4. std only.
///
/// Decomposition of a 2x2 block [a b; c d] (row-major) at each level:
///   LL = (a + b + c + d) / 2,  HL = (a - b + c - d) / 2   (left-right detail),
///   LH = (a + b - c - d) / 2,  HH = (a - b - c + d) / 2   (diagonal detail).
/// The transform is orthonormal: energy (sum of squares) and dot products are preserved.
///
/// Flat MRR ordering of a W x W image, W = 2^J, J levels:
///   [0]                      LL_J (one value = image sum / W)
///   then for j = J, J-1, ..., 1 with s = W >> j (side of the level-j sub-bands):
///     HL_j (s*s values, row-major), LH_j (s*s), HH_j (s*s).
/// Hence the first (W >> L)^2 values are the MRR of the level-L approximation LL_L (itself a
/// (W>>L) x (W>>L) image, LL_L = block sums over 2^L x 2^L blocks / 2^L): dot products of two
/// prefixes equal those of the LL_L images. For correlation (which needs sums too) use
/// levelCorrelation(), or reconstruct with reconstructApproximation() / reconstructLevel().

#include <cstddef>

namespace pcl_spinrec {

/// True when width is a power of two >= 1.
bool isPowerOfTwo(int width);
/// Number of decomposition levels J = log2(width) (width must be a power of two).
int haarLevels(int width);
/// Values in the MRR prefix describing level L: (width >> level)^2.
int mrrPrefixSize(int width, int level);

/// In place: row-major width x width image -> flat MRR (ordering above). Returns false (image
/// untouched) when width is not a power of two.
bool haarForward2D(float* image, int width);
/// In place: flat MRR -> row-major image. Returns false when width is not a power of two.
bool haarInverse2D(float* mrr, int width);

/// LL_L as a (width>>level)^2 row-major image (orthonormal scale: block sum / 2^level) from
/// the first mrrPrefixSize(width, level) values of `mrr`. False on a bad width or level.
bool reconstructApproximation(const float* mrr, int width, int level, float* out);
/// The block-averaged image at level L ((width>>level)^2 values, each the mean of a
/// 2^L x 2^L block of the original image) = LL_L / 2^L. False on a bad width or level.
bool reconstructLevel(const float* mrr, int width, int level, float* out);

/// Pearson correlation (J&H's R over all pixels) of the level-L approximations of two images,
/// computed from their MRR prefixes without reconstruction. Equals the correlation of the
/// block-averaged images. Returns 0 when either image is constant at that level.
double levelCorrelation(const float* mrr_a, const float* mrr_b, int width, int level);

}  // namespace pcl_spinrec
