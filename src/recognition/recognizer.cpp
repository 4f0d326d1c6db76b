#include "pcl_spinrec/recognition/recognizer.h"

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/poisson.h>

#include <algorithm>
#include <cctype>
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

/// The surface of a closed object given as a sparse cloud with outward normals: pcl::Poisson with
/// octree cells of about d, triangles oriented outward, triangles whose centroid lies farther
/// than 3 d from every input point cut off (the reconstruction closes what the cloud leaves
/// open). False with `why` when no triangle results.
bool reconstructModelSurface(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<Eigen::Vector3f>& normals, float d,
                             TriangleMesh& mesh, std::string* note, std::string* why) {
  pcl::PointCloud<pcl::PointNormal>::Ptr input(new pcl::PointCloud<pcl::PointNormal>);
  std::vector<Eigen::Vector3f> positions;
  for (std::size_t i = 0; i < points.size() && i < normals.size(); ++i) {
    if (!points[i].allFinite() || !normals[i].allFinite() || !(normals[i].squaredNorm() > 0.f))
      continue;
    pcl::PointNormal q;
    q.getVector3fMap() = points[i];
    q.getNormalVector3fMap() = normals[i];
    q.curvature = 0.f;
    input->push_back(q);
    positions.push_back(points[i]);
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
  // PCL's Poisson (its poisson4 code) may print diagnostics such as "Vertex pair not in list"
  // to standard output with printf. They are left alone: redirecting the process's stdout here
  // would lose other threads' output too (RecognizerParams::sparse_model_min_neighbors says so;
  // pcl_spinrec_recognize keeps its stdout clean itself).
  poisson.reconstruct(polygons);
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

void cropSurface(SurfaceInput& s, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  auto inside = [&](const Eigen::Vector3f& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  if (s.isMesh()) {
    const auto& v = s.mesh.vertices();
    std::vector<int> index(v.size(), -1);
    std::vector<Eigen::Vector3f> vertices, normals;
    std::vector<Eigen::Vector3i> triangles;
    for (const Eigen::Vector3i& t : s.mesh.triangles()) {
      if (!inside(v[t[0]]) || !inside(v[t[1]]) || !inside(v[t[2]])) continue;
      Eigen::Vector3i kept;
      for (int c = 0; c < 3; ++c) {
        int& k = index[static_cast<std::size_t>(t[c])];
        if (k < 0) {
          k = static_cast<int>(vertices.size());
          vertices.push_back(v[t[c]]);
          if (s.mesh.hasNormals()) normals.push_back(s.mesh.normals()[t[c]]);
        }
        kept[c] = k;
      }
      triangles.push_back(kept);
    }
    s.mesh = TriangleMesh(std::move(vertices), std::move(triangles));
    if (normals.empty() || !s.mesh.setNormals(std::move(normals))) s.mesh.computeVertexNormals();
  } else if (s.cloud) {
    auto kept = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
    kept->sensor_origin_ = s.cloud->sensor_origin_;
    kept->sensor_orientation_ = s.cloud->sensor_orientation_;
    for (const auto& q : *s.cloud)
      if (inside(q.getVector3fMap())) kept->push_back(q);
    s.cloud = kept;
  }
}

bool loadSurface(const std::string& path, SurfaceInput& out, std::string* error, int num_threads,
                 int normal_k, SurfaceRole role) {
  return loadSurface(path, out, SurfaceLoadOptions(), error, num_threads, normal_k, role);
}

bool loadSurface(const std::string& path, SurfaceInput& out, const SurfaceLoadOptions& given,
                 std::string* error, int num_threads, int normal_k, SurfaceRole role) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // A LAS cloud; a PTX or E57 of several scans, or an E57 scan without grid.
  const bool scanner = ext == ".ptx" || ext == ".las" || ext == ".e57";
  const bool ascii = ext == ".xyz" || ext == ".pts" || ext == ".txt";
  SurfaceLoadOptions options = given;
  std::optional<Eigen::Vector3f> viewpoint;  // options.viewpoint in the shifted frame
  if (options.viewpoint) {
    if (!options.viewpoint->allFinite()) {
      if (error) *error = path + ": the viewpoint given must be finite";
      return false;
    }
    // Only the scanner formats and ASCII clouds are shifted; their automatic shift is known once
    // the points are read (without normals, so the file is parsed twice but the surface built
    // once).
    if (!options.shift && (scanner || ascii)) {
      pcl::PointCloud<pcl::PointNormal> probe;
      CloudLoadOptions probe_options;
      probe_options.scan = options.scan;
      CloudLoadReport probe_report;
      if (!loadPointCloud(path, probe, probe_options, &probe_report, error)) return false;
      options.shift = probe_report.shift;
    }
    const Eigen::Vector3d shift = options.shift.value_or(Eigen::Vector3d::Zero());
    viewpoint = (*options.viewpoint - shift).cast<float>();
  }
  std::string mesh_error;
  MeshLoadReport report;
  TriangleMesh mesh;
  MeshLoadOptions mesh_options;
  mesh_options.scan = options.scan;
  mesh_options.shift = options.shift;
  mesh_options.viewpoint = viewpoint;
  mesh_options.grid_window = options.grid_window;
  mesh_options.grid_keep_box = options.grid_keep_box;
  mesh_options.grid_max_spacing = options.grid_max_spacing;
  const bool meshed = loadMesh(path, mesh, mesh_options, &report, &mesh_error);
  if (!meshed && options.grid_window) {  // a block is a grid's: no reading the file whole
    if (error) *error = mesh_error;
    return false;
  }
  if (meshed) {
    out = SurfaceInput();
    out.mesh = std::move(mesh);
    if (report.organized && report.viewpoint) out.viewpoint = report.viewpoint;
    if (viewpoint) out.viewpoint = viewpoint;
    out.shift = report.shift;
    out.description = path + ": mesh, " + std::to_string(out.mesh.numVertices()) + " vertices, " +
                      std::to_string(out.mesh.numTriangles()) + " triangles";
    if (report.grid_row_stride > 1 || report.grid_col_stride > 1)
      out.description += " (grid rows every " + std::to_string(report.grid_row_stride) +
                         ", columns every " + std::to_string(report.grid_col_stride) + ")";
    return true;
  }
  if (ext != ".pcd" && ext != ".ply" && !ascii && !scanner) {
    if (error) *error = mesh_error;
    return false;
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport cloud_report;
  std::string cloud_error;
  CloudLoadOptions cloud_options;
  cloud_options.scan = options.scan;
  cloud_options.shift = options.shift;
  if (!loadPointCloud(path, cloud, cloud_options, &cloud_report, &cloud_error)) {
    if (error) *error = cloud_error.empty() ? mesh_error : cloud_error;
    return false;
  }
  // (A PCD records the sensor position: its normals face it, a model scanned from one side.)
  bool has_viewpoint = cloud_report.has_viewpoint;
  if (viewpoint) {
    cloud.sensor_origin_ = Eigen::Vector4f(viewpoint->x(), viewpoint->y(), viewpoint->z(), 0.f);
    has_viewpoint = true;
  }
  const bool whole_object = role == SurfaceRole::kModel && !cloud_report.has_normals &&
                            cloud.height <= 1 && !has_viewpoint;
  if (whole_object) {
    // Normals toward the centroid, then turned: outward for a closed object.
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    std::size_t finite = 0;
    for (const auto& q : cloud)
      if (q.getVector3fMap().allFinite()) {
        centroid += q.getVector3fMap();
        ++finite;
      }
    if (finite > 0) centroid /= static_cast<float>(finite);
    cloud.sensor_origin_ = Eigen::Vector4f(centroid.x(), centroid.y(), centroid.z(), 1.f);
    has_viewpoint = true;
  }
  if (!surfaceFromCloud(cloud, cloud_report.has_normals, out, &cloud_error, normal_k, num_threads,
                        has_viewpoint)) {
    if (error) *error = path + ": " + cloud_error;
    return false;
  }
  if (whole_object) {
    for (auto& q : *out.cloud) q.getNormalVector3fMap() *= -1.f;
    out.viewpoint.reset();
    out.description = std::to_string(out.cloud->size()) + " points, normals from " +
                      std::to_string(normal_k) + "-NN PCA turned away from the centroid";
  }
  out.shift = cloud_report.shift;
  out.description = path + ": " + out.description;
  return true;
}

bool RecognizerParams::validate(std::string* why) const {
  if (!pipeline.validate(why) || !execution.validate(why)) return false;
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
  if (!(max_surface_continuation >= 0.f && max_surface_continuation <= 1.f))
    return fail("max_surface_continuation must be in [0, 1] (1 = off)");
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

namespace {

/// A SurfaceInput as the core stages read it; a cloud's points and normals are copied into
/// `points` / `normals`, which must outlive the view.
SurfaceRef surfaceRef(const SurfaceInput& s, std::vector<Eigen::Vector3f>& points,
                      std::vector<Eigen::Vector3f>& normals) {
  SurfaceRef r;
  if (s.isMesh()) {
    r.mesh = &s.mesh;
    return r;
  }
  points.clear();
  normals.clear();
  if (s.cloud) {
    points.reserve(s.cloud->size());
    normals.reserve(s.cloud->size());
    for (const auto& q : *s.cloud) {
      points.push_back(q.getVector3fMap());
      normals.push_back(q.getNormalVector3fMap());
    }
  }
  r.points = &points;
  r.normals = &normals;
  return r;
}

/// §4.2's aim, normals alike at the same place on model and scan: the model level (number of
/// extra averaging passes) whose roughness reaches model_roughness_ratio x the scan's, at most
/// max_extra_model_averaging (RecognizerParams). Builds the levels it looks at.
int chooseModelLevel(PreparedModel& model, const PreparedScene& scene, const RecognizerParams& p,
                     const ExecutionContext& ctx, RecognizerResult& result) {
  const double scene_roughness = scene.roughness_deg;
  double roughness = modelRoughness(model, 0);
  const double before = roughness;
  result.model_roughness_deg = before;
  result.scene_roughness_deg = scene_roughness;
  int level = 0;
  // (-1: a side without neighbours is not measured, and nothing is compared.)
  while (level < p.max_extra_model_averaging && roughness >= 0.0 &&
         roughness < p.model_roughness_ratio * scene_roughness) {
    ++level;
    std::string why;
    if (!ensureModelLevel(model, level, false, p.pipeline, ctx, &why)) break;
    roughness = modelRoughness(model, level);
  }
  if (level > 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "model normals averaged %d more time(s): normal roughness %.2f deg (now "
                  "%.2f) against the scan's %.2f deg",
                  level, before, roughness, scene_roughness);
    result.model_note += (result.model_note.empty() ? "" : "; ") + std::string(buf);
  }
  return level;
}

}  // namespace

bool Recognizer::modelFor(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                          RecognizerResult& result, std::string* why) const {
  ModelPreparationParams mp;
  mp.sparse_model_min_neighbors = params_.sparse_model_min_neighbors;
  mp.reconstruct = reconstructModelSurface;
  auto record = modelParameterRecord(resolved.d, resolved.pipeline, mp, ctx);
  if (prepared_ && prepared_record_ == record) {
    result.model_reused = true;
  } else {
    prepared_ = std::make_shared<PreparedModel>();
    prepared_record_.clear();
    std::vector<Eigen::Vector3f> points, normals;
    const SurfaceRef model = surfaceRef(model_, points, normals);
    const bool ok =
        pcl_spinrec::prepareModel(model, resolved.d, resolved.pipeline, mp, ctx, *prepared_, why);
    result.model_preparation_seconds = prepared_->seconds_sampling;
    if (!ok) {
      std::shared_ptr<PreparedModel> failed = std::move(prepared_);
      result.model_note = failed->note;
      return false;
    }
    prepared_record_ = std::move(record);
  }
  result.model_reconstructed = prepared_->reconstructed;
  result.model_note = prepared_->note;
  for (const auto& w : prepared_->warnings) {
    result.warnings.push_back(w);
    PCL_WARN("[pcl_spinrec::Recognizer] %s\n", w.c_str());
  }
  return true;
}

void Recognizer::setPreparedModel(std::shared_ptr<PreparedModel> model,
                                  std::vector<std::pair<std::string, std::string>> record) {
  prepared_ = std::move(model);
  prepared_record_ = std::move(record);
}

std::vector<std::pair<std::string, std::string>> Recognizer::modelRecord(float d) const {
  ModelPreparationParams mp;
  mp.sparse_model_min_neighbors = params_.sparse_model_min_neighbors;
  return modelParameterRecord(d, params_.pipeline, mp, params_.execution);
}

bool Recognizer::prepareModel(float d, std::string* why) {
  if (!params_.validate(why)) return false;
  if (model_.empty()) {
    if (why) *why = "no model surface (empty mesh and cloud)";
    return false;
  }
  if (!(d >= 0.f) || !std::isfinite(d)) {
    if (why)
      *why = "d must be a finite length >= 0 (0: from the model's size), got " + std::to_string(d);
    return false;
  }
  RecognizerParams p = params_;
  p.pipeline.sampling_interval = d;
  const SurfaceInput no_scene;
  std::vector<Eigen::Vector3f> model_points, model_normals, scene_points, scene_normals;
  const SurfaceRef model = surfaceRef(model_, model_points, model_normals);
  const ResolvedParameters resolved =
      resolveParameters(model, surfaceRef(no_scene, scene_points, scene_normals),
                        model_.positions(), no_scene.positions(), p.pipeline, p.execution);
  if (!resolved.ok) {
    if (why) *why = resolved.reason;
    return false;
  }
  const ExecutionContext ctx = context();
  RecognizerResult result;
  if (!modelFor(resolved, ctx, result, why)) return false;
  for (int level = 0; level <= params_.max_extra_model_averaging; ++level) {
    if (ctx.cancelled()) {
      if (why) *why = cancelledReason();
      return false;
    }
    if (!ensureModelLevel(*prepared_, level, true, resolved.pipeline, ctx, why)) return false;
  }
  return true;
}

ExecutionContext Recognizer::context() const {
  ExecutionContext ctx = params_.execution;
  if (progress_) ctx.progress = progress_;
  return ctx;
}

ResolvedParameters Recognizer::resolve() const {
  std::vector<Eigen::Vector3f> scene_points, scene_normals;
  return resolveFor(surfaceRef(*scene_, scene_points, scene_normals));
}

ResolvedParameters Recognizer::resolveFor(const SurfaceRef& scene) const {
  PipelineParams pp = params_.pipeline;
  if (scene_->viewpoint && !pp.recognition.verification.has_viewpoint) {
    pp.recognition.verification.has_viewpoint = true;
    pp.recognition.verification.viewpoint = *scene_->viewpoint;
  }
  std::vector<Eigen::Vector3f> model_points, model_normals;
  const SurfaceRef model = surfaceRef(model_, model_points, model_normals);
  return resolveParameters(model, scene, model_.positions(), scene_->positions(), pp,
                           params_.execution);
}

namespace {

/// Why the parameters or the surfaces set cannot be recognized ("" when they can).
std::string inputProblem(const RecognizerParams& params, const SurfaceInput& model,
                         const SurfaceInput& scene) {
  std::string why;
  if (!params.validate(&why)) return "invalid parameters: " + why;
  if (model.empty()) return "no model surface (empty mesh and cloud)";
  if (scene.empty()) return "no scene surface (empty mesh and cloud)";
  return "";
}

}  // namespace

bool Recognizer::start(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                       RecognizerResult& result) const {
  result.pipeline.sampling_interval = resolved.d;
  result.warnings = resolved.warnings;
  for (const auto& w : result.warnings) PCL_WARN("[pcl_spinrec::Recognizer] %s\n", w.c_str());
  if (!resolved.ok) {
    result = refuseWith(std::move(result), resolved.reason, false);
    return false;
  }
  if (ctx.cancelled()) {
    result = refuseWith(std::move(result), cancelledReason(), true);
    return false;
  }
  ctx.report("resampling", 0.0);
  const auto t0 = Clock::now();
  std::string why;
  if (!modelFor(resolved, ctx, result, &why)) {
    if (ctx.cancelled()) {
      result = refuseWith(std::move(result), cancelledReason(), true);
      return false;
    }
    result.ok = true;
    result.reason = why;
    result.timings.push_back({"resampling", secondsSince(t0)});
    return false;
  }
  return true;
}

bool Recognizer::prepareScene(const ResolvedParameters& resolved, PreparedScene& out,
                              std::string* why) const {
  const ExecutionContext ctx = context();
  const std::string problem = inputProblem(params_, model_, *scene_);
  if (!problem.empty() || !resolved.ok) {
    if (why) *why = problem.empty() ? resolved.reason : problem;
    return false;
  }
  std::vector<Eigen::Vector3f> scene_points, scene_normals;
  const SurfaceRef scene = surfaceRef(*scene_, scene_points, scene_normals);
  // The planar filter compares with the model surface that is sampled: the given mesh (a
  // reconstructed cloud's surface is known only once the model is prepared).
  const TriangleMesh* model_mesh = model_.isMesh() ? &model_.mesh : nullptr;
  if (resolved.pipeline.planar_filter && prepared_ && prepared_->reconstructed)
    model_mesh = &prepared_->mesh;
  return prepareSceneSamples(scene, model_mesh, resolved.d, resolved.pipeline, ctx, out, why) &&
         buildSceneImages(out, resolved.pipeline, ctx, why);
}

int Recognizer::beginOnScene(const ResolvedParameters& resolved, PreparedScene& scene,
                             RecognizerResult& result) const {
  result = RecognizerResult();
  const std::string problem = inputProblem(params_, model_, *scene_);
  if (!problem.empty()) {
    result = refuseWith(std::move(result), problem, false);
    return -1;
  }
  if (resolved.ok && scene.d != resolved.d) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the prepared scene has d = %g, the model's resolved d is %g: prepare the "
                  "scene at the model's d",
                  scene.d, resolved.d);
    result = refuseWith(std::move(result), buf, false);
    return -1;
  }
  const ExecutionContext ctx = context();
  if (!start(resolved, ctx, result)) return -1;
  result.ok = true;
  return prepareMatching(resolved, ctx, scene, result.model_preparation_seconds, true, result);
}

void Recognizer::finishOnScene(const ResolvedParameters& resolved, PreparedScene& scene, int level,
                               const CorrespondenceResult* found, RecognizerResult& result) const {
  if (level < 0) return;
  if (!prepared_ || level >= static_cast<int>(prepared_->levels.size()) ||
      !prepared_->levels[static_cast<std::size_t>(level)].has_images) {
    result = refuseWith(std::move(result),
                        "finishOnScene() without the model level of beginOnScene()", false);
    return;
  }
  match(resolved, context(), scene, level, true, found, result);
}

RecognizerResult Recognizer::recognizeOnScene(const ResolvedParameters& resolved,
                                              PreparedScene& scene) const {
  RecognizerResult result;
  const int level = beginOnScene(resolved, scene, result);
  finishOnScene(resolved, scene, level, nullptr, result);
  return result;
}

RecognizerResult Recognizer::recognize() const {
  RecognizerResult result;
  const std::string problem = inputProblem(params_, model_, *scene_);
  if (!problem.empty()) return refuseWith(std::move(result), problem, false);
  const ExecutionContext ctx = context();
  std::vector<Eigen::Vector3f> scene_points, scene_normals;
  const SurfaceRef scene = surfaceRef(*scene_, scene_points, scene_normals);
  const ResolvedParameters resolved = resolveFor(scene);
  if (!start(resolved, ctx, result)) return result;
  const float d = resolved.d;
  PreparedModel& prepared = *prepared_;
  ctx.report("resampling", 0.3);
  PreparedScene prepared_scene;
  const TriangleMesh* model_mesh = prepared.reconstructed ? &prepared.mesh
                                   : model_.isMesh()      ? &model_.mesh
                                                          : nullptr;
  std::string why;
  const bool scene_ok =
      prepareSceneSamples(scene, model_mesh, d, resolved.pipeline, ctx, prepared_scene, &why);
  ctx.report("resampling", 1.0);
  const double resample_seconds =
      result.model_preparation_seconds + prepared_scene.seconds_sampling;
  if (ctx.cancelled()) return refuseWith(std::move(result), cancelledReason(), true);
  result.ok = true;
  if (!scene_ok) {
    result.reason = why;
    result.timings.push_back({"resampling", resample_seconds});
    return result;
  }
  const int level = prepareMatching(resolved, ctx, prepared_scene, resample_seconds, false, result);
  if (level < 0) return result;
  return match(resolved, ctx, prepared_scene, level, false, nullptr, result);
}

namespace {

/// The refinement stage's parameters of `params` at sampling interval d.
RefineParams refineParamsOf(const RecognizerParams& params, float d) {
  RefineParams rp;
  rp.refine = params.icp;
  rp.max_iterations = params.icp_max_iterations;
  rp.max_distance = params.icp_max_distance;
  rp.inlier_distance = params.inlier_distance;
  rp.merge_centroid_factor = params.merge_centroid_factor;
  rp.max_surface_continuation = params.max_surface_continuation;
  return resolvedRefineParams(rp, d);
}

}  // namespace

int Recognizer::prepareMatching(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                                PreparedScene& scene, double resample_seconds, bool shared,
                                RecognizerResult& result) const {
  PreparedModel& prepared = *prepared_;
  const PipelineParams& pp = resolved.pipeline;
  const float d = resolved.d;
  // Extra model averaging against the scan's roughness (measuring it is part of its time).
  double averaging_seconds = 0.0;
  int level = 0;
  if (params_.max_extra_model_averaging > 0 && pp.normal_averaging_iterations > 0) {
    const auto ta = Clock::now();
    if (!shared || scene.roughness_deg < 0.0)
      scene.roughness_deg = normalRoughnessDeg(scene.samples, d);
    level = chooseModelLevel(prepared, scene, params_, ctx, result);
    result.extra_model_averaging = level;
    averaging_seconds = secondsSince(ta);
  }
  for (const auto& w : scene.warnings) PCL_WARN("[pcl_spinrec::Recognizer] %s\n", w.c_str());
  // Spin images: the model level's (once per prepared model), the scene's.
  ctx.report("spin images", 0.0);
  std::string why;
  const auto ti = Clock::now();
  const bool model_images_ok = ensureModelLevel(prepared, level, true, pp, ctx, &why);
  result.model_preparation_seconds += secondsSince(ti);
  bool images_ok = model_images_ok;
  if (images_ok && !shared) {
    images_ok = buildSceneImages(scene, pp, ctx, &why);
  } else if (images_ok && scene.image_points.empty()) {
    why = "the prepared scene has no spin image (prepare it with prepareScene())";
    images_ok = false;
  }
  const double image_seconds = secondsSince(ti);
  PipelineResult& pr = result.pipeline;
  pr.sampling_interval = d;
  pr.model_samples_enclosed = prepared.enclosed;
  pr.planar_removed_fraction = scene.planar_removed_fraction;
  pr.planar_filter_note = scene.planar_note;
  result.timings.push_back({"resampling", resample_seconds});
  if (averaging_seconds > 0.0) result.timings.push_back({"model averaging", averaging_seconds});
  if (scene.planar_filter_run) result.timings.push_back({"planar filter", scene.seconds_planar});
  const PreparedModel::Level& model_level = prepared.levels[static_cast<std::size_t>(level)];
  pr.model_samples = model_level.samples;
  if (!images_ok) {
    if (!shared) pr.scene_samples = std::move(scene.samples);
    result = ctx.cancelled() ? refuseWith(std::move(result), cancelledReason(), true)
                             : refuseWith(std::move(result), "spin images: " + why, false);
    return -1;
  }
  pr.model_images = model_level.image_points.size();
  pr.scene_images = scene.image_points.size();
  pr.timings.push_back({"spin images", image_seconds});
  ctx.report("spin images", 1.0);
  return level;
}

RecognizerResult& Recognizer::match(const ResolvedParameters& resolved, const ExecutionContext& ctx,
                                    PreparedScene& scene, int level, bool shared,
                                    const CorrespondenceResult* found,
                                    RecognizerResult& result) const {
  PreparedModel& prepared = *prepared_;
  const PipelineParams& pp = resolved.pipeline;
  const float d = resolved.d;
  const PreparedModel::Level& model_level = prepared.levels[static_cast<std::size_t>(level)];
  PipelineResult& pr = result.pipeline;
  // Correspondences, grouping, verification.
  ctx.report("matching", 0.0);
  pr.recognition = matchModel(model_level, scene, pp, ctx, found);
  pr.timings.push_back({"correspondences", pr.recognition.seconds_correspondences});
  pr.timings.push_back({"grouping", pr.recognition.seconds_grouping});
  pr.timings.push_back({"verification", pr.recognition.seconds_verification});
  ctx.report("matching", 1.0);
  pr.reason = pr.recognition.reason;
  pr.ok = !(pr.recognition.cancelled || pr.recognition.out_of_memory_budget);
  pr.cancelled = pr.recognition.cancelled;
  result.timings.insert(result.timings.end(), pr.timings.begin(), pr.timings.end());
  if (!shared) pr.scene_samples = std::move(scene.samples);
  result.ok = pr.ok;
  result.reason = pr.reason;
  result.cancelled = pr.cancelled;
  if (!result.ok) {
    PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", result.reason.c_str());
    return result;
  }
  // Refinement (ICP) and final inliers.
  const auto tr = Clock::now();
  bool cancelled = false;
  const SurfaceSamples& scene_samples = shared ? scene.samples : pr.scene_samples;
  result.instances = refineInstances(prepared, pr.model_samples, scene_samples, pr.recognition,
                                     refineParamsOf(params_, d), refinePoseICP, ctx, &cancelled,
                                     &result.rejected_continuation);
  if (cancelled) return result = refuseWith(std::move(result), cancelledReason(), true);
  result.timings.push_back({"icp", secondsSince(tr)});
  if (result.instances.empty() && result.reason.empty())
    result.reason = "no hypothesis passed verification";
  return result;
}

RecognizerResult Recognizer::refuseWith(RecognizerResult result, const std::string& reason,
                                        bool cancelled) {
  result.ok = false;
  result.cancelled = cancelled;
  result.instances.clear();
  result.reason = reason;
  PCL_ERROR("[pcl_spinrec::Recognizer] %s\n", reason.c_str());
  return result;
}

}  // namespace pcl_spinrec
