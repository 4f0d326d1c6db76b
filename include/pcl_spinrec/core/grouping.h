#pragma once
/// \file grouping.h
/// Geometric-consistency filtering and grouping of correspondences in spin-map coordinates
/// (Johnson & Hebert; paper §3.2; literature.md §1.3 steps 4-5), and the rigid pose of a group.
/// std + Eigen only.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pcl_spinrec/core/correspondences.h"

namespace pcl_spinrec {

/// Oriented points (position + unit normal), e.g. the resampled model or scene samples.
struct OrientedPoints {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::size_t size() const { return points.size(); }
};

/// Spin-map coordinates (α, β) of x in the frame of the oriented point (p, n): Eq. (1).
/// (Inline: the grouping calls it four times per pair of correspondences.)
inline Eigen::Vector2f spinMapCoordinates(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                          const Eigen::Vector3f& x) {
  const Eigen::Vector3f d = x - p;
  const float beta = n.dot(d);
  const float alpha = std::sqrt(std::max(0.f, d.squaredNorm() - beta * beta));
  return {alpha, beta};
}

struct GroupingParams {
  float consistency_threshold = 0.25f;  ///< T_gc: D_gc (and W_gc) below it is consistent
  /// γ of the distance weighting W_gc (input units): pairs closer than a few γ must agree more
  /// tightly. 0 = 4 × `resolution`.
  float gamma = 0.f;
  float resolution = 0.f;  ///< sampling interval d of the inputs (input units, > 0)
  /// Correspondences consistent (D_gc < T_gc) with fewer than this fraction of the others are
  /// dropped before grouping; the count needed is at least min_group_size - 1. J&H use 1/4 with
  /// one object per scene; several instances of the object and clutter each hold only a part of
  /// the correspondences, so the default is lower: of the 4000 correspondences of the default
  /// cap a correspondence needs 16 consistent others, so an instance with 17 mutually
  /// consistent correspondences (0.4% of them) still reaches the grouping.
  float min_consistent_fraction = 0.004f;
  int min_group_size = 3;    ///< groups need at least this many correspondences (>= 3)
  int max_group_size = 200;  ///< growing stops here (the pose is determined long before)

  bool validate(std::string* why = nullptr) const;
};

struct CorrespondenceGroup {
  std::vector<int> members;                                     ///< indices into the input list
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< least-squares rigid pose
  float rms = 0.f;  ///< RMS residual of the members under the pose (input units)
};

struct GroupingResult {
  std::vector<CorrespondenceGroup> groups;  ///< distinct groups of >= min_group_size, largest first
  std::size_t kept_after_consistency = 0;   ///< correspondences left by the consistency filter
  std::string reason;                       ///< why there is no group, when there is none
};

/// Johnson's grouping: drop correspondences consistent with too few others, then seed a group
/// from every correspondence and greedily add the one with the smallest W_gc to all members while
/// it stays below T_gc. Identical groups are reported once. Each group gets its rigid pose
/// (Umeyama / Horn least squares). ctx.num_threads OpenMP threads (0 = OpenMP default); the
/// groups do not depend on it.
GroupingResult groupCorrespondences(const std::vector<SimilarityCorrespondence>& correspondences,
                                    const OrientedPoints& model, const OrientedPoints& scene,
                                    const GroupingParams& params,
                                    const ExecutionContext& ctx = ExecutionContext());

/// Least-squares rigid transform taking model points onto scene points (≥ 3 non-collinear pairs).
/// Returns false (and identity) when the points are degenerate.
bool estimateRigidTransform(const std::vector<Eigen::Vector3f>& model_points,
                            const std::vector<Eigen::Vector3f>& scene_points,
                            Eigen::Matrix4f& T_scene_model);

}  // namespace pcl_spinrec
