#include "pcl_spinrec/simulation/benchmark_scenes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "pcl_spinrec/simulation/counter_rng.h"
#include "pcl_spinrec/simulation/mesh_builder.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kRegionWidth = 1.6f;  ///< across the line of sight (metres)
constexpr float kRegionDepth = 1.2f;  ///< along the line of sight (metres)
constexpr float kMinGap = 0.03f;      ///< clearance between footprints (metres)
constexpr int kPlacementAttempts = 300;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

/// Successive uniform draws in (0, 1), a pure function of (seed, draw number).
class Draws {
 public:
  explicit Draws(std::uint64_t key) : key_(key) {}
  double uniform() { return counterUniform(key_, next_++, 0); }
  float between(float lo, float hi) { return lo + (hi - lo) * static_cast<float>(uniform()); }
  /// An integer in [lo, hi].
  int integer(int lo, int hi) {
    return std::min(hi, lo + static_cast<int>(uniform() * static_cast<double>(hi - lo + 1)));
  }

 private:
  std::uint64_t key_;
  std::uint64_t next_ = 0;
};

struct NoiseProfile {
  const char* name;
  double sigma, per_metre, incidence_gain;
};
/// The presets' range noise (2 mm: case 1, case 3, distance sweep; 0.5 mm: case 2) and one that
/// grows with range and incidence, as a phase-based scanner's does.
constexpr NoiseProfile kNoiseProfiles[] = {
    {"sigma_2mm", 0.002, 0.0, 0.0},
    {"sigma_0.5mm", 0.0005, 0.0, 0.0},
    {"sigma_1mm_plus_0.3mm_per_m_incidence", 0.001, 0.0003, 1.0}};

struct Box2 {
  Eigen::Vector2f lo, hi;
};

bool overlaps(const Box2& a, const Box2& b) {
  return a.lo.x() < b.hi.x() + kMinGap && b.lo.x() < a.hi.x() + kMinGap &&
         a.lo.y() < b.hi.y() + kMinGap && b.lo.y() < a.hi.y() + kMinGap;
}

/// Axis-aligned bounds of the mesh's vertices under rotation R.
void rotatedBounds(const TriangleMesh& mesh, const Eigen::Matrix3f& R, Eigen::Vector3f& lo,
                   Eigen::Vector3f& hi) {
  lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  hi = -lo;
  for (const auto& v : mesh.vertices()) {
    const Eigen::Vector3f p = R * v;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

/// Places `mesh` at a random pose on the floor of the region, clear of `taken`: upright (the
/// model's own z up) or lying on a side (turned 90° about x or y), at a random yaw. Appends the
/// footprint and sets T; false when no free place was found.
bool placeOnFloor(const TriangleMesh& mesh, bool may_lie, const Eigen::Vector2f& region_lo,
                  const Eigen::Vector2f& region_hi, Draws& draws, std::vector<Box2>& taken,
                  Eigen::Matrix4f& T, float* top) {
  for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
    Eigen::Matrix3f tilt = Eigen::Matrix3f::Identity();
    const double lie = may_lie ? draws.uniform() : 1.0;
    if (lie < 0.25)
      tilt = Eigen::AngleAxisf(0.5f * kPi, Eigen::Vector3f::UnitX()).toRotationMatrix();
    else if (lie < 0.5)
      tilt = Eigen::AngleAxisf(0.5f * kPi, Eigen::Vector3f::UnitY()).toRotationMatrix();
    const float yaw = draws.between(0.f, 2.f * kPi);
    const Eigen::Matrix3f R = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) * tilt;
    Eigen::Vector3f lo, hi;
    rotatedBounds(mesh, R, lo, hi);
    const Eigen::Vector2f x_lo = region_lo - lo.head<2>(), x_hi = region_hi - hi.head<2>();
    const float u = draws.between(0.f, 1.f), v = draws.between(0.f, 1.f);
    if (!(x_hi.array() >= x_lo.array()).all()) continue;
    const Eigen::Vector2f xy(x_lo.x() + u * (x_hi.x() - x_lo.x()),
                             x_lo.y() + v * (x_hi.y() - x_lo.y()));
    const Box2 f{lo.head<2>() + xy, hi.head<2>() + xy};
    if (std::any_of(taken.begin(), taken.end(), [&](const Box2& t) { return overlaps(f, t); }))
      continue;
    taken.push_back(f);
    T.setIdentity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() << xy.x(), xy.y(), -lo.z();
    *top = hi.z() - lo.z();
    return true;
  }
  return false;
}

