#pragma once
/// \file triangle_mesh.h
/// The mesh model every stage works on (paper §3: inputs are triangle meshes). std + Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_spinrec {

/// A contiguous, read-only run of indices (a C++17 stand-in for std::span<const int>).
struct IndexRange {
  const int* first = nullptr;
  const int* last = nullptr;
  const int* begin() const { return first; }
  const int* end() const { return last; }
  std::size_t size() const { return static_cast<std::size_t>(last - first); }
  bool empty() const { return first == last; }
  int operator[](std::size_t i) const { return first[i]; }
};

/// What cleaning a raw vertex/triangle soup dropped or found (nothing is dropped silently).
struct MeshCleanReport {
  std::size_t nonfinite_vertices = 0;      ///< vertices with NaN/Inf coordinates (dropped)
  std::size_t out_of_range_triangles = 0;  ///< triangles with an index outside [0, V) (dropped)
  std::size_t nonfinite_triangles = 0;     ///< triangles using a non-finite vertex (dropped)
  std::size_t degenerate_triangles = 0;    ///< repeated index or zero area (dropped)
  std::size_t duplicate_triangles = 0;     ///< same vertex set as an earlier triangle (dropped)
  std::size_t merged_vertices = 0;         ///< vertices merged into a coincident one
  std::size_t non_manifold_edges = 0;      ///< edges shared by more than two triangles (kept)
  std::size_t isolated_vertices = 0;       ///< vertices used by no triangle (kept)
  /// One-line human summary, e.g. "dropped 3 degenerate triangles; 2 non-manifold edges".
  std::string summary() const;
};

/// Triangle mesh with vertex normals and the topology the stages need: vertex one-rings,
/// vertex->triangle incidence, triangle adjacency across edges, connected components and the
/// mesh resolution. Topology is built once by the constructor; positions may be edited in place
/// through mutableVertices() without invalidating it.
///
/// Units are the input's units. Triangles are counter-clockwise seen from the side their normal
/// points to.
class TriangleMesh {
 public:
  TriangleMesh() = default;
  /// Takes vertices and triangles as they are: indices must be valid (see cleanTriangleSoup()).
  TriangleMesh(std::vector<Eigen::Vector3f> vertices, std::vector<Eigen::Vector3i> triangles);

  std::size_t numVertices() const { return vertices_.size(); }
  std::size_t numTriangles() const { return triangles_.size(); }
  bool empty() const { return triangles_.empty(); }

  const std::vector<Eigen::Vector3f>& vertices() const { return vertices_; }
  std::vector<Eigen::Vector3f>& mutableVertices() { return vertices_; }
  const std::vector<Eigen::Vector3i>& triangles() const { return triangles_; }

  /// Unit vertex normals; empty until computeVertexNormals() or setNormals().
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }
  bool hasNormals() const { return !normals_.empty() && normals_.size() == vertices_.size(); }
  /// Replaces the normals (size must equal numVertices(); returns false otherwise).
  bool setNormals(std::vector<Eigen::Vector3f> normals);

  /// Area-weighted face normals summed at each vertex and normalised. Isolated vertices get NaN.
  void computeVertexNormals();
  /// Flips normals (not triangles) so that each points toward `viewpoint` (scan data).
  void orientNormalsToward(const Eigen::Vector3f& viewpoint);
  /// For closed models: flips the triangles (and normals) of every component whose signed volume
  /// is negative, so normals point outward. Open components are left as they are. Returns the
  /// number of components flipped.
  std::size_t orientOutward();
  /// Reverses the winding of the triangles of every component c with flip[c] != 0 (corners 1 and
  /// 2 swapped) and updates the topology in place: the same mesh as one built anew from the
  /// flipped triangles, without the rebuild. Normals, when there are any, are recomputed.
  /// `flip` holds numComponents() entries (a shorter one flips nothing).
  void flipComponentWinding(const std::vector<char>& flip);

  /// Vertices sharing an edge with v (the one-ring), sorted ascending.
  IndexRange vertexNeighbors(int v) const;
  /// Triangles using vertex v.
  IndexRange vertexTriangles(int v) const;
  /// For triangle t, the triangle across edge k (edge k joins corner k and corner (k+1)%3);
  /// -1 on a boundary. On a non-manifold edge, one of the other triangles.
  const Eigen::Vector3i& triangleNeighbors(int t) const { return triangle_neighbors_[t]; }

  /// Connected component of each vertex / triangle (0-based; isolated vertices get their own).
  const std::vector<int>& vertexComponents() const { return vertex_component_; }
  const std::vector<int>& triangleComponents() const { return triangle_component_; }
  int numComponents() const { return num_components_; }

  std::size_t numBoundaryEdges() const { return boundary_edges_; }
  std::size_t numNonManifoldEdges() const { return non_manifold_edges_; }
  std::size_t numEdges() const { return num_edges_; }
  /// True when component c has no boundary edge (a closed surface).
  bool isComponentClosed(int c) const { return component_boundary_edges_[c] == 0; }

  /// Median edge length (input units): the mesh resolution that length defaults derive from.
  /// 0 for a mesh without triangles.
  float resolution() const { return resolution_; }

  /// Area of triangle t and of the whole mesh (input units squared).
  float triangleArea(int t) const;
  double totalArea() const;
  /// Unit face normal of triangle t (zero vector for a degenerate triangle).
  Eigen::Vector3f faceNormal(int t) const;

 private:
  void buildTopology();
  /// flipComponentWinding() without the normals; true when a triangle was flipped.
  bool flipWinding(const std::vector<char>& flip);

  std::vector<Eigen::Vector3f> vertices_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<Eigen::Vector3i> triangles_;

  std::vector<int> neighbor_offsets_;  // CSR: vertex one-rings
  std::vector<int> neighbor_indices_;
  std::vector<int> vt_offsets_;  // CSR: vertex -> triangles
  std::vector<int> vt_indices_;
  std::vector<Eigen::Vector3i> triangle_neighbors_;
  std::vector<int> vertex_component_;
  std::vector<int> triangle_component_;
  std::vector<std::size_t> component_boundary_edges_;
  int num_components_ = 0;
  std::size_t boundary_edges_ = 0;
  std::size_t non_manifold_edges_ = 0;
  std::size_t num_edges_ = 0;
  float resolution_ = 0.f;
};

/// Cleans a raw soup in place: drops non-finite vertices (remapping indices), triangles with
/// out-of-range or repeated indices, zero-area and duplicate triangles. Counts everything in the
/// returned report. Vertices left unused are kept (counted as isolated by the report).
MeshCleanReport cleanTriangleSoup(std::vector<Eigen::Vector3f>& vertices,
                                  std::vector<Eigen::Vector3i>& triangles);

/// Merges vertices closer than `tolerance` (input units; 0 merges exact duplicates only), e.g.
/// for STL, which stores every triangle's corners separately. Remaps triangles, drops triangles
/// that became degenerate. Returns the number of vertices merged away.
std::size_t mergeCoincidentVertices(std::vector<Eigen::Vector3f>& vertices,
                                    std::vector<Eigen::Vector3i>& triangles, float tolerance);

}  // namespace pcl_spinrec
