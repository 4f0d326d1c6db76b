#include "pcl_spinrec/core/recognition.h"

#include <omp.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_set>

#include "pcl_spinrec/core/resource_guard.h"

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

/// Groups whose poses differ by less than this many d and kHypothesisClusterDeg degrees are one
/// hypothesis (the largest is verified with the seeds of all of them).
constexpr float kHypothesisClusterD = 1.f;
constexpr double kHypothesisClusterDeg = 3.0;

/// OpenMP threads of the stages: the context's (0 = all cores).
int stageThreads(const ExecutionContext& ctx) {
  return ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
}

bool stopIfCancelled(const ExecutionContext& ctx, RecognitionResult& result) {
  if (!ctx.cancelled()) return false;
  result.reason = cancelledReason();
  result.cancelled = true;
  return true;
}

/// `found` as the correspondence stage's result: image rows -> sample indices, its statistics.
std::vector<SimilarityCorrespondence> takeCorrespondences(const RecognitionInput& input,
                                                          const CorrespondenceResult& found,
                                                          RecognitionResult& result) {
  result.lambda = found.lambda;
  result.coarse_lambda = found.coarse_lambda;
  result.comparison_flops = found.flops;
  result.fine_pairs = found.fine_pairs;
  result.coarse_pairs = found.coarse_pairs;
  std::vector<SimilarityCorrespondence> correspondences = found.correspondences;
  for (auto& c : correspondences) {  // image rows -> sample indices
    c.model = input.model_image_points[c.model];
    c.scene = input.scene_image_points[c.scene];
  }
  result.correspondences = correspondences.size();
  result.matches = correspondences;
  result.seconds_correspondences = found.seconds;
  if (correspondences.empty())
    result.reason = found.reason.empty() ? "no correspondences" : found.reason;
  return correspondences;
}

}  // namespace

double comparisonBytes(double model_rows, double scene_rows, const CorrespondenceParams& params,
                       const ExecutionContext& ctx) {
  const double sampled =
      std::min<double>(scene_rows, static_cast<double>(params.distribution_sample));
  const SimilarityParams& sim = params.similarity;
  return 4.0 * (2.0 * model_rows * sampled +
                8.0 * double(sim.model_tile) * double(sim.scene_tile) * stageThreads(ctx));
}

std::vector<SimilarityCorrespondence> findInstanceCorrespondences(const RecognitionInput& input,
                                                                  const RecognitionParams& params,
                                                                  const ExecutionContext& ctx,
                                                                  RecognitionResult& result) {
  if (input.found) {
    if (stopIfCancelled(ctx, result)) return {};
    return takeCorrespondences(input, *input.found, result);
  }
  std::string why;
  const double sampled = std::min<double>(static_cast<double>(input.scene_images->rows()),
                                          params.correspondences.distribution_sample);
  const double bytes =
      comparisonBytes(static_cast<double>(input.model_images->rows()),
                      static_cast<double>(input.scene_images->rows()), params.correspondences, ctx);
  if (!checkMemoryBudget("the spin-image comparison", bytes,
                         std::to_string(input.model_images->rows()) + " model images x " +
                             std::to_string(static_cast<long long>(sampled)) +
                             " sampled scene images",
                         ctx.max_memory_bytes, &why)) {
    result.reason = why;
    result.out_of_memory_budget = true;
    return {};
  }
  const CorrespondenceResult found =
      findCorrespondences(*input.model_images, *input.scene_images, input.model_coarse,
                          input.scene_coarse, params.correspondences, ctx);
  if (stopIfCancelled(ctx, result)) return {};
  return takeCorrespondences(input, found, result);
}

