#include "pcl_spinrec/core/verification.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace pcl_spinrec {

namespace {

constexpr float kCoarseCells = 8.f;  // coarse cell edge, in d

std::int64_t coarseKey(const Eigen::Vector3f& p, float cell) {
  // 21 bits per axis, as PointGrid (the pipeline bounds the extent / d to 2^20).
  const auto c = [&](float v) {
    return static_cast<std::int64_t>(std::floor(v / cell)) & ((std::int64_t(1) << 21) - 1);
  };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

// Parameter range [t0, t1] of the ray o + t u inside the box [lo, hi] (t0 > t1: it misses).
void clipToBox(const Eigen::Vector3f& o, const Eigen::Vector3f& u, const Eigen::Vector3f& lo,
               const Eigen::Vector3f& hi, float* t0, float* t1) {
  *t0 = -std::numeric_limits<float>::infinity();
  *t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(u[a]) < 1e-12f) {
      if (o[a] < lo[a] || o[a] > hi[a]) *t0 = std::numeric_limits<float>::infinity();
      continue;
    }
    float ta = (lo[a] - o[a]) / u[a], tb = (hi[a] - o[a]) / u[a];
    if (ta > tb) std::swap(ta, tb);
    *t0 = std::max(*t0, ta);
    *t1 = std::min(*t1, tb);
  }
}

}  // namespace

bool VerificationParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(resolution > 0.f) || !std::isfinite(resolution))
    return fail("resolution (the sampling interval, input units) must be > 0");
  if (!(distance_threshold >= 0.f) || !std::isfinite(distance_threshold))
    return fail("distance_threshold must be >= 0 (0 = 2 x resolution)");
  if (!(normal_weight >= 0.f) || !std::isfinite(normal_weight))
    return fail("normal_weight (v of Eq. 2) must be >= 0");
  if (!(spread_radius >= 0.f) || !std::isfinite(spread_radius))
    return fail("spread_radius must be >= 0");
  if (!(min_valid_fraction >= 0.f && min_valid_fraction <= 1.f))
    return fail("min_valid_fraction must be in [0, 1]");
  if (refine_iterations < 0) return fail("refine_iterations must be >= 0");
  if (!(min_normal_spread >= 0.f && min_normal_spread <= 1.f))
    return fail("min_normal_spread must be in [0, 1]");
  if (!(max_free_space_violations >= 0.f) || !std::isfinite(max_free_space_violations))
    return fail("max_free_space_violations must be finite and >= 0");
  if (!(free_space_depth >= 2.f) || !std::isfinite(free_space_depth))
    return fail("free_space_depth must be finite and >= 2");
  if (has_viewpoint && !viewpoint.allFinite()) return fail("viewpoint must be finite");
  return true;
}

Verifier::Verifier(const OrientedPoints& model, const OrientedPoints& scene,
                   const VerificationParams& params)
    : model_(model), scene_(scene), params_(params) {
  const float d = params.resolution > 0.f ? params.resolution : 1.f;
  threshold_ = params.distance_threshold > 0.f ? params.distance_threshold : 2.f * d;
  normal_weight_ = params.normal_weight > 0.f ? params.normal_weight : 4.f * d * d;
  const float radius = params.spread_radius > 0.f ? params.spread_radius : 1.5f * d;
  const PointGrid model_grid(model.points, radius);
  std::vector<int> neighbors;
  for (std::size_t i = 0; i < model.size(); ++i) {
    model_grid.radiusSearch(model.points[i], radius, neighbors);
    model_graph_.addNode(neighbors);
  }
  scene_grid_ = PointGrid(scene.points, threshold_);
  if (params.has_viewpoint) {
    scene_grid_fine_ = PointGrid(scene.points, d);
    const float cell = kCoarseCells * d, pad = 0.75f * d;
    bool first = true;
    for (const auto& p : scene.points) {
      if (!p.allFinite()) continue;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3f q(p.x() + (corner & 1 ? pad : -pad),
                                p.y() + (corner & 2 ? pad : -pad),
                                p.z() + (corner & 4 ? pad : -pad));
        occupied_coarse_.insert(coarseKey(q, cell));
      }
      scene_lo_ = first ? p : Eigen::Vector3f(scene_lo_.cwiseMin(p));
      scene_hi_ = first ? p : Eigen::Vector3f(scene_hi_.cwiseMax(p));
      first = false;
    }
    scene_lo_.array() -= d;
    scene_hi_.array() += d;
  }
}

