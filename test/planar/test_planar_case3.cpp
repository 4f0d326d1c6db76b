// PlanarRegionFilter on the simulated case 3 office (paper §5.3, Fig. 8) at a quarter of the
// preset's rays: most samples lie on floor, walls, ceiling and desk tops and go; none of the
// force-feedback device's own samples may go. The fraction removed is reported as a test property.
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/filters/planar_region_filter.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

TEST(PlanarRegionFilterCase3, RemovesLargePlanesKeepsTheDevice) {
  SimulatedScene sim;
  SimulationOptions options;
  options.resolution_factor = 0.25;
  std::string why;
  ASSERT_TRUE(simulatePreset("case3", options, sim, &why)) << why;
  int device = -1;
  for (const InstanceTruth& t : sim.truth)
    if (t.name == "device") device = t.label;
  ASSERT_GE(device, 0);
  const TriangleMesh& model = sim.models.at(sim.truth[device].model);

  // §4.2 normal averaging, then §4.3 resampling at d = 30 mm (what the pipeline derives here).
  auto scene = std::make_shared<TriangleMesh>(sim.scan_mesh);
  NormalAveragingParams averaging;
  averaging.iterations = 2;
  scene->setNormals(averageNormals(*scene, averaging).normals);
  FastMarchingResampler<pcl::PointNormal> resampler;
  resampler.setInputMesh(scene);
  resampler.setSamplingInterval(0.03f);
  pcl::PointCloud<pcl::PointNormal>::Ptr samples(new pcl::PointCloud<pcl::PointNormal>);
  resampler.filter(*samples);
  ASSERT_GT(samples->size(), 100000u);

  PlanarRegionFilter<pcl::PointNormal> filter(true);
  filter.setInputCloud(samples);
  filter.setSceneMesh(scene);
  filter.setSampleTriangles(resampler.getSampleTriangles());
  filter.setModelMesh(model);
  pcl::Indices kept;
  filter.filter(kept);
  const PlanarFilterResult& result = filter.getLastResult();
  ASSERT_TRUE(result.filtered) << result.reason;

  std::size_t device_samples = 0, device_removed = 0;
  const std::vector<int>& triangles = resampler.getSampleTriangles();
  std::vector<char> on_device(samples->size(), 0);
  for (std::size_t i = 0; i < samples->size(); ++i) {
    on_device[i] = sim.scan_mesh_labels[scene->triangles()[triangles[i]][0]] == device;
    device_samples += on_device[i];
  }
  for (const int i : *filter.getRemovedIndices()) device_removed += on_device[i];
  const double fraction = result.removed_fraction();
  RecordProperty("removed_fraction", std::to_string(fraction));
  RecordProperty("samples", std::to_string(samples->size()));
  RecordProperty("S_m", std::to_string(filter.getModelPlanarArea()));
  std::printf(
      "case3 at resolution 0.25: %zu samples, %.1f%% removed, S_m = %.4f m^2, "
      "%zu/%zu device samples kept\n",
      samples->size(), 100.0 * fraction, filter.getModelPlanarArea(),
      device_samples - device_removed, device_samples);
  EXPECT_GT(device_samples, 10u);
  EXPECT_EQ(device_removed, 0u);
  // An office scan is mostly floor, walls and ceiling: well over half of it is large planes.
  EXPECT_GT(fraction, 0.5);
  EXPECT_LT(fraction, 0.99);
  EXPECT_EQ(kept.size() + filter.getRemovedIndices()->size(), samples->size());
}

}  // namespace
}  // namespace pcl_spinrec
