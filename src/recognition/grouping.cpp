#include "pcl_spinrec/core/grouping.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace pcl_spinrec {

bool GroupingParams::validate(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(consistency_threshold > 0.f) || !std::isfinite(consistency_threshold))
    return fail("consistency_threshold (T_gc) must be > 0");
  if (!(resolution > 0.f) || !std::isfinite(resolution))
    return fail("resolution (the sampling interval, input units) must be > 0");
  if (!(gamma >= 0.f) || !std::isfinite(gamma)) return fail("gamma must be >= 0 (0 = auto)");
  if (!(min_consistent_fraction >= 0.f && min_consistent_fraction <= 1.f))
    return fail("min_consistent_fraction must be in [0, 1]");
  if (min_group_size < 3) return fail("min_group_size must be >= 3 (a rigid pose needs 3)");
  if (max_group_size < min_group_size) return fail("max_group_size must be >= min_group_size");
  return true;
}

bool estimateRigidTransform(const std::vector<Eigen::Vector3f>& model_points,
                            const std::vector<Eigen::Vector3f>& scene_points,
                            Eigen::Matrix4f& T_scene_model) {
  T_scene_model.setIdentity();
  const std::size_t n = model_points.size();
  if (n < 3 || scene_points.size() != n) return false;
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (std::size_t i = 0; i < n; ++i) {
    src.col(i) = model_points[i].cast<double>();
    dst.col(i) = scene_points[i].cast<double>();
  }
  // Degenerate (collinear or coincident) configurations have a rank < 2 spread.
  const Eigen::Matrix3Xd centered = src.colwise() - src.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(centered * centered.transpose());
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-12 * std::max(1.0, sv(0)))) return false;
  T_scene_model = Eigen::umeyama(src, dst, false).cast<float>();
  return T_scene_model.allFinite();
}

namespace {

/// The correspondences' oriented points as coordinate arrays (the pair loop reads them n^2
/// times, in a loop the compiler vectorises): xyz[0..2] model points, [3..5] scene points,
/// [6..8] model normals, [9..11] scene normals.
struct CorrespondencePoints {
  std::vector<float> xyz[12];

