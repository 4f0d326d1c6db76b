#pragma once
/// \file params_json.h
/// RecognizerParams as a JSON document (the --params file of pcl_spinrec_recognize and the
/// "parameters" object of its result.json). Keys mirror the C++ structs:
///   { "sampling_interval": 0.01, "seed": 1, "threads": 0, ...,
///     "recognition": { "max_instances": 0, ..., "correspondences": {...},
///                      "grouping": {...}, "verification": {...} },
///     "icp": { "enabled": true, "max_iterations": 30, "max_distance": 0 },
///     "inlier_distance": 0 }
/// Every key is optional; absent keys keep their current value. Lengths are in input units.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::app {

/// Applies the keys of `doc` to `params`. An unknown key, a value of the wrong type or an
/// out-of-range integer leaves `params` partly updated, returns false and sets *why to a
/// one-line message naming the key (dotted path, e.g. 'recognition.grouping.gamma').
bool applyParamsJson(const nlohmann::json& doc, RecognizerParams& params, std::string* why);

/// Reads `path` and applies it (applyParamsJson()); *why names the file.
bool loadParamsFile(const std::string& path, RecognizerParams& params, std::string* why);

/// Every key applyParamsJson() accepts, with the values of `params` (a valid --params file).
nlohmann::json paramsToJson(const RecognizerParams& params);

/// The shortest decimal that reads back as `f`, as a double for JSON (0.95f is written 0.95,
/// not 0.949999988079071).
double shortestDecimal(float f);

/// Dotted paths of every accepted key (leaves only), in document order.
std::vector<std::string> paramKeys();

}  // namespace pcl_spinrec::app
