// The evaluation support library (src/evaluation): the ground-truth readers, the one-to-one
// matching of found instances to the truth, ADD / ADD-S, the YCB frame reader.
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "evaluation/datasets.h"
#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"

namespace pcl_spinrec::evaluation {
namespace {

namespace fs = std::filesystem;

/// This process's folder for the files the tests write (removed after the last test).
fs::path scratch() {
  return fs::temp_directory_path() / ("pcl_spinrec_evaluation_" + std::to_string(::getpid()));
}

class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(scratch()); }
};
const ::testing::Environment* const kRemoveScratch =
    ::testing::AddGlobalTestEnvironment(new RemoveScratch);

/// A file of `text` in scratch().
std::string writeFile(const std::string& name, const std::string& text) {
  fs::create_directories(scratch());
  const fs::path path = scratch() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

TEST(Evaluation, MatchingTakesTheClosestFreeTruthWithinTolerance) {
  // Instances at x = 0.9, 1.05, 5; truths at 1 and 1.1; tolerance 0.3.
  const std::vector<double> found = {0.9, 1.05, 5.0}, truth = {1.0, 1.1};
  auto within = [&](std::size_t k, std::size_t g, double* e) {
    *e = std::abs(found[k] - truth[g]);
    return *e <= 0.3;
  };
  const std::vector<int> m = matchInstances(found.size(), truth.size(), within);
  // The first instance takes the closer truth (1.0, not 1.1); the second the one left; the
  // third matches none.
  EXPECT_EQ(m, (std::vector<int>{0, 1, -1}));
  const MatchCounts c = countMatches(m, truth.size());
  EXPECT_EQ(c.found, 2);
  EXPECT_EQ(c.missed, 0);
  EXPECT_EQ(c.false_instances, 1);
  // A truth is taken once: two instances on the same single truth give one true, one false.
  const std::vector<int> twice =
      matchInstances(2, 1, [](std::size_t, std::size_t, double* e) { return *e = 0.0, true; });
  EXPECT_EQ(twice, (std::vector<int>{0, -1}));
  EXPECT_EQ(countMatches(twice, 1).false_instances, 1);
  EXPECT_EQ(countMatches({}, 3).missed, 3);
}

TEST(Evaluation, GroundTruthJsonKeepsTheModelsTargets) {
  const std::string path = writeFile("gt.json", R"({"instances": [
    {"name": "carton_1", "model": "carton", "role": "target",
     "T_scene_model": [[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]},
    {"name": "jig_1", "model": "jig", "role": "target",
     "T_scene_model": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
    {"name": "box_1", "model": "box", "role": "clutter",
     "T_scene_model": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}]})");
  std::vector<TruthPose> all, cartons;
  std::string why;
  ASSERT_TRUE(loadGroundTruthJson(path, "", all, &why)) << why;
  ASSERT_EQ(all.size(), 2u);  // the clutter is not a target
  ASSERT_TRUE(loadGroundTruthJson(path, "carton", cartons, &why)) << why;
  ASSERT_EQ(cartons.size(), 1u);
  EXPECT_EQ(cartons[0].name, "carton_1");
  EXPECT_EQ(cartons[0].model, "carton");
  EXPECT_EQ(cartons[0].T_scene_model(1, 3), 2.f);
  EXPECT_EQ(all[1].T_scene_model, Eigen::Matrix4f::Identity());
}

TEST(Evaluation, GroundTruthJsonErrorsNameTheFile) {
  std::vector<TruthPose> out;
  std::string why;
  EXPECT_FALSE(loadGroundTruthJson("/nonexistent/gt.json", "", out, &why));
  EXPECT_NE(why.find("/nonexistent/gt.json"), std::string::npos) << why;
  const std::string bad = writeFile("bad.json", "{\"instances\": [");
  EXPECT_FALSE(loadGroundTruthJson(bad, "", out, &why));
  EXPECT_NE(why.find("not valid JSON"), std::string::npos) << why;
  const std::string none = writeFile("none.json", "{\"poses\": []}");
  EXPECT_FALSE(loadGroundTruthJson(none, "", out, &why));
  EXPECT_NE(why.find("no \"instances\""), std::string::npos) << why;
  const std::string short_pose =
      writeFile("short.json", R"({"instances": [{"name": "a", "T_scene_model": [1, 2, 3]}]})");
  EXPECT_FALSE(loadGroundTruthJson(short_pose, "", out, &why));
  EXPECT_NE(why.find("'a' has no 4x4"), std::string::npos) << why;
  const std::string text_entry = writeFile(
      "text.json", R"({"instances": [{"name": "b", "T_scene_model": [1,0,0,0, 0,1,0,0, 0,0,1,0,
                                                                      0,0,0,"one"]}]})");
  EXPECT_FALSE(loadGroundTruthJson(text_entry, "", out, &why));
  EXPECT_NE(why.find("'b' has no 4x4"), std::string::npos) << why;
  EXPECT_TRUE(out.empty());
}

