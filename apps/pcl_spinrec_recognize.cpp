// pcl_spinrec_recognize: finds every instance of a model in a scene scan (paper Fig. 3) and
// writes what it found: a table on stdout, result.json, the models placed in the scene, the
// scene samples labelled by instance, and a picture. Documented in docs/app.md; result.json in
// docs/result_schema.json.
//
// Exit codes: 0 ran and found instances, 1 ran and found none, 2 bad usage or input,
// 130 interrupted (SIGINT / SIGTERM; no output files).
#include <pcl/console/print.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "recognize/command_line.h"
#include "recognize/exit_codes.h"
#include "recognize/model_cache.h"
#include "recognize/parts_run.h"
#include "recognize/progress.h"
#include "recognize/report.h"
#include "recognize/resources.h"
#include "recognize/result_files.h"
#include "recognize/scene_run.h"

namespace fs = std::filesystem;
using namespace pcl_spinrec;
using app::CommandLine;
using app::inputError;
using app::interrupted;
using app::kContinue;
using app::kExitFound;
using app::kExitNone;
using app::kExitUsage;
using app::SceneInput;
using app::SceneRun;
using app::usageError;

namespace {

/// --demo: the carton and the simulated scan of paper case 1 with its ground truth.
int simulateDemo(const RecognizerParams& params, const std::string& out_dir,
                 app::Progress& progress, SurfaceInput& model, std::vector<SceneInput>& scenes) {
  progress.line("demo: simulating paper case 1 (four cartons on the floor, clutter) ...");
  SimulationOptions options;
  options.seed = params.execution.seed;
  options.resolution_factor = 1.0;  // the paper's case 1 at full size (187k scan vertices)
  options.num_threads = params.execution.num_threads;
  SimulatedScene simulated;
  std::string why;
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
                                   std::to_string(simulated.scan_mesh.numVertices()) + " vertices";
  for (const auto& t : simulated.truth)
    if (t.role == "target" && t.model == "carton")
      demo_scene.truth.push_back({t.name, t.model, t.T_scene_model});
  demo_scene.eye = simulated.sensor_origin;
  demo_scene.loaded = true;
  scenes.push_back(std::move(demo_scene));
  return kContinue;
}

/// --model, --scene / --scenes, --gt: the model read, the scenes listed with their output
/// folders and ground truth (their files are read later, loadScene()).
int loadInputs(const CommandLine& cl, const RecognizerParams& params, SurfaceInput& model,
               std::vector<SceneInput>& scenes) {
  std::string why;
  const bool parts = app::isPartsList(cl);  // (the models are read by loadPartsModels())
  if (!parts && !loadSurface(cl.model_path, model, &why, params.execution.num_threads,
                             params.normal_k, SurfaceRole::kModel))
    return inputError("--model: " + why);
  if (!parts && model.empty()) return inputError("--model '" + cl.model_path + "' has no surface");
  if (!parts) app::scaleSurface(model, cl.model_factor);  // --model-scale, --model-units
  std::vector<std::string> scene_paths = cl.scene_list;
  if (!cl.scenes_file.empty() && !app::readSceneList(cl.scenes_file, scene_paths, &why))
    return inputError("--scenes: " + why);
  if (!cl.gt_paths.empty() && cl.gt_paths.size() != scene_paths.size())
    return usageError("give one --gt per scene (" + std::to_string(scene_paths.size()) +
                      " scenes, " + std::to_string(cl.gt_paths.size()) + " --gt)");
  const std::vector<std::string> folders = app::sceneOutFolders(cl.out_dir, scene_paths);
  for (std::size_t k = 0; k < scene_paths.size(); ++k) {
    SceneInput si;
    si.label = scene_paths[k];
    si.out_dir = folders[k];
    if (!cl.gt_paths.empty()) si.gt_path = cl.gt_paths[k];
    si.load.scan = cl.scan;
    si.load.shift = cl.shift;
    si.load.viewpoint = cl.viewpoint;
    si.crop = cl.crop;
    if (!parts && !cl.gt_paths.empty() &&
        !evaluation::loadGroundTruthJson(cl.gt_paths[k], fs::path(cl.model_path).stem().string(),
                                         si.truth, &why))
      return inputError("--gt: " + why);
    scenes.push_back(std::move(si));
  }
  // Every scene file is checked before any work: a missing one stops the run here.
  for (const auto& si : scenes)
    if (!fs::is_regular_file(si.label))
      return inputError("--scene '" + si.label + "': no such file");
  return kContinue;
}

/// What every scene shares: the command line, the parameters (cancelled by SIGINT / SIGTERM),
/// the picture size, the model's self-symmetries and its planar regions.
SceneRun makeSceneRun(const CommandLine& cl, const RecognizerParams& params,
                      const SurfaceInput& model, const std::vector<SceneInput>& scenes) {
  SceneRun run;
  run.argv = cl.argv;
  run.params = params;
  run.params_path = cl.params_path;
  run.width = cl.width;
  run.height = cl.height;
  run.demo = cl.demo;
  run.model_path = cl.model_path;
  run.multi = scenes.size() > 1;
  // Pose errors against --gt are symmetry-aware: a carton turned by a half turn about one of
  // its axes is the same surface (core/symmetry.h).
  bool any_truth = false;
  for (const auto& si : scenes) any_truth = any_truth || !si.truth.empty();
  if (any_truth && model.isMesh()) run.symmetries = evaluation::modelSymmetries(model.mesh);
  if (params.pipeline.planar_filter && model.isMesh()) run.region_model = model.mesh;
  run.params.execution.cancel = &app::interruptFlag();
  return run;
}

/// The files of one scene (result_files.h) and the line saying so: kContinue, or the exit code.
int writeSceneFiles(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                    const nlohmann::json& j, const std::optional<TriangleMesh>& region_scene) {
  std::string why;
  switch (app::writeResultFiles(run, si, r, j, region_scene, &why)) {
    case app::WriteStatus::kInterrupted:
      return app::kExitInterrupted;
    case app::WriteStatus::kFailed:
      return inputError(why);
    case app::WriteStatus::kWritten:
      break;
  }
  std::printf(
      "  wrote %s/{result.json, model_in_scene.ply, scene_labeled.ply, scan_points.ply, "
      "instances.txt, instances/%s_<k>.ply, result.png%s}\n",
      si.out_dir.c_str(), run.model_name.c_str(), region_scene ? ", planar_regions.ply" : "");
  return kContinue;
}

/// Recognizes the model in one scene (moved into the recognizer), prints the table and the
/// ground-truth comparison, writes the files. Exit code of this scene: found, none, usage
/// (bad input), interrupted.
int recognizeScene(Recognizer& recognizer, SceneInput& si, const SceneRun& run,
                   app::ModelCache& cache, app::Progress& progress) {
  std::string why;
  RecognizerParams params_used = paramsUsed(run, si);
  // The planar regions picture (paper Fig. 8) needs the scene mesh after it is moved below.
  std::optional<TriangleMesh> region_scene;
  if (run.params.pipeline.planar_filter && !si.out_dir.empty() && si.surface.isMesh() &&
      run.region_model)
    region_scene = si.surface.mesh;
  if (!si.out_dir.empty()) si.scan_points = si.surface.positions();
  recognizer.setScene(std::move(si.surface));
  if (cache.enabled && !cache.tried && !app::loadModelCache(recognizer, cache, &why))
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
  app::printTable(r, total, si.surface.shift);
  nlohmann::json evaluation;
  if (!si.truth.empty()) evaluation = app::evaluateTruth(r, si.truth, run.symmetries);
  if (!si.out_dir.empty()) {
    const nlohmann::json j = app::resultJson(run, si, r, params_used, cache, total, evaluation);
    const int code = writeSceneFiles(run, si, r, j, region_scene);
    if (code != kContinue) return code;
  }
  return r.instances.empty() ? kExitNone : kExitFound;
}

/// Every scene in turn (read when its turn comes), then the model cache written: the exit code
/// of the run.
int recognizeScenes(Recognizer& recognizer, std::vector<SceneInput>& scenes, const SceneRun& run,
                    app::ModelCache& cache, app::Progress& progress) {
  std::string why;
  int found_any = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    SceneInput& si = scenes[k];
    if (!app::loadScene(si, run.params, &why)) return inputError(why);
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
  if (cache.enabled && !app::saveModelCache(recognizer, cache, &why))
    return inputError("--model-cache: " + why);
  return found_any > 0 ? kExitFound : kExitNone;
}

}  // namespace

