#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/stages.h"

#include <Eigen/Eigenvalues>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <unordered_map>

#include "pcl_spinrec/core/haar.h"
#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/spin_image.h"

namespace pcl_spinrec {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool finite3(const Eigen::Vector3f& v) { return v.allFinite(); }

/// Seeded Fisher-Yates permutation of 0..n-1 (std::shuffle's result is library-specific).
std::vector<int> seededPermutation(std::size_t n, std::uint64_t seed) {
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  return order;
}

}  // namespace

bool PipelineParams::validate(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(sampling_interval >= 0.f) || !std::isfinite(sampling_interval))
    return fail("sampling_interval must be finite and >= 0 (0 = derived), got " +
                std::to_string(sampling_interval));
  if (!(interval_divisor > 0.f) || !std::isfinite(interval_divisor))
    return fail("interval_divisor must be finite and > 0, got " + std::to_string(interval_divisor));
  if (normal_averaging_iterations < 0 || normal_averaging_iterations > kMaxSmoothingIterations)
    return fail("normal_averaging_iterations must be in [0, " +
                std::to_string(kMaxSmoothingIterations) + "], got " +
                std::to_string(normal_averaging_iterations));
  if (planar_averaging_iterations < 0 || planar_averaging_iterations > kMaxSmoothingIterations)
    return fail("planar_averaging_iterations must be in [0, " +
                std::to_string(kMaxSmoothingIterations) + "], got " +
                std::to_string(planar_averaging_iterations));
  if (!(normal_averaging_radius_factor >= 0.f) || !std::isfinite(normal_averaging_radius_factor))
    return fail("normal_averaging_radius_factor must be finite and >= 0");
  if (!isPowerOfTwo(image_width) || image_width < 4 || image_width > 256)
    return fail("image_width must be a power of two in [4, 256], got " +
                std::to_string(image_width));
  if (!(bin_size_factor > 0.f) || !std::isfinite(bin_size_factor))
    return fail("bin_size_factor must be finite and > 0, got " + std::to_string(bin_size_factor));
  if (!(support_angle_deg > 0.f && support_angle_deg <= 180.f))
    return fail("support_angle_deg must be in (0, 180], got " + std::to_string(support_angle_deg));
  if (min_support_points < 0)
    return fail("min_support_points must be >= 0, got " + std::to_string(min_support_points));
  if (coarse_level < 0 ||
      (coarse_level > 0 && (coarse_level >= 30 || (image_width >> coarse_level) < 2)))
    return fail("coarse_level must leave at least a 2x2 image, got " +
                std::to_string(coarse_level));
  if (!(scene_image_fraction > 0.f && scene_image_fraction <= 1.f))
    return fail("scene_image_fraction must be in (0, 1], got " +
                std::to_string(scene_image_fraction));
  if (!(max_planar_fraction > 0.f && max_planar_fraction <= 1.f))
    return fail("max_planar_fraction must be in (0, 1], got " +
                std::to_string(max_planar_fraction));
  // The stage parameters too, with a placeholder d (the chain sets the real one): a bad value
  // is refused before any work, by name.
  RecognitionParams stages = recognition;
  stages.sampling_interval = 1.f;
  if (!stages.validate(why)) return false;
  return true;
}

Eigen::Vector3f boundingExtent(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  bool any = false;
  for (const auto& p : points) {
    if (!finite3(p)) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    any = true;
  }
  return any ? Eigen::Vector3f(hi - lo) : Eigen::Vector3f::Zero();
}

