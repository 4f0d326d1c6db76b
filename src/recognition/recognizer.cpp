#include "pcl_spinrec/recognition/recognizer.h"

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/poisson.h>

#include <fcntl.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/mesh/mesh_conversions.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/organized_mesh.h"

namespace pcl_spinrec {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

pcl::PointCloud<pcl::PointNormal>::Ptr toCloud(const OrientedPoints& s,
                                               const std::vector<int>* subset = nullptr) {
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  const std::size_t n = subset ? subset->size() : s.size();
  cloud->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = subset ? static_cast<std::size_t>((*subset)[k]) : k;
    auto& q = (*cloud)[k];
    q.getVector3fMap() = s.points[i];
    q.getNormalVector3fMap() = s.normals[i];
    q.curvature = 0.f;
  }
  return cloud;
}

/// Upper estimate of the samples `surface` gives at interval d: area / d^2 on a mesh, at most
/// one per point on a cloud.
double expectedSamples(const SurfaceInput& surface, float d, std::string* detail) {
  char buf[160];
  if (surface.isMesh()) {
    const double area = surface.mesh.totalArea();
    std::snprintf(buf, sizeof buf, "%.4g units^2 of mesh at sampling_interval d = %g", area, d);
    *detail += (detail->empty() ? "" : "; ") + std::string(buf);
    return estimateMeshSamples(area, d);
  }
  std::snprintf(buf, sizeof buf, "%zu cloud points", surface.cloud->size());
  *detail += (detail->empty() ? "" : "; ") + std::string(buf);
  return static_cast<double>(surface.cloud->size());
}

SurfaceSamples sampleSurface(const SurfaceInput& surface, float d, const PipelineParams& p,
                             std::string* error, bool is_model = false,
                             std::size_t* enclosed = nullptr) {
  if (surface.isMesh() && is_model) return sampleModelMesh(surface.mesh, d, p, error, enclosed);
  if (surface.isMesh())
    return sampleMesh(surface.mesh, d, p.normal_averaging_iterations, p.num_threads, error,
                      p.normal_averaging_radius_factor * d);
  std::vector<Eigen::Vector3f> points, normals;
  points.reserve(surface.cloud->size());
  normals.reserve(surface.cloud->size());
  for (const auto& q : *surface.cloud) {
    points.push_back(q.getVector3fMap());
    normals.push_back(q.getNormalVector3fMap());
  }
  return sampleCloud(points, normals, d, p.seed);
}

/// Standard output goes to /dev/null while this lives (POSIX file descriptors).
class SilencedStdout {
 public:
  SilencedStdout() {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDOUT_FILENO);
    if (null >= 0) ::close(null);
  }
  ~SilencedStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, STDOUT_FILENO);
      ::close(saved_);
    }
  }
  SilencedStdout(const SilencedStdout&) = delete;
  SilencedStdout& operator=(const SilencedStdout&) = delete;

 private:
  int saved_ = -1;
};

/// Normal roughness of samples at interval d: the median angle (degrees) between a sample's
/// normal and the mean normal of the other samples within 1.5 d (the nearest neighbours of a
/// uniform sampling), over at most 20000 evenly spaced samples; -1 without any neighbour.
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

