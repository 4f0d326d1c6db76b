#include "harness/evaluate.h"

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <string>
#include <vector>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"

namespace pcl_spinrec::bench {
namespace {

/// The fraction of the model's points that pose `T` puts within `radius` of the scene.
double fractionWithin(const SurfaceInput& model, const SurfaceInput& scene,
                      const Eigen::Matrix4f& T, float radius) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr s(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : scene.positions()) s->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(s);
  const std::vector<Eigen::Vector3f> mp = model.positions();
  std::vector<int> k(1);
  std::vector<float> d2(1);
  int near = 0;
  for (const auto& p : mp) {
    const Eigen::Vector3f q = T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
    near += tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, k, d2) == 1 &&
            d2[0] <= radius * radius;
  }
  return mp.empty() ? 0.0 : static_cast<double>(near) / static_cast<double>(mp.size());
}

/// The errors of a found pose against the case's true poses: the counted targets first, then
/// the ignored ones.
class TruthErrors {
 public:
  explicit TruthErrors(const Case& c) : c_(c), all_truth_(c.truth) {
    all_truth_.insert(all_truth_.end(), c.ignored.begin(), c.ignored.end());
    if (c.metric == "adds")
      for (const TruthPose& t : all_truth_) distances_.emplace_back(c.adds_points, t.T_scene_model);
  }

  bool within(double dt, double dr) const {
    return c_.metric == "adds" ? dt <= c_.adds_fraction * c_.diameter
                               : dt <= c_.max_t && dr <= c_.max_r;
  }

  /// dt: ADD-S for "adds", else the translation (of the centroid for "centroid"); dr: the
  /// symmetry-aware rotation error (0 for "centroid").
  void error(const Eigen::Matrix4f& est, std::size_t g, double* dt, double* dr) const {
    const TruthPose& t = all_truth_[g];
    if (c_.metric == "adds") {
      *dt = distances_[g].adds(est);
      double t_err = 0.0;
      symmetricPoseError(est, t.T_scene_model, c_.symmetries, dr, &t_err);
    } else if (c_.metric == "centroid") {
      const Eigen::Vector4f h(c_.centroid.x(), c_.centroid.y(), c_.centroid.z(), 1.f);
      *dt = (est * h - t.T_scene_model * h).norm();
      *dr = 0.0;
    } else {
      symmetricPoseError(est, t.T_scene_model, c_.symmetries, dr, dt);
    }
  }

  /// True when `est` lies within tolerance of an ignored (too hidden to count) target.
  bool onIgnored(const Eigen::Matrix4f& est) const {
    for (std::size_t g = c_.truth.size(); g < all_truth_.size(); ++g) {
      double dt = 0, dr = 0;
      error(est, g, &dt, &dr);
      if (within(dt, dr)) return true;
    }
    return false;
  }

 private:
  const Case& c_;
  std::vector<TruthPose> all_truth_;
  std::vector<evaluation::PoseDistance> distances_;  // "adds": against each true pose
};

/// Each instance: true (matched a counted target), ignored (on a target too hidden to count),
/// or false; with its score, for precision-recall. Counts the ignored ones in `ignored`.
json detectionsJson(const Found& f, const TruthErrors& errors,
                    const std::vector<int>& match_of_truth, int* ignored) {
  json detections = json::array();
  for (std::size_t k = 0; k < f.poses.size(); ++k) {
    std::string label = "false";
    if (std::find(match_of_truth.begin(), match_of_truth.end(), static_cast<int>(k)) !=
        match_of_truth.end()) {
      label = "true";
    } else if (errors.onIgnored(f.poses[k])) {
      label = "ignored";
      ++*ignored;
    }
    detections.push_back(
        {{"score", k < f.scores.size() ? f.scores[k] : static_cast<double>(f.support[k])},
         {"label", label}});
    if (k < f.features.size()) detections.back()["features"] = f.features[k];
  }
  return detections;
}

/// Per counted target: the matched instance, or else the nearest one (by translation), to show
/// how far off.
json targetsJson(const Case& c, const Found& f, const TruthErrors& errors,
                 const std::vector<int>& match_of_truth) {
  json per = json::array();
  for (std::size_t g = 0; g < c.truth.size(); ++g) {
    int k = match_of_truth[g];
    double dt = -1, dr = -1;
    if (k >= 0) {
      errors.error(f.poses[k], g, &dt, &dr);
    } else {
      for (std::size_t i = 0; i < f.poses.size(); ++i) {
        double t = 0, r = 0;
        errors.error(f.poses[i], g, &t, &r);
        if (dt < 0 || t < dt) {
          dt = t;
          dr = r;
          k = static_cast<int>(i);
        }
      }
    }
    per.push_back({{"truth", c.truth[g].name},
                   {"found", match_of_truth[g] >= 0},
                   {"instance", k},
                   {"support", k >= 0 ? f.support[k] : 0},
                   {"translation_error", dt},
                   {"rotation_error_deg", dr}});
    if (c.metric == "adds" && dt >= 0.0) per.back()["adds_over_diameter"] = dt / c.diameter;
    if (g < f.on_target.size()) {
      per.back()["correspondences_on_target"] = f.on_target[g];
      per.back()["correspondences_correct"] = f.correct[g];
    }
    if (g < f.truth_features.size()) per.back()["truth_pose"] = f.truth_features[g];
  }
  return per;
}

json toleranceJson(const Case& c) {
  if (c.metric == "adds")
    return {{"metric", "adds"},
            {"adds_fraction_of_diameter", c.adds_fraction},
            {"diameter", c.diameter}};
  return {{"metric", c.metric}, {"translation", c.max_t}, {"rotation_deg", c.max_r}};
}

}  // namespace

json evaluate(const Case& c, const Found& f) {
  json e;
  e["instances"] = f.poses.size();
  if (c.metric == "none") {
    e["found"] = nullptr;
    e["fraction_within_3mm"] =
        f.poses.empty() ? 0.0 : fractionWithin(c.model, c.scene, f.poses.front(), 0.003f);
    return e;
  }
  const TruthErrors errors(c);
  const std::vector<int> truth_of = evaluation::matchInstances(
      f.poses.size(), c.truth.size(), [&](std::size_t k, std::size_t g, double* dt) {
        double dr = 0.0;
        errors.error(f.poses[k], g, dt, &dr);
        return errors.within(*dt, dr);
      });
  std::vector<int> match_of_truth(c.truth.size(), -1);
  for (std::size_t k = 0; k < truth_of.size(); ++k)
    if (truth_of[k] >= 0)
      match_of_truth[static_cast<std::size_t>(truth_of[k])] = static_cast<int>(k);
  const int found = evaluation::countMatches(truth_of, c.truth.size()).found;
  int ignored = 0;
  const json detections = detectionsJson(f, errors, match_of_truth, &ignored);
  e["found"] = found;
  e["missed"] = static_cast<int>(c.truth.size()) - found;
  e["false"] = static_cast<int>(f.poses.size()) - found - ignored;
  e["ignored"] = ignored;
  e["targets"] = targetsJson(c, f, errors, match_of_truth);
  e["detections"] = detections;
  e["tolerance"] = toleranceJson(c);
  return e;
}

}  // namespace pcl_spinrec::bench
