#include "pcl_spinrec/core/grouping.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace pcl_spinrec {

Eigen::Vector2f spinMapCoordinates(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                   const Eigen::Vector3f& x) {
  const Eigen::Vector3f d = x - p;
  const float beta = n.dot(d);
  const float alpha = std::sqrt(std::max(0.f, d.squaredNorm() - beta * beta));
  return {alpha, beta};
}

bool GroupingParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(consistency_threshold > 0.f) || !std::isfinite(consistency_threshold))
    return fail("consistency_threshold (T_gc) must be > 0");
  if (!(resolution > 0.f) || !std::isfinite(resolution))
    return fail("resolution (the sampling interval, input units) must be > 0");
  if (!(gamma >= 0.f) || !std::isfinite(gamma)) return fail("gamma must be >= 0 (0 = auto)");
  if (!(min_consistent_fraction >= 0.f && min_consistent_fraction <= 1.f))
    return fail("min_consistent_fraction must be in [0, 1]");
  if (min_group_size < 3) return fail("min_group_size must be >= 3 (a rigid pose needs 3)");
  if (max_group_size < min_group_size) return fail("max_group_size must be >= min_group_size");
  if (num_threads < 0 || num_threads > kMaxThreads)
    return fail("num_threads must be in [0, " + std::to_string(kMaxThreads) + "] (got " +
                std::to_string(num_threads) + ")");
  return true;
}

bool estimateRigidTransform(const std::vector<Eigen::Vector3f>& model_points,
                            const std::vector<Eigen::Vector3f>& scene_points,
                            Eigen::Matrix4f& T_scene_model) {
  T_scene_model.setIdentity();
  const std::size_t n = model_points.size();
  if (n < 3 || scene_points.size() != n) return false;
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (std::size_t i = 0; i < n; ++i) {
    src.col(i) = model_points[i].cast<double>();
    dst.col(i) = scene_points[i].cast<double>();
  }
  // Degenerate (collinear or coincident) configurations have a rank < 2 spread.
  const Eigen::Matrix3Xd centered = src.colwise() - src.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(centered * centered.transpose());
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-12 * std::max(1.0, sv(0)))) return false;
  T_scene_model = Eigen::umeyama(src, dst, false).cast<float>();
  return T_scene_model.allFinite();
}

