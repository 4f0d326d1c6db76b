#pragma once
/// \file spin_image_consistency_grouping.h
/// Johnson & Hebert's geometric-consistency grouping in spin-map coordinates (paper §3.2) as a
/// pcl::CorrespondenceGrouping, interchangeable with pcl::GeometricConsistencyGrouping: give the
/// model cloud (setInputCloud), the scene cloud (setSceneCloud), their normals and the
/// model-scene correspondences (index_query = model, index_match = scene), then cluster() or
/// recognize(). The algorithm is the core's groupCorrespondences() (core/grouping.h).

#include <pcl/correspondence.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/recognition/cg/correspondence_grouping.h>

#include <Eigen/StdVector>
#include <string>
#include <vector>

#include "pcl_spinrec/core/grouping.h"

namespace pcl_spinrec {

template <typename PointModelT, typename PointSceneT>
class SpinImageConsistencyGrouping : public pcl::CorrespondenceGrouping<PointModelT, PointSceneT> {
 public:
  using NormalCloudConstPtr = pcl::PointCloud<pcl::Normal>::ConstPtr;
  using Transformations = std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>>;

  SpinImageConsistencyGrouping() = default;

  /// Unit normals of the model and scene clouds (same sizes as the clouds).
  void setModelNormals(const NormalCloudConstPtr& normals) { model_normals_ = normals; }
  void setSceneNormals(const NormalCloudConstPtr& normals) { scene_normals_ = normals; }
  /// Sampling interval d of the clouds (input units, > 0): the default γ of the distance
  /// weighting is 4 d.
  void setResolution(float d) { params_.resolution = d; }
  /// T_gc (dimensionless, default 0.25).
  void setConsistencyThreshold(float t) { params_.consistency_threshold = t; }
  /// Correspondences consistent with fewer than this fraction of the others are dropped.
  void setMinConsistentFraction(float f) { params_.min_consistent_fraction = f; }
  /// Groups need at least this many correspondences (>= 3).
  void setMinGroupSize(int n) { params_.min_group_size = n; }
  void setParams(const GroupingParams& params) { params_ = params; }
  const GroupingParams& getParams() const { return params_; }
  /// OpenMP threads of the grouping (0 = all cores); the groups do not depend on it.
  void setNumberOfThreads(int threads) { context_.num_threads = threads; }
  int getNumberOfThreads() const { return context_.num_threads; }

  /// Clusters and their least-squares poses (model -> scene), largest group first. False (with
  /// PCL_ERROR) on missing or inconsistent input; true with no groups when none is consistent
  /// (getReason() says why).
  bool recognize(Transformations& transformations) {
    std::vector<pcl::Correspondences> clustered;
    return recognize(transformations, clustered);
  }
  bool recognize(Transformations& transformations,
                 std::vector<pcl::Correspondences>& clustered_corrs) {
    transformations.clear();
    clustered_corrs.clear();
    this->corr_group_scale_.clear();
    if (!this->initCompute()) return false;
    const bool ok = run(clustered_corrs, &transformations);
    this->deinitCompute();
    return ok;
  }
  /// Why the last run gave no group.
  const std::string& getReason() const { return reason_; }
  /// Per cluster of the last run, the RMS residual (input units) of its correspondences under
  /// its pose. (getCharacteristicScales() keeps PCL's meaning, the model / scene scale of each
  /// cluster: 1, the grouping being rigid.)
  const std::vector<double>& getRmsErrors() const { return rms_; }

 protected:
  void clusterCorrespondences(std::vector<pcl::Correspondences>& clustered_corrs) override {
    run(clustered_corrs, nullptr);
  }

 private:
  bool run(std::vector<pcl::Correspondences>& clustered, Transformations* transformations) {
    reason_.clear();
    rms_.clear();
    const auto& model = *this->input_;
    const auto& scene = *this->scene_;
    if (!model_normals_ || !scene_normals_ || model_normals_->size() != model.size() ||
        scene_normals_->size() != scene.size()) {
      reason_ = "model and scene normals must be set and match their clouds in size";
      PCL_ERROR("[pcl_spinrec::SpinImageConsistencyGrouping] %s\n", reason_.c_str());
      return false;
    }
    std::string why;
    if (!params_.validate(&why)) {
      reason_ = "invalid parameters: " + why;
      PCL_ERROR("[pcl_spinrec::SpinImageConsistencyGrouping] %s\n", reason_.c_str());
      return false;
    }
    OrientedPoints m, s;
    for (std::size_t i = 0; i < model.size(); ++i) {
      m.points.push_back(model[i].getVector3fMap());
      m.normals.push_back((*model_normals_)[i].getNormalVector3fMap());
    }
    for (std::size_t i = 0; i < scene.size(); ++i) {
      s.points.push_back(scene[i].getVector3fMap());
      s.normals.push_back((*scene_normals_)[i].getNormalVector3fMap());
    }
    std::vector<SimilarityCorrespondence> corrs;
    const auto& input = *this->model_scene_corrs_;
    for (const auto& c : input) {
      if (c.index_query < 0 || static_cast<std::size_t>(c.index_query) >= model.size() ||
          c.index_match < 0 || static_cast<std::size_t>(c.index_match) >= scene.size()) {
        reason_ = "a correspondence indexes a point outside the model or scene cloud";
        PCL_ERROR("[pcl_spinrec::SpinImageConsistencyGrouping] %s\n", reason_.c_str());
        return false;
      }
      // PCL's distance is a dissimilarity; the core orders by similarity (higher is better).
      corrs.push_back({static_cast<int>(c.index_query), c.index_match, -c.distance});
    }
    const GroupingResult groups = groupCorrespondences(corrs, m, s, params_, context_);
    reason_ = groups.reason;
    for (const auto& g : groups.groups) {
      pcl::Correspondences cluster;
      for (int k : g.members) cluster.push_back(input[static_cast<std::size_t>(k)]);
      clustered.push_back(std::move(cluster));
      if (transformations) transformations->push_back(g.T_scene_model);
      this->corr_group_scale_.push_back(1.0);  // model / scene scale: a rigid pose
      rms_.push_back(g.rms);
    }
    return true;
  }

  GroupingParams params_;
  ExecutionContext context_;
  NormalCloudConstPtr model_normals_, scene_normals_;
  std::string reason_;
  std::vector<double> rms_;
};

}  // namespace pcl_spinrec
