// The scanner formats: PTX (Leica ASCII grids with the scanner pose) and LAS (uncompressed), read
// in double precision with one global shift. Real files from ../shared/data (PDAL's PTX and LAS
// samples, georeferenced at ~6e5 ft), files written here (registration matrices, several scans,
// LAS 1.2 and 1.4 records), and bad files refused with where and what.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "io/io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using test::writeTemp;

/// A PTX scan as this test writes it by hand: `columns` x `rows` points (column by column), the
/// scanner at `scanner`, the registration `rotation` (column-vector form) and `translation`, points
/// given in the scanner's frame.
struct PtxText {
  int columns = 0, rows = 0;
  Eigen::Vector3d scanner = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> local;  ///< column by column; zero = no return
};

std::string ptxText(const std::vector<PtxText>& scans) {
  std::ostringstream out;
  out.precision(12);
  for (const PtxText& s : scans) {
    out << s.columns << "\n" << s.rows << "\n";
    out << s.scanner.x() << " " << s.scanner.y() << " " << s.scanner.z() << "\n";
    for (int a = 0; a < 3; ++a)
      out << s.rotation(0, a) << " " << s.rotation(1, a) << " " << s.rotation(2, a) << "\n";
    // Row-vector convention: the rows of the matrix are the rotated axes, then the translation.
    for (int i = 0; i < 3; ++i)
      out << s.rotation(0, i) << " " << s.rotation(1, i) << " " << s.rotation(2, i) << " 0\n";
    out << s.translation.x() << " " << s.translation.y() << " " << s.translation.z() << " 1\n";
    for (const Eigen::Vector3d& p : s.local)
      out << p.x() << " " << p.y() << " " << p.z() << " 0.5\n";
  }
  return out.str();
}

/// A wall 3 m in front of the scanner (x forward), seen on a grid of columns x rows directions.
PtxText wallScan(int columns, int rows) {
  PtxText s;
  s.columns = columns;
  s.rows = rows;
  for (int c = 0; c < columns; ++c)
    for (int r = 0; r < rows; ++r) s.local.emplace_back(3.0, 0.01 * c, 0.01 * r);
  return s;
}

template <typename T>
void put(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(&bytes[offset], &value, sizeof value);
}

/// A LAS file of `points` (double coordinates, stored as scaled integers).
std::string lasBytes(int minor, int format, const std::vector<Eigen::Vector3d>& points,
                     const Eigen::Vector3d& scale, const Eigen::Vector3d& offset) {
  const std::size_t header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  const std::size_t record = format == 6 ? 30 : format == 2 ? 26 : 20;
  std::string bytes(header + record * points.size(), '\0');
  std::memcpy(&bytes[0], "LASF", 4);
  put<std::uint8_t>(bytes, 24, 1);
  put<std::uint8_t>(bytes, 25, static_cast<std::uint8_t>(minor));
  put<std::uint16_t>(bytes, 94, static_cast<std::uint16_t>(header));
  put<std::uint32_t>(bytes, 96, static_cast<std::uint32_t>(header));
  put<std::uint8_t>(bytes, 104, static_cast<std::uint8_t>(format));
  put<std::uint16_t>(bytes, 105, static_cast<std::uint16_t>(record));
  if (minor >= 4)
    put<std::uint64_t>(bytes, 247, points.size());  // the legacy 32-bit count left 0
  else
    put<std::uint32_t>(bytes, 107, static_cast<std::uint32_t>(points.size()));
  for (int k = 0; k < 3; ++k) {
    put<double>(bytes, 131 + 8 * static_cast<std::size_t>(k), scale(k));
    put<double>(bytes, 155 + 8 * static_cast<std::size_t>(k), offset(k));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t r = header + i * record;
    for (int k = 0; k < 3; ++k)
      put<std::int32_t>(
          bytes, r + 4 * static_cast<std::size_t>(k),
          static_cast<std::int32_t>(std::llround((points[i](k) - offset(k)) / scale(k))));
    put<std::uint16_t>(bytes, r + 12, static_cast<std::uint16_t>(i));
    if (format == 2)
      for (std::size_t k = 0; k < 3; ++k)
        put<std::uint16_t>(bytes, r + 20 + 2 * k, static_cast<std::uint16_t>(257 * (10 + k)));
  }
  return bytes;
}

