// pcl_spinrec_recognize on the scanner formats (issue 26): a scan as LAS at georeferenced
// coordinates gives the poses of the same scan near the origin, moved back into the file's
// frame, with scene_shift in result.json; --shift, --scan and --version; bad values refused.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>

#include <cstring>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_runner.h"
#include "json_schema_lite.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/version.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class RecognizeScanner : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  static json result(const fs::path& folder) {
    return json::parse(test::readFile(folder / "result.json"));
  }
  fs::path dir_;
};

TEST_F(RecognizeScanner, VersionShiftAndScanOptions) {
  const test::AppRun version = test::runRecognizeApp({"--version"}, dir_);
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out, std::string("pcl_spinrec_recognize ") + PCL_SPINREC_VERSION_STRING + "\n");
  for (const std::string bad : {"1,2", "1,2,3,4", "a,b,c", "1,nan,3", "1;2;3"}) {
    const test::AppRun run =
        test::runRecognizeApp({"--model", "m.ply", "--scene", "s.las", "--shift", bad}, dir_);
    EXPECT_EQ(run.exit_code, 2) << bad;
    EXPECT_NE(run.err.find("--shift must be three finite numbers X,Y,Z, got '" + bad + "'"),
              std::string::npos)
        << run.err;
  }
  const test::AppRun negative =
      test::runRecognizeApp({"--model", "m.ply", "--scene", "s.ptx", "--scan", "-2"}, dir_);
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_NE(negative.err.find("--scan must be a scan index >= 0, got -2"), std::string::npos)
      << negative.err;
  const test::AppRun demo = test::runRecognizeApp({"--demo", "--shift", "1,2,3"}, dir_);
  EXPECT_EQ(demo.exit_code, 2);
  EXPECT_NE(demo.err.find("--scan, --shift and --viewpoint apply to --scene files"),
            std::string::npos)
      << demo.err;
  // --model-scale, --model-units / --scene-units and --crop: bad values named.
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"--model-scale", "0"}, "--model-scale must be a finite number > 0, got '0'"},
      {{"--model-scale", "-2"}, "--model-scale must be a finite number > 0, got '-2'"},
      {{"--model-scale", "1e400"}, "--model-scale must be a finite number > 0"},
      {{"--model-scale", "2x"}, "--model-scale must be a finite number > 0, got '2x'"},
      {{"--model-units", "mm"}, "give --model-units and --scene-units together"},
      {{"--model-units", "yd", "--scene-units", "m"}, "must be mm, cm, m, in or ft, got 'yd'"},
      {{"--crop", "0,0,0,1,1"}, "--crop must be six finite numbers"},
      {{"--crop", "0,0,0,1,1,1,1"}, "--crop must be six finite numbers"},
      {{"--crop", "0,0,2,1,1,1"}, "--crop: each minimum must be below its maximum"},
  };
  for (const auto& [options, message] : refused) {
    std::vector<std::string> args = {"--model", "m.ply", "--scene", "s.las"};
    args.insert(args.end(), options.begin(), options.end());
    const test::AppRun run = test::runRecognizeApp(args, dir_);
    EXPECT_EQ(run.exit_code, 2) << options.front();
    EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
  }
  const test::AppRun demo_scale = test::runRecognizeApp({"--demo", "--model-scale", "2"}, dir_);
  EXPECT_EQ(demo_scale.exit_code, 2);
  const test::AppRun viewpoint =
      test::runRecognizeApp({"--model", "m.ply", "--scene", "s.las", "--viewpoint", "1,2"}, dir_);
  EXPECT_EQ(viewpoint.exit_code, 2);
  EXPECT_NE(viewpoint.err.find("--viewpoint must be three finite numbers X,Y,Z, got '1,2'"),
            std::string::npos)
      << viewpoint.err;
}

