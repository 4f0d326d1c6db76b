// The app on the YCB-Video frame 000002 gives what the library gives (issue 23 part 6): the
// models as YCB ships them (points.xyz, no normals: a whole object, so normals outward) and the
// frame as an organized PCD, against the Recognizer on the inputs RecognizerYcb uses (the
// evaluation library's YCB readers: the model by loadSurface() as a whole object, the 640 x 480
// grid meshed in memory). Same poses, bit for bit.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app_runner.h"
#include "evaluation/datasets.h"
#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"
#include "support/ycb_frame.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
const char* const kDir = "ycb_video_rgbd_frame000002/";

/// The model as RecognizerYcb reads it.
SurfaceInput libraryModel(const std::string& xyz) {
  SurfaceInput model;
  Eigen::Vector3f centroid;
  std::string error;
  EXPECT_TRUE(evaluation::loadYcbModel(xyz, model, centroid, &error)) << error;
  return model;
}

/// The frame's pixel grid in `grid`, written to dir/frame.pcd as an organized PCD (the app's
/// input); "" when it cannot be.
std::string writeFramePcd(const fs::path& dir, pcl::PointCloud<pcl::PointNormal>& grid) {
  if (!test::loadYcbFrameGrid(grid)) return "";
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(grid, xyz);
  const std::string scene_pcd = (dir / "frame.pcd").string();
  return pcl::io::savePCDFileBinary(scene_pcd, xyz) == 0 ? scene_pcd : "";
}

TEST(RecognizeYcbApp, AppGivesTheLibrarysPosesOnTheFrame) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  const fs::path dir = test::freshTempDir("RecognizeYcbApp");
  pcl::PointCloud<pcl::PointNormal> grid;
  const std::string scene_pcd = writeFramePcd(dir, grid);
  ASSERT_FALSE(scene_pcd.empty());
  SurfaceInput scene;
  std::string error;
  ASSERT_TRUE(surfaceFromCloud(grid, false, scene, &error)) << error;
  for (const char* name :
       {"004_sugar_box", "019_pitcher_base"}) {  // (the two fastest of the four: CI time)
    const std::string points = test::dataPath(std::string(kDir) + "models/" + name + "/points.xyz");
    RecognizerParams params;
    params.execution.num_threads = 2;
    Recognizer recognizer(params);
    recognizer.setModel(libraryModel(points));
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    ASSERT_TRUE(r.ok) << name << ": " << r.reason;
    const fs::path out = dir / name;
    const test::AppRun run =
        test::runRecognizeApp({"--model", points, "--scene", scene_pcd, "--threads", "2", "--quiet",
                               "--out", out.string()},
                              dir);
    ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << name << ": " << run.err;
    const nlohmann::json j = nlohmann::json::parse(test::readFile(out / "result.json"));
    ASSERT_EQ(j["instances"].size(), r.instances.size()) << name;
    for (std::size_t k = 0; k < r.instances.size(); ++k) {
      const auto& T = j["instances"][k]["T_scene_model"];
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
          EXPECT_EQ(T[row][col].get<float>(), r.instances[k].T_scene_model(row, col))
              << name << " instance " << k << " (" << row << ", " << col << ")";
    }
    std::printf("%s: %zu instance(s), the same in the app\n", name, r.instances.size());
  }
  fs::remove_all(dir);
}

// The four objects as one parts list through the app (--models with the four points.xyz): each
// object's result.json evaluated against the frame's ground truth as RecognizerYcb does, the
// issue 23 target of 3 of 4 by ADD (ADD-S for the chef can) with no false instance.
TEST(RecognizeYcbApp, TheFourObjectsAsOnePartsListFindThreeWithNoFalseInstance) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  const fs::path dir = test::freshTempDir("RecognizeYcbAppParts");
  pcl::PointCloud<pcl::PointNormal> grid;
  const std::string scene_pcd = writeFramePcd(dir, grid);
  ASSERT_FALSE(scene_pcd.empty());
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(evaluation::readYcbPoses(test::dataPath(std::string(kDir) + "gt_poses_000002.txt"),
                                       poses, &error))
      << error;
  std::string list;
  for (const auto& p : poses)
    list += test::dataPath(std::string(kDir) + "models/" + p.name + "/points.xyz") + " " + p.name +
            "\n";
  test::writeFile(dir / "parts.txt", list);
  const fs::path out = dir / "out";
  const test::AppRun run =
      test::runRecognizeApp({"--models", (dir / "parts.txt").string(), "--scene", scene_pcd,
                             "--threads", "2", "--quiet", "--out", out.string()},
                            dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  int found = 0, false_instances = 0;
  for (const auto& p : poses) {
    SurfaceInput model;
    Eigen::Vector3f centroid;
    ASSERT_TRUE(evaluation::loadYcbModel(
        test::dataPath(std::string(kDir) + "models/" + p.name + "/points.xyz"), model, centroid,
        &error))
        << error;
    const evaluation::PoseDistance distance(model.positions(), p.T_scene_model);
    const nlohmann::json j = nlohmann::json::parse(test::readFile(out / p.name / "result.json"));
    std::vector<Eigen::Matrix4f> found_poses;
    std::vector<float> scores;
    for (const auto& inst : j["instances"]) {
      Eigen::Matrix4f T;
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
          T(row, col) = inst["T_scene_model"][row][col].get<float>();
      found_poses.push_back(T);
      scores.push_back(inst["score"].get<float>());
    }
    const test::YcbTally t =
        test::tallyYcbInstances(p.name, found_poses, scores, distance, p.T_scene_model, centroid);
    found += t.found;
    false_instances += t.false_instances + std::max(0, t.at_truth - 1);
  }
  std::printf("app parts list: %d of %zu found, %d false\n", found, poses.size(), false_instances);
  EXPECT_EQ(found, 3);
  EXPECT_EQ(false_instances, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pcl_spinrec