// ---- PTX ------------------------------------------------------------------------------------

TEST(PtxFormat, TheSampleIsOneGeoreferencedGridWithColours) {
  const std::string rel = "pdal_lidar_samples/1.2-with-color.ptx";
  PCL_SPINREC_REQUIRE_DATA(rel);
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  std::string error;
  ASSERT_TRUE(loadPointCloud(test::dataPath(rel), cloud, &report, &error)) << error;
  EXPECT_EQ(report.format, "ptx");
  EXPECT_EQ(report.scans, 1u);
  // 15 columns of 71 rows (README), row-major as PCL's organized clouds.
  ASSERT_EQ(cloud.size(), 1065u);
  EXPECT_EQ(cloud.width, 15u);
  EXPECT_EQ(cloud.height, 71u);
  EXPECT_TRUE(report.organized);
  EXPECT_TRUE(report.has_viewpoint);
  // Coordinates of ~6.4e5 and ~8.5e5 (feet): shifted by the rounded bounding-box centre, so the
  // floats keep what the file has. The first point: 637012.24 849028.31 431.66.
  EXPECT_GT(report.shift.x(), 6e5);
  EXPECT_GT(report.shift.y(), 8e5);
  EXPECT_EQ(report.shift.x(), std::round(report.shift.x()));
  const Eigen::Vector3d first = cloud[0].getVector3fMap().cast<double>() + report.shift;
  EXPECT_NEAR(first.x(), 637012.24, 1e-4);
  EXPECT_NEAR(first.y(), 849028.31, 1e-4);
  EXPECT_NEAR(first.z(), 431.66, 1e-4);
  // The scanner at the file's origin (0 0 0), shifted like the points.
  EXPECT_NEAR(report.viewpoint.x(), -report.shift.x(), 1e-3 * report.shift.x());
}

TEST(PtxFormat, RegistrationMapsTheGridAndTheMeshFacesTheScanner) {
  PtxText s = wallScan(20, 30);
  s.local[5] = Eigen::Vector3d::Zero();  // no return
  // Registered: turned 90 degrees about z, moved by (10, 20, 1); the scanner's registered
  // position is the translation.
  s.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  s.translation = Eigen::Vector3d(10, 20, 1);
  s.scanner = s.translation;
  const std::string path = writeTemp("registered.ptx", ptxText({s}));
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  std::string error;
  ASSERT_TRUE(loadPointCloud(path, cloud, &report, &error)) << error;
  EXPECT_TRUE(report.shift.isZero());  // small coordinates: nothing to shift
  ASSERT_EQ(cloud.size(), 600u);
  // 20 columns of 30 rows, row-major: row r, column c at r * 20 + c.
  EXPECT_EQ(cloud.width, 20u);
  EXPECT_EQ(cloud.height, 30u);
  EXPECT_EQ(report.nonfinite_points, 1u);
  EXPECT_FALSE(cloud[5 * 20].getVector3fMap().allFinite());  // column 0, row 5
  // Column 2, row 7: local (3, 0.02, 0.07) -> (10 - 0.02, 20 + 3, 1.07).
  EXPECT_NEAR(cloud[7 * 20 + 2].x, 9.98f, 1e-5f);
  EXPECT_NEAR(cloud[7 * 20 + 2].y, 23.f, 1e-5f);
  EXPECT_NEAR(cloud[7 * 20 + 2].z, 1.07f, 1e-5f);
  EXPECT_EQ(cloud.sensor_origin_.head<3>(), Eigen::Vector3f(10, 20, 1));

  TriangleMesh mesh;
  MeshLoadReport mesh_report;
  ASSERT_TRUE(loadMesh(path, mesh, {}, &mesh_report, &error)) << error;
  EXPECT_TRUE(mesh_report.organized);
  EXPECT_EQ(mesh_report.grid_width, 20u);
  ASSERT_TRUE(mesh_report.viewpoint.has_value());
  EXPECT_EQ(*mesh_report.viewpoint, Eigen::Vector3f(10, 20, 1));
  EXPECT_EQ(mesh.numVertices(), 599u);  // the no-return point is no vertex
  EXPECT_GT(mesh.numTriangles(), 1000u);
  // The wall (the plane y = 23) faces the scanner at y = 20.
  for (const Eigen::Vector3f& n : mesh.normals()) ASSERT_LT(n.y(), -0.99f);
}

