// Hostile parameters (issue 10 item 5): zero, negative, NaN, infinite and huge values for every
// public setter of the PCL-facing classes and every key of the recognizer's parameters. Each
// value is either refused (PCL_ERROR naming the parameter, and a false or empty result) or, when
// it is a legal value, the computation finishes normally. Never a crash, a hang or a silent
// clamp (a clamp would show as a success for a value the table says is invalid).
#include <gtest/gtest.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <climits>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pcl_spinrec/features/spin_image_mrr.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/filters/normal_averaging.h"
#include "pcl_spinrec/filters/planar_region_filter.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/recognition/spin_image_consistency_grouping.h"
#include "pcl_spinrec/recognition/spin_image_correspondence_estimation.h"
#include "pcl_spinrec/recognition/spin_image_recognition.h"
#include "recognize/params_json.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<SpinImageMRR256>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<double> kFloats{0.0, -1.0, kNaN, kInf, -kInf, 1e30, -1e30, 1e-30};
const std::vector<double> kInts{0.0, -1.0, double(INT_MIN), double(INT_MAX)};

std::string show(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// One setter: how to apply a value, the name its error message must contain, which of the
/// hostile values are legal.
template <typename Object>
struct Setter {
  std::string name;  ///< in the message (the setter's or the parameter's name)
  bool integer;      ///< integer values (kInts) or floating (kFloats)
  std::function<void(Object&, double)> set;
  std::function<bool(double)> legal;
};

/// Runs `compute(object)` for every hostile value of every setter on a fresh object from
/// `make()`. compute returns true on success; the PCL console output is captured.
/// Only errors reach the console from here on (PCL prints no level tag when stderr is not a
/// terminal): any captured output is a PCL_ERROR.
struct ErrorsOnly {
  ErrorsOnly() { pcl::console::setVerbosityLevel(pcl::console::L_ERROR); }
};
const ErrorsOnly errors_only;

template <typename Object>
void checkSetters(const std::string& cls, const std::function<std::unique_ptr<Object>()>& make,
                  const std::function<bool(Object&)>& compute,
                  const std::vector<Setter<Object>>& setters) {
  for (const auto& s : setters) {
    for (double v : s.integer ? kInts : kFloats) {
      std::unique_ptr<Object> object = make();
      s.set(*object, v);
      testing::internal::CaptureStderr();
      const bool ok = compute(*object);
      const std::string err = testing::internal::GetCapturedStderr();
      const std::string what = cls + "::" + s.name + "(" + show(v) + ")";
      if (s.legal(v)) {
        EXPECT_TRUE(ok) << what << " is legal but failed: " << err;
      } else {
        EXPECT_FALSE(ok) << what << " was accepted (silently)";
        EXPECT_FALSE(err.empty()) << what << ": no PCL_ERROR: " << err;
        EXPECT_NE(err.find(s.name), std::string::npos)
            << what << ": message does not name it: " << err;
      }
    }
  }
}

bool positive(double v) { return v > 0 && std::isfinite(v); }
bool nonNegative(double v) { return v >= 0 && std::isfinite(v); }
bool never(double) { return false; }
bool unitInterval(double v) { return v >= 0 && v <= 1; }
int asInt(double v) { return static_cast<int>(v); }

const TriangleMesh& sphere() {
  static const TriangleMesh m = [] {
    TriangleMesh s = test::makeIcosphere(0.1f, 3);
    s.computeVertexNormals();
    return s;
  }();
  return m;
}

Cloud::Ptr sphereCloud(float d = 0.01f) {
  FastMarchingResampler<pcl::PointNormal> r;
  r.setInputMesh(std::make_shared<const TriangleMesh>(sphere()));
  r.setSamplingInterval(d);
  Cloud::Ptr out(new Cloud);
  r.filter(*out);
  return out;
}

TEST(HostileParameters, FastMarchingResampler) {
  using R = FastMarchingResampler<pcl::PointNormal>;
  auto mesh = std::make_shared<const TriangleMesh>(sphere());
  checkSetters<R>(
      "FastMarchingResampler",
      [&] {
        auto r = std::make_unique<R>();
        r->setInputMesh(mesh);
        r->setSamplingInterval(0.02f);
        return r;
      },
      [](R& r) {
        Cloud out;
        r.filter(out);
        return !out.empty();
      },
      // 1e-30 on a sphere: 1.3e59 samples, refused by the memory budget (which names d).
      {{"sampling_interval", false, [](R& r, double v) { r.setSamplingInterval(float(v)); },
        [](double v) { return positive(v) && v > 1e-20; }},
       {"min_samples_per_component", true,
        [](R& r, double v) { r.setMinSamplesPerComponent(asInt(v)); },
        [](double v) { return v >= 0; }},
       {"num_threads", true, [](R& r, double v) { r.setNumberOfThreads(asInt(v)); },
        [](double v) { return v == 0; }}});
}

TEST(HostileParameters, NormalAveraging) {
  using F = NormalAveraging<pcl::PointNormal>;
  const Cloud::Ptr cloud = sphereCloud();
  auto filterOk = [](F& f) {
    Cloud out;
    f.filter(out);
    return !out.empty();
  };
  auto byRadius = [&] {
    auto f = std::make_unique<F>();
    f->setInputCloud(cloud);
    f->setRadiusSearch(0.02);
    return f;
  };
  auto byK = [&] {
    auto f = std::make_unique<F>();
    f->setInputCloud(cloud);
    f->setKSearch(8);
    return f;
  };
  checkSetters<F>(
      "NormalAveraging", byRadius, filterOk,
      {{"iterations", true, [](F& f, double v) { f.setIterations(asInt(v)); },
        [](double v) { return v >= 0 && v <= 1000; }},
       {"setNumberOfThreads", true, [](F& f, double v) { f.setNumberOfThreads(asInt(v)); },
        [](double v) { return v == 0; }}});
  // Radius and k exclude each other: each is checked with the other unset. A radius of 1e30
  // (every point a neighbour) and 1e-30 (none) are legal.
  checkSetters<F>("NormalAveraging", byK, filterOk,
                  {{"setKSearch", true, [](F& f, double v) { f.setKSearch(asInt(v)); },
                    never}});  // 0: neither set; INT_MAX >= the cloud size
  checkSetters<F>("NormalAveraging",
                  [&] {
                    auto f = std::make_unique<F>();
                    f->setInputCloud(cloud);
                    return f;
                  },
                  filterOk,
                  {{"setRadiusSearch", false, [](F& f, double v) { f.setRadiusSearch(v); },
                    [](double v) { return positive(v); }}});
}

TEST(HostileParameters, PlanarRegionFilter) {
  using F = PlanarRegionFilter<pcl::PointNormal>;
  auto mesh = std::make_shared<const TriangleMesh>([] {
    TriangleMesh floor = test::makeGridMesh(21, 21, 0.1f);
    floor.computeVertexNormals();
    return floor;
  }());
  FastMarchingResampler<pcl::PointNormal> r;
  r.setInputMesh(mesh);
  r.setSamplingInterval(0.05f);
  Cloud::Ptr cloud(new Cloud);
  r.filter(*cloud);
  const std::vector<int> triangles = r.getSampleTriangles();
  checkSetters<F>(
      "PlanarRegionFilter",
      [&] {
        auto f = std::make_unique<F>();
        f->setInputCloud(cloud);
        f->setSceneMesh(mesh);
        f->setSampleTriangles(triangles);
        f->setModelPlanarArea(0.01);
        return f;
      },
      [](F& f) {
        pcl::Indices kept;
        f.filter(kept);
        return f.getLastResult().ok;
      },
      {{"num_seeds", true, [](F& f, double v) { f.setNumberOfSeeds(asInt(v)); },
        [](double v) { return v >= 1 && v <= 65536; }},
       {"merge_angle_deg", false, [](F& f, double v) { f.setMergeAngle(float(v)); },
        [](double v) { return v >= 0 && v < 180; }},
       {"max_iterations", true, [](F& f, double v) { f.setMaxIterations(asInt(v)); },
        [](double v) { return v >= 1; }},
       {"num_threads", true, [](F& f, double v) { f.setNumberOfThreads(asInt(v)); },
        [](double v) { return v == 0; }},
       {"setModelPlanarArea", false, [](F& f, double v) { f.setModelPlanarArea(v); },
        [](double v) { return positive(v); }}});
}

using SpinEstimator = SpinImageMRR<pcl::PointNormal, pcl::PointNormal, SpinImageMRR256>;

TEST(HostileParameters, SpinImageMRR) {
  const Cloud::Ptr cloud = sphereCloud();
  using E = SpinEstimator;
  checkSetters<E>(
      "SpinImageMRR",
      [&] {
        auto e = std::make_unique<E>();
        e->setInputCloud(cloud);
        e->setInputNormals(cloud);
        e->setBinSize(0.01f);
        return e;
      },
      [](E& e) {
        Features out;
        e.compute(out);
        return !out.empty();
      },
      {{"image_width", true, [](E& e, double v) { e.setImageWidth(asInt(v)); }, never},
       {"bin_size", false, [](E& e, double v) { e.setBinSize(float(v)); },
        // 0: derived from the spacing; 1e-30: refused (the grid would need 2^100 cells).
        [](double v) { return v == 0 || (positive(v) && v > 1e-20); }},
       {"support_angle_deg", false, [](E& e, double v) { e.setSupportAngleDegrees(float(v)); },
        [](double v) { return v > 0 && v <= 180; }},
       {"setSupportAngleCos", false, [](E& e, double v) { e.setSupportAngleCos(v); },
        [](double v) { return v >= -1 && v <= 1; }},
       {"setMinPointCountInNeighbourhood", true,
        [](E& e, double v) { e.setMinPointCountInNeighbourhood(static_cast<unsigned>(asInt(v))); },
        [](double v) { return v >= 0; }},  // INT_MAX: legal, no image has that many points
       {"setNumberOfThreads", true,
        [](E& e, double v) { e.setNumberOfThreads(static_cast<unsigned>(asInt(v))); },
        [](double v) { return v == 0; }}});
}

Features::Ptr sphereFeatures(const Cloud::Ptr& cloud) {
  SpinEstimator e;
  e.setInputCloud(cloud);
  e.setInputNormals(cloud);
  e.setBinSize(0.02f);
  Features::Ptr out(new Features);
  e.compute(*out);
  return out;
}

TEST(HostileParameters, SpinImageCorrespondenceEstimation) {
  using C = SpinImageCorrespondenceEstimation<SpinImageMRR256>;
  const Cloud::Ptr cloud = sphereCloud(0.02f);
  const Features::Ptr features = sphereFeatures(cloud);
  checkSetters<C>(
      "SpinImageCorrespondenceEstimation",
      [&] {
        auto c = std::make_unique<C>();
        c->setInputSource(features);
        c->setInputTarget(features);
        return c;
      },
      [](C& c) {
        pcl::Correspondences corrs;
        return c.determineCorrespondences(corrs);
      },
      {{"coarse_level", true, [](C& c, double v) { c.setCoarseLevel(asInt(v)); },
        [](double v) { return v == 0; }},
       {"candidate_fraction", false, [](C& c, double v) { c.setCandidateFraction(float(v)); },
        [](double v) { return v > 0 && v <= 1; }},
       {"lambda", false, [](C& c, double v) { c.setLambda(float(v)); }, nonNegative},
       {"relative_similarity", false, [](C& c, double v) { c.setRelativeSimilarity(float(v)); },
        unitInterval},
       {"outlier_iqr_factor", false, [](C& c, double v) { c.setOutlierFactor(float(v)); },
        nonNegative},
       {"max_correspondences", true, [](C& c, double v) { c.setMaxCorrespondences(asInt(v)); },
        [](double v) { return v >= 0; }},
       {"max_planar_fraction", false, [](C& c, double v) { c.setMaxPlanarFraction(float(v)); },
        [](double v) { return v > 0 && v <= 1; }},
       {"num_threads", true, [](C& c, double v) { c.setNumberOfThreads(asInt(v)); },
        [](double v) { return v == 0; }}});
}

TEST(HostileParameters, SpinImageConsistencyGrouping) {
  using G = SpinImageConsistencyGrouping<pcl::PointNormal, pcl::PointNormal>;
  const Cloud::Ptr cloud = sphereCloud(0.02f);
  const Features::Ptr features = sphereFeatures(cloud);
  SpinImageCorrespondenceEstimation<SpinImageMRR256> est;
  est.setInputSource(features);
  est.setInputTarget(features);
  pcl::CorrespondencesPtr corrs(new pcl::Correspondences);
  ASSERT_TRUE(est.determineCorrespondences(*corrs));
  ASSERT_GE(corrs->size(), 3u);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  for (const auto& p : *cloud) normals->push_back(pcl::Normal(p.normal_x, p.normal_y, p.normal_z));
  checkSetters<G>(
      "SpinImageConsistencyGrouping",
      [&] {
        auto g = std::make_unique<G>();
        g->setInputCloud(cloud);
        g->setSceneCloud(cloud);
        g->setModelNormals(normals);
        g->setSceneNormals(normals);
        g->setModelSceneCorrespondences(corrs);
        g->setResolution(0.01f);
        return g;
      },
      [](G& g) {
        typename G::Transformations transforms;
        return g.recognize(transforms);
      },
      {{"resolution", false, [](G& g, double v) { g.setResolution(float(v)); }, positive},
       {"consistency_threshold", false, [](G& g, double v) { g.setConsistencyThreshold(float(v)); },
        positive},
       {"min_consistent_fraction", false,
        [](G& g, double v) { g.setMinConsistentFraction(float(v)); }, unitInterval},
       {"min_group_size", true, [](G& g, double v) { g.setMinGroupSize(asInt(v)); },
        never}});  // 0, -1: < 3; INT_MAX: above max_group_size
}

TEST(HostileParameters, SpinImageRecognition) {
  using R = SpinImageRecognition<pcl::PointNormal, pcl::PointNormal>;
  const Cloud::Ptr cloud = sphereCloud(0.02f);
  checkSetters<R>(
      "SpinImageRecognition",
      [&] {
        auto r = std::make_unique<R>();
        r->setInputSource(cloud);
        r->setInputTarget(cloud);
        r->setSamplingInterval(0.02f);
        return r;
      },
      [](R& r) {
        Cloud aligned;
        r.align(aligned);
        // A legal value may find nothing (d = 1e30: every image flat); refused ones say why.
        return r.getReason().find("invalid") == std::string::npos &&
               r.getReason().find("too small") == std::string::npos &&
               r.getReason().find("memory budget") == std::string::npos;
      },
      {{"sampling_interval", false, [](R& r, double v) { r.setSamplingInterval(float(v)); },
        [](double v) { return v == 0 || (positive(v) && v > 1e-20); }},
       {"num_threads", true, [](R& r, double v) { r.setNumberOfThreads(asInt(v)); },
        [](double v) { return v == 0; }}});
}

/// A small recognition input: the sphere in a scene of the sphere on a floor.
const SurfaceInput& tinyModel() {
  static const SurfaceInput in = [] {
    SurfaceInput s;
    s.mesh = sphere();
    return s;
  }();
  return in;
}
const SurfaceInput& tinyScene() {
  static const SurfaceInput in = [] {
    TriangleMesh floor = test::makeGridMesh(11, 11, 0.1f);
    std::vector<Eigen::Vector3f> v = floor.vertices();
    std::vector<Eigen::Vector3i> t = floor.triangles();
    const int offset = static_cast<int>(v.size());
    for (const auto& p : sphere().vertices()) v.push_back(p + Eigen::Vector3f(0.5f, 0.5f, 0.1f));
    for (const auto& f : sphere().triangles()) t.push_back(f + Eigen::Vector3i::Constant(offset));
    SurfaceInput s;
    s.mesh = TriangleMesh(v, t);
    return s;
  }();
  return in;
}

std::string leaf(const std::string& key) { return key.substr(key.rfind('.') + 1); }

/// Every numeric key of the recognizer's parameters (the --params keys), set to each hostile
/// value through the JSON reader: refused by the reader or by validate() with the key named, or
/// accepted and then the run finishes (a refusal at run time, e.g. by the memory budget, names
/// the key too).
TEST(HostileParameters, RecognizerParamsEveryKey) {
  const nlohmann::json defaults = app::paramsToJson(RecognizerParams());
  int refused = 0, accepted = 0;
  std::string accepted_list;
  for (const std::string& key : app::paramKeys()) {
    std::string pointer = "/" + key;
    for (char& c : pointer)
      if (c == '.') c = '/';
    const nlohmann::json current = defaults.at(nlohmann::json::json_pointer(pointer));
    std::vector<nlohmann::json> values;
    if (current.is_number_unsigned() && (key == "seed" || key == "max_memory_bytes"))
      values = {0u, std::numeric_limits<std::uint64_t>::max(), 1u};
    else if (current.is_number_integer())
      values = {0, -1, INT_MIN, INT_MAX};
    else if (current.is_number())
      values = {0.0, -1.0, 1e30, -1e30, 1e-30};
    else
      continue;  // booleans, the viewpoint
    for (const auto& v : values) {
      nlohmann::json doc = nlohmann::json::object();
      doc[nlohmann::json::json_pointer(pointer)] = v;
      const std::string what = key + " = " + v.dump();
      RecognizerParams params;
      params.pipeline.sampling_interval = 0.04f;  // unless the key is this one
      std::string why;
      if (!app::applyParamsJson(doc, params, &why)) {
        ++refused;
        EXPECT_NE(why.find(key), std::string::npos) << what << ": " << why;
        continue;
      }
      if (!params.validate(&why)) {
        ++refused;
        EXPECT_NE(why.find(leaf(key)), std::string::npos) << what << ": " << why;
        continue;
      }
      ++accepted;
      accepted_list += " " + what;
      Recognizer r(params);
      r.setModel(tinyModel());
      r.setScene(tinyScene());
      testing::internal::CaptureStderr();
      const RecognizerResult result = r.recognize();
      const std::string err = testing::internal::GetCapturedStderr();
      if (!result.ok) {
        EXPECT_NE(result.reason.find(leaf(key)), std::string::npos)
            << what << ": " << result.reason;
        EXPECT_FALSE(err.empty()) << what;
      }
    }
  }
  std::printf("  %d hostile values refused by name, %d legal ones ran:%s\n", refused, accepted,
              accepted_list.c_str());
  EXPECT_GT(refused, 100);
}

/// NaN and infinities (which JSON cannot carry) straight into the structs: every floating
/// parameter refuses both, by name.
TEST(HostileParameters, RecognizerParamsNonFinite) {
  using Get = std::function<float&(RecognizerParams&)>;
  const std::vector<std::pair<std::string, Get>> fields{
      {"sampling_interval",
       [](RecognizerParams& p) -> float& { return p.pipeline.sampling_interval; }},
      {"interval_divisor",
       [](RecognizerParams& p) -> float& { return p.pipeline.interval_divisor; }},
      {"normal_averaging_radius_factor",
       [](RecognizerParams& p) -> float& { return p.pipeline.normal_averaging_radius_factor; }},
      {"bin_size_factor", [](RecognizerParams& p) -> float& { return p.pipeline.bin_size_factor; }},
      {"support_angle_deg",
       [](RecognizerParams& p) -> float& { return p.pipeline.support_angle_deg; }},
      {"max_planar_fraction",
       [](RecognizerParams& p) -> float& { return p.pipeline.max_planar_fraction; }},
      {"scene_image_fraction",
       [](RecognizerParams& p) -> float& { return p.pipeline.scene_image_fraction; }},
      {"merge_translation",
       [](RecognizerParams& p) -> float& { return p.pipeline.recognition.merge_translation; }},
      {"merge_rotation_deg",
       [](RecognizerParams& p) -> float& { return p.pipeline.recognition.merge_rotation_deg; }},
      {"merge_shared_fraction",
       [](RecognizerParams& p) -> float& { return p.pipeline.recognition.merge_shared_fraction; }},
      {"symmetry_extent_tolerance",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.symmetry_extent_tolerance;
       }},
      {"symmetry_min_gain",
       [](RecognizerParams& p) -> float& { return p.pipeline.recognition.symmetry_min_gain; }},
      {"lambda",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.correspondences.similarity.lambda;
       }},
      {"candidate_fraction",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.correspondences.candidate_fraction;
       }},
      {"outlier_iqr_factor",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.correspondences.outlier_iqr_factor;
       }},
      {"relative_similarity",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.correspondences.relative_similarity;
       }},
      {"rank_balanced_share",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.correspondences.rank_balanced_share;
       }},
      {"line_of_sight_max_see_through",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.line_of_sight_max_see_through;
       }},
      {"consistency_threshold",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.grouping.consistency_threshold;
       }},
      {"gamma",
       [](RecognizerParams& p) -> float& { return p.pipeline.recognition.grouping.gamma; }},
      {"min_consistent_fraction",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.grouping.min_consistent_fraction;
       }},
      {"distance_threshold",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.distance_threshold;
       }},
      {"normal_weight",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.normal_weight;
       }},
      {"spread_radius",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.spread_radius;
       }},
      {"min_valid_fraction",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.min_valid_fraction;
       }},
      {"min_normal_spread",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.min_normal_spread;
       }},
      {"max_free_space_violations",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.max_free_space_violations;
       }},
      {"free_space_depth",
       [](RecognizerParams& p) -> float& {
         return p.pipeline.recognition.verification.free_space_depth;
       }},
      {"icp_max_distance", [](RecognizerParams& p) -> float& { return p.icp_max_distance; }},
      {"inlier_distance", [](RecognizerParams& p) -> float& { return p.inlier_distance; }},
      {"merge_centroid_factor",
       [](RecognizerParams& p) -> float& { return p.merge_centroid_factor; }},
      {"max_surface_continuation",
       [](RecognizerParams& p) -> float& { return p.max_surface_continuation; }},
  };
  for (const auto& [name, get] : fields) {
    for (float v : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
      RecognizerParams params;
      get(params) = v;
      std::string why;
      EXPECT_FALSE(params.validate(&why)) << name << " = " << v;
      EXPECT_NE(why.find(name), std::string::npos) << name << " = " << v << ": " << why;
      // And the Recognizer says so through PCL_ERROR, with an empty result.
      Recognizer r(params);
      r.setModel(tinyModel());
      r.setScene(tinyScene());
      testing::internal::CaptureStderr();
      const RecognizerResult result = r.recognize();
      const std::string err = testing::internal::GetCapturedStderr();
      EXPECT_FALSE(result.ok) << name;
      EXPECT_TRUE(result.instances.empty()) << name;
      EXPECT_NE(err.find(name), std::string::npos) << name << ": " << err;
    }
  }
}

}  // namespace
}  // namespace pcl_spinrec
