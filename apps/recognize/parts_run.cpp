#include "parts_run.h"

#include <pcl/io/png_io.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "evaluation/pose_distance.h"
#include "exit_codes.h"
#include "model_cache.h"
#include "pcl_spinrec/recognition/parts_list.h"
#include "pcl_spinrec/version.h"
#include "picture.h"
#include "report.h"
#include "resources.h"
#include "result_files.h"
#include "scan_points.h"
#include "staged_files.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::app {

void scaleSurface(SurfaceInput& s, double scale) {
  if (scale == 1.0) return;
  const float f = static_cast<float>(scale);
  if (s.isMesh()) {
    std::vector<Eigen::Vector3f> v = s.mesh.vertices();
    for (auto& p : v) p *= f;
    std::vector<Eigen::Vector3i> t = s.mesh.triangles();
    std::vector<Eigen::Vector3f> normals = s.mesh.normals();  // a uniform scale keeps them
    s.mesh = TriangleMesh(std::move(v), std::move(t));
    if (normals.empty() || !s.mesh.setNormals(std::move(normals))) s.mesh.computeVertexNormals();
  } else if (s.cloud) {
    for (auto& q : *s.cloud) q.getVector3fMap() *= f;
  }
}

namespace {

/// Names made unique in the order given: a second "bracket" becomes "bracket_2".
void uniqueNames(std::vector<PartsModel>& models) {
  std::map<std::string, int> seen;
  for (auto& m : models) {
    const int n = ++seen[m.name];
    if (n > 1) m.name += "_" + std::to_string(n);
  }
}

}  // namespace

bool readPartsFolder(const std::string& folder, std::vector<PartsModel>& out, std::string* why) {
  static const std::vector<std::string> kExtensions = {".ply", ".obj", ".stl", ".off", ".vtk",
                                                       ".pcd", ".xyz", ".pts", ".txt"};
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    std::string ext = it->path().extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end())
      files.push_back(it->path());
  }
  if (ec) {
    *why = "--models '" + folder + "': cannot list the folder (" + ec.message() + ")";
    return false;
  }
  if (files.empty()) {
    *why = "--models '" + folder +
           "' holds no model file (.ply, .obj, .stl, .off, .vtk, .pcd, .xyz, .pts, .txt)";
    return false;
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    PartsModel m;
    m.path = f.string();
    m.name = f.stem().string();
    m.where = "--models folder '" + folder + "'";
    out.push_back(std::move(m));
  }
  return true;
}

bool readPartsList(const std::string& list, std::vector<PartsModel>& out, std::string* why) {
  if (fs::is_directory(list)) return readPartsFolder(list, out, why);
  std::ifstream in(list);
  if (!in) {
    *why = "--models '" + list + "': cannot be read";
    return false;
  }
  const fs::path base = fs::path(list).parent_path();
  std::string line;
  std::size_t before = out.size();
  for (int number = 1; std::getline(in, line); ++number) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    PartsModel m;
    std::string scale_text, extra;
    fields >> m.path >> m.name >> scale_text >> extra;
    m.where = list + " line " + std::to_string(number);
    if (!extra.empty()) {
      *why = m.where + ": more than 'PATH [NAME [SCALE]]' ('" + extra + "')";
      return false;
    }
    if (!scale_text.empty()) {
      char* end = nullptr;
      m.scale = std::strtod(scale_text.c_str(), &end);
      if (end == scale_text.c_str() || *end != '\0' || !std::isfinite(m.scale) || !(m.scale > 0)) {
        *why = m.where + ": SCALE must be a finite number > 0, got '" + scale_text + "'";
        return false;
      }
    }
    if (fs::path(m.path).is_relative()) m.path = (base / m.path).string();
    if (m.name.empty()) m.name = fs::path(m.path).stem().string();
    out.push_back(std::move(m));
  }
  if (out.size() == before) {
    *why = "--models '" + list + "' lists no model";
    return false;
  }
  return true;
}

