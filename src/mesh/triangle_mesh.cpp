#include "pcl_spinrec/core/triangle_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace pcl_spinrec {
namespace {

std::uint64_t edgeKey(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

// Union-find with path halving; used for connected components.
struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index is the root
  }
  std::vector<int> parent;
};

bool isFinite(const Eigen::Vector3f& p) { return p.allFinite(); }

}  // namespace

std::string MeshCleanReport::summary() const {
  std::ostringstream out;
  const char* sep = "";
  auto item = [&](std::size_t n, const char* what) {
    if (n == 0) return;
    out << sep << n << ' ' << what;
    sep = "; ";
  };
  item(nonfinite_vertices, "non-finite vertices dropped");
  item(nonfinite_triangles, "triangles on non-finite vertices dropped");
  item(out_of_range_triangles, "triangles with out-of-range indices dropped");
  item(degenerate_triangles, "degenerate triangles dropped");
  item(duplicate_triangles, "duplicate triangles dropped");
  item(merged_vertices, "coincident vertices merged");
  item(non_manifold_edges, "non-manifold edges (kept)");
  item(isolated_vertices, "isolated vertices (kept)");
  const std::string text = out.str();
  return text.empty() ? std::string("clean") : text;
}

TriangleMesh::TriangleMesh(std::vector<Eigen::Vector3f> vertices,
                           std::vector<Eigen::Vector3i> triangles)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
  buildTopology();
}

bool TriangleMesh::setNormals(std::vector<Eigen::Vector3f> normals) {
  if (normals.size() != vertices_.size()) return false;
  normals_ = std::move(normals);
  return true;
}

namespace {

/// Half-edge (k, k+1) of a triangle, keyed by its undirected edge.
struct HalfEdge {
  std::uint64_t key;
  int triangle;
  int corner;
};

int edgeFirst(std::uint64_t key) { return static_cast<int>(key >> 32); }
int edgeSecond(std::uint64_t key) { return static_cast<int>(key & 0xffffffffu); }

/// Vertex -> triangle incidence (CSR).
void buildVertexTriangles(const std::vector<Eigen::Vector3i>& triangles, int num_v,
                          std::vector<int>& offsets, std::vector<int>& indices) {
  offsets.assign(num_v + 1, 0);
  for (const auto& tri : triangles)
    for (int k = 0; k < 3; ++k) ++offsets[tri[k] + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  indices.resize(offsets.back());
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t)
    for (int k = 0; k < 3; ++k) indices[fill[triangles[t][k]]++] = t;
}

/// Every half-edge, sorted by undirected edge key (then triangle): the half-edges of one edge
/// are adjacent, which gives boundary, manifold and non-manifold edges.
std::vector<HalfEdge> sortedHalfEdges(const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(triangles.size() * 3);
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t)
    for (int k = 0; k < 3; ++k)
      half_edges.push_back({edgeKey(triangles[t][k], triangles[t][(k + 1) % 3]), t, k});
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : a.triangle < b.triangle;
  });
  return half_edges;
}

/// One-rings (CSR), each sorted ascending, from the sorted half-edges and the vertex degrees.
void buildOneRings(const std::vector<HalfEdge>& half_edges, const std::vector<int>& degree,
                   std::vector<int>& offsets, std::vector<int>& indices) {
  const int num_v = static_cast<int>(degree.size());
  offsets.assign(num_v + 1, 0);
  for (int v = 0; v < num_v; ++v) offsets[v + 1] = offsets[v] + degree[v];
  indices.resize(offsets.back());
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t i = 0; i < half_edges.size(); ++i) {
    if (i > 0 && half_edges[i].key == half_edges[i - 1].key) continue;
    const int va = edgeFirst(half_edges[i].key), vb = edgeSecond(half_edges[i].key);
    indices[fill[va]++] = vb;
    indices[fill[vb]++] = va;
  }
  for (int v = 0; v < num_v; ++v)
    std::sort(indices.begin() + offsets[v], indices.begin() + offsets[v + 1]);
}

