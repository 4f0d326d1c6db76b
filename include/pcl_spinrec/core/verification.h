#pragma once
/// \file verification.h
/// Verification of a pose hypothesis by spreading correspondences (paper §3.2, Eq. (2)).
/// std + Eigen only.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "pcl_spinrec/core/grouping.h"
#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/point_grid.h"

namespace pcl_spinrec {

struct VerificationParams {
  float resolution = 0.f;  ///< sampling interval d of model and scene samples (input units, > 0)
  /// Eq. (2) threshold on d(i, j) = sqrt(|p_i − p_j|² + v |n_i − n_j|²) (input units); 0 = 2 d.
  float distance_threshold = 0.f;
  /// v of Eq. (2) (input units squared); 0 = 4 d², so that normals 90° apart (|Δn|² = 2) alone
  /// exceed the 2 d threshold: a model face may not verify against a surface facing the other
  /// way (a part's bottom face against the table top it stands on).
  float normal_weight = 0.f;
  /// Validity spreads from a valid model sample to the model samples within this radius
  /// (input units); 0 = 1.5 d, the nearest neighbours of a uniform sampling at interval d.
  float spread_radius = 0.f;
  /// The object is there when more than this fraction of the model samples are valid.
  float min_valid_fraction = 0.1f;
  /// The verified model normals must not all be parallel (a single plane leaves the pose free):
  /// the second eigenvalue of their scatter over the first must reach this (a ratio in [0, 1];
  /// 0 = no check). A pose verified through one flat face alone (a part turned upside down
  /// into the table it stands on) has a spread near 0; one that sees two faces or a curved
  /// surface has more. 0.10 was chosen on the generalization benchmark's tuning split
  /// (docs/results.md): true poses of parts seen mostly from one side reach 0.11-0.15.
  float min_normal_spread = 0.10f;
  /// Free-space test (needs the scanner position): a model sample that faces the scanner under
  /// the pose but has no match is a violation when the scan shows surface behind it on the
  /// same ray (within `free_space_depth` × d): the scanner saw through where the object would
  /// be. A pose sunk into a table or shifted off the object is rejected when violations exceed
  /// this fraction of the valid samples. Ignored without a viewpoint.
  float max_free_space_violations = 0.25f;
  float free_space_depth = 20.f;
  bool has_viewpoint = false;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< scanner origin (scene frame)
  /// Times the pose is re-estimated from all valid pairs and verified again (an ICP-like
  /// refinement on the samples; 0 = none).
  int refine_iterations = 3;

  bool validate(std::string* why = nullptr) const;
};

struct VerificationResult {
  bool accepted = false;
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< refined pose
  std::vector<std::pair<int, int>> pairs;  ///< valid (model sample, scene sample) pairs
  float valid_fraction = 0.f;              ///< valid model samples / model samples
  float rms = 0.f;                         ///< RMS point distance of the valid pairs (input units)
  float normal_spread = 0.f;       ///< second / first eigenvalue of the verified normals' scatter
  int free_space_violations = -1;  ///< see max_free_space_violations (-1: not tested)
};

/// What the scan shows on the lines of sight from the scanner to the model samples that face it
/// under a pose (Verifier::lineOfSight()). A sample the scan does not match is either hidden
/// behind something the scanner hit first (no evidence either way) or a contradiction: the
/// scanner hit a surface behind it, or nothing at all on its line of sight within the scene's
/// bounds, so it looked through where the object would be.
struct LineOfSight {
  int facing = 0;          ///< model samples facing the scanner (normal within 73° of the ray)
  int matched = 0;         ///< of those, valid ones (in the given pairs)
  int surface_behind = 0;  ///< unmatched, with scan surface behind them on the ray
  int occluded = 0;        ///< unmatched, with scan surface in front of them (hidden)
  int unseen = 0;          ///< unmatched, no scan surface on the whole ray within the scene
  int violations() const { return surface_behind + unseen; }
};

/// Scan surface that goes on beyond a posed model in the plane of the model's surface
/// (Verifier::continuation()). A real object ends where its surface ends: past the edge of its
/// visible part the scan turns onto another face of it or jumps to whatever lies behind. A pose
/// laid into a larger surface (a part's flat face into the face of a box, a wall or the floor)
/// is matched by a patch of that surface, and the scan continues flat beyond the model's
/// outline.
struct SurfaceContinuation {
  int inliers = 0;    ///< scene samples matched by the pose
  int bordering = 0;  ///< of those, with an unmatched scene sample within 2 d
  int continued = 0;  ///< of those, with one that continues their plane outside the model
  /// continued / inliers (0 without inliers).
  float fraction() const {
    return inliers > 0 ? static_cast<float>(continued) / static_cast<float>(inliers) : 0.f;
  }
};

/// The continuation of the scan beyond `model_points` posed by `T_scene_model`, over the scene
/// samples `scene_inliers` (indices into `scene`) that match it: a matched scene sample continues
/// when an unmatched one within 2 d has a normal within 20 degrees of its own, lies within d / 2
/// of its tangent plane and is farther than 1.5 d from every posed model sample. `scene_grid`
/// indexes scene.points (any cell size; about 2 d is fastest).
SurfaceContinuation surfaceContinuation(const std::vector<Eigen::Vector3f>& model_points,
                                        const Eigen::Matrix4f& T_scene_model,
                                        const OrientedPoints& scene, const PointGrid& scene_grid,
                                        std::vector<int> scene_inliers, float d);

/// Spreads validity over model and scene samples for one pose hypothesis. Built once per
/// model/scene pair (it indexes both); verify() is const and thread-safe.
class Verifier {
 public:
  Verifier(const OrientedPoints& model, const OrientedPoints& scene,
           const VerificationParams& params);