int main(int argc, char** argv) {
  // First, before any thread starts: the allocator keeps freed memory, SIGINT / SIGTERM cancel
  // the run (resources.h).
  app::keepFreedMemory();
  app::installInterruptHandling(0.75);
  CommandLine cl;
  if (const int code = parseCommandLine(argc, argv, cl); code != kContinue) return code;
  RecognizerParams params;
  if (const int code = resolveParameters(cl, params); code != kContinue) return code;
  // The library reports through PCL's console too; the app prints every message itself.
  if (!cl.vm.count("verbose")) pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  app::Progress progress(stderr, isatty(fileno(stderr)) != 0, cl.vm.count("quiet") > 0);

  // Inputs: the model (or the parts list's models) once; the scenes one at a time
  // (recognizeScenes()).
  SurfaceInput model;
  std::vector<SceneInput> scenes;
  std::vector<app::PartsModel> parts;
  int code = app::isPartsList(cl) ? app::loadPartsModels(cl, params, parts) : kContinue;
  if (code != kContinue) return code;
  code = cl.demo ? simulateDemo(params, cl.out_dir, progress, model, scenes)
                 : loadInputs(cl, params, model, scenes);
  if (code != kContinue) return code;
  // The first scene is read before any work (a bad file stops the run with one message); the
  // others when their turn comes.
  std::string why;
  if (!app::loadScene(scenes.front(), params, &why)) return inputError(why);
  if (app::interruptFlag()) return interrupted();
  if (!parts.empty()) {
    SceneRun run = makeSceneRun(cl, params, model, scenes);
    run.model_path.clear();
    return app::recognizePartsScenes(parts, scenes, run, progress, cl.model_cache);
  }
  progress.line("model: " + model.description);
  SceneRun run = makeSceneRun(cl, params, model, scenes);
  // The model as read stays for instances/<model>_<k>.ply; the recognizer takes its own copy.
  const SurfaceInput model_as_read = model;
  run.model = &model_as_read;
  run.model_name = cl.demo ? "carton" : fs::path(cl.model_path).stem().string();
  run.model_scale = cl.model_factor;

  Recognizer recognizer(run.params);
  recognizer.setModel(std::move(model));
  recognizer.setProgressCallback([&](const std::string& s, double f) { progress.update(s, f); });
  app::ModelCache cache;
  if (!cl.model_cache.empty() && !cl.demo &&
      !app::openModelCache(cl.model_cache, cl.model_path, cache, &why, "", cl.model_factor))
    return inputError("--model-cache: " + why);
  return recognizeScenes(recognizer, scenes, run, cache, progress);
}
