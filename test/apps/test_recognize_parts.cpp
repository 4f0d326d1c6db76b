// pcl_spinrec_recognize with a parts list (--model repeated, --models LIST; issue 25): every
// model in one run, models of one d sharing the scene's preparation, their instances competing
// for the scan's surface; a missing, unreadable or empty model stops the run before any work
// with the file and line, exit code 2.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "app_runner.h"
#include "json_schema_lite.h"
#include "png_decode.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The (model, instance) field pairs of the parts list's binary scene_labeled.ply, one per
/// vertex; empty when the header is not the one the app writes.
std::vector<std::pair<std::int32_t, std::int32_t>> labeledVertices(const fs::path& file) {
  const std::string text = test::readFile(file);
  const std::string end = "end_header\n";
  const std::size_t body = text.find(end);
  const std::size_t count_at = text.find("element vertex ");
  if (body == std::string::npos || count_at == std::string::npos ||
      text.find("property int model\nproperty int instance\n") == std::string::npos)
    return {};
  const std::size_t n = std::stoul(text.substr(count_at + 15));
  const std::size_t record = 3 * 4 + 3 + 2 * 4, start = body + end.size();
  if (text.size() != start + n * record) return {};
  std::vector<std::pair<std::int32_t, std::int32_t>> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(&out[i].first, text.data() + start + i * record + 15, 4);
    std::memcpy(&out[i].second, text.data() + start + i * record + 19, 4);
  }
  return out;
}

class RecognizeParts : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    model_ = test::dataPath("stanford_bunny_scans/reconstruction/bun_zipper.ply");
    scene_ = test::dataPath("stanford_bunny_scans/data/bun000.ply");
  }
  void TearDown() override { fs::remove_all(dir_); }
  static json read(const fs::path& file) { return json::parse(test::readFile(file)); }
  /// Runs the app on the scene with `list` written to parts.txt; returns the run.
  test::AppRun runList(const std::string& list, const std::vector<std::string>& more = {}) {
    test::writeFile(dir_ / "parts.txt", list);
    std::vector<std::string> args = {"--models", (dir_ / "parts.txt").string(), "--scene", scene_,
                                     "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    return test::runRecognizeApp(args, dir_);
  }
  fs::path dir_;
  std::string model_, scene_;
};

