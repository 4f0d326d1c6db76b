#include "pcl_spinrec/simulation/scan_simulator.h"

#include <embree3/rtcore.h>
#include <omp.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "pcl_spinrec/simulation/counter_rng.h"

namespace pcl_spinrec {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Counter streams of one ray (counter_rng.h): each normal draw uses two consecutive streams.
constexpr std::uint32_t kJitterAzimuth = 0, kJitterElevation = 2, kRangeNoise = 4, kDropout = 6;

struct Instance {
  std::vector<Eigen::Vector3f> vertices;  // scene frame
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3f> face_normals;  // scene frame, outward
  Eigen::Vector3f lo, hi;
  bool track_visibility = true;
};

void attachMesh(RTCDevice device, RTCScene scene, const Instance& inst, unsigned id) {
  if (inst.triangles.empty()) return;
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), inst.vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            inst.triangles.size()));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    return;
  }
  for (std::size_t v = 0; v < inst.vertices.size(); ++v)
    for (int c = 0; c < 3; ++c) vb[3 * v + c] = inst.vertices[v][c];
  for (std::size_t t = 0; t < inst.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ib[3 * t + c] = static_cast<unsigned>(inst.triangles[t][c]);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, id);
  rtcReleaseGeometry(geom);
}

/// Embree's device configuration. Embree picks its intersection kernels (SSE, AVX2, AVX-512)
/// and BVH layout by the CPU it runs on unless the configuration names an ISA, and the kernels
/// round differently: the same scene gave scan vertices up to 5e-7 m apart under AVX-512 and
/// SSE4.2, which moved the resampled samples and, on the demo, decided whether a carton was
/// found. SSE4.2 is on every x86-64 CPU of the last 15 years, so the simulator is the same on
/// all of them. Its BVH is built by one thread, so that it does not depend on the core count
/// either. PCL_SPINREC_EMBREE_MAX_ISA (sse2, sse4.2, avx, avx2, avx512) caps the ISA as a CPU
/// without the faster ones would (the test of this choice sets it).
std::string embreeConfig() {
  std::string config = "isa=sse4.2,threads=1";
  if (const char* cap = std::getenv("PCL_SPINREC_EMBREE_MAX_ISA"))
    if (*cap) config += std::string(",max_isa=") + cap;
  return config;
}

void recordError(void* user, RTCError, const char* message) {
  auto* last = static_cast<std::string*>(user);
  *last = message ? message : "unknown Embree error";
}

// Precomputed trigonometry of the grid and the ray of one cell with its pointing jitter.
struct RayGrid {
  std::vector<double> cos_az, sin_az, cos_el, sin_el;
  Eigen::Matrix3d R_scene_scanner;
  double jitter = 0.0;
  std::uint64_t seed = 0;
  int width = 0;

  explicit RayGrid(const ScannerParams& p) : width(p.width()) {
    for (int c = 0; c < p.width(); ++c) {
      const double az = (p.azimuth_min_deg + (c + 0.5) * p.azimuth_step_deg) * kDegToRad;
      cos_az.push_back(std::cos(az));
      sin_az.push_back(std::sin(az));
    }
    for (int r = 0; r < p.height(); ++r) {
      const double el = (p.elevation_max_deg - (r + 0.5) * p.elevation_step_deg) * kDegToRad;
      cos_el.push_back(std::cos(el));
      sin_el.push_back(std::sin(el));
    }
    R_scene_scanner = p.T_scene_scanner.topLeftCorner<3, 3>().cast<double>();
    jitter = p.angular_jitter;
    seed = p.seed;
  }
  // Scanner-frame direction of cell (col, row) before jitter.
  Eigen::Vector3d nominal(int col, int row) const {
    return {cos_el[row] * cos_az[col], cos_el[row] * sin_az[col], sin_el[row]};
  }
  // Scene-frame unit direction of the beam actually fired in cell (col, row).
  Eigen::Vector3d fired(int col, int row) const {
    Eigen::Vector3d d = nominal(col, row);
    if (jitter > 0.0) {
      const std::uint64_t k = static_cast<std::uint64_t>(row) * width + col;
      const double ja = jitter * counterNormal(seed, k, kJitterAzimuth);
      const double je = jitter * counterNormal(seed, k, kJitterElevation);
      const Eigen::Vector3d e_az(-sin_az[col], cos_az[col], 0.0);
      const Eigen::Vector3d e_el(-sin_el[row] * cos_az[col], -sin_el[row] * sin_az[col],
                                 cos_el[row]);
      d = (d + ja * e_az + je * e_el).normalized();
    }
    return R_scene_scanner * d;
  }
};

