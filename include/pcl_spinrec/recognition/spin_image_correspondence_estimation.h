#pragma once
/// \file spin_image_correspondence_estimation.h
/// Model-scene point correspondences from spin images (paper §3.2, Fig. 2, §4.4 coarse to fine):
/// give the model's and the scene's SpinImageMRR clouds, get pcl::Correspondences with
/// index_query = model point, index_match = scene point, the input order of both clouds.
///
/// The algorithm is the core's findCorrespondences() (core/correspondences.h): Johnson &
/// Hebert's similarity C = atanh(R)² − λ/(N − 3) for all pairs as blocked matrix products, the
/// level-L Haar approximations compared first and the best `candidate_fraction` of scene images
/// per model image compared at full resolution, then per model image the scene images whose C is
/// an extreme outlier of its similarity histogram (above Q3 + 3 IQR), then those within
/// `relative_similarity` of the best C.
///
/// Correspondence::distance is −C (PCL sorts and rejects by distance, smaller is better), so
/// SpinImageConsistencyGrouping and PCL's rejectors read it the right way round.
///
/// Unlike pcl::registration::CorrespondenceEstimation, this class does not search the target
/// with a k-d tree (a nearest neighbour in 256-D is not what spin-image matching asks for), so
/// it does not derive from CorrespondenceEstimationBase; the method names are PCL's.

#include <pcl/console/print.h>
#include <pcl/correspondence.h>
#include <pcl/point_cloud.h>

#include <string>
#include <vector>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/point_types.h"

namespace pcl_spinrec {

template <typename FeatureT = SpinImageMRR256>
class SpinImageCorrespondenceEstimation {
 public:
  using FeatureCloud = pcl::PointCloud<FeatureT>;
  using FeatureCloudConstPtr = typename FeatureCloud::ConstPtr;
  static constexpr int kBins = static_cast<int>(sizeof(FeatureT::histogram) / sizeof(float));

  SpinImageCorrespondenceEstimation() = default;

  /// Spin images of the model points (all of them, J&H).
  void setInputSource(const FeatureCloudConstPtr& model) { model_ = model; }
  /// Spin images of the scene points (a random fraction of them is enough, paper §3.2).
  void setInputTarget(const FeatureCloudConstPtr& scene) { scene_ = scene; }
  const FeatureCloudConstPtr& getInputSource() const { return model_; }
  const FeatureCloudConstPtr& getInputTarget() const { return scene_; }

  /// true (default): `histogram` holds the Haar MRR, as SpinImageMRR writes it by default;
  /// false: plain row-major images (SpinImageMRR::setStoreMRR(false)).
  void setMRRLayout(bool mrr) { mrr_ = mrr; }
  /// Haar level L of the coarse comparison (default 2; 0 = compare every pair at full size).
  void setCoarseLevel(int level) { coarse_level_ = level; }
  /// Fraction of scene images kept per model image after the coarse comparison (default 0.2).
  void setCandidateFraction(float f) { params_.candidate_fraction = f; }
  /// λ of the similarity; 0 (default) = half the median overlap of the model's images.
  /// Negative or non-finite values are refused by determineCorrespondences().
  void setLambda(float lambda) {
    params_.similarity.lambda = lambda;
    params_.auto_lambda = lambda == 0.f;
  }
  /// Keep correspondences with C ≥ this × the best C (default 0.5).
  void setRelativeSimilarity(float f) { params_.relative_similarity = f; }
  /// Quartile outlier factor of Fig. 2 (default 3).
  void setOutlierFactor(float f) { params_.outlier_iqr_factor = f; }
  /// At most this many correspondences, best first (default 2000; 0 = all).
  void setMaxCorrespondences(int n) { params_.max_correspondences = n; }
  /// Images with more than this fraction of their weight in the three rows around β = 0 (points
  /// in a plane) are not matched (default 0.95; 1 = match all). See PipelineParams.
  void setMaxPlanarFraction(float f) { max_planar_fraction_ = f; }
  /// OpenMP threads of the comparison (0 = all cores); the correspondences do not depend on it.
  void setNumberOfThreads(int n) { context_.num_threads = n; }
  int getNumberOfThreads() const { return context_.num_threads; }
  /// Seed of the random choices (λ's pairs, the distribution sample).
  void setSeed(std::uint64_t seed) { context_.seed = seed; }
  std::uint64_t getSeed() const { return context_.seed; }
  void setParams(const CorrespondenceParams& params) { params_ = params; }
  const CorrespondenceParams& getParams() const { return params_; }

  /// Fills `correspondences` (best first). False with PCL_ERROR on missing input or bad
  /// parameters; true and empty when nothing matches (getReason() says why). Descriptors with
  /// NaN (points SpinImageMRR could not describe) are skipped.
  bool determineCorrespondences(pcl::Correspondences& correspondences) {
    correspondences.clear();
    stats_ = CorrespondenceResult();
    reason_.clear();
    if (!model_ || !scene_)
      return fail("set the model (setInputSource) and scene (setInputTarget)");
    std::string why;
    if (!params_.validate(&why) || !context_.validate(&why))
      return fail("invalid parameters: " + why);
    if (model_->empty() || scene_->empty()) {
      reason_ = model_->empty() ? "the model has no spin image" : "the scene has no spin image";
      return true;
    }
    int width = 1;
    while (width * width < kBins) width *= 2;
    if (width * width != kBins) return fail("the descriptor is not a square power-of-two image");
    ImageMatrix mf, mc, sf, sc;
    std::vector<int> mrows, srows;
    if (!comparisonImages(model_->front().histogram, model_->size(), width, mrr_, coarse_level_,
                          max_planar_fraction_, mf, mc, mrows, &why, context_.num_threads) ||
        !comparisonImages(scene_->front().histogram, scene_->size(), width, mrr_, coarse_level_,
                          max_planar_fraction_, sf, sc, srows, &why, context_.num_threads))
      return fail(why);
    if (mrows.empty() || srows.empty()) {
      reason_ = mrows.empty() ? "no model spin image is usable (all NaN, empty or flat)"
                              : "no scene spin image is usable (all NaN, empty or flat)";
      return true;
    }
    const bool coarse = coarse_level_ > 0;
    stats_ = findCorrespondences(mf, sf, coarse ? &mc : nullptr, coarse ? &sc : nullptr, params_,
                                 context_);
    reason_ = stats_.reason;
    correspondences.reserve(stats_.correspondences.size());
    for (const auto& c : stats_.correspondences)
      correspondences.emplace_back(mrows[static_cast<std::size_t>(c.model)],
                                   srows[static_cast<std::size_t>(c.scene)], -c.similarity);
    return true;
  }

  /// λ, pair counts, FLOPs and outlier count of the last run.
  const CorrespondenceResult& getStatistics() const { return stats_; }
  /// Why the last run gave no correspondence (or failed).
  const std::string& getReason() const { return reason_; }

 private:
  bool fail(const std::string& why) {
    reason_ = why;
    PCL_ERROR("[pcl_spinrec::SpinImageCorrespondenceEstimation] %s\n", why.c_str());
    return false;
  }

  FeatureCloudConstPtr model_, scene_;
  CorrespondenceParams params_;
  ExecutionContext context_;  ///< threads and seed
  bool mrr_ = true;
  int coarse_level_ = 2;
  float max_planar_fraction_ = 0.95f;
  CorrespondenceResult stats_;
  std::string reason_;
};

}  // namespace pcl_spinrec