/// Connected components of the vertices, numbered in order of their smallest vertex index;
/// returns their number.
int labelComponents(const std::vector<Eigen::Vector3i>& triangles, int num_v,
                    std::vector<int>& vertex_component) {
  DisjointSets sets(num_v);
  for (const auto& tri : triangles) {
    sets.unite(tri[0], tri[1]);
    sets.unite(tri[0], tri[2]);
  }
  vertex_component.assign(num_v, -1);
  std::vector<int> root_label(num_v, -1);
  int count = 0;
  for (int v = 0; v < num_v; ++v) {
    const int root = sets.find(v);
    if (root_label[root] < 0) root_label[root] = count++;
    vertex_component[v] = root_label[root];
  }
  return count;
}

/// The median of `values` (reordered), 0 for none.
float medianOf(std::vector<float>& values) {
  if (values.empty()) return 0.f;
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

void TriangleMesh::buildTopology() {
  const int num_v = static_cast<int>(vertices_.size());
  const int num_t = static_cast<int>(triangles_.size());
  buildVertexTriangles(triangles_, num_v, vt_offsets_, vt_indices_);
  const std::vector<HalfEdge> half_edges = sortedHalfEdges(triangles_);

  triangle_neighbors_.assign(num_t, Eigen::Vector3i::Constant(-1));
  boundary_edges_ = non_manifold_edges_ = num_edges_ = 0;
  std::vector<int> degree(num_v, 0);
  std::vector<float> edge_lengths;
  edge_lengths.reserve(half_edges.size() / 2 + 1);
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i + 1;
    while (j < half_edges.size() && half_edges[j].key == half_edges[i].key) ++j;
    const std::size_t count = j - i;
    ++num_edges_;
    if (count == 1) ++boundary_edges_;
    if (count > 2) ++non_manifold_edges_;
    // Link each half-edge to the next one of the group (cyclic); for manifold edges these are
    // the two sides, for non-manifold fans it keeps every triangle connected to the fan.
    if (count >= 2) {
      for (std::size_t a = i; a < j; ++a) {
        const HalfEdge& next = half_edges[a + 1 < j ? a + 1 : i];
        triangle_neighbors_[half_edges[a].triangle][half_edges[a].corner] = next.triangle;
      }
    }
    const int va = edgeFirst(half_edges[i].key), vb = edgeSecond(half_edges[i].key);
    ++degree[va];
    ++degree[vb];
    edge_lengths.push_back((vertices_[va] - vertices_[vb]).norm());
    i = j;
  }
  buildOneRings(half_edges, degree, neighbor_offsets_, neighbor_indices_);

  num_components_ = labelComponents(triangles_, num_v, vertex_component_);
  triangle_component_.resize(num_t);
  for (int t = 0; t < num_t; ++t) triangle_component_[t] = vertex_component_[triangles_[t][0]];
  component_boundary_edges_.assign(num_components_, 0);
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i + 1;
    while (j < half_edges.size() && half_edges[j].key == half_edges[i].key) ++j;
    if (j - i == 1) ++component_boundary_edges_[triangle_component_[half_edges[i].triangle]];
    i = j;
  }
  resolution_ = medianOf(edge_lengths);
}

IndexRange TriangleMesh::vertexNeighbors(int v) const {
  const int* base = neighbor_indices_.data();
  return {base + neighbor_offsets_[v], base + neighbor_offsets_[v + 1]};
}

IndexRange TriangleMesh::vertexTriangles(int v) const {
  const int* base = vt_indices_.data();
  return {base + vt_offsets_[v], base + vt_offsets_[v + 1]};
}

float TriangleMesh::triangleArea(int t) const {
  const auto& tri = triangles_[t];
  return 0.5f * (vertices_[tri[1]] - vertices_[tri[0]])
                    .cross(vertices_[tri[2]] - vertices_[tri[0]])
                    .norm();
}

double TriangleMesh::totalArea() const {
  double area = 0.0;
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t) area += triangleArea(t);
  return area;
}

Eigen::Vector3f TriangleMesh::faceNormal(int t) const {
  const auto& tri = triangles_[t];
  const Eigen::Vector3f n =
      (vertices_[tri[1]] - vertices_[tri[0]]).cross(vertices_[tri[2]] - vertices_[tri[0]]);
  const float len = n.norm();
  return len > 0.f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
}

