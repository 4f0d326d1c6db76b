// prepareSceneSamples() / buildSceneImages(): the scene's samples, planar filter and images.
#include <chrono>

#include "pcl_spinrec/core/stages.h"

namespace pcl_spinrec {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}
}  // namespace

bool prepareSceneSamples(const SurfaceRef& scene, const TriangleMesh* model_mesh, float d,
                         const PipelineParams& params, const ExecutionContext& ctx,
                         PreparedScene& out, std::string* why) {
  out = PreparedScene();
  out.d = d;
  auto t0 = Clock::now();
  std::string error;
  if (scene.isMesh()) {
    out.samples = sampleMesh(*scene.mesh, d, params.normal_averaging_iterations, ctx.num_threads,
                             &error, params.normal_averaging_radius_factor * d);
  } else if (scene.points && scene.normals && scene.points->size() == scene.normals->size()) {
    out.samples = sampleCloud(*scene.points, *scene.normals, d, ctx.seed);
  } else {
    error = "the scene cloud needs one normal per point";
  }
  out.seconds_sampling = secondsSince(t0);
  if (ctx.cancelled()) {
    if (why) *why = cancelledReason();
    return false;
  }
  if (out.samples.size() < 3) {
    if (why)
      *why = "resampling the scene gave fewer than 3 samples" +
             (error.empty() ? std::string() : " (" + error + ")");
    return false;
  }
  // §4.5 planar filter (meshes only): which scene samples may get a spin image.
  if (params.planar_filter) {
    t0 = Clock::now();
    out.planar_filter_run = true;
    if (scene.isMesh() && model_mesh && !model_mesh->empty()) {
      out.candidates = planarFilterCandidates(*scene.mesh, out.samples, *model_mesh,
                                              &out.planar_removed_fraction, &out.planar_note,
                                              ctx.num_threads, params.planar_averaging_iterations);
    } else {
      out.planar_note =
          "the planar filter needs triangle meshes of the model and the scene; a point "
          "cloud was given, so every scene sample was kept";
      out.warnings.push_back(out.planar_note);
      out.candidates.resize(out.samples.size());
      for (std::size_t i = 0; i < out.candidates.size(); ++i)
        out.candidates[i] = static_cast<int>(i);
    }
    out.seconds_planar = secondsSince(t0);
  }
  return true;
}

bool buildSceneImages(PreparedScene& scene, const PipelineParams& params,
                      const ExecutionContext& ctx, std::string* why) {
  const auto t0 = Clock::now();
  std::vector<int> indices;
  if (scene.planar_filter_run) {
    for (int k : sceneImageIndices(scene.candidates.size(), params, ctx))
      indices.push_back(scene.candidates[static_cast<std::size_t>(k)]);
  } else {
    indices = sceneImageIndices(scene.samples.size(), params, ctx);
  }
  const bool ok = computeSampleImages(scene.samples, indices, params, scene.d, scene.fine,
                                      scene.coarse, scene.image_points, why, ctx);
  scene.seconds_images = secondsSince(t0);
  return ok;
}

}  // namespace pcl_spinrec