SceneObjectSpec objectSpec(const BenchmarkObject& o, float scale, const std::string& instance,
                           const std::string& role) {
  SceneObjectSpec s;
  s.name = instance;
  s.model = o.model;
  s.file = o.file;
  s.scale = scale;
  s.role = role;
  return s;
}

/// The object's mesh and its scale (file units to metres that make the longest bounding-box
/// side BenchmarkObject::size). The file is read once at scale 1 and scaled here exactly as
/// loadModelFile() scales, so the simulator's own load of the file at that scale gives the same
/// vertices.
bool loadScaled(const BenchmarkObject& o, const std::string& data_dir, TriangleMesh& out,
                float* scale, std::string* why) {
  *scale = 1.f;
  if (o.model != "file") {
    if (!makeProceduralModel(o.model, {}, out, why)) return false;
    if (!out.hasNormals()) out.computeVertexNormals();
    return true;
  }
  TriangleMesh raw;
  if (!loadModelFile((std::filesystem::path(data_dir) / o.file).string(), 1.f, raw, why))
    return false;
  if (o.size > 0.f) {
    Eigen::Vector3f lo, hi;
    rotatedBounds(raw, Eigen::Matrix3f::Identity(), lo, hi);
    const float longest = (hi - lo).maxCoeff();
    if (!(longest > 0.f)) return fail(why, o.file + ": the mesh has no extent");
    *scale = o.size / longest;
  }
  std::vector<Eigen::Vector3f> vertices = raw.vertices();
  for (auto& v : vertices) v *= *scale;
  out = TriangleMesh(std::move(vertices), raw.triangles());
  out.setNormals(raw.normals());
  return true;
}

}  // namespace

const std::vector<BenchmarkObject>& benchmarkObjectPool() {
  // Sizes: mechanical parts 12-20 cm, free-form shapes 25-30 cm; the procedural models and the
  // bunny (metres already) as built. The split alternates kinds so that each half has CAD parts,
  // symmetric parts and free-form shapes; the objects the earlier defaults were chosen on
  // (carton, jig, device, bunny) are all in the tuning split.
  static const std::vector<BenchmarkObject> pool = {
      {"carton", "carton", "", 0.f, "tuning"},
      {"jig", "jig", "", 0.f, "tuning"},
      {"force_feedback_device", "force_feedback_device", "", 0.f, "tuning"},
      {"bunny", "file", "stanford_bunny_scans/reconstruction/bun_zipper.ply", 0.f, "tuning"},
      {"fandisk", "file", "cgal_meshes/meshes/fandisk.off", 0.20f, "tuning"},
      {"pinion", "file", "cgal_meshes/meshes/pinion.off", 0.12f, "tuning"},
      {"spool", "file", "cgal_meshes/meshes/spool.off", 0.12f, "tuning"},
      {"armadillo", "file", "cgal_meshes/meshes/armadillo.off", 0.30f, "tuning"},
      {"gearwheel", "file", "npm_stl_models_gearwheel/gearwheel.bin.stl", 0.15f, "tuning"},
      {"couplingdown", "file", "cgal_meshes/meshes/couplingdown.off", 0.15f, "evaluation"},
      {"anchor", "file", "cgal_meshes/meshes/anchor_dense.off", 0.15f, "evaluation"},
      {"mech_holes_shark", "file", "cgal_meshes/meshes/mech-holes-shark.off", 0.15f, "evaluation"},
      {"turbine", "file", "cgal_meshes/meshes/turbine.off", 0.20f, "evaluation"},
      {"rotor", "file", "cgal_meshes/meshes/rotor_small.off", 0.15f, "evaluation"},
      {"joint", "file", "cgal_meshes/meshes/joint.off", 0.12f, "evaluation"},
      {"dragon", "file", "cgal_meshes/meshes/ChineseDragon-10kv.off", 0.30f, "evaluation"},
      {"parasaurolophus", "file", "uwa_parasaurolophus_model/parasaurolophus_6700.ply", 0.30f,
       "evaluation"},
      {"rabbit", "file", "pcl/tum_rabbit.vtk", 0.25f, "evaluation"}};
  return pool;
}

