// E57 (ASTM E2807): the bunny files of ../shared/data (double and scaled-integer coordinates, as
// libE57's reference writer made them), files written by saveE57() (organized grids, poses,
// georeferenced translations, several scans), and damaged files refused with where and what.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "io/io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using test::readAll;
using test::writeTemp;

// The test's own CRC-32C, to damage a file's contents without tripping its page checksums.
std::uint32_t crc32c(const char* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= static_cast<unsigned char>(data[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ ((crc & 1u) ? 0x82F63B78u : 0u);
  }
  return crc ^ 0xFFFFFFFFu;
}

void resealPages(std::string& bytes) {
  for (std::size_t page = 0; page + 1024 <= bytes.size(); page += 1024) {
    const std::uint32_t crc = crc32c(&bytes[page], 1020);
    for (int b = 0; b < 4; ++b) bytes[page + 1020 + b] = static_cast<char>(crc >> (24 - 8 * b));
  }
}

/// Replaces the first `from` in a file's XML by `to` of the same length, pages resealed.
std::string editedXml(std::string bytes, const std::string& from, const std::string& to) {
  EXPECT_EQ(from.size(), to.size());
  const std::size_t at = bytes.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos || from.size() != to.size()) return bytes;
  // Keep it simple: the text must not straddle a page's checksum.
  EXPECT_LT(at % 1024 + from.size(), 1020u) << from;
  bytes.replace(at, from.size(), to);
  resealPages(bytes);
  return bytes;
}

struct Extent {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -Eigen::Vector3d::Constant(1e300);
};

Extent extentOf(const pcl::PointCloud<pcl::PointNormal>& cloud) {
  Extent e;
  for (const auto& p : cloud) {
    e.lo = e.lo.cwiseMin(p.getVector3fMap().cast<double>());
    e.hi = e.hi.cwiseMax(p.getVector3fMap().cast<double>());
  }
  return e;
}

// ---- the bunny files ------------------------------------------------------------------------

TEST(E57Format, BunnyFilesHoldTheReadmePointsInDoubleAndScaledIntegers) {
  const std::string dbl = "e57_bunny_libe57/bunnyDouble.e57",
                    i32 = "e57_bunny_libe57/bunnyInt32.e57";
  PCL_SPINREC_REQUIRE_DATA(dbl);
  pcl::PointCloud<pcl::PointNormal> a, b;
  CloudLoadReport ra, rb;
  std::string error;
  ASSERT_TRUE(loadPointCloud(test::dataPath(dbl), a, &ra, &error)) << error;
  ASSERT_TRUE(loadPointCloud(test::dataPath(i32), b, &rb, &error)) << error;
  EXPECT_EQ(ra.format, "e57");
  EXPECT_EQ(ra.scans, 1u);
  EXPECT_FALSE(ra.has_viewpoint);  // no pose, Cartesian points: no scanner position in the file
  EXPECT_TRUE(ra.shift.isZero());
  // README: 30571 points; the scan's cartesianBounds (x -0.094689..0.061009,
  // y 0.040011..0.187321, z -0.061873..0.058799, metres).
  ASSERT_EQ(a.size(), 30571u);
  ASSERT_EQ(b.size(), 30571u);
  EXPECT_EQ(a.height, 1u);
  const Extent e = extentOf(a);
  EXPECT_NEAR(e.lo.x(), -0.094689, 1e-6);
  EXPECT_NEAR(e.hi.x(), 0.061009, 1e-6);
  EXPECT_NEAR(e.lo.y(), 0.040011, 1e-6);
  EXPECT_NEAR(e.hi.y(), 0.187321, 1e-6);
  EXPECT_NEAR(e.lo.z(), -0.061873, 1e-6);
  EXPECT_NEAR(e.hi.z(), 0.058799, 1e-6);
  EXPECT_EQ(ra.nonfinite_points, 0u);
  // The scaled integers (step 1e-6 m) give the same points, record by record.
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, double((a[i].getVector3fMap() - b[i].getVector3fMap()).norm()));
  EXPECT_LT(worst, 1e-6);
}