std::vector<std::string> unitWarnings(const Eigen::Vector3f& model_extent,
                                      const Eigen::Vector3f& scene_extent, float d) {
  std::vector<std::string> warnings;
  if (model_extent.norm() > 5.f * scene_extent.norm()) {
    std::ostringstream w;
    w << "the model (" << model_extent.norm() << " across) is larger than the whole scene ("
      << scene_extent.norm() << "): are model and scene in the same units (mm vs m)? A model in "
      << "mm against a scene in m needs its coordinates times 0.001 (pcl_spinrec_recognize: "
      << "--model-scale 0.001, or --model-units mm --scene-units m)";
    warnings.push_back(w.str());
  }
  if (model_extent.norm() < 4.f * d) {
    std::ostringstream w;
    w << "the model (" << model_extent.norm() << " across) spans fewer than 4 sampling intervals ("
      << d << "): are model and scene in the same units? A model in m against a scene in mm "
      << "needs its coordinates times 1000 (pcl_spinrec_recognize: --model-scale 1000, or "
      << "--model-units m --scene-units mm)";
    warnings.push_back(w.str());
  }
  return warnings;
}

double estimateMeshSamples(double area, float d) {
  if (!(d > 0.f)) return std::numeric_limits<double>::infinity();
  return std::max(area, 0.0) / (static_cast<double>(d) * d) + 1.0;
}

double estimatePipelineBytes(double model_samples, double scene_samples,
                             const PipelineParams& params) {
  const double bins = static_cast<double>(params.image_width) * params.image_width;
  const double coarse = params.coarse_level > 0 ? 1.0 / double(1 << (2 * params.coarse_level)) : 0;
  const double scene_images = params.scene_image_fraction * scene_samples;
  const double images = model_samples + scene_images;
  // Samples: position, normal, triangle, with the copies between the stages, and the grids.
  const double samples = 128.0 * (model_samples + scene_samples);
  // Spin images: the batch's descriptors, the kept copy and the comparison matrices.
  const double spin = 4.0 * bins * (3.0 + coarse) * images;
  const double sampled = std::min(
      scene_images, static_cast<double>(params.recognition.correspondences.distribution_sample));
  const double comparison = 4.0 * 2.0 * model_samples * sampled;
  // The grouping's pair matrices: 8 n^2 bytes for n correspondences, at most
  // max_correspondences; before matching, n is taken as at most 8 per model image (the exact
  // n is checked again before grouping, recognizeInstances()).
  const int max_corr = params.recognition.correspondences.max_correspondences;
  const double n =
      std::min(max_corr > 0 ? static_cast<double>(max_corr) : 1e300, 8.0 * model_samples);
  const double grouping = 8.0 * n * n;
  return samples + spin + comparison + grouping;
}

bool checkPipelineMemory(double model_samples, double scene_samples, const PipelineParams& params,
                         const ExecutionContext& ctx, const std::string& detail, std::string* why) {
  char counts[128];
  std::snprintf(counts, sizeof counts, "%.3g model and %.3g scene samples", model_samples,
                scene_samples);
  return checkMemoryBudget(
      "recognition", estimatePipelineBytes(model_samples, scene_samples, params),
      std::string(counts) + (detail.empty() ? "" : ", " + detail), ctx.max_memory_bytes, why);
}

float defaultSamplingInterval(float scene_resolution, const Eigen::Vector3f& model_extent,
                              float interval_divisor) {
  const float from_model = model_extent.norm() / interval_divisor;
  return std::max(scene_resolution, from_model);
}

