#pragma once
/// \file correspondences.h
/// Point correspondences from spin images (paper §3.2, Fig. 2; §4.4 coarse to fine).
/// std + Eigen only.

#include <cstdint>
#include <string>
#include <vector>

#include "pcl_spinrec/core/similarity.h"

namespace pcl_spinrec {

struct CorrespondenceParams {
  SimilarityParams similarity;  ///< λ, minimum overlap, tiles
  bool auto_lambda = true;      ///< λ = half the median overlap of the model's images (J&H)
  /// §4.4: after comparing coarse (Haar level-L) images, the fraction of scene images kept per
  /// model image as candidates for the full-resolution comparison (paper: 20%). 1 = all.
  float candidate_fraction = 0.2f;
  /// Scene images drawn (seeded) to estimate, per model image, the quartiles of its
  /// full-resolution similarities to the scene and its coarse candidate threshold.
  int distribution_sample = 2048;
  float outlier_iqr_factor = 3.f;  ///< Fig. 2: outliers are C > Q3 + factor·(Q3 − Q1)
  /// Keep C >= this × the largest C over all correspondences (J&H's filter, with ½; 0 = off).
  /// Off by default: the largest C belongs to whatever the scene has most of (a model's flat
  /// face against a large plane of the scan), not to the object, and a fraction of it can
  /// remove every true pair.
  float relative_similarity = 0.f;
  /// Keep at most this many correspondences (0 = all). Grouping is quadratic (4000: 128 MB of
  /// pair matrices).
  int max_correspondences = 4000;
  /// How the cap chooses: the strongest overall fill 1 − share of it, then the rest is taken
  /// by rank within each model image's outliers (every model image's best scene match before
  /// any second best, strongest first within a rank; a fraction in [0, 1]). The strongest alone
  /// fill the cap with the few model images that match the scene's large structures, and an
  /// object seen from a side that has few distinctive images gets none. By rank alone (1, the
  /// default), every model image gets its best matches in before any gets a fourth: more true
  /// pairs of every object, and more wrong hypotheses for verification to reject.
  float rank_balanced_share = 1.f;

  bool validate(std::string* why = nullptr) const;
};

/// A model point and a scene point whose images are similar (indices are rows of the image
/// matrices given to findCorrespondences()).
struct SimilarityCorrespondence {
  int model = -1;
  int scene = -1;
  float similarity = 0.f;  ///< C of the full-resolution images
};

struct CorrespondenceResult {
  std::vector<SimilarityCorrespondence> correspondences;  ///< sorted by similarity, best first
  float lambda = 0.f;                                     ///< λ actually used
  float coarse_lambda = 0.f;     ///< λ of the coarse comparison (0 without one)
  std::size_t coarse_pairs = 0;  ///< pairs compared with coarse images
  std::size_t fine_pairs = 0;    ///< pairs compared at full resolution
  std::size_t outliers = 0;      ///< pairs above their model image's quartile threshold
  double flops = 0.0;            ///< floating-point operations in the matrix products
  /// Wall time of the comparison (s). Of a stacked one (findCorrespondencesStacked()): this
  /// model's share of the whole comparison's time, by its products' operations (`flops`).
  double seconds = 0.0;
  std::string reason;  ///< why nothing came out, when nothing did
};

/// For each model image, the scene images whose similarity is an extreme outlier of that model
/// image's similarity histogram (Fig. 2), then the ones within `relative_similarity` of the best
/// overall, at most `max_correspondences` of them (chosen as `rank_balanced_share` says). With
/// coarse matrices given (same rows as the fine ones; e.g. the level-2 Haar approximations), only
/// the best `candidate_fraction` of scene images by coarse similarity are compared at full
/// resolution (§4.4). Deterministic for a seed (ctx.seed: the distribution sample and λ),
/// whatever the thread count (ctx.num_threads).
CorrespondenceResult findCorrespondences(const ImageMatrix& model_fine,
                                         const ImageMatrix& scene_fine,
                                         const ImageMatrix* model_coarse,
                                         const ImageMatrix* scene_coarse,
                                         const CorrespondenceParams& params,
                                         const ExecutionContext& ctx = ExecutionContext());

/// One model's images for findCorrespondencesStacked() (not owned).
struct ModelImageSet {
  const ImageMatrix* fine = nullptr;
  const ImageMatrix* coarse = nullptr;  ///< null: compared at full resolution only
};

/// findCorrespondences() for several models against one scene in one pass (a parts list: every
/// model whose scene preparation is this one). Each model keeps what is its own: λ, the
/// quartile outlier test of each of its images, the coarse candidates, the cap on its
/// correspondences; the scene side (its distribution sample, its prepared images) is built once,
/// and the products of all models' images with the scene's run as one work list
/// (forEachStackedOverlapSumsTile()). result[k] is exactly findCorrespondences(*models[k].fine,
/// scene_fine, models[k].coarse, scene_coarse, params, ctx), `seconds` aside.
std::vector<CorrespondenceResult> findCorrespondencesStacked(
    const std::vector<ModelImageSet>& models, const ImageMatrix& scene_fine,
    const ImageMatrix* scene_coarse, const CorrespondenceParams& params,
    const ExecutionContext& ctx = ExecutionContext());

/// Quartile outlier threshold of a sample: Q3 + factor·(Q3 − Q1) over its finite values
/// (+inf when fewer than 4 are finite). Quartiles by linear interpolation between order
/// statistics.
float quartileOutlierThreshold(std::vector<float> values, float factor);

}  // namespace pcl_spinrec
