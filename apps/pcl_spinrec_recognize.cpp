// pcl_spinrec_recognize: finds every instance of a model in a scene scan (paper Fig. 3) and
// writes what it found: a table on stdout, result.json, the models placed in the scene, the
// scene samples labelled by instance, and a picture. Documented in docs/app.md; result.json in
// docs/result_schema.json.
//
// Exit codes: 0 ran and found instances, 1 ran and found none, 2 bad usage or input,
// 130 interrupted (SIGINT / SIGTERM; no output files).
#include <pcl/console/print.h>
#include <pcl/io/png_io.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "pcl_spinrec/version.h"
#include "recognize/params_json.h"
#include "recognize/picture.h"
#include "recognize/progress.h"
#include "recognize/resources.h"
#include "recognize/staged_files.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace pcl_spinrec;

namespace {

constexpr int kExitFound = 0, kExitNone = 1, kExitUsage = 2;
constexpr const char* kTool = "pcl_spinrec_recognize";

/// Bad usage (an option): one line on stderr, exit 2.
int usageError(const std::string& message) {
  std::cerr << kTool << ": " << message << " (run '" << kTool << " --help' for the options)\n";
  return kExitUsage;
}

/// Bad input (a file, a parameter value): one line on stderr, exit 2.
int inputError(const std::string& message) {
  std::cerr << kTool << ": " << message << "\n";
  return kExitUsage;
}

/// Stopped by SIGINT / SIGTERM: one line, exit 130 (the staged files remove themselves).
int interrupted() {
  std::cerr << kTool << ": interrupted; no output written\n";
  return app::kExitInterrupted;
}

nlohmann::json matrixJson(const Eigen::Matrix4f& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

/// Coloured point PLY (ASCII): x y z red green blue.
std::string coloredPly(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<Eigen::Vector3i>& colors) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << points.size()
    << "\nproperty float x\nproperty float y\nproperty float z\n"
       "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (std::size_t i = 0; i < points.size(); ++i)
    s << points[i].x() << ' ' << points[i].y() << ' ' << points[i].z() << ' ' << colors[i].x()
      << ' ' << colors[i].y() << ' ' << colors[i].z() << '\n';
  return s.str();
}

std::string axisAngle(const Eigen::Matrix4f& T) {
  const Eigen::AngleAxisf aa(Eigen::Matrix3f(T.topLeftCorner<3, 3>()));
  char buf[128];
  std::snprintf(buf, sizeof buf, "%7.2f deg about (%6.3f %6.3f %6.3f)", aa.angle() * 180.0 / M_PI,
                aa.axis().x(), aa.axis().y(), aa.axis().z());
  return buf;
}

/// True when the option was given on the command line (not just its default).
bool given(const po::variables_map& vm, const char* name) {
  return vm.count(name) > 0 && !vm[name].defaulted();
}

/// The lengths the library derives from d when their parameter is 0 (recognizer.h, pipeline.h,
/// recognition.h, grouping.h, verification.h), for the record in result.json.
nlohmann::json derivedLengths(const RecognizerParams& p, float d) {
  const auto& rp = p.pipeline.recognition;
  auto orDefault = [](float value, float fallback) {
    return app::shortestDecimal(value > 0.f ? value : fallback);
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

/// One scene of the run: its file (or the demo's), where its outputs go, its ground truth.
struct SceneInput {
  std::string label;    ///< the --scene path, or demo:case1
  std::string out_dir;  ///< "" = no files
  SurfaceInput surface;
  bool loaded = false;
  std::vector<evaluation::TruthPose> truth;
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();  ///< where result.png looks from
};

/// What every scene of a run shares.
struct SceneRun {
  std::vector<std::string> argv;
  RecognizerParams params;
  std::string params_path, model_path;
  bool demo = false;
  int width = 0, height = 0;
  Poses symmetries;
  std::optional<TriangleMesh> region_model;  ///< for planar_regions.ply
  bool multi = false;                        ///< several scenes: a header line before each
};

/// --model-cache: the prepared model's file for this model.
struct ModelCache {
  bool enabled = false;
  std::string file, source;
  bool tried = false, loaded = false;
  double load_seconds = 0.0;
  std::size_t levels_with_images = 0;  ///< when loaded
};

/// Scene paths of a --scenes file: one per line; blank lines and lines starting with # skipped.
bool readSceneList(const std::string& path, std::vector<std::string>& out, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    *why = "cannot read '" + path + "'";
    return false;
  }
  std::string line;
  int number = 0;
  const fs::path base = fs::path(path).parent_path();
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto last = line.find_last_not_of(" \t\r");
    fs::path scene = line.substr(first, last - first + 1);
    if (scene.is_relative()) scene = base / scene;
    if (!fs::is_regular_file(scene)) {
      *why = path + " line " + std::to_string(number) + ": no such file '" + scene.string() + "'";
      return false;
    }
    out.push_back(scene.string());
  }
  if (out.empty()) {
    *why = "'" + path + "' lists no scene";
    return false;
  }
  return true;
}

/// --out for each scene: the folder itself for one scene; for several, a subfolder per scene
/// named after its file (with _2, _3, ... when two files share a name).
std::vector<std::string> sceneOutFolders(const std::string& out_dir,
                                         const std::vector<std::string>& scenes) {
  std::vector<std::string> folders;
  if (out_dir.empty() || scenes.size() <= 1)
    return std::vector<std::string>(scenes.size(), out_dir);
  std::vector<std::string> used;
  for (const auto& scene : scenes) {
    const std::string stem = fs::path(scene).stem().string();
    std::string name = stem;
    for (int k = 2; std::find(used.begin(), used.end(), name) != used.end(); ++k)
      name = stem + "_" + std::to_string(k);
    used.push_back(name);
    folders.push_back((fs::path(out_dir) / name).string());
  }
  return folders;
}

/// The model file as a cache records it: absolute path, size and FNV-1a hash of its bytes.
bool modelSource(const std::string& path, std::string* source, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read the model '" + path + "'";
    return false;
  }
  std::uint64_t h = 1469598103934665603ull, size = 0;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
    size += static_cast<std::uint64_t>(in.gcount());
  }
  char text[64];
  std::snprintf(text, sizeof text, " (%llu bytes, FNV-1a %016llx)",
                static_cast<unsigned long long>(size), static_cast<unsigned long long>(h));
  *source = fs::absolute(path).lexically_normal().string() + text;
  return true;
}

