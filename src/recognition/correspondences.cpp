#include "pcl_spinrec/core/correspondences.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace pcl_spinrec {
namespace {

// Images with their masks and squares precomputed, so that C of one pair is six contiguous dot
// products (vectorised) instead of masked reductions that recompute the masks.
struct PreparedImages {
  ImageMatrix values, squares, masks;
  explicit PreparedImages(const ImageMatrix& images)
      : values(images),
        squares(images.array().square().matrix()),
        masks((images.array() > 0.f).cast<float>().matrix()) {}
};

// The six overlap sums of one pair, as R (correlationFromSums(): −1 when not comparable), and
// the overlap N.
float fineCorrelation(const PreparedImages& model, int m, const PreparedImages& scene, int s,
                      int min_overlap, float* sums) {
  const float* p = model.values.row(m).data();
  const float* p2 = model.squares.row(m).data();
  const float* mp = model.masks.row(m).data();
  const float* q = scene.values.row(s).data();
  const float* q2 = scene.squares.row(s).data();
  const float* mq = scene.masks.row(s).data();
  const auto bins = static_cast<int>(model.values.cols());
  // The six sums in one pass; `omp simd` lets the compiler vectorise the reductions.
  float n = 0.f, sp = 0.f, sq = 0.f, spq = 0.f, sp2 = 0.f, sq2 = 0.f;
#pragma omp simd reduction(+ : n, sp, sq, spq, sp2, sq2)
  for (int b = 0; b < bins; ++b) {
    n += mp[b] * mq[b];
    sp += p[b] * mq[b];
    sq += mp[b] * q[b];
    spq += p[b] * q[b];
    sp2 += p2[b] * mq[b];
    sq2 += mp[b] * q2[b];
  }
  sums[0] = n;
  sums[1] = sp;
  sums[2] = sq;
  sums[3] = spq;
  sums[4] = sp2;
  sums[5] = sq2;
  return correlationFromSums(n, sp, sq, spq, sp2, sq2, min_overlap);
}

// The q-quantile of `values`, linear between the values of rank floor(q (n - 1)) and the next
// (the sorted values' entries there), found by selection; `values` is reordered.
float selectQuantile(std::vector<float>& values, float q) {
  const float pos = q * static_cast<float>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const float t = pos - static_cast<float>(lo);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(values.begin(), at, values.end());
  const float a = *at;
  const float b = hi > lo ? *std::min_element(at + 1, values.end()) : a;
  return a * (1.f - t) + b * t;
}

ImageMatrix selectRows(const ImageMatrix& m, const std::vector<int>& rows) {
  ImageMatrix out(rows.size(), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(i) = m.row(rows[i]);
  return out;
}

}  // namespace

bool CorrespondenceParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!similarity.validate(why)) return false;
  if (!(candidate_fraction > 0.f && candidate_fraction <= 1.f))
    return fail("candidate_fraction must be in (0, 1] (got " + std::to_string(candidate_fraction) +
                ")");
  if (distribution_sample < 8)
    return fail("distribution_sample must be >= 8 (got " + std::to_string(distribution_sample) +
                ")");
  if (!(outlier_iqr_factor >= 0.f) || !std::isfinite(outlier_iqr_factor))
    return fail("outlier_iqr_factor must be finite and >= 0");
  if (!(relative_similarity >= 0.f && relative_similarity <= 1.f))
    return fail("relative_similarity must be in [0, 1]");
  if (max_correspondences < 0) return fail("max_correspondences must be >= 0 (0 = no cap)");
  if (!(rank_balanced_share >= 0.f && rank_balanced_share <= 1.f))
    return fail("rank_balanced_share must be in [0, 1]");
  return true;
}

float quartileOutlierThreshold(std::vector<float> values, float factor) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](float v) { return !std::isfinite(v); }),
      values.end());
  if (values.size() < 4) return std::numeric_limits<float>::infinity();
  const float q3 = selectQuantile(values, 0.75f), q1 = selectQuantile(values, 0.25f);
  return q3 + factor * (q3 - q1);
}

