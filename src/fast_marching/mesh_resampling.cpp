#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/core/resource_guard.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <string>

#include "fast_marcher.h"
#include "iso_line_sampler.h"

namespace pcl_spinrec {
namespace {

// Area-weighted vertex normals without copying the mesh (O(V) extra memory).
std::vector<Eigen::Vector3f> vertexNormalsOf(const TriangleMesh& mesh) {
  if (mesh.hasNormals()) return mesh.normals();
  std::vector<Eigen::Vector3f> normals(mesh.numVertices(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& tri : mesh.triangles()) {
    const Eigen::Vector3f& p0 = mesh.vertices()[tri[0]];
    const Eigen::Vector3f area_normal =
        (mesh.vertices()[tri[1]] - p0).cross(mesh.vertices()[tri[2]] - p0);
    for (int k = 0; k < 3; ++k) normals[tri[k]] += area_normal;
  }
  for (Eigen::Vector3f& n : normals) {
    const float len = n.norm();
    n = len > 0.f ? Eigen::Vector3f(n / len)
                  : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  }
  return normals;
}

// Maps every vertex to the lowest-index vertex with bit-identical coordinates. Returns the
// number of vertices that were redirected.
std::size_t weldMap(const std::vector<Eigen::Vector3f>& vertices,
                    std::vector<int>& representative) {
  std::vector<int> order(vertices.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    const Eigen::Vector3f& p = vertices[a];
    const Eigen::Vector3f& q = vertices[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  representative.resize(vertices.size());
  std::size_t welded = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const bool same = i > 0 && vertices[order[i]] == vertices[order[i - 1]];
    representative[order[i]] = same ? representative[order[i - 1]] : order[i];
    if (same) ++welded;
  }
  return welded;
}

// Extra samples for components that are smaller than d: greedy farthest points (Euclidean)
// among the component's vertices, after the ones already taken.
void addFarthestVertices(const TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& normals,
                         const std::vector<int>& tris, const std::vector<std::uint8_t>& usable,
                         std::size_t wanted, detail::ComponentSamples& out) {
  std::vector<int> verts;
  std::vector<int> vert_tri;
  for (int t : tris) {
    if (!usable[t]) continue;
    for (int k = 0; k < 3; ++k) verts.push_back(mesh.triangles()[t][k]);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::vector<float> gap(verts.size(), std::numeric_limits<float>::infinity());
  auto refresh = [&](const Eigen::Vector3f& p) {
    for (std::size_t i = 0; i < verts.size(); ++i)
      gap[i] = std::min(gap[i], (mesh.vertices()[verts[i]] - p).norm());
  };
  for (const Eigen::Vector3f& p : out.points) refresh(p);
  while (out.points.size() < wanted) {
    const auto best = std::max_element(gap.begin(), gap.end());
    if (best == gap.end() || !(*best > 0.f)) break;
    const int v = verts[static_cast<std::size_t>(best - gap.begin())];
    int tri = -1;
    for (int t : mesh.vertexTriangles(v))
      if (usable[t]) tri = tri < 0 ? t : std::min(tri, t);
    out.points.push_back(mesh.vertices()[v]);
    out.normals.push_back(detail::interpolateNormal(mesh, normals, tri, mesh.vertices()[v]));
    out.triangles.push_back(tri);
    refresh(mesh.vertices()[v]);
  }
}

// Iso-lines per component (geodesic extent / d) beyond which resampleMesh() refuses: level
// indices stay far inside the integer range, and no real surface needs 2^31 lines (10 km at
// 5 um).
constexpr double kMaxIsoLines = 2147483648.0;

}  // namespace

bool ResampleParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!std::isfinite(sampling_interval) || !(sampling_interval > 0.f))
    return fail("sampling_interval must be finite and > 0 (got " +
                std::to_string(sampling_interval) + ")");
  if (min_samples_per_component < 0)
    return fail("min_samples_per_component must be >= 0 (got " +
                std::to_string(min_samples_per_component) + ")");
  return true;
}

namespace {

/// The resampling's buffers against the memory budget: one sample per d^2 of surface, ~100
/// bytes each with the per-component buffers and the merged output.
bool resamplingFitsBudget(const TriangleMesh& input, double d, const ExecutionContext& ctx,
                          std::string* error) {
  const double area = input.totalArea();
  const double samples = area / (d * d) + static_cast<double>(input.numComponents());
  char detail[160];
  std::snprintf(detail, sizeof detail, "%.3g samples: %.4g units^2 at sampling_interval d = %g",
                samples, area, d);
  return checkMemoryBudget("fast-marching resampling", 100.0 * samples, detail,
                           ctx.max_memory_bytes, error);
}

/// STL-style soups: exact duplicates welded so a surface is one component (triangle indices are
/// kept, so samples still name triangles of the input mesh). Null when nothing was welded.
std::unique_ptr<TriangleMesh> weldedCopy(const TriangleMesh& input, std::size_t& welded_vertices) {
  std::vector<int> representative;
  welded_vertices = weldMap(input.vertices(), representative);
  if (welded_vertices == 0) return nullptr;
  std::vector<Eigen::Vector3i> tris = input.triangles();
  for (Eigen::Vector3i& tri : tris)
    for (int k = 0; k < 3; ++k) tri[k] = representative[tri[k]];
  auto welded = std::make_unique<TriangleMesh>(input.vertices(), std::move(tris));
  if (input.hasNormals()) welded->setNormals(input.normals());
  return welded;
}

/// 1 for each triangle that is not degenerate; counts the degenerate triangles and the vertices
/// of no triangle into `result`.
std::vector<std::uint8_t> usableTriangles(const TriangleMesh& mesh, ResampleResult& result) {
  const int num_t = static_cast<int>(mesh.numTriangles());
  std::vector<std::uint8_t> usable(num_t, 0);
  std::vector<std::uint8_t> used_vertex(mesh.numVertices(), 0);
  for (int t = 0; t < num_t; ++t) {
    usable[t] = detail::isDegenerateTriangle(mesh, t) ? 0 : 1;
    if (!usable[t]) ++result.skipped_degenerate;
    for (int k = 0; k < 3; ++k) used_vertex[mesh.triangles()[t][k]] = 1;
  }
  result.isolated_vertices =
      static_cast<std::size_t>(std::count(used_vertex.begin(), used_vertex.end(), std::uint8_t{0}));
  return usable;
}

/// The components to march: triangles bucketed by component, each one's source (the lowest
/// vertex of a usable triangle), and the order (largest first, so one big component does not
/// start last on a busy thread).
struct ComponentPlan {
  std::vector<std::vector<int>> triangles;
  std::vector<int> source;
  std::vector<int> order;
};

ComponentPlan planComponents(const TriangleMesh& mesh, const std::vector<std::uint8_t>& usable,
                             std::size_t& skipped_components) {
  const int num_c = mesh.numComponents();
  ComponentPlan plan;
  plan.triangles.resize(num_c);
  plan.source.assign(num_c, std::numeric_limits<int>::max());
  for (int t = 0; t < static_cast<int>(mesh.numTriangles()); ++t) {
    const int c = mesh.triangleComponents()[t];
    plan.triangles[c].push_back(t);
    if (usable[t]) plan.source[c] = std::min(plan.source[c], mesh.triangles()[t].minCoeff());
  }
  for (int c = 0; c < num_c; ++c) {
    if (plan.source[c] != std::numeric_limits<int>::max())
      plan.order.push_back(c);
    else if (!plan.triangles[c].empty())
      ++skipped_components;
  }
  std::stable_sort(plan.order.begin(), plan.order.end(), [&](int a, int b) {
    return plan.triangles[a].size() > plan.triangles[b].size();
  });
  return plan;
}

/// The components' samples concatenated in component order into `result` (and the buffers
/// released), with the per-component counts.
void mergeComponentSamples(const ComponentPlan& plan, const std::vector<double>& extent, double d,
                           std::vector<detail::ComponentSamples>& samples, ResampleResult& result) {
  std::size_t total = 0;
  for (const auto& s : samples) total += s.points.size();
  result.points.reserve(total);
  result.normals.reserve(total);
  result.triangles.reserve(total);
  for (int c : plan.order) {
    ++result.components_processed;
    if (extent[c] < d) ++result.components_below_interval;
    result.max_geodesic_extent = std::max(result.max_geodesic_extent, extent[c]);
  }
  for (detail::ComponentSamples& s : samples) {
    result.points.insert(result.points.end(), s.points.begin(), s.points.end());
    result.normals.insert(result.normals.end(), s.normals.begin(), s.normals.end());
    result.triangles.insert(result.triangles.end(), s.triangles.begin(), s.triangles.end());
    result.iso_lines += s.iso_lines;
    s = detail::ComponentSamples();
  }
}

}  // namespace

ResampleResult resampleMesh(const TriangleMesh& input, const ResampleParams& params,
                            const ExecutionContext& ctx) {
  ResampleResult result;
  if (!params.validate(&result.error) || !ctx.validate(&result.error)) return result;
  if (!resamplingFitsBudget(input, params.sampling_interval, ctx, &result.error)) return result;
  result.ok = true;
  if (input.empty()) {
    result.isolated_vertices = input.numVertices();
    result.warnings.push_back("mesh has no triangles; nothing to sample");
    return result;
  }
  std::unique_ptr<TriangleMesh> welded;
  if (params.weld_coincident_vertices && input.numComponents() > 1)
    welded = weldedCopy(input, result.welded_vertices);
  const TriangleMesh& mesh = welded ? *welded : input;
  const std::vector<Eigen::Vector3f> normals = vertexNormalsOf(mesh);
  const int num_t = static_cast<int>(mesh.numTriangles());

  const std::vector<std::uint8_t> usable = usableTriangles(mesh, result);
  const ComponentPlan plan = planComponents(mesh, usable, result.skipped_components);
  const auto& comp_tris = plan.triangles;
  const auto& source = plan.source;
  const auto& order = plan.order;
  const int num_c = mesh.numComponents();

  FastMarchingParams fm;
  fm.unfold_obtuse = params.unfold_obtuse;
  detail::MarchState state(mesh.numVertices());
  std::vector<std::int64_t> visit_base(num_t, 0);
  std::vector<detail::ComponentSamples> samples(num_c);
  std::vector<double> extent(num_c, 0.0);
  const double d = params.sampling_interval;
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();

#pragma omp parallel num_threads(threads)
  {
    detail::FastMarcher marcher(mesh, fm, state);
    detail::IsoLineSampler sampler(mesh, state.times, normals, usable, d, visit_base);
#pragma omp for schedule(dynamic, 1)
    for (std::size_t i = 0; i < order.size(); ++i) {
      const int c = order[i];
      detail::ComponentSamples& out = samples[c];
      marcher.run({source[c]});
      for (int t : comp_tris[c])
        for (int k = 0; k < 3; ++k)
          extent[c] = std::max(extent[c], state.times[mesh.triangles()[t][k]]);
      if (extent[c] / d > kMaxIsoLines) continue;  // refused below, nothing allocated for it
      const bool below = extent[c] < d;
      if (params.min_samples_per_component == 0 && below) continue;
      // Level n = 0 is the source itself; the first iso-line is then d away from it.
      const int v = source[c];
      int tri = -1;
      for (int t : mesh.vertexTriangles(v))
        if (usable[t]) tri = tri < 0 ? t : std::min(tri, t);
      out.points.push_back(mesh.vertices()[v]);
      out.normals.push_back(detail::interpolateNormal(mesh, normals, tri, mesh.vertices()[v]));
      out.triangles.push_back(tri);
      sampler.sample(comp_tris[c], out);
      const auto wanted = static_cast<std::size_t>(params.min_samples_per_component);
      if (out.points.size() < wanted)
        addFarthestVertices(mesh, normals, comp_tris[c], usable, wanted, out);
    }
  }

  for (int c : order) {
    if (!(extent[c] / d > kMaxIsoLines)) continue;
    ResampleResult refused;
    refused.error = "component " + std::to_string(c) + " has a geodesic extent of " +
                    std::to_string(extent[c]) + " (input units), " + std::to_string(extent[c] / d) +
                    " times sampling_interval d = " + std::to_string(d) +
                    ": more iso-lines than the resampler traces (" + std::to_string(kMaxIsoLines) +
                    "). Increase sampling_interval, or check the mesh's units and coordinates";
    return refused;
  }
  mergeComponentSamples(plan, extent, d, samples, result);
  if (result.components_below_interval > 0) {
    result.warnings.push_back(std::to_string(result.components_below_interval) +
                              " component(s) are smaller than the sampling interval d = " +
                              std::to_string(d) + "; each yields min_samples_per_component = " +
                              std::to_string(params.min_samples_per_component) + " sample(s)");
  }
  return result;
}

}  // namespace pcl_spinrec
