#include "result_files.h"

#include <pcl/io/png_io.h>

#include <Eigen/Core>
#include <filesystem>
#include <sstream>
#include <vector>

#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "picture.h"
#include "report.h"
#include "resources.h"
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
  return WriteStatus::kWritten;
}

}  // namespace pcl_spinrec::app