void TriangleMesh::computeVertexNormals() {
  // The cross product's length is twice the area: summing it weights faces by area.
  std::vector<Eigen::Vector3d> sums(vertices_.size(), Eigen::Vector3d::Zero());
  for (const auto& tri : triangles_) {
    const Eigen::Vector3d a = vertices_[tri[0]].cast<double>();
    const Eigen::Vector3d n =
        (vertices_[tri[1]].cast<double>() - a).cross(vertices_[tri[2]].cast<double>() - a);
    for (int k = 0; k < 3; ++k) sums[tri[k]] += n;
  }
  normals_.resize(vertices_.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t v = 0; v < vertices_.size(); ++v) {
    const double len = sums[v].norm();
    normals_[v] =
        len > 0.0 ? Eigen::Vector3f((sums[v] / len).cast<float>()) : Eigen::Vector3f::Constant(nan);
  }
}

void TriangleMesh::orientNormalsToward(const Eigen::Vector3f& viewpoint) {
  if (!hasNormals()) computeVertexNormals();
  for (std::size_t v = 0; v < vertices_.size(); ++v)
    if (normals_[v].dot(viewpoint - vertices_[v]) < 0.f) normals_[v] = -normals_[v];
}

std::size_t TriangleMesh::orientOutward() {
  // Signed volume per component (divergence theorem), about the component's first vertex so
  // that large coordinates do not cancel.
  std::vector<double> volume(num_components_, 0.0);
  std::vector<int> anchor(num_components_, -1);
  for (int v = 0; v < static_cast<int>(vertices_.size()); ++v)
    if (anchor[vertex_component_[v]] < 0) anchor[vertex_component_[v]] = v;
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t) {
    const int c = triangle_component_[t];
    const Eigen::Vector3d o = vertices_[anchor[c]].cast<double>();
    const auto& tri = triangles_[t];
    const Eigen::Vector3d a = vertices_[tri[0]].cast<double>() - o;
    const Eigen::Vector3d b = vertices_[tri[1]].cast<double>() - o;
    const Eigen::Vector3d d = vertices_[tri[2]].cast<double>() - o;
    volume[c] += a.dot(b.cross(d)) / 6.0;
  }
  std::vector<char> flip(num_components_, 0);
  std::size_t flipped = 0;
  for (int c = 0; c < num_components_; ++c) {
    if (isComponentClosed(c) && volume[c] < 0.0) {
      flip[c] = 1;
      ++flipped;
    }
  }
  flipWinding(flip);
  computeVertexNormals();
  return flipped;
}

void TriangleMesh::flipComponentWinding(const std::vector<char>& flip) {
  if (flip.size() < static_cast<std::size_t>(num_components_)) return;
  if (flipWinding(flip) && hasNormals()) computeVertexNormals();
}

bool TriangleMesh::flipWinding(const std::vector<char>& flip) {
  bool any = false;
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t) {
    if (!flip[triangle_component_[t]]) continue;
    any = true;
    std::swap(triangles_[t][1], triangles_[t][2]);
    // Corner swap 1<->2 turns edges (0,1),(1,2),(2,0) into (0,2),(2,1),(1,0). The rest of the
    // topology (incidence, one-rings, components, edges) does not depend on the winding.
    const Eigen::Vector3i old = triangle_neighbors_[t];
    triangle_neighbors_[t] = Eigen::Vector3i(old[2], old[1], old[0]);
  }
  return any;
}

namespace {

/// Drops non-finite vertices; returns the old -> new index map (-1: dropped).
std::vector<int> dropNonfiniteVertices(std::vector<Eigen::Vector3f>& vertices,
                                       MeshCleanReport& report) {
  std::vector<int> remap(vertices.size(), -1);
  int kept = 0;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (isFinite(vertices[v])) {
      remap[v] = kept;
      vertices[kept++] = vertices[v];
    } else {
      ++report.nonfinite_vertices;
    }
  }
  vertices.resize(kept);
  return remap;
}