enum class RayOutcome { kMiss, kOutOfRange, kGrazing, kReturn };

struct RayResult {
  RayOutcome outcome = RayOutcome::kMiss;
  unsigned label = 0;
  float true_range = 0.f;
  float range = 0.f;
  bool backface = false;
};

RayResult castRay(RTCScene scene, const std::vector<Instance>& instances, const ScannerParams& p,
                  const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, std::uint64_t cell) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(dir.x());
  rh.ray.dir_y = static_cast<float>(dir.y());
  rh.ray.dir_z = static_cast<float>(dir.z());
  rh.ray.tnear = 0.f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xffffffffu;
  rh.ray.flags = 0;
  rh.ray.time = 0.f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context, &rh);

  RayResult out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  const double t = rh.ray.tfar;
  // A hit closer than min_range still blocks the beam; the scanner just reports nothing.
  if (t < p.min_range || t > p.max_range) {
    out.outcome = RayOutcome::kOutOfRange;
    return out;
  }
  const unsigned label = rh.hit.geomID;
  const Eigen::Vector3d n = instances[label].face_normals[rh.hit.primID].cast<double>();
  const double cos_i = std::min(1.0, std::abs(n.dot(dir)));
  const double incidence = std::acos(cos_i);
  // Dropout probability rises linearly over [start, end] (weak returns at grazing incidence).
  const double start = p.grazing_dropout_start_deg * kDegToRad;
  const double end = p.grazing_dropout_end_deg * kDegToRad;
  const double p_drop = std::clamp((incidence - start) / (end - start), 0.0, 1.0);
  if (p_drop > 0.0 && counterUniform(p.seed, cell, kDropout) < p_drop) {
    out.outcome = RayOutcome::kGrazing;
    return out;
  }
  out.outcome = RayOutcome::kReturn;
  out.label = label;
  out.true_range = static_cast<float>(t);
  out.range =
      static_cast<float>(t + p.noiseSigma(t, incidence) * counterNormal(p.seed, cell, kRangeNoise));
  out.backface = n.dot(dir) > 0.0;
  return out;
}

}  // namespace

