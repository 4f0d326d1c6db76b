// Planar-region point filtering (paper §4.5).
#include "pcl_spinrec/core/planar_regions.h"
#include "pcl_spinrec/core/resource_guard.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

namespace pcl_spinrec {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool finiteNonZero(const Eigen::Vector3f& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()) &&
         v.squaredNorm() > 0.f;
}

// Step 2 on the normals listed in `members` (unit, finite). Writes local labels into `labels`
// (indexed like `members`) and returns the cluster directions and sizes.
struct SubsetClusters {
  std::vector<int> labels;
  std::vector<Eigen::Vector3f> directions;
  std::vector<std::size_t> sizes;
  int iterations = 0;
  bool converged = false;
};

// Final clusters of `out.labels` (indexed like `members`, values index `seeds`): empty ones
// dropped, directions the means of their normals (sums in vertex order; a seed where opposite
// normals cancel), labels renumbered to the kept clusters.
void finishClusters(const std::vector<Eigen::Vector3f>& unit_normals,
                    const std::vector<int>& members, const std::vector<Eigen::Vector3f>& seeds,
                    SubsetClusters& out) {
  std::vector<Eigen::Vector3d> sums(seeds.size(), Eigen::Vector3d::Zero());
  std::vector<std::size_t> counts(seeds.size(), 0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    sums[out.labels[i]] += unit_normals[members[i]].cast<double>();
    ++counts[out.labels[i]];
  }
  std::vector<int> compact(seeds.size(), -1);
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    if (counts[s] == 0) continue;
    compact[s] = static_cast<int>(out.directions.size());
    const double norm = sums[s].norm();
    out.directions.push_back(norm > 1e-9 * static_cast<double>(counts[s])
                                 ? Eigen::Vector3f((sums[s] / norm).cast<float>())
                                 : seeds[s]);
    out.sizes.push_back(counts[s]);
  }
  for (std::size_t i = 0; i < members.size(); ++i) out.labels[i] = compact[out.labels[i]];
}

// atan2 form in double: acos of a float dot loses ~3e-4 rad near 0, more than the margin of
// SphereKMeans' bounds.
double sphereAngle(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3d ad = a.cast<double>(), bd = b.cast<double>();
  return std::atan2(ad.cross(bd).norm(), ad.dot(bd));
}

// The k-means of Step 2 on the sphere: the seeds, the assignment and its bounds.
// Hamerly-style bounds (angles obey the triangle inequality on the sphere): `upper` bounds the
// angle to the own seed, `lower` the angle to every other seed. When they stay apart by more
// than the rounding margin the nearest seed cannot have changed and the k dot products are
// skipped; the assignment is exactly the brute-force one.
class SphereKMeans {
 public:
  SphereKMeans(const std::vector<Eigen::Vector3f>& unit_normals, const std::vector<int>& members,
               const NormalClusteringParams& params, std::vector<int>& labels)
      : normals_(unit_normals),
        members_(members),
        n_(static_cast<int>(members.size())),
        labels_(labels),
        seeds_(fibonacciSphere(params.num_seeds)),  // Step 2.1
        cos_merge_(std::cos(params.merge_angle_deg * kPi / 180.0)),
        previous_(members.size(), -1),
        upper_(members.size(), 0.f),
        lower_(members.size(), 0.f) {}

  /// Step 2.2: each vertex to the seed closest to its normal (first of equals: deterministic);
  /// Step 2.3: true when no vertex changed cluster.
  bool assign(int num_threads) {
    // Threads only for large sets: a pass over the capped 32768 normals takes ~2 ms, and a
    // parallel region per pass costs more than it saves on a loaded machine.
    const int n = n_;
#pragma omp parallel for schedule(static) num_threads(num_threads) if (n > 100000)
    for (int i = 0; i < n; ++i) assignOne(i);
    bounds_valid_ = true;
    return labels_ == previous_;
  }

