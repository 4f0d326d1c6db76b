// ASCII point clouds (.xyz, .pts, .txt) through loadPointCloud() and loadSurface() (issue 23
// part 6): the column count decides the fields; a PTS point-count line is skipped; bad lines are
// refused with their line number; a model cloud without normals gets outward normals. Written by
// saveAsciiCloud() (issue 26) and read back: the same doubles in the text, georeferenced
// coordinates shifted in double precision.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec {
namespace {

using test::writeTemp;

pcl::PointCloud<pcl::PointNormal> load(const std::string& name, const std::string& text,
                                       CloudLoadReport* report = nullptr) {
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_TRUE(loadPointCloud(writeTemp(name, text), cloud, report, &error)) << error;
  return cloud;
}

std::string refusal(const std::string& name, const std::string& text) {
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(writeTemp(name, text), cloud, nullptr, &error)) << text;
  return error;
}

TEST(AsciiClouds, ColumnCountsGiveTheFields) {
  CloudLoadReport report;
  auto c = load("a.xyz", "# x y z\n1 2 3\n4,5,6\n\n7 8 9\n", &report);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[1].x, 4.f);
  EXPECT_EQ(c[2].z, 9.f);
  EXPECT_FALSE(report.has_normals);
  EXPECT_EQ(report.format, "xyz");
  // x y z nx ny nz (normalised).
  c = load("n.xyz", "0 0 0 0 0 1\n1 0 0 0 0.6 0.8\n", &report);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(report.has_normals);
  EXPECT_EQ(c[0].normal_z, 1.f);
  // x y z r g b: colours, no normals.
  c = load("rgb.txt", "0 0 0 255 10 0\n1 0 0 0 1 0\n", &report);
  EXPECT_FALSE(report.has_normals);
  // PTS: a point count first, x y z intensity r g b.
  c = load("s.pts", "2\n0 0 0 -1200 10 20 30\n1 1 1 5 10 20 30\n", &report);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].y, 1.f);
  // x y z i r g b nx ny nz.
  c = load("all.txt", "0 0 0 1 2 3 4 1 0 0\n", &report);
  EXPECT_TRUE(report.has_normals);
  EXPECT_EQ(c[0].normal_x, 1.f);
}

TEST(AsciiClouds, BadLinesAreRefusedWithTheirNumber) {
  EXPECT_NE(refusal("ragged.xyz", "1 2 3\n1 2 3\n1 2\n").find("line 3 has 2 values"),
            std::string::npos);
  EXPECT_NE(refusal("word.xyz", "1 2 3\n1 two 3\n").find("line 2 is not a list of numbers"),
            std::string::npos);
  EXPECT_NE(refusal("five.xyz", "1 2 3 4 5\n").find("5 values per line"), std::string::npos);
  EXPECT_NE(refusal("empty.xyz", "# nothing\n").find("no point"), std::string::npos);
  EXPECT_NE(refusal("empty.pts", "").find("empty"), std::string::npos);
}

TEST(AsciiClouds, ModelCloudWithoutNormalsGetsOutwardNormals) {
  // Points on a sphere of radius 1: outward normals point along the position.
  std::ostringstream text;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 20; ++j) {
      const double phi = 2.0 * M_PI * i / 40.0, theta = M_PI * (j + 0.5) / 20.0;
      text << std::sin(theta) * std::cos(phi) << ' ' << std::sin(theta) * std::sin(phi) << ' '
           << std::cos(theta) << '\n';
    }
  const std::string path = writeTemp("sphere.xyz", text.str());
  SurfaceInput model;
  std::string error;
  ASSERT_TRUE(loadSurface(path, model, &error, 1, 16, SurfaceRole::kModel)) << error;
  ASSERT_TRUE(model.cloud);
  ASSERT_EQ(model.cloud->size(), 800u);
  int outward = 0;
  for (const auto& q : *model.cloud)
    outward += q.getNormalVector3fMap().dot(q.getVector3fMap()) > 0.9f;
  EXPECT_EQ(outward, 800);
  EXPECT_FALSE(model.viewpoint);
  EXPECT_NE(model.description.find("away from the centroid"), std::string::npos);
}