LineOfSight Verifier::lineOfSight(const Eigen::Matrix4f& T,
                                  const std::vector<std::pair<int, int>>& pairs,
                                  int stop_after) const {
  LineOfSight out;
  if (!params_.has_viewpoint || model_.size() == 0) return out;
  const float d = params_.resolution, cell = kCoarseCells * d;
  std::vector<char> valid(model_.size(), 0);
  for (const auto& pair : pairs) valid[pair.first] = 1;
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  // Scan surface within 0.75 d of a point o + s u, s stepping by d over [s0, s1].
  // Rays are marched at most kMaxSteps d (a scene thousands of d across ends them earlier).
  constexpr int kMaxSteps = 4096;
  auto hit = [&](const Eigen::Vector3f& o, const Eigen::Vector3f& u, float s0, float s1) {
    if (!(s1 >= s0)) return false;
    const int steps = static_cast<int>(std::min((s1 - s0) / d, float(kMaxSteps)));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector3f q = o + (s0 + k * d) * u;
      if (!occupied_coarse_.count(coarseKey(q, cell))) continue;
      if (scene_grid_fine_.nearestWithin(q, 0.75f * d) >= 0) return true;
    }
    return false;
  };
  for (std::size_t i = 0; i < model_.size(); ++i) {
    if (stop_after >= 0 && out.violations() > stop_after) break;
    const Eigen::Vector3f p = R * model_.points[i] + t;
    const Eigen::Vector3f n = R * model_.normals[i];
    Eigen::Vector3f ray = p - params_.viewpoint;
    const float range = ray.norm();
    if (!(range > 0.f) || !std::isfinite(range)) continue;
    ray /= range;
    if (-n.dot(ray) < 0.3f) continue;  // grazing samples are legitimately missing from scans
    ++out.facing;
    if (valid[i]) {
      ++out.matched;
      continue;
    }
    float t0, t1;
    clipToBox(p, ray, scene_lo_, scene_hi_, &t0, &t1);
    if (hit(p, ray, 2.f * d, t1)) {
      ++out.surface_behind;
      continue;
    }
    // In front: from 2 d before p back toward the scanner, inside the box.
    const float front_end = std::min(range - d, -t0);
    if (hit(p, -ray, 2.f * d, front_end))
      ++out.occluded;
    else
      ++out.unseen;
  }
  return out;
}

SurfaceContinuation surfaceContinuation(const std::vector<Eigen::Vector3f>& model_points,
                                        const Eigen::Matrix4f& T, const OrientedPoints& scene,
                                        const PointGrid& scene_grid, std::vector<int> inliers,
                                        float d) {
  // The neighbourhood of a matched scene sample (its ring of uniform samples and the next),
  // the normals that count as one plane (cos 20 degrees), the offset from its tangent plane
  // that is still the same surface, and the clearance from the model that puts a scene sample
  // outside the posed model (beyond the 1.5 d spacing of its samples' neighbours).
  constexpr float kNeighbourhood = 2.f, kSamePlaneCos = 0.94f, kPlaneOffset = 0.5f,
                  kModelClearance = 1.5f;
  SurfaceContinuation out;
  if (inliers.empty() || !(d > 0.f)) return out;
  std::sort(inliers.begin(), inliers.end());
  inliers.erase(std::unique(inliers.begin(), inliers.end()), inliers.end());
  out.inliers = static_cast<int>(inliers.size());
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  std::vector<Eigen::Vector3f> posed;
  posed.reserve(model_points.size());
  for (const auto& p : model_points) posed.push_back(R * p + t);
  const PointGrid posed_grid(posed, kModelClearance * d);
  std::vector<int> near;
  for (const int j : inliers) {
    const Eigen::Vector3f& p = scene.points[j];
    const Eigen::Vector3f& n = scene.normals[j];
    scene_grid.radiusSearch(p, kNeighbourhood * d, near);
    bool border = false, continued = false;
    for (const int k : near) {
      if (std::binary_search(inliers.begin(), inliers.end(), k)) continue;
      border = true;
      if (std::abs(scene.normals[k].dot(n)) < kSamePlaneCos) continue;
      if (std::abs(n.dot(scene.points[k] - p)) >= kPlaneOffset * d) continue;
      if (posed_grid.nearestWithin(scene.points[k], kModelClearance * d) >= 0) continue;
      continued = true;
      break;
    }
    out.bordering += border;
    out.continued += continued;
  }
  return out;
}

