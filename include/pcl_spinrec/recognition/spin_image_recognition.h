#pragma once
/// \file spin_image_recognition.h
/// Spin-image object recognition as a pcl::Registration (paper §3.2, Fig. 3): the source is the
/// model's uniformly spaced samples with normals, the target the scene's; align() finds every
/// instance of the model in the scene and leaves the best one in getFinalTransformation()
/// (model -> scene). All instances: getInstances(). By default it does no ICP: chain PCL's
/// IterativeClosestPointWithNormals on the result (see examples/quick_start.cpp). With
/// setRefinement(true) it ends with the Recognizer's own last stage (refineInstances(): ICP from
/// the verified part, final inliers, the surface-continuation test, the final merge), so the
/// chain runs the code the Recognizer and the app run.
///
/// Spin images are computed here (all source points, a seeded `scene_image_fraction` of the
/// target points, bin size = the sampling interval d) unless given with setSourceFeatures() /
/// setTargetFeatures() (SpinImageMRR clouds in the order of the source / target points, made
/// with bin size d; NaN descriptors are skipped). d: setSamplingInterval(), or 0 (default) =
/// derived as PipelineParams documents, from the target's median point spacing and the source's
/// size. Both clouds must be sampled at about that spacing (FastMarchingResampler).
///
/// Bad input (empty or too small clouds, non-finite d, nothing matching) never throws: align()
/// returns with hasConverged() false and getReason() saying why.

#include <pcl/common/transforms.h>
#include <pcl/console/print.h>
#include <pcl/correspondence.h>
#include <pcl/point_cloud.h>
#include <pcl/registration/registration.h>

#include <Eigen/StdVector>
#include <cmath>
#include <string>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/point_types.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec {

/// One recognized instance of the model.
struct SpinImageInstance {
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< model -> scene
  float score = 0.f;  ///< verified fraction of the model samples (Eq. 2 spreading)
  int inliers = 0;    ///< verified (model point, scene point) pairs
  float rms = 0.f;    ///< RMS distance of those pairs (input units)
  pcl::Correspondences correspondences;  ///< the group it came from (query model, match scene)
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

template <typename PointSource, typename PointTarget, typename FeatureT = SpinImageMRR256>
class SpinImageRecognition : public pcl::Registration<PointSource, PointTarget, float> {
 public:
  using Base = pcl::Registration<PointSource, PointTarget, float>;
  using PointCloudSource = typename Base::PointCloudSource;
  using FeatureCloud = pcl::PointCloud<FeatureT>;
  using FeatureCloudConstPtr = typename FeatureCloud::ConstPtr;
  using Instances = std::vector<SpinImageInstance, Eigen::aligned_allocator<SpinImageInstance>>;
  using Ptr = pcl::shared_ptr<SpinImageRecognition<PointSource, PointTarget, FeatureT>>;

  SpinImageRecognition() { this->reg_name_ = "SpinImageRecognition"; }

  /// d (input units, > 0), or 0 to derive it (see the file comment).
  void setSamplingInterval(float d) { params_.sampling_interval = d; }
  float getSamplingInterval() const { return used_interval_; }
  /// Precomputed spin images of the source (model) / target (scene) points; nullptr = compute.
  void setSourceFeatures(const FeatureCloudConstPtr& f) { source_features_ = f; }
  void setTargetFeatures(const FeatureCloudConstPtr& f) { target_features_ = f; }
  /// true (default) when the precomputed features hold the Haar MRR (SpinImageMRR's default).
  void setFeaturesMRRLayout(bool mrr) { features_mrr_ = mrr; }
  /// Every parameter of the chain (spin images, correspondences, grouping, verification).
  void setParams(const PipelineParams& params) { params_ = params; }
  const PipelineParams& getParams() const { return params_; }
  /// OpenMP threads of every stage (0 = all cores); the result does not depend on it.
  void setNumberOfThreads(int n) { context_.num_threads = n; }
  int getNumberOfThreads() const { return context_.num_threads; }
  /// Seed of every random choice (same seed, same result).
  void setSeed(std::uint64_t seed) { context_.seed = seed; }
  std::uint64_t getSeed() const { return context_.seed; }

