#include "scan_points.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>

#include "pcl_spinrec/mesh/scan_io.h"
#include "ply_binary.h"
#include "scene_run.h"
#include "staged_files.h"

namespace pcl_spinrec::app {

void labelScanPoints(const std::vector<Eigen::Vector3f>& points,
                     const std::vector<PlacedInstance>& placed, std::vector<int>& model,
                     std::vector<int>& instance) {
  model.assign(points.size(), -1);
  instance.assign(points.size(), -1);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> owner;  // placed[] index of each cloud point
  for (std::size_t k = 0; k < placed.size(); ++k) {
    if (!placed[k].samples) continue;
    const Eigen::Matrix3f R = placed[k].pose.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = placed[k].pose.topRightCorner<3, 1>();
    for (const Eigen::Vector3f& p : placed[k].samples->points) {
      pcl::PointXYZ q;
      q.getVector3fMap() = R * p + t;
      cloud->push_back(q);
      owner.push_back(k);
    }
  }
  if (cloud->empty()) return;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const auto n = static_cast<std::int64_t>(points.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    pcl::PointXYZ q;
    q.getVector3fMap() = points[static_cast<std::size_t>(i)];
    pcl::Indices nearest(1);
    std::vector<float> squared(1);
    if (tree.nearestKSearch(q, 1, nearest, squared) < 1) continue;
    const PlacedInstance& p = placed[owner[static_cast<std::size_t>(nearest[0])]];
    if (!(squared[0] <= p.tolerance * p.tolerance)) continue;
    model[static_cast<std::size_t>(i)] = p.model;
    instance[static_cast<std::size_t>(i)] = p.instance;
  }
}

std::string scanPointsPly(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& model,
                          const std::vector<int>& instance, const Eigen::Vector3d& shift) {
  const bool wide = !shift.isZero();
  std::string out =
      "ply\nformat binary_little_endian 1.0\n"
      "comment the scene's points in the scene file's frame\n"
      "comment model: index in the parts list (result.json models[].model; 0 for one model), "
      "-1 for none\n"
      "comment instance: index in that model's instances (result.json instances[], from 0; "
      "instances.txt and instances/ count from 1), -1 for none\n"
      "element vertex " +
      std::to_string(points.size()) + "\n" + plyPositionProperties(wide) +
      "property int model\nproperty int instance\nend_header\n";
  out.reserve(out.size() + points.size() * ((wide ? 24 : 12) + 8));
  for (std::size_t i = 0; i < points.size(); ++i) {
    appendPlyPosition(out, points[i].cast<double>() + shift, wide);
    appendBinary(out, static_cast<std::int32_t>(model[i]));
    appendBinary(out, static_cast<std::int32_t>(instance[i]));
  }
  return out;
}

bool saveScanPointsLas(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                       const std::vector<int>& model, const std::vector<int>& instance,
                       const Eigen::Vector3d& shift, std::string* why) {
  std::vector<Eigen::Vector3d> out;
  LasWriteOptions options;
  options.extra = {{"model", "parts list index, -1 none", {}},
                   {"instance", "instance of the model, -1 none", {}}};
  out.reserve(points.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    out.push_back(points[i].cast<double>() + shift);
    lo = lo.cwiseMin(out.back());
    hi = hi.cwiseMax(out.back());
    options.extra[0].values.push_back(model[i]);
    options.extra[1].values.push_back(instance[i]);
  }
  // saveLAS() stores coordinates from the box's whole-unit floor as 32-bit integers of the step.
  const double span = out.empty() ? 0.0 : (hi - lo).maxCoeff() + 1.0;
  options.scale = 1e-4;
  while (span / options.scale >= 2e9) options.scale *= 10.0;
  return saveLAS(path, out, options, why);
}

bool stageScanPoints(StagedFiles& files, const SceneInput& si,
                     const std::vector<PlacedInstance>& placed, std::string* why) {
  if (si.scan_points.empty()) return true;
  std::vector<int> model, instance;
  labelScanPoints(si.scan_points, placed, model, instance);
  if (!files.add("scan_points.ply",
                 scanPointsPly(si.scan_points, model, instance, si.surface.shift), why))
    return false;
  std::string ext = si.label.size() >= 4 ? si.label.substr(si.label.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".las") return true;
  return files.addWith(
      "scan_points.las",
      [&](const std::string& tmp) {
        return saveScanPointsLas(tmp, si.scan_points, model, instance, si.surface.shift, why);
      },
      why);
}

}  // namespace pcl_spinrec::app
