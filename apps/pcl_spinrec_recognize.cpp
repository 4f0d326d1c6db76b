// pcl_spinrec_recognize: finds every instance of a model in a scene scan (paper Fig. 3) and
// writes what it found: a table on stdout, result.json, the models placed in the scene, the
// scene samples labelled by instance, and a picture.
//
// Exit codes: 0 ran and found instances, 1 ran and found none, 2 bad usage or input.
#include <pcl/io/png_io.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "pcl_spinrec/version.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace pcl_spinrec;

namespace {

constexpr int kExitFound = 0, kExitNone = 1, kExitUsage = 2;

/// A ground-truth instance to compare against.
struct Truth {
  std::string name;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
};

int usageError(const std::string& message) {
  std::cerr << "pcl_spinrec_recognize: " << message << "\n"
            << "Run 'pcl_spinrec_recognize --help' for the options.\n";
  return kExitUsage;
}

/// Progress on stderr: a redrawn bar on a terminal, one line per stage otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}
  void operator()(const std::string& stage, double fraction) {
    if (quiet_) return;
    if (tty_) {
      const int filled = static_cast<int>(fraction * 30.0 + 0.5);
      std::fprintf(stderr, "\r%-24s [%s%s] %3d%%", stage.c_str(), std::string(filled, '#').c_str(),
                   std::string(30 - filled, ' ').c_str(), static_cast<int>(fraction * 100.0));
      if (fraction >= 1.0) std::fprintf(stderr, "\n");
    } else if (fraction <= 0.0) {
      std::fprintf(stderr, "%s ...\n", stage.c_str());
    }
    std::fflush(stderr);
  }
  void line(const std::string& text) {
    if (!quiet_) std::fprintf(stderr, "%s\n", text.c_str());
  }

 private:
  bool quiet_, tty_;
};

nlohmann::json matrixJson(const Eigen::Matrix4f& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

bool matrixFromJson(const nlohmann::json& j, Eigen::Matrix4f& T) {
  if (j.is_array() && j.size() == 4 && j[0].is_array()) {
    for (int r = 0; r < 4; ++r) {
      if (!j[r].is_array() || j[r].size() != 4) return false;
      for (int c = 0; c < 4; ++c) T(r, c) = j[r][c].get<float>();
    }
    return true;
  }
  if (j.is_array() && j.size() == 16) {
    for (int k = 0; k < 16; ++k) T(k / 4, k % 4) = j[k].get<float>();
    return true;
  }
  return false;
}

/// Reads ground_truth.json as the simulator writes it: instances with "T_scene_model"; only
/// those with role "target" (or without a role) whose model is `model_name` when given.
bool loadTruth(const std::string& path, const std::string& model_name, std::vector<Truth>& out,
               std::string* why) {
  std::ifstream in(path);
  if (!in) {
    *why = "cannot read ground truth '" + path + "'";
    return false;
  }
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    *why = "ground truth '" + path + "' is not valid JSON: " + e.what();
    return false;
  }
  if (!j.contains("instances") || !j["instances"].is_array()) {
    *why = "ground truth '" + path + "' has no \"instances\" array";
    return false;
  }
  for (const auto& i : j["instances"]) {
    const std::string role = i.value("role", std::string("target"));
    if (role != "target") continue;
    if (!model_name.empty() && i.contains("model") && i["model"] != model_name) continue;
    Truth t;
    t.name = i.value("name", std::string("instance"));
    if (!i.contains("T_scene_model") || !matrixFromJson(i["T_scene_model"], t.T)) {
      *why = "ground truth '" + path + "': instance '" + t.name + "' has no 4x4 T_scene_model";
      return false;
    }
    out.push_back(t);
  }
  return true;
}

bool writeAtomically(const fs::path& path, const std::string& content, std::string* why) {
  const fs::path tmp = path.string() + ".part";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out.write(content.data(), static_cast<std::streamsize>(content.size()))) {
      *why = "cannot write '" + tmp.string() + "'";
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    *why = "cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message();
    return false;
  }
  return true;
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

Eigen::Vector3i instanceColor(std::size_t k) {
  static const int palette[][3] = {{230, 60, 50},  {40, 170, 70},  {50, 110, 230}, {240, 170, 30},
                                   {170, 60, 200}, {30, 190, 190}, {250, 110, 180}};
  const auto& c = palette[k % 7];
  return {c[0], c[1], c[2]};
}

