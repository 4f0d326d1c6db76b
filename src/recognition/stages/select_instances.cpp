// selectInstances(): the accepted hypotheses, best first, checked along the scanner's lines of
// sight, turned to the best near-symmetric pose and merged (stage 4 of recognizeInstances()).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "pcl_spinrec/core/recognition.h"

namespace pcl_spinrec {

namespace {

/// Near-symmetric turns are compared by their pairs within d / kTightPairDivisor of the scene
/// surface along its normal (tighter than the sampling's tangential offsets of up to d / 2).
constexpr float kTightPairDivisor = 3.f;
/// Rounds of the verifier's least-squares refinement of each turned pose (each from all the
/// pairs the previous pose matches).
constexpr int kTurnRefinementRounds = 4;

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

/// Turns the poses of a near-symmetric model (nearSymmetricTurns()) are compared with.
using Turns = std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>>;

/// The verification pairs of `v` within `tight` of the scene surface along its normal.
std::size_t tightPairs(const VerificationResult& v, const OrientedPoints& model,
                       const OrientedPoints& scene, float tight) {
  const Eigen::Matrix3f R = v.T_scene_model.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = v.T_scene_model.topRightCorner<3, 1>();
  std::size_t n = 0;
  for (const auto& [i, j] : v.pairs)
    n += std::abs(scene.normals[j].dot(R * model.points[i] + t - scene.points[j])) < tight;
  return n;
}

/// `start` refined by kTurnRefinementRounds rounds of the verifier, each from all the pairs the
/// previous pose matches.
VerificationResult refinedFrom(const Verifier& verifier, const Eigen::Matrix4f& start) {
  VerificationResult alt = verifier.verify(start, verifier.matchAll(start));
  for (int round = 1; round < kTurnRefinementRounds && alt.pairs.size() >= 3; ++round)
    alt = verifier.verify(alt.T_scene_model, verifier.matchAll(alt.T_scene_model));
  return alt;
}

/// Replaces `current` by the best of its turns when that has more than symmetry_min_gain x its
/// tight pairs. Alternatives are refined by the verifier (least squares on their pairs) and
/// compared by the pairs that fit tightly along the scene normal: at the 2 d match threshold a
/// carton turned by a quarter turn still covers its visible faces, and point to point, the
/// sampling's tangential offsets (up to d / 2) hide the turned box's faces standing 1-2 d off.
/// Every turn, the identity included, is refined the same way before the counts are compared:
/// the hypothesis itself comes from its group's seeds only, and against turns refined from all
/// their matches it lost.
void bestTurn(VerificationResult& current, const Turns& turns, const Verifier& verifier,
              const OrientedPoints& model, const OrientedPoints& scene,
              const RecognitionParams& params, int threads) {
  const float tight = params.sampling_interval / kTightPairDivisor;
  const Eigen::Matrix4f T = current.T_scene_model;
  // The pose itself (k = 0) and its turns, refined in parallel; a turned pose starts up to a
  // box-size difference off.
  std::vector<VerificationResult> refined(turns.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t k = 0; k < turns.size(); ++k)
    refined[k] = refinedFrom(verifier, k == 0 ? T : Eigen::Matrix4f(T * turns[k]));
  const VerificationResult& own = refined[0];
  const std::size_t base = std::max(tightPairs(current, model, scene, tight),
                                    own.accepted ? tightPairs(own, model, scene, tight) : 0);
  std::size_t best = base;
  VerificationResult best_alt;
  for (std::size_t k = 1; k < turns.size(); ++k) {
    VerificationResult& alt = refined[k];
    const std::size_t n = alt.accepted ? tightPairs(alt, model, scene, tight) : 0;
    if (n > best) {
      best = n;
      best_alt = std::move(alt);
    }
  }
  if (best > params.symmetry_min_gain * static_cast<double>(base)) current = std::move(best_alt);
}

/// Line-of-sight test of a candidate instance (RecognitionParams::line_of_sight_test).
bool seenConsistently(const VerificationResult& candidate, const Verifier& verifier,
                      const VerificationParams& verification, const RecognitionParams& params) {
  if (!params.line_of_sight_test || !verification.has_viewpoint) return true;
  const int allowed = static_cast<int>(verification.max_free_space_violations *
                                       static_cast<float>(candidate.pairs.size()));
  const LineOfSight sight = verifier.lineOfSight(candidate.T_scene_model, candidate.pairs, allowed);
  return sight.violations() <= allowed &&
         sight.surface_behind <= static_cast<int>(params.line_of_sight_max_see_through *
                                                  static_cast<float>(candidate.pairs.size()));
}

/// The distinct scene samples of the pairs of `v`, ascending.
using SceneInliers = std::vector<int>;

SceneInliers sceneInliersOf(const VerificationResult& v) {
  SceneInliers out;
  out.reserve(v.pairs.size());
  for (const auto& pair : v.pairs) out.push_back(pair.second);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// What the line-of-sight test (at the verified pose, else at the refined one) made of a
/// candidate.
enum class Sight { kSeen, kUnseen, kDuplicate };

/// The instances kept so far, their scene inliers, and the tests a candidate goes through.
class Selection {
 public:
  Selection(const Verifier& verifier, const OrientedPoints& model, const OrientedPoints& scene,
            const RecognitionParams& params, int threads, RecognitionResult& result)
      : verifier_(verifier),
        model_(model),
        scene_(scene),
        params_(params),
        result_(result),
        verification_(params.verification),
        // Near-symmetric models: the best of the bounding-box turns of each accepted hypothesis
        // that is not a duplicate of a better one (turning costs a few verifications, so only
        // those).
        turns_(nearSymmetricTurns(model, params.symmetry_extent_tolerance)),
        merge_t_(params.merge_translation > 0.f ? params.merge_translation
                                                : 4.f * params.sampling_interval),
        threads_(threads) {
    verification_.resolution = params.sampling_interval;
  }

  /// A kept instance has pose `T` (within merge_translation and merge_rotation_deg).
  bool samePoseKept(const Eigen::Matrix4f& T) const {
    for (const auto& other : result_.instances)
      if (translationDifference(other.T_scene_model, T) < merge_t_ &&
          rotationDifferenceDeg(other.T_scene_model, T) < params_.merge_rotation_deg)
        return true;
    return false;
  }

  /// The pose of a kept instance, or more than merge_shared_fraction of its scene inliers.
  bool duplicatesKept(const VerificationResult& v, const SceneInliers& inliers) const {
    if (samePoseKept(v.T_scene_model)) return true;
    for (std::size_t k = 0; k < kept_scene_inliers_.size(); ++k) {
      const std::vector<bool>& kept = kept_scene_inliers_[k];
      std::size_t shared = 0;
      for (int s : inliers) shared += kept[static_cast<std::size_t>(s)];
      const std::size_t smaller = std::min(inliers.size(), kept_inlier_counts_[k]);
      if (smaller > 0 && shared > params_.merge_shared_fraction * smaller) return true;
    }
    return false;
  }

  /// The line-of-sight test of `v`; when it fails and line_of_sight_refine is set, `v` is
  /// refined (and `inliers` with it) when that keeps it accepted with no fewer pairs, and
  /// checked again against the kept instances and the test.
  Sight sight(VerificationResult& v, SceneInliers& inliers) const {
    if (seen(v)) return Sight::kSeen;
    if (!params_.line_of_sight_refine) return Sight::kUnseen;
    VerificationResult refined = refinedFrom(verifier_, v.T_scene_model);
    if (!refined.accepted || refined.pairs.size() < v.pairs.size()) return Sight::kUnseen;
    v = std::move(refined);
    inliers = sceneInliersOf(v);
    if (duplicatesKept(v, inliers)) return Sight::kDuplicate;
    return seen(v) ? Sight::kSeen : Sight::kUnseen;
  }

  /// `v` turned to its best near-symmetric pose, when the turn passes the line-of-sight test
  /// and, with symmetry_see_through_check, the scanner would not have seen through a larger
  /// fraction of its pairs than of `v`'s (else it stays as it is: it passed). False when the
  /// turned pose is a kept instance's.
  bool turnIfBetter(VerificationResult& v, SceneInliers& inliers) const {
    if (turns_.size() <= 1) return true;
    VerificationResult turned = v;
    bestTurn(turned, turns_, verifier_, model_, scene_, params_, threads_);
    if (turned.T_scene_model == v.T_scene_model) return true;
    if (samePoseKept(turned.T_scene_model)) return false;
    if (seen(turned) && !seesThroughMore(turned, v)) {
      v = std::move(turned);
      inliers = sceneInliersOf(v);
    }
    return true;
  }

  void keep(const VerificationResult& v, const SceneInliers& inliers,
            std::vector<SimilarityCorrespondence> group) {
    RecognizedInstance instance;
    instance.T_scene_model = v.T_scene_model;
    instance.score = v.valid_fraction;
    instance.inliers = static_cast<int>(v.pairs.size());
    instance.rms = v.rms;
    instance.inlier_pairs = v.pairs;
    instance.correspondences = std::move(group);
    result_.instances.push_back(std::move(instance));
    std::vector<bool> mask(scene_.size(), false);
    for (int s : inliers) mask[static_cast<std::size_t>(s)] = true;
    kept_scene_inliers_.push_back(std::move(mask));
    kept_inlier_counts_.push_back(inliers.size());
  }

 private:
  bool seen(const VerificationResult& v) const {
    return seenConsistently(v, verifier_, verification_, params_);
  }

  /// The see-through of `turned` (its samples with scan surface behind them on the ray, per
  /// valid pair) exceeds that of `v` (RecognitionParams::symmetry_see_through_check).
  bool seesThroughMore(const VerificationResult& turned, const VerificationResult& v) const {
    if (!params_.symmetry_see_through_check || !params_.line_of_sight_test ||
        !verification_.has_viewpoint || turned.pairs.empty() || v.pairs.empty())
      return false;
    const LineOfSight a = verifier_.lineOfSight(turned.T_scene_model, turned.pairs);
    const LineOfSight b = verifier_.lineOfSight(v.T_scene_model, v.pairs);
    // a / |turned| > b / |v|, in integers.
    return static_cast<long long>(a.surface_behind) * static_cast<long long>(v.pairs.size()) >
           static_cast<long long>(b.surface_behind) * static_cast<long long>(turned.pairs.size());
  }

  const Verifier& verifier_;
  const OrientedPoints &model_, &scene_;
  const RecognitionParams& params_;
  RecognitionResult& result_;
  VerificationParams verification_;
  const Turns turns_;
  const float merge_t_;
  const int threads_;  // OpenMP threads of the turns' refinement
  // Per kept instance, its scene inliers as a mask over the scene samples, and their number.
  std::vector<std::vector<bool>> kept_scene_inliers_;
  std::vector<std::size_t> kept_inlier_counts_;
};

}  // namespace

void selectInstances(std::vector<VerificationResult>& verified, const Hypotheses& hypotheses,
                     const std::vector<SimilarityCorrespondence>& correspondences,
                     const Verifier& verifier, const OrientedPoints& model,
                     const OrientedPoints& scene, const RecognitionParams& params,
                     const ExecutionContext& ctx, RecognitionResult& result) {
  Selection selection(verifier, model, scene, params,
                      ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads(), result);
  // 4. Accepted hypotheses, best first; duplicates of one instance merged into the best.
  std::vector<int> order;
  for (int h = 0; h < hypotheses.count; ++h)
    if (verified[h].accepted) order.push_back(h);
  result.hypotheses_accepted = order.size();
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return verified[a].pairs.size() > verified[b].pairs.size();
  });
  for (int h : order) {
    if (ctx.cancelled()) break;
    VerificationResult& v = verified[h];
    SceneInliers inliers = sceneInliersOf(v);
    if (selection.duplicatesKept(v, inliers)) continue;
    // A pose the scanner would have seen through is no instance: tested before turning, and
    // the turn again after.
    const Sight sight = selection.sight(v, inliers);
    if (sight == Sight::kDuplicate) continue;
    if (sight == Sight::kUnseen) {
      ++result.rejected_line_of_sight;
      continue;
    }
    if (!selection.turnIfBetter(v, inliers)) continue;
    std::vector<SimilarityCorrespondence> group;
    for (int m : hypotheses.groups.groups[h].members) group.push_back(correspondences[m]);
    selection.keep(v, inliers, std::move(group));
    if (params.max_instances > 0 &&
        static_cast<int>(result.instances.size()) >= params.max_instances)
      break;
  }
}

}  // namespace pcl_spinrec
