// Ours: the Recognizer as a user runs it, and the core chain from samples (no ICP) as paper
// Table 2 compares them.
#include <string>
#include <utility>

#include "harness/diagnostics.h"
#include "harness/methods.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/recognition/parts_list.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/version.h"

namespace pcl_spinrec::bench {
namespace {

/// `field` = variant[key] when the variant has that key.
template <typename T>
void overrideIf(const json& variant, const char* key, T& field) {
  if (variant.contains(key)) field = variant[key].get<T>();
}

/// Defaults with a variant's overrides: the suites' ablations, and one-off sweeps through
/// `pcl_spinrec_bench --task '{..., "variant": {"support_angle_deg": 60}}'`.
RecognizerParams oursParams(const MethodSpec& m) {
  RecognizerParams p;
  p.execution.num_threads = m.threads;
  p.execution.seed = m.seed;
  const json& v = m.variant;
  PipelineParams& pp = p.pipeline;
  overrideIf(v, "normal_averaging_iterations", pp.normal_averaging_iterations);
  overrideIf(v, "coarse_level", pp.coarse_level);
  overrideIf(v, "planar_filter", pp.planar_filter);
  overrideIf(v, "max_planar_fraction", pp.max_planar_fraction);
  overrideIf(v, "support_angle_deg", pp.support_angle_deg);
  overrideIf(v, "image_width", pp.image_width);
  overrideIf(v, "sampling_interval", pp.sampling_interval);
  overrideIf(v, "scene_image_fraction", pp.scene_image_fraction);
  overrideIf(v, "drop_enclosed_model_samples", pp.drop_enclosed_model_samples);
  RecognitionParams& rp = pp.recognition;
  overrideIf(v, "min_consistent_fraction", rp.grouping.min_consistent_fraction);
  overrideIf(v, "max_correspondences", rp.correspondences.max_correspondences);
  overrideIf(v, "candidate_fraction", rp.correspondences.candidate_fraction);
  overrideIf(v, "rank_balanced_share", rp.correspondences.rank_balanced_share);
  overrideIf(v, "relative_similarity", rp.correspondences.relative_similarity);
  overrideIf(v, "min_valid_fraction", rp.verification.min_valid_fraction);
  overrideIf(v, "max_free_space_violations", rp.verification.max_free_space_violations);
  overrideIf(v, "min_normal_spread", rp.verification.min_normal_spread);
  overrideIf(v, "line_of_sight_test", rp.line_of_sight_test);
  overrideIf(v, "line_of_sight_max_see_through", rp.line_of_sight_max_see_through);
  overrideIf(v, "max_hypotheses", rp.max_hypotheses);
  overrideIf(v, "line_of_sight_refine", rp.line_of_sight_refine);
  overrideIf(v, "symmetry_extent_tolerance", rp.symmetry_extent_tolerance);
  overrideIf(v, "symmetry_min_gain", rp.symmetry_min_gain);
  overrideIf(v, "symmetry_see_through_check", rp.symmetry_see_through_check);
  overrideIf(v, "merge_centroid_factor", p.merge_centroid_factor);
  overrideIf(v, "sparse_model_min_neighbors", p.sparse_model_min_neighbors);
  overrideIf(v, "max_surface_continuation", p.max_surface_continuation);
  overrideIf(v, "max_extra_model_averaging", p.max_extra_model_averaging);
  return p;
}

/// Samples of a scene mesh without resampling: its vertices, normals averaged on them as the
/// pipeline averages its samples.
SurfaceSamples rawSamples(const TriangleMesh& mesh, float d, const PipelineParams& p, int threads) {
  TriangleMesh m = mesh;
  if (!m.hasNormals()) m.computeVertexNormals();
  SurfaceSamples s;
  s.points = m.vertices();
  s.normals = m.normals();
  s.triangles.assign(s.points.size(), -1);
  averageSampleNormals(s, p.normal_averaging_radius_factor * d, p.normal_averaging_iterations,
                       threads);
  return s;
}

/// The model's and the scene's samples at `d` for the core chain: uniform samples of both, or
/// the scene's raw mesh vertices when `resample` is false; `threads` OpenMP threads.
std::pair<SurfaceSamples, SurfaceSamples> coreSamples(const Case& c, float d, bool resample,
                                                      const PipelineParams& p, int threads) {
  TriangleMesh model = c.model.mesh;
  if (!model.hasNormals()) {
    model.computeVertexNormals();
    model.orientOutward();
  }
  std::string why;
  SurfaceSamples ms = sampleMesh(model, d, p.normal_averaging_iterations, threads, &why,
                                 p.normal_averaging_radius_factor * d);
  SurfaceSamples ss = resample ? sampleMesh(c.scene.mesh, d, p.normal_averaging_iterations, threads,
                                            &why, p.normal_averaging_radius_factor * d)
                               : rawSamples(c.scene.mesh, d, p, threads);
  return {std::move(ms), std::move(ss)};
}

}  // namespace

Found runOurs(const MethodSpec& m, const Case& c, bool with_features) {
  Found f;
  RecognizerParams p = oursParams(m);
  Recognizer recognizer(p);
  recognizer.setModel(c.model);
  recognizer.setScene(c.scene);
  const auto t0 = Clock::now();
  const RecognizerResult r = recognizer.recognize();
  f.seconds = since(t0);
  for (const auto& i : r.instances) {
    f.poses.push_back(i.T_scene_model);
    f.support.push_back(i.correspondences);
    f.scores.push_back(i.score);
  }
  if (with_features) {
    f.features = instanceFeatures(r, p, c);
    f.truth_features = truthFeatures(r, p, c);
    countTargetCorrespondences(c, r.pipeline, r.pipeline.sampling_interval, f);
    if (m.variant.value("diagnose_groups", false)) diagnoseGroups(r, p, c, f.truth_features);
  }
  for (const auto& s : r.timings) f.stages[s.stage] = s.seconds;
  f.counts = {{"d", r.pipeline.sampling_interval},
              {"model_samples", r.pipeline.model_samples.size()},
              {"scene_samples", r.pipeline.scene_samples.size()},
              {"model_images", r.pipeline.model_images},
              {"scene_images", r.pipeline.scene_images},
              {"correspondences", r.pipeline.recognition.correspondences},
              {"groups", r.pipeline.recognition.groups},
              {"comparison_gflop", r.pipeline.recognition.comparison_flops * 1e-9},
              {"model_reconstructed", r.model_reconstructed},
              {"extra_model_averaging", r.extra_model_averaging}};
  f.params = {{"defaults", "RecognizerParams{} (pcl_spinrec " PCL_SPINREC_VERSION_STRING ")"},
              {"variant", m.variant},
              {"threads", m.threads}};
  f.reason = r.ok ? r.reason : "not ok: " + r.reason;
  return f;
}

bool runOursParts(const MethodSpec& m, const std::vector<Case>& cases, std::vector<Found>& out,
                  std::string* why) {
  out.clear();
  if (cases.empty()) return true;
  const SurfaceInput& scene = cases.front().scene;
  for (const Case& c : cases)
    if (c.scene.mesh.numVertices() != scene.mesh.numVertices() ||
        c.scene.description != scene.description) {
      *why = "ours_parts needs cases of one scene; " + c.name + " has another";
      return false;
    }
  PartsListParams p;
  p.recognizer = oursParams(m);
  if (m.variant.contains("share_d_factor")) p.share_d_factor = m.variant["share_d_factor"];
  if (m.variant.contains("compete")) p.compete = m.variant["compete"];
  if (m.variant.contains("stack_comparisons")) p.stack_comparisons = m.variant["stack_comparisons"];
  PartsList parts(p);
  for (const Case& c : cases) parts.addModel(c.name, c.model);
  parts.setScene(scene);
  const auto t0 = Clock::now();
  const PartsListResult r = parts.recognize();
  const double seconds = since(t0);
  if (!r.ok) {
    *why = "parts list: " + r.reason;
    return false;
  }
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const PartsListModelResult& mr = r.models[k];
    Found f;
    f.seconds = seconds / static_cast<double>(cases.size());
    for (const auto& i : mr.result.instances) {
      f.poses.push_back(i.T_scene_model);
      f.support.push_back(i.correspondences);
      f.scores.push_back(i.score);
    }
    for (const auto& s : mr.result.timings) f.stages[s.stage] = s.seconds;
    f.counts = {{"d", mr.result.pipeline.sampling_interval},
                {"scene_preparations", r.scene_d.size()},
                {"scene_preparation", mr.scene},
                {"stacked_models",
                 mr.scene >= 0 ? r.stacked_models[static_cast<std::size_t>(mr.scene)] : 0},
                {"dropped_by_competition", mr.dropped_by_competition},
                {"models", cases.size()},
                {"run_seconds", seconds}};
    f.params = {{"defaults", "PartsListParams{} (pcl_spinrec " PCL_SPINREC_VERSION_STRING ")"},
                {"variant", m.variant},
                {"threads", m.threads}};
    f.reason = mr.result.ok ? mr.result.reason : "not ok: " + mr.result.reason;
    out.push_back(std::move(f));
  }
  return true;
}