TEST(PtxFormat, SeveralScansAreChosenOrConcatenated) {
  PtxText a = wallScan(4, 5), b = wallScan(6, 5);
  b.translation = Eigen::Vector3d(0, 0, 5);
  b.scanner = b.translation;
  const std::string path = writeTemp("two_scans.ptx", ptxText({a, b}));
  TriangleMesh mesh;
  MeshLoadReport mesh_report;
  std::string error;
  EXPECT_FALSE(loadMesh(path, mesh, {}, &mesh_report, &error));
  EXPECT_NE(error.find("2 scans"), std::string::npos) << error;
  EXPECT_NE(error.find("MeshLoadOptions::scan"), std::string::npos) << error;
  MeshLoadOptions second;
  second.scan = 1;
  ASSERT_TRUE(loadMesh(path, mesh, second, &mesh_report, &error)) << error;
  EXPECT_EQ(mesh.numVertices(), 30u);
  EXPECT_EQ(*mesh_report.viewpoint, Eigen::Vector3f(0, 0, 5));
  second.scan = 2;
  EXPECT_FALSE(loadMesh(path, mesh, second, &mesh_report, &error));
  EXPECT_NE(error.find("scan 2 asked for, but the file holds 2"), std::string::npos) << error;

  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  ASSERT_TRUE(loadPointCloud(path, cloud, &report, &error)) << error;
  EXPECT_EQ(report.scans, 2u);
  EXPECT_EQ(cloud.size(), 50u);
  EXPECT_EQ(cloud.height, 1u);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("2 scans concatenated"), std::string::npos);
  EXPECT_NEAR(cloud[20].z, 5.f, 1e-6f);  // the second scan's first point, moved up 5
}

TEST(PtxFormat, BadFilesSayWhereAndWhat) {
  const std::string good = ptxText({wallScan(3, 4)});
  struct Case {
    std::string name, text, expected;
  };
  // A header of 1 x 2 points without its last matrix row (line 10).
  const std::string header = "1\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n";
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.rfind('\n', good.size() - 2) + 1),
       "the file ends after 11 of scan 1's 12"},
      {"no_count", "abc\n" + good, "line 1: scan 1 should start with its column count"},
      {"short_matrix", header + "0 0 0\n", "line 10: the header's registration matrix row should"},
      {"huge", "100000\n100000\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
       "declares 100000 x 100000 points, more than 2^31"},
      {"many",
       "1000\n1000\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 2 3\n",
       "declares 1000000 points, but only"},
      {"columns", header + "0 0 0 1\n1 2 3 4 5\n1 2 3 4 5\n", "a PTX point is x y z"},
      {"ragged", header + "0 0 0 1\n1 2 3 0.5\n1 2 3\n",
       "line 12: 3 values, the points before it 4"},
      {"colour", header + "0 0 0 1\n1 2 3 0.5 300 0 0\n1 2 3 0.5 3 0 0\n",
       "a colour value must lie in [0, 255]"},
      {"binary", std::string("\x01\x02\x03", 3), "not a text file"},
  };
  for (const Case& c : cases) {
    pcl::PointCloud<pcl::PointNormal> cloud;
    std::string error;
    EXPECT_FALSE(
        loadPointCloud(writeTemp("bad_" + c.name + ".ptx", c.text), cloud, nullptr, &error))
        << c.name;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
    EXPECT_NE(error.find("bad_" + c.name + ".ptx"), std::string::npos) << error;  // the file
  }
}

// ---- LAS ------------------------------------------------------------------------------------

