#pragma once
// Preset scene JSON compiled into the library (generated from scenes/*.json at configure time by
// src/simulation/CMakeLists.txt), so presets work from a build tree without installing.

#include <vector>

namespace pcl_spinrec {

struct EmbeddedScenePreset {
  const char* name;
  const char* json;
};

const std::vector<EmbeddedScenePreset>& embeddedScenePresets();

}  // namespace pcl_spinrec