TEST(E57Format, TheBunnyIsAPointCloudNotAMesh) {
  const std::string dbl = "e57_bunny_libe57/bunnyDouble.e57";
  PCL_SPINREC_REQUIRE_DATA(dbl);
  TriangleMesh mesh;
  std::string error;
  EXPECT_FALSE(loadMesh(test::dataPath(dbl), mesh, {}, nullptr, &error));
  EXPECT_NE(error.find("no faces: it is a point cloud"), std::string::npos) << error;
}

// ---- written files --------------------------------------------------------------------------

/// A wall 3 m in front of the scanner (x forward) on a rows x columns grid, registered by `pose`.
E57Scan wallScan(std::size_t columns, std::size_t rows, const Eigen::Isometry3d& pose) {
  E57Scan s;
  s.columns = columns;
  s.rows = rows;
  s.pose = pose.matrix();
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c)
      s.points.push_back(pose * Eigen::Vector3d(3.0, 0.01 * double(c), 0.01 * double(r)));
  return s;
}

TEST(E57Format, WrittenScansReadBackWithGridPoseAndGeoreference) {
  Eigen::Isometry3d geo = Eigen::Isometry3d::Identity();
  geo.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geo.translation() = Eigen::Vector3d(600000.5, 5000000.25, 312.0);
  E57Scan grid = wallScan(30, 20, geo);
  grid.points[7] = Eigen::Vector3d::Constant(std::nan(""));  // no return
  E57Scan list;
  list.name = "second";
  for (int k = 0; k < 5000; ++k)  // more points than one 64 KiB packet holds
    list.points.emplace_back(600010.0 + 1e-3 * k, 5000000.0 - 2e-3 * k, 300.0 + 1e-4 * k);
  list.intensity.assign(list.points.size(), 0.25f);
  list.intensity[17] = 0.75f;

  for (const double step : {0.0, 1e-4}) {
    SCOPED_TRACE(step);
    const std::string path = ::testing::TempDir() + "/pcl_spinrec_io_written.e57";
    E57WriteOptions options;
    options.scaled_integer_step = step;
    std::string error;
    ASSERT_TRUE(saveE57(path, {grid, list}, options, &error)) << error;
    const double tolerance = step > 0.0 ? 1e-4 : 1e-6;  // float after the shift: ~1e-7 m here

    for (int scan : {0, 1}) {
      const E57Scan& s = scan == 0 ? grid : list;
      pcl::PointCloud<pcl::PointNormal> cloud;
      CloudLoadOptions load;
      load.scan = scan;
      CloudLoadReport report;
      ASSERT_TRUE(loadPointCloud(path, cloud, load, &report, &error)) << error;
      EXPECT_EQ(report.format, "e57");
      EXPECT_EQ(report.scans, 1u);
      EXPECT_GT(report.shift.x(), 5e5);  // georeferenced: shifted before the floats
      ASSERT_EQ(cloud.size(), s.points.size());
      EXPECT_EQ(cloud.width, scan == 0 ? 30u : 5000u);
      EXPECT_EQ(cloud.height, scan == 0 ? 20u : 1u);
      ASSERT_TRUE(report.has_viewpoint);  // the pose's translation
      const Eigen::Vector3d scanner = cloud.sensor_origin_.head<3>().cast<double>() + report.shift;
      EXPECT_LT((scanner - Eigen::Isometry3d(s.pose).translation()).norm(), 1e-6);
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        if (!s.points[i].allFinite()) {
          EXPECT_FALSE(cloud[i].getVector3fMap().allFinite()) << i;
          continue;
        }
        ASSERT_LT((cloud[i].getVector3fMap().cast<double>() + report.shift - s.points[i]).norm(),
                  tolerance)
            << "scan " << scan << " point " << i;
      }
    }
    // Both scans as one cloud: concatenated, the warning says so.
    pcl::PointCloud<pcl::PointNormal> both;
    CloudLoadReport report;
    ASSERT_TRUE(loadPointCloud(path, both, &report, &error)) << error;
    EXPECT_EQ(report.scans, 2u);
    EXPECT_EQ(both.size(), 600u + 5000u);
    ASSERT_FALSE(report.warnings.empty());
    EXPECT_NE(report.warnings[0].find("2 scans concatenated"), std::string::npos)
        << report.warnings[0];

    // The grid scan as a mesh: its faces turn towards the scanner.
    TriangleMesh mesh;
    MeshLoadOptions mesh_options;
    mesh_options.scan = 0;
    MeshLoadReport mesh_report;
    ASSERT_TRUE(loadMesh(path, mesh, mesh_options, &mesh_report, &error)) << error;
    EXPECT_TRUE(mesh_report.organized);
    EXPECT_EQ(mesh_report.grid_width, 30u);
    EXPECT_EQ(mesh.numVertices(), 599u);
    EXPECT_GT(mesh.numTriangles(), 1000u);
    const Eigen::Vector3f facing = -(geo.linear() * Eigen::Vector3d::UnitX()).cast<float>();
    for (const Eigen::Vector3f& n : mesh.normals()) ASSERT_GT(n.dot(facing), 0.99f);
  }
}