TEST_F(RecognizeScanner, AGeoreferencedLasScanGivesThePosesOfTheScanAtTheOrigin) {
  const std::string model = test::dataPath("stanford_bunny_scans/reconstruction/bun_zipper.ply");
  const std::string scan = test::dataPath("stanford_bunny_scans/data/bun000.ply");
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun000.ply");
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  ASSERT_TRUE(loadPointCloud(scan, cloud, nullptr, &error)) << error;
  // The same points as LAS near the origin and at (6e5, 5e6, 300) m, at 0.1 mm.
  const Eigen::Vector3d geo(600000.0, 5000000.0, 300.0);
  std::vector<Eigen::Vector3d> here, there;
  for (const auto& p : cloud) {
    here.push_back(p.getVector3fMap().cast<double>());
    there.push_back(here.back() + geo);
  }
  const fs::path near = dir_ / "near.las", far = dir_ / "far.las";
  ASSERT_TRUE(saveLAS(near.string(), here, 1e-4, nullptr, &error)) << error;
  ASSERT_TRUE(saveLAS(far.string(), there, 1e-4, nullptr, &error)) << error;
  const test::AppRun a = test::runRecognizeApp(
      {"--model", model, "--scene", near.string(), "--quiet", "--out", (dir_ / "a").string()},
      dir_);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const test::AppRun b = test::runRecognizeApp(
      {"--model", model, "--scene", far.string(), "--quiet", "--out", (dir_ / "b").string()}, dir_);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const json ra = result(dir_ / "a"), rb = result(dir_ / "b");
  const std::vector<std::string> violations =
      test::validateJson(rb, json::parse(test::readFile(PCL_SPINREC_RESULT_SCHEMA)));
  EXPECT_TRUE(violations.empty()) << violations.front();
  EXPECT_EQ(ra["scene_shift"], json::array({0.0, 0.0, 0.0}));
  // The shift: the bounding-box centre rounded to whole metres.
  for (int k = 0; k < 3; ++k) {
    const double s = rb["scene_shift"][k].get<double>();
    EXPECT_EQ(s, std::round(s));
    EXPECT_NEAR(s, geo(k), 1.0) << k;
  }
  ASSERT_EQ(ra["instances"].size(), rb["instances"].size());
  ASSERT_GE(ra["instances"].size(), 1u);
  double largest = 0.0;
  for (std::size_t i = 0; i < ra["instances"].size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double ta = ra["instances"][i]["translation"][k].get<double>();
      const double tb = rb["instances"][i]["translation"][k].get<double>();
      const double moved = rb["instances"][i]["T_scene_model"][k][3].get<double>();
      EXPECT_NEAR(tb - geo(k), ta, 1e-3) << "instance " << i << " axis " << k;  // within 1 mm
      EXPECT_EQ(moved, tb);  // the matrix and the translation agree, in the file's frame
      largest = std::max(largest, std::abs(tb - geo(k) - ta));
    }
  std::printf("%zu instance(s) each way; largest translation difference %.3g mm\n",
              ra["instances"].size(), largest * 1e3);
  // instances.txt: per instance a comment line and the 4x4 pose of result.json, in the file's
  // frame.
  std::istringstream text(test::readFile(dir_ / "b" / "instances.txt"));
  std::string line;
  ASSERT_TRUE(std::getline(text, line));
  EXPECT_EQ(line, "# " + std::to_string(rb["instances"].size()) +
                      " instance(s): 4x4 poses model -> scene in the scene file's frame")
      << line;
  std::size_t matrices = 0;
  while (std::getline(text, line)) {
    ASSERT_EQ(line.rfind("# instance " + std::to_string(matrices + 1) + " score ", 0), 0u) << line;
    const json& T = rb["instances"][matrices]["T_scene_model"];
    for (int row = 0; row < 4; ++row) {
      ASSERT_TRUE(std::getline(text, line));
      std::istringstream values(line);
      for (int col = 0; col < 4; ++col) {
        double v = 0.0;
        ASSERT_TRUE(values >> v) << line;
        EXPECT_NEAR(v, T[row][col].get<double>(), col == 3 ? 1e-6 : 1e-7) << row << " " << col;
      }
    }
    ++matrices;
  }
  EXPECT_EQ(matrices, rb["instances"].size());
  // instances/bun_zipper_<k>.ply: the model mesh placed by each pose in the file's frame, as
  // doubles (float would round 5e6 m to 0.5 m).
  TriangleMesh bunny;
  ASSERT_TRUE(loadMesh(model, bunny, {}, nullptr, &error)) << error;
  for (std::size_t i = 0; i < rb["instances"].size(); ++i) {
    const fs::path ply =
        dir_ / "b" / "instances" / ("bun_zipper_" + std::to_string(i + 1) + ".ply");
    pcl::PolygonMesh placed;
    ASSERT_EQ(pcl::io::loadPLYFile(ply.string(), placed), 0) << ply;
    ASSERT_EQ(placed.cloud.width * placed.cloud.height, bunny.numVertices());
    ASSERT_EQ(placed.polygons.size(), bunny.numTriangles());
    ASSERT_GE(placed.cloud.fields.size(), 3u);
    ASSERT_EQ(placed.cloud.fields[0].name, "x");
    ASSERT_EQ(placed.cloud.fields[0].datatype, pcl::PCLPointField::FLOAT64);
    const json& T = rb["instances"][i]["T_scene_model"];
    Eigen::Matrix4d pose;
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) pose(row, col) = T[row][col].get<double>();
    double worst = 0.0;
    for (std::size_t v = 0; v < bunny.numVertices(); ++v) {
      double xyz[3];
      std::memcpy(xyz, &placed.cloud.data[v * placed.cloud.point_step], sizeof xyz);
      const Eigen::Vector3d expected_point =
          pose.topLeftCorner<3, 3>() * bunny.vertices()[v].cast<double>() +
          pose.topRightCorner<3, 1>();
      worst = std::max(worst, (Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) - expected_point).norm());
    }
    EXPECT_LT(worst, 1e-6) << ply;  // the same placement as result.json's pose
  }
  // scan_points.las (the scene was LAS): the scan's points in the file's frame with the model
  // and instance ids of scan_points.ply, as extra fields after format 0's 20 bytes.
  {
    pcl::PointCloud<pcl::PointNormal> las_points;
    CloudLoadReport las_report;
    const std::string las = (dir_ / "b" / "scan_points.las").string();
    ASSERT_TRUE(loadPointCloud(las, las_points, &las_report, &error)) << error;
    ASSERT_EQ(las_points.size(), there.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < there.size(); ++i)
      worst = std::max(
          worst,
          (las_points[i].getVector3fMap().cast<double>() + las_report.shift - there[i]).norm());
    EXPECT_LT(worst, 1e-4);  // the 0.1 mm step
    pcl::PCLPointCloud2 ply;
    ASSERT_EQ(pcl::io::loadPLYFile((dir_ / "b" / "scan_points.ply").string(), ply), 0);
    ASSERT_EQ(ply.width * ply.height, there.size());
    ASSERT_EQ(ply.fields.size(), 5u);
    ASSERT_EQ(ply.fields[4].name, "instance");
    const std::string bytes = test::readFile(las);
    std::uint32_t data = 0;
    std::uint16_t record = 0;
    std::memcpy(&data, &bytes[96], 4);
    std::memcpy(&record, &bytes[105], 2);
    ASSERT_EQ(record, 28u);
    std::size_t on_instances = 0;
    for (std::size_t i = 0; i < there.size(); ++i) {
      std::int32_t las_ids[2], ply_ids[2];
      std::memcpy(las_ids, &bytes[data + i * record + 20], sizeof las_ids);
      std::memcpy(ply_ids, &ply.data[i * ply.point_step + ply.fields[3].offset], sizeof ply_ids);
      ASSERT_EQ(las_ids[0], ply_ids[0]) << i;
      ASSERT_EQ(las_ids[1], ply_ids[1]) << i;
      on_instances += las_ids[1] >= 0;
    }
    EXPECT_GT(on_instances, there.size() / 4);  // the bunny fills most of its own scan
  }
  // --shift given: recorded as given, the poses the same in the file's frame; --scan 1 of a
  // LAS file (one scan) refused with the file named.
  const test::AppRun c =
      test::runRecognizeApp({"--model", model, "--scene", far.string(), "--quiet", "--shift",
                             "600000,5000000,300", "--out", (dir_ / "c").string()},
                            dir_);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  // --viewpoint in the file's frame: recorded shifted, as the verification uses it (a LAS file
  // has no scanner position of its own).
  const Eigen::Vector3d scanner = geo + Eigen::Vector3d(0.0, 0.0, 0.5);
  const test::AppRun v =
      test::runRecognizeApp({"--model", model, "--scene", far.string(), "--quiet", "--viewpoint",
                             "600000,5000000,300.5", "--out", (dir_ / "v").string()},
                            dir_);
  ASSERT_NE(v.exit_code, 2) << v.err;
  const json rd = result(dir_ / "v");
  const json& recorded = rd["parameters"]["recognition"]["verification"]["viewpoint"];
  ASSERT_TRUE(recorded.is_array()) << rd["parameters"].dump();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(recorded[k].get<double>() + rd["scene_shift"][k].get<double>(), scanner(k), 1e-3)
        << k;
  EXPECT_TRUE(ra["parameters"]["recognition"]["verification"]["viewpoint"].is_null());
  // The model in mm: --model-scale 0.001 and --model-units mm --scene-units m give the
  // instances of the model in metres; --crop to a box around the scan in the file's
  // coordinates gives them too, a box beside it nothing to recognize in.
  TriangleMesh bunny_mm = bunny;
  {
    std::vector<Eigen::Vector3f> scaled = bunny.vertices();
    for (auto& p : scaled) p *= 1000.f;
    bunny_mm = TriangleMesh(std::move(scaled), std::vector<Eigen::Vector3i>(bunny.triangles()));
  }
  const fs::path model_mm = dir_ / "bunny_mm.ply";
  ASSERT_TRUE(saveMeshPLY(model_mm.string(), bunny_mm, true, &error)) << error;
  const std::vector<std::vector<std::string>> same_runs = {
      {"--model", model_mm.string(), "--model-scale", "0.001"},
      {"--model", model_mm.string(), "--model-units", "mm", "--scene-units", "m"},
      {"--model", model, "--crop", "599999,4999999,299,600001,5000001,301"},
  };
  for (std::size_t k = 0; k < same_runs.size(); ++k) {
    std::vector<std::string> args = same_runs[k];
    const std::string out = (dir_ / ("same_" + std::to_string(k))).string();
    args.insert(args.end(), {"--scene", far.string(), "--quiet", "--out", out});
    const test::AppRun run = test::runRecognizeApp(args, dir_);
    ASSERT_EQ(run.exit_code, 0) << args[2] << ": " << run.err;
    const json rs = result(out);
    EXPECT_DOUBLE_EQ(rs["model_scale"].get<double>(), k < 2 ? 0.001 : 1.0);
    ASSERT_EQ(rs["instances"].size(), rb["instances"].size()) << args[2];
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(rs["instances"][0]["translation"][axis].get<double>(),
                  rb["instances"][0]["translation"][axis].get<double>(), 1e-3)
          << args[2] << " axis " << axis;
  }
  EXPECT_DOUBLE_EQ(rb["model_scale"].get<double>(), 1.0);
  const test::AppRun empty = test::runRecognizeApp(
      {"--model", model, "--scene", far.string(), "--quiet", "--crop", "0,0,0,1,1,1"}, dir_);
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("--crop leaves nothing of the scene"), std::string::npos) << empty.err;
  const json rc = result(dir_ / "c");
  EXPECT_EQ(rc["scene_shift"], json::array({600000.0, 5000000.0, 300.0}));
  ASSERT_EQ(rc["instances"].size(), rb["instances"].size());
  EXPECT_NEAR(rc["instances"][0]["translation"][0].get<double>(),
              rb["instances"][0]["translation"][0].get<double>(), 1e-3);
  const test::AppRun d = test::runRecognizeApp(
      {"--model", model, "--scene", far.string(), "--quiet", "--scan", "1"}, dir_);
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("scan 1 asked for, but the file holds 1 scan(s)"), std::string::npos)
      << d.err;
  EXPECT_NE(d.err.find("far.las"), std::string::npos) << d.err;
}

}  // namespace
}  // namespace pcl_spinrec
