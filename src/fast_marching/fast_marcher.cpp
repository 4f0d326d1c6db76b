#include "fast_marcher.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pcl_spinrec {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Edge paths longer than this times the straight line mark a vertex behind a fold or a hole.
constexpr double kMaxDetour = 1.5;
// Sine of the largest angle between the source's tangent plane and the chord to a ball vertex
// (about 5.7°: chord and arc then differ by under 0.2%).
constexpr double kMaxBallSlope = 0.1;

double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// Index k of the edge (corner k, corner k+1) of `tri` joining u and v; -1 if there is none.
int edgeIndex(const Eigen::Vector3i& tri, int u, int v) {
  for (int k = 0; k < 3; ++k) {
    const int p = tri[k];
    const int q = tri[(k + 1) % 3];
    if ((p == u && q == v) || (p == v && q == u)) return k;
  }
  return -1;
}

}  // namespace

bool FastMarchingParams::validate(std::string* why) const {
  if (max_unfold_steps < 1) {
    if (why) *why = "max_unfold_steps must be >= 1 (got " + std::to_string(max_unfold_steps) + ")";
    return false;
  }
  if (!std::isfinite(source_ball_edges) || source_ball_edges < 0.f) {
    if (why) *why = "source_ball_edges must be finite and >= 0";
    return false;
  }
  return true;
}

double kimmelSethianUpdate(double time_a, double time_b, double a, double b, double cos_c) {
  // Kimmel & Sethian (1998), unit speed F = 1: with T_A <= T_B, u = T_B - T_A, solve
  // (a² + b² - 2ab cosθ) t² + 2bu(a cosθ - b) t + b²(u² - a² sin²θ) = 0 for the larger root;
  // the planar front is causal when u < t and a cosθ < b(t - u)/t < a / cosθ.
  if (time_a > time_b) {
    std::swap(time_a, time_b);
    std::swap(a, b);
  }
  const double edge_path = std::min(time_a + b, time_b + a);
  if (!std::isfinite(time_b)) return edge_path;
  const double u = time_b - time_a;
  const double sin2 = std::max(0.0, 1.0 - cos_c * cos_c);
  const double qa = a * a + b * b - 2.0 * a * b * cos_c;
  const double qb = 2.0 * b * u * (a * cos_c - b);
  const double qc = b * b * (u * u - a * a * sin2);
  const double disc = qb * qb - 4.0 * qa * qc;
  if (qa <= 0.0 || disc < 0.0) return edge_path;
  const double t = (-qb + std::sqrt(disc)) / (2.0 * qa);
  if (!(u < t)) return edge_path;
  const double r = b * (t - u) / t;
  // r < a / cosθ, written without the division: always true at a right angle, never when obtuse.
  const bool upper_ok = cos_c > 0.0 ? r * cos_c < a : cos_c == 0.0;
  if (a * cos_c < r && upper_ok) return std::min(edge_path, time_a + t);
  return edge_path;
}

namespace detail {

MarchState::MarchState(std::size_t num_vertices)
    : times(num_vertices, kInf), tags(num_vertices, Tag::kFar), heap_slot(num_vertices, -1) {}

bool isDegenerateTriangle(const TriangleMesh& mesh, int t) {
  const Eigen::Vector3i& tri = mesh.triangles()[t];
  if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) return true;
  const Eigen::Vector3d p0 = mesh.vertices()[tri[0]].cast<double>();
  const Eigen::Vector3d e1 = mesh.vertices()[tri[1]].cast<double>() - p0;
  const Eigen::Vector3d e2 = mesh.vertices()[tri[2]].cast<double>() - p0;
  const double scale = std::max(e1.squaredNorm(), e2.squaredNorm());
  // Relative test: sin of the corner angle below ~1e-7 is zero area at float precision.
  return !(e1.cross(e2).squaredNorm() > 1e-14 * scale * scale);
}

FastMarcher::FastMarcher(const TriangleMesh& mesh, const FastMarchingParams& params,
                         MarchState& state)
    : mesh_(mesh), params_(params), state_(state) {}

void FastMarcher::run(const std::vector<int>& sources) {
  const int num_v = static_cast<int>(mesh_.numVertices());
  for (int s : sources) {
    if (s < 0 || s >= num_v || state_.tags[s] != Tag::kFar) continue;
    state_.times[s] = 0.0;
    state_.tags[s] = Tag::kClose;
    heapPush(s);
  }
  if (params_.source_ball_edges > 0.f) seedNearSources(sources);
  // §4.3: repeatedly freeze the close vertex with the smallest time and update its neighbours.
  while (!heap_.empty()) freeze(heapPop());
}