int loadPartsModels(const CommandLine& cl, const RecognizerParams& params,
                    std::vector<PartsModel>& out) {
  for (const auto& path : cl.model_list) {
    PartsModel m;
    m.path = path;
    m.name = fs::path(path).stem().string();
    m.where = "--model";
    out.push_back(std::move(m));
  }
  std::string why;
  if (!cl.models_file.empty() && !readPartsList(cl.models_file, out, &why)) return inputError(why);
  uniqueNames(out);
  // Every file is checked and read before any work: a missing one stops the run here.
  for (auto& m : out)
    if (!fs::is_regular_file(m.path))
      return inputError(m.where + ": model '" + m.path + "': no such file");
  for (auto& m : out) {
    if (!loadSurface(m.path, m.surface, &why, params.execution.num_threads, params.normal_k,
                     SurfaceRole::kModel))
      return inputError(m.where + ": model '" + m.path + "': " + why);
    if (m.surface.empty()) return inputError(m.where + ": model '" + m.path + "' has no surface");
    m.scale *= cl.model_factor;  // --model-scale, --model-units / --scene-units
    scaleSurface(m.surface, m.scale);
  }
  return kContinue;
}

namespace {

/// The parts list's result.json (docs/parts_result_schema.json): every model (name, file, its
/// instances with pose, score and inliers, what the competition dropped, the comparison with
/// the ground truth) and the scene preparations (d, samples, seconds), counted once each.
nlohmann::json partsResultJson(const std::vector<PartsModel>& models, const PartsListResult& r,
                               const SceneInput& si, const SceneRun& run, double total,
                               const std::vector<nlohmann::json>& evaluations) {
  nlohmann::json j;
  j["tool"] = kTool;
  j["version"] = PCL_SPINREC_VERSION_STRING;
  j["kind"] = "parts_list";
  j["command_line"] = run.argv;
  j["scene"] = si.label;
  j["scene_surface"] = si.surface_description;
  j["scene_shift"] = shiftJson(si.surface.shift);
  j["total_seconds"] = total;
  j["models"] = nlohmann::json::array();
  for (std::size_t m = 0; m < models.size(); ++m) {
    const PartsListModelResult& mr = r.models[m];
    nlohmann::json instances = nlohmann::json::array();
    for (std::size_t k = 0; k < mr.result.instances.size(); ++k) {
      nlohmann::json e = instanceJson(mr.result.instances[k], si.surface.shift);
      e["instance"] = k;
      e["shared_fraction"] = k < mr.shared_fraction.size() ? mr.shared_fraction[k] : 0.f;
      e["claimed_samples"] = k < mr.claimed_samples.size() ? mr.claimed_samples[k].size() : 0;
      instances.push_back(std::move(e));
    }
    nlohmann::json e;
    e["model"] = m;
    e["name"] = models[m].name;
    e["file"] = models[m].path;
    e["scale"] = models[m].scale;
    e["sampling_interval"] = mr.result.pipeline.sampling_interval;
    e["scene_preparation"] = mr.scene;
    e["instances"] = std::move(instances);
    e["dropped_by_competition"] = mr.dropped_by_competition;
    e["reason"] = mr.result.reason;
    e["warnings"] = mr.result.warnings;
    e["result"] = models[m].name + "/result.json";
    e["ground_truth"] = m < evaluations.size() ? evaluations[m] : nlohmann::json(nullptr);
    j["models"].push_back(std::move(e));
  }
  j["scene_preparations"] = nlohmann::json::array();
  for (std::size_t g = 0; g < r.scene_d.size(); ++g)
    j["scene_preparations"].push_back({{"sampling_interval", r.scene_d[g]},
                                       {"samples", r.scene_samples[g].size()},
                                       {"seconds", r.scene_seconds[g]},
                                       {"stacked_models", r.stacked_models[g]},
                                       {"stacked_seconds", r.stacked_seconds[g]}});
  j["reference_preparation"] = r.reference_scene;
  return j;
}

/// The parts list's scene_labeled.ply: the reference preparation's scene samples (the finest)
/// with the model and instance that claim each (-1 for none) and its colour (the model's, grey
/// for none). Binary PLY: a TLS scene has millions of samples.
std::string partsLabeledPly(const PartsListResult& r) {
  static const SurfaceSamples kNone;
  const SurfaceSamples& samples =
      r.reference_scene >= 0 ? r.scene_samples[static_cast<std::size_t>(r.reference_scene)] : kNone;
  std::vector<std::int32_t> model(samples.size(), -1), instance(samples.size(), -1);
  for (std::size_t m = 0; m < r.models.size(); ++m)
    for (std::size_t k = 0; k < r.models[m].claimed_samples.size(); ++k)
      for (int f : r.models[m].claimed_samples[k]) {
        model[static_cast<std::size_t>(f)] = static_cast<std::int32_t>(m);
        instance[static_cast<std::size_t>(f)] = static_cast<std::int32_t>(k);
      }
  std::ostringstream s;
  s << "ply\nformat binary_little_endian 1.0\n"
       "comment model: index in the parts list (result.json models[].model), -1 for none\n"
       "comment instance: index in that model's instances, -1 for none\n"
    << "element vertex " << samples.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
       "property uchar green\nproperty uchar blue\nproperty int model\nproperty int instance\n"
       "end_header\n";
  std::string out = s.str();
  const std::size_t header = out.size(), record = 3 * 4 + 3 + 2 * 4;
  out.resize(header + record * samples.size());
  char* p = out.data() + header;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3i c = model[i] >= 0 ? instanceColor(static_cast<std::size_t>(model[i]))
                                            : Eigen::Vector3i(160, 160, 160);
    const float xyz[3] = {samples.points[i].x(), samples.points[i].y(), samples.points[i].z()};
    const unsigned char rgb[3] = {static_cast<unsigned char>(c.x()),
                                  static_cast<unsigned char>(c.y()),
                                  static_cast<unsigned char>(c.z())};
    std::memcpy(p, xyz, sizeof xyz);  // little endian: the platforms we build on
    std::memcpy(p + 12, rgb, 3);
    std::memcpy(p + 15, &model[i], 4);
    std::memcpy(p + 19, &instance[i], 4);
    p += record;
  }
  return out;
}