std::string benchmarkSplitOfSeed(int seed) {
  if (seed >= 1 && seed <= 30) return "tuning";
  if (seed >= 31 && seed <= 60) return "evaluation";
  return "";
}

std::string benchmarkModelKey(const BenchmarkObject& object) {
  return object.model == "file" ? std::filesystem::path(object.file).stem().string() : object.model;
}

bool buildBenchmarkObject(const BenchmarkObject& object, const std::string& data_dir,
                          TriangleMesh& out, std::string* why) {
  float scale = 1.f;
  return loadScaled(object, data_dir, out, &scale, why);
}

namespace {

/// Which pool entries are targets: one index per target instance (about one target in three
/// is a second copy of an object already chosen); `distinct` gets the number of objects.
std::vector<int> chooseTargets(Draws& draws, int& distinct) {
  const int n_targets = draws.integer(2, 5);
  std::vector<int> target_objects;
  distinct = 0;
  for (int t = 0; t < n_targets; ++t) {
    if (t > 0 && draws.uniform() < 0.35)
      target_objects.push_back(target_objects[static_cast<std::size_t>(
          draws.integer(0, static_cast<int>(target_objects.size()) - 1))]);
    else
      target_objects.push_back(distinct++);
  }
  return target_objects;
}

/// The floor box under the region around x = `cx` and, when `wall`, a wall behind it.
void addFloorAndWall(SceneDescription& scene, float cx, bool wall, float wall_x) {
  SceneObjectSpec floor;
  floor.name = "floor";
  floor.model = "box";
  floor.args.size = Eigen::Vector3f(kRegionDepth + 1.f, kRegionWidth + 1.f, 0.1f);
  floor.args.spacing = 0.5f;
  floor.role = "background";
  floor.T_scene_model = poseFromXyzRpy({cx, 0.f, -0.1f}, Eigen::Vector3f::Zero());
  scene.objects.push_back(floor);
  if (!wall) return;
  SceneObjectSpec w = floor;
  w.name = "wall";
  w.args.size = Eigen::Vector3f(0.1f, kRegionWidth + 1.f, 2.2f);
  w.T_scene_model = poseFromXyzRpy({wall_x, 0.f, 0.f}, Eigen::Vector3f::Zero());
  scene.objects.push_back(w);  // seen above the objects only where the window reaches
}

/// Places objects on the floor region without overlaps, in the order of the draws.
class FloorPlacer {
 public:
  FloorPlacer(SceneDescription& scene, const std::string& data_dir, Draws& draws,
              const Eigen::Vector2f& lo, const Eigen::Vector2f& hi)
      : scene_(scene), data_dir_(data_dir), draws_(draws), lo_(lo), hi_(hi) {}

  /// 1 placed, 0 no room left, -1 the object's mesh did not load (`why`).
  int place(const BenchmarkObject& o, const std::string& instance, const std::string& role,
            std::string* why) {
    if (!meshes_.count(&o)) {
      float scale = 1.f;
      TriangleMesh mesh;
      if (!loadScaled(o, data_dir_, mesh, &scale, why)) return -1;
      scales_[&o] = scale;
      meshes_.emplace(&o, std::move(mesh));
    }
    SceneObjectSpec s = objectSpec(o, scales_[&o], instance, role);
    if (!placeMesh(meshes_.at(&o), true, s)) return 0;
    scene_.objects.push_back(s);
    return 1;
  }