  /// New seeds: the normalised mean of each cluster's normals (sums in vertex order), seeds
  /// closer than t merged (Step 2.4), and the bounds widened by how far the seeds moved
  /// (Step 2.5: the next assignment is compared with this one expressed in the new clusters).
  void updateSeeds() {
    std::vector<Eigen::Vector3d> sums;
    std::vector<std::size_t> counts;
    clusterSums(sums, counts);
    std::vector<int> target(seeds_.size(), -1);  // old cluster -> surviving old cluster
    std::vector<int> survivors;
    const std::vector<Eigen::Vector3d> directions =
        mergedDirections(sums, counts, target, survivors);
    std::vector<int> compact(seeds_.size(), -1);
    std::vector<Eigen::Vector3f> next;
    for (const int s : survivors) {
      compact[s] = static_cast<int>(next.size());
      next.push_back(directions[s].cast<float>().normalized());
    }
    // How far each old seed moved to its new (possibly merged) seed; the bounds widen by it.
    std::vector<float> moved(seeds_.size(), 0.f);
    float max_moved = 0.f;
    for (std::size_t s = 0; s < seeds_.size(); ++s) {
      if (target[s] < 0) continue;
      moved[s] = static_cast<float>(sphereAngle(seeds_[s], next[compact[target[s]]])) + 1e-6f;
      max_moved = std::max(max_moved, moved[s]);
    }
    for (int i = 0; i < n_; ++i) {
      upper_[i] += moved[labels_[i]];
      lower_[i] -= max_moved;
      previous_[i] = compact[target[labels_[i]]];
    }
    seeds_ = std::move(next);
  }

  const std::vector<Eigen::Vector3f>& seeds() const { return seeds_; }

 private:
  static constexpr float kMargin = 1e-4f;  // radians, far above the accumulated rounding

  void assignOne(int i) {
    const Eigen::Vector3f& normal = normals_[members_[i]];
    if (bounds_valid_) {
      const int own = previous_[i];
      if (upper_[i] + kMargin < lower_[i]) {
        labels_[i] = own;
        return;
      }
      upper_[i] = static_cast<float>(sphereAngle(seeds_[own], normal)) + 1e-6f;
      if (upper_[i] + kMargin < lower_[i]) {
        labels_[i] = own;
        return;
      }
    }
    int best = -1, second = -1;
    float best_dot = -std::numeric_limits<float>::infinity();
    float second_dot = -std::numeric_limits<float>::infinity();
    for (int s = 0; s < static_cast<int>(seeds_.size()); ++s) {
      const float dot = seeds_[s].dot(normal);
      if (dot > best_dot) {
        second_dot = best_dot;
        second = best;
        best_dot = dot;
        best = s;
      } else if (dot > second_dot) {
        second_dot = dot;
        second = s;
      }
    }
    labels_[i] = best;
    upper_[i] = static_cast<float>(sphereAngle(seeds_[best], normal)) + 1e-6f;
    // Slightly high / low so float storage never overstates it; 4 > pi: there is no other seed.
    lower_[i] = second >= 0 ? static_cast<float>(sphereAngle(seeds_[second], normal)) - 1e-6f : 4.f;
  }

  /// Sum of the normals and count of each cluster of the current labels (in vertex order).
  void clusterSums(std::vector<Eigen::Vector3d>& sums, std::vector<std::size_t>& counts) const {
    sums.assign(seeds_.size(), Eigen::Vector3d::Zero());
    counts.assign(seeds_.size(), 0);
    for (int i = 0; i < n_; ++i) {
      sums[labels_[i]] += normals_[members_[i]].cast<double>();
      ++counts[labels_[i]];
    }
  }

  /// Step 2.4: seeds closer than t merge into the first earlier surviving seed; empty ones
  /// drop. Returns each cluster's direction; fills `target` and `survivors`.
  std::vector<Eigen::Vector3d> mergedDirections(std::vector<Eigen::Vector3d>& sums,
                                                std::vector<std::size_t>& counts,
                                                std::vector<int>& target,
                                                std::vector<int>& survivors) const {
    std::vector<Eigen::Vector3d> directions(seeds_.size(), Eigen::Vector3d::Zero());
    for (std::size_t s = 0; s < seeds_.size(); ++s) {
      if (counts[s] == 0) continue;
      const double norm = sums[s].norm();
      // Opposite normals can cancel: keep the seed where it was rather than divide by ~0.
      directions[s] = norm > 1e-9 * static_cast<double>(counts[s]) ? Eigen::Vector3d(sums[s] / norm)
                                                                   : seeds_[s].cast<double>();
      int into = -1;
      for (const int j : survivors) {
        if (directions[j].dot(directions[s]) > cos_merge_) {
          into = j;
          break;
        }
      }
      if (into < 0) {
        target[s] = static_cast<int>(s);
        survivors.push_back(static_cast<int>(s));
        continue;
      }
      target[s] = into;
      sums[into] += sums[s];
      counts[into] += counts[s];
      const double merged_norm = sums[into].norm();
      if (merged_norm > 1e-9 * static_cast<double>(counts[into]))
        directions[into] = sums[into] / merged_norm;
    }
    return directions;
  }

