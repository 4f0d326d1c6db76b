// resolveParameters(): the sampling interval d and the guards of a run, in one place.
#include <cmath>
#include <cstdio>

#include "pcl_spinrec/core/stages.h"

namespace pcl_spinrec {

namespace {

/// Upper estimate of the samples a surface gives at interval d: area / d^2 on a mesh, at most
/// one per point on a cloud; appends where the count comes from to `detail`.
double expectedSamples(const SurfaceRef& surface, float d, std::string* detail) {
  char buf[160];
  if (surface.isMesh()) {
    const double area = surface.mesh->totalArea();
    std::snprintf(buf, sizeof buf, "%.4g units^2 of mesh at sampling_interval d = %g", area, d);
    *detail += (detail->empty() ? "" : "; ") + std::string(buf);
    return estimateMeshSamples(area, d);
  }
  std::snprintf(buf, sizeof buf, "%zu cloud points", surface.cloudSize());
  *detail += (detail->empty() ? "" : "; ") + std::string(buf);
  return static_cast<double>(surface.cloudSize());
}

}  // namespace

float sceneSamplingInterval(float scene_spacing, double scene_mesh_area,
                            const Eigen::Vector3f& model_extent, const PipelineParams& params,
                            std::string* raised) {
  if (raised) raised->clear();
  if (params.sampling_interval != 0.f) return params.sampling_interval;
  const float d = defaultSamplingInterval(scene_spacing, model_extent, params.interval_divisor);
  // A large scene mesh: the d that gives kMaxDefaultSceneSamples samples (area / d^2).
  const float bound = static_cast<float>(std::sqrt(scene_mesh_area / kMaxDefaultSceneSamples));
  if (!(d > 0.f) || !(bound > d)) return d;
  if (raised) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the default sampling interval was raised from %g to %g so that the %.4g "
                  "units^2 of scene mesh give at most %.3g samples; set sampling_interval "
                  "for a finer one",
                  d, bound, scene_mesh_area, kMaxDefaultSceneSamples);
    *raised = buf;
  }
  return bound;
}

ResolvedParameters resolveParameters(const SurfaceRef& model, const SurfaceRef& scene,
                                     const std::vector<Eigen::Vector3f>& model_positions,
                                     const std::vector<Eigen::Vector3f>& scene_positions,
                                     const PipelineParams& params, const ExecutionContext& ctx) {
  ResolvedParameters r;
  r.pipeline = params;
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
    r.reason = "invalid parameters: " + why;
    return r;
  }
  r.model_extent = boundingExtent(model_positions);
  r.scene_extent = boundingExtent(scene_positions);
  std::string raised;
  if (params.sampling_interval == 0.f) r.scene_spacing = medianNeighborSpacing(scene_positions);
  const float d = sceneSamplingInterval(
      r.scene_spacing,
      params.sampling_interval == 0.f && scene.isMesh() ? scene.mesh->totalArea() : 0.0,
      r.model_extent, params, &raised);
  if (!(d > 0.f) || !std::isfinite(d)) {
    r.reason = "could not derive a sampling interval (degenerate scene or model)";
    return r;
  }
  r.d = d;
  r.pipeline.recognition.sampling_interval = d;
  r.warnings = unitWarnings(r.model_extent, r.scene_extent, d);
  if (!raised.empty()) r.warnings.push_back(raised);
  // Memory budget, before anything proportional to the samples is allocated.
  std::string detail;
  const double model_expected = expectedSamples(model, d, &detail);
  const double scene_expected = expectedSamples(scene, d, &detail);
  if (!checkPipelineMemory(model_expected, scene_expected, r.pipeline, ctx, detail, &why)) {
    r.reason = why;
    return r;
  }
  // The sample grids index cells by 21 bits per axis (point_grid.h).
  const float extent = std::max(r.model_extent.maxCoeff(), r.scene_extent.maxCoeff());
  if (!(extent / d < float(1 << 20))) {
    r.reason = "sampling_interval d = " + std::to_string(d) + " is too small for surfaces " +
               std::to_string(extent) +
               " units across: the sample grids hold at most 2^20 cells of size d per axis";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace pcl_spinrec