  /// Refinement after the matching (see the file comment); `rp`'s lengths 0 = derived from d
  /// (resolvedRefineParams()). Off by default.
  void setRefinement(bool on, const RefineParams& rp = RefineParams()) {
    refine_ = on;
    refine_params_ = rp;
  }
  /// The instances of the last align() after refinement, best first (empty when it is off).
  const std::vector<RefinedInstance>& getRefinedInstances() const { return refined_; }

  /// All instances of the last align(), best first: the verified poses, or with refinement
  /// the refined ones (score: verification's; inliers and rms: the final inliers').
  const Instances& getInstances() const { return instances_; }
  /// Counts and stage times of the last align().
  const RecognitionResult& getRecognitionResult() const { return result_; }
  /// Why the last align() found nothing, or failed.
  const std::string& getReason() const { return reason_; }

 protected:
  void computeTransformation(PointCloudSource& output, const Eigen::Matrix4f& guess) override {
    instances_.clear();
    refined_.clear();
    result_ = RecognitionResult();
    reason_.clear();
    this->converged_ = false;
    this->final_transformation_ = guess;
    run();
    if (!instances_.empty()) {
      this->final_transformation_ = instances_.front().T_scene_model;
      this->transformation_ = this->final_transformation_;
      this->converged_ = true;
    } else if (!reason_.empty()) {
      PCL_DEBUG("[pcl_spinrec::%s] no instance: %s\n", this->reg_name_.c_str(), reason_.c_str());
    }
    pcl::transformPointCloudWithNormals(*this->input_, output, this->final_transformation_);
  }

 private:
  // Points and normals of a cloud of the source or the target type.
  template <typename PointT>
  static OrientedPoints toOriented(const pcl::PointCloud<PointT>& cloud) {
    OrientedPoints out;
    out.points.reserve(cloud.size());
    out.normals.reserve(cloud.size());
    for (const auto& p : cloud) {
      out.points.push_back(p.getVector3fMap());
      out.normals.push_back(Eigen::Vector3f(p.normal_x, p.normal_y, p.normal_z));
    }
    return out;
  }

  bool fail(const std::string& why) {
    reason_ = why;
    PCL_ERROR("[pcl_spinrec::%s] %s\n", this->reg_name_.c_str(), why.c_str());
    return false;
  }

  /// Images of the given (precomputed) features or of `indices` of `samples`.
  bool images(const OrientedPoints& samples, const FeatureCloudConstPtr& features,
              const std::vector<int>& indices, float d, ImageMatrix& fine, ImageMatrix& coarse,
              std::vector<int>& rows, const char* what) {
    std::string why;
    if (features) {
      if (features->size() != samples.size())
        return fail(std::string("the ") + what + " features (" + std::to_string(features->size()) +
                    ") do not match its points (" + std::to_string(samples.size()) + ")");
      if (features->empty()) return true;
      int width = 1;
      while (width * width < kBins) width *= 2;
      if (width * width != kBins) return fail("the descriptor is not a square power-of-two image");
      if (!comparisonImages(features->front().histogram, features->size(), width, features_mrr_,
                            params_.coarse_level, params_.max_planar_fraction, fine, coarse, rows,
                            &why))
        return fail(std::string(what) + " features: " + why);
      return true;
    }
    if (!computeSampleImages(samples, indices, params_, d, fine, coarse, rows, &why, context_))
      return fail(std::string(what) + " spin images: " + why);
    return true;
  }

