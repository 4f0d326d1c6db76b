#include "report.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "evaluation/pose_distance.h"
#include "exit_codes.h"
#include "params_json.h"
#include "pcl_spinrec/version.h"

namespace pcl_spinrec::app {

nlohmann::json matrixJson(const Eigen::Matrix4f& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

nlohmann::json matrixJson(const Eigen::Matrix4f& T, const Eigen::Vector3d& shift) {
  if (shift.isZero(0.0)) return matrixJson(T);
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back(
        {T(r, 0), T(r, 1), T(r, 2),
         r < 3 ? static_cast<double>(T(r, 3)) + shift(r) : static_cast<double>(T(r, 3))});
  return rows;
}

nlohmann::json shiftJson(const Eigen::Vector3d& shift) { return {shift.x(), shift.y(), shift.z()}; }

nlohmann::json instanceJson(const RefinedInstance& inst, const Eigen::Vector3d& shift) {
  const Eigen::AngleAxisf aa(Eigen::Matrix3f(inst.T_scene_model.topLeftCorner<3, 3>()));
  const Eigen::Vector3d t = inst.T_scene_model.topRightCorner<3, 1>().cast<double>() + shift;
  return {{"T_scene_model", matrixJson(inst.T_scene_model, shift)},
          {"T_before_icp", matrixJson(inst.T_before_icp, shift)},
          {"translation", {t.x(), t.y(), t.z()}},
          {"rotation_axis", {aa.axis().x(), aa.axis().y(), aa.axis().z()}},
          {"rotation_angle_deg", aa.angle() * 180.0 / M_PI},
          {"score", inst.score},
          {"inliers", inst.inliers},
          {"inlier_fraction", inst.inlier_fraction},
          {"rms", inst.rms},
          {"icp_converged", inst.icp_converged},
          {"correspondences", inst.correspondences},
          {"scene_inliers", inst.scene_inliers.size()}};
}

namespace {

std::string axisAngle(const Eigen::Matrix4f& T) {
  const Eigen::AngleAxisf aa(Eigen::Matrix3f(T.topLeftCorner<3, 3>()));
  char buf[128];
  std::snprintf(buf, sizeof buf, "%7.2f deg about (%6.3f %6.3f %6.3f)", aa.angle() * 180.0 / M_PI,
                aa.axis().x(), aa.axis().y(), aa.axis().z());
  return buf;
}

/// The lengths the library derives from d when their parameter is 0 (recognizer.h, pipeline.h,
/// recognition.h, grouping.h, verification.h), for the record in result.json.
nlohmann::json derivedLengths(const RecognizerParams& p, float d) {
  const auto& rp = p.pipeline.recognition;
  auto orDefault = [](float value, float fallback) {
    return shortestDecimal(value > 0.f ? value : fallback);
  };
  return {
      {"sampling_interval", d},
      {"bin_size", p.pipeline.bin_size_factor * d},
      {"grouping_gamma", orDefault(rp.grouping.gamma, 4.f * d)},
      {"verification_distance_threshold", orDefault(rp.verification.distance_threshold, 2.f * d)},
      {"verification_normal_weight", orDefault(rp.verification.normal_weight, 4.f * d * d)},
      {"verification_spread_radius", orDefault(rp.verification.spread_radius, 1.5f * d)},
      {"merge_translation", orDefault(rp.merge_translation, 4.f * d)},
      {"icp_max_distance", orDefault(p.icp_max_distance, 2.f * d)},
      {"inlier_distance", orDefault(p.inlier_distance, d)}};
}

}  // namespace

std::string instancesText(const RecognizerResult& r, const Eigen::Vector3d& shift) {
  char line[160];
  std::snprintf(line, sizeof line,
                "# %zu instance(s): 4x4 poses model -> scene in the scene file's frame\n",
                r.instances.size());
  std::string out = line;
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const Eigen::Matrix4f& T = r.instances[k].T_scene_model;
    std::snprintf(line, sizeof line, "# instance %zu score %.4f\n", k + 1,
                  static_cast<double>(r.instances[k].score));
    out += line;
    for (int row = 0; row < 4; ++row) {
      const double t = static_cast<double>(T(row, 3)) + (row < 3 ? shift(row) : 0.0);
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.17g\n", static_cast<double>(T(row, 0)),
                    static_cast<double>(T(row, 1)), static_cast<double>(T(row, 2)), t);
      out += line;
    }
  }
  return out;
}

void printTable(const RecognizerResult& r, double total, const Eigen::Vector3d& shift) {
  const float d = r.pipeline.sampling_interval;
  std::printf(
      "pcl_spinrec %s: %zu instance(s) found (d = %g; %zu model samples, %zu scene "
      "samples, %zu correspondences, %zu groups)\n",
      PCL_SPINREC_VERSION_STRING, r.instances.size(), d, r.pipeline.model_samples.size(),
      r.pipeline.scene_samples.size(), r.pipeline.recognition.correspondences,
      r.pipeline.recognition.groups);
  if (r.instances.empty()) std::printf("  reason: %s\n", r.reason.c_str());
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const auto& inst = r.instances[k];
    const Eigen::Vector3d t = inst.T_scene_model.topRightCorner<3, 1>().cast<double>() + shift;
    std::printf("  #%zu  t = (%9.4f %9.4f %9.4f)  R = %s  score %.3f  inliers %d  rms %.4f\n",
                k + 1, t.x(), t.y(), t.z(), axisAngle(inst.T_scene_model).c_str(), inst.score,
                inst.inliers, inst.rms);
  }
  std::printf("  times:");
  for (const auto& s : r.timings) std::printf(" %s %.2f s,", s.stage.c_str(), s.seconds);
  std::printf(" total %.2f s\n", total);
}

