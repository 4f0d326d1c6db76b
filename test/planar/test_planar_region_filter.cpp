// PlanarRegionFilter (pcl::FilterIndices adapter of paper §4.5), checked through PCL's calls.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <vector>

#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/filters/planar_region_filter.h"
#include "planar_test_meshes.h"
#include "support/typed_test_names.h"

namespace pcl_spinrec {
namespace {

// The scene resampled by FastMarchingResampler, as the pipeline feeds the filter.
template <typename PointT>
struct ResampledBoxScene {
  test::BoxScene box = test::makeBoxScene();
  std::shared_ptr<const TriangleMesh> mesh = std::make_shared<const TriangleMesh>(box.scene);
  typename pcl::PointCloud<PointT>::Ptr cloud{new pcl::PointCloud<PointT>};
  std::vector<int> triangles;

  ResampledBoxScene() {
    FastMarchingResampler<PointT> resampler;
    resampler.setInputMesh(mesh);
    resampler.setSamplingInterval(0.05f);
    resampler.filter(*cloud);
    triangles = resampler.getSampleTriangles();
  }
  bool onBox(int sample) const { return triangles[sample] >= box.box_first_triangle; }
};

template <typename PointT>
class PlanarRegionFilterTyped : public ::testing::Test {};
using PointTypes =
    ::testing::Types<pcl::PointXYZ, pcl::PointNormal, pcl::PointXYZRGBNormal, pcl::PointXYZINormal>;
TYPED_TEST_SUITE(PlanarRegionFilterTyped, PointTypes, pcl_spinrec::test::TypeIndexNames);

TYPED_TEST(PlanarRegionFilterTyped, BoxOnFloorBeforeWallMatchesCore) {
  using PointT = TypeParam;
  const ResampledBoxScene<PointT> s;
  ASSERT_EQ(s.cloud->size(), s.triangles.size());
  PlanarRegionFilter<PointT> filter(true);
  filter.setInputCloud(s.cloud);
  filter.setSceneMesh(s.mesh);
  filter.setSampleTriangles(s.triangles);
  filter.setModelMesh(s.box.model);
  EXPECT_NEAR(filter.getModelPlanarArea(), 0.4 * 0.5, 1e-6);
  pcl::Indices kept;
  filter.filter(kept);

  const PlanarFilterResult core = planarRegionFilter(s.box.scene, s.triangles, s.box.model);
  ASSERT_TRUE(core.filtered);
  EXPECT_EQ(std::vector<int>(kept.begin(), kept.end()), core.kept);
  for (const int i : kept) EXPECT_TRUE(s.onBox(i));
  const pcl::IndicesConstPtr removed = filter.getRemovedIndices();
  EXPECT_EQ(std::vector<int>(removed->begin(), removed->end()), core.removed);
  for (const int i : *removed) EXPECT_FALSE(s.onBox(i));
  EXPECT_NEAR(filter.getLastResult().removed_fraction(), core.removed_fraction(), 1e-12);

  // Inspection: regions, areas, the region of each point.
  const PlanarRegions& regions = filter.getRegions();
  EXPECT_EQ(regions.triangle_regions.size(), s.box.scene.numTriangles());
  ASSERT_EQ(filter.getPointRegions().size(), s.cloud->size());
  for (const int i : *removed) {
    const int r = filter.getPointRegions()[i];
    ASSERT_GE(r, 0);
    EXPECT_GT(regions.region_areas[r], filter.getModelPlanarArea());
  }

  // setNegative: the removed points become the output, the kept ones the removed indices.
  filter.setNegative(true);
  pcl::Indices negative;
  filter.filter(negative);
  EXPECT_EQ(std::vector<int>(negative.begin(), negative.end()), core.removed);
  EXPECT_EQ(
      std::vector<int>(filter.getRemovedIndices()->begin(), filter.getRemovedIndices()->end()),
      core.kept);
  filter.setNegative(false);

  // filter(cloud) copies the kept points.
  pcl::PointCloud<PointT> out;
  filter.filter(out);
  ASSERT_EQ(out.size(), core.kept.size());
  EXPECT_EQ(out[0].x, (*s.cloud)[core.kept[0]].x);

  // setKeepOrganized: same size, removed points NaN.
  filter.setKeepOrganized(true);
  filter.filter(out);
  ASSERT_EQ(out.size(), s.cloud->size());
  EXPECT_TRUE(std::isnan(out[core.removed[0]].x));
  EXPECT_EQ(out[core.kept[0]].x, (*s.cloud)[core.kept[0]].x);
  EXPECT_FALSE(out.is_dense);
}

TEST(PlanarRegionFilter, SetIndicesRestrictsCandidates) {
  const ResampledBoxScene<pcl::PointNormal> s;
  PlanarRegionFilter<pcl::PointNormal> filter(true);
  filter.setInputCloud(s.cloud);
  filter.setSceneMesh(s.mesh);
  filter.setSampleTriangles(s.triangles);
  filter.setModelMesh(s.box.model);
  pcl::IndicesPtr even(new pcl::Indices);
  for (int i = 0; i < static_cast<int>(s.cloud->size()); i += 2) even->push_back(i);
  filter.setIndices(even);
  pcl::Indices kept;
  filter.filter(kept);
  std::size_t box_even = 0;
  for (const int i : *even) box_even += s.onBox(i) ? 1 : 0;
  EXPECT_EQ(kept.size(), box_even);
  for (const int i : kept) {
    EXPECT_EQ(i % 2, 0);
    EXPECT_TRUE(s.onBox(i));
  }
  EXPECT_EQ(kept.size() + filter.getRemovedIndices()->size(), even->size());
}

TEST(PlanarRegionFilter, MeshVerticesWithoutSampleTriangles) {
  const test::BoxScene box = test::makeBoxScene();
  auto mesh = std::make_shared<const TriangleMesh>(box.scene);
  pcl::PointCloud<pcl::PointXYZ>::Ptr vertices(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& v : box.scene.vertices()) vertices->emplace_back(v.x(), v.y(), v.z());
  PlanarRegionFilter<pcl::PointXYZ> filter;
  filter.setInputCloud(vertices);
  filter.setSceneMesh(mesh);
  filter.setModelMesh(box.model);
  pcl::Indices kept;
  filter.filter(kept);
  // The box vertices come after the floor's and the wall's.
  const int first_box_vertex = static_cast<int>(box.scene.numVertices() - box.model.numVertices());
  ASSERT_EQ(kept.size(), box.model.numVertices());
  EXPECT_EQ(kept.front(), first_box_vertex);
}

TEST(PlanarRegionFilter, PassesEverythingThroughOnBadInput) {
  const ResampledBoxScene<pcl::PointXYZ> s;
  pcl::Indices all(s.cloud->size());
  std::iota(all.begin(), all.end(), 0);
  {  // A point-cloud scene: no mesh.
    PlanarRegionFilter<pcl::PointXYZ> filter;
    filter.setInputCloud(s.cloud);
    filter.setModelMesh(s.box.model);
    pcl::Indices kept;
    filter.filter(kept);
    EXPECT_EQ(kept, all);
    EXPECT_FALSE(filter.getLastResult().filtered);
    EXPECT_NE(filter.getLastResult().reason.find("mesh"), std::string::npos);
  }
  {  // No model: S_m unknown.
    PlanarRegionFilter<pcl::PointXYZ> filter;
    filter.setInputCloud(s.cloud);
    filter.setSceneMesh(s.mesh);
    filter.setSampleTriangles(s.triangles);
    pcl::Indices kept;
    filter.filter(kept);
    EXPECT_EQ(kept, all);
    filter.setModelMesh(TriangleMesh());  // a model without triangles: S_m = 0
    EXPECT_EQ(filter.getModelPlanarArea(), 0.0);
    filter.filter(kept);
    EXPECT_EQ(kept, all);
  }
  {  // Sample triangles of the wrong length, or of another mesh.
    PlanarRegionFilter<pcl::PointXYZ> filter;
    filter.setInputCloud(s.cloud);
    filter.setSceneMesh(s.mesh);
    filter.setModelMesh(s.box.model);
    filter.setSampleTriangles(std::vector<int>(3, 0));
    pcl::Indices kept;
    filter.filter(kept);
    EXPECT_EQ(kept, all);
    filter.setSampleTriangles(
        std::vector<int>(s.cloud->size(), static_cast<int>(s.mesh->numTriangles())));
    filter.filter(kept);
    EXPECT_EQ(kept, all);
    EXPECT_FALSE(filter.getLastResult().ok);
  }
  {  // Invalid clustering params.
    PlanarRegionFilter<pcl::PointXYZ> filter;
    filter.setInputCloud(s.cloud);
    filter.setSceneMesh(s.mesh);
    filter.setSampleTriangles(s.triangles);
    filter.setModelPlanarArea(0.2);
    filter.setMergeAngle(-1.f);
    pcl::Indices kept;
    filter.filter(kept);
    EXPECT_EQ(kept, all);
  }
}

TEST(PlanarRegionFilter, ParametersReachTheCore) {
  PlanarRegionFilter<pcl::PointXYZ> filter;
  filter.setNumberOfSeeds(20);
  filter.setMergeAngle(2.f);
  filter.setMaxIterations(7);
  filter.setNumberOfThreads(1);
  EXPECT_EQ(filter.getParams().clustering.num_seeds, 20);
  EXPECT_EQ(filter.getParams().clustering.merge_angle_deg, 2.f);
  EXPECT_EQ(filter.getParams().clustering.max_iterations, 7);
  EXPECT_EQ(filter.getNumberOfThreads(), 1);
  EXPECT_TRUE(std::isnan(filter.getModelPlanarArea()));
}

}  // namespace
}  // namespace pcl_spinrec