bool hypothesize(const std::vector<SimilarityCorrespondence>& correspondences,
                 const OrientedPoints& model, const OrientedPoints& scene,
                 const RecognitionParams& params, const ExecutionContext& ctx, Hypotheses& out,
                 RecognitionResult& result) {
  // Two n x n float matrices: an upper bound (the grouping keeps the consistent pairs only).
  std::string why;
  const double n = static_cast<double>(correspondences.size());
  if (!checkMemoryBudget("the geometric-consistency grouping", 8.0 * n * n,
                         std::to_string(correspondences.size()) +
                             " correspondences (correspondences.max_correspondences)",
                         ctx.max_memory_bytes, &why)) {
    result.reason = why;
    result.out_of_memory_budget = true;
    return false;
  }
  GroupingParams grouping = params.grouping;
  grouping.resolution = params.sampling_interval;
  const auto t0 = std::chrono::steady_clock::now();
  out.groups = groupCorrespondences(correspondences, model, scene, grouping, ctx);
  result.groups = out.groups.groups.size();
  result.seconds_grouping = secondsSince(t0);
  if (stopIfCancelled(ctx, result)) return false;
  if (out.groups.groups.empty()) {
    result.reason = out.groups.reason;
    return false;
  }
  // Groups whose poses agree (kHypothesisClusterD, kHypothesisClusterDeg) are one hypothesis:
  // the largest is verified, with the seeds of all of them (a pose can come from a hundred
  // groups).
  const auto& groups = out.groups.groups;
  out.count = std::min<int>(params.max_hypotheses, groups.size());
  out.seeds.assign(out.count, {});
  out.representatives.clear();
  for (int h = 0; h < out.count; ++h) {
    const Eigen::Matrix4f& T = groups[h].T_scene_model;
    int same = -1;
    for (int r : out.representatives) {
      const Eigen::Matrix4f& Tr = groups[r].T_scene_model;
      if (translationDifference(T, Tr) < kHypothesisClusterD * params.sampling_interval &&
          rotationDifferenceDeg(T, Tr) < kHypothesisClusterDeg) {
        same = r;
        break;
      }
    }
    if (same < 0) {
      out.representatives.push_back(h);
      same = h;
    }
    for (int m : groups[h].members)
      out.seeds[same].emplace_back(correspondences[m].model, correspondences[m].scene);
  }
  return true;
}

std::vector<VerificationResult> verifyHypotheses(const Hypotheses& hypotheses,
                                                 const Verifier& verifier,
                                                 const ExecutionContext& ctx,
                                                 RecognitionResult& result) {
  std::vector<VerificationResult> verified(hypotheses.count);
  const int distinct = static_cast<int>(hypotheses.representatives.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(stageThreads(ctx))
  for (int k = 0; k < distinct; ++k) {
    if (ctx.cancelled()) continue;
    const int h = hypotheses.representatives[k];
    verified[h] = verifier.verify(hypotheses.groups.groups[h].T_scene_model, hypotheses.seeds[h]);
  }
  result.hypotheses_verified = hypotheses.representatives.size();
  return verified;
}

RecognitionResult recognizeInstances(const RecognitionInput& input, const RecognitionParams& params,
                                     const ExecutionContext& ctx) {
  RecognitionResult result;
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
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
  // 1. Correspondences between spin images (§3.2, §4.4).
  const std::vector<SimilarityCorrespondence> correspondences =
      findInstanceCorrespondences(input, params, ctx, result);
  if (correspondences.empty()) return result;
  // 2. Geometric-consistency groups with a pose each.
  Hypotheses hypotheses;
  if (!hypothesize(correspondences, model, scene, params, ctx, hypotheses, result)) return result;
  // 3. Verification, Eq. (2), of the largest groups.
  const auto t0 = std::chrono::steady_clock::now();
  VerificationParams verification = params.verification;
  verification.resolution = params.sampling_interval;
  const Verifier verifier(model, scene, verification);
  std::vector<VerificationResult> verified = verifyHypotheses(hypotheses, verifier, ctx, result);
  if (stopIfCancelled(ctx, result)) return result;
  // 4. Accepted hypotheses, best first; duplicates of one instance merged into the best.
  selectInstances(verified, hypotheses, correspondences, verifier, model, scene, params, ctx,
                  result);
  // Verification's time includes the selection (turns and line-of-sight tests).
  result.seconds_verification = secondsSince(t0);
  if (stopIfCancelled(ctx, result)) {
    result.instances.clear();
    return result;
  }
  if (result.instances.empty())
    result.reason = "no pose hypothesis passed verification (" +
                    std::to_string(result.hypotheses_verified) + " verified)";
  return result;
}

}  // namespace pcl_spinrec