/// Every model's instances as placed in the scene, for the parts list's scan_points.ply / .las.
std::vector<PlacedInstance> partsPlacedInstances(const PartsListResult& r) {
  std::vector<PlacedInstance> placed;
  for (std::size_t m = 0; m < r.models.size(); ++m) {
    const RecognizerResult& res = r.models[m].result;
    for (std::size_t k = 0; k < res.instances.size(); ++k)
      placed.push_back({static_cast<int>(m), static_cast<int>(k), &res.pipeline.model_samples,
                        res.instances[k].T_scene_model, res.pipeline.sampling_interval});
  }
  return placed;
}

/// The parts list's result.png: the scene samples of the finest preparation, each model's
/// instances in the model's colour (instanceColor() of its index in the list).
std::vector<unsigned char> partsPicture(const PartsListResult& r, const Eigen::Vector3f& eye,
                                        int width, int height) {
  if (r.scene_samples.empty())
    return std::vector<unsigned char>(
        static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255);
  std::size_t finest = 0;
  for (std::size_t g = 1; g < r.scene_d.size(); ++g)
    if (r.scene_d[g] < r.scene_d[finest]) finest = g;
  std::vector<PictureModel> drawn;
  for (std::size_t m = 0; m < r.models.size(); ++m) {
    PictureModel pm;
    pm.samples = &r.models[m].result.pipeline.model_samples;
    for (const auto& inst : r.models[m].result.instances) pm.poses.push_back(inst.T_scene_model);
    pm.colour = instanceColor(m);
    drawn.push_back(std::move(pm));
  }
  return renderModels(r.scene_samples[finest], r.scene_d[finest], drawn, eye, width, height);
}

