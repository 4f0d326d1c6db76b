// The whole recognizer (paper Fig. 3: sampling, spin images, matching, grouping, verification,
// ICP) on arbitrary small point clouds and parameters. Byte 0 bit 0: the scene is the model
// moved by a fuzzed pose plus fuzzed clutter (so matching, grouping and ICP have work), else a
// cloud of its own. Cloud inputs keep the work bounded for any d (Poisson-disk sampling of at
// most 40 points); memory guards for meshes at tiny d are the resource-guard tests' job.
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cstdint>

#include "fuzz_pcl_util.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

void addPoints(FuzzedDataProvider& in, int count, Cloud& cloud) {
  for (int i = 0; i < count; ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = pcl_spinrec::fuzz::point(in, 0.02f);
    p.getNormalVector3fMap() = pcl_spinrec::fuzz::point(in, 0.5f);
    const float len = p.getNormalVector3fMap().norm();
    if (len > 0.f && std::isfinite(len)) p.getNormalVector3fMap() /= len;
    p.curvature = 0.f;
    cloud.push_back(p);
  }
}

pcl_spinrec::RecognizerParams fuzzParams(FuzzedDataProvider& in) {
  using pcl_spinrec::fuzz::parameter;
  pcl_spinrec::RecognizerParams params;
  auto& p = params.pipeline;
  const auto mask = in.ConsumeIntegral<std::uint32_t>();
  if (mask & (1u << 0)) p.sampling_interval = parameter(in, 0.005f, 0.2f);
  if (mask & (1u << 1)) p.interval_divisor = parameter(in, 1.f, 100.f);
  if (mask & (1u << 2)) p.normal_averaging_iterations = in.ConsumeIntegralInRange<int>(-1, 3);
  if (mask & (1u << 3)) p.normal_averaging_radius_factor = parameter(in, 0.f, 4.f);
  if (mask & (1u << 4)) {
    static constexpr int kWidths[] = {-1, 0, 3, 4, 8, 16, 32};
    p.image_width = kWidths[in.ConsumeIntegralInRange<int>(0, 6)];
  }
  if (mask & (1u << 5)) p.bin_size_factor = parameter(in, 0.1f, 4.f);
  if (mask & (1u << 6)) p.support_angle_deg = parameter(in, 0.f, 200.f);
  if (mask & (1u << 7)) p.min_support_points = in.ConsumeIntegralInRange<int>(-1, 16);
  if (mask & (1u << 8)) p.max_planar_fraction = parameter(in, 0.f, 1.f);
  if (mask & (1u << 9)) p.coarse_level = in.ConsumeIntegralInRange<int>(-1, 5);
  if (mask & (1u << 10)) p.scene_image_fraction = parameter(in, 0.f, 1.f);
  if (mask & (1u << 11)) p.planar_filter = in.ConsumeBool();
  if (mask & (1u << 12)) params.execution.seed = in.ConsumeIntegral<std::uint64_t>();
  auto& r = p.recognition;
  if (mask & (1u << 13)) r.max_hypotheses = in.ConsumeIntegralInRange<int>(-1, 20);
  if (mask & (1u << 14)) r.merge_translation = parameter(in, 0.f, 1.f);
  if (mask & (1u << 15)) r.merge_rotation_deg = parameter(in, 0.f, 90.f);
  if (mask & (1u << 16)) r.merge_shared_fraction = parameter(in, 0.f, 1.f);
  if (mask & (1u << 17)) r.max_instances = in.ConsumeIntegralInRange<int>(-1, 3);
  if (mask & (1u << 18)) r.symmetry_extent_tolerance = parameter(in, 0.f, 1.f);
  if (mask & (1u << 19)) r.symmetry_min_gain = parameter(in, 0.5f, 2.f);
  if (mask & (1u << 20)) params.icp = in.ConsumeBool();
  if (mask & (1u << 21)) params.icp_max_iterations = in.ConsumeIntegralInRange<int>(-1, 10);
  if (mask & (1u << 22)) params.icp_max_distance = parameter(in, 0.f, 0.5f);
  if (mask & (1u << 23)) params.inlier_distance = parameter(in, 0.f, 0.5f);
  if (mask & (1u << 24)) params.normal_k = in.ConsumeIntegralInRange<int>(-1, 20);
  params.execution.num_threads = in.ConsumeIntegralInRange<int>(1, 2);
  return params;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  FuzzedDataProvider in(data, size);
  const std::uint8_t flags = in.ConsumeIntegral<std::uint8_t>();
  const pcl_spinrec::RecognizerParams params = fuzzParams(in);

  auto model_cloud = std::make_shared<Cloud>();
  addPoints(in, in.ConsumeIntegralInRange<int>(0, 40), *model_cloud);
  auto scene_cloud = std::make_shared<Cloud>();
  if (flags & 1) {
    const Eigen::Vector3f axis = pcl_spinrec::fuzz::point(in, 0.3f);
    const float angle = in.ConsumeFloatingPointInRange<float>(-3.2f, 3.2f);
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    if (axis.allFinite() && axis.norm() > 1e-3f)
      T.rotate(Eigen::AngleAxisf(angle, axis.normalized()));
    T.pretranslate(Eigen::Vector3f(in.ConsumeFloatingPointInRange<float>(-1.f, 1.f), 0.f, 0.f));
    for (const auto& p : *model_cloud) {
      pcl::PointNormal q = p;
      q.getVector3fMap() = T * p.getVector3fMap();
      q.getNormalVector3fMap() = T.linear() * p.getNormalVector3fMap();
      scene_cloud->push_back(q);
    }
  }
  addPoints(in, in.ConsumeIntegralInRange<int>(0, 40), *scene_cloud);

  // surfaceFromCloud: with the file's normals, or estimated ones (toward the origin or, with no
  // viewpoint, toward the estimated view direction).
  pcl_spinrec::SurfaceInput model, scene;
  std::string error;
  const int k = params.normal_k;
  const bool model_ok =
      pcl_spinrec::surfaceFromCloud(*model_cloud, flags & 2, model, &error, k, 1, flags & 4);
  if (!model_ok && error.empty()) __builtin_trap();
  const bool scene_ok =
      pcl_spinrec::surfaceFromCloud(*scene_cloud, flags & 8, scene, &error, k, 1, flags & 16);
  if (!scene_ok && error.empty()) __builtin_trap();

  pcl_spinrec::Recognizer recognizer(params);
  recognizer.setModel(model);
  recognizer.setScene(scene);
  const pcl_spinrec::RecognizerResult result = recognizer.recognize();
  if (!result.ok && result.reason.empty()) __builtin_trap();
  for (const auto& instance : result.instances)
    if (!instance.T_scene_model.allFinite()) __builtin_trap();
  return 0;
}
