#include "pcl_spinrec/core/similarity.h"

#include <omp.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

namespace pcl_spinrec {
namespace {

ImageMatrix maskOf(const ImageMatrix& images) {
  return (images.array() > 0.f).cast<float>().matrix();
}

}  // namespace

float correlationFromSums(float n, float sp, float sq, float spq, float sp2, float sq2,
                          int min_overlap) {
  if (n < static_cast<float>(min_overlap)) return -1.f;
  const float var_p = n * sp2 - sp * sp;
  const float var_q = n * sq2 - sq * sq;
  if (!(var_p > 0.f) || !(var_q > 0.f)) return -1.f;  // a constant image: no shape
  const float r = (n * spq - sp * sq) / std::sqrt(var_p * var_q);
  return std::clamp(r, 0.f, 1.f - 1e-6f);
}

float similarityFromSums(float n, float sp, float sq, float spq, float sp2, float sq2,
                         const SimilarityParams& params) {
  const float r = correlationFromSums(n, sp, sq, spq, sp2, sq2, params.min_overlap);
  if (r < 0.f) return kNoSimilarity;
  const float z = std::atanh(r);
  return z * z - params.lambda / (n - 3.f);
}

SimilarityBound::SimilarityBound(float threshold, bool strict, float lambda, int min_overlap,
                                 int max_overlap)
    : min_r_(static_cast<std::size_t>(std::max(max_overlap, 0)) + 1, 2.f), strict_(strict) {
  if (std::isnan(threshold)) return;  // nothing passes (2 is above every clamped R)
  const double z_max = std::atanh(1.0 - 1e-6);
  for (int n = std::max(min_overlap, 4); n <= max_overlap; ++n) {
    float& bound = min_r_[static_cast<std::size_t>(n)];
    // The variance term exactly as similarityFromSums() rounds it: many pairs share C at R = 0
    // (−term, e.g. every anti-correlated pair of one overlap), and a quantile threshold can be
    // that very value, so the test at R = 0 must decide as the float C would.
    const float term = lambda / (static_cast<float>(n) - 3.f);
    if (strict ? -term > threshold : -term >= threshold) {
      bound = -1.f;  // C is increasing in R: every comparable pair (R >= 0) passes
      continue;
    }
    // C (op) T  <=>  atanh(R)^2 (op) U with U = T + term >= 0 here.
    const double u = static_cast<double>(threshold) + static_cast<double>(term);
    if (!(u > 0.0))
      bound = 0.f;  // (strict, C(0) == T): R > 0
    else if (std::sqrt(u) > z_max)
      bound = 2.f;  // out of reach of the clamped R
    else
      bound = static_cast<float>(std::tanh(std::sqrt(u)));
  }
}

bool SimilarityParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(lambda >= 0.f) || !std::isfinite(lambda))
    return fail("lambda must be finite and >= 0 (got " + std::to_string(lambda) + ")");
  if (min_overlap < 4)
    return fail("min_overlap must be >= 4 for 1/(N-3) (got " + std::to_string(min_overlap) + ")");
  if (model_tile <= 0 || model_tile > (1 << 20))
    return fail("model_tile must be in [1, 2^20] (got " + std::to_string(model_tile) + ")");
  if (scene_tile <= 0 || scene_tile > (1 << 20))
    return fail("scene_tile must be in [1, 2^20] (got " + std::to_string(scene_tile) + ")");
  return true;
}

float pairSimilarity(const float* p, const float* q, int bins, const SimilarityParams& params) {
  double n = 0, sp = 0, sq = 0, spq = 0, sp2 = 0, sq2 = 0;
  for (int k = 0; k < bins; ++k) {
    if (!(p[k] > 0.f) || !(q[k] > 0.f)) continue;
    n += 1;
    sp += p[k];
    sq += q[k];
    spq += double(p[k]) * q[k];
    sp2 += double(p[k]) * p[k];
    sq2 += double(q[k]) * q[k];
  }
  return similarityFromSums(float(n), float(sp), float(sq), float(spq), float(sp2), float(sq2),
                            params);
}

