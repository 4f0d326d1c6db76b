#pragma once
/// \file simulated_scene.h
/// PCL-facing side of the simulator: a whole simulated scan (scan mesh, organised cloud, labels,
/// ground truth, models) from a scene description or a preset, and writing it to disk.
///
/// Units: metres throughout (ground_truth.json says so in its "units" key).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/simulation/scan_simulator.h"
#include "pcl_spinrec/simulation/scene_description.h"

namespace pcl_spinrec {

/// Run-time choices that are not part of the scene.
struct SimulationOptions {
  std::uint64_t seed = 1;          ///< noise, jitter, dropout and random placements
  double resolution_factor = 1.0;  ///< angular steps divided by this (0.5 = a quarter of the rays)
  double noise_sigma = -1.0;       ///< range noise σ override (metres); < 0 keeps the scene's
  int num_threads = 0;             ///< 0 = OpenMP default; outputs do not depend on it
  bool validate(std::string* why = nullptr) const;
};

/// Ground truth of one instance.
struct InstanceTruth {
  int label = -1;     ///< value in SimulatedScene::labels
  std::string name;   ///< instance name
  std::string model;  ///< key in SimulatedScene::models
  std::string role;   ///< "target", "clutter" or "background"
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< model -> scene (metres)
  std::size_t scan_points = 0;         ///< organised-cloud points on this instance
  std::size_t scan_mesh_vertices = 0;  ///< scan-mesh vertices on this instance
  std::size_t unoccluded_points = 0;   ///< points it would get alone in the scene (targets only)
  double visible_fraction = 0.0;       ///< scan_points / unoccluded_points; NaN if not a target
};

/// One simulated scan with everything the recognition stage and its tests need.
struct SimulatedScene {
  std::string name;
  TriangleMesh scan_mesh;  ///< grid mesh of the scan (scene frame, metres), normals toward sensor
  std::vector<int> scan_mesh_labels;              ///< instance label per scan-mesh vertex
  pcl::PointCloud<pcl::PointXYZ>::Ptr organized;  ///< width = azimuth, height = elevation steps
  std::vector<int> labels;                     ///< instance label per organised point, -1 for NaN
  std::vector<InstanceTruth> truth;            ///< one per instance, index = label
  std::map<std::string, TriangleMesh> models;  ///< model meshes (own frames), outward normals
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
  Eigen::Matrix4f T_scene_scanner = Eigen::Matrix4f::Identity();
  ScannerParams scanner;              ///< the params actually used (after options)
  ScanGrid grid;                      ///< raw grid (counts, true ranges)
  std::vector<std::string> warnings;  ///< e.g. scanner inside geometry, no hits
  double scan_seconds = 0.0;          ///< wall time of the ray casting, visibility rays included
  double mesh_seconds = 0.0;          ///< wall time of the grid meshing and the mesh topology
  /// Written by streamSimulatedScene(): the grid went to disk band by band, so scan_mesh,
  /// organized, labels and grid.points are empty (grid keeps the size and the counts) and
  /// InstanceTruth::scan_mesh_vertices is 0.
  bool streamed = false;
};

/// Progress of a long scan: called with the fraction done in [0, 1] (from one thread).
using SimulationProgress = std::function<void(double fraction)>;

/// Builds the models (procedural or files), places random objects, scans and meshes the grid.
/// False (with *why) for bad options, a missing or unreadable model file, an impossible random
/// placement, or a scene that yields no returns.
bool simulateScene(const SceneDescription& scene, const SimulationOptions& options,
                   SimulatedScene& out, std::string* why = nullptr,
                   const SimulationProgress& progress = nullptr);

/// simulateScene() for a scan too large to hold (a station of 100M points): the grid is cast in
/// bands of `band_rows` rows, each appended to `dir`/scan.pcd (binary PointXYZL organised, the
/// same bytes writeSimulatedScene() writes for the same scene and options) as soon as it is
/// cast; no scan mesh is built. Then models/<model>.ply and ground_truth.json ("scan_mesh":
/// null) are written as writeSimulatedSceneExtras() does. Peak memory: the models, their BVH and
/// one band. `summary` gets everything of the scene but the grid's contents (streamed = true).
/// False (with *why) as simulateScene(), for band_rows < 1, more than 2^31 - 1 rays (a PCD's
/// POINTS), or a write error; scan.pcd appears only complete (written as scan.pcd.partial,
/// renamed).
bool streamSimulatedScene(const SceneDescription& scene, const SimulationOptions& options,
                          const std::string& dir, SimulatedScene& summary,
                          std::string* why = nullptr, const SimulationProgress& progress = nullptr,
                          int band_rows = 64);

/// simulateScene() of a compiled-in preset (scene_description.h: presetNames()).
bool simulatePreset(const std::string& preset, const SimulationOptions& options,
                    SimulatedScene& out, std::string* why = nullptr,
                    const SimulationProgress& progress = nullptr);

/// Loads a mesh file (PLY, OBJ, STL, OFF, VTK: mesh/mesh_io.h loadMesh()), closed components
/// oriented outward, scaled to metres by `scale`. False (with *why) if missing or unreadable.
bool loadModelFile(const std::string& path, float scale, TriangleMesh& out,
                   std::string* why = nullptr);

/// The organised cloud of a grid (NaN for cells without a return, sensor pose set).
pcl::PointCloud<pcl::PointXYZ>::Ptr toOrganizedCloud(const ScanGrid& grid,
                                                     const Eigen::Matrix4f& T_scene_scanner);

/// ground_truth.json text (deterministic: no timings).
std::string groundTruthJson(const SimulatedScene& scene, const SimulationOptions& options);

/// The scanner formats a simulated scan is written as: "ptx", "e57", "las".
bool isSimulatedScanFormat(const std::string& format);

/// Writes scan_mesh.ply (binary), scan.pcd (binary PointXYZL organised: label = instance,
/// 4294967295 for no return), models/<model>.ply, scan.<format> for each of `scan_formats`
/// ("ptx", "e57", "las": writeSimulatedScan()) and ground_truth.json into `dir` (created).
/// Each file is written under a temporary name and renamed, so an interrupted run leaves no
/// complete-looking partial file; ground_truth.json comes last.
bool writeSimulatedScene(const SimulatedScene& scene, const SimulationOptions& options,
                         const std::string& dir, std::string* why = nullptr,
                         const std::vector<std::string>& scan_formats = {});

/// The part of writeSimulatedScene() that does not need the grid: models/<model>.ply, then
/// ground_truth.json (last, so that its presence means the set is complete). `dir` is created.
bool writeSimulatedSceneExtras(const SimulatedScene& scene, const SimulationOptions& options,
                               const std::string& dir, std::string* why = nullptr);

/// Writes the scan as the scanner file the extension of `path` names, in the scene frame of
/// ground_truth.json (metres), as a scanner exports it: .ptx (savePTX(): the grid with the
/// scanner position and T_scene_scanner as the registration, the points in the scanner's
/// frame), .e57 (saveE57(): the grid with rowIndex/columnIndex, T_scene_scanner as the pose,
/// double coordinates), .las (saveLAS(): the returns only, at 0.1 mm). False with *why for
/// another extension or a write error.
bool writeSimulatedScan(const SimulatedScene& scene, const std::string& path,
                        std::string* why = nullptr);

}  // namespace pcl_spinrec
