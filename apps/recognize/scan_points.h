#pragma once
/// \file scan_points.h
/// scan_points.ply: the user's own scene points (mesh vertices or cloud points as read, not the
/// resampled samples), each with the model and the instance whose placed model surface it lies
/// on, so a user can cut the object out of the scan in CloudCompare or PCL.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec::app {

/// One instance as placed in the scene: its model's samples (model coordinates) and pose.
struct PlacedInstance {
  int model = 0;     ///< index in the parts list (0 for one model)
  int instance = 0;  ///< index in that model's instances (result.json instances[], from 0)
  const SurfaceSamples* samples = nullptr;
  Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();  ///< model -> scene (shifted frame)
  float tolerance = 0.f;  ///< input units: a point within it of a placed sample is the instance's
};

/// Per scan point, the model and instance of the nearest placed sample within its instance's
/// tolerance (-1 and -1 for none).
void labelScanPoints(const std::vector<Eigen::Vector3f>& points,
                     const std::vector<PlacedInstance>& placed, std::vector<int>& model,
                     std::vector<int>& instance);

/// The binary PLY: x y z in the scene file's frame (`shift` added back; doubles when it is not
/// zero), int model, int instance.
std::string scanPointsPly(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& model,
                          const std::vector<int>& instance, const Eigen::Vector3d& shift);

}  // namespace pcl_spinrec::app