  CorrespondencePoints(const std::vector<SimilarityCorrespondence>& correspondences,
                       const OrientedPoints& model, const OrientedPoints& scene) {
    for (auto& v : xyz) v.reserve(correspondences.size());
    for (const auto& c : correspondences)
      for (int k = 0; k < 3; ++k) {
        xyz[k].push_back(model.points[c.model][k]);
        xyz[3 + k].push_back(scene.points[c.scene][k]);
        xyz[6 + k].push_back(model.normals[c.model][k]);
        xyz[9 + k].push_back(scene.normals[c.scene][k]);
      }
  }
  int size() const { return static_cast<int>(xyz[0].size()); }
};

/// The terms of the pairs (a, b), b in [a + 1, n), of one correspondence a: whether the pair
/// passes the distance test, and both directions' D_gc and scale (d1, s1: a in the spin map of
/// b; d2, s2: b in a's).
struct PairTerms {
  std::vector<char> passes;
  std::vector<float> d1, s1, d2, s2;
};

/// PairTerms of correspondence a (into `t`, indexed by b). Both directions' |spin coordinates|
/// are the distances |m_a - m_b| and |s_a - s_b|, and |sm - ss| >= ||sm| - |ss||: a pair whose
/// two distances differ by more than T_gc of their mean is inconsistent whatever the normals
/// (the margin, 1e-3 T_gc + 1e-5, covers the float rounding of the norms, a few 1e-7 of D_gc).
/// D_gc of c1 in the spin map of c2 (point p, normal n): x = c1's point, with
/// alpha = sqrt(max(0, |x - p|^2 - beta^2)), beta = n . (x - p) (spinMapCoordinates()), for the
/// model and the scene side, D_gc = |sm - ss| / (0.5 scale), scale = |sm| + |ss|. The same float
/// operations in the same order as Eigen's on the points, without branches, so that
/// `omp simd` vectorises the loop and the values stay those of the scalar code.
void pairTerms(const CorrespondencePoints& cp, int a, float tgc, PairTerms& t) {
  const int n = cp.size();
  for (auto* v : {&t.d1, &t.s1, &t.d2, &t.s2}) v->resize(static_cast<std::size_t>(n));
  t.passes.resize(static_cast<std::size_t>(n));
  const float* c[12];
  for (int k = 0; k < 12; ++k) c[k] = cp.xyz[k].data();
  const float max = ((1.f + 1e-3f) * tgc + 1e-5f) * 0.5f;
  const float inf = std::numeric_limits<float>::infinity();
  // One side (model: offset 0 / normals 6; scene: 3 / 9) of D_gc of x in the spin map of
  // (p, n): alpha and beta.
  auto spin = [](float dx, float dy, float dz, float nx, float ny, float nz, float& alpha,
                 float& beta) {
    beta = nx * dx + ny * dy + nz * dz;
    const float q = dx * dx + dy * dy + dz * dz - beta * beta;
    alpha = std::sqrt(0.f < q ? q : 0.f);  // std::max(0.f, q)
  };
  auto directed = [inf](float am, float bm, float as, float bs, float& d, float& scale) {
    scale = std::sqrt(am * am + bm * bm) + std::sqrt(as * as + bs * bs);
    const float da = am - as, db = bm - bs;
    const float ratio = std::sqrt(da * da + db * db) / (0.5f * scale);  // a select, no branch
    d = scale > 0.f ? ratio : inf;
  };
  const float mxa = c[0][a], mya = c[1][a], mza = c[2][a];
  const float sxa = c[3][a], sya = c[4][a], sza = c[5][a];
  const float nmxa = c[6][a], nmya = c[7][a], nmza = c[8][a];
  const float nsxa = c[9][a], nsya = c[10][a], nsza = c[11][a];
  char* passes = t.passes.data();
  float *d1 = t.d1.data(), *s1 = t.s1.data(), *d2 = t.d2.data(), *s2 = t.s2.data();
#pragma omp simd
  for (int b = a + 1; b < n; ++b) {
    // a - b and b - a (exact negatives of each other, computed as Eigen does).
    const float mx = mxa - c[0][b], my = mya - c[1][b], mz = mza - c[2][b];
    const float sx = sxa - c[3][b], sy = sya - c[4][b], sz = sza - c[5][b];
    const float rm = std::sqrt(mx * mx + my * my + mz * mz);
    const float rs = std::sqrt(sx * sx + sy * sy + sz * sz);
    passes[b] = !(std::abs(rm - rs) > max * (rm + rs));
    float am, bm, as, bs;
    spin(mx, my, mz, c[6][b], c[7][b], c[8][b], am, bm);
    spin(sx, sy, sz, c[9][b], c[10][b], c[11][b], as, bs);
    directed(am, bm, as, bs, d1[b], s1[b]);
    spin(c[0][b] - mxa, c[1][b] - mya, c[2][b] - mza, nmxa, nmya, nmza, am, bm);
    spin(c[3][b] - sxa, c[4][b] - sya, c[5][b] - sza, nsxa, nsya, nsza, as, bs);
    directed(am, bm, as, bs, d2[b], s2[b]);
  }
}

/// D_gc and W_gc of a pair that passed the distance test, from its PairTerms (the larger of
/// the two directions each). Both are only compared with `tgc`: where W_gc cannot matter,
/// +inf stands for it.
std::pair<float, float> pairConsistency(float d1, float s1, float d2, float s2, float gamma,
                                        float tgc) {
  const float inf = std::numeric_limits<float>::infinity();
  auto weighted = [&](float d, float scale) {
    return scale > 0.f ? d / (1.f - std::exp(-scale / (2.f * gamma))) : inf;
  };
  const float d = std::max(d1, d2);
  // W_gc >= D_gc (its divisor is in (0, 1]), and growing a group only takes W_gc below T_gc:
  // an inconsistent pair's W_gc is +inf without its two exp(). (With a zero D_gc, W_gc can be
  // 0 / 0; that pair keeps the exact value.)
  if (d >= tgc && d1 > 0.f && d2 > 0.f) return {d, inf};
  return {d, std::max(weighted(d1, s1), weighted(d2, s2))};
}

/// W_gc pairs of one correspondence: (other, W_gc), ascending other. Only the pairs whose
/// W_gc can matter: below T_gc, or NaN (a 0 / 0, which std::max never lifts). Every other pair's
/// W_gc is >= T_gc, which growing a group treats like +inf.
using WeightedPairs = std::vector<std::pair<int, float>>;

/// The upper triangle of square `m` from its lower, in tiles (a plain row walk would stride
/// through memory).
void mirrorLowerTriangle(Eigen::MatrixXf& m, int threads) {
  constexpr int kTile = 64;
  const int n = static_cast<int>(m.cols());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int c0 = 0; c0 < n; c0 += kTile)
    for (int r0 = 0; r0 <= c0; r0 += kTile)
      for (int c = c0; c < std::min(n, c0 + kTile); ++c)
        for (int r = r0; r < std::min(c, r0 + kTile); ++r) m(r, c) = m(c, r);
}

