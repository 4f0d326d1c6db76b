#pragma once
/// \file scene_run.h
/// One run of pcl_spinrec_recognize over its scenes: what each scene is (file, output folder,
/// ground truth), what all of them share, and the --scenes list.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/ground_truth.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::app {

/// One scene of the run: its file (or the demo's), where its outputs go, its ground truth.
/// Ground-truth poses of the scene file's frame moved into the shifted frame the scene was
/// loaded in (SurfaceInput::shift subtracted from their translations).
void shiftTruth(std::vector<evaluation::TruthPose>& truth, const Eigen::Vector3d& shift);

struct SceneInput {
  std::string label;    ///< the --scene path, or demo:case1
  std::string out_dir;  ///< "" = no files
  SurfaceInput surface;
  bool loaded = false;
  std::vector<evaluation::TruthPose> truth;
  std::string gt_path;      ///< its --gt file ("" = none); a parts list reads it per model
  SurfaceLoadOptions load;  ///< --scan, --shift, --viewpoint
  /// --crop: the box of the scene kept (xmin, ymin, zmin, xmax, ymax, zmax; file coordinates).
  std::optional<std::array<double, 6>> crop;
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();  ///< where result.png looks from
  /// The scene's points as read (finite mesh vertices or cloud points, shifted frame), kept for
  /// scan_points.ply when the surface is handed to the recognizer; empty without --out.
  std::vector<Eigen::Vector3f> scan_points;
  /// SurfaceInput::description of what was read, kept when the surface is handed on.
  std::string surface_description;
};

/// What every scene of a run shares.
struct SceneRun {
  std::vector<std::string> argv;
  RecognizerParams params;
  std::string params_path, model_path;
  bool demo = false;
  int width = 0, height = 0;
  Poses symmetries;
  std::optional<TriangleMesh> region_model;  ///< for planar_regions.ply
  /// The model as read (its mesh, or its points), placed at each instance in
  /// instances/<model_name>_<k>.ply; null: those files are not written. Not owned.
  const SurfaceInput* model = nullptr;
  std::string model_name;
  double model_scale = 1.0;  ///< what the model's coordinates were multiplied by (result.json)
  bool multi = false;        ///< several scenes: a header line before each
};

/// The parameters as used for scene `si`, for result.json: with the scanner position the
/// Recognizer takes from the scene (read before the surface is handed over).
RecognizerParams paramsUsed(const SceneRun& run, const SceneInput& si);

/// Scene paths of a --scenes file: one per line; blank lines and lines starting with # skipped.
bool readSceneList(const std::string& path, std::vector<std::string>& out, std::string* why);

/// --out for each scene: the folder itself for one scene; for several, a subfolder per scene
/// named after its file (with _2, _3, ... when two files share a name).
std::vector<std::string> sceneOutFolders(const std::string& out_dir,
                                         const std::vector<std::string>& scenes);

/// Reads the scene's file unless it is already loaded (the demo's); false with *why (naming
/// --scene) when it cannot be read or has no surface.
bool loadScene(SceneInput& si, const RecognizerParams& params, std::string* why);

/// What loadScene() does once the file is read into si.surface: the --crop box kept (false
/// with *why when nothing is left), the eye, the ground truth shifted; sets si.loaded.
bool finishScene(SceneInput& si, std::string* why);

}  // namespace pcl_spinrec::app
