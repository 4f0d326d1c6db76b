#pragma once
/// \file json_schema_lite.h
/// A validator for the subset of JSON Schema that docs/result_schema.json uses: type (a name or
/// a list of names), required, properties, additionalProperties (false or a schema), items,
/// minItems, maxItems. Any other keyword except annotations ($schema, $id, title,
/// description) is reported as unsupported, so the schema cannot silently rely on more.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pcl_spinrec::test {

/// Every violation of `schema` by `doc`, as "path: what" lines (path like /instances/0/score);
/// empty when `doc` is valid.
std::vector<std::string> validateJson(const nlohmann::json& doc, const nlohmann::json& schema);

}  // namespace pcl_spinrec::test