/// A software point renderer: scene samples in grey (shaded by their normal), each instance's
/// transformed model samples in its colour, seen from `eye` toward the scene centre.
std::vector<unsigned char> renderPicture(const RecognizerResult& r, const Eigen::Vector3f& eye,
                                         int width, int height) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(width) * height * 3, 255);
  std::vector<float> depth(static_cast<std::size_t>(width) * height,
                           std::numeric_limits<float>::infinity());
  const auto& scene = r.pipeline.scene_samples;
  if (scene.size() == 0) return rgb;
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  for (const auto& p : scene.points) center += p;
  center /= static_cast<float>(scene.size());
  Eigen::Vector3f forward = center - eye;
  if (forward.norm() < 1e-9f) forward = Eigen::Vector3f::UnitX();
  forward.normalize();
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  if (std::abs(forward.dot(up)) > 0.95f) up = Eigen::Vector3f::UnitY();
  const Eigen::Vector3f right = forward.cross(up).normalized();
  up = right.cross(forward);
  // Focal length so that the scene's angular extent fills the picture.
  float max_tan = 1e-6f;
  for (const auto& p : scene.points) {
    const Eigen::Vector3f v = p - eye;
    const float z = v.dot(forward);
    if (z <= 0.f) continue;
    max_tan = std::max({max_tan, std::abs(v.dot(right) / z), std::abs(v.dot(up) / z)});
  }
  const float focal = 0.48f * static_cast<float>(std::min(width, height)) / max_tan;
  const float spacing = r.pipeline.sampling_interval;
  auto splat = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3i& c,
                   float bias) {
    const Eigen::Vector3f v = p - eye;
    const float z = v.dot(forward);
    if (z <= 0.f) return;
    const float u = width / 2.f + focal * v.dot(right) / z;
    const float w = height / 2.f - focal * v.dot(up) / z;
    const int radius = std::clamp(static_cast<int>(focal * spacing / z * 0.6f), 1, 6);
    const float shade = 0.35f + 0.65f * std::abs(n.dot(v.normalized()));
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = static_cast<int>(u) + dx, y = static_cast<int>(w) + dy;
        if (x < 0 || y < 0 || x >= width || y >= height) continue;
        const std::size_t k = static_cast<std::size_t>(y) * width + x;
        if (z - bias >= depth[k]) continue;
        depth[k] = z - bias;
        for (int ch = 0; ch < 3; ++ch)
          rgb[3 * k + ch] = static_cast<unsigned char>(std::clamp(c[ch] * shade, 0.f, 255.f));
      }
  };
  for (std::size_t i = 0; i < scene.size(); ++i)
    splat(scene.points[i], scene.normals[i], {200, 200, 200}, 0.f);
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const Eigen::Matrix3f R = r.instances[k].T_scene_model.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = r.instances[k].T_scene_model.topRightCorner<3, 1>();
    const auto& model = r.pipeline.model_samples;
    for (std::size_t i = 0; i < model.size(); ++i)
      splat(R * model.points[i] + t, R * model.normals[i], instanceColor(k), 2.f * spacing);
  }
  return rgb;
}

