// pcl_spinrec_recognize with several scenes (--scene repeated, --scenes) and --model-cache
// (issue 24): one result per scene with the model prepared once, the same instances as
// separate runs; the cache read back gives the same instances; a cache that does not fit is
// refused with exit code 2 and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app_runner.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class RecognizeScenes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    model_ = test::dataPath("stanford_bunny_scans/reconstruction/bun_zipper.ply");
    a_ = test::dataPath("stanford_bunny_scans/data/bun000.ply");
    b_ = test::dataPath("stanford_bunny_scans/data/bun045.ply");
  }
  void TearDown() override { fs::remove_all(dir_); }
  static json result(const fs::path& folder) {
    return json::parse(test::readFile(folder / "result.json"));
  }
  fs::path dir_;
  std::string model_, a_, b_;
};

TEST_F(RecognizeScenes, SeveralScenesGiveTheResultsOfSeparateRuns) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun045.ply");
  const fs::path both = dir_ / "both";
  const test::AppRun run = test::runRecognizeApp(
      {"--model", model_, "--scene", a_, "--scene", b_, "--quiet", "--out", both.string()}, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json first = result(both / "bun000"), second = result(both / "bun045");
  EXPECT_FALSE(first["model_preparation"]["reused"].get<bool>());
  EXPECT_TRUE(second["model_preparation"]["reused"].get<bool>());
  EXPECT_EQ(second["scene"], b_);
  for (const auto& [scene, got] : {std::pair{a_, first}, std::pair{b_, second}}) {
    const fs::path alone = dir_ / ("alone_" + fs::path(scene).stem().string());
    const test::AppRun single = test::runRecognizeApp(
        {"--model", model_, "--scene", scene, "--quiet", "--out", alone.string()}, dir_);
    ASSERT_EQ(single.exit_code, 0) << single.err;
    EXPECT_EQ(result(alone)["instances"], got["instances"]) << scene;
  }
  // The same through a list file (relative paths, a comment, a blank line).
  test::writeFile(dir_ / "scans.txt", "# two bunny scans\n" + fs::relative(a_, dir_).string() +
                                          "\n\n" + fs::relative(b_, dir_).string() + "\n");
  const fs::path listed = dir_ / "listed";
  const test::AppRun list =
      test::runRecognizeApp({"--model", model_, "--scenes", (dir_ / "scans.txt").string(),
                             "--quiet", "--out", listed.string()},
                            dir_);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(result(listed / "bun045")["instances"], second["instances"]);
}

TEST_F(RecognizeScenes, MissingSceneInTheListStopsBeforeAnyWork) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun045.ply");
  test::writeFile(dir_ / "scans.txt", a_ + "\n" + (dir_ / "nope.ply").string() + "\n");
  const test::AppRun run = test::runRecognizeApp(
      {"--model", model_, "--scenes", (dir_ / "scans.txt").string(), "--quiet"}, dir_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("scans.txt line 2: no such file"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");  // nothing recognized
}

TEST_F(RecognizeScenes, ModelCacheIsReadBackAndRefusedWhenItDoesNotFit) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/data/bun000.ply");
  const std::string cache = (dir_ / "cache").string();
  const fs::path file = dir_ / "cache" / "bun_zipper.spinrec-model";
  auto runWith = [&](const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--model", model_,    "--scene",
                                     a_,        "--quiet", "--model-cache",
                                     cache,     "--out",   (dir_ / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runRecognizeApp(args, dir_);
  };
  const test::AppRun write = runWith("write");
  ASSERT_EQ(write.exit_code, 0) << write.err;
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(result(dir_ / "write")["model_preparation"]["cache_loaded"].get<bool>());
  const test::AppRun read = runWith("read");
  ASSERT_EQ(read.exit_code, 0) << read.err;
  const json loaded = result(dir_ / "read");
  EXPECT_TRUE(loaded["model_preparation"]["cache_loaded"].get<bool>());
  EXPECT_TRUE(loaded["model_preparation"]["reused"].get<bool>());
  EXPECT_EQ(loaded["instances"], result(dir_ / "write")["instances"]);

  // Other parameters: refused, the parameter named; the file is left as it was.
  const std::string bytes = test::readFile(file);
  const test::AppRun other = runWith("other", {"--seed", "7"});
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("built with seed = 1, this run has seed = 7"), std::string::npos)
      << other.err;
  EXPECT_FALSE(fs::exists(dir_ / "other" / "result.json"));
  EXPECT_EQ(test::readFile(file), bytes);
  // Truncated: refused.
  test::writeFile(file, bytes.substr(0, bytes.size() - 100));
  const test::AppRun cut = runWith("cut");
  EXPECT_EQ(cut.exit_code, 2);
  EXPECT_NE(cut.err.find(file.string()), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("damaged or truncated"), std::string::npos) << cut.err;
  // Another version of the format: refused.
  std::string version = bytes;
  version[16] = static_cast<char>(version[16] + 1);
  test::writeFile(file, version);
  const test::AppRun old = runWith("old");
  EXPECT_EQ(old.exit_code, 2);
  EXPECT_NE(old.err.find("format version"), std::string::npos) << old.err;
}

}  // namespace
}  // namespace pcl_spinrec