  /// Places `spec` (its mesh `mesh`) on the floor, upright or also lying on a side; false
  /// when there is no room left.
  bool placeMesh(const TriangleMesh& mesh, bool may_lie, SceneObjectSpec& spec) {
    float h = 0.f;
    if (!placeOnFloor(mesh, may_lie, lo_, hi_, draws_, taken_, spec.T_scene_model, &h))
      return false;
    top_ = std::max(top_, h);
    return true;
  }

  float top() const { return top_; }

 private:
  SceneDescription& scene_;
  const std::string& data_dir_;
  Draws& draws_;
  const Eigen::Vector2f lo_, hi_;
  std::vector<Box2> taken_;
  std::map<const BenchmarkObject*, TriangleMesh> meshes_;
  std::map<const BenchmarkObject*, float> scales_;
  float top_ = 0.f;
};

/// Procedural clutter: boxes and pipes, sometimes a desk or a shelf (which may hide targets).
bool addClutter(SceneDescription& scene, Draws& draws, FloorPlacer& placer, std::string* why) {
  const int n_clutter = draws.integer(2, 5);
  for (int c = 0; c < n_clutter; ++c) {
    SceneObjectSpec s;
    s.name = "clutter_" + std::to_string(c);
    s.role = "clutter";
    const double kind = draws.uniform();
    if (kind < 0.5) {
      s.model = "box";
      s.args.size = Eigen::Vector3f(draws.between(0.1f, 0.5f), draws.between(0.1f, 0.4f),
                                    draws.between(0.08f, 0.4f));
    } else if (kind < 0.8) {
      s.model = "pipe";
      s.args.length = draws.between(0.4f, 1.4f);
      s.args.radius = draws.between(0.02f, 0.08f);
    } else if (kind < 0.9) {
      s.model = "desk";
    } else {
      s.model = "shelf";
    }
    TriangleMesh mesh;
    if (!makeProceduralModel(s.model, s.args, mesh, why)) return false;
    // Large furniture stands upright; boxes and pipes also lie on a side.
    if (!placer.placeMesh(mesh, s.model == "box", s)) continue;
    scene.objects.push_back(s);
  }
  return true;
}

/// The scanner at (0, 0, height) looks along +x at the region; its window covers the floor
/// region and everything on it up to `top`, 1 degree of margin on each side.
void aimScanner(ScannerParams& sc, const Eigen::Vector2f& region_lo,
                const Eigen::Vector2f& region_hi, float top, float height, float point_spacing,
                float distance) {
  sc.T_scene_scanner = poseFromXyzRpy({0.f, 0.f, height}, Eigen::Vector3f::Zero());
  const float deg = 180.f / kPi;
  float az_lo = 180.f, az_hi = -180.f, el_lo = 90.f, el_hi = -90.f;
  for (float x : {region_lo.x(), region_hi.x()})
    for (float y : {region_lo.y(), region_hi.y()})
      for (float z : {0.f, top}) {
        az_lo = std::min(az_lo, std::atan2(y, x) * deg);
        az_hi = std::max(az_hi, std::atan2(y, x) * deg);
        const float el = std::atan2(z - height, std::hypot(x, y)) * deg;
        el_lo = std::min(el_lo, el);
        el_hi = std::max(el_hi, el);
      }
  sc.azimuth_min_deg = az_lo - 1.0;
  sc.azimuth_max_deg = az_hi + 1.0;
  sc.elevation_min_deg = el_lo - 1.0;
  sc.elevation_max_deg = std::min(el_hi + 1.f, 89.f);
  sc.azimuth_step_deg = sc.elevation_step_deg = point_spacing / distance * deg;
  sc.max_range = 30.0;
}

/// Places the targets (then the distractors) of `pool`; fills the scene's target, distractor
/// and query lists.
bool placeObjects(const std::vector<const BenchmarkObject*>& pool,
                  const std::vector<int>& target_objects, int distinct, int absent,
                  FloorPlacer& placer, BenchmarkScene& out, std::string* why) {
  std::map<int, int> copies;
  for (int k : target_objects) {
    const BenchmarkObject& o = *pool[static_cast<std::size_t>(k)];
    const int placed = placer.place(o, o.name + "_" + std::to_string(copies[k]), "target", why);
    if (placed < 0) return false;
    if (placed == 0) continue;  // no room left: fewer targets (the same for every run)
    ++copies[k];
    out.targets.push_back(o.name);
  }
  for (int k = distinct; k < absent; ++k) {
    const BenchmarkObject& o = *pool[static_cast<std::size_t>(k)];
    const int placed = placer.place(o, o.name + "_distractor", "clutter", why);
    if (placed < 0) return false;
    if (placed == 1) out.distractors.push_back(o.name);
  }
  for (int k = 0; k < distinct; ++k)
    if (copies[k] > 0) out.queries.push_back(pool[static_cast<std::size_t>(k)]->name);
  out.queries.push_back(pool[static_cast<std::size_t>(absent)]->name);
  return true;
}

}  // namespace

