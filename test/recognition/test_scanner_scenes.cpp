// Recognition from the scanner formats: a simulated scan written as PCD, as PTX and as E57 by the
// simulator (writeSimulatedScan()), and as E57 turned, at scaled-integer coordinates (saveE57()),
// gives the same instances; the same scan
// as LAS at georeferenced coordinates (~6e5, 5e6 m, shifted on loading) gives the poses of the same
// points near the origin, once the shift is added back.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>

#include <Eigen/Geometry>
#include <cmath>

#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

struct Found {
  std::vector<Eigen::Matrix4d> poses;  ///< in the file's frame (shift added back)
  std::string reason;
};

/// The carton recognized in the scene file `path` at sampling interval d (0: the default).
Found recognizeFile(const std::string& path, const TriangleMesh& model, float d) {
  Found out;
  SurfaceInput scene;
  std::string error;
  if (!loadSurface(path, scene, &error, 2)) {
    out.reason = error;
    return out;
  }
  RecognizerParams p;
  p.execution.num_threads = 2;
  p.pipeline.sampling_interval = d;
  Recognizer r(p);
  SurfaceInput m;
  m.mesh = model;
  r.setModel(m);
  const Eigen::Vector3d shift = scene.shift;
  r.setScene(std::move(scene));
  const RecognizerResult res = r.recognize();
  out.reason = res.reason;
  for (const auto& inst : res.instances) {
    Eigen::Matrix4d T = inst.T_scene_model.cast<double>();
    T.topRightCorner<3, 1>() += shift;
    out.poses.push_back(T);
  }
  return out;
}

/// Largest translation (m) and rotation (deg) difference between pose lists matched in order of
/// nearest translation; +inf when the counts differ.
std::pair<double, double> largestDifference(const std::vector<Eigen::Matrix4d>& a,
                                            const std::vector<Eigen::Matrix4d>& b,
                                            const Eigen::Vector3d& offset) {
  if (a.size() != b.size()) return {INFINITY, INFINITY};
  double dt = 0.0, dr = 0.0;
  for (const Eigen::Matrix4d& x : a) {
    double best = INFINITY, best_r = INFINITY;
    for (const Eigen::Matrix4d& y : b) {
      const double t = (x.topRightCorner<3, 1>() + offset - y.topRightCorner<3, 1>()).norm();
      if (t < best) {
        best = t;
        const Eigen::AngleAxisd aa(
            Eigen::Matrix3d(x.topLeftCorner<3, 3>().transpose() * y.topLeftCorner<3, 3>()));
        best_r = aa.angle() * 180.0 / M_PI;
      }
    }
    dt = std::max(dt, best);
    dr = std::max(dr, best_r);
  }
  return {dt, dr};
}

class ScannerScenes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimulationOptions options;
    options.seed = 3;
    options.resolution_factor = 0.5;  // a cloud without grid (LAS) needs this density here
    sim_ = new SimulatedScene;
    std::string why;
    ASSERT_TRUE(simulatePreset("case1", options, *sim_, &why)) << why;
  }
  static void TearDownTestSuite() {
    delete sim_;
    sim_ = nullptr;
  }
  static SimulatedScene* sim_;
};
SimulatedScene* ScannerScenes::sim_ = nullptr;

TEST_F(ScannerScenes, PtxAndPcdOfOneScanGiveTheSameInstances) {
  const pcl::PointCloud<pcl::PointXYZ>& grid = *sim_->organized;
  const std::string pcd = ::testing::TempDir() + "/pcl_spinrec_scan_case1.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(pcd, grid), 0);
  // PTX as the simulator writes it (pcl_spinrec_simulate_scan --scan-formats ptx): the same
  // grid (a column per azimuth step), the scanner where the simulator put it.
  const std::string ptx = ::testing::TempDir() + "/pcl_spinrec_scan_case1.ptx";
  std::string error;
  ASSERT_TRUE(writeSimulatedScan(*sim_, ptx, &error)) << error;
  const TriangleMesh& carton = sim_->models.at("carton");
  const Found from_pcd = recognizeFile(pcd, carton, 0.015f);
  const Found from_ptx = recognizeFile(ptx, carton, 0.015f);
  ASSERT_GE(from_pcd.poses.size(), 1u) << from_pcd.reason;
  const auto [dt, dr] = largestDifference(from_pcd.poses, from_ptx.poses, Eigen::Vector3d::Zero());
  std::printf("PCD %zu instances, PTX %zu; largest pose difference %.3g mm, %.3g deg\n",
              from_pcd.poses.size(), from_ptx.poses.size(), dt * 1e3, dr);
  EXPECT_EQ(from_ptx.poses.size(), from_pcd.poses.size()) << from_ptx.reason;
  EXPECT_LT(dt, 1e-3);
  EXPECT_LT(dr, 0.1);
}