void FastMarcher::seedNearSources(const std::vector<int>& sources) {
  // A point source is a singularity of first-order fast marching: the front is most curved
  // there and the planar updates accumulate most of their error in the first rings. Inside a
  // small ball the surface is nearly flat, so vertices reached through the ball get their
  // straight-line distance. A vertex whose edge path is much longer than the straight line is
  // behind a fold or a hole and is left to the marcher.
  const int num_v = static_cast<int>(mesh_.numVertices());
  const double radius = static_cast<double>(params_.source_ball_edges) * mesh_.resolution();
  std::vector<std::pair<int, double>> ball;  // vertex, edge-path length from the source
  for (int s : sources) {
    if (s < 0 || s >= num_v) continue;
    const Eigen::Vector3d ps = mesh_.vertices()[s].cast<double>();
    ball.assign(1, {s, 0.0});
    for (std::size_t i = 0; i < ball.size(); ++i) {
      const auto [v, path] = ball[i];
      for (int w : mesh_.vertexNeighbors(v)) {
        const Eigen::Vector3d pw = mesh_.vertices()[w].cast<double>();
        const double straight = (pw - ps).norm();
        const double via = path + (pw - mesh_.vertices()[v].cast<double>()).norm();
        if (straight > radius || via > kMaxDetour * straight) continue;
        // A chord leaving the tangent plane at w (across a crease, around strong curvature) is
        // shorter than the geodesic: leave those vertices to the marcher. The plane at w, not at
        // the source, so a source on a crease or a non-manifold edge still seeds every sheet.
        if (!(std::abs(fanNormal(w).dot(pw - ps)) <= kMaxBallSlope * straight)) continue;
        if (std::any_of(ball.begin(), ball.end(), [w](const auto& b) { return b.first == w; }))
          continue;
        ball.emplace_back(w, via);
        if (state_.tags[w] == Tag::kAlive) continue;
        relax(w, straight);
      }
    }
  }
}

Eigen::Vector3d FastMarcher::fanNormal(int v) const {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // area-weighted
  for (int t : mesh_.vertexTriangles(v)) {
    const Eigen::Vector3i& tri = mesh_.triangles()[t];
    const Eigen::Vector3d p0 = mesh_.vertices()[tri[0]].cast<double>();
    normal += (mesh_.vertices()[tri[1]].cast<double>() - p0)
                  .cross(mesh_.vertices()[tri[2]].cast<double>() - p0);
  }
  const double len = normal.norm();
  return len > 0.0 ? Eigen::Vector3d(normal / len) : Eigen::Vector3d::Zero();
}

void FastMarcher::freeze(int v) {
  state_.tags[v] = Tag::kAlive;
  const Eigen::Vector3f& pv = mesh_.vertices()[v];
  for (int t : mesh_.vertexTriangles(v)) {
    const Eigen::Vector3i& tri = mesh_.triangles()[t];
    const int k = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
    const int y = tri[(k + 1) % 3];
    const int z = tri[(k + 2) % 3];
    if (y == v || z == v || y == z) continue;
    for (int pass = 0; pass < 2; ++pass) {
      const int c = pass == 0 ? y : z;
      const int other = pass == 0 ? z : y;
      if (state_.tags[c] == Tag::kAlive) continue;
      double candidate = state_.times[v] + static_cast<double>((mesh_.vertices()[c] - pv).norm());
      if (state_.tags[other] == Tag::kAlive)
        candidate = std::min(candidate, updateFromTriangle(c, v, other, t));
      relax(c, candidate);
    }
  }
}

void FastMarcher::relax(int c, double candidate) {
  if (!(candidate < state_.times[c])) return;
  state_.times[c] = candidate;
  if (state_.tags[c] == Tag::kFar) {
    state_.tags[c] = Tag::kClose;
    heapPush(c);
  } else {
    heapSiftUp(state_.heap_slot[c]);
  }
}

double FastMarcher::updateFromTriangle(int c, int a, int b, int t) const {
  const Eigen::Vector3d pc = mesh_.vertices()[c].cast<double>();
  const Eigen::Vector3d ea = mesh_.vertices()[a].cast<double>() - pc;
  const Eigen::Vector3d eb = mesh_.vertices()[b].cast<double>() - pc;
  const double la = ea.norm();
  const double lb = eb.norm();
  const double ta = state_.times[a];
  const double tb = state_.times[b];
  if (la == 0.0 || lb == 0.0) return std::min(ta + la, tb + lb);
  const double cos_c = std::clamp(ea.dot(eb) / (la * lb), -1.0, 1.0);
  if (1.0 - cos_c * cos_c < 1e-14) return std::min(ta + la, tb + lb);  // zero-area triangle
  if (cos_c < 0.0 && params_.unfold_obtuse) {
    const double unfolded = updateThroughUnfolding(c, a, b, t, cos_c);
    if (std::isfinite(unfolded)) return std::min(unfolded, std::min(ta + la, tb + lb));
  }
  return kimmelSethianUpdate(ta, tb, lb, la, cos_c);
}