GroupingResult groupCorrespondences(const std::vector<SimilarityCorrespondence>& correspondences,
                                    const OrientedPoints& model, const OrientedPoints& scene,
                                    const GroupingParams& params) {
  GroupingResult result;
  std::string why;
  if (!params.validate(&why)) {
    result.reason = "invalid grouping parameters: " + why;
    return result;
  }
  const int n = static_cast<int>(correspondences.size());
  if (n < params.min_group_size) {
    result.reason = "fewer correspondences (" + std::to_string(n) + ") than a group needs (" +
                    std::to_string(params.min_group_size) + ")";
    return result;
  }
  const float gamma = params.gamma > 0.f ? params.gamma : 4.f * params.resolution;
  const float inf = std::numeric_limits<float>::infinity();
  const int threads = params.num_threads > 0 ? params.num_threads : omp_get_max_threads();

  // D_gc (consistency) and W_gc (distance-weighted) for all pairs, symmetric. Eigen matrices
  // are column-major: every loop below walks down a column (the matrices are symmetric, so
  // column a holds row a).
  Eigen::MatrixXf D(n, n), W(n, n);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int a = 0; a < n; ++a) {
    const auto& ca = correspondences[a];
    D(a, a) = W(a, a) = 0.f;
    for (int b = a + 1; b < n; ++b) {  // the lower triangle; mirrored below
      const auto& cb = correspondences[b];
      auto directed = [&](const SimilarityCorrespondence& c1, const SimilarityCorrespondence& c2,
                          float& d, float& w) {
        const Eigen::Vector2f sm = spinMapCoordinates(
            model.points[c2.model], model.normals[c2.model], model.points[c1.model]);
        const Eigen::Vector2f ss = spinMapCoordinates(
            scene.points[c2.scene], scene.normals[c2.scene], scene.points[c1.scene]);
        const float scale = sm.norm() + ss.norm();
        if (!(scale > 0.f)) {
          d = w = inf;
          return;
        }
        d = (sm - ss).norm() / (0.5f * scale);
        w = d / (1.f - std::exp(-scale / (2.f * gamma)));
      };
      float d1, w1, d2, w2;
      directed(ca, cb, d1, w1);
      directed(cb, ca, d2, w2);
      D(b, a) = std::max(d1, d2);
      W(b, a) = std::max(w1, w2);
    }
  }
  // Upper triangle from the lower, in tiles (a plain row walk would stride through memory).
  constexpr int kTile = 64;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int c0 = 0; c0 < n; c0 += kTile)
    for (int r0 = 0; r0 <= c0; r0 += kTile)
      for (int c = c0; c < std::min(n, c0 + kTile); ++c)
        for (int r = r0; r < std::min(c, r0 + kTile); ++r) {
          D(r, c) = D(c, r);
          W(r, c) = W(c, r);
        }

  // Drop correspondences consistent with too few others.
  const float tgc = params.consistency_threshold;
  const int need = std::max(params.min_group_size - 1,
                            static_cast<int>(std::ceil(params.min_consistent_fraction * (n - 1))));
  std::vector<int> kept;
  for (int a = 0; a < n; ++a) {
    const float* column = D.col(a).data();
    int consistent = 0;
    for (int b = 0; b < n; ++b) consistent += (b != a && column[b] < tgc);
    if (consistent >= need) kept.push_back(a);
  }
  D.resize(0, 0);  // freed before the kept pairs' copy below: the peak stays at two n x n
  result.kept_after_consistency = kept.size();
  if (static_cast<int>(kept.size()) < params.min_group_size) {
    result.reason = "geometric consistency left " + std::to_string(kept.size()) +
                    " correspondences, fewer than a group needs";
    return result;
  }

  // W_gc of the kept correspondences only, contiguous: growing a group reads a whole column
  // per member added (k seeds x max_group_size columns of k).
  const int k = static_cast<int>(kept.size());
  Eigen::MatrixXf Wk(k, k);
  for (int c = 0; c < k; ++c)
    for (int r = 0; r < k; ++r) Wk(r, c) = W(kept[r], kept[c]);
  W.resize(0, 0);

  // Seed a group from every kept correspondence (in similarity order); grow greedily by the
  // candidate of smallest worst W_gc to the members (the first of equal ones), while it is
  // below T_gc.
  std::vector<std::vector<int>> seeded(k);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int s = 0; s < k; ++s) {
    // max W_gc to the current members; +inf marks a member (never below any bound).
    std::vector<float> worst(Wk.col(s).data(), Wk.col(s).data() + k);
    worst[s] = inf;
    std::vector<int> members{kept[s]};
    while (static_cast<int>(members.size()) < params.max_group_size) {
      int best = -1;
      float bound = tgc;
      for (int c = 0; c < k; ++c)
        if (worst[c] < bound) {
          bound = worst[c];
          best = c;
        }
      if (best < 0) break;
      members.push_back(kept[best]);
      worst[best] = inf;
      const float* column = Wk.col(best).data();
      for (int c = 0; c < k; ++c) worst[c] = std::max(worst[c], column[c]);
    }
    std::sort(members.begin(), members.end());
    seeded[s] = std::move(members);
  }

  std::set<std::vector<int>> seen;
  for (auto& members : seeded) {
    if (static_cast<int>(members.size()) < params.min_group_size) continue;
    if (!seen.insert(members).second) continue;
    CorrespondenceGroup group;
    group.members = members;
    std::vector<Eigen::Vector3f> src, dst;
    for (int m : members) {
      src.push_back(model.points[correspondences[m].model]);
      dst.push_back(scene.points[correspondences[m].scene]);
    }
    if (!estimateRigidTransform(src, dst, group.T_scene_model)) continue;
    double sum = 0.0;
    for (std::size_t i = 0; i < src.size(); ++i)
      sum += (group.T_scene_model.topLeftCorner<3, 3>() * src[i] +
              group.T_scene_model.topRightCorner<3, 1>() - dst[i])
                 .squaredNorm();
    group.rms = static_cast<float>(std::sqrt(sum / src.size()));
    result.groups.push_back(std::move(group));
  }
  std::stable_sort(result.groups.begin(), result.groups.end(),
                   [](const CorrespondenceGroup& a, const CorrespondenceGroup& b) {
                     return a.members.size() > b.members.size();
                   });
  if (result.groups.empty()) result.reason = "no group of consistent correspondences has a pose";
  return result;
}

}  // namespace pcl_spinrec