TEST(LasFormat, TheSampleIsReadWithItsScaleOffsetAndBoundingBox) {
  const std::string rel = "pdal_lidar_samples/autzen_trim.las";
  PCL_SPINREC_REQUIRE_DATA(rel);
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  std::string error;
  ASSERT_TRUE(loadPointCloud(test::dataPath(rel), cloud, &report, &error)) << error;
  EXPECT_EQ(report.format, "las");
  ASSERT_EQ(cloud.size(), 110000u);
  EXPECT_FALSE(report.has_viewpoint);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : cloud) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>() + report.shift;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // README: x 636001.8...637179.2, y 848935.2...849497.9, z 406.3...520.5 (scale 0.01).
  EXPECT_NEAR(lo.x(), 636001.8, 0.06);
  EXPECT_NEAR(hi.x(), 637179.2, 0.06);
  EXPECT_NEAR(lo.y(), 848935.2, 0.06);
  EXPECT_NEAR(hi.y(), 849497.9, 0.06);
  EXPECT_NEAR(lo.z(), 406.3, 0.06);
  EXPECT_NEAR(hi.z(), 520.5, 0.06);
  // On the 0.01 grid the file stores, after the shift (whole units): float keeps the hundredths.
  for (std::size_t i = 0; i < cloud.size(); i += 997) {
    const double x = static_cast<double>(cloud[i].x) + report.shift.x();
    EXPECT_NEAR(x * 100.0, std::round(x * 100.0), 1e-2) << i;
  }
  TriangleMesh mesh;
  EXPECT_FALSE(loadMesh(test::dataPath(rel), mesh, {}, nullptr, &error));
  EXPECT_NE(error.find("LAS file has 110000 points and no faces"), std::string::npos) << error;
}

TEST(LasFormat, GeoreferencedCoordinatesKeepTheirMillimetres) {
  // Points 1 mm apart around (6e5, 5e6, 100) m, stored at 0.1 mm.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i)
    points.emplace_back(600000.0 + 0.001 * i, 5000000.0 + 0.002 * i, 100.0 + 0.0005 * i);
  const Eigen::Vector3d scale(1e-4, 1e-4, 1e-4), offset(600000, 5000000, 0);
  for (int minor : {2, 4}) {
    for (int format : {0, 2, 6}) {
      if (format == 6 && minor < 4) continue;
      const std::string path =
          writeTemp("geo_" + std::to_string(minor) + "_" + std::to_string(format) + ".las",
                    lasBytes(minor, format, points, scale, offset));
      pcl::PointCloud<pcl::PointNormal> cloud;
      CloudLoadReport report;
      std::string error;
      ASSERT_TRUE(loadPointCloud(path, cloud, &report, &error)) << error;
      ASSERT_EQ(cloud.size(), points.size());
      EXPECT_EQ(report.shift, Eigen::Vector3d(600000, 5000000, 100));
      for (std::size_t i = 0; i < points.size(); ++i)
        EXPECT_LT((cloud[i].getVector3fMap().cast<double>() + report.shift - points[i]).norm(),
                  1e-5)
            << "LAS 1." << minor << " format " << format << " point " << i;
      // Without the shift, float has 0.0625 m steps at 6e5 and 0.5 m at 5e6.
      CloudLoadOptions none;
      none.shift = Eigen::Vector3d::Zero();
      ASSERT_TRUE(loadPointCloud(path, cloud, none, &report, &error)) << error;
      EXPECT_TRUE(report.shift.isZero());
      EXPECT_GT((cloud[1].getVector3fMap().cast<double>() - points[1]).norm(), 1e-3);
    }
  }
}

TEST(LasFormat, BadFilesSayWhereAndWhat) {
  const std::vector<Eigen::Vector3d> points(10, Eigen::Vector3d(1, 2, 3));
  const std::string good =
      lasBytes(2, 0, points, Eigen::Vector3d::Constant(0.01), Eigen::Vector3d::Zero());
  std::string laz = good, version = good, record = good, offset = good, scale = good;
  put<std::uint8_t>(laz, 104, 0x83);
  put<std::uint8_t>(version, 25, 5);
  put<std::uint16_t>(record, 105, 12);
  put<std::uint32_t>(offset, 96, 100000);
  put<double>(scale, 131, 0.0);
  // (fuzz_scan_load: a scale of 1e300 made coordinates whose bounding-box centre overflowed)
  std::string huge_scale = good;
  put<double>(huge_scale, 139, 1e300);
  struct Case {
    std::string name, bytes, expected;
  };
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.size() - 5), "declares 10 point records of 20 bytes"},
      {"header", good.substr(0, 100), "the LAS header is cut off: 100 bytes"},
      {"signature", "LASX" + good.substr(4), "does not start with \"LASF\""},
      {"laz", laz, "laszip -i scan.laz -o scan.las"},
      {"version", version, "LAS version 1.5 (byte 24)"},
      {"record", record, "point record length 12 (byte 105) is shorter than format 0's 20"},
      {"offset", offset, "offset to point data 100000 (byte 96)"},
      {"scale", scale, "the x scale factor or offset (byte 131, byte 155) is 0.000000, 0.000000"},
      {"huge_scale", huge_scale, "a LAS scale lies in [1e-12, 1e6] and an offset within 1e15"},
  };
  for (const Case& c : cases) {
    pcl::PointCloud<pcl::PointNormal> cloud;
    std::string error;
    EXPECT_FALSE(
        loadPointCloud(writeTemp("bad_" + c.name + ".las", c.bytes), cloud, nullptr, &error))
        << c.name;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(writeTemp("scan.laz", good), cloud, nullptr, &error));
  EXPECT_NE(error.find("LAZ (compressed LAS) is not read"), std::string::npos) << error;
  CloudLoadOptions bad;
  bad.shift = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_FALSE(loadPointCloud(writeTemp("ok.las", good), cloud, bad, nullptr, &error));
  EXPECT_NE(error.find("shift must be finite"), std::string::npos) << error;
}

