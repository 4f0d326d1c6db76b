// pcl_spinrec_recognize hardening (issue 10): hostile values of every numeric option give exit
// 2 naming the option; a run beyond the memory budget is refused before it allocates; SIGINT
// stops a run within a second and leaves no file in --out; result.json (minus timings) is
// byte-identical between runs and between 1 and 2 threads.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>

#include <array>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app_runner.h"
#include "pcl_spinrec/core/pipeline.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A 10 m x 10 m floor with a 0.5 m box on it (the scene) and the box (the model), as ASCII PLY.
std::string gridPly(float size, int n, bool with_box) {
  std::vector<std::array<float, 3>> v;
  std::vector<std::array<int, 3>> f;
  const float h = size / float(n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v.push_back({i * h, j * h, 0.f});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      f.push_back({a, a + 1, a + n + 1});
      f.push_back({a, a + n + 1, a + n});
    }
  if (with_box) {
    const int b = static_cast<int>(v.size());
    for (int k = 0; k < 8; ++k)
      v.push_back({4.f + 0.5f * (k & 1), 4.f + 0.5f * (k >> 1 & 1), 0.5f * (k >> 2)});
    const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                              {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : faces) f.push_back({b + t[0], b + t[1], b + t[2]});
  }
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << v.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << f.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : v) s << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const auto& t : f) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return s.str();
}

class RecognizeHardening : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    scene_ = (dir_ / "scene.ply").string();
    test::writeFile(scene_, gridPly(10.f, 41, true));
    std::string box = gridPly(0.f, 0, true);
    model_ = (dir_ / "box.ply").string();
    // The box alone: its 8 vertices are appended after the (empty) grid.
    test::writeFile(model_, box);
    out_ = (dir_ / "out").string();
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }
  fs::path dir_;
  std::string scene_, model_, out_;
};

TEST_F(RecognizeHardening, HostileNumericOptionsAreRefusedByName) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"--interval", {"-1", "nan", "inf", "-inf", "1e39", "abc", ""}},
      {"--threads", {"-1", "1025", "2147483647", "99999999999", "1e9", "nan", "abc"}},
      {"--seed", {"-1", "1e30", "18446744073709551616", "abc", "nan", ""}},
      {"--max-instances", {"-1", "-2147483648", "99999999999", "nan", "1.5"}},
      {"--image-size", {"0x0", "-5x5", "100000x100", "nanxnan", "10", "8193x100"}},
      {"--max-memory", {"0", "-1", "0%", "101%", "nan", "inf", "5X", "1e30G", "G", "%"}},
  };
  for (const auto& [option, values] : cases)
    for (const auto& value : values) {
      const test::AppRun run = test::runRecognizeApp(
          {"--model", model_, "--scene", scene_, option, value, "--out", out_}, dir_);
      EXPECT_EQ(run.exit_code, 2) << option << " " << value << ": " << run.err;
      EXPECT_NE(run.err.find(option.substr(2)), std::string::npos)
          << option << " " << value << " not named in: " << run.err;
      EXPECT_FALSE(fs::exists(out_)) << option << " " << value;
    }
}

TEST_F(RecognizeHardening, TinyIntervalOnTenMetreSceneIsRefusedBeforeAllocating) {
  const auto t0 = Clock::now();
  const test::AppRun run = test::runRecognizeApp(
      {"--model", model_, "--scene", scene_, "--interval", "1e-9", "--out", out_}, dir_);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("  refused in %.2f s: %s", seconds, run.err.c_str());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("memory budget"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("--max-memory"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("sampling_interval d = 1e-09"), std::string::npos) << run.err;
  EXPECT_LT(seconds, 5.0);
  EXPECT_FALSE(fs::exists(out_));
  // A budget too small for an ordinary interval is refused the same way, and the default runs.
  const test::AppRun small = test::runRecognizeApp(
      {"--model", model_, "--scene", scene_, "--interval", "0.05", "--max-memory", "1M"}, dir_);
  EXPECT_EQ(small.exit_code, 2) << small.err;
  EXPECT_NE(small.err.find("max_memory_bytes = 1.0 MiB"), std::string::npos) << small.err;
  const test::AppRun fits = test::runRecognizeApp(
      {"--model", model_, "--scene", scene_, "--interval", "0.05", "--max-memory", "50%"}, dir_);
  EXPECT_NE(fits.exit_code, 2) << fits.err;
}

TEST_F(RecognizeHardening, SigintStopsTheDemoWithinASecondAndWritesNothing) {
  // Interrupted in each stage: the scan simulation, resampling, the spin images, the matching
  // (the app prints "stage ..." on stderr when a stage starts), a short while into it.
  for (const std::string stage : {"simulating scan", "resampling", "spin images", "matching"}) {
    const fs::path out = dir_ / ("out_" + stage.substr(0, 4));
    const pid_t pid = test::spawnRecognizeApp({"--demo", "--out", out.string()}, dir_);
    ASSERT_GT(pid, 0);
    int status = 0;
    bool ended = false, reached = false;
    const auto start = Clock::now();
    while (!reached && Clock::now() - start < std::chrono::seconds(120)) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        ended = true;
        break;
      }
      reached = test::readFile(dir_ / "app.stderr").find(stage + " ...") != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (ended || !reached) {
      if (!ended) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
      }
      ADD_FAILURE() << "the demo never reached '" << stage << "'";
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    const auto t0 = Clock::now();
    kill(pid, SIGINT);
    // Wait at most 5 s (then kill it, so that a failing test does not hang).
    bool exited = false;
    while (Clock::now() - t0 < std::chrono::seconds(5)) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!exited) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
    }
    const std::string err = test::readFile(dir_ / "app.stderr");
    std::printf("  SIGINT during '%s' (%.1f s into the run): exited in %.3f s, code %d\n",
                stage.c_str(), std::chrono::duration<double>(t0 - start).count(), seconds,
                WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    EXPECT_TRUE(exited) << stage;
    EXPECT_LE(seconds, 1.0) << stage << ": " << err;
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130) << stage << ": " << err;
    EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
    EXPECT_TRUE(test::listFolder(out).empty()) << out << " has files";
  }
}

