#include "params_json.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <variant>

namespace pcl_spinrec::app {
namespace {

using Json = nlohmann::json;

/// The scanner position of verification: null (taken from the scene file, if it has one) or
/// [x, y, z] in scene coordinates.
struct ViewpointRef {
  VerificationParams* verification;
};

using Target = std::variant<float*, int*, bool*, std::uint64_t*, ViewpointRef>;

struct Field {
  std::string path;  ///< dotted, e.g. "recognition.grouping.gamma"
  Target target;
};

/// The one list of keys: reading, writing and the key listing all walk it.
std::vector<Field> fieldsOf(RecognizerParams& p) {
  PipelineParams& pp = p.pipeline;
  ExecutionContext& ex = p.execution;
  RecognitionParams& rp = pp.recognition;
  CorrespondenceParams& cp = rp.correspondences;
  GroupingParams& gp = rp.grouping;
  VerificationParams& vp = rp.verification;
  return {
      {"sampling_interval", &pp.sampling_interval},
      {"interval_divisor", &pp.interval_divisor},
      {"normal_averaging_iterations", &pp.normal_averaging_iterations},
      {"normal_averaging_radius_factor", &pp.normal_averaging_radius_factor},
      {"image_width", &pp.image_width},
      {"bin_size_factor", &pp.bin_size_factor},
      {"support_angle_deg", &pp.support_angle_deg},
      {"min_support_points", &pp.min_support_points},
      {"drop_enclosed_model_samples", &pp.drop_enclosed_model_samples},
      {"max_planar_fraction", &pp.max_planar_fraction},
      {"coarse_level", &pp.coarse_level},
      {"scene_image_fraction", &pp.scene_image_fraction},
      {"planar_filter", &pp.planar_filter},
      {"planar_averaging_iterations", &pp.planar_averaging_iterations},
      {"threads", &ex.num_threads},
      {"seed", &ex.seed},
      {"max_memory_bytes", &ex.max_memory_bytes},
      {"recognition.max_hypotheses", &rp.max_hypotheses},
      {"recognition.merge_translation", &rp.merge_translation},
      {"recognition.merge_rotation_deg", &rp.merge_rotation_deg},
      {"recognition.merge_shared_fraction", &rp.merge_shared_fraction},
      {"recognition.max_instances", &rp.max_instances},
      {"recognition.symmetry_extent_tolerance", &rp.symmetry_extent_tolerance},
      {"recognition.symmetry_min_gain", &rp.symmetry_min_gain},
      {"recognition.symmetry_see_through_check", &rp.symmetry_see_through_check},
      {"recognition.line_of_sight_test", &rp.line_of_sight_test},
      {"recognition.line_of_sight_max_see_through", &rp.line_of_sight_max_see_through},
      {"recognition.line_of_sight_refine", &rp.line_of_sight_refine},
      {"recognition.correspondences.auto_lambda", &cp.auto_lambda},
      {"recognition.correspondences.lambda", &cp.similarity.lambda},
      {"recognition.correspondences.min_overlap", &cp.similarity.min_overlap},
      {"recognition.correspondences.model_tile", &cp.similarity.model_tile},
      {"recognition.correspondences.scene_tile", &cp.similarity.scene_tile},
      {"recognition.correspondences.candidate_fraction", &cp.candidate_fraction},
      {"recognition.correspondences.distribution_sample", &cp.distribution_sample},
      {"recognition.correspondences.outlier_iqr_factor", &cp.outlier_iqr_factor},
      {"recognition.correspondences.relative_similarity", &cp.relative_similarity},
      {"recognition.correspondences.max_correspondences", &cp.max_correspondences},
      {"recognition.correspondences.rank_balanced_share", &cp.rank_balanced_share},
      {"recognition.grouping.consistency_threshold", &gp.consistency_threshold},
      {"recognition.grouping.gamma", &gp.gamma},
      {"recognition.grouping.min_consistent_fraction", &gp.min_consistent_fraction},
      {"recognition.grouping.min_group_size", &gp.min_group_size},
      {"recognition.grouping.max_group_size", &gp.max_group_size},
      {"recognition.verification.distance_threshold", &vp.distance_threshold},
      {"recognition.verification.normal_weight", &vp.normal_weight},
      {"recognition.verification.spread_radius", &vp.spread_radius},
      {"recognition.verification.min_valid_fraction", &vp.min_valid_fraction},
      {"recognition.verification.min_normal_spread", &vp.min_normal_spread},
      {"recognition.verification.max_free_space_violations", &vp.max_free_space_violations},
      {"recognition.verification.free_space_depth", &vp.free_space_depth},
      {"recognition.verification.refine_iterations", &vp.refine_iterations},
      {"recognition.verification.viewpoint", ViewpointRef{&vp}},
      {"icp.enabled", &p.icp},
      {"icp.max_iterations", &p.icp_max_iterations},
      {"icp.max_distance", &p.icp_max_distance},
      {"inlier_distance", &p.inlier_distance},
      {"merge_centroid_factor", &p.merge_centroid_factor},
      {"max_surface_continuation", &p.max_surface_continuation},
      {"sparse_model_min_neighbors", &p.sparse_model_min_neighbors},
      {"max_extra_model_averaging", &p.max_extra_model_averaging},
      {"model_roughness_ratio", &p.model_roughness_ratio},
      {"normal_k", &p.normal_k},
  };
}

/// "/a/b" JSON pointer of a dotted path.
Json::json_pointer pointerOf(const std::string& path) {
  std::string s = "/" + path;
  for (char& c : s)
    if (c == '.') c = '/';
  return Json::json_pointer(s);
}

std::string typeName(const Json& v) {
  if (v.is_number_integer()) return "integer " + v.dump();
  if (v.is_number()) return "number " + v.dump();
  if (v.is_string()) return "string " + v.dump();
  return std::string(v.type_name());
}

struct Reader {
  const Json& value;
  const std::string& path;
  std::string* why;

