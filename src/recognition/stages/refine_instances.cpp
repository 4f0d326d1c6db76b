// refineInstances(): pose refinement (injected), final inliers, the merge refinement makes.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/core/verification.h"

namespace pcl_spinrec {

namespace {

/// Inliers of `model` posed by T among the scene samples of `grid` within `distance`.
void measureInliers(const OrientedPoints& model, const PointGrid& grid, float distance,
                    const Eigen::Matrix4f& T, RefinedInstance& inst) {
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  double sum2 = 0.0;
  int count = 0;
  inst.scene_inliers.clear();
  for (const auto& p : model.points) {
    float dist = 0.f;
    const int j = grid.nearestWithin(R * p + t, distance, &dist);
    if (j < 0) continue;
    sum2 += static_cast<double>(dist) * dist;
    ++count;
    inst.scene_inliers.push_back(j);
  }
  std::sort(inst.scene_inliers.begin(), inst.scene_inliers.end());
  inst.scene_inliers.erase(std::unique(inst.scene_inliers.begin(), inst.scene_inliers.end()),
                           inst.scene_inliers.end());
  inst.inliers = count;
  inst.inlier_fraction =
      static_cast<float>(count) / static_cast<float>(std::max<std::size_t>(model.size(), 1));
  inst.rms = count > 0 ? static_cast<float>(std::sqrt(sum2 / count)) : 0.f;
}

/// The scene samples a posed model surface explains: for each model sample of `model` posed by
/// T, the nearest scene sample of `grid` within `distance` whose normal is not opposite the
/// posed sample's (more than 135 degrees apart: a surface the model touches face to face, like
/// the floor under a part's bottom face or the wall behind its back). Distinct, ascending.
std::vector<int> surfaceInliers(const OrientedPoints& model, const OrientedPoints& scene,
                                const PointGrid& grid, float distance, const Eigen::Matrix4f& T) {
  constexpr float kFacingCos = -0.7071f;  // cos 135 degrees
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  std::vector<int> out;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3f p = R * model.points[i] + t, n = R * model.normals[i];
    int best = -1;
    float best_d2 = 0.f;
    grid.forEachWithin(p, distance, [&](int j, float d2) {
      if (scene.normals[j].dot(n) < kFacingCos) return;
      // Ties go to the smaller index (the answer does not depend on cell order).
      if (best < 0 || d2 < best_d2 || (d2 == best_d2 && j < best)) {
        best_d2 = d2;
        best = j;
      }
    });
    if (best >= 0) out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// The model samples verification matched (the visible part of the instance).
OrientedPoints matchedSamples(const OrientedPoints& model, const RecognizedInstance& ri) {
  std::vector<char> matched(model.size(), 0);
  OrientedPoints visible;
  for (const auto& [i, j] : ri.inlier_pairs) {
    if (i < 0 || static_cast<std::size_t>(i) >= model.size() || matched[i]) continue;
    matched[i] = 1;
    visible.points.push_back(model.points[i]);
    visible.normals.push_back(model.normals[i]);
  }
  return visible;
}

/// Of instances that are one (centroids closer than `exclusion`, or more than `shared_fraction`
/// of the smaller one's scene inliers shared), the one with more inliers stays; best score first.
std::vector<RefinedInstance> mergeFinal(std::vector<RefinedInstance> instances,
                                        const Eigen::Vector3f& center, float exclusion,
                                        float shared_fraction) {
  std::stable_sort(
      instances.begin(), instances.end(),
      [](const RefinedInstance& a, const RefinedInstance& b) { return a.inliers > b.inliers; });
  auto centroidOf = [&](const Eigen::Matrix4f& T) -> Eigen::Vector3f {
    return T.topLeftCorner<3, 3>() * center + T.topRightCorner<3, 1>();
  };
  std::vector<RefinedInstance> merged;
  for (auto& inst : instances) {
    bool duplicate = false;
    for (const auto& kept : merged) {
      if ((centroidOf(inst.T_scene_model) - centroidOf(kept.T_scene_model)).norm() < exclusion) {
        duplicate = true;
        break;
      }
      std::vector<int> shared;
      std::set_intersection(inst.scene_inliers.begin(), inst.scene_inliers.end(),
                            kept.scene_inliers.begin(), kept.scene_inliers.end(),
                            std::back_inserter(shared));
      const std::size_t smaller = std::min(inst.scene_inliers.size(), kept.scene_inliers.size());
      if (smaller > 0 && shared.size() > shared_fraction * static_cast<double>(smaller)) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) merged.push_back(std::move(inst));
  }
  std::stable_sort(
      merged.begin(), merged.end(),
      [](const RefinedInstance& a, const RefinedInstance& b) { return a.score > b.score; });
  return merged;
}

}  // namespace

RefineParams resolvedRefineParams(RefineParams rp, float d) {
  if (!(rp.max_distance > 0.f)) rp.max_distance = 2.f * d;
  if (!(rp.inlier_distance > 0.f)) rp.inlier_distance = d;
  return rp;
}

std::vector<RefinedInstance> refineInstances(
    const PreparedModel& prepared, const OrientedPoints& model, const OrientedPoints& scene,
    const RecognitionResult& found, const RefineParams& rp, const PoseRefiner& refiner,
    const ExecutionContext& ctx, bool* cancelled, int* rejected_continuation) {
  if (cancelled) *cancelled = false;
  if (rejected_continuation) *rejected_continuation = 0;
  std::vector<RefinedInstance> out;
  const PointGrid scene_grid(scene.points, rp.inlier_distance);
  const auto& instances = found.instances;
  for (std::size_t k = 0; k < instances.size(); ++k) {
    if (ctx.cancelled()) {
      if (cancelled) *cancelled = true;
      return {};
    }
    ctx.report("icp", static_cast<double>(k) / static_cast<double>(instances.size()));
    const RecognizedInstance& ri = instances[k];
    RefinedInstance inst;
    inst.T_before_icp = ri.T_scene_model;
    inst.T_scene_model = ri.T_scene_model;
    inst.score = ri.score;
    inst.correspondences = static_cast<int>(ri.correspondences.size());
    measureInliers(model, scene_grid, rp.inlier_distance, inst.T_scene_model, inst);
    if (rp.refine && rp.max_iterations > 0 && refiner) {
      // Against the scene samples near the hypothesis only.
      const Eigen::Vector3f c = ri.T_scene_model.topLeftCorner<3, 3>() * prepared.center +
                                ri.T_scene_model.topRightCorner<3, 1>();
      const float r = prepared.radius + 2.f * rp.max_distance;
      OrientedPoints local;
      for (std::size_t j = 0; j < scene.size(); ++j)
        if ((scene.points[j] - c).squaredNorm() <= r * r) {
          local.points.push_back(scene.points[j]);
          local.normals.push_back(scene.normals[j]);
        }
      // From the visible part only: the hidden samples (a carton's bottom on the floor, its back
      // faces) were pulled onto whatever surface lies near them and tilted the pose.
      const OrientedPoints visible = matchedSamples(model, ri);
      bool converged = false;
      const Eigen::Matrix4f refined =
          refiner(static_cast<int>(visible.size()) >= rp.min_visible_samples ? visible : model,
                  local, ri.T_scene_model, rp.max_distance, rp.max_iterations, &converged);
      RefinedInstance trial = inst;
      measureInliers(model, scene_grid, rp.inlier_distance, refined, trial);
      // Kept unless it lost support (refinement slid off the object).
      if (converged && trial.inliers >= inst.inliers * rp.min_inlier_retention) {
        inst = trial;
        inst.T_scene_model = refined;
        inst.icp_converged = true;
      }
    }
    // A pose laid into a larger surface is matched by a patch of it, and that surface goes on
    // flat beyond the model's outline; before the merge, so that it absorbs no other instance.
    // Over the scene samples the posed surface explains (surfaceInliers()): the floor a part
    // stands on goes on beyond its bottom face too, but it is not the part's surface.
    if (rp.max_surface_continuation < 1.f) {
      inst.surface_continuation =
          surfaceContinuation(
              model.points, inst.T_scene_model, scene, scene_grid,
              surfaceInliers(model, scene, scene_grid, rp.inlier_distance, inst.T_scene_model),
              prepared.d)
              .fraction();
      if (inst.surface_continuation > rp.max_surface_continuation) {
        if (rejected_continuation) ++*rejected_continuation;
        continue;
      }
    }
    out.push_back(std::move(inst));
  }
  if (ctx.cancelled()) {
    if (cancelled) *cancelled = true;
    return {};
  }
  // Refinement can bring two hypotheses onto the same instance (they now share most scene
  // inliers), and one object can be found twice in two poses whose centroids are too close for
  // two solid instances. Of such a pair the one with more inliers at its final pose stays:
  // verification scored the poses before refinement, and a turned pose can score higher there
  // than the right one that refinement has not yet tightened.
  const float exclusion =
      rp.merge_centroid_factor > 0.f && std::isfinite(prepared.centroid_clearance)
          ? rp.merge_centroid_factor * prepared.centroid_clearance
          : 0.f;
  out = mergeFinal(std::move(out), prepared.center, exclusion, rp.merge_shared_fraction);
  ctx.report("icp", 1.0);
  return out;
}

}  // namespace pcl_spinrec