float medianNeighborSpacing(const std::vector<Eigen::Vector3f>& points, std::size_t max_samples) {
  std::vector<int> finite;
  finite.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (finite3(points[i])) finite.push_back(static_cast<int>(i));
  if (finite.size() < 2) return 0.f;
  // A grid whose cell holds a few points on average for a surface: cell = sqrt(area / n)
  // estimated from the bounding box (two largest extents), grown until neighbours are found.
  Eigen::Vector3f ext = boundingExtent(points);
  std::sort(ext.data(), ext.data() + 3);
  float cell = std::sqrt(std::max(ext[1] * ext[2], 1e-12f) / static_cast<float>(finite.size()));
  cell = std::max(cell * 2.f, 1e-9f);
  const std::size_t stride = std::max<std::size_t>(1, finite.size() / max_samples);
  std::vector<float> nearest;
  for (int attempt = 0; attempt < 6 && nearest.empty(); ++attempt, cell *= 4.f) {
    PointGrid grid(points, cell);
    std::vector<int> found;
    for (std::size_t k = 0; k < finite.size(); k += stride) {
      const int i = finite[k];
      grid.radiusSearch(points[i], cell, found);
      float best = std::numeric_limits<float>::infinity();
      for (int j : found)
        if (j != i) best = std::min(best, (points[j] - points[i]).norm());
      if (std::isfinite(best) && best > 0.f) nearest.push_back(best);
    }
    if (nearest.size() < std::max<std::size_t>(1, finite.size() / stride / 2)) nearest.clear();
  }
  if (nearest.empty()) return 0.f;
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

void averageSampleNormals(OrientedPoints& samples, float radius, int iterations, int num_threads) {
  if (!(radius > 0.f) || iterations <= 0 || samples.size() == 0) return;
  const PointGrid grid(samples.points, radius);
  std::vector<Eigen::Vector3f> next(samples.normals.size());
  const auto n = static_cast<std::int64_t>(samples.size());
  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel num_threads(num_threads > 0 ? num_threads : omp_get_max_threads())
    {
      std::vector<int> near;
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        grid.radiusSearch(samples.points[k], radius, near);
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (int j : near) sum += samples.normals[static_cast<std::size_t>(j)];
        next[k] =
            sum.squaredNorm() > 1e-12f ? Eigen::Vector3f(sum.normalized()) : samples.normals[k];
      }
    }
    samples.normals.swap(next);
  }
}

SurfaceSamples sampleMesh(const TriangleMesh& mesh, float d, int averaging_iterations,
                          int num_threads, std::string* error, float averaging_radius) {
  SurfaceSamples out;
  TriangleMesh work = mesh;
  if (!work.hasNormals()) work.computeVertexNormals();
  if (averaging_iterations > 0 && !(averaging_radius > 0.f)) {
    NormalAveragingParams na;
    na.iterations = averaging_iterations;
    work.setNormals(averageNormals(work, na, num_threads).normals);
  }
  ResampleParams rp;
  rp.sampling_interval = d;
  ExecutionContext threads;
  threads.num_threads = num_threads;
  ResampleResult r = resampleMesh(work, rp, threads);
  if (!r.ok) {
    if (error) *error = r.error;
    return out;
  }
  out.points.reserve(r.points.size());
  out.normals.reserve(r.points.size());
  out.triangles.reserve(r.points.size());
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    if (!finite3(r.points[i]) || !finite3(r.normals[i])) continue;
    out.points.push_back(r.points[i]);
    out.normals.push_back(r.normals[i]);
    out.triangles.push_back(r.triangles[i]);
  }
  if (averaging_radius > 0.f)
    averageSampleNormals(out, averaging_radius, averaging_iterations, num_threads);
  return out;
}

SurfaceSamples sampleModelMesh(const TriangleMesh& model, float d, const PipelineParams& params,
                               const ExecutionContext& ctx, std::string* error,
                               std::size_t* enclosed) {
  // Enclosed samples go before the normals are averaged over the samples (their normals would
  // cancel those of the outer face they are pressed against).
  const float averaging_radius = params.normal_averaging_radius_factor * d;
  const bool on_samples = averaging_radius > 0.f && params.normal_averaging_iterations > 0;
  SurfaceSamples samples = sampleMesh(model, d, on_samples ? 0 : params.normal_averaging_iterations,
                                      ctx.num_threads, error);
  const std::size_t removed = params.drop_enclosed_model_samples
                                  ? removeEnclosedSamples(model, samples, d, ctx.num_threads)
                                  : 0;
  if (enclosed) *enclosed = removed;
  if (on_samples)
    averageSampleNormals(samples, averaging_radius, params.normal_averaging_iterations,
                         ctx.num_threads);
  return samples;
}

