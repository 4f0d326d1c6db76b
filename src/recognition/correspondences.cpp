#include "pcl_spinrec/core/correspondences.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

namespace pcl_spinrec {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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

/// The scene images of the distribution sample (distributionSample()), fine and coarse: one
/// scene side for every model compared with it.
struct SceneSample {
  ImageMatrix fine, coarse;
};

/// One model of a stacked comparison: its images, thresholds and what its comparison found.
struct StackedModel {
  int index = -1;  ///< in the caller's list
  const ImageMatrix* fine = nullptr;
  const ImageMatrix* coarse = nullptr;
  ModelBounds bounds;
  std::vector<std::vector<SimilarityCorrespondence>> per_row;  ///< outlier pairs per image
  std::vector<std::size_t> fine_count;  ///< pairs compared at full resolution, per image
};

/// The similarities of every model's images (fine, or `coarse` ones) to the distribution
/// sample's, each model with its own λ: one stacked pass (the tiles of similarityMatrix() on each
/// model alone, so the same values).
std::vector<ImageMatrix> sampleSimilarities(const std::vector<StackedModel*>& models,
                                            const ImageMatrix& sample, bool coarse,
                                            const CorrespondenceParams& params,
                                            const ExecutionContext& ctx) {
  std::vector<ImageMatrix> out(models.size());
  std::vector<const ImageMatrix*> left(models.size());
  for (std::size_t k = 0; k < models.size(); ++k) {
    left[k] = coarse ? models[k]->coarse : models[k]->fine;
    out[k].setConstant(left[k]->rows(), sample.rows(), kNoSimilarity);
  }
  forEachStackedOverlapSumsTile(
      left, sample, params.similarity,
      [&](int k, int m0, int s0, const OverlapSums& sums) {
        const SimilarityParams& sim = coarse
                                          ? models[static_cast<std::size_t>(k)]->bounds.coarse_sim
                                          : models[static_cast<std::size_t>(k)]->bounds.sim;
        ImageMatrix& all = out[static_cast<std::size_t>(k)];
        for (int i = 0; i < sums.rows(); ++i)
          for (int j = 0; j < sums.cols(); ++j)
            all(m0 + i, s0 + j) =
                similarityFromSums(sums.n(i, j), sums.sp(i, j), sums.sq(i, j), sums.spq(i, j),
                                   sums.sp2(i, j), sums.sq2(i, j), sim);
      },
      ctx);
  return out;
}

/// Per model image, what a scene image must pass (ModelBounds), for all models: λ per model,
/// the similarities to the distribution sample in one stacked pass (fine, then coarse), the
/// thresholds of every image of every model in one parallel loop. Adds each model's
/// operations to its result.
void stackedBounds(const std::vector<StackedModel*>& models, const SceneSample& sample,
                   const CorrespondenceParams& params, const ExecutionContext& ctx,
                   std::vector<CorrespondenceResult>& results) {
  std::vector<StackedModel*> two_levels;
  for (StackedModel* sm : models) {
    CorrespondenceResult& result = results[static_cast<std::size_t>(sm->index)];
    SimilarityParams& sim = sm->bounds.sim;
    sim = params.similarity;
    if (params.auto_lambda) sim.lambda = defaultLambda(*sm->fine, ctx.seed);
    result.lambda = sim.lambda;
    result.flops += 2.0 * 6.0 * double(sm->fine->rows()) * double(sample.fine.rows()) *
                    double(sm->fine->cols());
    // The coarse images have 4^L times fewer bins than the full ones, and their overlaps N are
    // that much smaller, so the variance term λ/(N − 3) takes a λ of their own: J&H's rule
    // (half the median overlap of the model's images) applied to the coarse images, or a given
    // λ scaled by the bin ratio. With the full images' λ, that term outweighed atanh(R)² on
    // every coarse pair, and the candidates were the scene images of largest overlap rather
    // than the most alike: a box seen end-on (small overlaps) lost every true pair.
    SimilarityParams& coarse_sim = sm->bounds.coarse_sim;
    coarse_sim = sim;
    if (sm->coarse) {
      coarse_sim.lambda = params.auto_lambda ? defaultLambda(*sm->coarse, ctx.seed)
                                             : sim.lambda * static_cast<float>(sm->coarse->cols()) /
                                                   static_cast<float>(sm->fine->cols());
      result.coarse_lambda = coarse_sim.lambda;
      result.flops += 2.0 * 6.0 * double(sm->coarse->rows()) * double(sample.coarse.rows()) *
                      double(sm->coarse->cols());
      two_levels.push_back(sm);
    }
  }
  const std::vector<ImageMatrix> fine_sample =
      sampleSimilarities(models, sample.fine, false, params, ctx);
  const std::vector<ImageMatrix> coarse_sample =
      sampleSimilarities(two_levels, sample.coarse, true, params, ctx);
  // Every (model, image) as one loop.
  std::vector<std::pair<int, int>> rows;
  std::vector<int> coarse_of(models.size(), -1);  // index in two_levels
  for (std::size_t k = 0, c = 0; k < models.size(); ++k) {
    StackedModel& sm = *models[k];
    const int n = static_cast<int>(sm.fine->rows());
    sm.bounds.fine.resize(static_cast<std::size_t>(n));
    sm.bounds.coarse.resize(sm.coarse ? static_cast<std::size_t>(n) : 0);
    if (sm.coarse) coarse_of[k] = static_cast<int>(c++);
    for (int m = 0; m < n; ++m) rows.emplace_back(static_cast<int>(k), m);
  }
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads)
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto [k, m] = rows[r];
    StackedModel& sm = *models[static_cast<std::size_t>(k)];
    const SimilarityParams &sim = sm.bounds.sim, &coarse_sim = sm.bounds.coarse_sim;
    const ImageMatrix& fine = fine_sample[static_cast<std::size_t>(k)];
    const float outlier_threshold = quartileOutlierThreshold(
        std::vector<float>(fine.row(m).data(), fine.row(m).data() + fine.cols()),
        params.outlier_iqr_factor);
    sm.bounds.fine[static_cast<std::size_t>(m)] = SimilarityBound(
        outlier_threshold, true, sim.lambda, sim.min_overlap, static_cast<int>(sm.fine->cols()));
    if (sm.coarse) {
      const ImageMatrix& coarse = coarse_sample[static_cast<std::size_t>(coarse_of[k])];
      std::vector<float> values(coarse.row(m).data(), coarse.row(m).data() + coarse.cols());
      const float coarse_threshold = selectQuantile(values, 1.f - params.candidate_fraction);
      sm.bounds.coarse[static_cast<std::size_t>(m)] =
          SimilarityBound(coarse_threshold, false, coarse_sim.lambda, coarse_sim.min_overlap,
                          static_cast<int>(sm.coarse->cols()));
    }
  }
}

