// Prepared-model files (pcl_spinrec/core/stages.h): one read back gives the model that was
// written; a file that does not fit (truncated, damaged, other format version, model or
// parameters) is refused with the reason and nothing of it used. (Quick enough for the
// sanitizer build; the reuse tests are test_prepared_model.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;

/// Simulated case 1 at a tenth of the rays.
SimulatedScene caseOne() {
  SimulationOptions options;
  options.resolution_factor = 0.1;
  SimulatedScene scene;
  std::string why;
  EXPECT_TRUE(simulatePreset("case1", options, scene, &why)) << why;
  return scene;
}

SurfaceInput meshSurface(const TriangleMesh& mesh) {
  SurfaceInput s;
  s.mesh = mesh;
  return s;
}

RecognizerParams testParams() {
  RecognizerParams p;
  p.execution.num_threads = 2;
  p.pipeline.sampling_interval = 0.02f;
  return p;
}

TEST(PreparedModelFiles, ReadBackAndRefusedWhenTheyDoNotFit) {
  const fs::path dir = fs::temp_directory_path() / "pcl_spinrec_test_prepared_refusals";
  fs::create_directories(dir);
  const SimulatedScene simulated = caseOne();
  Recognizer r(testParams());
  r.setModel(meshSurface(simulated.models.at("carton")));
  r.setScene(meshSurface(simulated.scan_mesh));
  ASSERT_TRUE(r.recognize().ok);
  const PreparedModel& prepared = *r.preparedModel();
  const auto record = r.modelRecord(prepared.d);
  const std::string good = (dir / "good.spinrec-model").string();
  std::string why;
  ASSERT_TRUE(savePreparedModel(good, prepared, record, "carton", &why)) << why;
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    const std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  };
  PreparedModel out;
  // Read back whole: the same model.
  ASSERT_TRUE(loadPreparedModel(good, record, "carton", out, &why)) << why;
  ASSERT_EQ(out.levels.size(), prepared.levels.size());
  for (std::size_t k = 0; k < out.levels.size(); ++k) {
    EXPECT_TRUE(out.levels[k].samples.points == prepared.levels[k].samples.points);
    EXPECT_TRUE(out.levels[k].fine == prepared.levels[k].fine);
    EXPECT_TRUE(out.levels[k].coarse == prepared.levels[k].coarse);
    EXPECT_EQ(out.levels[k].image_points, prepared.levels[k].image_points);
  }
  EXPECT_EQ(out.d, prepared.d);
  out = PreparedModel();
  // Truncated.
  EXPECT_FALSE(loadPreparedModel(write("cut", bytes.substr(0, bytes.size() / 2)), record, "carton",
                                 out, &why));
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  // One byte changed in the samples.
  std::string damaged = bytes;
  damaged[damaged.size() / 2] ^= 0x5a;
  EXPECT_FALSE(loadPreparedModel(write("damaged", damaged), record, "carton", out, &why));
  EXPECT_NE(why.find("damaged"), std::string::npos) << why;
  // Another format version (the u32 after the 16-byte magic).
  std::string version = bytes;
  version[16] = static_cast<char>(version[16] + 1);
  EXPECT_FALSE(loadPreparedModel(write("version", version), record, "carton", out, &why));
  EXPECT_NE(why.find("format version"), std::string::npos) << why;
  // Not a prepared model at all.
  EXPECT_FALSE(
      loadPreparedModel(write("text", "ply\nformat ascii 1.0\n"), record, "carton", out, &why));
  EXPECT_NE(why.find("not a pcl_spinrec prepared-model file"), std::string::npos) << why;
  // Another model.
  EXPECT_FALSE(loadPreparedModel(good, record, "jig", out, &why));
  EXPECT_NE(why.find("prepared from carton"), std::string::npos) << why;
  // Other parameters: the first that differs is named with both values.
  RecognizerParams other = testParams();
  other.pipeline.support_angle_deg = 80.f;
  Recognizer r2(other);
  EXPECT_FALSE(loadPreparedModel(good, r2.modelRecord(prepared.d), "carton", out, &why));
  EXPECT_NE(why.find("support_angle_deg = 100"), std::string::npos) << why;
  EXPECT_NE(why.find("support_angle_deg = 80"), std::string::npos) << why;
  // Another d.
  EXPECT_FALSE(loadPreparedModel(good, r.modelRecord(2.f * prepared.d), "carton", out, &why));
  EXPECT_NE(why.find("sampling_interval"), std::string::npos) << why;
  // Nothing of a refused file was used.
  EXPECT_TRUE(out.levels.empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pcl_spinrec