SurfaceSamples sampleCloud(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<Eigen::Vector3f>& normals, float d,
                           std::uint64_t seed) {
  SurfaceSamples out;
  if (!(d > 0.f) || points.size() != normals.size()) return out;
  std::vector<Eigen::Vector3f> usable_points, usable_normals;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite3(points[i]) || !finite3(normals[i]) || normals[i].squaredNorm() < 1e-12f) continue;
    usable_points.push_back(points[i]);
    usable_normals.push_back(normals[i].normalized());
  }
  if (usable_points.empty()) return out;
  const PointGrid all(usable_points, d);
  // Kept samples live in their own grid, rebuilt lazily: a hash of cells to kept indices.
  std::vector<Eigen::Vector3f> kept_points;
  std::unordered_map<std::int64_t, std::vector<int>> kept_cells;
  // Cell indices clamp to +-1e9 (as PointGrid's do): a point 1e13 cells out must not overflow
  // the int conversion; clamped cells may share a key, and the distance test still decides.
  auto cell_of = [d](const Eigen::Vector3f& p) {
    auto axis = [d](float x) {
      const double c = std::floor(static_cast<double>(x) / static_cast<double>(d));
      return static_cast<int>(std::max(-1e9, std::min(c, 1e9)));
    };
    return Eigen::Vector3i(axis(p.x()), axis(p.y()), axis(p.z()));
  };
  auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x() & 0x1FFFFF) << 42) |
           (static_cast<std::int64_t>(c.y() & 0x1FFFFF) << 21) |
           static_cast<std::int64_t>(c.z() & 0x1FFFFF);
  };
  const float d2 = d * d;
  std::vector<int> kept_source;
  for (int i : seededPermutation(usable_points.size(), seed)) {
    const Eigen::Vector3f& p = usable_points[i];
    const Eigen::Vector3i c = cell_of(p);
    bool blocked = false;
    for (int dx = -1; dx <= 1 && !blocked; ++dx)
      for (int dy = -1; dy <= 1 && !blocked; ++dy)
        for (int dz = -1; dz <= 1 && !blocked; ++dz) {
          auto it = kept_cells.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == kept_cells.end()) continue;
          for (int k : it->second)
            if ((kept_points[k] - p).squaredNorm() < d2) {
              blocked = true;
              break;
            }
        }
    if (blocked) continue;
    kept_cells[key(c)].push_back(static_cast<int>(kept_points.size()));
    kept_points.push_back(p);
    kept_source.push_back(i);
  }
  // Deterministic output order: by source index.
  std::sort(kept_source.begin(), kept_source.end());
  std::vector<int> found;
  for (int i : kept_source) {
    const Eigen::Vector3f& n0 = usable_normals[i];
    all.radiusSearch(usable_points[i], d, found);
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int j : found)
      sum += usable_normals[j].dot(n0) >= 0.f ? usable_normals[j] : -usable_normals[j];
    out.points.push_back(usable_points[i]);
    out.normals.push_back(sum.squaredNorm() > 1e-12f ? Eigen::Vector3f(sum.normalized()) : n0);
    out.triangles.push_back(-1);
  }
  return out;
}

