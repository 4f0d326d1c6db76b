// Scenes end to end through the PCL-facing API: ground truth, presets, JSON errors, files.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/simulation/procedural_models.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "sim_test_helpers.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;

const char* kTwoCartons = R"json({
  "name": "two_cartons",
  "units": "m",
  "scanner": {"position": [0, 0, 0.8], "azimuth_deg": [-20, 20], "elevation_deg": [-30, -5],
              "step_deg": 0.15, "noise_sigma": 0.002},
  "objects": [
    {"name": "floor", "model": "box", "size": [6, 6, 0.1], "spacing": 1.0,
     "position": [2, 0, -0.1], "role": "background"},
    {"name": "near", "model": "carton", "position": [1.8, -0.3, 0], "rpy_deg": [0, 0, 70]},
    {"name": "far", "model": "carton", "position": [2.6, 0.3, 0], "rpy_deg": [0, 0, 20]}
  ]
})json";

SceneDescription parse(const std::string& text) {
  SceneDescription d;
  std::string why;
  EXPECT_TRUE(parseSceneJson(text, "", d, &why)) << why;
  return d;
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SimulatedScene, GroundTruthPosePutsModelWithinThreeSigmaOfItsPoints) {
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulateScene(parse(kTwoCartons), SimulationOptions{}, s, &why)) << why;
  ASSERT_EQ(s.truth.size(), 3u);
  const double sigma = s.scanner.range_noise_sigma;
  for (const auto& t : s.truth) {
    if (t.role != "target") continue;
    SCOPED_TRACE(t.name);
    const TriangleMesh& model = s.models.at(t.model);
    std::size_t n = 0, within = 0;
    for (std::size_t k = 0; k < s.labels.size(); k += 3) {  // every third point keeps this fast
      if (s.labels[k] != t.label) continue;
      ++n;
      within += test::pointMeshDistance((*s.organized)[k].getVector3fMap(), model,
                                        t.T_scene_model) <= 3.0 * sigma;
    }
    ASSERT_GT(n, 50u);
    // Distance to the surface is at most |range noise|: >= 99.73% of draws lie within 3 sigma.
    EXPECT_GE(static_cast<double>(within) / n, 0.995) << within << " of " << n;
    EXPECT_GT(t.visible_fraction, 0.0);
    EXPECT_LE(t.visible_fraction, 1.0);
  }
}

TEST(SimulatedScene, VisibleFractionDropsWhenAnOccluderIsAdded) {
  SimulatedScene before, after;
  ASSERT_TRUE(simulateScene(parse(kTwoCartons), SimulationOptions{}, before));
  SceneDescription d = parse(kTwoCartons);
  SceneObjectSpec wall;
  wall.name = "occluder";
  wall.model = "box";
  wall.args.size = {0.05f, 0.4f, 0.6f};
  wall.role = "clutter";
  wall.T_scene_model(0, 3) = 2.2f;  // between the scanner and the far carton
  wall.T_scene_model(1, 3) = 0.25f;
  d.objects.push_back(wall);
  ASSERT_TRUE(simulateScene(d, SimulationOptions{}, after));
  const double f0 = before.truth[2].visible_fraction, f1 = after.truth[2].visible_fraction;
  EXPECT_GT(f0, 0.9);
  EXPECT_LT(f1, f0 - 0.2) << "before " << f0 << " after " << f1;
  EXPECT_TRUE(std::isnan(after.truth[3].visible_fraction));  // clutter: not tracked
}

TEST(SimulatedScene, OrganizedCloudHasGridShapeNaNsAndSensorOrigin) {
  SimulatedScene s;
  ASSERT_TRUE(simulateScene(parse(kTwoCartons), SimulationOptions{}, s));
  EXPECT_EQ(s.organized->width, static_cast<std::uint32_t>(s.grid.width));
  EXPECT_EQ(s.organized->height, static_cast<std::uint32_t>(s.grid.height));
  EXPECT_TRUE(s.organized->isOrganized());
  EXPECT_TRUE(s.organized->sensor_origin_.head<3>().isApprox(Eigen::Vector3f(0, 0, 0.8f)));
  ASSERT_EQ(s.labels.size(), s.organized->size());
  std::size_t nan = 0;
  for (std::size_t k = 0; k < s.labels.size(); ++k) {
    const bool finite = std::isfinite((*s.organized)[k].x);
    EXPECT_EQ(finite, s.labels[k] >= 0);
    nan += !finite;
  }
  EXPECT_EQ(s.organized->is_dense, nan == 0);
  EXPECT_EQ(s.scan_mesh_labels.size(), s.scan_mesh.numVertices());
}