/// One scene with every model: kExitFound / kExitNone, or the exit code that stops the run.
int recognizePartsScene(PartsList& parts, std::vector<PartsModel>& models, SceneInput& si,
                        const SceneRun& run, Progress& progress,
                        const std::vector<ModelCache>& caches) {
  std::string why;
  RecognizerParams params_used = paramsUsed(run, si);
  if (!si.out_dir.empty()) si.scan_points = si.surface.positions();
  si.surface_description = si.surface.description;
  parts.setScene(std::move(si.surface));
  const auto t0 = std::chrono::steady_clock::now();
  PartsListResult r;
  {
    const QuietStdout quiet;
    r = parts.recognize();
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  if (r.cancelled || interruptFlag()) return kExitInterrupted;
  if (!r.ok) return inputError(r.reason);
  if (run.multi) std::printf("scene %s\n", si.label.c_str());
  std::printf("parts list: %zu models, %zu scene preparation(s)\n", models.size(),
              r.scene_d.size());
  bool found = false;
  const ModelCache no_cache;
  auto cacheOf = [&](std::size_t m) -> const ModelCache& {
    return m < caches.size() ? caches[m] : no_cache;
  };
  std::vector<nlohmann::json> evaluations(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    PartsListModelResult& mr = r.models[m];
    RecognizerResult& res = mr.result;
    for (const auto& w : res.warnings)
      std::cerr << "warning: " << models[m].name << ": " << w << "\n";
    if (!res.ok) return inputError("model '" + models[m].name + "': " + res.reason);
    found = found || !res.instances.empty();
    // The preparation's samples lent to the model's result for its table and files (swapped
    // back below, not copied per model).
    SurfaceSamples* scene_samples =
        mr.scene >= 0 ? &r.scene_samples[static_cast<std::size_t>(mr.scene)] : nullptr;
    if (scene_samples) std::swap(res.pipeline.scene_samples, *scene_samples);
    std::printf("model %s (%s): %zu instance(s), %d dropped for another's surface\n",
                models[m].name.c_str(), models[m].path.c_str(), res.instances.size(),
                mr.dropped_by_competition);
    printTable(res, total, si.surface.shift);
    SceneRun model_run = run;
    model_run.model_path = models[m].path;
    model_run.model = &models[m].surface;
    model_run.model_scale = models[m].scale;
    model_run.model_name = models[m].name;
    SceneInput model_si;
    model_si.label = si.label;
    model_si.eye = si.eye;
    model_si.surface.shift = si.surface.shift;  // its result.json's poses in the file's frame
    if (!si.out_dir.empty()) model_si.out_dir = (fs::path(si.out_dir) / models[m].name).string();
    if (!si.gt_path.empty() &&
        !evaluation::loadGroundTruthJson(si.gt_path, models[m].name, model_si.truth, &why))
      return inputError("--gt: " + why);
    shiftTruth(model_si.truth, si.surface.shift);
    if (!model_si.truth.empty() && models[m].surface.isMesh())
      model_run.symmetries = evaluation::modelSymmetries(models[m].surface.mesh);
    nlohmann::json evaluation;
    if (!model_si.truth.empty())
      evaluation = evaluateTruth(res, model_si.truth, model_run.symmetries);
    evaluations[m] = evaluation;
    if (!model_si.out_dir.empty()) {
      params_used.pipeline.sampling_interval = res.pipeline.sampling_interval;
      const nlohmann::json j =
          resultJson(model_run, model_si, res, params_used, cacheOf(m), total, evaluation);
      switch (writeResultFiles(model_run, model_si, res, j, std::nullopt, &why)) {
        case WriteStatus::kInterrupted:
          return kExitInterrupted;
        case WriteStatus::kFailed:
          return inputError(why);
        case WriteStatus::kWritten:
          break;
      }
    }
    if (scene_samples) std::swap(res.pipeline.scene_samples, *scene_samples);
  }
  if (!si.out_dir.empty()) {
    const std::vector<unsigned char> rgb = partsPicture(r, si.eye, run.width, run.height);
    StagedFiles files{fs::path(si.out_dir)};
    if (!files.prepare(&why) ||
        !files.addWith(
            "result.png",
            [&](const std::string& tmp) {
              pcl::io::saveRgbPNGFile(tmp, rgb.data(), run.width, run.height);
              return true;  // PCL reports nothing; StagedFiles checks the file is there
            },
            &why) ||
        !files.add("scene_labeled.ply", partsLabeledPly(r), &why) ||
        !stageScanPoints(files, si, partsPlacedInstances(r), &why) ||
        !files.add("result.json",
                   partsResultJson(models, r, si, run, total, evaluations).dump(2) + "\n", &why) ||
        !files.commit(&why))
      return inputError(why);
    std::printf(
        "  wrote %s/{result.json, scene_labeled.ply, scan_points.ply, result.png} and "
        "%s/<model>/{result.json, "
        "model_in_scene.ply, scene_labeled.ply, instances.txt, instances/<model>_<k>.ply, "
        "result.png}\n",
        si.out_dir.c_str(), si.out_dir.c_str());
  }
  return found ? kExitFound : kExitNone;
}

}  // namespace