Eigen::Vector3f estimateViewDirection(const std::vector<Eigen::Vector3f>& points,
                                      const std::vector<Eigen::Vector3f>& normals) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  std::size_t n = 0;
  const std::size_t count = std::min(points.size(), normals.size());
  for (std::size_t i = 0; i < count; ++i) {
    if (!points[i].allFinite() || !normals[i].allFinite() || normals[i].squaredNorm() < 1e-12f)
      continue;
    const Eigen::Vector3d u = normals[i].cast<double>().normalized();
    scatter += u * u.transpose();
    ++n;
  }
  if (n < 3) return Eigen::Vector3f::Zero();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3f axis = eig.eigenvectors().col(2).cast<float>();
  // Sense: a scan sees the outside of things, and outward normals of a surface spread apart
  // (a convex surface's normal field is monotone: (n_i - n_j) . (p_i - p_j) >= 0). Summed over
  // neighbour pairs of a subsample, with the normals turned to the axis' side.
  std::vector<Eigen::Vector3f> usable_points, sided;
  for (std::size_t i = 0; i < count; ++i) {
    if (!points[i].allFinite() || !normals[i].allFinite() || normals[i].squaredNorm() < 1e-12f)
      continue;
    const Eigen::Vector3f u = normals[i].normalized();
    usable_points.push_back(points[i]);
    sided.push_back(u.dot(axis) < 0.f ? Eigen::Vector3f(-u) : u);
  }
  const float radius = 4.f * medianNeighborSpacing(usable_points, 2000);
  double spread = 0.0;
  if (radius > 0.f && std::isfinite(radius)) {
    const PointGrid grid(usable_points, radius);
    const std::size_t stride = std::max<std::size_t>(1, usable_points.size() / 4000);
    std::vector<int> near;
    for (std::size_t i = 0; i < usable_points.size(); i += stride) {
      grid.radiusSearch(usable_points[i], radius, near);
      for (int j : near)
        spread += (sided[i] - sided[static_cast<std::size_t>(j)])
                      .dot(usable_points[i] - usable_points[static_cast<std::size_t>(j)]);
    }
  }
  return spread >= 0.0 ? axis : Eigen::Vector3f(-axis);
}

std::vector<int> sceneImageIndices(std::size_t scene_size, const PipelineParams& params,
                                   const ExecutionContext& ctx) {
  std::vector<int> indices = seededPermutation(scene_size, ctx.seed ^ 0x5CE4Eull);
  const auto keep = static_cast<std::size_t>(
      std::ceil(params.scene_image_fraction * static_cast<double>(scene_size)));
  indices.resize(std::min(scene_size, std::max<std::size_t>(keep, scene_size > 0 ? 1 : 0)));
  std::sort(indices.begin(), indices.end());
  return indices;
}