TEST(SimulatedScene, ScannerFilesHoldTheScanInTheGroundTruthFrame) {
  // case2's scanner is tilted: the PTX registration and the E57 pose carry a real rotation.
  SimulationOptions opt;
  opt.seed = 5;
  opt.resolution_factor = 0.3;
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulatePreset("case2", opt, s, &why)) << why;
  const Eigen::Matrix3f tilt = s.T_scene_scanner.topLeftCorner<3, 3>();
  ASSERT_FALSE(tilt.isIdentity(1e-3f));
  const pcl::PointCloud<pcl::PointXYZ>& grid = *s.organized;
  const fs::path root =
      fs::temp_directory_path() / ("pcl_spinrec_sim_formats_" + std::to_string(::getpid()));
  fs::create_directories(root);
  for (const char* name : {"scan.ptx", "scan.e57", "scan.las"}) {
    SCOPED_TRACE(name);
    const std::string path = (root / name).string();
    ASSERT_TRUE(writeSimulatedScan(s, path, &why)) << why;
    pcl::PointCloud<pcl::PointNormal> cloud;
    CloudLoadReport report;
    ASSERT_TRUE(loadPointCloud(path, cloud, &report, &why)) << why;
    const bool las = std::string(name) == "scan.las";
    std::size_t finite = 0;
    for (const auto& q : grid) finite += q.getVector3fMap().allFinite();
    ASSERT_EQ(cloud.size(), las ? finite : grid.size());  // LAS: the returns only
    std::size_t returns = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      if (!grid[i].getVector3fMap().allFinite()) {
        if (!las) {
          EXPECT_FALSE(cloud[i].getVector3fMap().allFinite()) << i;
        }
        continue;
      }
      const Eigen::Vector3f p = cloud[las ? returns : i].getVector3fMap();
      worst = std::max(worst, (p - grid[i].getVector3fMap()).cast<double>().norm());
      ++returns;
    }
    EXPECT_LT(worst, las ? 1e-4 : 1e-6);  // LAS: the 0.1 mm step
    if (!las) {
      EXPECT_EQ(cloud.width, grid.width);
      EXPECT_EQ(cloud.height, grid.height);
      EXPECT_TRUE(report.has_viewpoint);
      EXPECT_LT((report.viewpoint - s.sensor_origin).norm(), 1e-6f);
    }
  }
  EXPECT_FALSE(writeSimulatedScan(s, (root / "scan.laz").string(), &why));
  EXPECT_NE(why.find("as .ptx, .e57 or .las"), std::string::npos) << why;
  fs::remove_all(root);
}

TEST(SimulatedScene, SameSeedWritesByteIdenticalFilesOtherSeedDiffers) {
  const fs::path root =
      fs::temp_directory_path() / ("pcl_spinrec_sim_" + std::to_string(::getpid()));
  SimulationOptions opt;
  opt.seed = 11;
  std::vector<fs::path> dirs = {root / "a", root / "b", root / "c"};
  for (int i = 0; i < 3; ++i) {
    SimulationOptions o = opt;
    o.num_threads = i == 1 ? 1 : 2;
    if (i == 2) o.seed = 12;
    SimulatedScene s;
    std::string why;
    ASSERT_TRUE(simulateScene(parse(kTwoCartons), o, s, &why)) << why;
    ASSERT_TRUE(writeSimulatedScene(s, o, dirs[i].string(), &why)) << why;
  }
  for (const char* f : {"scan_mesh.ply", "scan.pcd", "ground_truth.json", "models/carton.ply"}) {
    SCOPED_TRACE(f);
    ASSERT_TRUE(fs::exists(dirs[0] / f));
    EXPECT_EQ(readBytes(dirs[0] / f), readBytes(dirs[1] / f));
  }
  EXPECT_NE(readBytes(dirs[0] / "scan.pcd"), readBytes(dirs[2] / "scan.pcd"));
  for (const auto& e : fs::recursive_directory_iterator(root))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  pcl::PointCloud<pcl::PointXYZL> back;
  ASSERT_EQ(pcl::io::loadPCDFile((dirs[0] / "scan.pcd").string(), back), 0);
  EXPECT_GT(back.height, 1u);
  fs::remove_all(root);
}

