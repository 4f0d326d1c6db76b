#include "scene_run.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace pcl_spinrec::app {

RecognizerParams paramsUsed(const SceneRun& run, const SceneInput& si) {
  RecognizerParams params_used = run.params;
  params_used.execution.cancel = nullptr;
  auto& verification = params_used.pipeline.recognition.verification;
  if (si.surface.viewpoint && !verification.has_viewpoint) {
    verification.has_viewpoint = true;
    verification.viewpoint = *si.surface.viewpoint;
  }
  return params_used;
}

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

bool loadScene(SceneInput& si, const RecognizerParams& params, std::string* why) {
  if (si.loaded) return true;
  if (!loadSurface(si.label, si.surface, si.load, why, params.execution.num_threads,
                   params.normal_k)) {
    *why = "--scene: " + *why;
    return false;
  }
  if (si.surface.empty()) {
    *why = "--scene '" + si.label + "' has no surface";
    return false;
  }
  return finishScene(si, why);
}

bool finishScene(SceneInput& si, std::string* why) {
  if (si.crop) {
    const std::array<double, 6>& box = *si.crop;
    const Eigen::Vector3d lo(box[0], box[1], box[2]), hi(box[3], box[4], box[5]);
    cropSurface(si.surface, (lo - si.surface.shift).cast<float>(),
                (hi - si.surface.shift).cast<float>());
    if (si.surface.empty()) {
      *why = "--crop leaves nothing of the scene '" + si.label +
             "' (the box is in the file's "
             "coordinates, before any shift)";
      return false;
    }
  }
  if (si.surface.viewpoint) si.eye = *si.surface.viewpoint;
  shiftTruth(si.truth, si.surface.shift);
  si.loaded = true;
  return true;
}

void shiftTruth(std::vector<evaluation::TruthPose>& truth, const Eigen::Vector3d& shift) {
  for (auto& t : truth)
    t.T_scene_model.topRightCorner<3, 1>() =
        (t.T_scene_model.topRightCorner<3, 1>().cast<double>() - shift).cast<float>();
}

}  // namespace pcl_spinrec::app