nlohmann::json evaluateTruth(const RecognizerResult& r,
                             const std::vector<evaluation::TruthPose>& truth,
                             const Poses& symmetries) {
  const float d = r.pipeline.sampling_interval;
  const double max_t = 5.0 * d, max_r = 5.0;
  auto errors = [&](std::size_t k, std::size_t g, double* dt, double* dr) {
    symmetricPoseError(r.instances[k].T_scene_model, truth[g].T_scene_model, symmetries, dr, dt);
  };
  const std::vector<int> truth_of = evaluation::matchInstances(
      r.instances.size(), truth.size(), [&](std::size_t k, std::size_t g, double* dt) {
        double dr = 0.0;
        errors(k, g, dt, &dr);
        return *dt <= max_t && dr <= max_r;
      });
  nlohmann::json per = nlohmann::json::array();
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    if (truth_of[k] < 0) {
      std::printf("  #%zu matches no ground-truth instance (false positive)\n", k + 1);
      continue;
    }
    const auto g = static_cast<std::size_t>(truth_of[k]);
    double dt = 0.0, dr = 0.0;
    errors(k, g, &dt, &dr);
    std::printf("  #%zu = %s: translation error %.4f, rotation error %.3f deg\n", k + 1,
                truth[g].name.c_str(), dt, dr);
    per.push_back({{"instance", k},
                   {"truth", truth[g].name},
                   {"translation_error", dt},
                   {"rotation_error_deg", dr}});
  }
  const evaluation::MatchCounts counts = evaluation::countMatches(truth_of, truth.size());
  const int found = counts.found, missed = counts.missed, false_positives = counts.false_instances;
  std::printf(
      "  ground truth: %d found, %d missed, %d false (tolerance %.4f and %.1f deg; errors "
      "modulo the model's %zu self-symmetries)\n",
      found, missed, false_positives, max_t, max_r, std::max<std::size_t>(symmetries.size(), 1));
  return {{"found", found},
          {"missed", missed},
          {"false", false_positives},
          {"translation_tolerance", max_t},
          {"rotation_tolerance_deg", max_r},
          {"matches", per}};
}

nlohmann::json resultJson(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                          const RecognizerParams& params_used, const ModelCache& cache,
                          double total, const nlohmann::json& evaluation) {
  const float d = r.pipeline.sampling_interval;
  const int num_threads = run.params.execution.num_threads;
  nlohmann::json j;
  j["tool"] = kTool;
  j["version"] = PCL_SPINREC_VERSION_STRING;
  j["command_line"] = run.argv;
  j["model"] = run.demo ? "demo:carton" : run.model_path;
  j["scene"] = si.label;
  j["params_file"] =
      run.params_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.params_path);
  j["parameters"] = paramsToJson(params_used);
  j["derived"] = derivedLengths(params_used, d);
  j["threads_used"] =
      num_threads > 0 ? num_threads : static_cast<int>(std::thread::hardware_concurrency());
  j["image_size"] = {run.width, run.height};
  nlohmann::json instances = nlohmann::json::array();
  for (const auto& inst : r.instances) instances.push_back(instanceJson(inst, si.surface.shift));
  j["instances"] = instances;
  j["scene_shift"] = shiftJson(si.surface.shift);
  j["model_scale"] = run.model_scale;
  j["counts"] = {{"instances", r.instances.size()},
                 {"model_samples", r.pipeline.model_samples.size()},
                 {"scene_samples", r.pipeline.scene_samples.size()},
                 {"model_images", r.pipeline.model_images},
                 {"scene_images", r.pipeline.scene_images},
                 {"correspondences", r.pipeline.recognition.correspondences},
                 {"groups", r.pipeline.recognition.groups},
                 {"hypotheses_verified", r.pipeline.recognition.hypotheses_verified},
                 {"hypotheses_accepted", r.pipeline.recognition.hypotheses_accepted}};
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& s : r.timings) timings[s.stage] = s.seconds;
  timings["model preparation"] = r.model_preparation_seconds;  // (within the stages above)
  if (cache.loaded) timings["model cache load"] = cache.load_seconds;
  timings["total"] = total;
  j["timings_s"] = timings;
  j["planar_filter"] = {{"removed_fraction", r.pipeline.planar_removed_fraction},
                        {"note", r.pipeline.planar_filter_note}};
  j["model_preparation"] = {
      {"reconstructed", r.model_reconstructed},
      {"note", r.model_note},
      {"extra_averaging", r.extra_model_averaging},
      {"model_roughness_deg", r.model_roughness_deg},
      {"scene_roughness_deg", r.scene_roughness_deg},
      {"reused", r.model_reused},
      {"cache_file", cache.enabled ? nlohmann::json(cache.file) : nlohmann::json(nullptr)},
      {"cache_loaded", cache.loaded}};
  j["warnings"] = r.warnings;
  j["reason"] = r.reason;
  j["ground_truth"] = evaluation;  // null without ground truth
  return j;
}

}  // namespace pcl_spinrec::app