// The streamed writer (a station too large to hold) must give the very file the held one gives:
// bands of 7 rows (not a divisor of the height), one band, and the counts of the ground truth.
TEST(SimulatedScene, StreamedScanPcdEqualsTheHeldOneBandByBand) {
  const fs::path root =
      fs::temp_directory_path() / ("pcl_spinrec_stream_" + std::to_string(::getpid()));
  SimulationOptions opt;
  opt.seed = 5;
  opt.num_threads = 2;
  const SceneDescription scene = parse(kTwoCartons);
  SimulatedScene held;
  std::string why;
  ASSERT_TRUE(simulateScene(scene, opt, held, &why)) << why;
  ASSERT_TRUE(writeSimulatedScene(held, opt, (root / "held").string(), &why)) << why;
  ASSERT_GT(held.grid.height % 7, 0) << "the bands must not divide the grid evenly";
  for (const int band_rows : {7, 100000}) {
    SCOPED_TRACE(band_rows);
    const fs::path dir = root / ("streamed_" + std::to_string(band_rows));
    SimulatedScene summary;
    double last_progress = 0.0;
    ASSERT_TRUE(streamSimulatedScene(
        scene, opt, dir.string(), summary, &why, [&](double f) { last_progress = f; }, band_rows))
        << why;
    EXPECT_EQ(last_progress, 1.0);
    EXPECT_TRUE(summary.streamed);
    EXPECT_FALSE(fs::exists(dir / "scan_mesh.ply"));
    EXPECT_EQ(readBytes(dir / "scan.pcd"), readBytes(root / "held" / "scan.pcd"));
    EXPECT_EQ(readBytes(dir / "models" / "carton.ply"),
              readBytes(root / "held" / "models" / "carton.ply"));
    EXPECT_EQ(summary.grid.width, held.grid.width);
    EXPECT_EQ(summary.grid.height, held.grid.height);
    EXPECT_EQ(summary.grid.rays, held.grid.rays);
    EXPECT_EQ(summary.grid.returns, held.grid.returns);
    EXPECT_EQ(summary.grid.grazing_dropouts, held.grid.grazing_dropouts);
    EXPECT_EQ(summary.grid.backface_hits, held.grid.backface_hits);
    EXPECT_TRUE(summary.grid.points.empty());
    ASSERT_EQ(summary.truth.size(), held.truth.size());
    for (std::size_t i = 0; i < held.truth.size(); ++i) {
      EXPECT_EQ(summary.truth[i].scan_points, held.truth[i].scan_points) << i;
      EXPECT_EQ(summary.truth[i].unoccluded_points, held.truth[i].unoccluded_points) << i;
      EXPECT_EQ(summary.truth[i].T_scene_model, held.truth[i].T_scene_model) << i;
    }
    const std::string truth = readBytes(dir / "ground_truth.json");
    EXPECT_NE(truth.find("\"scan_mesh\": null"), std::string::npos);
    for (const auto& e : fs::recursive_directory_iterator(dir))
      EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
    // A streamed summary holds no grid: writing it as a held scene is refused, not emptied.
    EXPECT_FALSE(writeSimulatedScene(summary, opt, (root / "again").string(), &why));
    EXPECT_NE(why.find("streamSimulatedScene"), std::string::npos) << why;
  }
  SimulatedScene summary;
  EXPECT_FALSE(
      streamSimulatedScene(scene, opt, (root / "bad").string(), summary, &why, nullptr, 0));
  EXPECT_NE(why.find("band_rows"), std::string::npos) << why;
  fs::remove_all(root);
}

TEST(ScanSimulator, ScanRowsRefusesRowsOutsideTheGrid) {
  ScanSimulator simulator;
  TriangleMesh box;
  ProceduralModelArgs size;
  size.size = Eigen::Vector3f::Ones();
  std::string why;
  ASSERT_TRUE(makeProceduralModel("box", size, box, &why)) << why;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T(0, 3) = 3.f;
  simulator.addInstance(box, T);
  ScannerParams p;
  p.azimuth_step_deg = p.elevation_step_deg = 2.0;
  ScanGrid band;
  for (const auto& [begin, end] :
       std::vector<std::pair<int, int>>{{-1, 3}, {0, p.height() + 1}, {5, 5}, {6, 4}}) {
    EXPECT_FALSE(simulator.scanRows(p, begin, end, band, &why)) << begin << " " << end;
    EXPECT_NE(why.find("rows [" + std::to_string(begin)), std::string::npos) << why;
  }
  ASSERT_TRUE(simulator.scanRows(p, 3, 5, band, &why)) << why;
  EXPECT_EQ(band.height, 2);
  EXPECT_EQ(band.first_row, 3);
  EXPECT_EQ(band.rays, static_cast<std::size_t>(2 * p.width()));
}