bool openModelCache(const std::string& dir, const std::string& model_path, ModelCache& cache,
                    std::string* why) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    *why = "cannot create the folder '" + dir + "'";
    return false;
  }
  if (!modelSource(model_path, &cache.source, why)) return false;
  cache.file = (fs::path(dir) / (fs::path(model_path).stem().string() + ".spinrec-model")).string();
  cache.enabled = true;
  return true;
}

std::size_t levelsWithImages(const PreparedModel& m) {
  std::size_t n = 0;
  for (const auto& l : m.levels) n += l.has_images;
  return n;
}

/// Before the first scene: the cached model, when the file exists (refused with the reason when
/// it does not fit: truncated, other version, other model or parameters).
bool loadModelCache(Recognizer& recognizer, ModelCache& cache, std::string* why) {
  cache.tried = true;
  if (!fs::exists(cache.file)) return true;
  const ResolvedParameters resolved = recognizer.resolve();
  if (!resolved.ok) return true;  // recognize() reports it
  const auto t0 = std::chrono::steady_clock::now();
  auto model = std::make_shared<PreparedModel>();
  const auto record = recognizer.modelRecord(resolved.d);
  if (!loadPreparedModel(cache.file, record, cache.source, *model, why)) return false;
  cache.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cache.loaded = true;
  cache.levels_with_images = levelsWithImages(*model);
  recognizer.setPreparedModel(std::move(model), record);
  return true;
}

/// After the last scene: the prepared model written to the cache unless it came from there
/// unchanged.
bool saveModelCache(const Recognizer& recognizer, const ModelCache& cache, std::string* why) {
  const std::shared_ptr<PreparedModel> model = recognizer.preparedModel();
  if (!model || model->levels.empty() || levelsWithImages(*model) == 0) return true;
  if (cache.loaded && levelsWithImages(*model) == cache.levels_with_images) return true;
  return savePreparedModel(cache.file, *model, recognizer.modelRecord(model->d), cache.source, why);
}