TEST(E57Format, AViewpointGivenInTheFilesFrameOverridesTheScanners) {
  Eigen::Isometry3d geo = Eigen::Isometry3d::Identity();
  geo.linear() = Eigen::AngleAxisd(-0.9, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geo.translation() = Eigen::Vector3d(600000.0, 5000000.0, 12.0);
  E57Scan wall = wallScan(30, 20, geo);
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_io_viewpoint.e57";
  std::string error;
  ASSERT_TRUE(saveE57(path, {wall}, {}, &error)) << error;
  const Eigen::Vector3d forward = geo.linear() * Eigen::Vector3d::UnitX();
  // Behind the wall (3 m in front of the scanner): 6 m along the scanner's x axis.
  const Eigen::Vector3d behind = geo * Eigen::Vector3d(6.0, 0.0, 0.0);
  for (const bool given : {false, true}) {
    SCOPED_TRACE(given);
    SurfaceLoadOptions options;
    if (given) options.viewpoint = behind;
    SurfaceInput surface;
    ASSERT_TRUE(loadSurface(path, surface, options, &error)) << error;
    ASSERT_TRUE(surface.isMesh());
    EXPECT_GT(surface.shift.x(), 5e5);
    ASSERT_TRUE(surface.viewpoint.has_value());
    const Eigen::Vector3d expected = given ? behind : geo.translation();
    EXPECT_LT((surface.viewpoint->cast<double>() + surface.shift - expected).norm(), 1e-3);
    const float sign = given ? 1.f : -1.f;  // the faces turn toward the viewpoint
    for (const Eigen::Vector3f& n : surface.mesh.normals())
      ASSERT_GT(sign * n.dot(forward.cast<float>()), 0.99f);
  }
  // A cloud (both scans of a file as one unorganized cloud) gets it as its sensor position.
  E57Scan second = wallScan(10, 10, geo);
  ASSERT_TRUE(saveE57(path, {wall, second}, {}, &error)) << error;
  SurfaceLoadOptions options;
  options.viewpoint = behind;
  SurfaceInput cloud;
  ASSERT_TRUE(loadSurface(path, cloud, options, &error)) << error;
  ASSERT_TRUE(cloud.cloud);
  ASSERT_TRUE(cloud.viewpoint.has_value());
  EXPECT_LT((cloud.viewpoint->cast<double>() + cloud.shift - behind).norm(), 1e-3);
  options.viewpoint = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_FALSE(loadSurface(path, cloud, options, &error));
  EXPECT_NE(error.find("the viewpoint given must be finite"), std::string::npos) << error;
}

TEST(E57Format, WriterRefusesWhatE57CannotHoldAsGiven) {
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_io_refused.e57";
  std::string error;
  E57Scan grid = wallScan(4, 3, Eigen::Isometry3d::Identity());
  grid.points.pop_back();
  EXPECT_FALSE(saveE57(path, {grid}, {}, &error));
  EXPECT_NE(error.find("11 points for a grid of 3 rows x 4 columns"), std::string::npos) << error;
  E57Scan scaled = wallScan(4, 3, Eigen::Isometry3d::Identity());
  scaled.pose(0, 0) = 2.0;
  EXPECT_FALSE(saveE57(path, {scaled}, {}, &error));
  EXPECT_NE(error.find("not a rigid transform"), std::string::npos) << error;
  E57WriteOptions negative;
  negative.scaled_integer_step = -1.0;
  EXPECT_FALSE(saveE57(path, {wallScan(4, 3, Eigen::Isometry3d::Identity())}, negative, &error));
  EXPECT_NE(error.find("scaled_integer_step"), std::string::npos) << error;
  EXPECT_FALSE(saveE57(path, {}, {}, &error));
  EXPECT_NE(error.find("no scan to write"), std::string::npos) << error;
}

// ---- damaged files --------------------------------------------------------------------------

TEST(E57Format, DamagedFilesSayWhereAndWhat) {
  const std::string source = ::testing::TempDir() + "/pcl_spinrec_io_source.e57";
  std::string error;
  E57Scan s = wallScan(40, 30, Eigen::Isometry3d::Identity());
  s.intensity.assign(s.points.size(), 1.f);
  ASSERT_TRUE(saveE57(source, {s}, {}, &error)) << error;
  const std::string good = readAll(source);
  ASSERT_GT(good.size(), 2048u);
  std::string flipped = good;
  flipped[1024 + 100] ^= 0x10;  // page 1, checksum not renewed
  std::string cut = good.substr(0, good.size() - 1024);

  struct Case {
    std::string name, bytes, expected;
  };
  const std::vector<Case> cases = {
      {"signature", "ASTM-E58" + good.substr(8), "does not start with \"ASTM-E57\""},
      {"short", good.substr(0, 500), "less than one 1024-byte E57 page"},
      {"cut", cut, "the header gives the file length"},
      {"crc", flipped, "page 1 (bytes 1024 to 2048) fails its checksum"},
      {"records", editedXml(good, "recordCount=\"1200\"", "recordCount=\"1201\""),
       "recordCount 1201 needs 237 bits per record, more than the 35572 bytes"},
      {"huge",
       editedXml(good, "recordCount=\"1200\">\n        <prototype",
                 "recordCount=\"120000000000\">\n<prototype"),
       "recordCount 120000000000 needs 237 bits per record, more than"},
      {"type", editedXml(good, "<intensity type=\"Float\"", "<intensity type=\"Strin\""),
       "point field 'intensity' has type 'Strin': only Float, Integer, ScaledInteger and (skipped) "
       "String"},
      {"streams",
       editedXml(good, "<intensity type=\"Float\" precision=\"single\"/>",
                 "<!--                                     -->"),
       "has 7 bytestreams for the prototype's 6 fields"},
      {"xml", editedXml(good, "</e57Root>", "</e57Rooo>"), "the XML section does not parse"},
      {"empty", editedXml(good, "recordCount=\"1200\"", "recordCount=\"0000\""),
       "the file's scans hold no point"},
  };
  for (const Case& c : cases) {
    pcl::PointCloud<pcl::PointNormal> cloud;
    const std::string path = writeTemp("bad_" + c.name + ".e57", c.bytes);
    EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error)) << c.name;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
    EXPECT_NE(error.find("bad_" + c.name + ".e57"), std::string::npos) << error;  // the file
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadOptions third;
  third.scan = 2;
  EXPECT_FALSE(loadPointCloud(source, cloud, third, nullptr, &error));
  EXPECT_NE(error.find("scan 2 asked for, but the file holds 1"), std::string::npos) << error;
}