/// Per model image, its scene images above the outlier bound, for every model of `models` in
/// one pass over all pairs (each model row is owned by one thread, see
/// forEachStackedOverlapSumsTile()): coarse to fine, only the coarse candidates are compared at
/// full resolution. Returns the operations of the products of all models.
double outlierPairs(std::vector<StackedModel>& models, const ImageMatrix& scene_fine,
                    const ImageMatrix* scene_coarse, bool coarse_to_fine,
                    const SimilarityParams& tiles, const ExecutionContext& ctx) {
  if (models.empty()) return 0.0;
  for (StackedModel& model : models) {
    const auto rows = static_cast<std::size_t>(model.fine->rows());
    model.per_row.assign(rows, {});
    model.fine_count.assign(rows, 0);
  }
  std::vector<const ImageMatrix*> left;
  for (const StackedModel& model : models)
    left.push_back(coarse_to_fine ? model.coarse : model.fine);
  if (coarse_to_fine) {
    const PreparedImages scene_prepared(scene_fine);
    std::vector<PreparedImages> model_prepared;
    model_prepared.reserve(models.size());
    for (const StackedModel& model : models) model_prepared.emplace_back(*model.fine);
    return forEachStackedOverlapSumsTile(
        left, *scene_coarse, tiles,
        [&](int k, int m0, int s0, const OverlapSums& tile) {
          StackedModel& model = models[static_cast<std::size_t>(k)];
          const ModelBounds& bounds = model.bounds;
          const int min_coarse = bounds.coarse_sim.min_overlap, min_fine = bounds.sim.min_overlap;
          float f[6];
          for (int i = 0; i < tile.rows(); ++i) {
            const int m = m0 + i;
            for (int j = 0; j < tile.cols(); ++j) {
              const float n = tile.n(i, j);
              const float r = correlationFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j),
                                                  tile.sp2(i, j), tile.sq2(i, j), min_coarse);
              if (!bounds.coarse[m].passes(n, r)) continue;
              const int s = s0 + j;
              ++model.fine_count[m];
              const float fine_r = fineCorrelation(model_prepared[static_cast<std::size_t>(k)], m,
                                                   scene_prepared, s, min_fine, f);
              if (!bounds.fine[m].passes(f[0], fine_r)) continue;
              model.per_row[m].push_back(
                  {m, s, similarityFromSums(f[0], f[1], f[2], f[3], f[4], f[5], bounds.sim)});
            }
          }
        },
        ctx);
  }
  return forEachStackedOverlapSumsTile(
      left, scene_fine, tiles,
      [&](int k, int m0, int s0, const OverlapSums& tile) {
        StackedModel& model = models[static_cast<std::size_t>(k)];
        const ModelBounds& bounds = model.bounds;
        const SimilarityParams& sim = bounds.sim;
        for (int i = 0; i < tile.rows(); ++i) {
          const int m = m0 + i;
          model.fine_count[m] += tile.cols();
          for (int j = 0; j < tile.cols(); ++j) {
            const float n = tile.n(i, j);
            const float r = correlationFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j),
                                                tile.sp2(i, j), tile.sq2(i, j), sim.min_overlap);
            if (!bounds.fine[m].passes(n, r)) continue;
            model.per_row[m].push_back(
                {m, s0 + j,
                 similarityFromSums(n, tile.sp(i, j), tile.sq(i, j), tile.spq(i, j), tile.sp2(i, j),
                                    tile.sq2(i, j), sim)});
          }
        }
      },
      ctx);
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

