#include "result_files.h"

#include <pcl/io/png_io.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <vector>

#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "picture.h"
#include "ply_binary.h"
#include "report.h"
#include "resources.h"
#include "scan_points.h"
#include "staged_files.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::app {
namespace {

/// Coloured point PLY (ASCII): x y z red green blue.
std::string coloredPly(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<Eigen::Vector3i>& colors) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << points.size()
    << "\nproperty float x\nproperty float y\nproperty float z\n"
       "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (std::size_t i = 0; i < points.size(); ++i)
    s << points[i].x() << ' ' << points[i].y() << ' ' << points[i].z() << ' ' << colors[i].x()
      << ' ' << colors[i].y() << ' ' << colors[i].z() << '\n';
  return s.str();
}

/// model_in_scene.ply: the model samples placed at every instance, in its colour.
std::string modelInScenePly(const RecognizerResult& r) {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3i> colors;
  const auto& ms = r.pipeline.model_samples;
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const Eigen::Matrix3f R = r.instances[k].T_scene_model.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = r.instances[k].T_scene_model.topRightCorner<3, 1>();
    for (const auto& p : ms.points) {
      points.push_back(R * p + t);
      colors.push_back(instanceColor(k));
    }
  }
  return coloredPly(points, colors);
}

/// scene_labeled.ply: the scene samples grey, the inliers of each instance in its colour.
std::string sceneLabeledPly(const RecognizerResult& r) {
  const auto& ss = r.pipeline.scene_samples;
  std::vector<Eigen::Vector3i> scene_colors(ss.size(), Eigen::Vector3i(160, 160, 160));
  for (std::size_t k = r.instances.size(); k-- > 0;)
    for (int s : r.instances[k].scene_inliers) scene_colors[s] = instanceColor(k);
  return coloredPly(ss.points, scene_colors);
}

/// instances/<model>_<k>.ply: the model as read (mesh with its normals and faces, or its points)
/// moved to the instance's pose, in the scene file's frame (the shift added back in double
/// precision; coordinates as doubles then, floats when there is no shift). Binary little endian.
std::string instanceMeshPly(const SurfaceInput& model, const Eigen::Matrix4f& pose,
                            const Eigen::Vector3d& shift) {
  const Eigen::Matrix3d R = pose.topLeftCorner<3, 3>().cast<double>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>().cast<double>() + shift;
  std::vector<Eigen::Vector3f> points, normals;
  if (model.isMesh()) {
    points = model.mesh.vertices();
    if (model.mesh.hasNormals()) normals = model.mesh.normals();
  } else if (model.cloud) {
    for (const auto& q : *model.cloud)
      if (q.getVector3fMap().allFinite()) {
        points.push_back(q.getVector3fMap());
        if (q.getNormalVector3fMap().allFinite()) normals.push_back(q.getNormalVector3fMap());
      }
    if (normals.size() != points.size()) normals.clear();
  }
  const bool wide = !shift.isZero();
  const std::size_t faces = model.isMesh() ? model.mesh.numTriangles() : 0;
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment pcl_spinrec instance\n";
  out += "element vertex " + std::to_string(points.size()) + "\n" + plyPositionProperties(wide);
  if (!normals.empty()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (faces > 0)
    out += "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\n";
  out += "end_header\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    appendPlyPosition(out, R * points[i].cast<double>() + t, wide);
    if (!normals.empty()) {
      const Eigen::Vector3f n = (R * normals[i].cast<double>()).cast<float>();
      for (int a = 0; a < 3; ++a) appendBinary(out, n[a]);
    }
  }
  for (std::size_t f = 0; f < faces; ++f) {
    appendBinary(out, static_cast<std::uint8_t>(3));
    for (int c = 0; c < 3; ++c)
      appendBinary(out, static_cast<std::int32_t>(model.mesh.triangles()[f][c]));
  }
  return out;
}

