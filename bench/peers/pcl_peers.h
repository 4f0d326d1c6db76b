#pragma once
/// \file pcl_peers.h
/// The pipelines a PCL user would pick instead of ours, as PCL's tutorials build them, with the
/// tutorials' parameters scaled to the data's resolution (issue 9). Header-only, so that the
/// benchmark harness and the tests share one copy.
///
///  - correspondence_grouping.cpp: NormalEstimationOMP (k = 10) -> UniformSampling keypoints ->
///    SHOTEstimationOMP -> KdTreeFLANN<SHOT352> matching (squared distance < 0.25) -> BOARD
///    reference frames + Hough3DGrouping, or GeometricConsistencyGrouping. Parameters in units of
///    the model's resolution as the tutorial documents them (pcl_notes.md §4.1): model_ss 7.5,
///    scene_ss 20, rf_rad 10, descr_rad 15, cg_size 10, cg_thresh 5.
///  - alignment_prerejective.rst: VoxelGrid (leaf) -> scene normals NormalEstimationOMP
///    (r = leaf, full scene as search surface) -> FPFHEstimationOMP (r = 5 leaf) ->
///    SampleConsensusPrerejective (50000 iterations, 3 samples, randomness 5, similarity 0.95,
///    max correspondence distance 2.5 leaf, inlier fraction 0.25). The tutorial's leaf is 5 mm on
///    chef.pcd; scaled by (data resolution / chef resolution).
#include <pcl/correspondence.h>
#include <pcl/features/board.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/shot_omp.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/recognition/cg/geometric_consistency.h>
#include <pcl/recognition/cg/hough_3d.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/recognition/impl/cg/geometric_consistency.hpp>  // not instantiated for PointNormal
#include <pcl/recognition/impl/cg/hough_3d.hpp>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace pcl_spinrec::peers {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

/// One pose a peer reports (model -> scene) and the correspondences or inliers behind it.
struct PeerInstance {
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();
  int support = 0;
};

struct PeerResult {
  std::vector<PeerInstance> instances;
  double seconds = 0.0;  ///< wall time of everything the peer does (normals included)
  std::vector<std::pair<std::string, double>> stages;
  std::vector<std::pair<std::string, double>> counts;
  std::vector<std::pair<std::string, double>> parameters;  ///< as used (input units)
};