std::vector<CorrespondenceResult> findCorrespondencesStacked(
    const std::vector<ModelImageSet>& models, const ImageMatrix& scene_fine,
    const ImageMatrix* scene_coarse, const CorrespondenceParams& params,
    const ExecutionContext& ctx) {
  const auto t_all = Clock::now();
  std::vector<CorrespondenceResult> results(models.size());
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
    for (CorrespondenceResult& r : results) r.reason = "invalid correspondence parameters: " + why;
    return results;
  }
  const int num_scene = static_cast<int>(scene_fine.rows());
  // The models that compare coarse to fine and those that compare at full resolution only: one
  // stacked pass each.
  std::vector<StackedModel> coarse_to_fine, fine_only;
  for (int k = 0; k < static_cast<int>(models.size()); ++k) {
    const ModelImageSet& m = models[static_cast<std::size_t>(k)];
    CorrespondenceResult& r = results[static_cast<std::size_t>(k)];
    if (!m.fine || m.fine->rows() == 0 || num_scene == 0 || m.fine->cols() != scene_fine.cols()) {
      r.reason = "no model or scene spin images to compare";
      continue;
    }
    const bool two_levels = m.coarse && scene_coarse && params.candidate_fraction < 1.f;
    if (two_levels && (m.coarse->rows() != m.fine->rows() || scene_coarse->rows() != num_scene ||
                       m.coarse->cols() != scene_coarse->cols())) {
      r.reason = "coarse image matrices do not match the full-resolution ones";
      continue;
    }
    StackedModel sm;
    sm.index = k;
    sm.fine = m.fine;
    sm.coarse = two_levels ? m.coarse : nullptr;
    (two_levels ? coarse_to_fine : fine_only).push_back(std::move(sm));
  }
  if (coarse_to_fine.empty() && fine_only.empty()) return results;
  SceneSample sample;
  {
    const std::vector<int> rows = distributionSample(num_scene, params, ctx.seed);
    sample.fine = selectRows(scene_fine, rows);
    if (!coarse_to_fine.empty()) sample.coarse = selectRows(*scene_coarse, rows);
  }
  // The thresholds of all models, then the comparison, in stacked passes; the time is shared
  // out by the operations of each model's products.
  std::vector<StackedModel*> all;
  for (auto* set : {&coarse_to_fine, &fine_only})
    for (StackedModel& sm : *set) all.push_back(&sm);
  stackedBounds(all, sample, params, ctx, results);

  for (auto* set : {&coarse_to_fine, &fine_only}) {
    const bool two_levels = set == &coarse_to_fine;
    outlierPairs(*set, scene_fine, scene_coarse, two_levels, params.similarity, ctx);
    for (StackedModel& sm : *set) {
      CorrespondenceResult& r = results[static_cast<std::size_t>(sm.index)];
      const ImageMatrix& left = two_levels ? *sm.coarse : *sm.fine;
      const int bins = static_cast<int>(sm.fine->cols());
      double flops = 2.0 * 6.0 * double(left.rows()) * num_scene * double(left.cols());
      std::size_t compared = 0;
      for (std::size_t c : sm.fine_count) compared += c;
      if (two_levels) {
        r.coarse_pairs = std::size_t(sm.fine->rows()) * std::size_t(num_scene);
        flops += 12.0 * bins * double(compared);  // six dot products per candidate
      }
      r.flops += flops;
      r.fine_pairs = compared;
      for (const auto& list : sm.per_row) r.outliers += list.size();
      r.correspondences = strongestCorrespondences(sm.per_row, params);
      if (r.correspondences.empty())
        r.reason = "no model spin image has an outlier-similar scene image";
    }
  }
  const double seconds = secondsSince(t_all);
  double total_flops = 0.0;
  for (const CorrespondenceResult& r : results) total_flops += r.flops;
  for (CorrespondenceResult& r : results)
    r.seconds = total_flops > 0.0 ? seconds * r.flops / total_flops : 0.0;
  if (results.size() == 1) results[0].seconds = seconds;
  return results;
}

CorrespondenceResult findCorrespondences(const ImageMatrix& model_fine,
                                         const ImageMatrix& scene_fine,
                                         const ImageMatrix* model_coarse,
                                         const ImageMatrix* scene_coarse,
                                         const CorrespondenceParams& params,
                                         const ExecutionContext& ctx) {
  return findCorrespondencesStacked({ModelImageSet{&model_fine, model_coarse}}, scene_fine,
                                    scene_coarse, params, ctx)
      .front();
}

}  // namespace pcl_spinrec
