#pragma once
/// \file similarity.h
/// Johnson & Hebert's spin-image similarity (paper §3.2; literature.md §1.2), evaluated for all
/// pairs as blocked matrix products. std + Eigen only.
///
/// For images P, Q (non-negative bins), the overlap is the set of bins where both have data
/// (value > 0), N its size, and over the overlap
///   R = (N Σpq − Σp Σq) / sqrt((N Σp² − (Σp)²)(N Σq² − (Σq)²)),
///   C = atanh(R)² − λ / (N − 3).
/// atanh(R)² alone would score anti-correlated images as highly as correlated ones, so R is
/// clamped to [0, 1) first: an image anti-correlated with another is no match for it.
/// With masks M_P = [P > 0], the six sums are products of the image matrices and their masks:
///   N = M_P M_Qᵀ, Σp = P M_Qᵀ, Σp² = (P∘P) M_Qᵀ, Σq = M_P Qᵀ, Σpq = P Qᵀ, Σq² = M_P (Q∘Q)ᵀ,
/// so all pairs are compared at matrix-multiply speed, one model tile × scene tile at a time.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "pcl_spinrec/core/resource_guard.h"

namespace pcl_spinrec {

/// One image (or one coarse Haar approximation) per row.
using ImageMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SimilarityParams {
  float lambda = 0.f;    ///< weight of the variance term λ/(N−3) (≥ 0, dimensionless)
  int min_overlap = 4;   ///< pairs with fewer overlapping bins get C = −inf (needs ≥ 4)
  int model_tile = 256;  ///< model rows per block (memory per thread ∝ model_tile·scene_tile)
  int scene_tile = 512;  ///< scene rows per block
  int num_threads = 0;   ///< OpenMP threads, 0 = all cores
  /// When set (resource_guard.h), the remaining tiles are skipped; the caller checks the flag.
  const CancelFlag* cancel = nullptr;

  bool validate(std::string* why = nullptr) const;
};

/// The value given to pairs that cannot be compared (too little overlap, constant images).
constexpr float kNoSimilarity = -std::numeric_limits<float>::infinity();

/// C for one pair, computed directly (the reference the matrix path is tested against).
float pairSimilarity(const float* p, const float* q, int bins, const SimilarityParams& params);

/// Visits all model × scene similarities tile by tile. `visit(model_begin, scene_begin, C)` gets
/// the tile's C (rows: model_begin.., columns: scene_begin..). Tiles of one model block are
/// visited in scene order by one thread, so per-model-row state needs no locks and the result
/// does not depend on the thread count. Returns the floating-point operations of the products.
double forEachSimilarityTile(
    const ImageMatrix& model, const ImageMatrix& scene, const SimilarityParams& params,
    const std::function<void(int model_begin, int scene_begin, const ImageMatrix& tile)>& visit);

/// The whole model × scene similarity matrix (for tests and small inputs).
ImageMatrix similarityMatrix(const ImageMatrix& model, const ImageMatrix& scene,
                             const SimilarityParams& params);

/// λ default of Johnson & Hebert: half the median overlap N between the model's own images,
/// estimated on up to `max_pairs` random pairs drawn with `seed`.
float defaultLambda(const ImageMatrix& model, std::uint64_t seed, int max_pairs = 20000);

}  // namespace pcl_spinrec
