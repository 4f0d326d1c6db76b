// The peers: PCL's pipelines a PCL user would pick instead of ours (peers/pcl_peers.h) and
// OpenCV's point-pair features (peers/opencv_ppf.h), fed the inputs as a PCL user has them.
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "harness/methods.h"
#include "pcl_spinrec/core/pipeline.h"
#include "peers/opencv_ppf.h"
#include "peers/pcl_peers.h"

namespace pcl_spinrec::bench {
namespace {

peers::Cloud::Ptr positionsCloud(const SurfaceInput& s, bool with_normals) {
  peers::Cloud::Ptr c(new peers::Cloud);
  if (s.isMesh()) {
    TriangleMesh m = s.mesh;
    if (!m.hasNormals()) m.computeVertexNormals();
    for (std::size_t i = 0; i < m.numVertices(); ++i) {
      pcl::PointNormal p;
      p.getVector3fMap() = m.vertices()[i];
      p.getNormalVector3fMap() = with_normals ? m.normals()[i] : Eigen::Vector3f::Zero();
      c->push_back(p);
    }
  } else {
    for (const auto& q : *s.cloud) {
      pcl::PointNormal p = q;
      if (!with_normals) p.getNormalVector3fMap().setZero();
      c->push_back(p);
    }
  }
  return c;
}

/// The model as a PCL user would feed it to a peer: its points with outward normals; a mesh
/// (a CAD model has few vertices) is sampled uniformly at `spacing` first.
peers::Cloud::Ptr peerModel(const SurfaceInput& model, float spacing, int threads) {
  if (!model.isMesh()) return positionsCloud(model, true);
  TriangleMesh m = model.mesh;
  if (!m.hasNormals()) {
    m.computeVertexNormals();
    m.orientOutward();
  }
  std::string why;
  const SurfaceSamples s = sampleMesh(m, spacing, 0, threads, &why);
  peers::Cloud::Ptr c(new peers::Cloud);
  for (std::size_t i = 0; i < s.size(); ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = s.points[i];
    p.getNormalVector3fMap() = s.normals[i];
    c->push_back(p);
  }
  return c;
}

/// cloudResolution() of a tutorial's data file (0 when it cannot be read): the peers' lengths
/// are the tutorial's scaled by (our data's resolution / this).
double tutorialResolution(const std::string& rel) {
  static std::map<std::string, double> cache;
  if (!cache.count(rel)) {
    peers::Cloud::Ptr c(new peers::Cloud);
    cache[rel] = pcl::io::loadPCDFile(dataPath(rel), *c) == 0 ? peers::cloudResolution(c) : 0.0;
  }
  return cache[rel];
}

json pairsJson(const std::vector<std::pair<std::string, double>>& v) {
  json j = json::object();
  for (const auto& [k, x] : v) j[k] = x;
  return j;
}

/// PCL's FPFH + SampleConsensusPrerejective, the tutorial's leaf scaled to the model.
peers::PeerResult runFpfh(const MethodSpec& m, const peers::Cloud::Ptr& model,
                          const peers::Cloud::Ptr& scene, const Eigen::Vector3f& vp,
                          const peers::Cloud::Ptr& oriented, Found& f) {
  peers::PrerejectiveParams pp;
  const double r_model = peers::cloudResolution(model);
  const double r_chef = tutorialResolution("pcl/chef.pcd");
  if (r_chef > 0.0) pp.leaf = 0.005 * r_model / r_chef;
  pp.seed = static_cast<unsigned>(m.seed);
  // Variants (a sweep on the generalization suite's tuning split): the leaf as a factor of
  // the scaled tutorial's, the inlier fraction a pose needs.
  pp.leaf *= m.variant.value("leaf_factor", 1.0);
  pp.inlier_fraction = m.variant.value("inlier_fraction", pp.inlier_fraction);
  peers::PeerResult pr = peers::prerejective(model, scene, vp, m.threads, pp, oriented);
  f.params = pairsJson(pr.parameters);
  f.params["leaf_rule"] = "0.005 m x model resolution / chef.pcd resolution";
  f.params["chef_resolution"] = r_chef;
  return pr;
}

/// PCL's correspondence grouping tutorial (SHOT, then Hough or geometric consistency).
peers::PeerResult runCg(const MethodSpec& m, const peers::Cloud::Ptr& model,
                        const peers::Cloud::Ptr& scene, const Eigen::Vector3f& vp,
                        const peers::Cloud::Ptr& oriented, Found& f) {
  const double r_model = peers::cloudResolution(model);
  peers::CgParams cp;
  cp.tutorial_resolution = tutorialResolution("pcl/milk.pcd");
  // Variants (a sweep on the generalization suite's tuning split): the scene keypoint
  // spacing and the grouping size as factors of the tutorial's, the SHOT match distance and
  // the grouping threshold as values.
  const json& v = m.variant;
  cp.scene_ss *= v.value("scene_ss_factor", 1.0);
  cp.cg_size *= v.value("cg_size_factor", 1.0);
  cp.cg_thresh = v.value("cg_thresh", cp.cg_thresh);
  cp.match_max_sq_dist = v.value("match_max_sq_dist", cp.match_max_sq_dist);
  peers::PeerResult pr = peers::correspondenceGrouping(
      model, scene, vp, r_model, m.method == "cg_hough", m.threads, cp, oriented);
  f.params = pairsJson(pr.parameters);
  f.params["scale_rule"] = "tutorial lengths x model resolution / milk.pcd resolution";
  f.params["milk_resolution"] = cp.tutorial_resolution;
  return pr;
}

/// Found::poses and Found::support of `pr`, best (most support) first as ours: Hough and GC
/// return their clusters unsorted. The scores are the support: the correspondences (CG) or
/// inliers (FPFH) behind the pose.
void takeBySupport(const peers::PeerResult& pr, Found& f) {
  for (const auto& i : pr.instances) {
    f.poses.push_back(i.T_scene_model);
    f.support.push_back(i.support);
  }
  std::vector<std::size_t> order(f.poses.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return f.support[a] > f.support[b]; });
  std::vector<Eigen::Matrix4f> poses;
  std::vector<int> support;
  for (std::size_t i : order) {
    poses.push_back(f.poses[i]);
    support.push_back(f.support[i]);
  }
  f.poses = poses;
  f.support = support;
  f.scores.assign(support.begin(), support.end());
}

}  // namespace