namespace {

/// The scene images the similarity distributions are estimated on: all, or a seeded sample of
/// params.distribution_sample of them (ascending), drawn with `seed`.
std::vector<int> distributionSample(int num_scene, const CorrespondenceParams& params,
                                    std::uint64_t seed) {
  std::vector<int> sample(num_scene);
  std::iota(sample.begin(), sample.end(), 0);
  if (num_scene > params.distribution_sample) {
    std::mt19937_64 rng(seed);
    std::shuffle(sample.begin(), sample.end(), rng);
    sample.resize(params.distribution_sample);
    std::sort(sample.begin(), sample.end());
  }
  return sample;
}

/// Per model image, what a scene image must pass: the outlier threshold of its full-resolution
/// similarity histogram (Fig. 2) and, coarse to fine, the coarse similarity above which a scene
/// image is a candidate; as bounds on R per overlap N (SimilarityBound), so that the comparison
/// of all pairs evaluates no atanh.
struct ModelBounds {
  SimilarityParams sim, coarse_sim;
  std::vector<SimilarityBound> fine, coarse;
};

ModelBounds modelBounds(const ImageMatrix& model_fine, const ImageMatrix& scene_fine,
                        const ImageMatrix* model_coarse, const ImageMatrix* scene_coarse,
                        bool coarse_to_fine, const CorrespondenceParams& params,
                        const ExecutionContext& ctx, CorrespondenceResult& result) {
  ModelBounds out;
  SimilarityParams& sim = out.sim;
  sim = params.similarity;
  if (params.auto_lambda) sim.lambda = defaultLambda(model_fine, ctx.seed);
  result.lambda = sim.lambda;
  const int num_model = static_cast<int>(model_fine.rows());
  const int bins = static_cast<int>(model_fine.cols());
  const std::vector<int> sample =
      distributionSample(static_cast<int>(scene_fine.rows()), params, ctx.seed);
  const ImageMatrix fine_sample =
      similarityMatrix(model_fine, selectRows(scene_fine, sample), sim, ctx);
  result.flops += 2.0 * 6.0 * num_model * double(sample.size()) * bins;
  // The coarse images have 4^L times fewer bins than the full ones, and their overlaps N are
  // that much smaller, so the variance term λ/(N − 3) takes a λ of their own: J&H's rule (half
  // the median overlap of the model's images) applied to the coarse images, or a given λ scaled
  // by the bin ratio. With the full images' λ, that term outweighed atanh(R)² on every coarse
  // pair, and the candidates were the scene images of largest overlap rather than the most
  // alike: a box seen end-on (small overlaps) lost every true pair.
  SimilarityParams& coarse_sim = out.coarse_sim;
  coarse_sim = sim;
  ImageMatrix coarse_sample;
  if (coarse_to_fine) {
    coarse_sim.lambda = params.auto_lambda ? defaultLambda(*model_coarse, ctx.seed)
                                           : sim.lambda * static_cast<float>(model_coarse->cols()) /
                                                 static_cast<float>(bins);
    result.coarse_lambda = coarse_sim.lambda;
    coarse_sample =
        similarityMatrix(*model_coarse, selectRows(*scene_coarse, sample), coarse_sim, ctx);
    result.flops += 2.0 * 6.0 * num_model * double(sample.size()) * model_coarse->cols();
  }
  out.fine.resize(num_model);
  out.coarse.resize(coarse_to_fine ? num_model : 0);
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads)
  for (int m = 0; m < num_model; ++m) {
    const Eigen::RowVectorXf row = fine_sample.row(m);
    const float outlier_threshold = quartileOutlierThreshold(
        std::vector<float>(row.data(), row.data() + row.size()), params.outlier_iqr_factor);
    out.fine[m] = SimilarityBound(outlier_threshold, true, sim.lambda, sim.min_overlap, bins);
    if (coarse_to_fine) {
      std::vector<float> coarse(coarse_sample.row(m).data(),
                                coarse_sample.row(m).data() + coarse_sample.cols());
      const float coarse_threshold = selectQuantile(coarse, 1.f - params.candidate_fraction);
      out.coarse[m] =
          SimilarityBound(coarse_threshold, false, coarse_sim.lambda, coarse_sim.min_overlap,
                          static_cast<int>(model_coarse->cols()));
    }
  }
  return out;
}