  /// A pair (model i, scene j) of the seeds whose Eq. (2) distance under `T_scene_model` is
  /// below the threshold marks both valid; validity then spreads to the model neighbours of
  /// valid samples, each matched to the scene sample near its transformed position that
  /// minimises Eq. (2).
  VerificationResult verify(const Eigen::Matrix4f& T_scene_model,
                            const std::vector<std::pair<int, int>>& seeds) const;

  /// Every model sample matched under `T_scene_model` (the Eq. (2) best scene sample within the
  /// threshold), without spreading: the pairs found. Used to compare alternative poses.
  std::vector<std::pair<int, int>> matchAll(const Eigen::Matrix4f& T_scene_model) const;

  /// Line-of-sight test of a pose over the whole ray, from the scanner to the end of the scene's
  /// bounding box (needs params.has_viewpoint; all zero without it). Slower than verify()'s own
  /// free-space test (which looks only free_space_depth × d behind each sample): meant for the
  /// few hypotheses that are about to become instances. With `stop_after` >= 0 it returns as
  /// soon as violations() exceeds it (the counts are then partial).
  LineOfSight lineOfSight(const Eigen::Matrix4f& T_scene_model,
                          const std::vector<std::pair<int, int>>& pairs, int stop_after = -1) const;

  /// surfaceContinuation() of the model posed by `T_scene_model` over the scene samples of
  /// `pairs` (d = params().resolution).
  SurfaceContinuation continuation(const Eigen::Matrix4f& T_scene_model,
                                   const std::vector<std::pair<int, int>>& pairs) const;

  const VerificationParams& params() const { return params_; }

 private:
  std::vector<std::pair<int, int>> spread(const Eigen::Matrix4f& T,
                                          const std::vector<std::pair<int, int>>& seeds) const;
  int countFreeSpaceViolations(const Eigen::Matrix4f& T,
                               const std::vector<std::pair<int, int>>& pairs) const;
  int bestSceneMatch(const Eigen::Vector3f& p, const Eigen::Vector3f& n, float* d) const;

  const OrientedPoints& model_;
  const OrientedPoints& scene_;
  VerificationParams params_;
  float threshold_ = 0.f, normal_weight_ = 0.f;
  NeighborGraph model_graph_;
  PointGrid scene_grid_;
  PointGrid scene_grid_fine_;  // cell d, for the free-space test
  // Line-of-sight marching: cells of kCoarseCells x d holding a scene sample within 0.75 d, so
  // that empty space is skipped with one lookup; the scene's bounding box ends the rays.
  std::unordered_set<std::int64_t> occupied_coarse_;
  Eigen::Vector3f scene_lo_ = Eigen::Vector3f::Zero(), scene_hi_ = Eigen::Vector3f::Zero();
};

}  // namespace pcl_spinrec