double FastMarcher::updateThroughUnfolding(int c, int a, int b, int t, double cos_c) const {
  // Kimmel & Sethian (1998): for an obtuse angle at C, unfold the triangles across the opposite
  // edge into the plane of ABC until a vertex D falls in the section between the rays from C
  // perpendicular to CA and CB; then update C from the two acute virtual triangles ACD and DCB.
  // 2-D frame: C at the origin, A on the x axis, B above it.
  const Eigen::Vector3d pc = mesh_.vertices()[c].cast<double>();
  const double la = (mesh_.vertices()[a].cast<double>() - pc).norm();
  const double lb = (mesh_.vertices()[b].cast<double>() - pc).norm();
  const Eigen::Vector2d a2(la, 0.0);
  const Eigen::Vector2d b2(lb * cos_c, lb * std::sqrt(std::max(0.0, 1.0 - cos_c * cos_c)));
  const Eigen::Vector2d bisector = a2 / la + b2 / lb;

  // The current edge crosses the section; `ea` lies on A's side of it, `eb` on B's side.
  int ea = a, eb = b, current = t;
  Eigen::Vector2d ea2 = a2, eb2 = b2, behind = Eigen::Vector2d::Zero();
  for (int step = 0; step < params_.max_unfold_steps; ++step) {
    const int k = edgeIndex(mesh_.triangles()[current], ea, eb);
    if (k < 0) return kInf;
    const int next = mesh_.triangleNeighbors(current)[k];
    if (next < 0 || next == t) return kInf;
    const Eigen::Vector3i& tri = mesh_.triangles()[next];
    int d = -1;
    for (int i = 0; i < 3; ++i)
      if (tri[i] != ea && tri[i] != eb) d = tri[i];
    if (d < 0 || d == c) return kInf;

    // Place D on the far side of the edge at its true distances from both edge ends.
    const Eigen::Vector3d pd = mesh_.vertices()[d].cast<double>();
    const double r1 = (pd - mesh_.vertices()[ea].cast<double>()).norm();
    const double r2 = (pd - mesh_.vertices()[eb].cast<double>()).norm();
    const Eigen::Vector2d e = eb2 - ea2;
    const double len = e.norm();
    if (len == 0.0) return kInf;
    const double x = (r1 * r1 - r2 * r2 + len * len) / (2.0 * len);
    const double h = std::sqrt(std::max(0.0, r1 * r1 - x * x));
    Eigen::Vector2d normal(-e.y(), e.x());
    normal /= len;
    if (cross2(e, behind - ea2) > 0.0) normal = -normal;
    const Eigen::Vector2d d2 = ea2 + (x / len) * e + h * normal;

    if (d2.dot(a2) > 0.0 && d2.dot(b2) > 0.0) {
      if (state_.tags[d] != Tag::kAlive) return kInf;
      const double ld = d2.norm();
      const double td = state_.times[d];
      const double ta = state_.times[a];
      const double tb = state_.times[b];
      const double via_a = kimmelSethianUpdate(ta, td, ld, la, d2.dot(a2) / (ld * la));
      const double via_b = kimmelSethianUpdate(td, tb, lb, ld, d2.dot(b2) / (ld * lb));
      return std::min(via_a, via_b);
    }
    if (cross2(bisector, d2) < 0.0) {  // D lies on A's side: the section leaves through D–eb
      behind = ea2;
      ea = d;
      ea2 = d2;
    } else {
      behind = eb2;
      eb = d;
      eb2 = d2;
    }
    current = next;
  }
  return kInf;
}

void FastMarcher::heapPush(int v) {
  heap_.push_back(v);
  state_.heap_slot[v] = static_cast<int>(heap_.size()) - 1;
  heapSiftUp(static_cast<int>(heap_.size()) - 1);
}

void FastMarcher::heapSiftUp(int slot) {
  const int v = heap_[slot];
  const double key = state_.times[v];
  while (slot > 0) {
    const int parent = (slot - 1) / 2;
    if (!(key < state_.times[heap_[parent]])) break;
    heap_[slot] = heap_[parent];
    state_.heap_slot[heap_[slot]] = slot;
    slot = parent;
  }
  heap_[slot] = v;
  state_.heap_slot[v] = slot;
}

void FastMarcher::heapSiftDown(int slot) {
  const int size = static_cast<int>(heap_.size());
  const int v = heap_[slot];
  const double key = state_.times[v];
  while (true) {
    int child = 2 * slot + 1;
    if (child >= size) break;
    if (child + 1 < size && state_.times[heap_[child + 1]] < state_.times[heap_[child]]) ++child;
    if (!(state_.times[heap_[child]] < key)) break;
    heap_[slot] = heap_[child];
    state_.heap_slot[heap_[slot]] = slot;
    slot = child;
  }
  heap_[slot] = v;
  state_.heap_slot[v] = slot;
}

int FastMarcher::heapPop() {
  const int top = heap_.front();
  state_.heap_slot[top] = -1;
  const int last = heap_.back();
  heap_.pop_back();
  if (!heap_.empty()) {
    heap_[0] = last;
    state_.heap_slot[last] = 0;
    heapSiftDown(0);
  }
  return top;
}

}  // namespace detail

std::vector<float> geodesicDistances(const TriangleMesh& mesh, const std::vector<int>& sources,
                                     const FastMarchingParams& params) {
  std::vector<float> out(mesh.numVertices(), std::numeric_limits<float>::infinity());
  if (!params.validate()) return out;
  detail::MarchState state(mesh.numVertices());
  detail::FastMarcher marcher(mesh, params, state);
  marcher.run(sources);
  for (std::size_t v = 0; v < out.size(); ++v) out[v] = static_cast<float>(state.times[v]);
  return out;
}

}  // namespace pcl_spinrec
