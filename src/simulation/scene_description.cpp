#include "pcl_spinrec/simulation/scene_description.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "pcl_spinrec/simulation/mesh_builder.h"
#include "scene_presets_embedded.h"

namespace pcl_spinrec {
namespace {

using nlohmann::json;
constexpr float kDegToRad = 3.14159265358979323846f / 180.f;

// Parse error carrying the key path; caught in parseSceneJson and turned into *why.
struct SceneError {
  std::string message;
};

[[noreturn]] void failAt(const std::string& key, const std::string& problem) {
  throw SceneError{key + ": " + problem};
}

double number(const json& j, const std::string& key) {
  if (!j.is_number()) failAt(key, "expected a number");
  return j.get<double>();
}

Eigen::Vector3f vec3(const json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) failAt(key, "expected an array of 3 numbers");
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(number(j[k], key));
  return v;
}

std::pair<double, double> range2(const json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 2) failAt(key, "expected an array [min, max]");
  return {number(j[0], key), number(j[1], key)};
}

std::string text(const json& j, const std::string& key) {
  if (!j.is_string()) failAt(key, "expected a string");
  return j.get<std::string>();
}

// Rejects keys this reader does not know (a typo must not silently fall back to a default).
void checkKeys(const json& j, const std::string& where, const std::set<std::string>& known) {
  if (!j.is_object()) failAt(where, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) failAt(where + "." + it.key(), "unknown key");
}

void parseScanner(const json& j, ScannerParams& s) {
  checkKeys(j, "scanner",
            {"position", "rpy_deg", "azimuth_deg", "elevation_deg", "step_deg", "azimuth_step_deg",
             "elevation_step_deg", "min_range", "max_range", "noise_sigma", "noise_per_metre",
             "incidence_noise_gain", "angular_jitter", "grazing_dropout_deg"});
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero(), rpy = Eigen::Vector3f::Zero();
  if (j.contains("position")) xyz = vec3(j["position"], "scanner.position");
  if (j.contains("rpy_deg")) rpy = vec3(j["rpy_deg"], "scanner.rpy_deg") * kDegToRad;
  s.T_scene_scanner = poseFromXyzRpy(xyz, rpy);
  if (j.contains("azimuth_deg"))
    std::tie(s.azimuth_min_deg, s.azimuth_max_deg) =
        range2(j["azimuth_deg"], "scanner.azimuth_deg");
  if (j.contains("elevation_deg"))
    std::tie(s.elevation_min_deg, s.elevation_max_deg) =
        range2(j["elevation_deg"], "scanner.elevation_deg");
  if (j.contains("step_deg"))
    s.azimuth_step_deg = s.elevation_step_deg = number(j["step_deg"], "scanner.step_deg");
  if (j.contains("azimuth_step_deg"))
    s.azimuth_step_deg = number(j["azimuth_step_deg"], "scanner.azimuth_step_deg");
  if (j.contains("elevation_step_deg"))
    s.elevation_step_deg = number(j["elevation_step_deg"], "scanner.elevation_step_deg");
  if (j.contains("min_range")) s.min_range = number(j["min_range"], "scanner.min_range");
  if (j.contains("max_range")) s.max_range = number(j["max_range"], "scanner.max_range");
  if (j.contains("noise_sigma"))
    s.range_noise_sigma = number(j["noise_sigma"], "scanner.noise_sigma");
  if (j.contains("noise_per_metre"))
    s.range_noise_per_metre = number(j["noise_per_metre"], "scanner.noise_per_metre");
  if (j.contains("incidence_noise_gain"))
    s.incidence_noise_gain = number(j["incidence_noise_gain"], "scanner.incidence_noise_gain");
  if (j.contains("angular_jitter"))
    s.angular_jitter = number(j["angular_jitter"], "scanner.angular_jitter");
  if (j.contains("grazing_dropout_deg"))
    std::tie(s.grazing_dropout_start_deg, s.grazing_dropout_end_deg) =
        range2(j["grazing_dropout_deg"], "scanner.grazing_dropout_deg");
  std::string why;
  if (!s.validate(&why)) failAt("scanner", why);
}

