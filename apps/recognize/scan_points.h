#pragma once
/// \file scan_points.h
/// scan_points.ply: the user's own scene points (mesh vertices or cloud points as read, not the
/// resampled samples), each with the model and the instance whose placed model surface it lies
/// on, so a user can cut the object out of the scan in CloudCompare or PCL; for a LAS scene also
/// scan_points.las, the same points and ids for LAS tools.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec::app {

class StagedFiles;
struct SceneInput;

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

/// Writes scan_points.las: LAS 1.2 point format 0 with two extra 32-bit fields, "model" and
/// "instance" (as in the PLY), x y z in the scene file's frame (`shift` added back) at a 0.1 mm
/// step of the input units (coarser, by powers of 10, when the points span more than 2^31 such
/// steps). Non-finite points (none in a LAS file) are left out. False with *why on a write error.
bool saveScanPointsLas(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                       const std::vector<int>& model, const std::vector<int>& instance,
                       const Eigen::Vector3d& shift, std::string* why);

/// Stages scan_points.ply, and scan_points.las when the scene file is LAS (`si.label` ends in
/// .las), for si.scan_points labelled with `placed`. True without staging anything when
/// si.scan_points is empty.
bool stageScanPoints(StagedFiles& files, const SceneInput& si,
                     const std::vector<PlacedInstance>& placed, std::string* why);

}  // namespace pcl_spinrec::app
