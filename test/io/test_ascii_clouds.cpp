// ASCII point clouds (.xyz, .pts, .txt) through loadPointCloud() and loadSurface() (issue 23
// part 6): the column count decides the fields; a PTS point-count line is skipped; bad lines are
// refused with their line number; a model cloud without normals gets outward normals.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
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

}  // namespace
}  // namespace pcl_spinrec