void parseMeshing(const json& j, ScanMeshParams& m) {
  checkKeys(j, "meshing", {"edge_factor", "max_grazing_deg", "max_edge_length"});
  if (j.contains("edge_factor")) m.edge_factor = number(j["edge_factor"], "meshing.edge_factor");
  if (j.contains("max_grazing_deg"))
    m.max_grazing_deg = number(j["max_grazing_deg"], "meshing.max_grazing_deg");
  if (j.contains("max_edge_length"))
    m.max_edge_length = number(j["max_edge_length"], "meshing.max_edge_length");
  std::string why;
  if (!m.validate(&why)) failAt("meshing", why);
}

const std::set<std::string> kObjectKeys = {"name",     "model",   "file",   "scale",
                                           "size",     "length",  "radius", "spacing",
                                           "position", "rpy_deg", "role"};

SceneObjectSpec parseObject(const json& j, const std::string& where,
                            const std::set<std::string>& extra_keys) {
  std::set<std::string> known = kObjectKeys;
  known.insert(extra_keys.begin(), extra_keys.end());
  checkKeys(j, where, known);
  SceneObjectSpec o;
  if (!j.contains("model")) failAt(where + ".model", "missing");
  o.model = text(j["model"], where + ".model");
  if (o.model == "file") {
    if (!j.contains("file")) failAt(where + ".file", "missing (model \"file\" needs a path)");
    o.file = text(j["file"], where + ".file");
  } else {
    const auto names = proceduralModelNames();
    if (std::find(names.begin(), names.end(), o.model) == names.end())
      failAt(where + ".model", "unknown model '" + o.model + "' (a procedural name or \"file\")");
  }
  o.name = j.contains("name") ? text(j["name"], where + ".name") : o.model;
  if (j.contains("scale")) o.scale = static_cast<float>(number(j["scale"], where + ".scale"));
  if (!(o.scale > 0.f)) failAt(where + ".scale", "must be > 0");
  if (j.contains("size")) o.args.size = vec3(j["size"], where + ".size");
  if (j.contains("length"))
    o.args.length = static_cast<float>(number(j["length"], where + ".length"));
  if (j.contains("radius"))
    o.args.radius = static_cast<float>(number(j["radius"], where + ".radius"));
  if (j.contains("spacing"))
    o.args.spacing = static_cast<float>(number(j["spacing"], where + ".spacing"));
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero(), rpy = Eigen::Vector3f::Zero();
  if (j.contains("position")) xyz = vec3(j["position"], where + ".position");
  if (j.contains("rpy_deg")) rpy = vec3(j["rpy_deg"], where + ".rpy_deg") * kDegToRad;
  o.T_scene_model = poseFromXyzRpy(xyz, rpy);
  if (j.contains("role")) o.role = text(j["role"], where + ".role");
  if (o.role != "target" && o.role != "clutter" && o.role != "background")
    failAt(where + ".role", "expected \"target\", \"clutter\" or \"background\"");
  return o;
}

}  // namespace