TEST(Evaluation, PoseTablesAndYcbPoseLists) {
  std::map<std::string, Eigen::Matrix4f> table;
  std::string why;
  const std::string t = writeFile("table.txt",
                                  "scan_a.ply 1 0 0 0.5 0 1 0 0 0 0 1 0 0 0 0 1\n"
                                  "a line that is no pose\n"
                                  "scan_b.ply 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\n");  // 15 numbers
  ASSERT_TRUE(readPoseTable(t, table, &why)) << why;
  ASSERT_EQ(table.size(), 1u);
  EXPECT_EQ(table.at("scan_a.ply")(0, 3), 0.5f);
  std::map<std::string, Eigen::Matrix4f> empty;
  EXPECT_FALSE(readPoseTable(writeFile("empty.txt", "\n"), empty, &why));
  EXPECT_NE(why.find("no pose"), std::string::npos) << why;

  std::vector<TruthPose> ycb;
  const std::string y = writeFile("gt_poses.txt",
                                  "# class name r00 r01 r02 t0 r10 r11 r12 t1 r20 r21 r22 t2\n"
                                  "3 004_sugar_box 0 -1 0 0.1 1 0 0 0.2 0 0 1 0.3\n");
  ASSERT_TRUE(readYcbPoses(y, ycb, &why)) << why;
  ASSERT_EQ(ycb.size(), 1u);
  EXPECT_EQ(ycb[0].name, "004_sugar_box");
  EXPECT_EQ(ycb[0].T_scene_model(0, 1), -1.f);
  EXPECT_EQ(ycb[0].T_scene_model(2, 3), 0.3f);
  EXPECT_EQ(ycb[0].T_scene_model.row(3), Eigen::RowVector4f(0, 0, 0, 1));
  EXPECT_FALSE(readYcbPoses("/nonexistent/gt_poses.txt", ycb, &why));
}

TEST(Evaluation, AddAndAddsOfKnownPoses) {
  // A ring of 36 points: turned by one step onto itself, ADD is the chord, ADD-S zero.
  std::vector<Eigen::Vector3f> ring;
  for (int i = 0; i < 36; ++i) {
    const double a = i * M_PI / 18.0;
    ring.emplace_back(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.f);
  }
  Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
  truth.topRightCorner<3, 1>() = Eigen::Vector3f(1.f, 2.f, 3.f);
  const PoseDistance distance(ring, truth);
  EXPECT_NEAR(distance.add(truth), 0.0, 1e-6);
  EXPECT_NEAR(distance.adds(truth), 0.0, 1e-6);
  Eigen::Matrix4f turned = truth;
  turned.topLeftCorner<3, 3>() =
      Eigen::AngleAxisf(static_cast<float>(M_PI / 18.0), Eigen::Vector3f::UnitZ()).matrix();
  EXPECT_NEAR(distance.add(turned), 2.0 * std::sin(M_PI / 36.0), 1e-5);
  EXPECT_NEAR(distance.adds(turned), 0.0, 1e-5);
  Eigen::Matrix4f shifted = truth;
  shifted(2, 3) += 0.25f;  // off the ring's plane: every point 0.25 from its nearest
  EXPECT_NEAR(distance.add(shifted), 0.25, 1e-5);
  EXPECT_NEAR(distance.adds(shifted), 0.25, 1e-5);
  EXPECT_NEAR(diameterOf(ring), 2.0, 1e-5);
  EXPECT_EQ(diameterOf({}), 0.0);
}

/// A YCB-style cloud PLY: the header, then per point x y z (float), label (uchar), u v (ushort).
std::string ycbCloud(const std::vector<std::array<float, 3>>& xyz,
                     const std::vector<std::array<std::uint16_t, 2>>& uv, std::size_t declared) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                  std::to_string(declared) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar label\n"
                  "property ushort u\nproperty ushort v\nend_header\n";
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    char record[17] = {};
    std::memcpy(record, xyz[i].data(), 12);
    std::memcpy(record + 13, &uv[i][0], 2);
    std::memcpy(record + 15, &uv[i][1], 2);
    s.append(record, sizeof record);
  }
  return s;
}

TEST(Evaluation, YcbFrameGridPutsPointsOnTheirPixels) {
  const std::string path = writeFile(
      "frame.ply", ycbCloud({{0.1f, 0.2f, 0.3f}, {1.f, 2.f, 3.f}}, {{{1, 0}}, {{2, 1}}}, 2));
  pcl::PointCloud<pcl::PointNormal> grid;
  std::string why;
  ASSERT_TRUE(loadYcbFrameGrid(path, grid, &why, 3, 2)) << why;
  ASSERT_EQ(grid.width, 3u);
  ASSERT_EQ(grid.height, 2u);
  EXPECT_EQ(grid.at(1, 0).y, 0.2f);
  EXPECT_EQ(grid.at(2, 1).z, 3.f);
  EXPECT_TRUE(std::isnan(grid.at(0, 0).x));
  EXPECT_FALSE(grid.is_dense);
  // A pixel outside the grid, a truncated file, no vertices: refused, naming the file.
  EXPECT_FALSE(loadYcbFrameGrid(writeFile("outside.ply", ycbCloud({{0, 0, 0}}, {{{3, 0}}}, 1)),
                                grid, &why, 3, 2));
  EXPECT_NE(why.find("outside the 3 x 2 grid"), std::string::npos) << why;
  const std::string truncated = writeFile("truncated.ply", ycbCloud({{0, 0, 0}}, {{{0, 0}}}, 2));
  EXPECT_FALSE(loadYcbFrameGrid(truncated, grid, &why, 3, 2));
  EXPECT_NE(why.find(truncated + ": truncated"), std::string::npos) << why;
  EXPECT_FALSE(loadYcbFrameGrid(writeFile("none.ply", ycbCloud({}, {}, 0)), grid, &why, 3, 2));
  EXPECT_NE(why.find("no vertices"), std::string::npos) << why;
}

}  // namespace
}  // namespace pcl_spinrec::evaluation