/// The triangles with valid indices, finite corners and non-zero area, remapped.
std::vector<Eigen::Vector3i> validTriangles(const std::vector<Eigen::Vector3i>& triangles,
                                            const std::vector<int>& remap,
                                            const std::vector<Eigen::Vector3f>& vertices,
                                            MeshCleanReport& report) {
  const int num_v = static_cast<int>(remap.size());
  std::vector<Eigen::Vector3i> good;
  good.reserve(triangles.size());
  for (const auto& tri : triangles) {
    if ((tri.array() < 0).any() || (tri.array() >= num_v).any()) {
      ++report.out_of_range_triangles;
      continue;
    }
    const Eigen::Vector3i mapped(remap[tri[0]], remap[tri[1]], remap[tri[2]]);
    if ((mapped.array() < 0).any()) {
      ++report.nonfinite_triangles;
      continue;
    }
    if (mapped[0] == mapped[1] || mapped[1] == mapped[2] || mapped[0] == mapped[2]) {
      ++report.degenerate_triangles;
      continue;
    }
    const Eigen::Vector3d a = vertices[mapped[0]].cast<double>();
    const Eigen::Vector3d e1 = vertices[mapped[1]].cast<double>() - a;
    const Eigen::Vector3d e2 = vertices[mapped[2]].cast<double>() - a;
    const double scale = std::max(e1.squaredNorm(), e2.squaredNorm());
    if (!(e1.cross(e2).norm() > 1e-12 * scale)) {  // collinear corners: zero area
      ++report.degenerate_triangles;
      continue;
    }
    good.push_back(mapped);
  }
  return good;
}

/// `good` without duplicate triangles (the same three vertices in any order; the first kept).
std::vector<Eigen::Vector3i> withoutDuplicates(const std::vector<Eigen::Vector3i>& good,
                                               MeshCleanReport& report) {
  std::vector<std::pair<std::array<int, 3>, int>> keys(good.size());
  for (std::size_t t = 0; t < good.size(); ++t) {
    std::array<int, 3> k{good[t][0], good[t][1], good[t][2]};
    std::sort(k.begin(), k.end());
    keys[t] = {k, static_cast<int>(t)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<char> duplicate(good.size(), 0);
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) duplicate[keys[i].second] = 1;
  std::vector<Eigen::Vector3i> unique;
  for (std::size_t t = 0; t < good.size(); ++t) {
    if (duplicate[t])
      ++report.duplicate_triangles;
    else
      unique.push_back(good[t]);
  }
  return unique;
}

/// Counts (does not remove) isolated vertices and non-manifold edges.
void countTopologyDefects(std::size_t num_vertices, const std::vector<Eigen::Vector3i>& triangles,
                          MeshCleanReport& report) {
  std::vector<char> used(num_vertices, 0);
  std::vector<std::uint64_t> edges;
  edges.reserve(triangles.size() * 3);
  for (const auto& tri : triangles) {
    for (int k = 0; k < 3; ++k) {
      used[tri[k]] = 1;
      edges.push_back(edgeKey(tri[k], tri[(k + 1) % 3]));
    }
  }
  report.isolated_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i > 2) ++report.non_manifold_edges;
    i = j;
  }
}

}  // namespace

MeshCleanReport cleanTriangleSoup(std::vector<Eigen::Vector3f>& vertices,
                                  std::vector<Eigen::Vector3i>& triangles) {
  MeshCleanReport report;
  const std::vector<int> remap = dropNonfiniteVertices(vertices, report);
  triangles = withoutDuplicates(validTriangles(triangles, remap, vertices, report), report);
  countTopologyDefects(vertices.size(), triangles, report);
  return report;
}

namespace {

/// Exact duplicates: equal coordinates (+0 and -0 are equal; a vertex with a NaN coordinate
/// equals none). Fills `remap` (old -> new) and `merged` (the distinct vertices, in order of
/// first appearance). An open-addressing table of indices into `merged`: one probe sequence a
/// vertex, no allocation per entry (a scan's tens of millions of vertices).
void mergeExactDuplicates(const std::vector<Eigen::Vector3f>& vertices, std::vector<int>& remap,
                          std::vector<Eigen::Vector3f>& merged) {
  std::size_t capacity = 16;
  while (capacity < 2 * vertices.size()) capacity <<= 1;
  const std::size_t mask = capacity - 1;
  std::vector<int> table(capacity, -1);
  auto hashOf = [](const Eigen::Vector3f& p) {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (int c = 0; c < 3; ++c) {
      const float folded = p[c] + 0.f;  // -0 -> +0
      std::uint32_t bits = 0;
      std::memcpy(&bits, &folded, sizeof bits);
      h = (h ^ bits) * 0xff51afd7ed558ccdull;
      h ^= h >> 32;
    }
    return static_cast<std::size_t>(h);
  };
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const Eigen::Vector3f& p = vertices[v];
    if (p.hasNaN()) {  // equal to nothing, itself included
      remap[v] = static_cast<int>(merged.size());
      merged.push_back(p);
      continue;
    }
    std::size_t h = hashOf(p) & mask;
    while (table[h] >= 0 &&
           !(merged[static_cast<std::size_t>(table[h])].array() == p.array()).all())
      h = (h + 1) & mask;
    if (table[h] < 0) {
      table[h] = static_cast<int>(merged.size());
      merged.push_back(p);
    }
    remap[v] = table[h];
  }
}