/// The group seeded by kept correspondence `seed` (index into `kept`, whose W_gc matrix is `Wk`):
/// the candidate of smallest worst W_gc to the members (the first of equal ones) joins while
/// that is below `tgc`, up to `max_size` members. Returns the members' correspondence indices,
/// ascending. The candidates are those still below `tgc` to every member, in ascending order;
/// a worst W_gc only grows, so the list only shrinks (a seed's candidates are its consistent
/// pairs, a fraction of k).
std::vector<int> growGroup(const Eigen::MatrixXf& Wk, const std::vector<int>& kept, int seed,
                           float tgc, int max_size) {
  const int k = static_cast<int>(Wk.cols());
  std::vector<int> candidates;
  std::vector<float> worst;  // max W_gc of each candidate to the current members
  const float* seed_column = Wk.col(seed).data();
  for (int c = 0; c < k; ++c)
    // NaN is no candidate: std::max below would never lift it.
    if (c != seed && seed_column[c] < tgc) {
      candidates.push_back(c);
      worst.push_back(seed_column[c]);
    }
  std::vector<int> members{kept[seed]};
  while (static_cast<int>(members.size()) < max_size && !candidates.empty()) {
    std::size_t best = 0;
    for (std::size_t q = 1; q < candidates.size(); ++q)
      if (worst[q] < worst[best]) best = q;
    const int chosen = candidates[best];
    members.push_back(kept[chosen]);
    const float* column = Wk.col(chosen).data();
    std::size_t out = 0;
    for (std::size_t q = 0; q < candidates.size(); ++q) {
      if (q == best) continue;
      // std::max(worst, NaN) keeps worst, as the full-column update did.
      const float w = std::max(worst[q], column[candidates[q]]);
      if (w < tgc) {
        candidates[out] = candidates[q];
        worst[out++] = w;
      }
    }
    candidates.resize(out);
    worst.resize(out);
  }
  std::sort(members.begin(), members.end());
  return members;
}

/// W_gc pairs of one correspondence with the later ones: (b > a, W_gc), ascending b.
using LaterPairs = std::vector<WeightedPairs>;

/// D_gc of every pair counted: the number of pairs of each correspondence below `tgc`; and into
/// `later`, per correspondence a, the W_gc that can matter of its pairs (a, b > a).
std::vector<int> countConsistent(const CorrespondencePoints& cp, float gamma, float tgc,
                                 int threads, LaterPairs& later) {
  const int n = cp.size();
  std::vector<int> consistent(n, 0);
  later.assign(n, {});
#pragma omp parallel num_threads(threads)
  {
    std::vector<int> counted(n, 0);  // this thread's counts, added up below
    PairTerms t;
#pragma omp for schedule(dynamic, 16)
    for (int a = 0; a < n; ++a) {
      pairTerms(cp, a, tgc, t);
      for (int b = a + 1; b < n; ++b) {
        if (!t.passes[b]) continue;  // inconsistent (+inf, +inf): nothing to count
        const auto [d, w] = pairConsistency(t.d1[b], t.s1[b], t.d2[b], t.s2[b], gamma, tgc);
        if (d < tgc) {
          ++counted[a];
          ++counted[b];
        }
        if (w < tgc || std::isnan(w)) later[a].emplace_back(b, w);
      }
    }
#pragma omp critical
    for (int a = 0; a < n; ++a) consistent[a] += counted[a];
  }
  return consistent;
}

/// W_gc of the kept correspondences (`kept` ascending; position[a]: a's index in it, or -1),
/// contiguous, both triangles, +inf where it cannot matter: growing a group reads a column per
/// member added, at the candidates only.
Eigen::MatrixXf keptWeights(const LaterPairs& later, const std::vector<int>& kept,
                            const std::vector<int>& position, int threads) {
  const int k = static_cast<int>(kept.size());
  Eigen::MatrixXf Wk(k, k);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int c = 0; c < k; ++c) {
    float* column = Wk.col(c).data();
    std::fill(column + c, column + k, std::numeric_limits<float>::infinity());
    column[c] = 0.f;
    for (const auto& [b, w] : later[kept[c]])  // b > kept[c], so position[b] > c
      if (position[b] >= 0) column[position[b]] = w;
  }
  mirrorLowerTriangle(Wk, threads);
  return Wk;
}

