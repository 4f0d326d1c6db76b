#include "pcl_spinrec/core/recognition.h"

#include <omp.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_set>

namespace pcl_spinrec {

namespace {
double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

double rotationDifferenceDeg(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  const Eigen::Matrix3d r =
      a.topLeftCorner<3, 3>().cast<double>().transpose() * b.topLeftCorner<3, 3>().cast<double>();
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

double translationDifference(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  return (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).cast<double>().norm();
}

bool RecognitionParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(sampling_interval > 0.f) || !std::isfinite(sampling_interval))
    return fail("sampling_interval (d, input units) must be > 0 (got " +
                std::to_string(sampling_interval) + ")");
  if (!correspondences.validate(why)) return false;
  if (!(symmetry_extent_tolerance >= 0.f) || !std::isfinite(symmetry_extent_tolerance))
    return fail("symmetry_extent_tolerance must be finite and >= 0");
  if (!(symmetry_min_gain >= 1.f) || !std::isfinite(symmetry_min_gain))
    return fail("symmetry_min_gain must be finite and >= 1");
  GroupingParams g = grouping;
  g.resolution = sampling_interval;
  if (!g.validate(why)) return false;
  VerificationParams v = verification;
  v.resolution = sampling_interval;
  if (!v.validate(why)) return false;
  if (max_hypotheses <= 0)
    return fail("max_hypotheses must be > 0 (got " + std::to_string(max_hypotheses) + ")");
  if (!(merge_translation >= 0.f) || !std::isfinite(merge_translation))
    return fail("merge_translation must be finite and >= 0 (0 = 4 d), got " +
                std::to_string(merge_translation));
  if (!(merge_rotation_deg >= 0.f) || !std::isfinite(merge_rotation_deg))
    return fail("merge_rotation_deg must be finite and >= 0, got " +
                std::to_string(merge_rotation_deg));
  if (!(merge_shared_fraction >= 0.f && merge_shared_fraction <= 1.f))
    return fail("merge_shared_fraction must be in [0, 1], got " +
                std::to_string(merge_shared_fraction));
  if (max_instances < 0) return fail("max_instances must be >= 0 (0 = all)");
  if (!(line_of_sight_max_see_through >= 0.f && line_of_sight_max_see_through <= 1.f))
    return fail("line_of_sight_max_see_through must be in [0, 1]");
  return true;
}

namespace {

// The axis-aligned rotations (the cube's 24) about the bounding-box centre of the model samples
// whose turned box extents agree with the box's within `tolerance` (relative); identity first.
std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> nearSymmetricTurns(
    const OrientedPoints& model, float tolerance) {
  std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> out;
  out.push_back(Eigen::Matrix4f::Identity());
  if (!(tolerance > 0.f) || model.size() == 0) return out;
  Eigen::Vector3f lo = model.points.front(), hi = lo;
  for (const auto& p : model.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f extent = hi - lo, centre = 0.5f * (lo + hi);
  if (!(extent.minCoeff() >= 0.f) || !(extent.maxCoeff() > 0.f)) return out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& perm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3f R = Eigen::Matrix3f::Zero();
      for (int r = 0; r < 3; ++r) R(r, perm[r]) = (signs >> r) & 1 ? -1.f : 1.f;
      if (R.determinant() < 0.f || R.isIdentity()) continue;
      const Eigen::Vector3f turned = (R * extent).cwiseAbs();
      if (((turned - extent).cwiseAbs().array() > tolerance * extent.maxCoeff()).any()) continue;
      Eigen::Matrix4f S = Eigen::Matrix4f::Identity();
      S.topLeftCorner<3, 3>() = R;
      S.topRightCorner<3, 1>() = centre - R * centre;
      out.push_back(S);
    }
  return out;
}

}  // namespace

RecognitionResult recognizeInstances(const RecognitionInput& input,
                                     const RecognitionParams& params) {
  RecognitionResult result;
  std::string why;
  if (!params.validate(&why)) {
    result.reason = "invalid recognition parameters: " + why;
    return result;
  }
  if (!input.model || !input.scene || !input.model_images || !input.scene_images ||
      input.model_image_points.size() != static_cast<std::size_t>(input.model_images->rows()) ||
      input.scene_image_points.size() != static_cast<std::size_t>(input.scene_images->rows())) {
    result.reason = "recognition input is incomplete (samples, images and their point indices)";
    return result;
  }
  const OrientedPoints& model = *input.model;
  const OrientedPoints& scene = *input.scene;
  if (model.size() < 3) {
    result.reason =
        "the model has " + std::to_string(model.size()) + " samples; a pose needs at least 3";
    return result;
  }

  // 1. Correspondences between spin images (§3.2, §4.4); rows -> sample indices.
  // Their largest buffers: the model x distribution-sample similarity matrices (fine and
  // coarse) and one tile set per thread.
  {
    const double rows = static_cast<double>(input.model_images->rows());
    const double sampled = std::min<double>(static_cast<double>(input.scene_images->rows()),
                                            params.correspondences.distribution_sample);
    const auto& sim = params.correspondences.similarity;
    const double bytes =
        4.0 * (2.0 * rows * sampled +
               8.0 * double(sim.model_tile) * double(sim.scene_tile) *
                   (sim.num_threads > 0 ? sim.num_threads : omp_get_max_threads()));
    if (!checkMemoryBudget("the spin-image comparison", bytes,
                           std::to_string(input.model_images->rows()) + " model images x " +
                               std::to_string(static_cast<long long>(sampled)) +
                               " sampled scene images",
                           params.max_memory_bytes, &why)) {
      result.reason = why;
      result.out_of_memory_budget = true;
      return result;
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  CorrespondenceParams cp = params.correspondences;
  cp.similarity.cancel = params.cancel;
  const CorrespondenceResult found = findCorrespondences(
      *input.model_images, *input.scene_images, input.model_coarse, input.scene_coarse, cp);
  if (isCancelled(params.cancel)) {
    result.reason = cancelledReason();
    result.cancelled = true;
    return result;
  }
  result.lambda = found.lambda;
  result.coarse_lambda = found.coarse_lambda;
  result.comparison_flops = found.flops;
  result.fine_pairs = found.fine_pairs;
  result.coarse_pairs = found.coarse_pairs;
  std::vector<SimilarityCorrespondence> correspondences = found.correspondences;
  for (auto& c : correspondences) {
    c.model = input.model_image_points[c.model];
    c.scene = input.scene_image_points[c.scene];
  }
  result.correspondences = correspondences.size();
  result.matches = correspondences;
  result.seconds_correspondences = secondsSince(t0);
  if (correspondences.empty()) {
    result.reason = found.reason.empty() ? "no correspondences" : found.reason;
    return result;
  }

  // 2. Geometric-consistency groups with a pose each: two n x n float matrices.
  {
    const double n = static_cast<double>(correspondences.size());
    if (!checkMemoryBudget("the geometric-consistency grouping", 8.0 * n * n,
                           std::to_string(correspondences.size()) +
                               " correspondences (correspondences.max_correspondences)",
                           params.max_memory_bytes, &why)) {
      result.reason = why;
      result.out_of_memory_budget = true;
      return result;
    }
  }
  GroupingParams grouping = params.grouping;
  grouping.resolution = params.sampling_interval;
  grouping.num_threads = params.correspondences.similarity.num_threads;
  t0 = std::chrono::steady_clock::now();
  const GroupingResult groups = groupCorrespondences(correspondences, model, scene, grouping);
  result.groups = groups.groups.size();
  result.seconds_grouping = secondsSince(t0);
  t0 = std::chrono::steady_clock::now();
  if (isCancelled(params.cancel)) {
    result.reason = cancelledReason();
    result.cancelled = true;
    return result;
  }
  if (groups.groups.empty()) {
    result.reason = groups.reason;
    return result;
  }

  // 3. Verification, Eq. (2), of the largest groups.
  VerificationParams verification = params.verification;
  verification.resolution = params.sampling_interval;
  const Verifier verifier(model, scene, verification);
  const int hypotheses = std::min<int>(params.max_hypotheses, groups.groups.size());
  // Groups whose poses agree within d and 3 degrees are one hypothesis: the largest is verified,
  // with the seeds of all of them (on simulated case 1 a carton's pose came from up to a hundred
  // groups).
  std::vector<std::vector<std::pair<int, int>>> seeds(hypotheses);
  std::vector<int> representatives;
  for (int h = 0; h < hypotheses; ++h) {
    const Eigen::Matrix4f& T = groups.groups[h].T_scene_model;
    int same = -1;
    for (int r : representatives) {
      const Eigen::Matrix4f& Tr = groups.groups[r].T_scene_model;
      if (translationDifference(T, Tr) < params.sampling_interval &&
          rotationDifferenceDeg(T, Tr) < 3.0) {
        same = r;
        break;
      }
    }
    if (same < 0) {
      representatives.push_back(h);
      same = h;
    }
    for (int m : groups.groups[h].members)
      seeds[same].emplace_back(correspondences[m].model, correspondences[m].scene);
  }
  std::vector<VerificationResult> verified(hypotheses);
  const int threads = params.correspondences.similarity.num_threads > 0
                          ? params.correspondences.similarity.num_threads
                          : omp_get_max_threads();
  const int distinct = static_cast<int>(representatives.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int k = 0; k < distinct; ++k) {
    if (isCancelled(params.cancel)) continue;
    const int h = representatives[k];
    verified[h] = verifier.verify(groups.groups[h].T_scene_model, seeds[h]);
  }
  result.hypotheses_verified = representatives.size();
  if (isCancelled(params.cancel)) {
    result.reason = cancelledReason();
    result.cancelled = true;
    return result;
  }

  // Near-symmetric models: the best of the bounding-box turns of each accepted hypothesis
  // that is not a duplicate of a better one (turning costs a few verifications, so only those).
  const std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>> turns =
      nearSymmetricTurns(model, params.symmetry_extent_tolerance);
  auto bestTurn = [&](VerificationResult& current) {
    // Alternatives are refined by the verifier (least squares on their pairs) and compared by
    // the pairs that fit tightly along the scene normal (point-to-plane distance below d / 3):
    // at the 2 d match threshold a carton turned by a quarter turn still covers its visible
    // faces, and point to point, the sampling's tangential offsets (up to d / 2) hide the
    // turned box's faces standing 1-2 d off (simulated case 1: the right turns have 3-5% more
    // such pairs; counted point to point, the wrong turn of one carton had the most).
    const float tight = params.sampling_interval / 3.f;
    auto tightPairs = [&](const VerificationResult& v) {
      const Eigen::Matrix3f R = v.T_scene_model.topLeftCorner<3, 3>();
      const Eigen::Vector3f t = v.T_scene_model.topRightCorner<3, 1>();
      std::size_t n = 0;
      for (const auto& [i, j] : v.pairs)
        n += std::abs(scene.normals[j].dot(R * model.points[i] + t - scene.points[j])) < tight;
      return n;
    };
    // Every turn, the identity included, is refined the same way before the counts are
    // compared: the hypothesis itself comes from its group's seeds only, and against turns
    // refined from all their matches it lost (simulated case 2: the jig's right pose, from its
    // group, had 752 tight pairs; the half turn, refined, 1095; the right pose refined, 1369).
    const Eigen::Matrix4f T = current.T_scene_model;
    auto refined = [&](const Eigen::Matrix4f& start) {
      VerificationResult alt = verifier.verify(start, verifier.matchAll(start));
      for (int round = 1; round < 4 && alt.pairs.size() >= 3; ++round)
        alt = verifier.verify(alt.T_scene_model, verifier.matchAll(alt.T_scene_model));
      return alt;
    };
    const VerificationResult own = refined(T);
    const std::size_t base = std::max(tightPairs(current), own.accepted ? tightPairs(own) : 0);
    std::size_t best = base;
    VerificationResult best_alt;
    for (std::size_t k = 1; k < turns.size(); ++k) {
      // A turned pose starts up to a box-size difference off: a few rounds of the verifier's
      // refinement, each from all the pairs the previous pose matches.
      VerificationResult alt = refined(T * turns[k]);
      const std::size_t n = alt.accepted ? tightPairs(alt) : 0;
      if (n > best) {
        best = n;
        best_alt = std::move(alt);
      }
    }
    if (best > params.symmetry_min_gain * static_cast<double>(base)) current = std::move(best_alt);
  };

  // Line-of-sight test of a candidate instance (RecognitionParams::line_of_sight_test).
  auto seenConsistently = [&](const VerificationResult& candidate) {
    if (!params.line_of_sight_test || !verification.has_viewpoint) return true;
    const int allowed = static_cast<int>(verification.max_free_space_violations *
                                         static_cast<float>(candidate.pairs.size()));
    const LineOfSight sight =
        verifier.lineOfSight(candidate.T_scene_model, candidate.pairs, allowed);
    return sight.violations() <= allowed &&
           sight.surface_behind <= static_cast<int>(params.line_of_sight_max_see_through *
                                                    static_cast<float>(candidate.pairs.size()));
  };

  // 4. Accepted hypotheses, best first; duplicates of one instance merged into the best.
  std::vector<int> order;
  for (int h = 0; h < hypotheses; ++h)
    if (verified[h].accepted) order.push_back(h);
  result.hypotheses_accepted = order.size();
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return verified[a].pairs.size() > verified[b].pairs.size();
  });
  const float merge_t =
      params.merge_translation > 0.f ? params.merge_translation : 4.f * params.sampling_interval;
  std::vector<std::unordered_set<int>> kept_scene_inliers;
  for (int h : order) {
    if (isCancelled(params.cancel)) break;
    const VerificationResult& v = verified[h];
    std::unordered_set<int> inliers;
    for (const auto& pair : v.pairs) inliers.insert(pair.second);
    bool duplicate = false;
    for (std::size_t k = 0; k < result.instances.size() && !duplicate; ++k) {
      const auto& other = result.instances[k];
      if (translationDifference(other.T_scene_model, v.T_scene_model) < merge_t &&
          rotationDifferenceDeg(other.T_scene_model, v.T_scene_model) < params.merge_rotation_deg)
        duplicate = true;
      std::size_t shared = 0;
      for (int s : inliers) shared += kept_scene_inliers[k].count(s);
      const std::size_t smaller = std::min(inliers.size(), kept_scene_inliers[k].size());
      if (smaller > 0 && shared > params.merge_shared_fraction * smaller) duplicate = true;
    }
    if (duplicate) continue;
    // A pose the scanner would have seen through is no instance, nor is any turn of it (those
    // cover the same space but for a few d): tested before turning, and again after.
    if (!seenConsistently(v)) {
      ++result.rejected_line_of_sight;
      continue;
    }
    if (turns.size() > 1) {
      VerificationResult turned = verified[h];
      bestTurn(turned);
      if (turned.T_scene_model != v.T_scene_model) {
        // The turned pose may be one already kept.
        bool same = false;
        for (const auto& other : result.instances)
          same =
              same || (translationDifference(other.T_scene_model, turned.T_scene_model) < merge_t &&
                       rotationDifferenceDeg(other.T_scene_model, turned.T_scene_model) <
                           params.merge_rotation_deg);
        if (same) continue;
        if (!seenConsistently(turned)) {
          ++result.rejected_line_of_sight;
          continue;
        }
        verified[h] = std::move(turned);
        inliers.clear();
        for (const auto& pair : verified[h].pairs) inliers.insert(pair.second);
      }
    }
    RecognizedInstance instance;
    instance.T_scene_model = v.T_scene_model;
    instance.score = v.valid_fraction;
    instance.inliers = static_cast<int>(v.pairs.size());
    instance.rms = v.rms;
    instance.inlier_pairs = v.pairs;
    for (int m : groups.groups[h].members) instance.correspondences.push_back(correspondences[m]);
    result.instances.push_back(std::move(instance));
    kept_scene_inliers.push_back(std::move(inliers));
    if (params.max_instances > 0 &&
        static_cast<int>(result.instances.size()) >= params.max_instances)
      break;
  }
  // Verification's time includes the selection (turns and line-of-sight tests).
  result.seconds_verification = secondsSince(t0);
  if (isCancelled(params.cancel)) {
    result.instances.clear();
    result.reason = cancelledReason();
    result.cancelled = true;
    return result;
  }
  if (result.instances.empty())
    result.reason = "no pose hypothesis passed verification (" +
                    std::to_string(result.hypotheses_verified) + " verified)";
  return result;
}

}  // namespace pcl_spinrec
