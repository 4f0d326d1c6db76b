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

#include "pcl_spinrec/core/execution_context.h"

namespace pcl_spinrec {

/// One image (or one coarse Haar approximation) per row.
using ImageMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SimilarityParams {
  float lambda = 0.f;    ///< weight of the variance term λ/(N−3) (≥ 0, dimensionless)
  int min_overlap = 4;   ///< pairs with fewer overlapping bins get C = −inf (needs ≥ 4)
  int model_tile = 256;  ///< model rows per block (memory per thread ∝ model_tile·scene_tile)
  int scene_tile = 512;  ///< scene rows per block

  bool validate(std::string* why = nullptr) const;
};

/// The value given to pairs that cannot be compared (too little overlap, constant images).
constexpr float kNoSimilarity = -std::numeric_limits<float>::infinity();

/// C for one pair, computed directly (the reference the matrix path is tested against).
float pairSimilarity(const float* p, const float* q, int bins, const SimilarityParams& params);

/// Visits all model × scene similarities tile by tile. `visit(model_begin, scene_begin, C)` gets
/// the tile's C (rows: model_begin.., columns: scene_begin..). Tiles of one model block are
/// visited in scene order by one thread, so per-model-row state needs no locks and the result
/// does not depend on the thread count (ctx.num_threads OpenMP threads). When ctx.cancel is set,
/// the remaining tiles are skipped; the caller checks the flag. Returns the floating-point
/// operations of the products.
double forEachSimilarityTile(
    const ImageMatrix& model, const ImageMatrix& scene, const SimilarityParams& params,
    const std::function<void(int model_begin, int scene_begin, const ImageMatrix& tile)>& visit,
    const ExecutionContext& ctx = ExecutionContext());

/// The six overlap sums of one model tile × scene tile, as the products leave them: element
/// (i, j) is model row i, scene column j of the tile.
class OverlapSums {
 public:
  /// `mask_side` = [Σp; Σp²; N] (3·rows), `value_side` = [Σpq; Σq] (2·rows), `sq_side` = Σq².
  OverlapSums(const ImageMatrix& mask_side, const ImageMatrix& value_side,
              const ImageMatrix& sq_side)
      : mask_(mask_side), value_(value_side), sq_(sq_side), rows_(sq_side.rows()) {}
  int rows() const { return static_cast<int>(rows_); }
  int cols() const { return static_cast<int>(sq_.cols()); }
  float n(int i, int j) const { return mask_(2 * rows_ + i, j); }
  float sp(int i, int j) const { return mask_(i, j); }
  float sp2(int i, int j) const { return mask_(rows_ + i, j); }
  float spq(int i, int j) const { return value_(i, j); }
  float sq(int i, int j) const { return value_(rows_ + i, j); }
  float sq2(int i, int j) const { return sq_(i, j); }

 private:
  const ImageMatrix& mask_;
  const ImageMatrix& value_;
  const ImageMatrix& sq_;
  Eigen::Index rows_;
};

/// C from the six overlap sums of one pair (kNoSimilarity when the pair cannot be compared).
float similarityFromSums(float n, float sp, float sq, float spq, float sp2, float sq2,
                         const SimilarityParams& params);

/// R from the six overlap sums, clamped to [0, 1 − 1e-6] as C takes it; −1 when the pair cannot
/// be compared (N < min_overlap, or a constant image).
float correlationFromSums(float n, float sp, float sq, float spq, float sp2, float sq2,
                          int min_overlap);

/// The test C ≥ threshold (C > threshold when `strict`) as a bound on R per overlap N: C is
/// atanh(R)² − λ/(N − 3), increasing in R at fixed N, so the atanh is evaluated once per N here
/// instead of once per pair. Pairs that cannot be compared (R = −1) never pass; neither does
/// anything when the threshold is NaN.
class SimilarityBound {
 public:
  SimilarityBound() = default;
  SimilarityBound(float threshold, bool strict, float lambda, int min_overlap, int max_overlap);
  /// `r` from correlationFromSums() for a pair of overlap `n` (0 <= n <= max_overlap).
  bool passes(float n, float r) const {
    if (!(r >= 0.f) || !(n >= 0.f) || !(n < static_cast<float>(min_r_.size()))) return false;
    const float bound = min_r_[static_cast<std::size_t>(n)];
    return strict_ ? r > bound : r >= bound;
  }

 private:
  std::vector<float> min_r_;
  bool strict_ = false;
};

/// forEachSimilarityTile() without C: visits the sums of each tile (same order, same threads),
/// for callers that test C against thresholds (SimilarityBound) and need C only for the few
/// pairs that pass. Returns the floating-point operations of the products.
double forEachOverlapSumsTile(
    const ImageMatrix& model, const ImageMatrix& scene, const SimilarityParams& params,
    const std::function<void(int model_begin, int scene_begin, const OverlapSums& sums)>& visit,
    const ExecutionContext& ctx = ExecutionContext());

/// forEachOverlapSumsTile() for several models' images against one scene in one pass: the model
/// rows of all of them are one stacked operand, blocked so that no block straddles two models
/// (each model's rows are tiled from its own first row, as that model alone would be), and the
/// blocks of every model are one work list for the threads. So each tile's sums are bit for bit
/// those of forEachOverlapSumsTile() on that model alone, and a small model does not leave a
/// thread idle while a large one finishes. `visit(model, model_begin, scene_begin, sums)`:
/// `model` indexes `models`, `model_begin` is a row of that model; every tile of one model block
/// is visited by one thread, in scene order. Models that are null, empty or whose column count
/// differs from the scene's are skipped. Returns the floating-point operations of the products.
double forEachStackedOverlapSumsTile(
    const std::vector<const ImageMatrix*>& models, const ImageMatrix& scene,
    const SimilarityParams& params,
    const std::function<void(int model, int model_begin, int scene_begin, const OverlapSums& sums)>&
        visit,
    const ExecutionContext& ctx = ExecutionContext());

/// The whole model × scene similarity matrix (for tests and small inputs).
ImageMatrix similarityMatrix(const ImageMatrix& model, const ImageMatrix& scene,
                             const SimilarityParams& params,
                             const ExecutionContext& ctx = ExecutionContext());

/// λ default of Johnson & Hebert: half the median overlap N between the model's own images,
/// estimated on up to `max_pairs` random pairs drawn with `seed`.
float defaultLambda(const ImageMatrix& model, std::uint64_t seed, int max_pairs = 20000);

}  // namespace pcl_spinrec