/// The surface of a closed object given as a sparse cloud with outward normals: pcl::Poisson with
/// octree cells of about d, triangles oriented outward, triangles whose centroid lies farther
/// than 3 d from every input point cut off (the reconstruction closes what the cloud leaves
/// open). False with `why` when no triangle results.
bool reconstructModelSurface(const pcl::PointCloud<pcl::PointNormal>& cloud, float d,
                             TriangleMesh& mesh, std::string* note, std::string* why) {
  pcl::PointCloud<pcl::PointNormal>::Ptr input(new pcl::PointCloud<pcl::PointNormal>);
  std::vector<Eigen::Vector3f> positions;
  for (const auto& q : cloud) {
    if (!q.getVector3fMap().allFinite() || !q.getNormalVector3fMap().allFinite() ||
        !(q.getNormalVector3fMap().squaredNorm() > 0.f))
      continue;
    input->push_back(q);
    positions.push_back(q.getVector3fMap());
  }
  // (Fewer points than a handful of octree nodes need leave nothing to reconstruct.)
  if (input->size() < 16) {
    *why = "fewer than 16 points with a finite, non-zero normal";
    return false;
  }
  // PCL's octree spans 1.1 (its default scale) x the largest extent: cells of about d need depth
  // log2(1.1 extent / d). Depth 4 (16 cells) is the coarsest that still shapes an object, 10
  // (1024 cells a side) the finest whose solve stays within seconds.
  const float cells = 1.1f * boundingExtent(positions).maxCoeff() / d;
  if (!(cells >= 1.f) || !std::isfinite(cells)) {
    *why = "the points span less than d";
    return false;
  }
  const int depth = std::min(10, std::max(4, static_cast<int>(std::ceil(std::log2(cells)))));
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(depth);
  poisson.setThreads(1);  // the result must not depend on the thread count
  poisson.setInputCloud(input);
  pcl::PolygonMesh polygons;
  {
    // PCL's Poisson (its poisson4 code) prints diagnostics such as "Vertex pair not in list"
    // with printf; the library writes nothing to standard output, so it is sent to /dev/null
    // while the reconstruction runs (process-wide: another thread's stdout output in that time
    // would be lost too).
    const SilencedStdout silenced;
    poisson.reconstruct(polygons);
  }
  TriangleMesh closed = fromPolygonMesh(polygons);
  if (closed.empty()) {
    *why = "pcl::Poisson (depth " + std::to_string(depth) + ") gave no triangle";
    return false;
  }
  closed.orientOutward();
  const PointGrid grid(positions, 3.f * d);
  const std::vector<Eigen::Vector3f>& v = closed.vertices();
  std::vector<int> remap(v.size(), -1);
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::size_t cut = 0;
  for (const Eigen::Vector3i& t : closed.triangles()) {
    const Eigen::Vector3f centroid = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.f;
    if (grid.nearestWithin(centroid, 3.f * d) < 0) {
      ++cut;
      continue;
    }
    Eigen::Vector3i u;
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) {
        remap[t[k]] = static_cast<int>(vertices.size());
        vertices.push_back(v[t[k]]);
      }
      u[k] = remap[t[k]];
    }
    triangles.push_back(u);
  }
  if (triangles.empty()) {
    *why = "every triangle of the reconstruction lies farther than 3 d from the points";
    return false;
  }
  mesh = TriangleMesh(std::move(vertices), std::move(triangles));
  mesh.computeVertexNormals();
  *note = "surface reconstructed by pcl::Poisson (depth " + std::to_string(depth) +
          "): " + std::to_string(mesh.numTriangles()) + " triangles, " + std::to_string(cut) +
          " farther than 3 d from the points cut off";
  return true;
}

}  // namespace

std::vector<Eigen::Vector3f> SurfaceInput::positions() const {
  std::vector<Eigen::Vector3f> out;
  if (isMesh()) {
    for (const auto& v : mesh.vertices())
      if (v.allFinite()) out.push_back(v);
  } else if (cloud) {
    out.reserve(cloud->size());
    for (const auto& q : *cloud)
      if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))
        out.push_back(q.getVector3fMap());
  }
  return out;
}

float SurfaceInput::resolution() const {
  if (isMesh()) return mesh.resolution();
  return medianNeighborSpacing(positions());
}