TEST(AsciiClouds, WrittenCloudsReadBackAsWritten) {
  // A 10 x 10 patch at georeferenced coordinates, with intensity, colour and normals.
  const Eigen::Vector3d geo(600000.0, 5000000.0, 300.0);
  std::vector<Eigen::Vector3d> points;
  AsciiCloudFields all;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      points.push_back(geo + Eigen::Vector3d(0.0123 * i, 0.0071 * j, 0.001 * i * j + 1.0 / 3.0));
      all.intensity.push_back(static_cast<float>(i * 10 + j) * 0.5f);
      all.rgb.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(j), 1});
      all.normals.push_back(Eigen::Vector3f(0.f, 0.6f, 0.8f));
    }
  AsciiCloudFields normals_only, colour_only;
  normals_only.normals = all.normals;
  colour_only.rgb = all.rgb;  // values 0-9: 6 columns of them would read as normals
  struct Case {
    const char* name;
    const AsciiCloudFields* fields;
    std::size_t columns;
    bool normals;
  };
  for (const Case& c :
       {Case{"all.pts", &all, 10, true}, Case{"normals.xyz", &normals_only, 6, true},
        Case{"colour.txt", &colour_only, 7, false}, Case{"plain.xyz", nullptr, 3, false}}) {
    SCOPED_TRACE(c.name);
    const std::string path = ::testing::TempDir() + "/pcl_spinrec_io_written_" + c.name;
    std::string error;
    ASSERT_TRUE(saveAsciiCloud(path, points, c.fields ? *c.fields : AsciiCloudFields(), &error))
        << error;
    // The text: a PTS point count first; each coordinate the same double.
    std::istringstream text(test::readAll(path));
    std::string line;
    if (std::string(c.name).find(".pts") != std::string::npos) {
      ASSERT_TRUE(std::getline(text, line));
      EXPECT_EQ(line, "100");
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_TRUE(std::getline(text, line));
      std::istringstream values(line);
      std::vector<std::string> tokens;
      for (std::string t; values >> t;) tokens.push_back(t);
      ASSERT_EQ(tokens.size(), c.columns) << line;
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::strtod(tokens[static_cast<std::size_t>(k)].c_str(), nullptr), points[i](k))
            << line;
    }
    EXPECT_FALSE(std::getline(text, line));
    // Read back: shifted by the box centre in whole units, points to float precision of the
    // shifted coordinates, normals when written.
    pcl::PointCloud<pcl::PointNormal> cloud;
    CloudLoadReport report;
    ASSERT_TRUE(loadPointCloud(path, cloud, &report, &error)) << error;
    ASSERT_EQ(cloud.size(), points.size());
    EXPECT_EQ(report.has_normals, c.normals);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(report.shift(k), std::round(report.shift(k)));
    EXPECT_LT((report.shift - geo).norm(), 1.5);
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      worst = std::max(
          worst, (cloud[i].getVector3fMap().cast<double>() + report.shift - points[i]).norm());
      if (c.normals) {
        EXPECT_LT((cloud[i].getNormalVector3fMap() - all.normals[i]).norm(), 1e-6f);
      }
    }
    EXPECT_LT(worst, 1e-6);  // float at ~1 m from the shift: ~6e-8 m
  }
  // A given shift is used as given; without the shift a float would round 5e6 m to 0.5 m.
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadOptions options;
  options.shift = geo;
  CloudLoadReport report;
  std::string error;
  const std::string plain = ::testing::TempDir() + "/pcl_spinrec_io_written_plain.xyz";
  ASSERT_TRUE(loadPointCloud(plain, cloud, options, &report, &error)) << error;
  EXPECT_EQ(report.shift, geo);
  EXPECT_LT((cloud[57].getVector3fMap().cast<double>() + geo - points[57]).norm(), 1e-6);
}

TEST(AsciiClouds, TheWriterRefusesWhatTheFormatCannotHold) {
  const std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  const std::string dir = ::testing::TempDir() + "/pcl_spinrec_io_refused";
  std::string error;
  EXPECT_FALSE(saveAsciiCloud(dir + ".ply", points, {}, &error));
  EXPECT_NE(error.find("unknown extension 'ply'"), std::string::npos) << error;
  AsciiCloudFields short_normals;
  short_normals.normals = {Eigen::Vector3f(0, 0, 1)};
  EXPECT_FALSE(saveAsciiCloud(dir + ".xyz", points, short_normals, &error));
  EXPECT_NE(error.find("1 normals for 2 points"), std::string::npos) << error;
  EXPECT_FALSE(saveAsciiCloud(dir + ".xyz", {Eigen::Vector3d(0, std::nan(""), 0)}, {}, &error));
  EXPECT_NE(error.find("point 0 is not finite"), std::string::npos) << error;
  AsciiCloudFields bad_normal;
  bad_normal.normals = {Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, std::nanf(""))};
  EXPECT_FALSE(saveAsciiCloud(dir + ".xyz", points, bad_normal, &error));
  EXPECT_NE(error.find("the normal of point 1 is not finite"), std::string::npos) << error;
  EXPECT_FALSE(saveAsciiCloud("/nonexistent_folder/cloud.xyz", points, {}, &error));
  EXPECT_NE(error.find("/nonexistent_folder/cloud.xyz"), std::string::npos) << error;
}

}  // namespace
}  // namespace pcl_spinrec