int recognizePartsScenes(std::vector<PartsModel>& models, std::vector<SceneInput>& scenes,
                         const SceneRun& run, Progress& progress, const std::string& cache_dir,
                         ModelCacheUse cache_use) {
  PartsListParams params;
  params.recognizer = run.params;
  PartsList parts(params);
  for (auto& m : models) {
    progress.line("model " + m.name + ": " + m.surface.description +
                  (m.scale != 1.0 ? " (scaled by " + std::to_string(m.scale) + ")" : ""));
    parts.addModel(m.name, m.surface, m.interval);
  }
  std::string why;
  std::vector<ModelCache> caches;
  if (!cache_dir.empty()) {
    caches.resize(models.size());
    for (std::size_t m = 0; m < models.size(); ++m)
      if (!openModelCache(cache_dir, models[m].path, caches[m], &why, models[m].name,
                          models[m].scale))
        return inputError("--model-cache: " + why);
    PreparedModelStore store;
    // Read once, before the model's first scene; later scenes reuse what the model keeps.
    store.load = [&](std::size_t m, const ModelRecord& record, std::shared_ptr<PreparedModel>& out,
                     std::string* error) {
      ModelCache& c = caches[m];
      if (c.tried) return true;
      c.tried = true;
      if (!fs::exists(c.file)) return true;
      const auto t0 = std::chrono::steady_clock::now();
      auto kept = std::make_shared<PreparedModel>();
      if (!loadPreparedModel(c.file, record, c.source, *kept, error)) {
        if (cache_use == ModelCacheUse::kReadIfFits) {
          progress.line("model " + models[m].name + ": prepared anew (" + *error + ")");
          error->clear();
          return true;
        }
        *error = "--model-cache: " + *error;
        return false;
      }
      c.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      c.loaded = true;
      c.levels_with_images = levelsWithImages(*kept);
      progress.line("model " + models[m].name + ": prepared model loaded from " + c.file);
      out = std::move(kept);
      return true;
    };
    // Written when it was built, or when a scene added levels to the one read.
    store.save = [&](std::size_t m, const PreparedModel& model, const ModelRecord& record,
                     std::string* error) {
      if (cache_use == ModelCacheUse::kReadIfFits) return true;
      ModelCache& c = caches[m];
      const std::size_t levels = levelsWithImages(model);
      if (levels == 0 || ((c.loaded || c.saved) && levels == c.levels_with_images)) return true;
      if (!savePreparedModel(c.file, model, record, c.source, error)) {
        *error = "--model-cache: " + *error;
        return false;
      }
      c.saved = true;  // the file now holds this model
      c.levels_with_images = levels;
      return true;
    };
    parts.setPreparedModelStore(std::move(store));
  }
  parts.setProgressCallback([&](const std::string& s, double f) { progress.update(s, f); });
  int found_any = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    SceneInput& si = scenes[k];
    if (!loadScene(si, run.params, &why)) return inputError(why);
    progress.line((scenes.size() > 1 ? "scene " + std::to_string(k + 1) + " of " +
                                           std::to_string(scenes.size()) + ": "
                                     : std::string("scene: ")) +
                  si.surface.description);
    const int code = recognizePartsScene(parts, models, si, run, progress, caches);
    if (code == kExitInterrupted) return interrupted();
    if (code == kExitUsage) return kExitUsage;
    found_any += code == kExitFound;
    si.surface = SurfaceInput();
  }
  return found_any > 0 ? kExitFound : kExitNone;
}

}  // namespace pcl_spinrec::app