  const std::vector<Eigen::Vector3f>& normals_;
  const std::vector<int>& members_;
  const int n_;
  std::vector<int>& labels_;
  std::vector<Eigen::Vector3f> seeds_;
  const double cos_merge_;
  std::vector<int> previous_;
  std::vector<float> upper_, lower_;
  bool bounds_valid_ = false;
};

SubsetClusters kMeansOnSphere(const std::vector<Eigen::Vector3f>& unit_normals,
                              const std::vector<int>& members, const NormalClusteringParams& params,
                              int num_threads) {
  SubsetClusters out;
  out.labels.assign(members.size(), -1);
  if (members.empty()) return out;
  SphereKMeans kmeans(unit_normals, members, params, out.labels);
  for (int iteration = 1; iteration <= params.max_iterations; ++iteration) {
    out.iterations = iteration;
    if (kmeans.assign(num_threads)) {
      out.converged = true;
      break;
    }
    kmeans.updateSeeds();
  }
  finishClusters(unit_normals, members, kmeans.seeds(), out);
  return out;
}

// Step 2 with the k-means loop on at most params.max_cluster_normals evenly strided members (all
// when 0 or fewer members): every member then goes to the nearest final seed, and the final
// directions are the means of the full clusters.
SubsetClusters clusterSubset(const std::vector<Eigen::Vector3f>& unit_normals,
                             const std::vector<int>& members, const NormalClusteringParams& params,
                             int num_threads) {
  const std::size_t n = members.size();
  const std::size_t cap = static_cast<std::size_t>(params.max_cluster_normals);
  if (cap == 0 || n <= cap) return kMeansOnSphere(unit_normals, members, params, num_threads);
  std::vector<int> strided(cap);
  for (std::size_t j = 0; j < cap; ++j) strided[j] = members[j * n / cap];
  SubsetClusters sub = kMeansOnSphere(unit_normals, strided, params, num_threads);
  SubsetClusters out;
  out.iterations = sub.iterations;
  out.converged = sub.converged;
  out.labels.assign(n, -1);
  const std::vector<Eigen::Vector3f>& seeds = sub.directions;
  const int k = static_cast<int>(seeds.size());
  const int count = static_cast<int>(n);
  // A normal within half the gap between seed s and its nearest other seed has s as its nearest
  // (triangle inequality); try the seed of the nearest strided normal first (neighbours in index
  // order have similar normals on a scan grid), with a margin so the answer is the brute force's.
  std::vector<float> cos_inner(seeds.size(), 2.f);  // 2: no shortcut
  for (int s = 0; s < k; ++s) {
    double gap = kPi;
    for (int t = 0; t < k; ++t)
      if (t != s)
        gap = std::min(
            gap, std::acos(std::clamp(static_cast<double>(seeds[s].dot(seeds[t])), -1.0, 1.0)));
    if (gap > 2e-3) cos_inner[s] = static_cast<float>(std::cos(0.5 * gap - 1e-3));
  }
#pragma omp parallel for schedule(static) num_threads(num_threads)
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3f& normal = unit_normals[members[i]];
    const int guess = sub.labels[static_cast<std::size_t>(i) * cap / n];
    if (seeds[guess].dot(normal) > cos_inner[guess]) {
      out.labels[i] = guess;
      continue;
    }
    int best = 0;
    for (int s = 1; s < k; ++s)
      if (seeds[s].dot(normal) > seeds[best].dot(normal)) best = s;
    out.labels[i] = best;
  }
  finishClusters(unit_normals, members, seeds, out);
  return out;
}

int resolveThreads(int num_threads) {
  return num_threads > 0 ? num_threads : omp_get_max_threads();
}