// ---- writers ---------------------------------------------------------------------------------

TEST(ScanWriters, PtxAndLasReadBackAsWritten) {
  // Two scans of a wall, the second registered by a turn and a georeferenced translation.
  pcl_spinrec::PtxScan a, b;
  a.columns = b.columns = 5;
  a.rows = b.rows = 4;
  b.registration.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 0, 1)).toRotationMatrix();
  b.registration.topRightCorner<3, 1>() = Eigen::Vector3d(600000.5, 5000000.25, 12.0);
  b.scanner = b.registration.topRightCorner<3, 1>();
  for (int r = 0; r < 4; ++r)  // row-major, as savePTX() takes them
    for (int c = 0; c < 5; ++c) {
      a.points.emplace_back(2.0, 0.01 * c, 0.01 * r);
      b.points.push_back(b.registration.topLeftCorner<3, 3>() *
                             Eigen::Vector3d(3.0, 0.02 * c, 0.02 * r) +
                         b.scanner);
    }
  a.points[3] = Eigen::Vector3d::Constant(std::nan(""));
  std::string error;
  const std::string ptx = ::testing::TempDir() + "/pcl_spinrec_io_written.ptx";
  ASSERT_TRUE(savePTX(ptx, {a, b}, &error)) << error;
  for (int scan : {0, 1}) {
    const pcl_spinrec::PtxScan& s = scan == 0 ? a : b;
    pcl::PointCloud<pcl::PointNormal> cloud;
    CloudLoadOptions options;
    options.scan = scan;
    CloudLoadReport report;
    ASSERT_TRUE(loadPointCloud(ptx, cloud, options, &report, &error)) << error;
    EXPECT_EQ(report.scans, 1u);
    ASSERT_EQ(cloud.size(), 20u);
    EXPECT_EQ(cloud.width, 5u);
    EXPECT_LT((cloud.sensor_origin_.head<3>().cast<double>() + report.shift - s.scanner).norm(),
              1e-6);
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (!s.points[i].allFinite()) {
        EXPECT_FALSE(cloud[i].getVector3fMap().allFinite()) << i;
        continue;
      }
      EXPECT_LT((cloud[i].getVector3fMap().cast<double>() + report.shift - s.points[i]).norm(),
                1e-5)
          << "scan " << scan << " point " << i;
    }
  }
  const std::string las = ::testing::TempDir() + "/pcl_spinrec_io_written.las";
  const std::vector<float> intensity(b.points.size(), 812.f);
  ASSERT_TRUE(saveLAS(las, b.points, 1e-4, &intensity, &error)) << error;
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  ASSERT_TRUE(loadPointCloud(las, cloud, &report, &error)) << error;
  ASSERT_EQ(cloud.size(), b.points.size());
  for (std::size_t i = 0; i < b.points.size(); ++i)
    EXPECT_LT((cloud[i].getVector3fMap().cast<double>() + report.shift - b.points[i]).norm(), 1e-4)
        << i;

  // Refused: a count that is not columns x rows, a registration that is not rigid, points or
  // intensities LAS cannot hold.
  pcl_spinrec::PtxScan short_scan = a;
  short_scan.points.pop_back();
  EXPECT_FALSE(savePTX(ptx, {short_scan}, &error));
  EXPECT_NE(error.find("scan 0 has 19 points for 5 x 4 directions"), std::string::npos) << error;
  pcl_spinrec::PtxScan scaled = a;
  scaled.registration(0, 0) = 2.0;
  EXPECT_FALSE(savePTX(ptx, {scaled}, &error));
  EXPECT_NE(error.find("not a finite rigid transform"), std::string::npos) << error;
  EXPECT_FALSE(saveLAS(las, {Eigen::Vector3d(0, 0, std::nan(""))}, 1e-4, nullptr, &error));
  EXPECT_NE(error.find("point 0 is not finite"), std::string::npos) << error;
  const std::vector<float> too_bright = {70000.f};
  EXPECT_FALSE(saveLAS(las, {Eigen::Vector3d(0, 0, 0)}, 1e-4, &too_bright, &error));
  EXPECT_NE(error.find("outside LAS's [0, 65535]"), std::string::npos) << error;
  EXPECT_FALSE(
      saveLAS(las, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e6, 0, 0)}, 1e-4, nullptr, &error));
  EXPECT_NE(error.find("more than 2^31 steps"), std::string::npos) << error;
}