/// result.json without what legitimately differs between runs: timings, the command line and
/// the thread count.
std::string comparable(const fs::path& result_json) {
  nlohmann::json j = nlohmann::json::parse(test::readFile(result_json));
  j.erase("timings_s");
  j.erase("command_line");
  j.erase("threads_used");
  j["parameters"].erase("threads");
  return j.dump(1);
}

/// The demo's ground-truth line "ground truth: F found, M missed, X false" is "4 found, 0 missed,
/// 0 false": all four cartons, no false instance (issue 23). carton_1, seen nearly end-on, was
/// the one missed until the surface-continuation filter stopped counting the floor under its
/// bottom face as its surface (refine_instances.cpp, surfaceInliers()).
void expectDemoReport(const std::string& output) {
  const std::string key = "ground truth: ";
  const std::size_t at = output.find(key);
  ASSERT_NE(at, std::string::npos) << "no ground-truth line in\n" << output;
  int found = -1, missed = -1, false_ = -1;
  ASSERT_EQ(std::sscanf(output.c_str() + at + key.size(), "%d found, %d missed, %d false", &found,
                        &missed, &false_),
            3)
      << output.substr(at, 120);
  EXPECT_EQ(found, 4) << output.substr(at, 120);
  EXPECT_EQ(missed, 0) << output.substr(at, 120);
  EXPECT_EQ(false_, 0) << output.substr(at, 120);
}

/// Three runs of the app: the first with the default seed and thread count (as a user runs it),
/// then that seed given explicitly with 2 threads and with 1 thread. Their result.json (minus
/// timings) and PLY files must be byte-identical. With `demo_report`, the first run's
/// ground-truth line is checked too (expectDemoReport).
void expectDeterministic(const std::vector<std::string>& args, const fs::path& dir,
                         bool demo_report = false) {
  const std::string seed = std::to_string(ExecutionContext{}.seed);
  const std::vector<std::vector<std::string>> variants = {
      {}, {"--threads", "2", "--seed", seed}, {"--threads", "1", "--seed", seed}};
  std::vector<std::string> runs;
  std::vector<std::string> plys;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const fs::path out = dir / ("run" + std::to_string(k));
    std::vector<std::string> a = args;
    a.insert(a.end(), variants[k].begin(), variants[k].end());
    a.insert(a.end(), {"--quiet", "--out", out.string()});
    const test::AppRun run = test::runRecognizeApp(a, dir);
    ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.err;
    if (k == 0 && demo_report) expectDemoReport(run.out + run.err);
    runs.push_back(comparable(out / "result.json"));
    plys.push_back(test::readFile(out / "model_in_scene.ply") +
                   test::readFile(out / "scene_labeled.ply"));
  }
  std::printf("  %zu bytes of result.json compared, %zu bytes of PLY\n", runs[0].size(),
              plys[0].size());
  EXPECT_EQ(runs[0], runs[1]) << "the default thread count and 2 threads differ";
  EXPECT_EQ(runs[0], runs[2]) << "the default thread count and 1 thread differ";
  EXPECT_EQ(plys[0], plys[1]);
  EXPECT_EQ(plys[0], plys[2]);
}

// Also the README's demo command (scripts/demo.sh runs `--demo`): it finds all four cartons and
// every instance it reports lies within tolerance of one (no false one).
TEST_F(RecognizeHardening, DemoResultIsIdenticalAcrossRunsAndThreadCounts) {
  expectDeterministic({"--demo"}, dir_, /*demo_report=*/true);
}

// The same demo result.json (timings aside) whatever code paths the CPU offers: glibc's libm
// with AVX2, FMA and AVX-512 masked, and Embree's ISA capped at SSE2 (issue 23: the demo's scene
// had 15676 spin images on one machine and 15692 on another of the same kind).
TEST_F(RecognizeHardening, DemoResultIsIdenticalUnderCpuFeatureMasks) {
  auto demo = [&](const std::string& name) {
    const fs::path out = dir_ / name;
    const test::AppRun run =
        test::runRecognizeApp({"--demo", "--quiet", "--out", out.string()}, dir_);
    EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 1) << name << ": " << run.err;
    return comparable(out / "result.json");
  };
  const std::string plain = demo("plain");
  setenv("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F", 1);
  const std::string masked = demo("glibc_masked");
  unsetenv("GLIBC_TUNABLES");
  setenv("PCL_SPINREC_EMBREE_MAX_ISA", "sse2", 1);
  const std::string capped = demo("embree_sse2");
  unsetenv("PCL_SPINREC_EMBREE_MAX_ISA");
  EXPECT_EQ(plain, masked) << "glibc's AVX2 / FMA / AVX-512 paths change the result";
  EXPECT_EQ(plain, capped) << "Embree's ISA changes the result";
}

TEST_F(RecognizeHardening, MilkResultIsIdenticalAcrossRunsAndThreadCounts) {
  PCL_SPINREC_REQUIRE_DATA("pcl/milk.pcd");
  PCL_SPINREC_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
  expectDeterministic(
      {"--model", test::dataPath("pcl/milk.pcd"), "--scene",
       test::dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), "--interval", "0.01"},
      dir_);
}

}  // namespace
}  // namespace pcl_spinrec