void printTable(const RecognizerResult& r, double total) {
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
    const Eigen::Vector3f t = inst.T_scene_model.topRightCorner<3, 1>();
    std::printf("  #%zu  t = (%9.4f %9.4f %9.4f)  R = %s  score %.3f  inliers %d  rms %.4f\n",
                k + 1, t.x(), t.y(), t.z(), axisAngle(inst.T_scene_model).c_str(), inst.score,
                inst.inliers, inst.rms);
  }
  std::printf("  times:");
  for (const auto& s : r.timings) std::printf(" %s %.2f s,", s.stage.c_str(), s.seconds);
  std::printf(" total %.2f s\n", total);
}

/// Found / missed / false against the ground truth (printed), for result.json.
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
  const int num_threads = run.params.pipeline.num_threads;
  nlohmann::json j;
  j["tool"] = kTool;
  j["version"] = PCL_SPINREC_VERSION_STRING;
  j["command_line"] = run.argv;
  j["model"] = run.demo ? "demo:carton" : run.model_path;
  j["scene"] = si.label;
  j["params_file"] =
      run.params_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.params_path);
  j["parameters"] = app::paramsToJson(params_used);
  j["derived"] = derivedLengths(params_used, d);
  j["threads_used"] =
      num_threads > 0 ? num_threads : static_cast<int>(std::thread::hardware_concurrency());
  j["image_size"] = {run.width, run.height};
  nlohmann::json instances = nlohmann::json::array();
  for (const auto& inst : r.instances) {
    const Eigen::AngleAxisf aa(Eigen::Matrix3f(inst.T_scene_model.topLeftCorner<3, 3>()));
    const Eigen::Vector3f t = inst.T_scene_model.topRightCorner<3, 1>();
    instances.push_back({{"T_scene_model", matrixJson(inst.T_scene_model)},
                         {"T_before_icp", matrixJson(inst.T_before_icp)},
                         {"translation", {t.x(), t.y(), t.z()}},
                         {"rotation_axis", {aa.axis().x(), aa.axis().y(), aa.axis().z()}},
                         {"rotation_angle_deg", aa.angle() * 180.0 / M_PI},
                         {"score", inst.score},
                         {"inliers", inst.inliers},
                         {"inlier_fraction", inst.inlier_fraction},
                         {"rms", inst.rms},
                         {"icp_converged", inst.icp_converged},
                         {"correspondences", inst.correspondences},
                         {"scene_inliers", inst.scene_inliers.size()}});
  }
  j["instances"] = instances;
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

/// result.json, model_in_scene.ply, scene_labeled.ply, result.png (and planar_regions.ply),
/// staged and then renamed together. The exit code of a failure, or -1.
int writeOutputs(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                 const nlohmann::json& j, const std::optional<TriangleMesh>& region_scene) {
  std::string why;
  app::StagedFiles files{fs::path(si.out_dir)};
  app::setInterruptOutputFolder(si.out_dir);
  if (app::interruptFlag()) return app::kExitInterrupted;
  if (!files.prepare(&why)) return inputError(why);
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3i> colors;
  const auto& ms = r.pipeline.model_samples;
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const Eigen::Matrix3f R = r.instances[k].T_scene_model.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = r.instances[k].T_scene_model.topRightCorner<3, 1>();
    for (const auto& p : ms.points) {
      points.push_back(R * p + t);
      colors.push_back(app::instanceColor(k));
    }
  }
  const auto& ss = r.pipeline.scene_samples;
  std::vector<Eigen::Vector3i> scene_colors(ss.size(), Eigen::Vector3i(160, 160, 160));
  for (std::size_t k = r.instances.size(); k-- > 0;)
    for (int s : r.instances[k].scene_inliers) scene_colors[s] = app::instanceColor(k);
  const std::vector<unsigned char> rgb = app::renderPicture(r, si.eye, run.width, run.height);
  const bool staged =
      files.add("model_in_scene.ply", coloredPly(points, colors), &why) &&
      files.add("scene_labeled.ply", coloredPly(ss.points, scene_colors), &why) &&
      files.addWith(
          "result.png",
          [&](const std::string& tmp) {
            pcl::io::saveRgbPNGFile(tmp, rgb.data(), run.width, run.height);
            return true;  // PCL reports nothing; StagedFiles checks the file is there
          },
          &why) &&
      files.add("result.json", j.dump(2) + "\n", &why);
  bool regions_ok = true;
  if (staged && region_scene && run.region_model) {
    // As the pipeline sees them: scene normals averaged first (PipelineParams).
    TriangleMesh averaged = *region_scene;
    if (!averaged.hasNormals()) averaged.computeVertexNormals();
    NormalAveragingParams na;
    na.iterations = run.params.pipeline.planar_averaging_iterations;
    averaged.setNormals(averageNormals(averaged, na).normals);
    const PlanarRegions regions = extractPlanarRegions(averaged);
    const double s_m = modelPlanarArea(*run.region_model).area;
    regions_ok = files.addWith(
        "planar_regions.ply",
        [&](const std::string& tmp) {
          return savePlanarRegionsPLY(tmp, averaged, regions, s_m, &why);
        },
        &why);
  }
  if (app::interruptFlag()) return app::kExitInterrupted;  // the staged files remove themselves
  if (!staged || !regions_ok || !files.commit(&why)) return inputError(why);
  std::printf("  wrote %s/{result.json, model_in_scene.ply, scene_labeled.ply, result.png%s}\n",
              si.out_dir.c_str(), region_scene ? ", planar_regions.ply" : "");
  return -1;
}