double forEachStackedOverlapSumsTile(
    const std::vector<const ImageMatrix*>& models, const ImageMatrix& scene,
    const SimilarityParams& params,
    const std::function<void(int model, int model_begin, int scene_begin, const OverlapSums& sums)>&
        visit,
    const ExecutionContext& ctx) {
  if (!params.validate() || !ctx.validate() || scene.rows() == 0) return 0.0;
  const int bins = static_cast<int>(scene.cols());
  const int num_scene = static_cast<int>(scene.rows());
  const int mt = params.model_tile, st = params.scene_tile;
  // The work list: (model, first row) of every model block.
  std::vector<std::pair<int, int>> blocks;
  for (int k = 0; k < static_cast<int>(models.size()); ++k) {
    const ImageMatrix* model = models[static_cast<std::size_t>(k)];
    if (!model || model->rows() == 0 || model->cols() != bins) continue;
    for (int m0 = 0; m0 < static_cast<int>(model->rows()); m0 += mt) blocks.emplace_back(k, m0);
  }
  const int num_blocks = static_cast<int>(blocks.size());
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
  double flops = 0.0;

#pragma omp parallel num_threads(threads) reduction(+ : flops)
  {
    // The tiles are the parallel work: Eigen's products inside run on this thread. (A team of
    // one is no active parallel region, so Eigen would otherwise start its own threads: all
    // cores for --threads 1.) The setting is this region's and ends with it.
    omp_set_num_threads(1);
    // Per-thread buffers, reused across tiles.
    ImageMatrix left_mask_side, left_value_side, scene_mask, scene_sq, mask_products,
        value_products, sq_products;
#pragma omp for schedule(dynamic, 1)
    for (int b = 0; b < num_blocks; ++b) {
      if (ctx.cancelled()) continue;
      const auto [k, m0] = blocks[static_cast<std::size_t>(b)];
      const ImageMatrix& model = *models[static_cast<std::size_t>(k)];
      const int rows = std::min(mt, static_cast<int>(model.rows()) - m0);
      const auto p = model.middleRows(m0, rows);
      const ImageMatrix p_mask = maskOf(p);
      // Stacked left operands: [P; P∘P; M_P] against M_Q and [P; M_P] against Q.
      left_mask_side.resize(3 * rows, bins);
      left_mask_side.topRows(rows) = p;
      left_mask_side.middleRows(rows, rows) = p.array().square().matrix();
      left_mask_side.bottomRows(rows) = p_mask;
      left_value_side.resize(2 * rows, bins);
      left_value_side.topRows(rows) = p;
      left_value_side.bottomRows(rows) = p_mask;

      for (int s0 = 0; s0 < num_scene; s0 += st) {
        if (ctx.cancelled()) break;
        const int cols = std::min(st, num_scene - s0);
        const auto q = scene.middleRows(s0, cols);
        scene_mask = maskOf(q);
        scene_sq = q.array().square().matrix();
        mask_products.noalias() = left_mask_side * scene_mask.transpose();  // Σp, Σp², N
        value_products.noalias() = left_value_side * q.transpose();         // Σpq, Σq
        sq_products.noalias() = p_mask * scene_sq.transpose();              // Σq²
        flops += 2.0 * 6.0 * rows * cols * bins;
        visit(k, m0, s0, OverlapSums(mask_products, value_products, sq_products));
      }
    }
  }
  return flops;
}

double forEachOverlapSumsTile(
    const ImageMatrix& model, const ImageMatrix& scene, const SimilarityParams& params,
    const std::function<void(int model_begin, int scene_begin, const OverlapSums& sums)>& visit,
    const ExecutionContext& ctx) {
  if (model.rows() == 0 || model.cols() != scene.cols()) return 0.0;
  return forEachStackedOverlapSumsTile(
      {&model}, scene, params,
      [&](int, int m0, int s0, const OverlapSums& sums) { visit(m0, s0, sums); }, ctx);
}

double forEachSimilarityTile(
    const ImageMatrix& model, const ImageMatrix& scene, const SimilarityParams& params,
    const std::function<void(int model_begin, int scene_begin, const ImageMatrix& tile)>& visit,
    const ExecutionContext& ctx) {
  return forEachOverlapSumsTile(
      model, scene, params,
      [&](int m0, int s0, const OverlapSums& sums) {
        // One buffer per thread, reused across tiles.
        thread_local ImageMatrix tile;
        tile.resize(sums.rows(), sums.cols());
        for (int i = 0; i < sums.rows(); ++i)
          for (int j = 0; j < sums.cols(); ++j)
            tile(i, j) = similarityFromSums(sums.n(i, j), sums.sp(i, j), sums.sq(i, j),
                                            sums.spq(i, j), sums.sp2(i, j), sums.sq2(i, j), params);
        visit(m0, s0, tile);
      },
      ctx);
}

ImageMatrix similarityMatrix(const ImageMatrix& model, const ImageMatrix& scene,
                             const SimilarityParams& params, const ExecutionContext& ctx) {
  ImageMatrix all(model.rows(), scene.rows());
  all.setConstant(kNoSimilarity);
  forEachSimilarityTile(
      model, scene, params,
      [&](int m0, int s0, const ImageMatrix& tile) {
        all.block(m0, s0, tile.rows(), tile.cols()) = tile;
      },
      ctx);
  return all;
}

float defaultLambda(const ImageMatrix& model, std::uint64_t seed, int max_pairs) {
  const int n = static_cast<int>(model.rows());
  if (n < 2) return 0.f;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<float> overlaps;
  const long long all_pairs = static_cast<long long>(n) * (n - 1) / 2;
  overlaps.reserve(static_cast<std::size_t>(std::min<long long>(all_pairs, max_pairs)));
  // Each image's occupied bins (value > 0) as bits: an overlap is a popcount of an AND.
  const int bins = static_cast<int>(model.cols()), words = (bins + 63) / 64;
  std::vector<std::uint64_t> occupied(static_cast<std::size_t>(n) * words, 0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < bins; ++b)
      if (model(a, b) > 0.f)
        occupied[std::size_t(a) * words + b / 64] |= std::uint64_t(1) << (b % 64);
  auto overlap = [&](int a, int b) {
    int count = 0;
    for (int w = 0; w < words; ++w)
      count += std::bitset<64>(occupied[std::size_t(a) * words + w] &
                               occupied[std::size_t(b) * words + w])
                   .count();
    return static_cast<float>(count);
  };
  if (all_pairs <= max_pairs) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) overlaps.push_back(overlap(a, b));
  } else {
    for (int k = 0; k < max_pairs; ++k) {
      const int a = pick(rng);
      int b = pick(rng);
      if (a == b) b = (b + 1) % n;
      overlaps.push_back(overlap(a, b));
    }
  }
  auto mid = overlaps.begin() + static_cast<std::ptrdiff_t>(overlaps.size() / 2);
  std::nth_element(overlaps.begin(), mid, overlaps.end());
  return 0.5f * *mid;
}

}  // namespace pcl_spinrec
