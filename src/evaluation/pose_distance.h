#pragma once
/// \file pose_distance.h
/// Pose errors of found instances against the truth: ADD and ADD-S (Hinterstoisser et al. 2012;
/// the BOP benchmark's measures) and the model's self-symmetries for the symmetry-aware
/// rotation error.

#include <Eigen/Core>

#include <memory>
#include <vector>

#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::evaluation {

/// ADD and ADD-S of estimated poses against one true pose of a model.
class PoseDistance {
 public:
  /// `model_points`: points on the model's surface in the model frame; `T_true`: the true pose
  /// (model -> scene).
  PoseDistance(std::vector<Eigen::Vector3f> model_points, const Eigen::Matrix4f& T_true);
  ~PoseDistance();
  PoseDistance(PoseDistance&&) noexcept;
  PoseDistance& operator=(PoseDistance&&) noexcept;

  /// ADD: the mean distance between each model point moved by `T` and by the true pose. 0 for
  /// a model without points.
  double add(const Eigen::Matrix4f& T) const;
  /// ADD-S: the mean distance from each model point moved by `T` to the nearest model point
  /// moved by the true pose (a symmetric object's turn onto itself costs nothing).
  double adds(const Eigen::Matrix4f& T) const;

 private:
  struct Nearest;
  std::vector<Eigen::Vector3f> points_;
  Eigen::Matrix4f T_true_;
  std::unique_ptr<Nearest> nearest_;  ///< the truth-posed points' search tree
};

/// Points on `mesh` about every 1/60 of its bounding-box diagonal (fast-marching samples; the
/// vertices when sampling fails): the surface ADD-S averages over.
std::vector<Eigen::Vector3f> addsSurfacePoints(const TriangleMesh& mesh, int num_threads);

/// The largest distance between two of `points` (the object's diameter of BOP's 10% rule).
double diameterOf(const std::vector<Eigen::Vector3f>& points);

/// The model's self-symmetries (findModelSymmetries()) at a spacing of 1/150 of its
/// bounding-box diagonal: the poses modulo which pose errors are measured.
Poses modelSymmetries(const TriangleMesh& mesh);

}  // namespace pcl_spinrec::evaluation