// Area-weighted vertex normals (the mesh's own when it has them), unit; zero where undefined.
std::vector<Eigen::Vector3f> unitVertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> normals;
  if (mesh.hasNormals()) {
    normals = mesh.normals();
  } else {
    normals.assign(mesh.numVertices(), Eigen::Vector3f::Zero());
    const auto& v = mesh.vertices();
    for (const Eigen::Vector3i& t : mesh.triangles()) {
      const Eigen::Vector3f cross = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
      for (int c = 0; c < 3; ++c) normals[t[c]] += cross;
    }
  }
  for (Eigen::Vector3f& n : normals) {
    if (finiteNonZero(n))
      n.normalize();
    else
      n.setZero();
  }
  return normals;
}

}  // namespace

std::vector<Eigen::Vector3f> fibonacciSphere(int count) {
  std::vector<Eigen::Vector3f> points;
  if (count <= 0) return points;
  points.reserve(static_cast<std::size_t>(count));
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;  // equal-area bands
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    points.emplace_back(static_cast<float>(r * std::cos(phi)),
                        static_cast<float>(r * std::sin(phi)), static_cast<float>(z));
  }
  return points;
}

bool NormalClusteringParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (num_seeds < 1 || num_seeds > (1 << 16))
    return fail("num_seeds must be in [1, 65536] (got " + std::to_string(num_seeds) + ")");
  if (!std::isfinite(merge_angle_deg) || merge_angle_deg < 0.f || merge_angle_deg >= 180.f)
    return fail("merge_angle_deg must be in [0, 180) (got " + std::to_string(merge_angle_deg) +
                ")");
  if (max_iterations < 1)
    return fail("max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")");
  if (max_cluster_normals < 0)
    return fail("max_cluster_normals must be >= 0 (got " + std::to_string(max_cluster_normals) +
                ")");
  return true;
}

NormalClusters clusterNormals(const std::vector<Eigen::Vector3f>& normals,
                              const NormalClusteringParams& params, const ExecutionContext& ctx) {
  NormalClusters out;
  out.labels.assign(normals.size(), -1);
  if (!params.validate() || !ctx.validate()) return out;
  std::vector<Eigen::Vector3f> unit(normals.size(), Eigen::Vector3f::Zero());
  std::vector<int> members;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    if (!finiteNonZero(normals[i])) continue;
    unit[i] = normals[i].normalized();
    members.push_back(static_cast<int>(i));
  }
  SubsetClusters c = clusterSubset(unit, members, params, resolveThreads(ctx.num_threads));
  for (std::size_t i = 0; i < members.size(); ++i) out.labels[members[i]] = c.labels[i];
  out.directions = std::move(c.directions);
  out.sizes = std::move(c.sizes);
  out.iterations = c.iterations;
  out.converged = c.converged || members.empty();
  return out;
}

double PlanarRegions::largestRegionArea() const {
  double best = 0.0;
  for (const double a : region_areas) best = std::max(best, a);
  return best;
}

