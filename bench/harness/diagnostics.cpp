#include "harness/diagnostics.h"

#include <pcl/kdtree/kdtree_flann.h>

#include <set>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/verification.h"

namespace pcl_spinrec::bench {
namespace {

/// The model's symmetries, the identity alone when it has none.
Poses symmetriesOrIdentity(const Case& c) {
  return c.symmetries.empty() ? Poses{Eigen::Matrix4f::Identity()} : c.symmetries;
}

/// True when the true pose `T_true` (up to `symmetries`) maps model point `model_point` within
/// `radius` of `scene_point`.
bool mapsWithin(const Eigen::Matrix4f& T_true, const Poses& symmetries,
                const Eigen::Vector3f& model_point, const Eigen::Vector3f& scene_point,
                float radius) {
  const Eigen::Vector4f mp = model_point.homogeneous();
  for (const auto& sym : symmetries)
    if (((T_true * sym * mp).head<3>() - scene_point).norm() <= radius) return true;
  return false;
}

/// The verification parameters of run `r` of ours on case `c` (its d and the scanner position).
VerificationParams verificationOf(const RecognizerResult& r, const RecognizerParams& p,
                                  const Case& c) {
  VerificationParams vp = p.pipeline.recognition.verification;
  vp.resolution = r.pipeline.sampling_interval;
  vp.has_viewpoint = c.scene.viewpoint.has_value();
  if (vp.has_viewpoint) vp.viewpoint = *c.scene.viewpoint;
  return vp;
}

/// The hypotheses of one run, regrouped for diagnoseGroups().
struct RegroupedRun {
  const SurfaceSamples& model;
  const SurfaceSamples& scene;
  const std::vector<SimilarityCorrespondence>& matches;
  const Hypotheses& hyp;
  const Verifier& verifier;
  Eigen::Vector3f centre;  ///< of the model samples
  float d;                 ///< sampling interval
};

/// True when pose `T` lies near the true pose `T_true` up to `symmetries`: the model centre
/// within 10% of the diameter, the rotation within 15 degrees.
bool nearTruePose(const Eigen::Matrix4f& T, const Eigen::Matrix4f& T_true, const Poses& symmetries,
                  const Eigen::Vector3f& centre, double diameter) {
  bool is_near = false;
  for (const auto& sym : symmetries) {
    const Eigen::Matrix4f Ts = T_true * sym;
    const float dc = ((T.topLeftCorner<3, 3>() * centre + T.topRightCorner<3, 1>()) -
                      (Ts.topLeftCorner<3, 3>() * centre + Ts.topRightCorner<3, 1>()))
                         .norm();
    if (dc <= 0.1 * diameter && rotationDifferenceDeg(T, Ts) <= 15.0) is_near = true;
  }
  return is_near;
}

/// diagnoseGroups()'s "groups" of the target with true pose `T_true`.
json groupsNearTruth(const RegroupedRun& run, const Eigen::Matrix4f& T_true,
                     const Poses& symmetries, double diameter) {
  const Hypotheses& hyp = run.hyp;
  int near = 0, accepted = 0, best_rank = -1, best_size = 0, best_correct = 0;
  float best_valid = 0.f, best_spread = 0.f;
  int best_fsv = -1;
  for (std::size_t k = 0; k < hyp.representatives.size(); ++k) {
    const int h = hyp.representatives[k];
    const Eigen::Matrix4f& T = hyp.groups.groups[h].T_scene_model;
    if (!nearTruePose(T, T_true, symmetries, run.centre, diameter)) continue;
    ++near;
    const VerificationResult v = run.verifier.verify(T, hyp.seeds[h]);
    accepted += v.accepted;
    if (best_rank < 0 || v.valid_fraction > best_valid) {
      best_valid = v.valid_fraction;
      best_spread = v.normal_spread;
      best_fsv = v.free_space_violations;
      if (best_rank < 0) best_rank = static_cast<int>(k);
      best_size = static_cast<int>(hyp.groups.groups[h].members.size());
      best_correct = 0;
      for (int m : hyp.groups.groups[h].members)
        best_correct += mapsWithin(T_true, symmetries, run.model.points[run.matches[m].model],
                                   run.scene.points[run.matches[m].scene], 2.f * run.d);
    }
  }
  return {{"representatives", hyp.representatives.size()},
          {"near", near},
          {"near_accepted", accepted},
          {"first_near_rank", best_rank},
          {"best_valid_fraction", best_valid},
          {"best_normal_spread", best_spread},
          {"best_free_space_violations", best_fsv},
          {"best_size", best_size},
          {"best_correct_members", best_correct}};
}

}  // namespace

void countTargetCorrespondences(const Case& c, const PipelineResult& r, float d, Found& f) {
  const auto& ms = r.model_samples.points;
  const auto& ss = r.scene_samples.points;
  const float radius = 2.f * d;
  const Poses symmetries = symmetriesOrIdentity(c);
  for (const TruthPose& t : c.truth) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr posed(new pcl::PointCloud<pcl::PointXYZ>);
    posed->reserve(ms.size());
    for (const auto& p : ms) {
      const Eigen::Vector3f q =
          t.T_scene_model.topLeftCorner<3, 3>() * p + t.T_scene_model.topRightCorner<3, 1>();
      posed->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
    int on = 0, correct = 0;
    if (!posed->empty()) {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(posed);
      pcl::Indices k(1);
      std::vector<float> d2(1);
      for (const auto& m : r.recognition.matches) {
        const Eigen::Vector3f& s = ss[static_cast<std::size_t>(m.scene)];
        if (tree.nearestKSearch(pcl::PointXYZ(s.x(), s.y(), s.z()), 1, k, d2) != 1 ||
            d2[0] > radius * radius)
          continue;
        ++on;
        correct += mapsWithin(t.T_scene_model, symmetries, ms[static_cast<std::size_t>(m.model)], s,
                              radius);
      }
    }
    f.on_target.push_back(on);
    f.correct.push_back(correct);
  }
}

std::vector<json> instanceFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                   const Case& c) {
  std::vector<json> out;
  if (r.instances.empty()) return out;
  const Verifier verifier(r.pipeline.model_samples, r.pipeline.scene_samples,
                          verificationOf(r, p, c));
  std::set<int> held;  // scene inliers of the better instances
  for (const auto& inst : r.instances) {
    const auto pairs = verifier.matchAll(inst.T_scene_model);
    const LineOfSight sight = verifier.lineOfSight(inst.T_scene_model, pairs);
    const VerificationResult v = verifier.verify(inst.T_scene_model, pairs);
    const SurfaceContinuation continuation = verifier.continuation(inst.T_scene_model, pairs);
    std::size_t shared = 0;
    for (int s : inst.scene_inliers) shared += held.count(s);
    held.insert(inst.scene_inliers.begin(), inst.scene_inliers.end());
    out.push_back(
        {{"model_samples", r.pipeline.model_samples.size()},
         {"matched_all", pairs.size()},
         {"facing", sight.facing},
         {"facing_matched", sight.matched},
         {"surface_behind", sight.surface_behind},
         {"occluded", sight.occluded},
         {"unseen", sight.unseen},
         {"normal_spread", v.normal_spread},
         {"inlier_fraction", inst.inlier_fraction},
         {"scene_inliers", inst.scene_inliers.size()},
         {"matched_scene_samples", continuation.inliers},
         {"bordering", continuation.bordering},
         {"continued", continuation.continued},
         {"shared_with_better",
          inst.scene_inliers.empty()
              ? 0.0
              : static_cast<double>(shared) / static_cast<double>(inst.scene_inliers.size())}});
  }
  return out;
}