bool surfaceFromCloud(const pcl::PointCloud<pcl::PointNormal>& cloud, bool has_normals,
                      SurfaceInput& out, std::string* error, int normal_k, int num_threads,
                      bool has_viewpoint) {
  auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  out = SurfaceInput();
  const Eigen::Vector3f viewpoint = cloud.sensor_origin_.head<3>();
  if (cloud.height > 1) {
    pcl::PointCloud<pcl::PointXYZ> grid;
    pcl::copyPointCloud(cloud, grid);
    std::size_t dropped = 0;
    out.mesh = triangulateOrganized(grid, 5.f, &dropped);
    if (out.mesh.empty()) return fail("the organized cloud gave no triangle");
    out.mesh.computeVertexNormals();
    out.mesh.orientNormalsToward(viewpoint);
    out.viewpoint = viewpoint;
    out.description = "organized " + std::to_string(cloud.width) + "x" +
                      std::to_string(cloud.height) + " grid triangulated (" +
                      std::to_string(dropped) + " jump-edge triangles dropped)";
    return true;
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr finite(new pcl::PointCloud<pcl::PointNormal>);
  finite->reserve(cloud.size());
  for (const auto& q : cloud)
    if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) finite->push_back(q);
  if (finite->size() < 3) return fail("the cloud has fewer than 3 finite points");
  if (!has_normals) {
    // k <= 0 reached PCL's k-search as a huge unsigned count (std::length_error out of
    // NormalEstimationOMP, found by fuzz_recognizer); a plane needs 3 points.
    if (normal_k < 3)
      return fail("normal_k must be >= 3 to estimate normals, got " + std::to_string(normal_k));
    pcl::NormalEstimationOMP<pcl::PointNormal, pcl::PointNormal> ne;
    ne.setNumberOfThreads(static_cast<unsigned>(std::max(num_threads, 0)));
    ne.setInputCloud(finite);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
    ne.setKSearch(normal_k);
    ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
    pcl::PointCloud<pcl::PointNormal> normals;
    ne.compute(normals);
    if (normals.size() != finite->size())  // PCL_ERROR'd (e.g. k above the point count)
      return fail("normal estimation with normal_k = " + std::to_string(normal_k) + " failed on " +
                  std::to_string(finite->size()) + " points");
    for (std::size_t i = 0; i < finite->size(); ++i) {
      (*finite)[i].normal_x = normals[i].normal_x;
      (*finite)[i].normal_y = normals[i].normal_y;
      (*finite)[i].normal_z = normals[i].normal_z;
    }
    if (!has_viewpoint) {
      std::vector<Eigen::Vector3f> p, n;
      for (const auto& q : *finite) {
        p.push_back(q.getVector3fMap());
        n.push_back(q.getNormalVector3fMap());
      }
      const Eigen::Vector3f toward = estimateViewDirection(p, n);
      for (auto& q : *finite)
        if (q.getNormalVector3fMap().dot(toward) < 0.f) q.getNormalVector3fMap() *= -1.f;
    }
  }
  finite->width = static_cast<std::uint32_t>(finite->size());
  finite->height = 1;
  finite->sensor_origin_ = cloud.sensor_origin_;
  out.cloud = finite;
  if (has_viewpoint) out.viewpoint = viewpoint;
  out.description =
      std::to_string(finite->size()) + " points, " +
      (has_normals     ? std::string("normals from the file")
       : has_viewpoint ? "normals from " + std::to_string(normal_k) + "-NN PCA toward the viewpoint"
                       : "normals from " + std::to_string(normal_k) +
                             "-NN PCA toward the estimated view direction (no viewpoint in the "
                             "file)");
  return true;
}

bool loadSurface(const std::string& path, SurfaceInput& out, std::string* error, int num_threads) {
  std::string mesh_error;
  MeshLoadReport report;
  TriangleMesh mesh;
  if (loadMesh(path, mesh, {}, &report, &mesh_error)) {
    out = SurfaceInput();
    out.mesh = std::move(mesh);
    if (report.organized && report.viewpoint) out.viewpoint = report.viewpoint;
    out.description = path + ": mesh, " + std::to_string(out.mesh.numVertices()) + " vertices, " +
                      std::to_string(out.mesh.numTriangles()) + " triangles";
    return true;
  }
  const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  if (ext == ".pcd" || ext == ".PCD" || ext == ".ply" || ext == ".PLY") {
    pcl::PointCloud<pcl::PointNormal> cloud;
    CloudLoadReport cloud_report;
    std::string cloud_error;
    if (loadPointCloud(path, cloud, &cloud_report, &cloud_error)) {
      if (!surfaceFromCloud(cloud, cloud_report.has_normals, out, &cloud_error, 16, num_threads,
                            cloud_report.format == "pcd")) {
        if (error) *error = path + ": " + cloud_error;
        return false;
      }
      out.description = path + ": " + out.description;
      return true;
    }
    if (error) *error = cloud_error.empty() ? mesh_error : cloud_error;
    return false;
  }
  if (error) *error = mesh_error;
  return false;
}