std::string axisAngle(const Eigen::Matrix4f& T) {
  const Eigen::AngleAxisf aa(Eigen::Matrix3f(T.topLeftCorner<3, 3>()));
  char buf[128];
  std::snprintf(buf, sizeof buf, "%7.2f deg about (%6.3f %6.3f %6.3f)", aa.angle() * 180.0 / M_PI,
                aa.axis().x(), aa.axis().y(), aa.axis().z());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc(
      "pcl_spinrec_recognize: finds every instance of a model in a scene (spin images, paper "
      "Fig. 3).\nUsage: pcl_spinrec_recognize --model MODEL --scene SCENE [options]\n"
      "       pcl_spinrec_recognize --demo [options]\nOptions");
  std::string model_path, scene_path, out_dir, gt_path;
  float interval = 0.f;
  int threads = 0, max_instances = 0;
  unsigned long long seed = 1;
  // clang-format off
  desc.add_options()
    ("help,h", "print this help")
    ("model", po::value(&model_path), "model mesh or cloud (PLY, OBJ, STL, OFF, VTK, PCD)")
    ("scene", po::value(&scene_path), "scene mesh or cloud (same formats; organized PCD is meshed)")
    ("demo", "simulate the built-in scene (paper case 1: four cartons with clutter, scanned by "
             "the TLS simulator) and recognize the carton in it; no files needed")
    ("interval", po::value(&interval)->default_value(0.f),
     "sampling interval d in input units; 0 = max(scene resolution, model diagonal / 60)")
    ("out", po::value(&out_dir), "folder for result.json, model_in_scene.ply, "
                                 "scene_labeled.ply and result.png (created)")
    ("threads", po::value(&threads)->default_value(0), "threads; 0 = all cores")
    ("seed", po::value(&seed)->default_value(1), "seed of every random choice")
    ("gt", po::value(&gt_path), "ground_truth.json (as pcl_spinrec_simulate_scan writes it): "
                                "prints pose errors and found / missed / false counts")
    ("max-instances", po::value(&max_instances)->default_value(0), "report at most K; 0 = all")
    ("quiet", "no progress on stderr");
  // clang-format on
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << desc << "\nExit codes: 0 instances found, 1 none found, 2 bad usage or input.\n";
    return kExitFound;
  }
  const bool demo = vm.count("demo") > 0;
  if (demo && (vm.count("model") || vm.count("scene") || vm.count("gt")))
    return usageError(
        "--demo builds its own model, scene and ground truth: do not combine it "
        "with --model, --scene or --gt");
  if (!demo && (model_path.empty() || scene_path.empty()))
    return usageError("give --model and --scene (or --demo)");
  if (!(interval >= 0.f) || !std::isfinite(interval))
    return usageError("--interval must be a finite length >= 0, got " + std::to_string(interval));
  if (threads < 0) return usageError("--threads must be >= 0");
  if (max_instances < 0) return usageError("--max-instances must be >= 0");
  Progress progress(vm.count("quiet") > 0);

  // Inputs.
  SurfaceInput model, scene;
  std::vector<Truth> truth;
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  std::string why;
  if (demo) {
    progress.line("demo: simulating paper case 1 (four cartons on the floor, clutter) ...");
    SimulationOptions options;
    options.seed = seed;
    options.resolution_factor = 0.7;
    options.num_threads = threads;
    SimulatedScene simulated;
    if (!simulatePreset("case1", options, simulated, &why))
      return usageError("demo simulation failed: " + why);
    model.mesh = simulated.models.at("carton");
    model.description = "procedural carton (500 x 130 x 150 mm)";
    scene.mesh = simulated.scan_mesh;
    scene.viewpoint = simulated.sensor_origin;
    scene.description = "simulated TLS scan of case 1, " +
                        std::to_string(simulated.scan_mesh.numVertices()) + " vertices";
    for (const auto& t : simulated.truth)
      if (t.role == "target" && t.model == "carton") truth.push_back({t.name, t.T_scene_model});
    eye = simulated.sensor_origin;
  } else {
    if (!loadSurface(model_path, model, &why, threads)) return usageError(why);
    if (!loadSurface(scene_path, scene, &why, threads)) return usageError(why);
    if (scene.viewpoint) eye = *scene.viewpoint;
    if (!gt_path.empty() && !loadTruth(gt_path, fs::path(model_path).stem().string(), truth, &why))
      return usageError(why);
  }
  if (model.empty()) return usageError("the model '" + model_path + "' has no surface");
  if (scene.empty()) return usageError("the scene '" + scene_path + "' has no surface");
  progress.line("model: " + model.description);
  progress.line("scene: " + scene.description);
  if (!out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) return usageError("cannot create --out folder '" + out_dir + "': " + ec.message());
  }

  // Recognition.
  RecognizerParams params;
  params.pipeline.sampling_interval = interval;
  params.pipeline.num_threads = threads;
  params.pipeline.seed = seed;
  params.pipeline.recognition.max_instances = max_instances;
  Recognizer recognizer(params);
  recognizer.setModel(std::move(model));
  recognizer.setScene(std::move(scene));
  recognizer.setProgressCallback([&](const std::string& s, double f) { progress(s, f); });
  const auto t0 = std::chrono::steady_clock::now();
  const RecognizerResult r = recognizer.recognize();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  if (!r.ok) return usageError(r.reason);

  // Console table.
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

  // Ground truth.
  nlohmann::json evaluation;
  if (!truth.empty()) {
    const double max_t = 5.0 * d, max_r = 5.0;
    std::vector<int> match(r.instances.size(), -1);
    std::vector<bool> used(truth.size(), false);
    int found = 0;
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t k = 0; k < r.instances.size(); ++k) {
      int best = -1;
      double best_t = 0, best_r = 0;
      for (std::size_t g = 0; g < truth.size(); ++g) {
        if (used[g]) continue;
        const double dt = translationDifference(r.instances[k].T_scene_model, truth[g].T);
        const double dr = rotationDifferenceDeg(r.instances[k].T_scene_model, truth[g].T);
        if (dt <= max_t && dr <= max_r && (best < 0 || dt < best_t)) {
          best = static_cast<int>(g);
          best_t = dt;
          best_r = dr;
        }
      }
      if (best >= 0) {
        used[best] = true;
        match[k] = best;
        ++found;
        std::printf("  #%zu = %s: translation error %.4f, rotation error %.3f deg\n", k + 1,
                    truth[best].name.c_str(), best_t, best_r);
        per.push_back({{"instance", k},
                       {"truth", truth[best].name},
                       {"translation_error", best_t},
                       {"rotation_error_deg", best_r}});
      } else {
        std::printf("  #%zu matches no ground-truth instance (false positive)\n", k + 1);
      }
    }
    const int missed = static_cast<int>(truth.size()) - found;
    const int false_positives = static_cast<int>(r.instances.size()) - found;
    std::printf("  ground truth: %d found, %d missed, %d false (tolerance %.4f and %.1f deg)\n",
                found, missed, false_positives, max_t, max_r);
    evaluation = {{"found", found},
                  {"missed", missed},
                  {"false", false_positives},
                  {"translation_tolerance", max_t},
                  {"rotation_tolerance_deg", max_r},
                  {"matches", per}};
  }

  // Files.
  if (!out_dir.empty()) {
    const fs::path out(out_dir);
    nlohmann::json j;
    j["tool"] = "pcl_spinrec_recognize";
    j["version"] = PCL_SPINREC_VERSION_STRING;
    j["model"] = demo ? "demo:carton" : model_path;
    j["scene"] = demo ? "demo:case1" : scene_path;
    j["parameters"] = {
        {"sampling_interval", d},
        {"image_width", params.pipeline.image_width},
        {"bin_size", params.pipeline.bin_size_factor * d},
        {"support_angle_deg", params.pipeline.support_angle_deg},
        {"coarse_level", params.pipeline.coarse_level},
        {"candidate_fraction", params.pipeline.recognition.correspondences.candidate_fraction},
        {"scene_image_fraction", params.pipeline.scene_image_fraction},
        {"normal_averaging_iterations", params.pipeline.normal_averaging_iterations},
        {"icp", params.icp},
        {"threads", threads},
        {"seed", seed}};
    nlohmann::json instances = nlohmann::json::array();
    for (const auto& inst : r.instances)
      instances.push_back({{"T_scene_model", matrixJson(inst.T_scene_model)},
                           {"T_before_icp", matrixJson(inst.T_before_icp)},
                           {"score", inst.score},
                           {"inliers", inst.inliers},
                           {"inlier_fraction", inst.inlier_fraction},
                           {"rms", inst.rms},
                           {"correspondences", inst.correspondences}});
    j["instances"] = instances;
    j["counts"] = {{"model_samples", r.pipeline.model_samples.size()},
                   {"scene_samples", r.pipeline.scene_samples.size()},
                   {"model_images", r.pipeline.model_images},
                   {"scene_images", r.pipeline.scene_images},
                   {"correspondences", r.pipeline.recognition.correspondences},
                   {"groups", r.pipeline.recognition.groups},
                   {"hypotheses_verified", r.pipeline.recognition.hypotheses_verified},
                   {"hypotheses_accepted", r.pipeline.recognition.hypotheses_accepted}};
    nlohmann::json timings = nlohmann::json::object();
    for (const auto& s : r.timings) timings[s.stage] = s.seconds;
    timings["total"] = total;
    j["timings_s"] = timings;
    j["reason"] = r.reason;
    if (!evaluation.is_null()) j["ground_truth"] = evaluation;
    if (!writeAtomically(out / "result.json", j.dump(2) + "\n", &why)) return usageError(why);

    std::vector<Eigen::Vector3f> points;
    std::vector<Eigen::Vector3i> colors;
    const auto& ms = r.pipeline.model_samples;
    for (std::size_t k = 0; k < r.instances.size(); ++k) {
      const Eigen::Matrix3f R = r.instances[k].T_scene_model.topLeftCorner<3, 3>();
      const Eigen::Vector3f t = r.instances[k].T_scene_model.topRightCorner<3, 1>();
      for (const auto& p : ms.points) {
        points.push_back(R * p + t);
        colors.push_back(instanceColor(k));
      }
    }
    if (!writeAtomically(out / "model_in_scene.ply", coloredPly(points, colors), &why))
      return usageError(why);
    const auto& ss = r.pipeline.scene_samples;
    std::vector<Eigen::Vector3i> scene_colors(ss.size(), Eigen::Vector3i(160, 160, 160));
    for (std::size_t k = r.instances.size(); k-- > 0;)
      for (int s : r.instances[k].scene_inliers) scene_colors[s] = instanceColor(k);
    if (!writeAtomically(out / "scene_labeled.ply", coloredPly(ss.points, scene_colors), &why))
      return usageError(why);
    const int width = 960, height = 720;
    const std::vector<unsigned char> rgb = renderPicture(r, eye, width, height);
    const fs::path png_tmp = out / "result.png.part.png";
    pcl::io::saveRgbPNGFile(png_tmp.string(), rgb.data(), width, height);
    std::error_code ec;
    fs::rename(png_tmp, out / "result.png", ec);
    if (ec) return usageError("cannot write '" + (out / "result.png").string() + "'");
    std::printf("  wrote %s/{result.json, model_in_scene.ply, scene_labeled.ply, result.png}\n",
                out_dir.c_str());
  }
  return r.instances.empty() ? kExitNone : kExitFound;
}
