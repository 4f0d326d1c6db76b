// pcl_spinrec_recognize with a parts list (--model repeated, --models LIST; issue 25): every
// model in one run, models of one d sharing the scene's preparation, their instances competing
// for the scan's surface; a missing, unreadable or empty model stops the run before any work
// with the file and line, exit code 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app_runner.h"
#include "png_decode.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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
  // --model-cache keeps one model.
  run = runList(model_ + "\n", {"--model-cache", (dir_ / "cache").string()});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--model-cache"), std::string::npos) << run.err;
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
  const json parts = read(out / "parts.json");
  ASSERT_EQ(parts["models"].size(), 2u);
  EXPECT_EQ(parts["models"][0]["name"], "bun_zipper");
  EXPECT_EQ(parts["models"][1]["name"], "bun_zipper_2");
  EXPECT_EQ(parts["scene_preparations"].size(), 1u);
  EXPECT_EQ(parts["models"][1]["instances"], 0);
  EXPECT_GE(parts["models"][1]["dropped_by_competition"].get<int>(), 1);
  EXPECT_GE(parts["models"][0]["instances"].get<int>(), 1);
  const fs::path alone = dir_ / "alone";
  const test::AppRun single = test::runRecognizeApp(
      {"--model", model_, "--scene", scene_, "--quiet", "--out", alone.string()}, dir_);
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(read(out / "bun_zipper" / "result.json")["instances"],
            read(alone / "result.json")["instances"]);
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