SurfaceContinuation Verifier::continuation(const Eigen::Matrix4f& T,
                                           const std::vector<std::pair<int, int>>& pairs) const {
  std::vector<int> inliers;
  inliers.reserve(pairs.size());
  for (const auto& pair : pairs) inliers.push_back(pair.second);
  return surfaceContinuation(model_.points, T, scene_, scene_grid_, std::move(inliers),
                             params_.resolution);
}

int Verifier::countFreeSpaceViolations(const Eigen::Matrix4f& T,
                                       const std::vector<std::pair<int, int>>& pairs) const {
  const float d = params_.resolution;
  std::vector<char> valid(model_.size(), 0);
  for (const auto& pair : pairs) valid[pair.first] = 1;
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  const int steps = std::max(1, static_cast<int>(params_.free_space_depth));
  int violations = 0;
  for (std::size_t i = 0; i < model_.size(); ++i) {
    if (valid[i]) continue;
    const Eigen::Vector3f p = R * model_.points[i] + t;
    const Eigen::Vector3f n = R * model_.normals[i];
    Eigen::Vector3f ray = p - params_.viewpoint;
    const float range = ray.norm();
    if (!(range > 0.f)) continue;
    ray /= range;
    // Faces the scanner clearly (grazing samples are legitimately missing from scans).
    if (-n.dot(ray) < 0.3f) continue;
    // Surface behind p on the ray, from 2 d to free_space_depth d deep.
    for (int k = 2; k <= steps; ++k) {
      if (scene_grid_fine_.nearestWithin(p + ray * (k * d), 0.75f * d) >= 0) {
        ++violations;
        break;
      }
    }
  }
  return violations;
}

int Verifier::bestSceneMatch(const Eigen::Vector3f& p, const Eigen::Vector3f& n, float* d) const {
  int best = -1;
  float best_d2 = threshold_ * threshold_;
  scene_grid_.forEachWithin(p, threshold_, [&](int j, float position_d2) {
    // Eq. (2): d(i, j)² = |p_i − p_j|² + v |n_i − n_j|²; equal distances go to the smaller
    // index (the grid visits cells in no particular order).
    const float d2 = position_d2 + normal_weight_ * (n - scene_.normals[j]).squaredNorm();
    if (d2 < best_d2 || (d2 == best_d2 && best >= 0 && j < best)) {
      best_d2 = d2;
      best = j;
    }
  });
  *d = std::sqrt(best_d2);
  return best;
}

std::vector<std::pair<int, int>> Verifier::spread(
    const Eigen::Matrix4f& T, const std::vector<std::pair<int, int>>& seeds) const {
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  std::vector<int> match(model_.size(), -2);  // -2 unvisited, -1 visited and invalid
  std::deque<int> queue;
  std::vector<std::pair<int, int>> pairs;
  auto tryModel = [&](int i) {
    if (match[i] != -2) return;
    float d;
    const int j = bestSceneMatch(R * model_.points[i] + t, R * model_.normals[i], &d);
    match[i] = j;
    if (j >= 0) {
      pairs.emplace_back(i, j);
      queue.push_back(i);
    }
  };
  for (const auto& seed : seeds) {
    const int i = seed.first, j = seed.second;
    const Eigen::Vector3f p = R * model_.points[i] + t, n = R * model_.normals[i];
    const float d2 = (p - scene_.points[j]).squaredNorm() +
                     normal_weight_ * (n - scene_.normals[j]).squaredNorm();
    if (d2 < threshold_ * threshold_) tryModel(i);  // a valid seed pair starts the spreading
  }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    for (int k : model_graph_.neighbors(i)) tryModel(k);
  }
  return pairs;
}