TEST(E57Format, AStringFieldIsSkipped) {
  // The intensity field declared a String (a label per point): its bytestream is not decoded,
  // the points read as before, without intensity.
  const std::string source = ::testing::TempDir() + "/pcl_spinrec_io_string_source.e57";
  std::string error;
  E57Scan s = wallScan(40, 30, Eigen::Isometry3d::Identity());
  s.intensity.assign(s.points.size(), 1.f);
  ASSERT_TRUE(saveE57(source, {s}, {}, &error)) << error;
  const std::string labelled =
      editedXml(readAll(source), "<intensity type=\"Float\" precision=\"single\"/>",
                "<intensity type=\"String\"                  />");
  pcl::PointCloud<pcl::PointNormal> plain, with_string;
  ASSERT_TRUE(loadPointCloud(source, plain, nullptr, &error)) << error;
  ASSERT_TRUE(loadPointCloud(writeTemp("string_field.e57", labelled), with_string, nullptr, &error))
      << error;
  ASSERT_EQ(with_string.size(), plain.size());
  EXPECT_EQ(with_string.width, plain.width);
  for (std::size_t i = 0; i < plain.size(); ++i)
    EXPECT_EQ(with_string[i].getVector3fMap(), plain[i].getVector3fMap()) << i;
}

}  // namespace
}  // namespace pcl_spinrec