bool RecognizerParams::validate(std::string* why) const {
  if (!pipeline.validate(why)) return false;
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (icp_max_iterations < 0 || icp_max_iterations > 10000)
    return fail("icp_max_iterations must be in [0, 10000], got " +
                std::to_string(icp_max_iterations));
  if (!(icp_max_distance >= 0.f) || !std::isfinite(icp_max_distance))
    return fail("icp_max_distance must be finite and >= 0 (0 = 2 d)");
  if (!(inlier_distance >= 0.f) || !std::isfinite(inlier_distance))
    return fail("inlier_distance must be finite and >= 0 (0 = d)");
  if (!(merge_centroid_factor >= 0.f) || !std::isfinite(merge_centroid_factor))
    return fail("merge_centroid_factor must be finite and >= 0 (0 = off)");
  if (normal_k < 3) return fail("normal_k must be >= 3");
  if (max_extra_model_averaging < 0 || max_extra_model_averaging > 20)
    return fail("max_extra_model_averaging must be in [0, 20] (0 = off), got " +
                std::to_string(max_extra_model_averaging));
  if (!(model_roughness_ratio >= 0.f && model_roughness_ratio <= 1.f))
    return fail("model_roughness_ratio must be in [0, 1], got " +
                std::to_string(model_roughness_ratio));
  if (sparse_model_min_neighbors < 0 || sparse_model_min_neighbors > 100)
    return fail("sparse_model_min_neighbors must be in [0, 100] (0 = never reconstruct), got " +
                std::to_string(sparse_model_min_neighbors));
  return true;
}

Eigen::Matrix4f refinePoseICP(const OrientedPoints& model, const OrientedPoints& scene,
                              const Eigen::Matrix4f& initial, float max_distance,
                              int max_iterations, bool* converged) {
  if (converged) *converged = false;
  if (model.size() < 3 || scene.size() < 3 || max_iterations <= 0) return initial;
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  icp.setInputSource(toCloud(model));
  icp.setInputTarget(toCloud(scene));
  icp.setMaxCorrespondenceDistance(max_distance);
  icp.setMaximumIterations(max_iterations);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-12);
  pcl::PointCloud<pcl::PointNormal> aligned;
  icp.align(aligned, initial);
  if (!icp.hasConverged()) return initial;
  if (converged) *converged = true;
  return icp.getFinalTransformation();
}