/// Mean distance of each finite point to its nearest other point (the tutorial's
/// computeCloudResolution); 0 when there are fewer than 2 points.
inline double cloudResolution(const Cloud::ConstPtr& cloud) {
  pcl::KdTreeFLANN<pcl::PointNormal> tree;
  tree.setInputCloud(cloud);
  std::vector<int> k(2);
  std::vector<float> d2(2);
  double sum = 0.0;
  int n = 0;
  for (const auto& p : *cloud) {
    if (!std::isfinite(p.x)) continue;
    if (tree.nearestKSearch(p, 2, k, d2) == 2) {
      sum += std::sqrt(d2[1]);
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

/// Flips each normal of `cloud` that disagrees with the normal of the corresponding point of
/// `reference` (oriented normals of the same surface, e.g. toward the scanner): PCL's
/// viewpoint rule needs a sensor position, which many files (PLY scans) do not carry. Points
/// correspond by index when both clouds have the same size, else by nearest neighbour.
inline void orientLike(Cloud& cloud, const Cloud::ConstPtr& reference) {
  if (!reference || reference->empty()) return;
  auto flip = [](pcl::PointNormal& p, const pcl::PointNormal& ref) {
    if (std::isfinite(p.normal_x) && p.getNormalVector3fMap().dot(ref.getNormalVector3fMap()) < 0.f)
      p.getNormalVector3fMap() *= -1.f;
  };
  if (reference->size() == cloud.size()) {
    for (std::size_t i = 0; i < cloud.size(); ++i) flip(cloud[i], (*reference)[i]);
    return;
  }
  pcl::KdTreeFLANN<pcl::PointNormal> tree;
  tree.setInputCloud(reference);
  std::vector<int> k(1);
  std::vector<float> d2(1);
  for (auto& p : cloud)
    if (std::isfinite(p.x) && tree.nearestKSearch(p, 1, k, d2) == 1) flip(p, (*reference)[k[0]]);
}

namespace detail {
using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace detail

/// The correspondence-grouping tutorial's parameters (metres, for its data, milk.pcd) and the
/// resolution they were chosen for: every length is scaled by resolution / tutorial_resolution.
struct CgParams {
  double model_ss = 0.01, scene_ss = 0.03, rf_rad = 0.015, descr_rad = 0.02, cg_size = 0.01;
  double cg_thresh = 5.0;
  int normal_k = 10;
  double tutorial_resolution = 0.0;  ///< cloudResolution(milk.pcd); 0 = no scaling
  float match_max_sq_dist = 0.25f;   ///< SHOT matches kept below this squared distance
};

/// correspondence_grouping.cpp on `model` (normals given, outward) and `scene` (normals
/// recomputed as the tutorial does, k = 10, toward `viewpoint`, then like `scene_oriented` when
/// given: see orientLike()). `resolution`: the model's (cloudResolution()); the tutorial's
/// lengths are multiplied by resolution / cp.tutorial_resolution. `hough` selects
/// Hough3DGrouping, otherwise GeometricConsistencyGrouping.
inline PeerResult correspondenceGrouping(const Cloud::ConstPtr& model, const Cloud::ConstPtr& scene,
                                         const Eigen::Vector3f& viewpoint, double resolution,
                                         bool hough, int threads, const CgParams& cp = {},
                                         const Cloud::ConstPtr& scene_oriented = nullptr) {
  using namespace detail;
  PeerResult out;
  const auto t_all = Clock::now();
  const double r = cp.tutorial_resolution > 0.0 ? resolution / cp.tutorial_resolution : 1.0;
  out.parameters = {{"resolution", resolution},      {"scale", r},
                    {"normal_k", cp.normal_k},       {"model_ss", cp.model_ss * r},
                    {"scene_ss", cp.scene_ss * r},   {"rf_rad", cp.rf_rad * r},
                    {"descr_rad", cp.descr_rad * r}, {"cg_size", cp.cg_size * r},
                    {"cg_thresh", cp.cg_thresh},     {"match_max_sq_dist", cp.match_max_sq_dist}};
  auto t0 = Clock::now();
  Cloud::Ptr scene_n(new Cloud(*scene));
  pcl::NormalEstimationOMP<pcl::PointNormal, pcl::PointNormal> ne;
  ne.setNumberOfThreads(threads);
  ne.setKSearch(cp.normal_k);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  ne.setInputCloud(scene);
  ne.compute(*scene_n);
  orientLike(*scene_n, scene_oriented);
  out.stages.push_back({"normals", since(t0)});

  t0 = Clock::now();
  Cloud::Ptr model_kp(new Cloud), scene_kp(new Cloud);
  pcl::UniformSampling<pcl::PointNormal> us;
  us.setInputCloud(model);
  us.setRadiusSearch(cp.model_ss * r);
  us.filter(*model_kp);
  us.setInputCloud(scene_n);
  us.setRadiusSearch(cp.scene_ss * r);
  us.filter(*scene_kp);
  out.stages.push_back({"keypoints", since(t0)});
  out.counts.push_back({"model_keypoints", static_cast<double>(model_kp->size())});
  out.counts.push_back({"scene_keypoints", static_cast<double>(scene_kp->size())});

  t0 = Clock::now();
  using Shots = pcl::PointCloud<pcl::SHOT352>;
  Shots::Ptr model_d(new Shots), scene_d(new Shots);
  pcl::SHOTEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::SHOT352> shot;
  shot.setNumberOfThreads(threads);
  shot.setRadiusSearch(cp.descr_rad * r);
  shot.setInputCloud(model_kp);
  shot.setInputNormals(model);
  shot.setSearchSurface(model);
  shot.compute(*model_d);
  shot.setInputCloud(scene_kp);
  shot.setInputNormals(scene_n);
  shot.setSearchSurface(scene_n);
  shot.compute(*scene_d);
  out.stages.push_back({"shot", since(t0)});

  t0 = Clock::now();
  pcl::CorrespondencesPtr corrs(new pcl::Correspondences);
  if (!model_d->empty()) {
    pcl::KdTreeFLANN<pcl::SHOT352> match;
    match.setInputCloud(model_d);
    std::vector<int> k(1);
    std::vector<float> d2(1);
    for (std::size_t i = 0; i < scene_d->size(); ++i) {
      if (!std::isfinite(scene_d->at(i).descriptor[0])) continue;
      if (match.nearestKSearch(scene_d->at(i), 1, k, d2) == 1 && d2[0] < cp.match_max_sq_dist)
        corrs->push_back(pcl::Correspondence(k[0], static_cast<int>(i), d2[0]));
    }
  }
  out.stages.push_back({"matching", since(t0)});
  out.counts.push_back({"correspondences", static_cast<double>(corrs->size())});

  t0 = Clock::now();
  std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> poses;
  std::vector<pcl::Correspondences> clusters;
  if (!corrs->empty()) {
    if (hough) {
      using Frames = pcl::PointCloud<pcl::ReferenceFrame>;
      Frames::Ptr model_rf(new Frames), scene_rf(new Frames);
      pcl::BOARDLocalReferenceFrameEstimation<pcl::PointNormal, pcl::PointNormal,
                                              pcl::ReferenceFrame>
          rf;
      rf.setFindHoles(true);
      rf.setRadiusSearch(cp.rf_rad * r);
      rf.setInputCloud(model_kp);
      rf.setInputNormals(model);
      rf.setSearchSurface(model);
      rf.compute(*model_rf);
      rf.setInputCloud(scene_kp);
      rf.setInputNormals(scene_n);
      rf.setSearchSurface(scene_n);
      rf.compute(*scene_rf);
      pcl::Hough3DGrouping<pcl::PointNormal, pcl::PointNormal, pcl::ReferenceFrame,
                           pcl::ReferenceFrame>
          grouping;
      grouping.setHoughBinSize(cp.cg_size * r);
      grouping.setHoughThreshold(cp.cg_thresh);
      grouping.setUseInterpolation(true);
      grouping.setUseDistanceWeight(false);
      grouping.setInputCloud(model_kp);
      grouping.setInputRf(model_rf);
      grouping.setSceneCloud(scene_kp);
      grouping.setSceneRf(scene_rf);
      grouping.setModelSceneCorrespondences(corrs);
      grouping.recognize(poses, clusters);
    } else {
      pcl::GeometricConsistencyGrouping<pcl::PointNormal, pcl::PointNormal> grouping;
      grouping.setGCSize(cp.cg_size * r);
      grouping.setGCThreshold(cp.cg_thresh);
      grouping.setInputCloud(model_kp);
      grouping.setSceneCloud(scene_kp);
      grouping.setModelSceneCorrespondences(corrs);
      grouping.recognize(poses, clusters);
    }
  }
  out.stages.push_back({hough ? "hough" : "gc", since(t0)});
  for (std::size_t i = 0; i < poses.size(); ++i)
    out.instances.push_back({poses[i], static_cast<int>(clusters[i].size())});
  out.seconds = since(t_all);
  return out;
}

/// Parameters of the alignment tutorial in units of its leaf.
struct PrerejectiveParams {
  double leaf = 0.005;  ///< the tutorial's, on chef.pcd; scaled by the caller
  double normal_radius = 1.0, feature_radius = 5.0, max_correspondence = 2.5;
  int iterations = 50000, samples = 3, randomness = 5;
  float similarity = 0.95f, inlier_fraction = 0.25f;
  unsigned seed = 1;  ///< PCL's sampler draws with rand(): srand(seed) first
};

/// alignment_prerejective on `object` (normals given) and `scene` (normals recomputed on the
/// voxelized scene with the full scene as search surface, toward `viewpoint`, then like
/// `scene_oriented` when given). One pose when it converged.
inline PeerResult prerejective(const Cloud::ConstPtr& object, const Cloud::ConstPtr& scene,
                               const Eigen::Vector3f& viewpoint, int threads,
                               const PrerejectiveParams& pp = {},
                               const Cloud::ConstPtr& scene_oriented = nullptr) {
  using namespace detail;
  PeerResult out;
  const auto t_all = Clock::now();
  const float leaf = static_cast<float>(pp.leaf);
  out.parameters = {{"leaf", leaf},
                    {"normal_radius", pp.normal_radius * leaf},
                    {"feature_radius", pp.feature_radius * leaf},
                    {"iterations", pp.iterations},
                    {"samples", pp.samples},
                    {"randomness", pp.randomness},
                    {"similarity", pp.similarity},
                    {"max_correspondence_distance", pp.max_correspondence * leaf},
                    {"inlier_fraction", pp.inlier_fraction}};
  auto t0 = Clock::now();
  Cloud::Ptr obj(new Cloud), scn(new Cloud);
  pcl::VoxelGrid<pcl::PointNormal> grid;
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(object);
  grid.filter(*obj);
  grid.setInputCloud(scene);
  grid.filter(*scn);
  out.stages.push_back({"voxel grid", since(t0)});
  out.counts.push_back({"object_points", static_cast<double>(obj->size())});
  out.counts.push_back({"scene_points", static_cast<double>(scn->size())});
  t0 = Clock::now();
  pcl::NormalEstimationOMP<pcl::PointNormal, pcl::PointNormal> ne;
  ne.setNumberOfThreads(threads);
  ne.setRadiusSearch(pp.normal_radius * leaf);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  ne.setInputCloud(scn);
  ne.setSearchSurface(scene);
  ne.compute(*scn);
  orientLike(*scn, scene_oriented);
  out.stages.push_back({"normals", since(t0)});
  t0 = Clock::now();
  using Features = pcl::PointCloud<pcl::FPFHSignature33>;
  Features::Ptr fo(new Features), fs(new Features);
  pcl::FPFHEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fpfh;
  fpfh.setNumberOfThreads(threads);
  fpfh.setRadiusSearch(pp.feature_radius * leaf);
  fpfh.setInputCloud(obj);
  fpfh.setInputNormals(obj);
  fpfh.compute(*fo);
  fpfh.setInputCloud(scn);
  fpfh.setInputNormals(scn);
  fpfh.compute(*fs);
  out.stages.push_back({"fpfh", since(t0)});
  t0 = Clock::now();
  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> align;
  align.setInputSource(obj);
  align.setSourceFeatures(fo);
  align.setInputTarget(scn);
  align.setTargetFeatures(fs);
  align.setMaximumIterations(pp.iterations);
  align.setNumberOfSamples(pp.samples);
  align.setCorrespondenceRandomness(pp.randomness);
  align.setSimilarityThreshold(pp.similarity);
  align.setMaxCorrespondenceDistance(static_cast<float>(pp.max_correspondence) * leaf);
  align.setInlierFraction(pp.inlier_fraction);
  std::srand(pp.seed);
  Cloud aligned;
  if (obj->size() >= static_cast<std::size_t>(pp.samples) && !scn->empty()) align.align(aligned);
  out.stages.push_back({"ransac", since(t0)});
  if (align.hasConverged())
    out.instances.push_back(
        {align.getFinalTransformation(), static_cast<int>(align.getInliers().size())});
  out.seconds = since(t_all);
  return out;
}

}  // namespace pcl_spinrec::peers