double InstanceScanStats::visibleFraction() const {
  if (!tracked || unoccluded_points == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(points) / static_cast<double>(unoccluded_points);
}

struct ScanSimulator::Impl {
  std::vector<Instance> instances;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<RTCScene> solo;  // one scene per tracked instance (nullptr otherwise)
  std::string last_error;
  std::function<void(double)> progress;  // scan()'s, for the duration of its scanRows()

  ~Impl() { release(); }
  void release() {
    for (RTCScene s : solo)
      if (s) rtcReleaseScene(s);
    solo.clear();
    if (scene) rtcReleaseScene(scene);
    scene = nullptr;
    if (device) rtcReleaseDevice(device);
    device = nullptr;
  }
  bool build(std::string* why) {
    if (scene) return true;
    const std::string config = embreeConfig();
    device = rtcNewDevice(config.c_str());
    if (!device) {
      if (why)
        *why = "Embree device creation failed (config '" + config +
               "': the simulator needs a CPU with SSE4.2)";
      return false;
    }
    rtcSetDeviceErrorFunction(device, recordError, &last_error);
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    for (std::size_t i = 0; i < instances.size(); ++i)
      attachMesh(device, scene, instances[i], static_cast<unsigned>(i));
    rtcCommitScene(scene);
    solo.assign(instances.size(), nullptr);
    for (std::size_t i = 0; i < instances.size(); ++i) {
      if (!instances[i].track_visibility) continue;
      solo[i] = rtcNewScene(device);
      attachMesh(device, solo[i], instances[i], static_cast<unsigned>(i));
      rtcCommitScene(solo[i]);
    }
    if (!last_error.empty()) {
      if (why) *why = "Embree: " + last_error;
      release();
      return false;
    }
    return true;
  }
};

ScanSimulator::ScanSimulator() : impl_(std::make_unique<Impl>()) {}
ScanSimulator::~ScanSimulator() = default;
ScanSimulator::ScanSimulator(ScanSimulator&&) noexcept = default;
ScanSimulator& ScanSimulator::operator=(ScanSimulator&&) noexcept = default;

int ScanSimulator::addInstance(const TriangleMesh& model, const Eigen::Matrix4f& T_scene_model,
                               bool track_visibility) {
  impl_->release();
  Instance inst;
  inst.track_visibility = track_visibility;
  const Eigen::Matrix3f R = T_scene_model.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T_scene_model.topRightCorner<3, 1>();
  inst.lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  inst.hi = -inst.lo;
  for (const auto& v : model.vertices()) {
    inst.vertices.push_back(R * v + t);
    inst.lo = inst.lo.cwiseMin(inst.vertices.back());
    inst.hi = inst.hi.cwiseMax(inst.vertices.back());
  }
  inst.triangles = model.triangles();
  for (const auto& tri : inst.triangles) {
    const Eigen::Vector3f n = (inst.vertices[tri[1]] - inst.vertices[tri[0]])
                                  .cross(inst.vertices[tri[2]] - inst.vertices[tri[0]]);
    inst.face_normals.push_back(n.norm() > 0.f ? Eigen::Vector3f(n.normalized())
                                               : Eigen::Vector3f::Zero());
  }
  impl_->instances.push_back(std::move(inst));
  return static_cast<int>(impl_->instances.size()) - 1;
}

std::size_t ScanSimulator::numInstances() const { return impl_->instances.size(); }

void ScanSimulator::instanceBounds(int label, Eigen::Vector3f& lo, Eigen::Vector3f& hi) const {
  if (label < 0 || static_cast<std::size_t>(label) >= impl_->instances.size()) {
    lo = hi = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    return;
  }
  lo = impl_->instances[label].lo;
  hi = impl_->instances[label].hi;
}

namespace {

/// Returns of the fired rays against instance `i` alone (its scene `solo`), restricted to the
/// cells inside the cone that bounds the instance's bounding sphere.
std::size_t unoccludedReturns(RTCScene solo, const std::vector<Instance>& instances, std::size_t i,
                              const ScannerParams& params, const RayGrid& rays,
                              const Eigen::Vector3d& origin, int threads) {
  const int w = params.width(), h = params.height();
  const Eigen::Matrix3d R_t = rays.R_scene_scanner.transpose();
  const Eigen::Vector3d center = ((instances[i].lo + instances[i].hi) / 2.f).cast<double>();
  const double radius = ((instances[i].hi - instances[i].lo) / 2.f).cast<double>().norm() + 1e-6;
  const Eigen::Vector3d c_s = R_t * (center - origin);
  const double dist = c_s.norm();
  const double margin = 6.0 * params.angular_jitter;
  const bool inside = dist <= radius;
  const double alpha = inside ? 3.2 : std::asin(radius / dist) + margin;
  const double cos_alpha = std::cos(std::min(alpha, 3.14159265358979323846));
  const Eigen::Vector3d axis = inside ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(c_s / dist);
  int row_lo = 0, row_hi = h - 1;
  if (!inside) {
    const double el_c = std::asin(std::clamp(axis.z(), -1.0, 1.0)) / kDegToRad;
    const double a_deg = alpha / kDegToRad;
    row_lo = std::max(0, static_cast<int>(std::floor((params.elevation_max_deg - el_c - a_deg) /
                                                     params.elevation_step_deg)) -
                             1);
    row_hi = std::min(h - 1, static_cast<int>(std::ceil((params.elevation_max_deg - el_c + a_deg) /
                                                        params.elevation_step_deg)) +
                                 1);
  }
  std::size_t count = 0;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) reduction(+ : count)
  for (int row = row_lo; row <= row_hi; ++row) {
    for (int col = 0; col < w; ++col) {
      if (!inside && rays.nominal(col, row).dot(axis) < cos_alpha) continue;
      const std::size_t cell = static_cast<std::size_t>(row) * w + col;
      if (castRay(solo, instances, params, origin, rays.fired(col, row), cell).outcome ==
          RayOutcome::kReturn)
        ++count;
    }
  }
  return count;
}

}  // namespace

