#pragma once
/// \file result_files.h
/// The files pcl_spinrec_recognize writes for one scene: result.json, model_in_scene.ply,
/// scene_labeled.ply, scan_points.ply (the scene's own points with their instance, when
/// si.scan_points holds them), instances.txt, instances/<model>_<k>.ply (the model placed at
/// each instance), result.png (and planar_regions.ply with --planar-filter), all or none
/// (staged_files.h).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "scene_run.h"

namespace pcl_spinrec::app {

enum class WriteStatus { kWritten, kInterrupted, kFailed };

/// Writes the files of scene `si` into si.out_dir: staged, then renamed together (result.json
/// last). `j` is result.json; `region_scene` the scene mesh for planar_regions.ply (written when
/// it is set and run.region_model too). kFailed with *why; nothing is left behind unless
/// kWritten.
WriteStatus writeResultFiles(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                             const nlohmann::json& j,
                             const std::optional<TriangleMesh>& region_scene, std::string* why);

}  // namespace pcl_spinrec::app