  bool fail(const std::string& expected) const {
    if (why) *why = "key '" + path + "' must be " + expected + ", got " + typeName(value);
    return false;
  }
  bool operator()(float* f) const {
    if (!value.is_number()) return fail("a number");
    const double x = value.get<double>();
    if (!std::isfinite(static_cast<float>(x))) return fail("a finite number (float range)");
    *f = static_cast<float>(x);
    return true;
  }
  bool operator()(int* i) const {
    if (!value.is_number_integer()) return fail("an integer");
    if (value.is_number_unsigned() ? value.get<std::uint64_t>() >
                                         static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                                   : (value.get<std::int64_t>() < std::numeric_limits<int>::min() ||
                                      value.get<std::int64_t>() > std::numeric_limits<int>::max()))
      return fail("an integer in the int range");
    *i = value.get<int>();
    return true;
  }
  bool operator()(bool* b) const {
    if (!value.is_boolean()) return fail("true or false");
    *b = value.get<bool>();
    return true;
  }
  bool operator()(std::uint64_t* u) const {
    if (!value.is_number_unsigned()) return fail("an integer >= 0");
    *u = value.get<std::uint64_t>();
    return true;
  }
  bool operator()(ViewpointRef v) const {
    if (value.is_null()) {
      v.verification->has_viewpoint = false;
      v.verification->viewpoint = Eigen::Vector3f::Zero();
      return true;
    }
    if (!value.is_array() || value.size() != 3) return fail("null or [x, y, z]");
    for (const auto& c : value)
      if (!c.is_number()) return fail("null or [x, y, z] of numbers");
    v.verification->has_viewpoint = true;
    for (int k = 0; k < 3; ++k) v.verification->viewpoint[k] = value[k].get<float>();
    return true;
  }
};

}  // namespace

double shortestDecimal(float f) {
  char buf[32];
  for (int precision = 6; precision < 9; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, static_cast<double>(f));
    if (std::strtof(buf, nullptr) == f) return std::strtod(buf, nullptr);
  }
  return static_cast<double>(f);
}