TEST(SceneJson, ErrorsNameTheKeyAndTheProblem) {
  SceneDescription d;
  std::string why;
  EXPECT_FALSE(
      parseSceneJson(R"({"objects": [{"model": "carton", "position": [1, 2]}]})", "", d, &why));
  EXPECT_EQ(why, "objects[0].position: expected an array of 3 numbers");
  EXPECT_FALSE(parseSceneJson(R"({"scanner": {"step_deg": -1}})", "", d, &why));
  EXPECT_NE(why.find("scanner"), std::string::npos);
  EXPECT_FALSE(parseSceneJson(R"({"objects": [{"model": "teapot"}]})", "", d, &why));
  EXPECT_NE(why.find("objects[0].model"), std::string::npos);
  EXPECT_FALSE(parseSceneJson(R"({"scaner": {}})", "", d, &why));
  EXPECT_EQ(why, "scene.scaner: unknown key");
  EXPECT_FALSE(parseSceneJson(R"({"units": "mm"})", "", d, &why));
  EXPECT_NE(why.find("units"), std::string::npos);
  EXPECT_FALSE(parseSceneJson("{not json", "", d, &why));
  EXPECT_NE(why.find("JSON"), std::string::npos);
}

TEST(SceneJson, MissingModelFileIsAnError) {
  SceneDescription d =
      parse(R"({"objects": [{"model": "file", "file": "/nonexistent/part.ply"}]})");
  SimulatedScene s;
  std::string why;
  EXPECT_FALSE(simulateScene(d, SimulationOptions{}, s, &why));
  EXPECT_NE(why.find("/nonexistent/part.ply"), std::string::npos) << why;
}

TEST(SceneJson, SceneWithoutReturnsIsReportedNotACrash) {
  SceneDescription d = parse(R"({"scanner": {"azimuth_deg": [-5, 5], "elevation_deg": [-5, 5],
    "step_deg": 0.5}, "objects": [{"model": "carton", "position": [0, 0, 0]}] })");
  d.objects[0].T_scene_model(0, 3) = -5.f;  // behind the scanner
  SimulatedScene s;
  std::string why;
  EXPECT_FALSE(simulateScene(d, SimulationOptions{}, s, &why));
  EXPECT_NE(why.find("no returns"), std::string::npos) << why;
}

TEST(SceneJson, ScannerInsideAModelIsReported) {
  SceneDescription d = parse(R"({"scanner": {"step_deg": 2.0},
    "objects": [{"model": "box", "size": [1, 1, 1], "position": [0, 0, -0.5]}]})");
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulateScene(d, SimulationOptions{}, s, &why)) << why;
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("inside geometry"), std::string::npos);
}

TEST(SceneJson, RandomPlacementsDoNotOverlapAndFollowTheSeed) {
  const char* text = R"({"scanner": {"position": [-2, 0, 1.2], "azimuth_deg": [-40, 40],
    "elevation_deg": [-40, 10], "step_deg": 0.5},
    "objects": [{"name": "room", "model": "room", "size": [6, 5, 3], "role": "background"}],
    "random_objects": [{"name": "part", "model": "jig", "count": 5,
      "region_min": [-1, -1.5, 0], "region_max": [2, 1.5, 0]}]})";
  SimulationOptions o;
  SimulatedScene a, b, c;
  ASSERT_TRUE(simulateScene(parse(text), o, a));
  ASSERT_TRUE(simulateScene(parse(text), o, b));
  o.seed = 2;
  ASSERT_TRUE(simulateScene(parse(text), o, c));
  ASSERT_EQ(a.truth.size(), 6u);
  for (std::size_t i = 1; i < 6; ++i) {
    EXPECT_EQ(a.truth[i].T_scene_model, b.truth[i].T_scene_model);
    EXPECT_NE(a.truth[i].T_scene_model, c.truth[i].T_scene_model);
    for (std::size_t j = 1; j < i; ++j)  // jig footprint < 0.13 m across
      EXPECT_GT((a.truth[i].T_scene_model.col(3) - a.truth[j].T_scene_model.col(3)).norm(), 0.12f);
  }
}

// A procedural model with its own arguments placed at random: every copy uses the one mesh
// (the copies are renamed crate_0, crate_1, ...; the mesh is keyed by the spec's name).
TEST(SceneJson, RandomCopiesOfASizedProceduralModelShareItsMesh) {
  const char* text = R"({"scanner": {"position": [-2, 0, 1.2], "azimuth_deg": [-40, 40],
    "elevation_deg": [-40, 10], "step_deg": 0.5},
    "objects": [{"name": "floor", "model": "box", "size": [5, 4, 0.1], "position": [0, 0, -0.1],
      "role": "background"}],
    "random_objects": [{"name": "crate", "model": "box", "size": [0.3, 0.2, 0.2], "count": 2,
      "region_min": [-1, -1.5, 0], "region_max": [2, 1.5, 0]}]})";
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulateScene(parse(text), SimulationOptions{}, s, &why)) << why;
  ASSERT_EQ(s.truth.size(), 3u);
  EXPECT_EQ(s.truth[1].name, "crate_0");
  EXPECT_EQ(s.truth[2].name, "crate_1");
  EXPECT_EQ(s.truth[1].model, s.truth[2].model);
  EXPECT_EQ(s.models.count(s.truth[1].model), 1u);
  EXPECT_GT(s.truth[1].scan_points + s.truth[2].scan_points, 0u);
}