namespace {

// Checks of comparisonImages()' shape parameters; empty when usable.
std::string comparisonShapeError(int width, int coarse_level, float max_planar_fraction) {
  if (!isPowerOfTwo(width))
    return "image width must be a power of two, got " + std::to_string(width);
  if (coarse_level < 0 || (coarse_level > 0 && (coarse_level >= 30 || (width >> coarse_level) < 2)))
    return "coarse_level must leave at least a 2x2 image, got " + std::to_string(coarse_level);
  if (!(max_planar_fraction > 0.f && max_planar_fraction <= 1.f))
    return "max_planar_fraction must be in (0, 1], got " + std::to_string(max_planar_fraction);
  return {};
}

// One stored descriptor to its comparison rows: the plain image into `fine` (width² values)
// and, when coarse_level > 0, its level-coarse_level block means into `coarse`. `scratch`
// holds width² floats. False when the descriptor is skipped (see comparisonImages()).
bool comparisonImage(const float* d, int w, bool mrr, int coarse_level, float max_planar_fraction,
                     float* fine, float* coarse, float* scratch) {
  const std::size_t bins = static_cast<std::size_t>(w) * w;
  if (!std::all_of(d, d + bins, [](float v) { return std::isfinite(v); })) return false;
  std::copy(d, d + bins, fine);
  std::copy(d, d + bins, scratch);
  if (mrr)
    haarInverse2D(fine, w);
  else
    haarForward2D(scratch, w);
  // The inverse transform leaves round-off where the image is empty; the similarity's overlap
  // mask needs exact zeros there. Round-off is relative to the image's scale (raw weight sums
  // reach the hundreds).
  const float cut = 1e-5f * *std::max_element(fine, fine + bins);
  const int mid = w / 2;
  double total = 0.0, flat = 0.0;
  for (std::size_t b = 0; b < bins; ++b) {
    if (fine[b] <= cut) fine[b] = 0.f;
    total += fine[b];
    const int row = static_cast<int>(b) / w;
    if (row >= mid - 1 && row <= mid + 1) flat += fine[b];
  }
  if (!(total > 0.0)) return false;
  if (max_planar_fraction < 1.f && flat > max_planar_fraction * total) return false;
  if (coarse_level > 0) {
    const int coarse_bins = (w >> coarse_level) * (w >> coarse_level);
    reconstructLevel(scratch, w, coarse_level, coarse);
    const float coarse_cut = 1e-5f * *std::max_element(coarse, coarse + coarse_bins);
    for (int k = 0; k < coarse_bins; ++k)
      if (coarse[k] <= coarse_cut) coarse[k] = 0.f;
  }
  return true;
}

// Buffers of appendComparisonImages(), reused from block to block (fresh ones would cost a
// page fault per 4 KiB of every block).
struct ComparisonScratch {
  std::vector<float> fine, coarse;
  std::vector<std::uint8_t> keep;
};

// Comparison rows of a block of descriptors, appended to `kept_fine` / `kept_coarse` with
// their indices (`first` + position) to `rows`, in order. Parallel over the descriptors.
void appendComparisonImages(const float* descriptors, std::size_t count, std::size_t first, int w,
                            bool mrr, int coarse_level, float max_planar_fraction, int num_threads,
                            std::vector<float>& kept_fine, std::vector<float>& kept_coarse,
                            std::vector<int>& rows, ComparisonScratch& scratch_buffers) {
  const std::size_t bins = static_cast<std::size_t>(w) * w;
  const std::size_t coarse_bins =
      coarse_level > 0 ? static_cast<std::size_t>(w >> coarse_level) * (w >> coarse_level) : 0;
  std::vector<float>& fine = scratch_buffers.fine;
  std::vector<float>& coarse = scratch_buffers.coarse;
  std::vector<std::uint8_t>& keep = scratch_buffers.keep;
  if (fine.size() < count * bins) fine.resize(count * bins);
  if (coarse.size() < count * coarse_bins) coarse.resize(count * coarse_bins);
  if (keep.size() < count) keep.resize(count);
  const auto n = static_cast<std::int64_t>(count);
#pragma omp parallel num_threads(num_threads > 0 ? num_threads : omp_get_max_threads())
  {
    std::vector<float> scratch(bins);
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      keep[k] =
          comparisonImage(descriptors + k * bins, w, mrr, coarse_level, max_planar_fraction,
                          fine.data() + k * bins, coarse.data() + k * coarse_bins, scratch.data())
              ? 1
              : 0;
    }
  }
  for (std::size_t k = 0; k < count; ++k) {
    if (!keep[k]) continue;
    rows.push_back(static_cast<int>(first + k));
    kept_fine.insert(kept_fine.end(), fine.begin() + static_cast<std::ptrdiff_t>(k * bins),
                     fine.begin() + static_cast<std::ptrdiff_t>((k + 1) * bins));
    kept_coarse.insert(kept_coarse.end(),
                       coarse.begin() + static_cast<std::ptrdiff_t>(k * coarse_bins),
                       coarse.begin() + static_cast<std::ptrdiff_t>((k + 1) * coarse_bins));
  }
}

// The kept rows as matrices (coarse_level 0: one zero column).
void toComparisonMatrices(const std::vector<float>& kept_fine,
                          const std::vector<float>& kept_coarse, std::size_t kept, int w,
                          int coarse_level, ImageMatrix& fine, ImageMatrix& coarse) {
  const auto n = static_cast<Eigen::Index>(kept);
  fine = Eigen::Map<const ImageMatrix>(kept_fine.data(), n, static_cast<Eigen::Index>(w) * w);
  if (coarse_level > 0)
    coarse = Eigen::Map<const ImageMatrix>(
        kept_coarse.data(), n, static_cast<Eigen::Index>(w >> coarse_level) * (w >> coarse_level));
  else
    coarse = ImageMatrix::Zero(n, 1);
}

}  // namespace

