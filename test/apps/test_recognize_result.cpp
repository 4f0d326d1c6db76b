// pcl_spinrec_recognize on a small real case (issue 8): the PCL milk-carton scene at d = 1 cm.
// result.json validates against docs/result_schema.json, records the parameters the run used
// (the --params file with a flag overriding it), and its poses are the library's Recognizer
// poses for the same inputs and parameters; result.png has the requested size and shows the
// scene and the recognized carton; no temporary file is left.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "app_runner.h"
#include "json_schema_lite.h"
#include "png_decode.h"
#include "recognize/params_json.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

/// Vertex count announced by a PLY header (-1 when there is none).
long plyVertexCount(const fs::path& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line) && line != "end_header";)
    if (line.rfind("element vertex ", 0) == 0) return std::stol(line.substr(15));
  return -1;
}

TEST(RecognizeResult, MilkSceneMatchesSchemaLibraryAndPicture) {
  const std::string model_file = "pcl/milk.pcd";
  const std::string scene_file = "pcl/milk_cartoon_all_small_clorox.pcd";
  PCL_SPINREC_REQUIRE_DATA(model_file);
  PCL_SPINREC_REQUIRE_DATA(scene_file);
  const fs::path dir = test::freshTempDir("milk");
  const fs::path out = dir / "out";
  const fs::path params_path = dir / "params.json";
  test::writeFile(params_path,
                  R"({"sampling_interval": 0.01, "seed": 7, "recognition": {"max_instances": 3}})");
  const int width = 320, height = 200;
  const test::AppRun run = test::runRecognizeApp(
      {"--model", test::dataPath(model_file), "--scene", test::dataPath(scene_file), "--params",
       params_path.string(), "--seed", "5", "--threads", "2", "--image-size",
       std::to_string(width) + "x" + std::to_string(height), "--out", out.string()},
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("1 instance(s) found"), std::string::npos) << run.out;
  // stderr is a file here: plain progress lines, no bar.
  EXPECT_EQ(run.err.find('\r'), std::string::npos);
  EXPECT_NE(run.err.find("resampling ..."), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("matching: done in"), std::string::npos) << run.err;

  // Files: all five and the instances folder, nothing temporary left.
  for (const char* name : {"result.json", "model_in_scene.ply", "scene_labeled.ply", "result.png",
                           "instances.txt", "instances", "scan_points.ply"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  EXPECT_EQ(test::listFolder(out).size(), 7u);
  EXPECT_EQ(test::listFolder(out / "instances"), std::vector<std::string>{"milk_1.ply"});

  // result.json against its schema.
  const Json schema = Json::parse(test::readFile(PCL_SPINREC_RESULT_SCHEMA));
  const Json result = Json::parse(test::readFile(out / "result.json"));
  const std::vector<std::string> errors = test::validateJson(result, schema);
  for (const auto& e : errors) ADD_FAILURE() << "result.json" << e;
  ASSERT_TRUE(errors.empty());

  // The parameters recorded are those the run used: defaults, the file, then the flags.
  RecognizerParams expected;
  expected.pipeline.sampling_interval = 0.01f;
  expected.pipeline.recognition.max_instances = 3;
  expected.execution.seed = 5;  // --seed overrides the file's 7
  expected.execution.num_threads = 2;
  SurfaceInput model, scene;
  std::string why;
  ASSERT_TRUE(loadSurface(test::dataPath(model_file), model, &why)) << why;
  ASSERT_TRUE(loadSurface(test::dataPath(scene_file), scene, &why)) << why;
  RecognizerParams recorded_as = expected;
  ASSERT_TRUE(scene.viewpoint.has_value());  // the PCD's VIEWPOINT, used by verification
  recorded_as.pipeline.recognition.verification.has_viewpoint = true;
  recorded_as.pipeline.recognition.verification.viewpoint = *scene.viewpoint;
  EXPECT_EQ(result["parameters"], app::paramsToJson(recorded_as));
  EXPECT_EQ(result["params_file"], params_path.string());
  EXPECT_EQ(result["image_size"], Json::array({width, height}));

  // The library on the same inputs and parameters gives the same instances.
  Recognizer recognizer(expected);
  recognizer.setModel(model);
  recognizer.setScene(scene);
  const RecognizerResult r = recognizer.recognize();
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(result["instances"].size(), r.instances.size());
  ASSERT_EQ(r.instances.size(), 1u);
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    const Json& inst = result["instances"][k];
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) {
        EXPECT_FLOAT_EQ(inst["T_scene_model"][row][col].get<float>(),
                        r.instances[k].T_scene_model(row, col))
            << "instance " << k << " (" << row << ", " << col << ")";
        EXPECT_FLOAT_EQ(inst["T_before_icp"][row][col].get<float>(),
                        r.instances[k].T_before_icp(row, col));
      }
    EXPECT_EQ(inst["inliers"], r.instances[k].inliers);
    EXPECT_FLOAT_EQ(inst["score"].get<float>(), r.instances[k].score);
  }
  EXPECT_EQ(result["counts"]["scene_samples"], r.pipeline.scene_samples.size());
  EXPECT_EQ(result["model_preparation"]["reconstructed"], r.model_reconstructed);
  EXPECT_EQ(result["model_preparation"]["extra_averaging"], r.extra_model_averaging);
  EXPECT_DOUBLE_EQ(result["model_preparation"]["model_roughness_deg"].get<double>(),
                   r.model_roughness_deg);
  EXPECT_GT(r.model_roughness_deg, 0.0);  // measured (milk.pcd: about 5 degrees)
  EXPECT_EQ(plyVertexCount(out / "scene_labeled.ply"),
            static_cast<long>(r.pipeline.scene_samples.size()));
  EXPECT_EQ(plyVertexCount(out / "model_in_scene.ply"),
            static_cast<long>(r.instances.size() * r.pipeline.model_samples.size()));
  // instances/milk_1.ply: the model's own points (a cloud model: no faces) moved to the pose.
  pcl::PointCloud<pcl::PointNormal> placed;
  ASSERT_EQ(pcl::io::loadPLYFile((out / "instances" / "milk_1.ply").string(), placed), 0);
  std::vector<Eigen::Vector3f> finite;
  for (const auto& q : *model.cloud)
    if (q.getVector3fMap().allFinite()) finite.push_back(q.getVector3fMap());
  ASSERT_EQ(placed.size(), finite.size());
  const Eigen::Matrix4f& T = r.instances[0].T_scene_model;
  double worst = 0.0;
  for (std::size_t i = 0; i < finite.size(); ++i) {
    const Eigen::Vector3f expected_point =
        T.topLeftCorner<3, 3>() * finite[i] + T.topRightCorner<3, 1>();
    worst = std::max(worst, double((placed[i].getVector3fMap() - expected_point).norm()));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_TRUE(placed[0].getNormalVector3fMap().allFinite());  // the model's normals, turned

  // scan_points.ply: every finite scene point as read, with the model (0) and instance (0) of
  // the placed model samples it lies within d of, -1 elsewhere.
  pcl::PCLPointCloud2 labeled;
  ASSERT_EQ(pcl::io::loadPLYFile((out / "scan_points.ply").string(), labeled), 0);
  std::vector<std::string> fields;
  for (const auto& f : labeled.fields) fields.push_back(f.name);
  EXPECT_EQ(fields, (std::vector<std::string>{"x", "y", "z", "model", "instance"}));
  const std::vector<Eigen::Vector3f> scene_points = scene.positions();
  ASSERT_EQ(labeled.width * labeled.height, scene_points.size());
  const float d = r.pipeline.sampling_interval;
  std::vector<Eigen::Vector3f> model_placed;
  for (const Eigen::Vector3f& p : r.pipeline.model_samples.points)
    model_placed.push_back(T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>());
  std::size_t on_instance = 0, checked = 0;
  for (std::size_t i = 0; i < scene_points.size(); ++i) {
    float xyz[3];
    std::int32_t ids[2];
    std::memcpy(xyz, &labeled.data[i * labeled.point_step], sizeof xyz);
    std::memcpy(ids, &labeled.data[i * labeled.point_step + 12], sizeof ids);
    ASSERT_EQ(Eigen::Vector3f(xyz[0], xyz[1], xyz[2]), scene_points[i]) << i;
    ASSERT_EQ(ids[0], ids[1]) << i;  // (0, 0) or (-1, -1): one model, one instance
    on_instance += ids[1] == 0;
    if (i % 50 != 0) continue;  // the nearest placed sample, by brute force, on every 50th
    float nearest = INFINITY;
    for (const Eigen::Vector3f& q : model_placed)
      nearest = std::min(nearest, (q - scene_points[i]).norm());
    EXPECT_EQ(ids[1] == 0, nearest <= d) << i << " at " << nearest;
    ++checked;
  }
  EXPECT_GT(on_instance, 200u);  // the carton's side facing the camera
  EXPECT_LT(on_instance, scene_points.size() / 2);
  EXPECT_GT(checked, 100u);

  // result.png: the requested size, not blank, and the carton drawn in its colour.
  test::DecodedPng png;
  ASSERT_TRUE(test::decodePng((out / "result.png").string(), png, &why)) << why;
  EXPECT_EQ(png.width, width);
  EXPECT_EQ(png.height, height);
  double sum = 0.0, sum2 = 0.0;
  std::size_t red = 0;
  for (std::size_t i = 0; i < png.rgb.size(); i += 3) {
    for (int c = 0; c < 3; ++c) {
      sum += png.rgb[i + c];
      sum2 += static_cast<double>(png.rgb[i + c]) * png.rgb[i + c];
    }
    // Instance 0 is drawn in (230, 60, 50) times a shade in [0.35, 1]; the scene is grey.
    if (png.rgb[i] > 2 * png.rgb[i + 1] + 10 && png.rgb[i] > 2 * png.rgb[i + 2] + 10) ++red;
  }
  const double n = static_cast<double>(png.rgb.size());
  const double variance = sum2 / n - (sum / n) * (sum / n);
  EXPECT_GT(variance, 100.0);
  EXPECT_GT(red, 100u) << "the recognized carton is not in the picture";
  std::printf("milk via the app: %zu instance(s), png variance %.0f, %zu carton pixels\n",
              r.instances.size(), variance, red);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace pcl_spinrec
