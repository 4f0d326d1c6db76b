#pragma once
/// \file scene_description.h
/// A scene as data: scanner, meshing and the objects with their poses, read from a small JSON
/// file (format in scenes/README.md). Presets case1, case2, case3 and distance_sweep (paper §5,
/// Table 1 and Table 2), room, large_station (a hall of 114M rays, for streamSimulatedScene())
/// and parts_list (ten instances of eight models; its meshes come
/// from the shared data folder) are compiled in from scenes/*.json. std + Eigen only.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pcl_spinrec/simulation/procedural_models.h"
#include "pcl_spinrec/simulation/scanner_model.h"

namespace pcl_spinrec {

/// One object of a scene: a procedural model or a mesh file, and where it stands.
struct SceneObjectSpec {
  std::string name;   ///< instance name (unique in the scene)
  std::string model;  ///< procedural model name (procedural_models.h) or "file"
  std::string file;   ///< mesh path for model "file" (relative paths: to the scene file's folder)
  float scale = 1.f;  ///< file units to metres (0.001 for a mm file)
  ProceduralModelArgs args;  ///< size / length / radius / spacing
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< pose (metres)
  /// "target" (gets a visible fraction), "clutter", or "background" (room, table: not counted as
  /// an obstacle when placing random objects).
  std::string role = "target";
};

/// `count` copies of `object` at random, non-overlapping, upright poses on the floor of a region.
struct RandomPlacementSpec {
  SceneObjectSpec object;  ///< its T_scene_model is ignored
  int count = 1;
  Eigen::Vector3f region_min = Eigen::Vector3f::Zero();  ///< z = floor height (metres)
  Eigen::Vector3f region_max = Eigen::Vector3f::Zero();  ///< metres
  float min_gap = 0.05f;  ///< horizontal clearance between footprints (metres)
};

/// Everything needed to simulate one scan of a scene.
struct SceneDescription {
  std::string name;
  std::string base_dir;  ///< folder that relative file paths are resolved against
  /// The scene's mesh files are paths in the shared data folder ("files_from": "data_dir"), not
  /// beside the scene file: base_dir is left empty by the parser and must be set to that
  /// folder (pcl_spinrec_simulate_scan --data-dir) before simulateScene().
  bool files_from_data_dir = false;
  ScannerParams scanner;
  ScanMeshParams meshing;
  std::vector<SceneObjectSpec> objects;
  std::vector<RandomPlacementSpec> random_objects;
  std::uint64_t placement_seed = 1;  ///< mixed with the simulation seed for random placements
};

/// Parses scene JSON. Errors name the key and the problem, e.g.
/// "objects[2].position: expected an array of 3 numbers".
bool parseSceneJson(const std::string& text, const std::string& base_dir, SceneDescription& out,
                    std::string* why = nullptr);
/// Reads and parses a scene file (base_dir = the file's folder).
bool loadSceneFile(const std::string& path, SceneDescription& out, std::string* why = nullptr);

/// Names of the compiled-in presets.
std::vector<std::string> presetNames();
/// JSON text of a compiled-in preset; false for an unknown name.
bool presetJson(const std::string& name, std::string& text);
/// Parses a compiled-in preset.
bool loadPreset(const std::string& name, SceneDescription& out, std::string* why = nullptr);

}  // namespace pcl_spinrec
