#include "evaluation/ground_truth.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace pcl_spinrec::evaluation {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool matrixFromJson(const nlohmann::json& j, Eigen::Matrix4f& T) {
  auto number = [](const nlohmann::json& v, float& out) {
    if (!v.is_number()) return false;
    out = v.get<float>();
    return true;
  };
  if (j.is_array() && j.size() == 4 && j[0].is_array()) {
    for (int r = 0; r < 4; ++r) {
      if (!j[r].is_array() || j[r].size() != 4) return false;
      for (int c = 0; c < 4; ++c)
        if (!number(j[r][c], T(r, c))) return false;
    }
    return true;
  }
  if (j.is_array() && j.size() == 16) {
    for (int k = 0; k < 16; ++k)
      if (!number(j[k], T(k / 4, k % 4))) return false;
    return true;
  }
  return false;
}

}  // namespace

bool loadGroundTruthJson(const std::string& path, const std::string& model_name,
                         std::vector<TruthPose>& out, std::string* why) {
  std::ifstream in(path);
  if (!in) return fail(why, "cannot read ground truth '" + path + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return fail(why, "ground truth '" + path + "' is not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("instances") || !j["instances"].is_array())
    return fail(why, "ground truth '" + path + "' has no \"instances\" array");
  for (const auto& i : j["instances"]) {
    if (!i.is_object()) return fail(why, "ground truth '" + path + "': an instance is no object");
    const std::string role = i.value("role", std::string("target"));
    if (role != "target") continue;
    TruthPose t;
    t.model = i.contains("model") && i["model"].is_string() ? i["model"].get<std::string>() : "";
    if (!model_name.empty() && !t.model.empty() && t.model != model_name) continue;
    t.name = i.value("name", std::string("instance"));
    if (!i.contains("T_scene_model") || !matrixFromJson(i["T_scene_model"], t.T_scene_model))
      return fail(
          why, "ground truth '" + path + "': instance '" + t.name + "' has no 4x4 T_scene_model");
    out.push_back(t);
  }
  return true;
}

bool readPoseTable(const std::string& path, std::map<std::string, Eigen::Matrix4f>& out,
                   std::string* why) {
  std::ifstream in(path);
  if (!in) return fail(why, "cannot read the pose table '" + path + "'");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string name;
    Eigen::Matrix4f T;
    if (!(row >> name)) continue;
    for (int k = 0; k < 16; ++k) row >> T(k / 4, k % 4);
    if (row) out[name] = T;
  }
  if (out.empty()) return fail(why, "the pose table '" + path + "' holds no pose");
  return true;
}

bool readYcbPoses(const std::string& path, std::vector<TruthPose>& out, std::string* why) {
  std::ifstream in(path);
  if (!in) return fail(why, "cannot read the pose list '" + path + "'");
  std::string line;
  const std::size_t before = out.size();
  while (std::getline(in, line)) {
    std::istringstream row(line);
    int cls = 0;
    TruthPose t;
    if (line.empty() || line[0] == '#' || !(row >> cls >> t.name)) continue;
    for (int k = 0; k < 12; ++k) row >> t.T_scene_model(k / 4, k % 4);
    if (!row) continue;
    t.model = t.name;
    out.push_back(t);
  }
  if (out.size() == before) return fail(why, "the pose list '" + path + "' holds no pose");
  return true;
}

std::vector<int> matchInstances(std::size_t instances, std::size_t truths,
                                const WithinTolerance& within) {
  std::vector<int> truth_of(instances, -1);
  std::vector<bool> taken(truths, false);
  for (std::size_t k = 0; k < instances; ++k) {
    double best_error = 0.0;
    for (std::size_t g = 0; g < truths; ++g) {
      double error = 0.0;
      if (taken[g] || !within(k, g, &error)) continue;
      if (truth_of[k] < 0 || error < best_error) {
        truth_of[k] = static_cast<int>(g);
        best_error = error;
      }
    }
    if (truth_of[k] >= 0) taken[static_cast<std::size_t>(truth_of[k])] = true;
  }
  return truth_of;
}

MatchCounts countMatches(const std::vector<int>& truth_of_instance, std::size_t truths) {
  MatchCounts c;
  for (const int g : truth_of_instance) g >= 0 ? ++c.found : ++c.false_instances;
  c.missed = static_cast<int>(truths) - c.found;
  return c;
}

}  // namespace pcl_spinrec::evaluation