Found runCore(const MethodSpec& m, const Case& c) {
  Found f;
  RecognizerParams rp = oursParams(m);
  PipelineParams p = rp.pipeline;
  const ExecutionContext& ctx = rp.execution;
  if (c.scene.viewpoint) {
    p.recognition.verification.has_viewpoint = true;
    p.recognition.verification.viewpoint = *c.scene.viewpoint;
  }
  if (!c.model.isMesh() || !c.scene.isMesh()) {
    f.reason = "the core variant needs meshes";
    return f;
  }
  const auto t0 = Clock::now();
  const ResolvedParameters resolved =
      resolveParameters(SurfaceRef{&c.model.mesh}, SurfaceRef{&c.scene.mesh},
                        c.model.mesh.vertices(), c.scene.mesh.vertices(), p, ctx);
  if (!resolved.ok) {
    f.reason = "not ok: " + resolved.reason;
    return f;
  }
  const float d = resolved.d;
  auto [ms, ss] = coreSamples(c, d, m.variant.value("resample", true), p, ctx.num_threads);
  const double t_sample = since(t0);
  const std::size_t n_scene = ss.size(), n_model = ms.size();
  const PipelineResult r = recognizeSamples(std::move(ms), std::move(ss), d, p, ctx);
  const double t_chain = since(t0);
  countTargetCorrespondences(c, r, d, f);
  f.seconds = t_chain;
  f.stages["samples"] = t_sample;
  for (const auto& s : r.timings) f.stages[s.stage] = s.seconds;
  for (const auto& i : r.recognition.instances) {
    f.poses.push_back(i.T_scene_model);
    f.support.push_back(static_cast<int>(i.correspondences.size()));
  }
  f.counts = {{"d", d},
              {"model_samples", n_model},
              {"scene_samples", n_scene},
              {"scene_images", r.scene_images},
              {"correspondences", r.recognition.correspondences},
              {"groups", r.recognition.groups}};
  f.params = {{"defaults", "PipelineParams{} via recognizeSamples (no ICP)"},
              {"variant", m.variant},
              {"threads", m.threads}};
  f.reason = r.ok ? r.recognition.reason : "not ok: " + r.reason;
  return f;
}

}  // namespace pcl_spinrec::bench
