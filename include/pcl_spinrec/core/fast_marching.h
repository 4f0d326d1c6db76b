#pragma once
/// \file fast_marching.h
/// Geodesic distances on triangle meshes by the fast marching method of Kimmel & Sethian (1998),
/// the first step of the uniform resampling of paper §4.3. std + Eigen only.

#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Options of the fast marching solver.
struct FastMarchingParams {
  /// Unfold the triangles next to an obtuse corner to find a virtual edge into its acute section
  /// (Kimmel & Sethian 1998, §"obtuse triangles"). Without it the update at an obtuse corner
  /// falls back to edge lengths (Dijkstra-like), which drifts on scanner meshes. Default true.
  bool unfold_obtuse = true;
  /// How many neighbouring triangles the unfolding may cross before it gives up (then the edge
  /// fallback is used). Default 16; must be >= 1.
  int max_unfold_steps = 16;
  /// Radius, in mesh resolutions (median edge lengths), of the ball around each source whose
  /// vertices start at their straight-line distance instead of being marched: this removes the
  /// point-source singularity of first-order marching. Vertices whose edge path is over 1.5×
  /// the straight line (behind a fold or hole) or whose chord leaves their own tangent plane
  /// by more than ~6° (across a crease) are marched as usual. 0 disables. Default 3.
  float source_ball_edges = 3.f;

  /// True when the options are usable; otherwise `why` (if given) says what is wrong.
  bool validate(std::string* why = nullptr) const;
};

/// Geodesic arrival times (input units) from `sources` (vertex indices, all at time 0) over the
/// mesh surface; +infinity at vertices no source reaches (other components, isolated vertices).
/// Sources outside [0, numVertices()) are ignored. Invalid params give an all-infinite field.
/// Zero-area triangles take part only through their edges.
std::vector<float> geodesicDistances(const TriangleMesh& mesh, const std::vector<int>& sources,
                                     const FastMarchingParams& params = {});

/// The acute-triangle update of Kimmel & Sethian (1998) for a corner C from corners A and B
/// whose arrival times are known: `a` = |BC|, `b` = |AC|, `cos_c` = cos of the angle at C (all
/// in input units, unit speed). Returns the new arrival time at C (the planar wave through A and
/// B when it reaches C through the edge AB, else the smaller of the two edge paths). Exposed for
/// testing and for users writing their own marchers.
double kimmelSethianUpdate(double time_a, double time_b, double a, double b, double cos_c);

}  // namespace pcl_spinrec