bool ScanSimulator::scanRows(const ScannerParams& params, int row_begin, int row_end,
                             ScanGrid& band, std::string* why) {
  if (!params.validate(why)) return false;
  const int w = params.width(), h = params.height();
  if (row_begin < 0 || row_end > h || row_begin >= row_end) {
    if (why)
      *why = "scanRows: rows [" + std::to_string(row_begin) + ", " + std::to_string(row_end) +
             ") are not a non-empty range of the grid's " + std::to_string(h) + " rows";
    return false;
  }
  if (!impl_->build(why)) return false;
  const RayGrid rays(params);
  const Eigen::Vector3d origin = params.T_scene_scanner.topRightCorner<3, 1>().cast<double>();
  const int rows = row_end - row_begin;
  const std::size_t n = static_cast<std::size_t>(w) * rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  band = ScanGrid{};
  band.width = w;
  band.height = rows;
  band.first_row = row_begin;
  band.origin = origin.cast<float>();
  band.azimuth_step = static_cast<float>(params.azimuth_step_deg * kDegToRad);
  band.elevation_step = static_cast<float>(params.elevation_step_deg * kDegToRad);
  band.points.assign(n, Eigen::Vector3f::Constant(nan));
  band.true_ranges.assign(n, nan);
  band.labels.assign(n, -1);
  band.rays = n;

  std::size_t misses = 0, out_of_range = 0, grazing = 0, backface = 0;
  const int threads = params.num_threads > 0 ? params.num_threads : omp_get_max_threads();
  RTCScene scene = impl_->scene;
  const auto& instances = impl_->instances;
  const std::function<void(double)>& progress = impl_->progress;
  std::atomic<int> rows_done{0};
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) reduction(+ : misses, out_of_range, grazing, backface)
  for (int r = 0; r < rows; ++r) {
    const int row = row_begin + r;
    for (int col = 0; col < w; ++col) {
      // Noise is keyed on the whole grid's cell index, the band's storage on its own.
      const std::size_t cell = static_cast<std::size_t>(row) * w + col;
      const std::size_t slot = static_cast<std::size_t>(r) * w + col;
      const Eigen::Vector3d dir = rays.fired(col, row);
      const RayResult hit = castRay(scene, instances, params, origin, dir, cell);
      switch (hit.outcome) {
        case RayOutcome::kMiss:
          ++misses;
          break;
        case RayOutcome::kOutOfRange:
          ++out_of_range;
          break;
        case RayOutcome::kGrazing:
          ++grazing;
          break;
        case RayOutcome::kReturn:
          band.points[slot] = (origin + dir * static_cast<double>(hit.range)).cast<float>();
          band.true_ranges[slot] = hit.true_range;
          band.labels[slot] = static_cast<int>(hit.label);
          if (hit.backface) ++backface;
          break;
      }
    }
    const int done = ++rows_done;
    if (progress && omp_get_thread_num() == 0) progress(static_cast<double>(done) / rows);
  }
  band.misses = misses;
  band.out_of_range = out_of_range;
  band.grazing_dropouts = grazing;
  band.backface_hits = backface;
  band.returns = n - misses - out_of_range - grazing;
  return true;
}

bool ScanSimulator::unoccludedStats(const ScannerParams& params,
                                    std::vector<InstanceScanStats>& stats, std::string* why) {
  if (!params.validate(why)) return false;
  if (!impl_->build(why)) return false;
  const RayGrid rays(params);
  const Eigen::Vector3d origin = params.T_scene_scanner.topRightCorner<3, 1>().cast<double>();
  const int threads = params.num_threads > 0 ? params.num_threads : omp_get_max_threads();
  const auto& instances = impl_->instances;
  stats.resize(instances.size());
  // The same fired rays against the instance alone, restricted to the cells inside the cone
  // that bounds the instance's bounding sphere.
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (!impl_->solo[i]) continue;
    stats[i].tracked = true;
    stats[i].unoccluded_points =
        unoccludedReturns(impl_->solo[i], instances, i, params, rays, origin, threads);
  }
  return true;
}

bool ScanSimulator::scan(const ScannerParams& params, ScanGrid& grid,
                         std::vector<InstanceScanStats>* stats, std::string* why,
                         const std::function<void(double)>& progress) {
  impl_->progress = progress;
  const bool scanned = scanRows(params, 0, std::max(params.height(), 1), grid, why);
  impl_->progress = nullptr;
  if (!scanned) return false;
  if (progress) progress(1.0);
  if (!stats) return true;
  stats->assign(impl_->instances.size(), InstanceScanStats{});
  for (int label : grid.labels)
    if (label >= 0) ++(*stats)[label].points;
  return unoccludedStats(params, *stats, why);
}

}  // namespace pcl_spinrec
