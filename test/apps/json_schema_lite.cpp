#include "json_schema_lite.h"

#include <set>

namespace pcl_spinrec::test {
namespace {

using Json = nlohmann::json;

bool hasType(const Json& v, const std::string& type) {
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "boolean") return v.is_boolean();
  if (type == "null") return v.is_null();
  if (type == "integer") return v.is_number_integer();
  if (type == "number") return v.is_number();
  return false;
}

void check(const Json& doc, const Json& schema, const std::string& path,
           std::vector<std::string>& errors) {
  static const std::set<std::string> known = {
      "type",    "required", "properties", "additionalProperties", "items", "minItems", "maxItems",
      "$schema", "$id",      "title",      "description"};
  const std::string where = path.empty() ? "/" : path;
  if (!schema.is_object()) {
    errors.push_back(where + ": schema is not an object");
    return;
  }
  for (auto it = schema.begin(); it != schema.end(); ++it)
    if (!known.count(it.key()))
      errors.push_back(where + ": unsupported keyword '" + it.key() + "'");
  if (schema.contains("type")) {
    const Json& t = schema["type"];
    bool ok = false;
    if (t.is_string()) {
      ok = hasType(doc, t.get<std::string>());
    } else {
      for (const auto& name : t) ok = ok || hasType(doc, name.get<std::string>());
    }
    if (!ok) {
      errors.push_back(where + ": expected type " + t.dump() + ", got " + doc.type_name());
      return;
    }
  }
  if (doc.is_object()) {
    if (schema.contains("required"))
      for (const auto& key : schema["required"])
        if (!doc.contains(key.get<std::string>()))
          errors.push_back(where + ": missing required key '" + key.get<std::string>() + "'");
    const Json properties = schema.value("properties", Json::object());
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string child = path + "/" + it.key();
      if (properties.contains(it.key())) {
        check(*it, properties[it.key()], child, errors);
      } else if (schema.contains("additionalProperties")) {
        const Json& extra = schema["additionalProperties"];
        if (extra.is_boolean()) {
          if (!extra.get<bool>()) errors.push_back(child + ": key not in the schema");
        } else {
          check(*it, extra, child, errors);
        }
      }
    }
  }
  if (doc.is_array()) {
    if (schema.contains("minItems") && doc.size() < schema["minItems"].get<std::size_t>())
      errors.push_back(where + ": fewer than " + schema["minItems"].dump() + " items");
    if (schema.contains("maxItems") && doc.size() > schema["maxItems"].get<std::size_t>())
      errors.push_back(where + ": more than " + schema["maxItems"].dump() + " items");
    if (schema.contains("items"))
      for (std::size_t i = 0; i < doc.size(); ++i)
        check(doc[i], schema["items"], path + "/" + std::to_string(i), errors);
  }
}

}  // namespace

std::vector<std::string> validateJson(const nlohmann::json& doc, const nlohmann::json& schema) {
  std::vector<std::string> errors;
  check(doc, schema, "", errors);
  return errors;
}

}  // namespace pcl_spinrec::test