/// The distinct groups of at least `min_size` members of `seeded`, each with its rigid pose and
/// RMS (those without a pose left out), largest first (stable). The poses are fitted in
/// parallel, `threads` threads; the order is that of `seeded`.
std::vector<CorrespondenceGroup> posedGroups(
    const std::vector<std::vector<int>>& seeded,
    const std::vector<SimilarityCorrespondence>& correspondences, const OrientedPoints& model,
    const OrientedPoints& scene, int min_size, int threads) {
  std::vector<CorrespondenceGroup> distinct;
  std::set<std::vector<int>> seen;
  for (const auto& members : seeded) {
    if (static_cast<int>(members.size()) < min_size) continue;
    if (!seen.insert(members).second) continue;
    distinct.emplace_back().members = members;
  }
  std::vector<char> posed(distinct.size(), 0);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (std::size_t g = 0; g < distinct.size(); ++g) {
    CorrespondenceGroup& group = distinct[g];
    std::vector<Eigen::Vector3f> src, dst;
    for (int m : group.members) {
      src.push_back(model.points[correspondences[m].model]);
      dst.push_back(scene.points[correspondences[m].scene]);
    }
    if (!estimateRigidTransform(src, dst, group.T_scene_model)) continue;
    double sum = 0.0;
    for (std::size_t i = 0; i < src.size(); ++i)
      sum += (group.T_scene_model.topLeftCorner<3, 3>() * src[i] +
              group.T_scene_model.topRightCorner<3, 1>() - dst[i])
                 .squaredNorm();
    group.rms = static_cast<float>(std::sqrt(sum / src.size()));
    posed[g] = 1;
  }
  std::vector<CorrespondenceGroup> groups;
  groups.reserve(distinct.size());
  for (std::size_t g = 0; g < distinct.size(); ++g)
    if (posed[g]) groups.push_back(std::move(distinct[g]));
  std::stable_sort(groups.begin(), groups.end(),
                   [](const CorrespondenceGroup& a, const CorrespondenceGroup& b) {
                     return a.members.size() > b.members.size();
                   });
  return groups;
}

}  // namespace

GroupingResult groupCorrespondences(const std::vector<SimilarityCorrespondence>& correspondences,
                                    const OrientedPoints& model, const OrientedPoints& scene,
                                    const GroupingParams& params, const ExecutionContext& ctx) {
  GroupingResult result;
  std::string why;
  if (!params.validate(&why) || !ctx.validate(&why)) {
    result.reason = "invalid grouping parameters: " + why;
    return result;
  }
  const int n = static_cast<int>(correspondences.size());
  if (n < params.min_group_size) {
    result.reason = "fewer correspondences (" + std::to_string(n) + ") than a group needs (" +
                    std::to_string(params.min_group_size) + ")";
    return result;
  }
  const float gamma = params.gamma > 0.f ? params.gamma : 4.f * params.resolution;
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
  const float tgc = params.consistency_threshold;

  // D_gc of every pair (consistency), and the W_gc (distance-weighted) that can matter.
  LaterPairs later;
  const std::vector<int> consistent = countConsistent(
      CorrespondencePoints(correspondences, model, scene), gamma, tgc, threads, later);

  // Drop correspondences consistent with too few others.
  const int need = std::max(params.min_group_size - 1,
                            static_cast<int>(std::ceil(params.min_consistent_fraction * (n - 1))));
  std::vector<int> kept, position(n, -1);
  for (int a = 0; a < n; ++a)
    if (consistent[a] >= need) {
      position[a] = static_cast<int>(kept.size());
      kept.push_back(a);
    }
  result.kept_after_consistency = kept.size();
  if (static_cast<int>(kept.size()) < params.min_group_size) {
    result.reason = "geometric consistency left " + std::to_string(kept.size()) +
                    " correspondences, fewer than a group needs";
    return result;
  }
  const Eigen::MatrixXf Wk = keptWeights(later, kept, position, threads);
  later.clear();

  // Seed a group from every kept correspondence (in similarity order); grow greedily by the
  // candidate of smallest worst W_gc to the members (the first of equal ones), while it is
  // below T_gc.
  const int k = static_cast<int>(kept.size());
  std::vector<std::vector<int>> seeded(k);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int s = 0; s < k; ++s) seeded[s] = growGroup(Wk, kept, s, tgc, params.max_group_size);

  result.groups =
      posedGroups(seeded, correspondences, model, scene, params.min_group_size, threads);
  if (result.groups.empty()) result.reason = "no group of consistent correspondences has a pose";
  return result;
}

}  // namespace pcl_spinrec
