#pragma once
/// \file opencv_ppf.h
/// OpenCV's point-pair-feature detector (cv::ppf_match_3d, Drost et al. 2010, Debian
/// libopencv-contrib-dev) as a benchmark peer, set up as OpenCV's own sample does: the model
/// trained at a sampling step relative to its diameter, the scene matched with every k-th
/// sampled point as a reference, the best pose clusters refined by OpenCV's ICP. Built only
/// when OpenCV's surface_matching module is found (ppfAvailable()).
///
/// Instances: OpenCV returns pose clusters sorted by votes; a PCL user who wants every instance
/// keeps the clusters with at least `min_vote_ratio` of the best one's votes, at most
/// `max_instances`, dropping a pose whose model centre lies within half the model's diameter of
/// a pose kept before it.
#include "peers/pcl_peers.h"

namespace pcl_spinrec::peers {

struct PpfParams {
  double relative_sampling = 0.05;  ///< model and scene sampling step / model diameter
  double relative_distance = 0.05;  ///< point-pair distance bin / model diameter
  int num_angles = 30;              ///< angle bins
  int scene_reference_step = 40;  ///< every k-th sampled scene point is a reference (OpenCV sample)
  double min_vote_ratio = 0.5;    ///< keep clusters with this share of the best votes
  int max_instances = 5;
  int icp_iterations = 100;  ///< OpenCV ICP on each kept pose (0 = none)
};

/// False when this build has no OpenCV surface_matching (ppfMatch() then returns nothing).
bool ppfAvailable();

/// `model` and `scene` with unit normals (model outward, scene toward the scanner). The scene
/// is voxelized at relative_sampling x the model's diameter first (PCL VoxelGrid, normals
/// renormalized): OpenCV's own scene sampling divides each axis of the whole scene's box into
/// the same number of cells, which on a room-sized scan makes cells larger than the model.
PeerResult ppfMatch(const Cloud::ConstPtr& model, const Cloud::ConstPtr& scene, int threads,
                    const PpfParams& params = {});

}  // namespace pcl_spinrec::peers