RecognizerResult Recognizer::recognize() const {
  RecognizerResult result;
  std::string why;
  if (!params_.validate(&why)) {
    result.reason = "invalid parameters: " + why;
    PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", result.reason.c_str());
    return result;
  }
  if (model_.empty() || scene_.empty()) {
    result.reason = model_.empty() ? "no model surface (empty mesh and cloud)"
                                   : "no scene surface (empty mesh and cloud)";
    PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", result.reason.c_str());
    return result;
  }
  PipelineParams pp = params_.pipeline;
  if (scene_.viewpoint && !pp.recognition.verification.has_viewpoint) {
    pp.recognition.verification.has_viewpoint = true;
    pp.recognition.verification.viewpoint = *scene_.viewpoint;
  }
  const std::vector<Eigen::Vector3f> model_positions = model_.positions();
  const std::vector<Eigen::Vector3f> scene_positions = scene_.positions();
  const Eigen::Vector3f model_extent = boundingExtent(model_positions);
  const Eigen::Vector3f scene_extent = boundingExtent(scene_positions);
  auto t0 = Clock::now();
  float d = pp.sampling_interval;
  if (d == 0.f) d = defaultSamplingInterval(scene_.resolution(), model_extent, pp.interval_divisor);
  if (!(d > 0.f) || !std::isfinite(d)) {
    result.reason = "could not derive a sampling interval (degenerate scene or model)";
    return result;
  }
  result.warnings = unitWarnings(model_extent, scene_extent, d);
  for (const auto& w : result.warnings) PCL_WARN("[pcl_spinrec::Recognizer] %s\n", w.c_str());
  auto refuse = [&](const std::string& reason) {
    result.ok = false;
    result.reason = reason;
    result.pipeline.sampling_interval = d;
    PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", reason.c_str());
    return result;
  };
  // A model cloud with gaps wider than d gets a surface
  // (RecognizerParams::sparse_model_min_neighbors).
  SurfaceInput rebuilt;
  const SurfaceInput* model_surface = &model_;
  std::string model_error, scene_error;
  SurfaceSamples cloud_samples;  // the model cloud's samples, when taken for the test
  bool have_cloud_samples = false;
  if (!model_.isMesh() && params_.sparse_model_min_neighbors > 0) {
    cloud_samples = sampleSurface(model_, d, pp, &model_error, true);
    have_cloud_samples = true;
    const int neighbors = medianSampleNeighbors(cloud_samples, d);
    if (neighbors < params_.sparse_model_min_neighbors) {
      std::string note, failure;
      const std::string found = "the model cloud is sparse at d = " + std::to_string(d) +
                                " (its median sample has " + std::to_string(neighbors) +
                                " others within 2 d)";
      if (reconstructModelSurface(*model_.cloud, d, rebuilt.mesh, &note, &failure)) {
        rebuilt.description = model_.description;
        model_surface = &rebuilt;
        result.model_reconstructed = true;
        result.model_note = found + ": " + note;
      } else {
        result.model_note = found + "; its points are used as they are: " + failure;
        result.warnings.push_back(result.model_note);
        PCL_WARN("[pcl_spinrec::Recognizer] %s\n", result.model_note.c_str());
      }
    }
  }
  // Memory budget, before anything proportional to the samples is allocated.
  std::string detail;
  const double model_expected = expectedSamples(*model_surface, d, &detail);
  const double scene_expected = expectedSamples(scene_, d, &detail);
  if (!checkPipelineMemory(model_expected, scene_expected, pp, detail, &why)) return refuse(why);
  // The sample grids index cells by 21 bits per axis (point_grid.h).
  const float extent = std::max(model_extent.maxCoeff(), scene_extent.maxCoeff());
  if (!(extent / d < float(1 << 20)))
    return refuse("sampling_interval d = " + std::to_string(d) + " is too small for surfaces " +
                  std::to_string(extent) +
                  " units across: the sample grids hold at most 2^20 cells of size d per axis");
  if (isCancelled(pp.cancel)) {
    result.cancelled = true;
    return refuse(cancelledReason());
  }

  if (progress_) progress_("resampling", 0.0);
  std::size_t enclosed = 0;
  // (A cloud used as it is was sampled for the sparseness test already.)
  SurfaceSamples model_samples =
      have_cloud_samples && model_surface == &model_
          ? std::move(cloud_samples)
          : sampleSurface(*model_surface, d, pp, &model_error, true, &enclosed);
  if (progress_) progress_("resampling", 0.3);
  SurfaceSamples scene_samples = sampleSurface(scene_, d, pp, &scene_error);
  if (progress_) progress_("resampling", 1.0);
  const double resample_seconds = secondsSince(t0);
  if (isCancelled(pp.cancel)) {
    result.cancelled = true;
    return refuse(cancelledReason());
  }
  result.ok = true;
  if (model_samples.size() < 3 || scene_samples.size() < 3) {
    const bool model_short = model_samples.size() < 3;
    const std::string& error = model_short ? model_error : scene_error;
    result.reason = std::string("resampling the ") + (model_short ? "model" : "scene") +
                    " gave fewer than 3 samples" + (error.empty() ? "" : " (" + error + ")");
    result.pipeline.sampling_interval = d;
    result.timings.push_back({"resampling", resample_seconds});
    return result;
  }
  // §4.2's aim, normals alike at the same place on model and scan: a model much smoother than
  // the scan is averaged further (RecognizerParams::max_extra_model_averaging).
  double averaging_seconds = 0.0;
  if (params_.max_extra_model_averaging > 0 && pp.normal_averaging_iterations > 0) {
    const auto ta = Clock::now();
    const double scene_roughness = normalRoughnessDeg(scene_samples, d);
    double model_roughness = normalRoughnessDeg(model_samples, d);
    const double before = model_roughness;
    result.model_roughness_deg = before;
    result.scene_roughness_deg = scene_roughness;
    // (-1: a side without neighbours is not measured, and nothing is compared.)
    while (result.extra_model_averaging < params_.max_extra_model_averaging &&
           model_roughness >= 0.0 &&
           model_roughness < params_.model_roughness_ratio * scene_roughness) {
      averageSampleNormals(model_samples, pp.normal_averaging_radius_factor * d, 1, pp.num_threads);
      ++result.extra_model_averaging;
      model_roughness = normalRoughnessDeg(model_samples, d);
    }
    if (result.extra_model_averaging > 0) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "model normals averaged %d more time(s): normal roughness %.2f deg (now "
                    "%.2f) against the scan's %.2f deg",
                    result.extra_model_averaging, before, model_roughness, scene_roughness);
      result.model_note += (result.model_note.empty() ? "" : "; ") + std::string(buf);
    }
    averaging_seconds = secondsSince(ta);
  }
  // §4.5 planar filter (meshes only): which scene samples may get a spin image.
  std::vector<int> candidates;
  double planar_fraction = 0.0, planar_seconds = 0.0;
  std::string planar_note;
  const bool planar = pp.planar_filter;
  if (planar) {
    const auto tp = Clock::now();
    if (scene_.isMesh() && model_surface->isMesh()) {
      candidates =
          planarFilterCandidates(scene_.mesh, scene_samples, model_surface->mesh, &planar_fraction,
                                 &planar_note, pp.num_threads, pp.planar_averaging_iterations);
    } else {
      planar_note =
          "the planar filter needs triangle meshes of the model and the scene; a point "
          "cloud was given, so every scene sample was kept";
      PCL_WARN("[pcl_spinrec::Recognizer] %s\n", planar_note.c_str());
      candidates.resize(scene_samples.size());
      for (std::size_t i = 0; i < candidates.size(); ++i) candidates[i] = static_cast<int>(i);
    }
    planar_seconds = secondsSince(tp);
  }
  result.pipeline = recognizeSamples(std::move(model_samples), std::move(scene_samples), d, pp,
                                     progress_, planar ? &candidates : nullptr);
  result.pipeline.model_samples_enclosed = enclosed;
  result.pipeline.planar_removed_fraction = planar_fraction;
  result.pipeline.planar_filter_note = planar_note;
  result.timings.push_back({"resampling", resample_seconds});
  // Measuring the roughness (a grid over all scene samples) and any extra passes.
  if (averaging_seconds > 0.0) result.timings.push_back({"model averaging", averaging_seconds});
  if (planar) result.timings.push_back({"planar filter", planar_seconds});
  result.timings.insert(result.timings.end(), result.pipeline.timings.begin(),
                        result.pipeline.timings.end());
  result.ok = result.pipeline.ok;
  result.reason = result.pipeline.reason;
  result.cancelled = result.pipeline.cancelled;
  if (!result.ok) {
    PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", result.reason.c_str());
    return result;
  }

  // ICP refinement and final inlier statistics.
  t0 = Clock::now();
  const OrientedPoints& model = result.pipeline.model_samples;
  const OrientedPoints& scene = result.pipeline.scene_samples;
  const float icp_distance = params_.icp_max_distance > 0.f ? params_.icp_max_distance : 2.f * d;
  const float inlier_distance = params_.inlier_distance > 0.f ? params_.inlier_distance : d;
  const PointGrid scene_grid(scene.points, inlier_distance);
  Eigen::Vector3f model_center = Eigen::Vector3f::Zero();
  for (const auto& p : model.points) model_center += p;
  model_center /= static_cast<float>(std::max<std::size_t>(model.size(), 1));
  float model_radius = 0.f, centroid_clearance = std::numeric_limits<float>::infinity();
  for (const auto& p : model.points) {
    model_radius = std::max(model_radius, (p - model_center).norm());
    centroid_clearance = std::min(centroid_clearance, (p - model_center).norm());
  }

  auto evaluate = [&](const Eigen::Matrix4f& T, RecognizerInstance& inst) {
    const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = T.topRightCorner<3, 1>();
    double sum2 = 0.0;
    int count = 0;
    inst.scene_inliers.clear();
    for (const auto& p : model.points) {
      float dist = 0.f;
      const int j = scene_grid.nearestWithin(R * p + t, inlier_distance, &dist);
      if (j < 0) continue;
      sum2 += static_cast<double>(dist) * dist;
      ++count;
      inst.scene_inliers.push_back(j);
    }
    std::sort(inst.scene_inliers.begin(), inst.scene_inliers.end());
    inst.scene_inliers.erase(std::unique(inst.scene_inliers.begin(), inst.scene_inliers.end()),
                             inst.scene_inliers.end());
    inst.inliers = count;
    inst.inlier_fraction =
        static_cast<float>(count) / static_cast<float>(std::max<std::size_t>(model.size(), 1));
    inst.rms = count > 0 ? static_cast<float>(std::sqrt(sum2 / count)) : 0.f;
  };

  const auto& found = result.pipeline.recognition.instances;
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (isCancelled(pp.cancel)) {
      result.instances.clear();
      result.cancelled = true;
      return refuse(cancelledReason());
    }
    if (progress_) progress_("icp", static_cast<double>(k) / static_cast<double>(found.size()));
    const RecognizedInstance& ri = found[k];
    RecognizerInstance inst;
    inst.T_before_icp = ri.T_scene_model;
    inst.T_scene_model = ri.T_scene_model;
    inst.score = ri.score;
    inst.correspondences = static_cast<int>(ri.correspondences.size());
    evaluate(inst.T_scene_model, inst);
    if (params_.icp && params_.icp_max_iterations > 0) {
      // ICP against the scene samples near the hypothesis only.
      const Eigen::Vector3f c = ri.T_scene_model.topLeftCorner<3, 3>() * model_center +
                                ri.T_scene_model.topRightCorner<3, 1>();
      const float r = model_radius + 2.f * icp_distance;
      OrientedPoints local;
      for (std::size_t j = 0; j < scene.size(); ++j)
        if ((scene.points[j] - c).squaredNorm() <= r * r) {
          local.points.push_back(scene.points[j]);
          local.normals.push_back(scene.normals[j]);
        }
      // From the model samples verification matched (the visible part) only: the hidden ones
      // (a carton's bottom on the floor, its back faces) were pulled onto whatever surface lies
      // near them and tilted the pose (the demo's cartons came out 0.9-1.0 degrees off with all
      // samples, 0.1-0.4 before ICP).
      std::vector<char> matched(model.size(), 0);
      OrientedPoints visible;
      for (const auto& [i, j] : ri.inlier_pairs) {
        if (i < 0 || static_cast<std::size_t>(i) >= model.size() || matched[i]) continue;
        matched[i] = 1;
        visible.points.push_back(model.points[i]);
        visible.normals.push_back(model.normals[i]);
      }
      bool converged = false;
      const Eigen::Matrix4f refined =
          refinePoseICP(visible.size() >= 10 ? visible : model, local, ri.T_scene_model,
                        icp_distance, params_.icp_max_iterations, &converged);
      RecognizerInstance trial = inst;
      evaluate(refined, trial);
      // Keep the refinement unless it lost support (ICP slid off the object).
      if (converged && trial.inliers >= inst.inliers * 0.95) {
        inst = trial;
        inst.T_scene_model = refined;
        inst.icp_converged = true;
      }
    }
    result.instances.push_back(std::move(inst));
  }
  if (isCancelled(pp.cancel)) {
    result.instances.clear();
    result.cancelled = true;
    return refuse(cancelledReason());
  }
  // ICP can bring two hypotheses onto the same instance (they now share most scene inliers),
  // and one object can be found twice in two poses whose centroids are too close for two
  // solid instances (RecognizerParams::merge_centroid_factor). Of such a pair the one with more
  // inliers at its final pose stays: verification scored the poses before ICP, and a turned
  // pose can score higher there than the right one that ICP has not yet tightened (the YCB
  // frame's sugar box: 0.223 at 108 degrees off against 0.217; after ICP 20.8% of the model
  // samples against 26.2%).
  std::stable_sort(result.instances.begin(), result.instances.end(),
                   [](const RecognizerInstance& a, const RecognizerInstance& b) {
                     return a.inliers > b.inliers;
                   });
  const float exclusion = params_.merge_centroid_factor > 0.f && std::isfinite(centroid_clearance)
                              ? params_.merge_centroid_factor * centroid_clearance
                              : 0.f;
  auto centroidOf = [&](const Eigen::Matrix4f& T) -> Eigen::Vector3f {
    return T.topLeftCorner<3, 3>() * model_center + T.topRightCorner<3, 1>();
  };
  std::vector<RecognizerInstance> merged;
  for (auto& inst : result.instances) {
    bool duplicate = false;
    for (const auto& kept : merged) {
      if ((centroidOf(inst.T_scene_model) - centroidOf(kept.T_scene_model)).norm() < exclusion) {
        duplicate = true;
        break;
      }
      std::vector<int> shared;
      std::set_intersection(inst.scene_inliers.begin(), inst.scene_inliers.end(),
                            kept.scene_inliers.begin(), kept.scene_inliers.end(),
                            std::back_inserter(shared));
      const std::size_t smaller = std::min(inst.scene_inliers.size(), kept.scene_inliers.size());
      if (smaller > 0 && shared.size() > 0.5 * static_cast<double>(smaller)) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) merged.push_back(std::move(inst));
  }
  std::stable_sort(
      merged.begin(), merged.end(),
      [](const RecognizerInstance& a, const RecognizerInstance& b) { return a.score > b.score; });
  result.instances = std::move(merged);
  if (progress_) progress_("icp", 1.0);
  result.timings.push_back({"icp", secondsSince(t0)});
  if (result.instances.empty() && result.reason.empty())
    result.reason = "no hypothesis passed verification";
  return result;
}

}  // namespace pcl_spinrec