PlanarRegions extractPlanarRegions(const TriangleMesh& mesh, const PlanarRegionParams& params,
                                   const ExecutionContext& ctx) {
  PlanarRegions out;
  if (!params.validate(&out.error) || !ctx.validate(&out.error)) return out;
  out.ok = true;
  const std::size_t nv = mesh.numVertices();
  const std::size_t nt = mesh.numTriangles();
  out.vertex_clusters.assign(nv, -1);
  out.triangle_regions.assign(nt, -1);
  if (nt == 0) return out;
  const int num_threads = resolveThreads(ctx.num_threads);
  const std::vector<Eigen::Vector3f> normals = unitVertexNormals(mesh);

  // Step 1: the vertices (with a normal, used by a triangle) of each connected component.
  const std::vector<int>& component = mesh.vertexComponents();
  std::vector<std::vector<int>> members(static_cast<std::size_t>(mesh.numComponents()));
  std::vector<char> used(nv, 0);
  for (const Eigen::Vector3i& t : mesh.triangles())
    for (int c = 0; c < 3; ++c) used[t[c]] = 1;
  for (std::size_t v = 0; v < nv; ++v)
    if (used[v] && normals[v].squaredNorm() > 0.f)
      members[component[v]].push_back(static_cast<int>(v));

  // Step 2 per component; cluster ids are offset to be global.
  for (std::size_t c = 0; c < members.size(); ++c) {
    if (members[c].empty()) continue;
    SubsetClusters sc = clusterSubset(normals, members[c], params.clustering, num_threads);
    if (!sc.converged) ++out.unconverged_components;
    out.max_iterations_used = std::max(out.max_iterations_used, sc.iterations);
    const int offset = out.numClusters();
    for (std::size_t i = 0; i < members[c].size(); ++i)
      out.vertex_clusters[members[c][i]] = offset + sc.labels[i];
    for (const Eigen::Vector3f& d : sc.directions) {
      out.cluster_directions.push_back(d);
      out.cluster_components.push_back(static_cast<int>(c));
    }
  }
  if (out.unconverged_components > 0)
    out.warnings.push_back(std::to_string(out.unconverged_components) +
                           " component(s) did not converge in " +
                           std::to_string(params.clustering.max_iterations) + " iterations");

  // Step 3: regions grow across edges over triangles whose three vertices share one cluster.
  const auto& triangles = mesh.triangles();
  auto planarCluster = [&](int t) {
    const Eigen::Vector3i& tri = triangles[t];
    const int c = out.vertex_clusters[tri[0]];
    return (c >= 0 && out.vertex_clusters[tri[1]] == c && out.vertex_clusters[tri[2]] == c) ? c
                                                                                            : -1;
  };
  std::vector<int> stack;
  for (std::size_t seed = 0; seed < nt; ++seed) {
    if (out.triangle_regions[seed] >= 0) continue;
    const int cluster = planarCluster(static_cast<int>(seed));
    if (cluster < 0) continue;
    const int region = static_cast<int>(out.region_areas.size());
    double area = 0.0;
    std::size_t count = 0;
    out.triangle_regions[seed] = region;
    stack.assign(1, static_cast<int>(seed));
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      area += mesh.triangleArea(t);
      ++count;
      const Eigen::Vector3i& adjacent = mesh.triangleNeighbors(t);
      for (int e = 0; e < 3; ++e) {
        const int u = adjacent[e];
        if (u < 0 || out.triangle_regions[u] >= 0 || planarCluster(u) != cluster) continue;
        out.triangle_regions[u] = region;
        stack.push_back(u);
      }
    }
    out.region_areas.push_back(area);
    out.region_clusters.push_back(cluster);
    out.region_triangles.push_back(count);
  }
  return out;
}

ModelPlanarArea modelPlanarArea(const TriangleMesh& model, const PlanarRegionParams& params,
                                const ExecutionContext& ctx) {
  ModelPlanarArea out;
  const PlanarRegions regions = extractPlanarRegions(model, params, ctx);
  out.region_area = regions.largestRegionArea();
  out.model_regions = regions.numRegions();
  // Flat patches: edge-connected triangles within t of the patch's first face normal.
  const double cos_t = std::cos(params.clustering.merge_angle_deg * kPi / 180.0);
  const std::size_t nt = model.numTriangles();
  std::vector<int> patch(nt, -1);
  std::vector<int> stack;
  int patches = 0;
  for (std::size_t seed = 0; seed < nt; ++seed) {
    if (patch[seed] >= 0) continue;
    const Eigen::Vector3f reference = model.faceNormal(static_cast<int>(seed));
    patch[seed] = patches;
    double area = 0.0;
    stack.assign(1, static_cast<int>(seed));
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      area += model.triangleArea(t);
      if (reference.squaredNorm() == 0.f) continue;  // a degenerate face is a patch of its own
      const Eigen::Vector3i& adjacent = model.triangleNeighbors(t);
      for (int e = 0; e < 3; ++e) {
        const int u = adjacent[e];
        if (u < 0 || patch[u] >= 0) continue;
        if (static_cast<double>(model.faceNormal(u).dot(reference)) <= cos_t) continue;
        patch[u] = patches;
        stack.push_back(u);
      }
    }
    ++patches;
    out.flat_patch_area = std::max(out.flat_patch_area, area);
  }
  out.area = std::max(out.region_area, out.flat_patch_area);
  return out;
}

double PlanarFilterResult::removed_fraction() const {
  const std::size_t total = kept.size() + removed.size();
  return total == 0 ? 0.0 : static_cast<double>(removed.size()) / static_cast<double>(total);
}