TEST(SceneJson, FilesFromTheDataFolderNeedThatFolder) {
  SceneDescription d = parse(R"({"files_from": "data_dir",
    "objects": [{"model": "file", "file": "cgal_meshes/meshes/fandisk.off"}]})");
  EXPECT_TRUE(d.files_from_data_dir);
  EXPECT_TRUE(d.base_dir.empty());
  SimulatedScene s;
  std::string why;
  EXPECT_FALSE(simulateScene(d, SimulationOptions{}, s, &why));
  EXPECT_NE(why.find("shared data folder"), std::string::npos) << why;
  EXPECT_FALSE(parseSceneJson(R"({"files_from": "elsewhere"})", "", d, &why));
  EXPECT_NE(why.find("files_from"), std::string::npos) << why;
}

// Issue 5: any mesh file as a model, at random non-overlapping poses in a preset room.
TEST(SimulatedScene, ExternalMeshesAtRandomPosesInTheRoomPreset) {
  const std::string part = "cgal_meshes/meshes/fandisk.off";  // unit-box CAD part
  PCL_SPINREC_REQUIRE_DATA(part);
  SceneDescription d;
  ASSERT_TRUE(loadPreset("room", d));
  RandomPlacementSpec spec;
  spec.object.name = "fandisk";
  spec.object.model = "file";
  spec.object.file = test::dataPath(part);
  spec.object.scale = 0.3f;  // about 0.28 x 0.15 x 0.3 m
  spec.count = 3;
  spec.region_min = {-1.f, -1.f, 0.f};
  spec.region_max = {1.5f, 1.f, 0.f};
  d.random_objects.push_back(spec);
  SimulationOptions o;
  o.resolution_factor = 0.25;
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulateScene(d, o, s, &why)) << why;
  ASSERT_EQ(s.truth.size(), 4u);
  const TriangleMesh& model = s.models.at("fandisk");
  for (std::size_t i = 1; i < 4; ++i) {
    const InstanceTruth& t = s.truth[i];
    SCOPED_TRACE(t.name);
    EXPECT_GT(t.scan_points, 100u);
    EXPECT_GT(t.visible_fraction, 0.0);
    EXPECT_LE(t.visible_fraction, 1.0);
    std::size_t n = 0, within = 0;
    for (std::size_t k = 0; k < s.labels.size(); ++k) {
      if (s.labels[k] != t.label || (n++ % 10) != 0) continue;
      within += test::pointMeshDistance((*s.organized)[k].getVector3fMap(), model,
                                        t.T_scene_model) <= 3.0 * s.scanner.range_noise_sigma;
    }
    EXPECT_GE(static_cast<double>(within) / ((n + 9) / 10), 0.995);
  }
}

class Presets : public ::testing::TestWithParam<std::string> {};

TEST_P(Presets, BuildsAndScansAtReducedResolution) {
  SimulationOptions o;
  o.resolution_factor = GetParam() == "distance_sweep" ? 0.15 : GetParam() == "case3" ? 0.2 : 0.25;
  SimulatedScene s;
  std::string why;
  ASSERT_TRUE(simulatePreset(GetParam(), o, s, &why)) << why;
  EXPECT_GT(s.grid.returns, 1000u);
  EXPECT_GT(s.scan_mesh.numTriangles(), 1000u);
  EXPECT_EQ(s.scan_mesh.numNonManifoldEdges(), 0u);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  for (const auto& t : s.truth) {
    if (t.role != "target") continue;
    EXPECT_GT(t.scan_points, 0u) << t.name;
    EXPECT_GT(t.visible_fraction, 0.0) << t.name;
    EXPECT_LE(t.visible_fraction, 1.0) << t.name;
  }
}

INSTANTIATE_TEST_SUITE_P(All, Presets,
                         ::testing::Values("case1", "case2", "case3", "distance_sweep", "room"));

TEST(Presets, AllFilesAreCompiledIn) {
  const auto names = presetNames();
  for (const char* n :
       {"case1", "case2", "case3", "distance_sweep", "room", "parts_list", "large_station"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

}  // namespace
}  // namespace pcl_spinrec