/// Recognizes the model in one scene (moved into the recognizer), prints the table and the
/// ground-truth comparison, writes the files. Exit code of this scene: found, none, usage
/// (bad input), interrupted.
int recognizeScene(Recognizer& recognizer, SceneInput& si, const SceneRun& run, ModelCache& cache,
                   app::Progress& progress) {
  std::string why;
  // The scanner position the Recognizer takes from the scene, recorded as used.
  RecognizerParams params_used = run.params;
  params_used.pipeline.cancel = nullptr;
  auto& verification = params_used.pipeline.recognition.verification;
  if (si.surface.viewpoint && !verification.has_viewpoint) {
    verification.has_viewpoint = true;
    verification.viewpoint = *si.surface.viewpoint;
  }
  // The planar regions picture (paper Fig. 8) needs the scene mesh after it is moved below.
  std::optional<TriangleMesh> region_scene;
  if (run.params.pipeline.planar_filter && !si.out_dir.empty() && si.surface.isMesh() &&
      run.region_model)
    region_scene = si.surface.mesh;
  recognizer.setScene(std::move(si.surface));
  if (cache.enabled && !cache.tried && !loadModelCache(recognizer, cache, &why))
    return inputError("--model-cache: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  RecognizerResult r;
  {
    const app::QuietStdout quiet;
    r = recognizer.recognize();
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  if (r.cancelled || app::interruptFlag()) return app::kExitInterrupted;
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  if (r.model_reconstructed && !r.model_reused) std::cerr << "note: " << r.model_note << "\n";
  if (cache.loaded && r.model_reused)
    progress.line("model: prepared model loaded from " + cache.file + " in " +
                  std::to_string(cache.load_seconds) + " s");
  if (!r.ok)
    return inputError(r.reason + (r.reason.find("memory budget") != std::string::npos
                                      ? " (the budget is --max-memory)"
                                      : ""));
  params_used.pipeline.sampling_interval = r.pipeline.sampling_interval;
  if (run.multi) std::printf("scene %s\n", si.label.c_str());
  printTable(r, total);
  nlohmann::json evaluation;
  if (!si.truth.empty()) evaluation = evaluateTruth(r, si.truth, run.symmetries);
  if (!si.out_dir.empty()) {
    const nlohmann::json j = resultJson(run, si, r, params_used, cache, total, evaluation);
    const int code = writeOutputs(run, si, r, j, region_scene);
    if (code >= 0) return code;
  }
  return r.instances.empty() ? kExitNone : kExitFound;
}

}  // namespace

int main(int argc, char** argv) {
  // First, before any thread starts: SIGINT / SIGTERM cancel the run (resources.h).
  app::installInterruptHandling(0.75);
  const RecognizerParams defaults;
  po::options_description desc(
      "pcl_spinrec_recognize: finds every instance of a model in a scene (spin images, paper "
      "Fig. 3).\nUsage: pcl_spinrec_recognize --model MODEL --scene SCENE [options]\n"
      "       pcl_spinrec_recognize --demo [options]\n"
      "Lengths are in the input files' units.\nOptions");
  std::string model_path, scenes_file, out_dir, params_path, model_cache, image_size = "960x720";
  std::vector<std::string> scene_list, gt_paths;
  std::string max_memory = "50%";
  float interval = defaults.pipeline.sampling_interval;
  int threads = defaults.pipeline.num_threads;
  int max_instances = defaults.pipeline.recognition.max_instances;
  std::string seed_text = std::to_string(defaults.pipeline.seed);  // parsed below: no wrap of -1
  // clang-format off
  desc.add_options()
    ("help,h", "print this help")
    ("model", po::value(&model_path)->value_name("FILE"),
     "model mesh or cloud (PLY, OBJ, STL, OFF, VTK, PCD, XYZ/PTS/TXT; a cloud without normals is "
     "taken as a whole object: normals outward)")
    ("scene", po::value(&scene_list)->composing()->value_name("FILE"),
     "scene mesh or cloud (same formats; organized PCD is meshed); repeat it for several "
     "scenes: the model is prepared once, each scene gets its own result (with --out, in "
     "DIR/<scene file name>/)")
    ("scenes", po::value(&scenes_file)->value_name("LIST"),
     "text file of scene paths, one per line (relative to the file; # comments), after any "
     "--scene")
    ("model-cache", po::value(&model_cache)->value_name("DIR"),
     "keep the prepared model (samples, spin images) in DIR/<model name>.spinrec-model: read "
     "it when it is there and fits (same model file, parameters and d; otherwise exit 2 with "
     "what differs), write it after the run when it was built")
    ("demo", "simulate the built-in scene (paper case 1: four cartons with clutter, scanned by "
             "the TLS simulator) and recognize the carton in it; no files needed")
    ("params", po::value(&params_path)->value_name("FILE"),
     "JSON file of recognition parameters (keys as --print-params prints them; absent keys keep "
     "their default); the options below override it")
    ("print-params", "print the parameters that would be used (defaults, then --params, then "
                     "the options) as a --params file and exit")
    ("interval", po::value(&interval)->default_value(interval)->value_name("D"),
     "sampling interval d (input units); 0 = max(scene point spacing, model diagonal / 60)")
    ("out", po::value(&out_dir)->value_name("DIR"),
     "folder for result.json, model_in_scene.ply, scene_labeled.ply and result.png (created; "
     "the files appear only when all are complete)")
    ("image-size", po::value(&image_size)->default_value(image_size)->value_name("WxH"),
     "size of result.png, WIDTHxHEIGHT in pixels")
    ("threads", po::value(&threads)->default_value(threads)->value_name("N"),
     "threads; 0 = all cores")
    ("seed", po::value(&seed_text)->default_value(seed_text)->value_name("S"),
     "seed of every random choice")
    ("max-memory", po::value(&max_memory)->default_value(max_memory)->value_name("SIZE"),
     "memory budget of the recognition: bytes, or with a unit K, M, G, T (powers of 1024), or a "
     "percentage of the physical memory; a run whose estimated buffers (samples ~ area / d^2, "
     "spin images, similarity matrices) exceed it is refused (exit 2) before they are allocated")
    ("gt", po::value(&gt_paths)->composing()->value_name("FILE"),
     "ground_truth.json (as pcl_spinrec_simulate_scan writes it): prints pose errors and "
     "found / missed / false counts; with several scenes, one --gt per scene in their order")
    ("max-instances", po::value(&max_instances)->default_value(max_instances)->value_name("K"),
     "report at most K; 0 = all")
    ("planar-filter", "skip spin images of scene samples in planar regions larger than the "
     "model's largest (paper 4.5; meshes only); with --out, also writes planar_regions.ply "
     "(regions coloured, removed ones red)")
    ("quiet", "no progress on stderr")
    ("verbose", "also show PCL's own console messages");
  // clang-format on
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << desc
              << "\nExit codes: 0 instances found, 1 none found, 2 bad usage or input, 130 "
                 "interrupted (SIGINT or SIGTERM: stops within a second, writes no file).\n";
    return kExitFound;
  }
  const bool demo = vm.count("demo") > 0;
  const bool print_params = vm.count("print-params") > 0;
  if (demo && (vm.count("model") || vm.count("scene") || vm.count("scenes") || vm.count("gt") ||
               vm.count("model-cache")))
    return usageError(
        "--demo builds its own model, scene and ground truth: do not combine it "
        "with --model, --scene, --scenes, --gt or --model-cache");
  if (vm.count("quiet") && vm.count("verbose"))
    return usageError("--quiet and --verbose contradict each other: give one");
  if (print_params && (demo || vm.count("out")))
    return usageError(
        "--print-params only prints the parameters: do not combine it with "
        "--demo or --out");
  if (!demo && !print_params && (model_path.empty() || (scene_list.empty() && scenes_file.empty())))
    return usageError("give --model and --scene (or --demo)");
  if (!(interval >= 0.f) || !std::isfinite(interval))
    return usageError("--interval must be a finite length >= 0, got " + std::to_string(interval));
  if (threads < 0 || threads > kMaxThreads)
    return usageError("--threads must be in [0, " + std::to_string(kMaxThreads) + "], got " +
                      std::to_string(threads));
  std::string why;
  std::uint64_t seed = 0;
  if (seed_text.empty() || seed_text.size() > 19 ||
      seed_text.find_first_not_of("0123456789") != std::string::npos)
    return usageError("--seed must be an integer from 0 to 10^19 - 1, got '" + seed_text + "'");
  seed = std::stoull(seed_text);
  if (max_instances < 0) return usageError("--max-instances must be >= 0");
  std::uint64_t max_memory_bytes = 0;
  if (!app::parseMemorySize(max_memory, physicalMemoryBytes(), max_memory_bytes, &why))
    return usageError(why);
  int width = 0, height = 0;
  if (!app::parseImageSize(image_size, width, height, &why)) return usageError(why);
  if (!out_dir.empty() && fs::exists(out_dir) && !fs::is_directory(out_dir))
    return usageError("--out '" + out_dir + "' is a file, not a folder");

  // Parameters: defaults, then the file, then the options given on the command line.
  RecognizerParams params;
  if (!params_path.empty() && !app::loadParamsFile(params_path, params, &why))
    return inputError(why);
  if (given(vm, "interval")) params.pipeline.sampling_interval = interval;
  if (given(vm, "threads")) params.pipeline.num_threads = threads;
  if (given(vm, "seed")) params.pipeline.seed = seed;
  if (given(vm, "max-instances")) params.pipeline.recognition.max_instances = max_instances;
  if (vm.count("planar-filter")) params.pipeline.planar_filter = true;
  if (given(vm, "max-memory")) params.pipeline.max_memory_bytes = max_memory_bytes;
  if (!params.validate(&why))
    return inputError("invalid parameters" +
                      (params_path.empty() ? std::string() : " (--params '" + params_path + "')") +
                      ": " + why);
  if (print_params) {
    std::cout << app::paramsToJson(params).dump(2) << "\n";
    return kExitFound;
  }
  // The library reports through PCL's console too; the app prints every message itself.
  if (!vm.count("verbose")) pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  app::Progress progress(stderr, isatty(fileno(stderr)) != 0, vm.count("quiet") > 0);
  const int num_threads = params.pipeline.num_threads;

  // Inputs: the model once; the scenes one at a time (recognizeScene()).
  SceneRun run;
  run.argv = std::vector<std::string>(argv, argv + argc);
  run.params = params;
  run.params_path = params_path;
  run.width = width;
  run.height = height;
  run.demo = demo;
  run.model_path = model_path;
  SurfaceInput model;
  std::vector<SceneInput> scenes;
  if (demo) {
    progress.line("demo: simulating paper case 1 (four cartons on the floor, clutter) ...");
    SimulationOptions options;
    options.seed = params.pipeline.seed;
    options.resolution_factor = 1.0;  // the paper's case 1 at full size (187k scan vertices)
    options.num_threads = num_threads;
    SimulatedScene simulated;
    if (!simulatePreset("case1", options, simulated, &why,
                        [&](double f) { progress.update("simulating scan", f); }))
      return inputError("demo simulation failed: " + why);
    progress.finish();
    if (app::interruptFlag()) return interrupted();
    model.mesh = simulated.models.at("carton");
    model.description = "procedural carton (500 x 150 x 130 mm)";
    SceneInput demo_scene;
    demo_scene.label = "demo:case1";
    demo_scene.out_dir = out_dir;
    demo_scene.surface.mesh = simulated.scan_mesh;
    demo_scene.surface.viewpoint = simulated.sensor_origin;
    demo_scene.surface.description = "simulated TLS scan of case 1, " +
                                     std::to_string(simulated.scan_mesh.numVertices()) +
                                     " vertices";
    for (const auto& t : simulated.truth)
      if (t.role == "target" && t.model == "carton")
        demo_scene.truth.push_back({t.name, t.model, t.T_scene_model});
    demo_scene.eye = simulated.sensor_origin;
    demo_scene.loaded = true;
    scenes.push_back(std::move(demo_scene));
  } else {
    if (!loadSurface(model_path, model, &why, num_threads, params.normal_k, SurfaceRole::kModel))
      return inputError("--model: " + why);
    if (model.empty()) return inputError("--model '" + model_path + "' has no surface");
    std::vector<std::string> scene_paths = scene_list;
    if (!scenes_file.empty() && !readSceneList(scenes_file, scene_paths, &why))
      return inputError("--scenes: " + why);
    if (!gt_paths.empty() && gt_paths.size() != scene_paths.size())
      return usageError("give one --gt per scene (" + std::to_string(scene_paths.size()) +
                        " scenes, " + std::to_string(gt_paths.size()) + " --gt)");
    const std::vector<std::string> folders = sceneOutFolders(out_dir, scene_paths);
    for (std::size_t k = 0; k < scene_paths.size(); ++k) {
      SceneInput si;
      si.label = scene_paths[k];
      si.out_dir = folders[k];
      if (!gt_paths.empty() &&
          !evaluation::loadGroundTruthJson(gt_paths[k], fs::path(model_path).stem().string(),
                                           si.truth, &why))
        return inputError("--gt: " + why);
      scenes.push_back(std::move(si));
    }
    // Every scene file is checked before any work: a missing one stops the run here.
    for (const auto& si : scenes)
      if (!fs::is_regular_file(si.label))
        return inputError("--scene '" + si.label + "': no such file");
  }
  // The first scene is read before any work (a bad file stops the run with one message); the
  // others when their turn comes.
  auto loadScene = [&](SceneInput& si) {
    if (si.loaded) return true;
    if (!loadSurface(si.label, si.surface, &why, num_threads, params.normal_k)) {
      why = "--scene: " + why;
      return false;
    }
    if (si.surface.empty()) {
      why = "--scene '" + si.label + "' has no surface";
      return false;
    }
    if (si.surface.viewpoint) si.eye = *si.surface.viewpoint;
    si.loaded = true;
    return true;
  };
  if (!loadScene(scenes.front())) return inputError(why);
  if (app::interruptFlag()) return interrupted();
  run.multi = scenes.size() > 1;
  progress.line("model: " + model.description);
  // Pose errors against --gt are symmetry-aware: a carton turned by a half turn about one of
  // its axes is the same surface (core/symmetry.h).
  bool any_truth = false;
  for (const auto& si : scenes) any_truth = any_truth || !si.truth.empty();
  if (any_truth && model.isMesh()) run.symmetries = evaluation::modelSymmetries(model.mesh);
  if (params.pipeline.planar_filter && model.isMesh()) run.region_model = model.mesh;
  run.params.pipeline.cancel = &app::interruptFlag();
  Recognizer recognizer(run.params);
  recognizer.setModel(std::move(model));
  recognizer.setProgressCallback([&](const std::string& s, double f) { progress.update(s, f); });
  ModelCache cache;
  if (!model_cache.empty() && !demo && !openModelCache(model_cache, model_path, cache, &why))
    return inputError("--model-cache: " + why);
  int found_any = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    SceneInput& si = scenes[k];
    if (!loadScene(si)) return inputError(why);
    if (scenes.size() > 1)
      progress.line("scene " + std::to_string(k + 1) + " of " + std::to_string(scenes.size()) +
                    ": " + si.surface.description);
    else
      progress.line("scene: " + si.surface.description);
    const int code = recognizeScene(recognizer, si, run, cache, progress);
    if (code == app::kExitInterrupted) return interrupted();
    if (code == kExitUsage) return kExitUsage;
    found_any += code == kExitFound;
    si.surface = SurfaceInput();  // (one scene in memory at a time)
  }
  if (cache.enabled && !saveModelCache(recognizer, cache, &why))
    return inputError("--model-cache: " + why);
  return found_any > 0 ? kExitFound : kExitNone;
}