bool comparisonImages(const float* descriptors, std::size_t count, int width, bool mrr,
                      int coarse_level, float max_planar_fraction, ImageMatrix& fine,
                      ImageMatrix& coarse, std::vector<int>& rows, std::string* error,
                      int num_threads) {
  const std::string why = comparisonShapeError(width, coarse_level, max_planar_fraction);
  if (!why.empty()) {
    if (error) *error = why;
    return false;
  }
  if (num_threads < 0 || num_threads > kMaxThreads) {
    if (error)
      *error = "num_threads must be in [0, " + std::to_string(kMaxThreads) + "], got " +
               std::to_string(num_threads);
    return false;
  }
  std::vector<float> kept_fine, kept_coarse;
  rows.clear();
  ComparisonScratch scratch;
  appendComparisonImages(descriptors, count, 0, width, mrr, coarse_level, max_planar_fraction,
                         num_threads, kept_fine, kept_coarse, rows, scratch);
  toComparisonMatrices(kept_fine, kept_coarse, rows.size(), width, coarse_level, fine, coarse);
  return true;
}

bool computeSampleImages(const OrientedPoints& samples, const std::vector<int>& indices,
                         const PipelineParams& params, float d, ImageMatrix& fine,
                         ImageMatrix& coarse, std::vector<int>& kept, std::string* error,
                         const ExecutionContext& ctx) {
  SpinImageParams sp;
  sp.layout = SpinImageLayout::kJohnson;
  sp.image_width = params.image_width;
  sp.bin_size = params.bin_size_factor * d;
  sp.support_angle_deg = params.support_angle_deg;
  sp.min_support_points = params.min_support_points;
  sp.store_mrr = true;
  const std::string shape =
      comparisonShapeError(params.image_width, params.coarse_level, params.max_planar_fraction);
  if (!shape.empty()) {
    if (error) *error = shape;
    return false;
  }
  std::vector<Eigen::Vector3f> kp, kn;
  kp.reserve(indices.size());
  kn.reserve(indices.size());
  for (int i : indices) {
    kp.push_back(samples.points[i]);
    kn.push_back(samples.normals[i]);
  }
  // Streamed in blocks: a large scene's descriptors (2.6M x 256 floats on case 3) never exist
  // at once; each block is reduced to the images kept for comparison (most scene images are
  // flat and dropped) before the next is computed.
  std::vector<float> kept_fine, kept_coarse;
  kept.clear();
  ComparisonScratch scratch;
  SpinImageBatchOptions options;
  options.block_size = 1 << 15;
  // Flat supports are skipped before their image is built (most scene samples of a large scan
  // lie on floors and walls); comparisonImage() decides the ones near the fraction.
  options.skip_flat_fraction = params.max_planar_fraction;
  options.on_block = [&](std::size_t first, std::size_t count, const float* descriptors,
                         const std::uint8_t*) {
    // Invalid descriptors are NaN rows, which the comparison images skip.
    appendComparisonImages(descriptors, count, first, params.image_width, true, params.coarse_level,
                           params.max_planar_fraction, ctx.num_threads, kept_fine, kept_coarse,
                           kept, scratch);
    return true;
  };
  SpinImageBatchResult r =
      computeSpinImages(samples.points, samples.normals, kp, kn, sp, options, ctx);
  if (!r.ok) {
    if (error)
      *error =
          r.error == cancelledReason()
              ? r.error
              : "bin_size = bin_size_factor x d = " + std::to_string(sp.bin_size) + ": " + r.error;
    return false;
  }
  toComparisonMatrices(kept_fine, kept_coarse, kept.size(), params.image_width, params.coarse_level,
                       fine, coarse);
  for (int& k : kept) k = indices[static_cast<std::size_t>(k)];
  return true;
}