std::vector<std::pair<int, int>> Verifier::matchAll(const Eigen::Matrix4f& T) const {
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < model_.size(); ++i) {
    float d;
    const int j = bestSceneMatch(R * model_.points[i] + t, R * model_.normals[i], &d);
    if (j >= 0) pairs.emplace_back(static_cast<int>(i), j);
  }
  return pairs;
}

VerificationResult Verifier::verify(const Eigen::Matrix4f& T_scene_model,
                                    const std::vector<std::pair<int, int>>& seeds) const {
  VerificationResult result;
  result.T_scene_model = T_scene_model;
  if (!params_.validate() || model_.size() == 0) return result;
  result.pairs = spread(T_scene_model, seeds);
  for (int it = 0; it < params_.refine_iterations && result.pairs.size() >= 3; ++it) {
    // Fit on the pairs closer than d only: pairs near the edge of the visible part (hidden model
    // samples matched to the rim) are up to the 2 d threshold off and would bias the fit.
    const Eigen::Matrix3f R = result.T_scene_model.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = result.T_scene_model.topRightCorner<3, 1>();
    const float fit_radius2 = params_.resolution * params_.resolution;
    std::vector<Eigen::Vector3f> src, dst;
    for (const auto& [i, j] : result.pairs) {
      if ((R * model_.points[i] + t - scene_.points[j]).squaredNorm() > fit_radius2) continue;
      src.push_back(model_.points[i]);
      dst.push_back(scene_.points[j]);
    }
    Eigen::Matrix4f refined;
    if (!estimateRigidTransform(src, dst, refined)) break;
    auto pairs = spread(refined, result.pairs);
    // The least-squares pose fits the valid pairs better than the group's pose; keep it unless
    // it lost a large part of them (a sign that the hypothesis slid off the object).
    if (pairs.size() < 0.9 * result.pairs.size()) break;
    const bool changed = pairs != result.pairs;
    result.T_scene_model = refined;
    result.pairs = std::move(pairs);
    if (!changed) break;
  }
  double sum = 0.0;
  const Eigen::Matrix3f R = result.T_scene_model.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = result.T_scene_model.topRightCorner<3, 1>();
  for (const auto& [i, j] : result.pairs)
    sum += (R * model_.points[i] + t - scene_.points[j]).squaredNorm();
  result.rms =
      result.pairs.empty() ? 0.f : static_cast<float>(std::sqrt(sum / result.pairs.size()));
  result.valid_fraction = static_cast<float>(result.pairs.size()) / model_.size();
  // A pose is only determined when the verified surface is not a single plane: on a plane the
  // in-plane translation and rotation are free, so a model face lying on any flat part of the
  // scene (a table, a wall) would verify. The spread of the verified normals measures it: the
  // second eigenvalue of their scatter matrix over the first.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& pair : result.pairs) {
    const Eigen::Vector3d n = model_.normals[pair.first].cast<double>();
    scatter += n * n.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  result.normal_spread = ev[2] > 0.0 ? static_cast<float>(ev[1] / ev[2]) : 0.f;
  result.accepted = result.valid_fraction > params_.min_valid_fraction &&
                    result.normal_spread >= params_.min_normal_spread;
  if (result.accepted && params_.has_viewpoint) {
    result.free_space_violations = countFreeSpaceViolations(result.T_scene_model, result.pairs);
    if (result.free_space_violations >
        params_.max_free_space_violations * static_cast<float>(result.pairs.size()))
      result.accepted = false;
  }
  return result;
}

}  // namespace pcl_spinrec