namespace {

struct Writer {
  Json& out;
  Json::json_pointer at;
  template <class T>
  void operator()(T* x) const {
    out[at] = *x;
  }
  void operator()(float* x) const { out[at] = shortestDecimal(*x); }
  void operator()(ViewpointRef v) const {
    if (v.verification->has_viewpoint)
      out[at] = {shortestDecimal(v.verification->viewpoint.x()),
                 shortestDecimal(v.verification->viewpoint.y()),
                 shortestDecimal(v.verification->viewpoint.z())};
    else
      out[at] = nullptr;
  }
};

/// Walks `doc` (the object at dotted `prefix`) against the field list.
bool applyObject(const Json& doc, const std::string& prefix, const std::vector<Field>& fields,
                 const std::set<std::string>& sections, std::string* why) {
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (sections.count(path)) {
      if (!it->is_object()) {
        if (why) *why = "key '" + path + "' must be an object, got " + typeName(*it);
        return false;
      }
      if (!applyObject(*it, path, fields, sections, why)) return false;
      continue;
    }
    const Field* field = nullptr;
    for (const auto& f : fields)
      if (f.path == path) field = &f;
    if (!field) {
      std::string known;
      for (const auto& f : fields) {
        const auto dot = f.path.rfind('.');
        const std::string parent = dot == std::string::npos ? "" : f.path.substr(0, dot);
        if (parent == prefix)
          known += (known.empty() ? "" : ", ") + f.path.substr(parent.size() + !parent.empty());
      }
      for (const auto& s : sections) {
        const auto dot = s.rfind('.');
        const std::string parent = dot == std::string::npos ? "" : s.substr(0, dot);
        if (parent == prefix) known += ", " + s.substr(parent.size() + !parent.empty());
      }
      if (why)
        *why = "unknown key '" + path + "' (keys " +
               (prefix.empty() ? std::string("at the top level") : "in '" + prefix + "'") + ": " +
               known + ")";
      return false;
    }
    if (!std::visit(Reader{*it, path, why}, field->target)) return false;
  }
  return true;
}

}  // namespace

bool applyParamsJson(const nlohmann::json& doc, RecognizerParams& params, std::string* why) {
  if (!doc.is_object()) {
    if (why) *why = "the parameters must be a JSON object, got " + typeName(doc);
    return false;
  }
  const std::vector<Field> fields = fieldsOf(params);
  std::set<std::string> sections;
  for (const auto& f : fields)
    for (auto dot = f.path.find('.'); dot != std::string::npos; dot = f.path.find('.', dot + 1))
      sections.insert(f.path.substr(0, dot));
  return applyObject(doc, "", fields, sections, why);
}

bool loadParamsFile(const std::string& path, RecognizerParams& params, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    if (why) *why = "--params: cannot read '" + path + "'";
    return false;
  }
  Json doc;
  try {
    doc = Json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const std::exception& e) {
    if (why) *why = "--params '" + path + "' is not valid JSON: " + e.what();
    return false;
  }
  std::string reason;
  if (!applyParamsJson(doc, params, &reason)) {
    if (why) *why = "--params '" + path + "': " + reason;
    return false;
  }
  return true;
}

nlohmann::json paramsToJson(const RecognizerParams& params) {
  RecognizerParams copy = params;
  Json out = Json::object();
  for (const auto& f : fieldsOf(copy)) std::visit(Writer{out, pointerOf(f.path)}, f.target);
  return out;
}

std::vector<std::string> paramKeys() {
  RecognizerParams p;
  std::vector<std::string> keys;
  for (const auto& f : fieldsOf(p)) keys.push_back(f.path);
  return keys;
}

}  // namespace pcl_spinrec::app