std::vector<json> truthFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                const Case& c) {
  std::vector<json> out;
  if (r.pipeline.model_samples.size() == 0 || r.pipeline.scene_samples.size() == 0) return out;
  const Verifier verifier(r.pipeline.model_samples, r.pipeline.scene_samples,
                          verificationOf(r, p, c));
  for (const TruthPose& t : c.truth) {
    const auto pairs = verifier.matchAll(t.T_scene_model);
    const VerificationResult v = verifier.verify(t.T_scene_model, pairs);
    const LineOfSight sight = verifier.lineOfSight(v.T_scene_model, v.pairs);
    const SurfaceContinuation continuation = verifier.continuation(v.T_scene_model, v.pairs);
    out.push_back({{"accepted", v.accepted},
                   {"valid_fraction", v.valid_fraction},
                   {"pairs", v.pairs.size()},
                   {"normal_spread", v.normal_spread},
                   {"free_space_violations", v.free_space_violations},
                   {"facing", sight.facing},
                   {"facing_matched", sight.matched},
                   {"surface_behind", sight.surface_behind},
                   {"occluded", sight.occluded},
                   {"unseen", sight.unseen},
                   {"continuation", continuation.fraction()}});
  }
  return out;
}

void diagnoseGroups(const RecognizerResult& r, const RecognizerParams& p, const Case& c,
                    std::vector<json>& truth_features) {
  const auto& model = r.pipeline.model_samples;
  const auto& scene = r.pipeline.scene_samples;
  const float d = r.pipeline.sampling_interval;
  const auto& matches = r.pipeline.recognition.matches;
  if (model.size() < 3 || matches.size() < 3 || truth_features.size() != c.truth.size()) return;
  RecognitionParams rp = p.pipeline.recognition;
  rp.sampling_interval = d;
  Hypotheses hyp;
  RecognitionResult scratch;
  if (!hypothesize(matches, model, scene, rp, p.execution, hyp, scratch)) return;
  const Verifier verifier(model, scene, verificationOf(r, p, c));
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& q : model.points) centre += q;
  centre /= static_cast<float>(model.size());
  const RegroupedRun run{model, scene, matches, hyp, verifier, centre, d};
  const Poses symmetries = symmetriesOrIdentity(c);
  // Cases without a recorded diameter (the presets): the model samples' bounding-box diagonal.
  const double diameter =
      c.diameter > 0.0 ? c.diameter : static_cast<double>(boundingExtent(model.points).norm());
  for (std::size_t g = 0; g < c.truth.size(); ++g)
    truth_features[g]["groups"] =
        groupsNearTruth(run, c.truth[g].T_scene_model, symmetries, diameter);
}

}  // namespace pcl_spinrec::bench