/// One model's instances as placed in the scene, for scan_points.ply / .las.
std::vector<PlacedInstance> placedInstances(const RecognizerResult& r) {
  std::vector<PlacedInstance> placed;
  for (std::size_t k = 0; k < r.instances.size(); ++k)
    placed.push_back({0, static_cast<int>(k), &r.pipeline.model_samples,
                      r.instances[k].T_scene_model, r.pipeline.sampling_interval});
  return placed;
}

std::string instanceFileName(const std::string& model, std::size_t k) {
  return "instances/" + model + "_" + std::to_string(k) + ".ply";
}

/// Stages instances/<model>_<k>.ply for every instance (k from 1, as instances.txt counts).
bool stageInstanceMeshes(StagedFiles& files, const SceneRun& run, const RecognizerResult& r,
                         const Eigen::Vector3d& shift, std::string* why) {
  if (!run.model) return true;
  for (std::size_t k = 0; k < r.instances.size(); ++k)
    if (!files.add(instanceFileName(run.model_name, k + 1),
                   instanceMeshPly(*run.model, r.instances[k].T_scene_model, shift), why))
      return false;
  return true;
}

/// Removes instances/<model>_<k>.ply left by an earlier run that found more instances.
void removeStaleInstanceMeshes(const fs::path& folder, const SceneRun& run, std::size_t found) {
  if (!run.model) return;
  for (std::size_t k = found + 1;; ++k) {
    std::error_code ec;
    if (!fs::remove(folder / instanceFileName(run.model_name, k), ec)) break;
  }
}

/// planar_regions.ply (paper Fig. 8): the scene's planar regions as the pipeline sees them
/// (scene normals averaged first, PipelineParams).
bool stagePlanarRegions(StagedFiles& files, const SceneRun& run, const TriangleMesh& region_scene,
                        std::string* why) {
  TriangleMesh averaged = region_scene;
  if (!averaged.hasNormals()) averaged.computeVertexNormals();
  NormalAveragingParams na;
  na.iterations = run.params.pipeline.planar_averaging_iterations;
  averaged.setNormals(averageNormals(averaged, na).normals);
  const PlanarRegions regions = extractPlanarRegions(averaged);
  const double s_m = modelPlanarArea(*run.region_model).area;
  return files.addWith(
      "planar_regions.ply",
      [&](const std::string& tmp) {
        return savePlanarRegionsPLY(tmp, averaged, regions, s_m, why);
      },
      why);
}

}  // namespace

WriteStatus writeResultFiles(const SceneRun& run, const SceneInput& si, const RecognizerResult& r,
                             const nlohmann::json& j,
                             const std::optional<TriangleMesh>& region_scene, std::string* why) {
  StagedFiles files{fs::path(si.out_dir)};
  setInterruptOutputFolder(si.out_dir);
  if (interruptFlag()) return WriteStatus::kInterrupted;
  if (!files.prepare(why)) return WriteStatus::kFailed;
  const std::vector<unsigned char> rgb = renderPicture(r, si.eye, run.width, run.height);
  const bool staged =
      files.add("model_in_scene.ply", modelInScenePly(r), why) &&
      files.add("scene_labeled.ply", sceneLabeledPly(r), why) &&
      files.add("instances.txt", instancesText(r, si.surface.shift), why) &&
      stageInstanceMeshes(files, run, r, si.surface.shift, why) &&
      stageScanPoints(files, si, placedInstances(r), why) &&
      files.addWith(
          "result.png",
          [&](const std::string& tmp) {
            pcl::io::saveRgbPNGFile(tmp, rgb.data(), run.width, run.height);
            return true;  // PCL reports nothing; StagedFiles checks the file is there
          },
          why) &&
      files.add("result.json", j.dump(2) + "\n", why);
  bool regions_ok = true;
  if (staged && region_scene && run.region_model)
    regions_ok = stagePlanarRegions(files, run, *region_scene, why);
  if (interruptFlag()) return WriteStatus::kInterrupted;  // the staged files remove themselves
  if (!staged || !regions_ok || !files.commit(why)) return WriteStatus::kFailed;
  removeStaleInstanceMeshes(fs::path(si.out_dir), run, r.instances.size());
  return WriteStatus::kWritten;
}

}  // namespace pcl_spinrec::app