TEST(ScanWriters, LasExtraFieldsAreNamedExtraBytes) {
  std::vector<Eigen::Vector3d> points;
  LasWriteOptions options;
  options.extra = {{"model", "parts list index", {}}, {"instance", "", {}}};
  for (int i = 0; i < 7; ++i) {
    points.push_back(Eigen::Vector3d(600000.0 + 0.1 * i, 5000000.0, 300.0 - 0.01 * i));
    options.extra[0].values.push_back(i % 2 ? -1 : 3);
    options.extra[1].values.push_back(i * 1000 - 2);
  }
  std::string error;
  const std::string las = ::testing::TempDir() + "/pcl_spinrec_io_extra.las";
  ASSERT_TRUE(saveLAS(las, points, options, &error)) << error;
  // Our reader and the layout of LAS 1.4's Extra Bytes record (R15 section 2.5.2.2).
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  ASSERT_TRUE(loadPointCloud(las, cloud, &report, &error)) << error;
  ASSERT_EQ(cloud.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_LT((cloud[i].getVector3fMap().cast<double>() + report.shift - points[i]).norm(), 1e-4);
  const std::string bytes = test::readAll(las);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, &bytes[at], 4);
    return v;
  };
  auto u16 = [&](std::size_t at) {
    std::uint16_t v;
    std::memcpy(&v, &bytes[at], 2);
    return v;
  };
  EXPECT_EQ(u32(100), 1u);  // one variable-length record
  EXPECT_STREQ(bytes.c_str() + 227 + 2, "LASF_Spec");
  EXPECT_EQ(u16(227 + 18), 4u);        // Extra Bytes
  EXPECT_EQ(u16(227 + 20), 2u * 192);  // two descriptors
  const std::size_t first = 227 + 54;
  EXPECT_EQ(bytes[first + 2], 6);  // signed 32-bit
  EXPECT_STREQ(bytes.c_str() + first + 4, "model");
  EXPECT_STREQ(bytes.c_str() + first + 160, "parts list index");
  EXPECT_EQ(bytes[first + 192 + 2], 6);
  EXPECT_STREQ(bytes.c_str() + first + 192 + 4, "instance");
  const std::size_t data = u32(96), record = u16(105);
  EXPECT_EQ(data, first + 2 * 192);
  EXPECT_EQ(record, 28u);
  ASSERT_EQ(bytes.size(), data + record * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::int32_t values[2];
    std::memcpy(values, &bytes[data + i * record + 20], sizeof values);
    EXPECT_EQ(values[0], options.extra[0].values[i]) << i;
    EXPECT_EQ(values[1], options.extra[1].values[i]) << i;
  }
  // Refused: a value count that is not the point count, a name LAS cannot hold.
  LasWriteOptions bad = options;
  bad.extra[1].values.pop_back();
  EXPECT_FALSE(saveLAS(las, points, bad, &error));
  EXPECT_NE(error.find("extra field 'instance' has 6 values for 7 points"), std::string::npos)
      << error;
  bad = options;
  bad.extra[0].name = std::string(33, 'a');
  EXPECT_FALSE(saveLAS(las, points, bad, &error));
  EXPECT_NE(error.find("1 to 32 characters"), std::string::npos) << error;
}

}  // namespace
}  // namespace pcl_spinrec