bool parseSceneJson(const std::string& scene_text, const std::string& base_dir,
                    SceneDescription& out, std::string* why) {
  try {
    const json j = json::parse(scene_text);
    checkKeys(j, "scene",
              {"name", "units", "description", "files_from", "scanner", "meshing", "objects",
               "random_objects", "placement_seed"});
    SceneDescription d;
    d.base_dir = base_dir;
    if (j.contains("files_from")) {
      const std::string from = text(j["files_from"], "files_from");
      if (from == "data_dir") {
        d.files_from_data_dir = true;
        d.base_dir.clear();
      } else if (from != "scene_file") {
        failAt("files_from",
               "expected \"scene_file\" (the default) or \"data_dir\", got \"" + from + "\"");
      }
    }
    if (j.contains("units") && text(j["units"], "units") != "m")
      failAt("units", "only \"m\" (metres) is supported; scale mesh files with \"scale\"");
    d.name = j.contains("name") ? text(j["name"], "name") : "scene";
    if (j.contains("scanner")) parseScanner(j["scanner"], d.scanner);
    if (j.contains("meshing")) parseMeshing(j["meshing"], d.meshing);
    if (j.contains("placement_seed")) {
      if (!j["placement_seed"].is_number_unsigned())
        failAt("placement_seed", "expected an integer >= 0");
      d.placement_seed = j["placement_seed"].get<std::uint64_t>();
    }
    std::set<std::string> names;
    if (j.contains("objects")) {
      if (!j["objects"].is_array()) failAt("objects", "expected an array");
      for (std::size_t k = 0; k < j["objects"].size(); ++k) {
        const std::string where = "objects[" + std::to_string(k) + "]";
        d.objects.push_back(parseObject(j["objects"][k], where, {}));
        if (!names.insert(d.objects.back().name).second)
          failAt(where + ".name", "duplicate instance name '" + d.objects.back().name + "'");
      }
    }
    if (j.contains("random_objects")) {
      if (!j["random_objects"].is_array()) failAt("random_objects", "expected an array");
      for (std::size_t k = 0; k < j["random_objects"].size(); ++k) {
        const std::string where = "random_objects[" + std::to_string(k) + "]";
        const json& r = j["random_objects"][k];
        RandomPlacementSpec p;
        p.object = parseObject(r, where, {"count", "region_min", "region_max", "min_gap"});
        if (r.contains("count")) {
          if (!r["count"].is_number_integer() || r["count"].get<int>() < 0)
            failAt(where + ".count", "expected an integer >= 0");
          p.count = r["count"].get<int>();
        }
        if (!r.contains("region_min") || !r.contains("region_max"))
          failAt(where, "needs \"region_min\" and \"region_max\"");
        p.region_min = vec3(r["region_min"], where + ".region_min");
        p.region_max = vec3(r["region_max"], where + ".region_max");
        if (!(p.region_max.head<2>().array() > p.region_min.head<2>().array()).all())
          failAt(where + ".region_max", "must exceed region_min in x and y");
        if (r.contains("min_gap"))
          p.min_gap = static_cast<float>(number(r["min_gap"], where + ".min_gap"));
        d.random_objects.push_back(std::move(p));
      }
    }
    out = std::move(d);
    return true;
  } catch (const SceneError& e) {
    if (why) *why = e.message;
  } catch (const json::exception& e) {
    if (why) *why = std::string("JSON: ") + e.what();
  }
  return false;
}

bool loadSceneFile(const std::string& path, SceneDescription& out, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    if (why) *why = "cannot open scene file '" + path + "'";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  if (!parseSceneJson(buffer.str(), dir, out, why)) {
    if (why) *why = path + ": " + *why;
    return false;
  }
  return true;
}

std::vector<std::string> presetNames() {
  std::vector<std::string> names;
  for (const auto& p : embeddedScenePresets()) names.push_back(p.name);
  return names;
}

bool presetJson(const std::string& name, std::string& out) {
  for (const auto& p : embeddedScenePresets()) {
    if (name == p.name) {
      out = p.json;
      return true;
    }
  }
  return false;
}

bool loadPreset(const std::string& name, SceneDescription& out, std::string* why) {
  std::string scene_text;
  if (!presetJson(name, scene_text)) {
    if (why) {
      *why = "unknown preset '" + name + "' (known:";
      for (const auto& n : presetNames()) *why += " " + n;
      *why += ")";
    }
    return false;
  }
  if (!parseSceneJson(scene_text, "", out, why)) {
    if (why) *why = "preset " + name + ": " + *why;
    return false;
  }
  return true;
}

}  // namespace pcl_spinrec
