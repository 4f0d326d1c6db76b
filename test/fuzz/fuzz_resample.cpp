// Uniform resampling (paper §4.3) of arbitrary small meshes: coincident and non-finite vertices,
// repeated indices, duplicate and zero-area triangles, non-manifold fans, and hostile parameters.
// Byte 0 bit 0 picks the path: a TriangleMesh built directly from in-range indices (nothing
// cleaned), or any indices (out-of-range ones included) cleaned by cleanTriangleSoup() as the
// loaders and FastMarchingResampler::setInputMesh(PolygonMesh) do. Links only the PCL-free core
// (FastMarchingResampler is a thin pcl::Filter over resampleMesh()).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "fuzz_util.h"
#include "pcl_spinrec/core/mesh_resampling.h"

namespace {

// d relative to the mesh size, so the expected sample count (area / d^2) stays small enough
// for thousands of runs per second; or a hostile value (0, negative, NaN, Inf, huge).
float samplingInterval(FuzzedDataProvider& in, const std::vector<Eigen::Vector3f>& vertices) {
  // In double: float extents near 3e38 would overflow to Inf and lose the scale.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& v : vertices)
    if (v.allFinite()) lo = lo.cwiseMin(v.cast<double>()), hi = hi.cwiseMax(v.cast<double>());
  const double extent = (hi - lo).allFinite() && (hi - lo).norm() > 0.0 ? (hi - lo).norm() : 1.0;
  const std::uint8_t mode = in.ConsumeIntegral<std::uint8_t>();
  switch (mode % 12) {
    case 0:
      return 0.f;
    case 1:
      return -1.f;
    case 2:
      return std::nanf("");
    case 3:
      return INFINITY;
    case 4:
      return 1e30f;
    default: {
      const double d = extent * in.ConsumeFloatingPointInRange<double>(1.0 / 16.0, 2.0);
      return static_cast<float>(std::min(d, 3.0e38));
    }
  }
}

void checkSamples(const pcl_spinrec::ResampleResult& r, std::size_t num_triangles) {
  if (!r.ok) {
    if (r.error.empty() || !r.points.empty()) __builtin_trap();
    return;
  }
  if (r.normals.size() != r.points.size() || r.triangles.size() != r.points.size())
    __builtin_trap();
  for (int t : r.triangles)
    if (t < 0 || static_cast<std::size_t>(t) >= num_triangles) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const std::uint8_t flags = in.ConsumeIntegral<std::uint8_t>();
  const bool clean = flags & 1;
  const int num_vertices = in.ConsumeIntegralInRange<int>(1, 16);
  std::vector<Eigen::Vector3f> vertices(num_vertices);
  for (auto& v : vertices) v = pcl_spinrec::fuzz::point(in, 0.25f);
  const int num_triangles = in.ConsumeIntegralInRange<int>(0, 32);

  pcl_spinrec::ResampleParams params;
  params.min_samples_per_component = in.ConsumeIntegralInRange<int>(-2, 4);
  params.unfold_obtuse = flags & 2;
  params.weld_coincident_vertices = flags & 4;
  pcl_spinrec::ExecutionContext ctx;
  ctx.num_threads = in.ConsumeIntegralInRange<int>(-1, 2);

  if (!clean) {
    std::vector<Eigen::Vector3i> triangles(num_triangles);
    for (auto& t : triangles)
      for (int k = 0; k < 3; ++k) t[k] = in.ConsumeIntegralInRange<int>(0, num_vertices - 1);
    params.sampling_interval = samplingInterval(in, vertices);
    const pcl_spinrec::TriangleMesh mesh(vertices, triangles);
    checkSamples(pcl_spinrec::resampleMesh(mesh, params, ctx), triangles.size());
    return 0;
  }

  // Any indices, out-of-range ones included, through the cleaning every loader uses.
  std::vector<Eigen::Vector3i> triangles(num_triangles);
  for (auto& t : triangles)
    for (int k = 0; k < 3; ++k) t[k] = in.ConsumeIntegralInRange<int>(-1, num_vertices + 1);
  if (flags & 8) {
    const float tolerance = in.ConsumeFloatingPointInRange<float>(0.f, 0.5f);
    pcl_spinrec::mergeCoincidentVertices(vertices, triangles, tolerance);
  }
  pcl_spinrec::cleanTriangleSoup(vertices, triangles);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= vertices.size()) __builtin_trap();
  params.sampling_interval = samplingInterval(in, vertices);
  pcl_spinrec::TriangleMesh mesh(vertices, triangles);
  if (flags & 16) mesh.computeVertexNormals();
  checkSamples(pcl_spinrec::resampleMesh(mesh, params, ctx), triangles.size());
  return 0;
}