  void run() {
    std::string why;
    if (!params_.validate(&why) || !context_.validate(&why)) {
      fail("invalid parameters: " + why);
      return;
    }
    const OrientedPoints model = toOriented(*this->input_);
    const OrientedPoints scene = toOriented(*this->target_);
    if (model.size() < 3 || scene.size() < 3) {
      fail(model.size() < 3 ? "the source (model) has fewer than 3 points"
                            : "the target (scene) has fewer than 3 points");
      return;
    }
    // d, the grid-extent and memory guards: the one place the chain resolves them.
    const ExecutionContext& ctx = context_;
    const SurfaceRef model_ref{nullptr, &model.points, &model.normals};
    const SurfaceRef scene_ref{nullptr, &scene.points, &scene.normals};
    const ResolvedParameters resolved =
        resolveParameters(model_ref, scene_ref, model.points, scene.points, params_, ctx);
    used_interval_ = resolved.d;
    if (!resolved.ok) {
      fail(resolved.reason);
      return;
    }
    const float d = resolved.d;
    std::vector<int> model_indices(model.size());
    for (std::size_t i = 0; i < model.size(); ++i) model_indices[i] = static_cast<int>(i);
    std::vector<int> scene_indices = sceneImageIndices(scene.size(), params_, ctx);
    PreparedModel::Level model_level;
    PreparedScene prepared_scene;
    prepared_scene.d = d;
    if (!images(model, source_features_, model_indices, d, model_level.fine, model_level.coarse,
                model_level.image_points, "source") ||
        !images(scene, target_features_, scene_indices, d, prepared_scene.fine,
                prepared_scene.coarse, prepared_scene.image_points, "target"))
      return;
    if (model_level.image_points.empty() || prepared_scene.image_points.empty()) {
      reason_ = model_level.image_points.empty() ? "no model point has a usable spin image"
                                                 : "no scene point has a usable spin image";
      return;
    }
    model_level.samples.points = model.points;
    model_level.samples.normals = model.normals;
    prepared_scene.samples.points = scene.points;
    prepared_scene.samples.normals = scene.normals;
    result_ = matchModel(model_level, prepared_scene, resolved.pipeline, ctx);
    reason_ = result_.reason;
    for (const auto& r : result_.instances) instances_.push_back(instanceOf(r));
    if (refine_ && !result_.instances.empty()) refine(model, scene, d, ctx);
  }

  static SpinImageInstance instanceOf(const RecognizedInstance& r) {
    SpinImageInstance inst;
    inst.T_scene_model = r.T_scene_model;
    inst.score = r.score;
    inst.inliers = r.inliers;
    inst.rms = r.rms;
    for (const auto& c : r.correspondences)
      inst.correspondences.emplace_back(c.model, c.scene, -c.similarity);
    return inst;
  }

  /// refineInstances() on the verified instances; instances_ become the refined ones (each with
  /// the correspondences of the verified instance it came from).
  void refine(const OrientedPoints& model, const OrientedPoints& scene, float d,
              const ExecutionContext& ctx) {
    PreparedModel prepared;
    prepared.d = d;
    measureModelExtent(model.points, prepared);
    bool cancelled = false;
    refined_ =
        refineInstances(prepared, model, scene, result_, resolvedRefineParams(refine_params_, d),
                        refinePoseICP, ctx, &cancelled);
    instances_.clear();
    if (cancelled) {
      refined_.clear();
      fail(cancelledReason());
      return;
    }
    for (const RefinedInstance& r : refined_) {
      SpinImageInstance inst;
      for (const auto& verified : result_.instances)
        if (verified.T_scene_model == r.T_before_icp) {
          inst = instanceOf(verified);
          break;
        }
      inst.T_scene_model = r.T_scene_model;
      inst.score = r.score;
      inst.inliers = r.inliers;
      inst.rms = r.rms;
      instances_.push_back(std::move(inst));
    }
    if (instances_.empty())
      reason_ = "no verified instance passed refinement (the surface-continuation test)";
  }

  static constexpr int kBins = static_cast<int>(sizeof(FeatureT::histogram) / sizeof(float));
  PipelineParams params_;
  ExecutionContext context_;  ///< threads and seed of the run
  FeatureCloudConstPtr source_features_, target_features_;
  bool features_mrr_ = true;
  bool refine_ = false;
  RefineParams refine_params_;
  std::vector<RefinedInstance> refined_;
  float used_interval_ = 0.f;
  Instances instances_;
  RecognitionResult result_;
  std::string reason_;
};

}  // namespace pcl_spinrec