/// Vertices within `tolerance` (> 0) of an earlier kept one are merged into it: grid hashing
/// with cell = tolerance, so a match lies in one of the 27 surrounding cells.
void mergeWithinTolerance(const std::vector<Eigen::Vector3f>& vertices, float tolerance,
                          std::vector<int>& remap, std::vector<Eigen::Vector3f>& merged) {
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  cells.reserve(vertices.size());
  auto cellKey = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return (i & 0x1fffff) | ((j & 0x1fffff) << 21) | ((k & 0x1fffff) << 42);
  };
  // Cell coordinate of one axis. Far-out coordinates (p / tolerance beyond 2^62, e.g. 1e30 m
  // at a 1e-3 tolerance) clamp instead of overflowing the integer conversion: they may share
  // a cell with other far-out points, and the distance test below still decides the match.
  auto cellOf = [tolerance](float x) {
    constexpr double kLimit = 4.6e18;  // < 2^62, so that ci + di cannot overflow either
    const double c = std::floor(static_cast<double>(x) / static_cast<double>(tolerance));
    return static_cast<std::int64_t>(std::max(-kLimit, std::min(c, kLimit)));
  };
  const float tol2 = tolerance * tolerance;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const Eigen::Vector3f& p = vertices[v];
    if (!p.allFinite()) {
      // Never merged (NaN has no cell); cleanTriangleSoup() drops it and its triangles.
      remap[v] = static_cast<int>(merged.size());
      merged.push_back(p);
      continue;
    }
    const std::int64_t ci = cellOf(p.x()), cj = cellOf(p.y()), ck = cellOf(p.z());
    int match = -1;
    for (int di = -1; di <= 1 && match < 0; ++di)
      for (int dj = -1; dj <= 1 && match < 0; ++dj)
        for (int dk = -1; dk <= 1 && match < 0; ++dk) {
          auto it = cells.find(cellKey(ci + di, cj + dj, ck + dk));
          if (it == cells.end()) continue;
          for (int m : it->second)
            if ((merged[m] - p).squaredNorm() <= tol2) {
              match = m;
              break;
            }
        }
    if (match < 0) {
      match = static_cast<int>(merged.size());
      merged.push_back(p);
      cells[cellKey(ci, cj, ck)].push_back(match);
    }
    remap[v] = match;
  }
}

}  // namespace

std::size_t mergeCoincidentVertices(std::vector<Eigen::Vector3f>& vertices,
                                    std::vector<Eigen::Vector3i>& triangles, float tolerance) {
  const int num_v = static_cast<int>(vertices.size());
  std::vector<int> remap(num_v, -1);
  std::vector<Eigen::Vector3f> merged;
  merged.reserve(vertices.size());
  if (!(tolerance > 0.f))
    mergeExactDuplicates(vertices, remap, merged);
  else
    mergeWithinTolerance(vertices, tolerance, remap, merged);

  const std::size_t merged_away = vertices.size() - merged.size();
  vertices = std::move(merged);
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(triangles.size());
  for (const auto& tri : triangles) {
    if ((tri.array() < 0).any() || (tri.array() >= num_v).any()) {
      kept.push_back(tri);  // left for cleanTriangleSoup() to count and drop
      continue;
    }
    const Eigen::Vector3i m(remap[tri[0]], remap[tri[1]], remap[tri[2]]);
    if (m[0] != m[1] && m[1] != m[2] && m[0] != m[2]) kept.push_back(m);
  }
  triangles = std::move(kept);
  return merged_away;
}

}  // namespace pcl_spinrec