namespace {

// S_m < S_i; areas equal up to summation rounding (the model itself in the scene) are not larger.
bool exceedsModelArea(double region_area, double max_region_area) {
  return region_area > max_region_area * (1.0 + 1e-9);
}

// Marks the regions with S_i > S_m.
std::vector<char> removedRegions(const PlanarRegions& regions, double max_region_area,
                                 std::size_t& count) {
  std::vector<char> removed(regions.numRegions(), 0);
  count = 0;
  for (std::size_t r = 0; r < removed.size(); ++r) {
    if (exceedsModelArea(regions.region_areas[r], max_region_area)) {
      removed[r] = 1;
      ++count;
    }
  }
  return removed;
}

void keepAll(PlanarFilterResult& out, std::size_t n, const std::string& reason) {
  out.kept.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.kept[i] = static_cast<int>(i);
  out.removed.clear();
  out.filtered = false;
  out.removed_regions = 0;
  out.reason = reason;
}

bool usableArea(double max_region_area, PlanarFilterResult& out, std::size_t n) {
  if (std::isfinite(max_region_area) && max_region_area > 0.0) return true;
  keepAll(out, n,
          "the model has no planar area (S_m = " + std::to_string(max_region_area) +
              "): no scene region can be excluded; nothing removed");
  return false;
}

}  // namespace

PlanarFilterResult filterSamplesByPlanarRegions(const PlanarRegions& scene_regions,
                                                const std::vector<int>& sample_triangles,
                                                double max_region_area) {
  PlanarFilterResult out;
  out.ok = true;
  out.max_region_area = max_region_area;
  const std::size_t n = sample_triangles.size();
  if (!scene_regions.ok) {
    out.ok = false;
    keepAll(out, n, "the scene regions are invalid: " + scene_regions.error);
    return out;
  }
  std::size_t with_triangle = 0;
  for (const int t : sample_triangles) {
    if (t < 0) continue;
    if (static_cast<std::size_t>(t) >= scene_regions.triangle_regions.size()) {
      out.ok = false;
      keepAll(out, n,
              "sample triangle " + std::to_string(t) + " is outside the scene mesh (" +
                  std::to_string(scene_regions.triangle_regions.size()) +
                  " triangles): regions of another mesh?");
      return out;
    }
    ++with_triangle;
  }
  out.untracked_samples = n - with_triangle;
  if (n > 0 && with_triangle == 0) {
    keepAll(out, n,
            "no sample has a source triangle (point-cloud scene?): planar regions need a "
            "triangle mesh; nothing removed");
    return out;
  }
  if (!usableArea(max_region_area, out, n)) return out;
  const std::vector<char> removed =
      removedRegions(scene_regions, max_region_area, out.removed_regions);
  for (std::size_t i = 0; i < n; ++i) {
    const int t = sample_triangles[i];
    const int region = t < 0 ? -1 : scene_regions.triangle_regions[t];
    if (region >= 0 && removed[region])
      out.removed.push_back(static_cast<int>(i));
    else
      out.kept.push_back(static_cast<int>(i));
  }
  out.filtered = true;
  return out;
}

PlanarFilterResult filterVerticesByPlanarRegions(const TriangleMesh& scene,
                                                 const PlanarRegions& scene_regions,
                                                 double max_region_area) {
  PlanarFilterResult out;
  out.ok = true;
  out.max_region_area = max_region_area;
  const std::size_t n = scene.numVertices();
  if (!scene_regions.ok || scene_regions.triangle_regions.size() != scene.numTriangles()) {
    out.ok = false;
    keepAll(out, n,
            scene_regions.ok ? "the regions were computed on another mesh (triangle counts differ)"
                             : "the scene regions are invalid: " + scene_regions.error);
    return out;
  }
  if (scene.empty()) {
    keepAll(out, n, "the scene has no triangles (point cloud?): planar regions need a mesh");
    return out;
  }
  if (!usableArea(max_region_area, out, n)) return out;
  const std::vector<char> removed =
      removedRegions(scene_regions, max_region_area, out.removed_regions);
  for (std::size_t v = 0; v < n; ++v) {
    bool drop = false;
    for (const int t : scene.vertexTriangles(static_cast<int>(v))) {
      const int region = scene_regions.triangle_regions[t];
      if (region >= 0 && removed[region]) {
        drop = true;
        break;
      }
    }
    (drop ? out.removed : out.kept).push_back(static_cast<int>(v));
  }
  out.filtered = true;
  return out;
}

