// prepareModel() / ensureModelLevel(): the model's samples and spin images, once per model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/stages.h"

namespace pcl_spinrec {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The median, over the Poisson-disk samples of a cloud at d, of the other samples within 2 d:
/// 5 to 7 where the cloud covers its surface at d, fewer where it leaves gaps.
int medianSampleNeighbors(const SurfaceSamples& samples, float d) {
  if (samples.size() < 2) return 0;
  const PointGrid grid(samples.points, 2.f * d);
  std::vector<int> counts;
  counts.reserve(samples.size());
  for (const auto& p : samples.points) {
    int others = -1;  // (the sample itself is found)
    grid.forEachWithin(p, 2.f * d, [&](int, float) { ++others; });
    counts.push_back(others);
  }
  const auto middle = counts.begin() + static_cast<std::ptrdiff_t>(counts.size() / 2);
  std::nth_element(counts.begin(), middle, counts.end());
  return *middle;
}

/// Spin images of every sample of `level`.
bool buildLevelImages(PreparedModel::Level& level, float d, const PipelineParams& params,
                      const ExecutionContext& ctx, std::string* why) {
  std::vector<int> indices(level.samples.size());
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<int>(i);
  if (!computeSampleImages(level.samples, indices, params, d, level.fine, level.coarse,
                           level.image_points, why, ctx))
    return false;
  level.has_images = true;
  return true;
}

}  // namespace

double normalRoughnessDeg(const OrientedPoints& samples, float d) {
  const PointGrid grid(samples.points, 1.5f * d);
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / 20000);
  std::vector<double> angles;
  std::vector<int> found;
  for (std::size_t i = 0; i < samples.size(); i += stride) {
    grid.radiusSearch(samples.points[i], 1.5f * d, found);
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int j : found)
      if (static_cast<std::size_t>(j) != i) sum += samples.normals[static_cast<std::size_t>(j)];
    if (!(sum.norm() > 0.f)) continue;
    const float c = std::min(1.f, std::abs(sum.normalized().dot(samples.normals[i])));
    angles.push_back(std::acos(static_cast<double>(c)) * 180.0 / 3.14159265358979323846);
  }
  if (angles.empty()) return -1.0;
  const auto middle = angles.begin() + static_cast<std::ptrdiff_t>(angles.size() / 2);
  std::nth_element(angles.begin(), middle, angles.end());
  return *middle;
}

void measureModelExtent(const std::vector<Eigen::Vector3f>& points, PreparedModel& out) {
  out.center.setZero();
  out.radius = out.centroid_clearance = 0.f;
  if (points.empty()) return;
  for (const auto& q : points) out.center += q;
  out.center /= static_cast<float>(points.size());
  out.centroid_clearance = std::numeric_limits<float>::infinity();
  for (const auto& q : points) {
    out.radius = std::max(out.radius, (q - out.center).norm());
    out.centroid_clearance = std::min(out.centroid_clearance, (q - out.center).norm());
  }
}

bool prepareModel(const SurfaceRef& model, float d, const PipelineParams& params,
                  const ModelPreparationParams& mp, const ExecutionContext& ctx, PreparedModel& out,
                  std::string* why) {
  out = PreparedModel();
  out.d = d;
  const auto t0 = Clock::now();
  std::string error;
  SurfaceSamples samples;
  if (model.isMesh()) {
    samples = sampleModelMesh(*model.mesh, d, params, ctx, &error, &out.enclosed);
  } else {
    if (!model.points || !model.normals || model.points->size() != model.normals->size()) {
      if (why) *why = "the model cloud needs one normal per point";
      return false;
    }
    samples = sampleCloud(*model.points, *model.normals, d, ctx.seed);
    // A model cloud with gaps wider than d gets a surface (sparse_model_min_neighbors).
    if (mp.sparse_model_min_neighbors > 0) {
      const int neighbors = medianSampleNeighbors(samples, d);
      if (neighbors < mp.sparse_model_min_neighbors && mp.reconstruct) {
        std::string note, failure;
        const std::string found = "the model cloud is sparse at d = " + std::to_string(d) +
                                  " (its median sample has " + std::to_string(neighbors) +
                                  " others within 2 d)";
        TriangleMesh rebuilt;
        if (mp.reconstruct(*model.points, *model.normals, d, rebuilt, &note, &failure)) {
          out.mesh = std::move(rebuilt);
          out.reconstructed = true;
          out.note = found + ": " + note;
          samples = sampleModelMesh(out.mesh, d, params, ctx, &error, &out.enclosed);
        } else {
          out.note = found + "; its points are used as they are: " + failure;
          out.warnings.push_back(out.note);
        }
      }
    }
  }
  out.seconds_sampling = secondsSince(t0);
  if (ctx.cancelled()) {
    if (why) *why = cancelledReason();
    return false;
  }
  if (samples.size() < 3) {
    if (why)
      *why = "resampling the model gave fewer than 3 samples" +
             (error.empty() ? std::string() : " (" + error + ")");
    out.levels.emplace_back();
    out.levels[0].samples = std::move(samples);
    return false;
  }
  // Centroid, radius and centroid clearance (the final merge's exclusion distance).
  measureModelExtent(samples.points, out);
  out.levels.emplace_back();
  out.levels[0].samples = std::move(samples);
  return true;
}

bool ensureModelLevel(PreparedModel& model, int level, bool with_images,
                      const PipelineParams& params, const ExecutionContext& ctx, std::string* why) {
  if (level < 0 || model.levels.empty()) {
    if (why) *why = "no such model level";
    return false;
  }
  while (static_cast<int>(model.levels.size()) <= level) {
    const auto t0 = Clock::now();
    PreparedModel::Level next;
    next.samples = model.levels.back().samples;
    averageSampleNormals(next.samples, params.normal_averaging_radius_factor * model.d, 1,
                         ctx.num_threads);
    next.roughness_deg = normalRoughnessDeg(next.samples, model.d);
    next.roughness_measured = true;
    next.seconds = secondsSince(t0);
    model.levels.push_back(std::move(next));
  }
  PreparedModel::Level& l = model.levels[static_cast<std::size_t>(level)];
  if (with_images && !l.has_images) {
    const auto t0 = Clock::now();
    if (!buildLevelImages(l, model.d, params, ctx, why)) return false;
    l.seconds += secondsSince(t0);
  }
  return true;
}

double modelRoughness(PreparedModel& model, int level) {
  PreparedModel::Level& l = model.levels.at(static_cast<std::size_t>(level));
  if (!l.roughness_measured) {
    l.roughness_deg = normalRoughnessDeg(l.samples, model.d);
    l.roughness_measured = true;
  }
  return l.roughness_deg;
}

}  // namespace pcl_spinrec