/// Per model image, its scene images above the outlier bound (one pass over all pairs; each
/// model row is owned by one thread, see forEachSimilarityTile): coarse to fine, only the
/// coarse candidates are compared at full resolution. fine_count[m]: the pairs compared at
/// full resolution.
std::vector<std::vector<SimilarityCorrespondence>> outlierPairs(
    const ImageMatrix& model_fine, const ImageMatrix& scene_fine, const ImageMatrix* model_coarse,
    const ImageMatrix* scene_coarse, bool coarse_to_fine, const ModelBounds& bounds,
    const ExecutionContext& ctx, std::vector<std::size_t>& fine_count,
    CorrespondenceResult& result) {
  const int num_model = static_cast<int>(model_fine.rows());
  const int bins = static_cast<int>(model_fine.cols());
  const SimilarityParams &sim = bounds.sim, &coarse_sim = bounds.coarse_sim;
  std::vector<std::vector<SimilarityCorrespondence>> per_model(num_model);
  fine_count.assign(num_model, 0);
  if (coarse_to_fine) {
    const PreparedImages model_prepared(model_fine), scene_prepared(scene_fine);
    result.flops += forEachOverlapSumsTile(
        *model_coarse, *scene_coarse, coarse_sim,
        [&](int m0, int s0, const OverlapSums& tile) {
          float f[6];
          for (int i = 0; i < tile.rows(); ++i) {
            const int m = m0 + i;
            for (int j = 0; j < tile.cols(); ++j) {
              const float n = tile.n(i, j);
              const float r =
                  correlationFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j),
                                      tile.sp2(i, j), tile.sq2(i, j), coarse_sim.min_overlap);
              if (!bounds.coarse[m].passes(n, r)) continue;
              const int s = s0 + j;
              ++fine_count[m];
              const float fine_r =
                  fineCorrelation(model_prepared, m, scene_prepared, s, sim.min_overlap, f);
              if (!bounds.fine[m].passes(f[0], fine_r)) continue;
              per_model[m].push_back(
                  {m, s, similarityFromSums(f[0], f[1], f[2], f[3], f[4], f[5], sim)});
            }
          }
        },
        ctx);
    result.coarse_pairs = std::size_t(num_model) * scene_fine.rows();
    std::size_t candidates = 0;
    for (std::size_t c : fine_count) candidates += c;
    result.flops += 12.0 * bins * double(candidates);  // six dot products per candidate
    return per_model;
  }
  result.flops += forEachOverlapSumsTile(
      model_fine, scene_fine, sim,
      [&](int m0, int s0, const OverlapSums& tile) {
        for (int i = 0; i < tile.rows(); ++i) {
          const int m = m0 + i;
          fine_count[m] += tile.cols();
          for (int j = 0; j < tile.cols(); ++j) {
            const float n = tile.n(i, j);
            const float r = correlationFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j),
                                                tile.sp2(i, j), tile.sq2(i, j), sim.min_overlap);
            if (!bounds.fine[m].passes(n, r)) continue;
            per_model[m].push_back(
                {m, s0 + j,
                 similarityFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j), tile.sp2(i, j),
                                    tile.sq2(i, j), sim)});
          }
        }
      },
      ctx);
  return per_model;
}