Found runPclPeer(const MethodSpec& m, const Case& c) {
  Found f;
  // Inputs as a PCL user has them: the scene's points, the model's points (CAD meshes sampled
  // at the scene's resolution) with outward normals. Preparation is not timed.
  const float r_scene = c.scene.resolution();
  const peers::Cloud::Ptr model = peerModel(c.model, r_scene, m.threads);
  const peers::Cloud::Ptr scene = positionsCloud(c.scene, false);
  // Scene normals: PCL's viewpoint rule where the file gives the sensor; else (PLY scans) they
  // are turned like ours, so that no peer loses on orientation alone.
  const peers::Cloud::Ptr oriented =
      c.scene.viewpoint ? peers::Cloud::Ptr() : positionsCloud(c.scene, true);
  const Eigen::Vector3f vp = c.scene.viewpoint.value_or(Eigen::Vector3f::Zero());
  const peers::PeerResult pr = m.method == "fpfh" ? runFpfh(m, model, scene, vp, oriented, f)
                                                  : runCg(m, model, scene, vp, oriented, f);
  f.params["model_points"] = model->size();
  f.params["scene_points"] = scene->size();
  f.params["threads"] = m.threads;
  f.params["scene_normals"] = c.scene.viewpoint ? "recomputed, toward the file's viewpoint"
                                                : "recomputed, oriented like ours";
  f.seconds = pr.seconds;
  takeBySupport(pr, f);
  f.stages = pairsJson(pr.stages);
  f.counts = pairsJson(pr.counts);
  return f;
}

Found runPpf(const MethodSpec& m, const Case& c) {
  Found f;
  // OpenCV's PPF: the model as the other peers get it, the scene's points with their normals
  // (toward the scanner: a TLS mesh has them; a cloud's are PCA normals turned like ours).
  if (!peers::ppfAvailable()) {
    f.reason = "not built: no OpenCV surface_matching (libopencv-contrib-dev)";
    return f;
  }
  const peers::Cloud::Ptr model = peerModel(c.model, c.scene.resolution(), m.threads);
  const peers::Cloud::Ptr scene = positionsCloud(c.scene, true);
  const peers::PeerResult pr = peers::ppfMatch(model, scene, m.threads);
  f.seconds = pr.seconds;
  for (const auto& i : pr.instances) {
    f.poses.push_back(i.T_scene_model);
    f.support.push_back(i.support);
    f.scores.push_back(i.support);  // votes
  }
  f.params = pairsJson(pr.parameters);
  f.params["model_points"] = model->size();
  f.params["scene_points"] = scene->size();
  f.params["threads"] = m.threads;
  f.stages = pairsJson(pr.stages);
  f.counts = pairsJson(pr.counts);
  return f;
}

}  // namespace pcl_spinrec::bench