TEST_F(RecognizeParts, AMissingEmptyOrBadModelStopsBeforeAnyWork) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun000.ply");
  test::AppRun run = runList("# parts\n" + model_ + "\n\nnope.ply\n");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("parts.txt line 4: model '"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("nope.ply': no such file"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");

  test::writeFile(dir_ / "empty.ply", "");
  run = runList(model_ + " bunny\nempty.ply\n");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("parts.txt line 2: model '"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");

  for (const char* scale : {"0", "-1", "x", "nan"}) {
    run = runList(model_ + " bunny " + scale + "\n");
    EXPECT_EQ(run.exit_code, 2) << scale;
    EXPECT_NE(run.err.find("parts.txt line 1: SCALE must be a finite number > 0"),
              std::string::npos)
        << run.err;
  }
  run = runList("# nothing\n");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("lists no model"), std::string::npos) << run.err;
  // A folder: every model file in it; an empty model file there stops the run the same way.
  const fs::path folder = dir_ / "models";
  fs::create_directories(folder);
  test::writeFile(folder / "notes.md", "not a model\n");
  run = test::runRecognizeApp({"--models", folder.string(), "--scene", scene_, "--quiet"}, dir_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("holds no model file"), std::string::npos) << run.err;
  test::writeFile(folder / "b_empty.ply", "");
  fs::copy_file(model_, folder / "a_bunny.ply");
  run = test::runRecognizeApp({"--models", folder.string(), "--scene", scene_, "--quiet"}, dir_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("b_empty.ply'"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
}

// pcl_spinrec_prepare_models writes every model of the list once; a parts-list run with
// --model-cache reads them instead of preparing them and finds what it finds without them; a
// library prepared at another d is refused with what differs, before any result is written.
TEST_F(RecognizeParts, APreparedModelLibraryIsReadByThePartsList) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun000.ply");
  test::writeFile(dir_ / "parts.txt", model_ + " bunny\n" + model_ + " half 0.5\n");
  const std::string list = (dir_ / "parts.txt").string(), lib = (dir_ / "lib").string();
  test::AppRun prep = test::runApp(PCL_SPINREC_PREPARE_MODELS_APP,
                                   {"--models", list, "--out", lib, "--interval", "0.003"}, dir_);
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  EXPECT_NE(prep.out.find("bunny: d = 0.003"), std::string::npos) << prep.out;
  EXPECT_NE(prep.out.find("half: d = 0.003"), std::string::npos) << prep.out;
  ASSERT_TRUE(fs::is_regular_file(dir_ / "lib" / "bunny.spinrec-model"));
  ASSERT_TRUE(fs::is_regular_file(dir_ / "lib" / "half.spinrec-model"));

  const std::vector<std::string> common = {"--models",   list,    "--scene", scene_,
                                           "--interval", "0.003", "--quiet"};
  auto withArgs = [&](std::vector<std::string> more) {
    std::vector<std::string> args = common;
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  const test::AppRun cached = test::runRecognizeApp(
      withArgs({"--model-cache", lib, "--out", (dir_ / "cached").string()}), dir_);
  ASSERT_EQ(cached.exit_code, 0) << cached.err;
  const test::AppRun fresh =
      test::runRecognizeApp(withArgs({"--out", (dir_ / "fresh").string()}), dir_);
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  for (const char* name : {"bunny", "half"}) {
    const json c = read(dir_ / "cached" / name / "result.json");
    EXPECT_TRUE(c["model_preparation"]["cache_loaded"].get<bool>()) << name;
    EXPECT_TRUE(c["model_preparation"]["reused"].get<bool>()) << name;
    const json f = read(dir_ / "fresh" / name / "result.json");
    EXPECT_FALSE(f["model_preparation"]["cache_loaded"].get<bool>()) << name;
    EXPECT_EQ(c["instances"], f["instances"]) << name;
  }
  EXPECT_GE(read(dir_ / "cached" / "result.json")["models"][0]["instances"].size(), 1u);

  const test::AppRun other =
      test::runApp(PCL_SPINREC_RECOGNIZE_APP,
                   {"--models", list, "--scene", scene_, "--interval", "0.004", "--quiet",
                    "--model-cache", lib, "--out", (dir_ / "other").string()},
                   dir_);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("bunny.spinrec-model"), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("sampling_interval"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(dir_ / "other" / "result.json"));

  // A folder of model files: each named by its stem.
  fs::create_directories(dir_ / "folder");
  fs::copy_file(model_, dir_ / "folder" / "rabbit.ply");
  prep = test::runApp(PCL_SPINREC_PREPARE_MODELS_APP,
                      {"--models", (dir_ / "folder").string(), "--out", lib}, dir_);
  EXPECT_EQ(prep.exit_code, 0) << prep.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "lib" / "rabbit.spinrec-model"));

  prep = test::runApp(PCL_SPINREC_PREPARE_MODELS_APP, {"--models", list}, dir_);
  EXPECT_EQ(prep.exit_code, 2);
  EXPECT_NE(prep.err.find("--out"), std::string::npos) << prep.err;
  test::writeFile(dir_ / "bad.txt", model_ + "\nnope.ply\n");
  prep = test::runApp(PCL_SPINREC_PREPARE_MODELS_APP,
                      {"--models", (dir_ / "bad.txt").string(), "--out", lib}, dir_);
  EXPECT_EQ(prep.exit_code, 2);
  EXPECT_NE(prep.err.find("bad.txt line 2: model '"), std::string::npos) << prep.err;
}

// The bunny twice: one d, one scene preparation; the first keeps what a one-model run finds,
// and the second's instances, on the same surface with the same scores, all go to the first.
TEST_F(RecognizeParts, TheSameModelTwiceSharesTheSceneAndLosesEveryPoint) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun000.ply");
  const fs::path out = dir_ / "parts";
  const test::AppRun run = test::runRecognizeApp(
      {"--model", model_, "--model", model_, "--scene", scene_, "--quiet", "--out", out.string()},
      dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json parts = read(out / "result.json");
  const std::vector<std::string> errors =
      test::validateJson(parts, json::parse(test::readFile(PCL_SPINREC_PARTS_RESULT_SCHEMA)));
  for (const auto& e : errors) ADD_FAILURE() << e;
  EXPECT_EQ(parts["kind"], "parts_list");
  ASSERT_EQ(parts["models"].size(), 2u);
  EXPECT_EQ(parts["models"][0]["name"], "bun_zipper");
  EXPECT_EQ(parts["models"][1]["name"], "bun_zipper_2");
  EXPECT_EQ(parts["scene_preparations"].size(), 1u);  // one d: prepared once
  EXPECT_EQ(parts["reference_preparation"], 0);
  EXPECT_EQ(parts["models"][1]["instances"].size(), 0u);
  EXPECT_GE(parts["models"][1]["dropped_by_competition"].get<int>(), 1);
  ASSERT_GE(parts["models"][0]["instances"].size(), 1u);
  // scene_labeled.ply: the reference preparation's samples, those the bunny's instances claim
  // labelled (model 0, instance k), nothing labelled for the second model.
  const auto labels = labeledVertices(out / "scene_labeled.ply");
  ASSERT_EQ(labels.size(), parts["scene_preparations"][0]["samples"].get<std::size_t>());
  std::size_t claimed = 0;
  for (const auto& [m, k] : labels) {
    EXPECT_TRUE(m == -1 || m == 0) << m;
    if (m == 0) {
      ++claimed;
      EXPECT_LT(static_cast<std::size_t>(k), parts["models"][0]["instances"].size());
    }
  }
  std::size_t listed = 0;
  for (const auto& inst : parts["models"][0]["instances"])
    listed += inst["claimed_samples"].get<std::size_t>();
  EXPECT_EQ(claimed, listed);
  EXPECT_GT(claimed, 100u);
  const fs::path alone = dir_ / "alone";
  const test::AppRun single = test::runRecognizeApp(
      {"--model", model_, "--scene", scene_, "--quiet", "--out", alone.string()}, dir_);
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(read(out / "bun_zipper" / "result.json")["instances"],
            read(alone / "result.json")["instances"]);
  for (std::size_t k = 0; k < parts["models"][0]["instances"].size(); ++k)
    EXPECT_EQ(parts["models"][0]["instances"][k]["T_scene_model"],
              read(alone / "result.json")["instances"][k]["T_scene_model"]);
  EXPECT_EQ(read(out / "bun_zipper_2" / "result.json")["instances"].size(), 0u);
  EXPECT_TRUE(fs::is_regular_file(out / "bun_zipper" / "result.png"));
  // The parts list's own picture: the instances of every model in the model's colour over the
  // grey scene; the bunny's (the first model's colour) is there.
  test::DecodedPng png;
  std::string why;
  ASSERT_TRUE(test::decodePng((out / "result.png").string(), png, &why)) << why;
  EXPECT_EQ(png.width, 960);
  EXPECT_EQ(png.height, 720);
  std::size_t coloured = 0;
  for (std::size_t i = 0; i + 2 < png.rgb.size(); i += 3)
    coloured += png.rgb[i] != png.rgb[i + 1] || png.rgb[i + 1] != png.rgb[i + 2];
  EXPECT_GT(coloured, 1000u);
}

}  // namespace
}  // namespace pcl_spinrec