/// The correspondences kept of the outlier pairs: within relative_similarity of the best
/// (J&H's ½ of the maximum), capped at max_correspondences (strongest first, with the share
/// rank_balanced_share of the cap refilled by rank), strongest first. Empty when there is no
/// pair at all.
std::vector<SimilarityCorrespondence> strongestCorrespondences(
    std::vector<std::vector<SimilarityCorrespondence>>& per_model,
    const CorrespondenceParams& params) {
  float best = kNoSimilarity;
  for (const auto& list : per_model)
    for (const auto& c : list) best = std::max(best, c.similarity);
  if (best == kNoSimilarity) return {};
  // (A negative best would make "half of it" a stricter bound than the best itself.)
  const float keep_above = best > 0.f ? params.relative_similarity * best : best;
  // Rank of each correspondence within its model image's list (0 = that image's best match).
  std::vector<std::pair<int, SimilarityCorrespondence>> ranked;
  for (auto& list : per_model) {
    std::stable_sort(list.begin(), list.end(),
                     [](const SimilarityCorrespondence& a, const SimilarityCorrespondence& b) {
                       return a.similarity > b.similarity;
                     });
    int rank = 0;
    for (const auto& c : list)
      if (c.similarity >= keep_above) ranked.emplace_back(rank++, c);
  }
  // Strongest overall first; when capped, the share `rank_balanced_share` of the cap is
  // refilled by rank (every model image's best match before any second best).
  auto stronger = [](const auto& a, const auto& b) {
    return a.second.similarity > b.second.similarity;
  };
  std::stable_sort(ranked.begin(), ranked.end(), stronger);
  const std::size_t cap = params.max_correspondences > 0
                              ? static_cast<std::size_t>(params.max_correspondences)
                              : ranked.size();
  if (ranked.size() > cap) {
    const auto by_rank_count = static_cast<std::size_t>(
        std::lround(static_cast<double>(params.rank_balanced_share) * static_cast<double>(cap)));
    const std::size_t by_strength = cap - std::min(cap, by_rank_count);
    std::stable_sort(ranked.begin() + static_cast<std::ptrdiff_t>(by_strength), ranked.end(),
                     [](const auto& a, const auto& b) {
                       if (a.first != b.first) return a.first < b.first;
                       return a.second.similarity > b.second.similarity;
                     });
    ranked.resize(cap);
  }
  std::vector<SimilarityCorrespondence> out;
  out.reserve(ranked.size());
  for (const auto& r : ranked) out.push_back(r.second);
  std::stable_sort(out.begin(), out.end(),
                   [](const SimilarityCorrespondence& a, const SimilarityCorrespondence& b) {
                     return a.similarity > b.similarity;
                   });
  return out;
}

}  // namespace

CorrespondenceResult findCorrespondences(const ImageMatrix& model_fine,
                                         const ImageMatrix& scene_fine,
                                         const ImageMatrix* model_coarse,
                                         const ImageMatrix* scene_coarse,
                                         const CorrespondenceParams& params,
                                         const ExecutionContext& ctx) {
  CorrespondenceResult result;
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
    result.reason = "invalid correspondence parameters: " + why;
    return result;
  }
  const int num_model = static_cast<int>(model_fine.rows());
  const int num_scene = static_cast<int>(scene_fine.rows());
  if (num_model == 0 || num_scene == 0 || model_fine.cols() != scene_fine.cols()) {
    result.reason = "no model or scene spin images to compare";
    return result;
  }
  const bool coarse_to_fine = model_coarse && scene_coarse && params.candidate_fraction < 1.f;
  if (coarse_to_fine && (model_coarse->rows() != num_model || scene_coarse->rows() != num_scene ||
                         model_coarse->cols() != scene_coarse->cols())) {
    result.reason = "coarse image matrices do not match the full-resolution ones";
    return result;
  }
  const ModelBounds bounds = modelBounds(model_fine, scene_fine, model_coarse, scene_coarse,
                                         coarse_to_fine, params, ctx, result);
  std::vector<std::size_t> fine_count;
  std::vector<std::vector<SimilarityCorrespondence>> per_model =
      outlierPairs(model_fine, scene_fine, model_coarse, scene_coarse, coarse_to_fine, bounds, ctx,
                   fine_count, result);
  for (int m = 0; m < num_model; ++m) {
    result.fine_pairs += fine_count[m];
    result.outliers += per_model[m].size();
  }
  result.correspondences = strongestCorrespondences(per_model, params);
  if (result.correspondences.empty())
    result.reason = "no model spin image has an outlier-similar scene image";
  return result;
}

}  // namespace pcl_spinrec