bool makeBenchmarkScene(int seed, const std::string& data_dir, BenchmarkScene& out,
                        std::string* why) {
  out = BenchmarkScene();
  out.seed = seed;
  out.split = benchmarkSplitOfSeed(seed);
  if (out.split.empty())
    return fail(why, "benchmark scene seed " + std::to_string(seed) +
                         " is outside 1-60 (1-30: tuning split, 31-60: evaluation split)");
  Draws draws(mix64(0x5eed0b1ec75ULL) ^ static_cast<std::uint64_t>(seed));

  std::vector<const BenchmarkObject*> pool;
  for (const auto& o : benchmarkObjectPool())
    if (o.split == out.split) pool.push_back(&o);
  // Shuffle the split's objects (Fisher-Yates on our own draws): targets come first, then
  // distractors, then the absent query.
  for (std::size_t i = pool.size() - 1; i > 0; --i)
    std::swap(pool[i], pool[static_cast<std::size_t>(draws.integer(0, static_cast<int>(i)))]);
  int distinct = 0;
  const std::vector<int> target_objects = chooseTargets(draws, distinct);
  const int n_distractors =
      std::min(draws.integer(1, 3), static_cast<int>(pool.size()) - distinct - 1);
  const int absent = distinct + n_distractors;

  // Scanner: distance, height, spacing, noise.
  out.distance = draws.between(1.5f, 8.f);
  const float height = draws.between(1.0f, 1.8f);
  out.point_spacing = draws.between(0.003f, 0.006f);
  const NoiseProfile& noise = kNoiseProfiles[draws.integer(0, 2)];
  out.noise_profile = noise.name;
  const bool wall = draws.uniform() < 0.5;

  SceneDescription& scene = out.description;
  scene.name = "generalization_" + std::to_string(seed);
  scene.base_dir = data_dir;
  scene.placement_seed = static_cast<std::uint64_t>(seed);
  const float cx = out.distance;
  const Eigen::Vector2f region_lo(cx - 0.5f * kRegionDepth, -0.5f * kRegionWidth);
  const Eigen::Vector2f region_hi(cx + 0.5f * kRegionDepth, 0.5f * kRegionWidth);
  addFloorAndWall(scene, cx, wall, region_hi.x() + 0.4f);
  FloorPlacer placer(scene, data_dir, draws, region_lo, region_hi);
  if (!placeObjects(pool, target_objects, distinct, absent, placer, out, why)) return false;
  if (!addClutter(scene, draws, placer, why)) return false;

  ScannerParams& sc = scene.scanner;
  aimScanner(sc, region_lo, region_hi, placer.top(), height, out.point_spacing, out.distance);
  sc.range_noise_sigma = noise.sigma;
  sc.range_noise_per_metre = noise.per_metre;
  sc.incidence_noise_gain = noise.incidence_gain;
  sc.seed = static_cast<std::uint64_t>(seed);
  return true;
}

}  // namespace pcl_spinrec