TEST_F(ScannerScenes, E57AndPcdOfOneScanGiveTheSameInstances) {
  const pcl::PointCloud<pcl::PointXYZ>& grid = *sim_->organized;
  const std::string pcd = ::testing::TempDir() + "/pcl_spinrec_scan_case1_e57.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(pcd, grid), 0);
  // E57: the same grid, the scanner's frame turned and moved as a registered scan is (the
  // points in the file are in the scanner's frame; the pose maps them back).
  E57Scan scan;
  scan.columns = grid.width;
  scan.rows = grid.height;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = sim_->sensor_origin.cast<double>();
  scan.pose = pose.matrix();
  for (const auto& q : grid) scan.points.push_back(q.getVector3fMap().cast<double>());
  const TriangleMesh& carton = sim_->models.at("carton");
  const Found from_pcd = recognizeFile(pcd, carton, 0.015f);
  ASSERT_GE(from_pcd.poses.size(), 1u) << from_pcd.reason;
  // As the simulator writes it (--scan-formats e57: double coordinates, the simulator's scanner
  // pose), and with the pose above at an integer step of 1e-5 m.
  for (const double step : {-1.0, 1e-5}) {
    const std::string e57 = ::testing::TempDir() + "/pcl_spinrec_scan_case1.e57";
    std::string error;
    if (step < 0.0) {
      ASSERT_TRUE(writeSimulatedScan(*sim_, e57, &error)) << error;
    } else {
      E57WriteOptions options;
      options.scaled_integer_step = step;
      ASSERT_TRUE(saveE57(e57, {scan}, options, &error)) << error;
    }
    const Found from_e57 = recognizeFile(e57, carton, 0.015f);
    const auto [dt, dr] =
        largestDifference(from_pcd.poses, from_e57.poses, Eigen::Vector3d::Zero());
    std::printf("PCD %zu instances, E57 (%s) %zu; largest pose difference %.3g mm, %.3g deg\n",
                from_pcd.poses.size(),
                step < 0.0 ? "simulator's, double" : "turned pose, step 1e-5 m",
                from_e57.poses.size(), dt * 1e3, dr);
    EXPECT_EQ(from_e57.poses.size(), from_pcd.poses.size()) << from_e57.reason;
    EXPECT_LT(dt, 1e-3);
    EXPECT_LT(dr, 0.1);
  }
}

TEST_F(ScannerScenes, AGeoreferencedLasSceneGivesThePosesOfTheSceneAtTheOrigin) {
  const pcl::PointCloud<pcl::PointXYZ>& grid = *sim_->organized;
  const Eigen::Vector3d geo(600000.0, 5000000.0, 0.0);
  std::vector<Eigen::Vector3d> here, there;
  for (const auto& q : grid)
    if (q.getVector3fMap().allFinite()) {
      here.push_back(q.getVector3fMap().cast<double>());
      there.push_back(here.back() + geo);
    }
  const std::string near = ::testing::TempDir() + "/pcl_spinrec_scan_origin.las";
  const std::string far = ::testing::TempDir() + "/pcl_spinrec_scan_georeferenced.las";
  std::string error;
  ASSERT_TRUE(saveLAS(near, here, 1e-4, nullptr, &error)) << error;
  ASSERT_TRUE(saveLAS(far, there, 1e-4, nullptr, &error)) << error;
  const TriangleMesh& carton = sim_->models.at("carton");
  // d from the scan's point spacing (0): the same for both, as their points are.
  const Found at_origin = recognizeFile(near, carton, 0.f);
  const Found georeferenced = recognizeFile(far, carton, 0.f);
  ASSERT_GE(at_origin.poses.size(), 1u) << "reason: " << at_origin.reason;
  const auto [dt, dr] = largestDifference(at_origin.poses, georeferenced.poses, geo);
  std::printf(
      "at the origin %zu instances, georeferenced %zu; largest pose difference %.3g mm, "
      "%.3g deg\n",
      at_origin.poses.size(), georeferenced.poses.size(), dt * 1e3, dr);
  EXPECT_EQ(georeferenced.poses.size(), at_origin.poses.size()) << georeferenced.reason;
  EXPECT_LT(dt, 1e-3);
}

}  // namespace
}  // namespace pcl_spinrec