PlanarFilterResult planarRegionFilter(const TriangleMesh& scene,
                                      const std::vector<int>& sample_triangles,
                                      const TriangleMesh& model, const PlanarRegionParams& params,
                                      const ExecutionContext& ctx) {
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
    PlanarFilterResult out;
    keepAll(out, sample_triangles.size(), "invalid params: " + why);
    return out;
  }
  const double s_m = modelPlanarArea(model, params, ctx).area;
  return filterSamplesByPlanarRegions(extractPlanarRegions(scene, params, ctx), sample_triangles,
                                      s_m);
}

std::vector<Rgb> regionTriangleColors(const PlanarRegions& regions, double max_region_area) {
  // A fixed, well-separated palette (no randomness: pictures are reproducible).
  static const Rgb kPalette[] = {
      {31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {148, 103, 189},
      {140, 86, 75},   {227, 119, 194}, {188, 189, 34},  {23, 190, 207},
      {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {197, 176, 213},
      {196, 156, 148}, {247, 182, 210}, {219, 219, 141}, {158, 218, 229}};
  constexpr std::size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
  const Rgb grey{170, 170, 170};
  const Rgb red{214, 39, 40};
  std::vector<Rgb> colors(regions.triangle_regions.size(), grey);
  for (std::size_t t = 0; t < colors.size(); ++t) {
    const int r = regions.triangle_regions[t];
    if (r < 0) continue;
    const bool removed =
        max_region_area >= 0.0 &&
        exceedsModelArea(regions.region_areas[static_cast<std::size_t>(r)], max_region_area);
    colors[t] = removed ? red : kPalette[static_cast<std::size_t>(r) % kPaletteSize];
  }
  return colors;
}

bool savePlanarRegionsPLY(const std::string& path, const TriangleMesh& mesh,
                          const PlanarRegions& regions, double max_region_area,
                          std::string* error) {
  auto fail = [&](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  if (regions.triangle_regions.size() != mesh.numTriangles())
    return fail("regions have " + std::to_string(regions.triangle_regions.size()) +
                " triangles, the mesh " + std::to_string(mesh.numTriangles()));
  const std::vector<Rgb> face_colors = regionTriangleColors(regions, max_region_area);
  std::vector<Rgb> vertex_colors(mesh.numVertices(), Rgb{170, 170, 170});
  std::vector<char> coloured(mesh.numVertices(), 0);
  const auto& triangles = mesh.triangles();
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (regions.triangle_regions[t] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      const int v = triangles[t][c];
      if (coloured[v]) continue;
      coloured[v] = 1;
      vertex_colors[v] = face_colors[t];
    }
  }
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) return fail("cannot open '" + temporary + "' for writing");
    file << "ply\nformat binary_little_endian 1.0\ncomment pcl_spinrec planar regions (paper "
            "Fig. 8)\nelement vertex "
         << mesh.numVertices()
         << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
            "property uchar green\nproperty uchar blue\nelement face "
         << mesh.numTriangles()
         << "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
            "property uchar blue\nend_header\n";
    // Byte-wise little-endian output, whatever the host order.
    auto put32 = [&](std::uint32_t bits) {
      const char bytes[4] = {
          static_cast<char>(bits & 0xffu), static_cast<char>((bits >> 8) & 0xffu),
          static_cast<char>((bits >> 16) & 0xffu), static_cast<char>((bits >> 24) & 0xffu)};
      file.write(bytes, 4);
    };
    auto putRgb = [&](const Rgb& rgb) { file.write(reinterpret_cast<const char*>(rgb.data()), 3); };
    for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
      for (int k = 0; k < 3; ++k) {
        std::uint32_t bits;
        const float value = mesh.vertices()[v][k];
        static_assert(sizeof(bits) == sizeof(value), "float must be 32 bits");
        std::memcpy(&bits, &value, sizeof(bits));
        put32(bits);
      }
      putRgb(vertex_colors[v]);
    }
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      file.put(3);
      for (int c = 0; c < 3; ++c) put32(static_cast<std::uint32_t>(triangles[t][c]));
      putRgb(face_colors[t]);
    }
    if (!file.flush()) return fail("write error on '" + temporary + "'");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    return fail("cannot rename '" + temporary + "' to '" + path + "'");
  }
  return true;
}

}  // namespace pcl_spinrec
