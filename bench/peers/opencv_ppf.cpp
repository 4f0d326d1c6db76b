#include "peers/opencv_ppf.h"

#include <algorithm>

#ifdef PCL_SPINREC_HAVE_OPENCV_PPF
#include <opencv2/core.hpp>
#include <opencv2/surface_matching.hpp>
#include <opencv2/surface_matching/ppf_helpers.hpp>
#endif

namespace pcl_spinrec::peers {

#ifndef PCL_SPINREC_HAVE_OPENCV_PPF
bool ppfAvailable() { return false; }
PeerResult ppfMatch(const Cloud::ConstPtr&, const Cloud::ConstPtr&, int, const PpfParams&) {
  return {};
}
#else
namespace {

/// N x 6 CV_32F (x y z nx ny nz) of the finite points with finite normals.
cv::Mat toMat(const Cloud& cloud) {
  cv::Mat m(0, 6, CV_32F);
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.normal_x)) continue;
    const float row[6] = {p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z};
    m.push_back(cv::Mat(1, 6, CV_32F, const_cast<float*>(row)).clone());
  }
  return m;
}

Eigen::Matrix4f toEigen(const cv::Matx44d& T) {
  Eigen::Matrix4f out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = static_cast<float>(T(r, c));
  return out;
}

}  // namespace

bool ppfAvailable() { return true; }

PeerResult ppfMatch(const Cloud::ConstPtr& model, const Cloud::ConstPtr& scene, int threads,
                    const PpfParams& pp) {
  using detail::Clock;
  using detail::since;
  PeerResult out;
  const auto t_all = Clock::now();
  cv::setNumThreads(threads);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo, centre = Eigen::Vector3f::Zero();
  for (const auto& p : *model) {
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  const float diameter = (hi - lo).norm();  // OpenCV's own: the box diagonal
  centre = 0.5f * (lo + hi);
  const float leaf = static_cast<float>(pp.relative_sampling) * diameter;
  out.parameters = {{"relative_sampling", pp.relative_sampling},
                    {"relative_distance", pp.relative_distance},
                    {"num_angles", pp.num_angles},
                    {"scene_leaf", leaf},
                    {"scene_reference_step", pp.scene_reference_step},
                    {"min_vote_ratio", pp.min_vote_ratio},
                    {"max_instances", pp.max_instances},
                    {"icp_iterations", pp.icp_iterations}};
  auto t0 = Clock::now();
  Cloud::Ptr sampled(new Cloud);
  pcl::VoxelGrid<pcl::PointNormal> grid;
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(scene);
  grid.filter(*sampled);
  for (auto& p : *sampled) p.getNormalVector3fMap().normalize();
  const cv::Mat model_mat = toMat(*model), scene_mat = toMat(*sampled);
  out.stages.push_back({"scene voxel grid", since(t0)});
  out.counts.push_back({"scene_points", static_cast<double>(scene_mat.rows)});
  if (model_mat.rows < 3 || scene_mat.rows < 3) {
    out.seconds = since(t_all);
    return out;
  }
  t0 = Clock::now();
  cv::ppf_match_3d::PPF3DDetector detector(pp.relative_sampling, pp.relative_distance,
                                           pp.num_angles);
  detector.trainModel(model_mat);
  out.stages.push_back({"train", since(t0)});
  t0 = Clock::now();
  std::vector<cv::ppf_match_3d::Pose3DPtr> results;
  // The scene is already at the model's step; OpenCV quantizes it again into n cells per axis
  // of the scene's box (and allocates n^3 cell lists): n for cells of half the leaf on the
  // longest axis, at most 300 (27M lists).
  Eigen::Vector3f s_lo = Eigen::Vector3f::Constant(1e30f), s_hi = -s_lo;
  for (const auto& p : *sampled) {
    s_lo = s_lo.cwiseMin(p.getVector3fMap());
    s_hi = s_hi.cwiseMax(p.getVector3fMap());
  }
  const double cells = std::min(300.0, std::ceil((s_hi - s_lo).maxCoeff() / (0.5 * leaf)));
  out.parameters.push_back({"opencv_scene_cells_per_axis", cells});
  detector.match(scene_mat, results, 1.0 / pp.scene_reference_step, 1.0 / std::max(cells, 1.0));
  out.stages.push_back({"match", since(t0)});
  out.counts.push_back({"clusters", static_cast<double>(results.size())});
  std::vector<cv::ppf_match_3d::Pose3DPtr> kept;
  for (const auto& r : results) {
    if (static_cast<int>(kept.size()) >= pp.max_instances) break;
    if (!kept.empty() && static_cast<double>(r->numVotes) <
                             pp.min_vote_ratio * static_cast<double>(results.front()->numVotes))
      break;
    const Eigen::Matrix4f T = toEigen(r->pose);
    const Eigen::Vector3f c = T.topLeftCorner<3, 3>() * centre + T.topRightCorner<3, 1>();
    bool near = false;
    for (const auto& k : kept) {
      const Eigen::Matrix4f Tk = toEigen(k->pose);
      near = near || (Tk.topLeftCorner<3, 3>() * centre + Tk.topRightCorner<3, 1>() - c).norm() <
                         0.5f * diameter;
    }
    if (!near) kept.push_back(r);
  }
  t0 = Clock::now();
  if (pp.icp_iterations > 0 && !kept.empty()) {
    cv::ppf_match_3d::ICP icp(pp.icp_iterations, 0.005f, 2.5f, 8);
    icp.registerModelToScene(model_mat, scene_mat, kept);
  }
  out.stages.push_back({"icp", since(t0)});
  for (const auto& k : kept)
    out.instances.push_back({toEigen(k->pose), static_cast<int>(k->numVotes)});
  out.seconds = since(t_all);
  return out;
}
#endif

}  // namespace pcl_spinrec::peers