std::vector<int> planarFilterCandidates(const TriangleMesh& scene_mesh,
                                        const SurfaceSamples& scene_samples,
                                        const TriangleMesh& model_mesh, double* removed_fraction,
                                        std::string* note, int num_threads,
                                        int averaging_iterations) {
  PlanarRegionParams prp;
  ExecutionContext threads;
  threads.num_threads = num_threads;
  // §4.2 before §4.5: scan noise would split every plane into one-vertex clusters.
  TriangleMesh averaged = scene_mesh;
  if (!averaged.hasNormals()) averaged.computeVertexNormals();
  NormalAveragingParams na;
  na.iterations = averaging_iterations;
  averaged.setNormals(averageNormals(averaged, na, num_threads).normals);
  const PlanarFilterResult f =
      planarRegionFilter(averaged, scene_samples.triangles, model_mesh, prp, threads);
  if (removed_fraction) *removed_fraction = f.filtered ? f.removed_fraction() : 0.0;
  if (note) *note = f.filtered ? std::string() : f.reason;
  if (!f.ok || !f.filtered) {
    std::vector<int> all(scene_samples.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return all;
  }
  return f.kept;
}

PipelineResult recognizeSamples(SurfaceSamples model, SurfaceSamples scene, float d,
                                const PipelineParams& params, const ExecutionContext& ctx,
                                const std::vector<int>* scene_image_candidates) {
  PipelineResult result;
  result.sampling_interval = d;
  auto stop = [&](const std::string& reason, bool cancelled) {
    result.ok = false;
    result.cancelled = cancelled;
    result.reason = reason;
    result.model_samples = std::move(model);
    result.scene_samples = std::move(scene);
    return std::move(result);
  };
  if (!(d > 0.f) || !std::isfinite(d))
    return stop("sampling interval must be finite and > 0", false);
  // The stages of stages.h on samples given: d as given, the guards of resolveParameters().
  PipelineParams p = params;
  p.sampling_interval = d;
  const SurfaceRef model_ref{nullptr, &model.points, &model.normals};
  const SurfaceRef scene_ref{nullptr, &scene.points, &scene.normals};
  const ResolvedParameters resolved =
      resolveParameters(model_ref, scene_ref, model.points, scene.points, p, ctx);
  if (!resolved.ok) return stop(resolved.reason, false);
  if (ctx.cancelled()) return stop(cancelledReason(), true);
  result.ok = true;
  ctx.report("spin images", 0.0);
  const auto t0 = Clock::now();
  PreparedModel prepared;
  prepared.d = d;
  prepared.levels.emplace_back();
  prepared.levels[0].samples = std::move(model);
  PreparedScene prepared_scene;
  prepared_scene.d = d;
  prepared_scene.samples = std::move(scene);
  if (scene_image_candidates) {
    prepared_scene.planar_filter_run = true;
    prepared_scene.candidates = *scene_image_candidates;
  }
  std::string why;
  const bool images = ensureModelLevel(prepared, 0, true, resolved.pipeline, ctx, &why) &&
                      buildSceneImages(prepared_scene, resolved.pipeline, ctx, &why);
  if (!images) {
    model = std::move(prepared.levels[0].samples);
    scene = std::move(prepared_scene.samples);
    if (ctx.cancelled()) return stop(cancelledReason(), true);
    return stop("spin images: " + why, false);
  }
  result.model_images = prepared.levels[0].image_points.size();
  result.scene_images = prepared_scene.image_points.size();
  result.timings.push_back({"spin images", secondsSince(t0)});
  ctx.report("spin images", 1.0);
  ctx.report("matching", 0.0);
  result.recognition = matchModel(prepared.levels[0], prepared_scene, resolved.pipeline, ctx);
  result.timings.push_back({"correspondences", result.recognition.seconds_correspondences});
  result.timings.push_back({"grouping", result.recognition.seconds_grouping});
  result.timings.push_back({"verification", result.recognition.seconds_verification});
  ctx.report("matching", 1.0);
  result.reason = result.recognition.reason;
  if (result.recognition.cancelled || result.recognition.out_of_memory_budget) {
    result.ok = false;
    result.cancelled = result.recognition.cancelled;
  }
  result.model_samples = std::move(prepared.levels[0].samples);
  result.scene_samples = std::move(prepared_scene.samples);
  return result;
}

}  // namespace pcl_spinrec
