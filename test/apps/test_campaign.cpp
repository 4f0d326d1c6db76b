// pcl_spinrec_campaign (issue 27): scans x model groups as journalled tasks; bad input stops
// before any work; a campaign that stopped goes on without rerunning finished tasks; a failing
// task is tried twice, then reported; over MPI ranks (mpirun) the same instances as in one
// process, also when a worker rank is killed and the campaign run again.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "app_runner.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kScans = 6;

class Campaign : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// kScans small simulated scans of paper case 1 (seeds 1..kScans, scan_K.ply), the list
  /// scans.txt, and parts.txt with the carton, the crate and the pipe.
  void simulateScans() {
    std::string list;
    for (int k = 1; k <= kScans; ++k) {
      const fs::path sim = dir_ / ("sim" + std::to_string(k));
      fs::create_directories(sim);
      const test::AppRun run =
          test::runApp(PCL_SPINREC_SIMULATE_APP,
                       {"--preset", "case1", "--resolution-factor", "0.25", "--seed",
                        std::to_string(k), "--threads", "1", "--quiet", "--out", sim.string()},
                       sim);
      ASSERT_EQ(run.exit_code, 0) << run.err;
      fs::copy_file(sim / "scan_mesh.ply", dir_ / ("scan_" + std::to_string(k) + ".ply"));
      list += "scan_" + std::to_string(k) + ".ply\n";
    }
    test::writeFile(dir_ / "scans.txt", "# stations\n" + list);
    for (const char* m : {"carton", "box_crate", "pipe_pipe"})
      fs::copy_file(dir_ / "sim1" / "models" / (std::string(m) + ".ply"),
                    dir_ / (std::string(m) + ".ply"));
    test::writeFile(dir_ / "parts.txt", "carton.ply\nbox_crate.ply crate\npipe_pipe.ply pipe\n");
  }

  /// The campaign's options on scans.txt and parts.txt into `out`, with `more`.
  std::vector<std::string> args(const fs::path& out, const std::vector<std::string>& more = {}) {
    std::vector<std::string> a = {"--scans",    (dir_ / "scans.txt").string(),
                                  "--models",   (dir_ / "parts.txt").string(),
                                  "--out",      out.string(),
                                  "--interval", "0.02"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }

  test::AppRun run(const std::vector<std::string>& a, const std::string& scratch) {
    fs::create_directories(dir_ / scratch);
    return test::runApp(PCL_SPINREC_CAMPAIGN_APP, a, dir_ / scratch);
  }

  static json read(const fs::path& file) { return json::parse(test::readFile(file)); }

  static Eigen::Vector3d translation(const json& instance) {
    const json& T = instance["T_scene_model"];
    return {T[0][3].get<double>(), T[1][3].get<double>(), T[2][3].get<double>()};
  }

  static std::vector<json> journal(const fs::path& out) {
    std::vector<json> lines;
    std::istringstream in(test::readFile(out / "journal.jsonl"));
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) lines.push_back(json::parse(line));
    return lines;
  }

  /// Per task id, how often the journal says it started and finished.
  static std::map<std::string, int> count(const std::vector<json>& lines,
                                          const std::string& event) {
    std::map<std::string, int> n;
    for (const auto& e : lines)
      if (e.value("event", "") == event) ++n[e.value("id", "")];
    return n;
  }

  /// Every scan's instances (model, pose, score, inliers) from campaign.json.
  static json instances(const fs::path& out) {
    json all = json::object();
    const json campaign = read(out / "campaign.json");
    for (const auto& s : campaign["scans"]) {
      json kept = json::array();
      for (const auto& i : s["instances"])
        kept.push_back({i["model"], i["T_scene_model"], i["score"], i["inliers"]});
      all[s["name"].get<std::string>()] = kept;
    }
    return all;
  }

  fs::path dir_;
};

TEST_F(Campaign, BadInputStopsBeforeAnyWork) {
  test::writeFile(dir_ / "scan_1.ply", "ply\n");
  test::writeFile(dir_ / "carton.ply", "ply\n");
  test::writeFile(dir_ / "scans.txt", "scan_1.ply\n\nnope.ply\n");
  test::writeFile(dir_ / "parts.txt", "carton.ply\n");
  const fs::path out = dir_ / "out";
  test::AppRun r = run(args(out), "a");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scans.txt line 3: no such file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  test::writeFile(dir_ / "scans.txt", "scan_1.ply\n");
  test::writeFile(dir_ / "parts.txt", "# parts\ncarton.ply\nmissing.ply\n");
  r = run(args(out), "b");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("parts.txt line 3: model '"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  r = run({"--scans", (dir_ / "scans.txt").string(), "--out", out.string()}, "c");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give the models"), std::string::npos) << r.err;
  r = run(args(out, {"--max-attempts", "0"}), "d");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-attempts must be >= 1"), std::string::npos) << r.err;
  r = run(args(out, {"--tile-size", "-1"}), "e");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--tile-size must be a finite number >= 0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Campaign, ATileSizeFarBelowTheScanIsRefused) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  const fs::path out = dir_ / "out";
  const test::AppRun r = run(args(out, {"--tile-size", "0.001"}), "a");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--tile-size: 0.001 cuts scan '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("give a larger tile size"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "journal.jsonl"));
}

TEST_F(Campaign, AJournalOfAnotherCampaignIsRefused) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  test::writeFile(out / "journal.jsonl",
                  "{\"event\":\"campaign\",\"definition\":{\"scans\":[]}}\n");
  const test::AppRun r = run(args(out), "a");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is the journal of another campaign"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "campaign.json"));
  EXPECT_FALSE(fs::exists(out / "models"));
}

TEST_F(Campaign, AFailingTaskIsTriedTwiceThenReported) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  test::writeFile(dir_ / "broken.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n");
  test::writeFile(dir_ / "scans.txt", "scan_1.ply\nbroken.ply\n");
  const fs::path out = dir_ / "out";
  test::AppRun r = run(args(out, {"--threads", "2"}), "a");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json c = read(out / "campaign.json");
  ASSERT_EQ(c["tasks"].size(), 2u);
  EXPECT_EQ(c["tasks"][0]["state"], "done");
  EXPECT_EQ(c["tasks"][1]["state"], "failed");
  EXPECT_EQ(c["tasks"][1]["attempts"], 2);
  EXPECT_NE(c["tasks"][1].value("error", "").find("broken.ply"), std::string::npos) << c.dump(2);
  EXPECT_EQ(c["summary"]["failed"], 1);
  EXPECT_GE(c["summary"]["instances"].get<int>(), 1);

  // Run again: nothing is left to try, nothing is rerun.
  r = run(args(out, {"--threads", "2"}), "b");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::map<std::string, int> starts = count(journal(out), "start");
  EXPECT_EQ(starts.at("scan_1"), 1);
  EXPECT_EQ(starts.at("broken"), 2);
}

TEST_F(Campaign, AStoppedCampaignGoesOnWithoutRerunningFinishedTasks) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  const fs::path whole = dir_ / "whole", parts = dir_ / "parts";
  test::AppRun r = run(args(whole, {"--threads", "2"}), "whole");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json expected = instances(whole);
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(kScans));
  std::size_t found = 0;
  for (const auto& [scan, list] : expected.items()) found += list.size();
  EXPECT_GE(found, static_cast<std::size_t>(kScans)) << expected.dump();

  r = run(args(parts, {"--threads", "2", "--max-tasks", "2"}), "first");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  json c = read(parts / "campaign.json");
  EXPECT_EQ(c["summary"]["done"], 2);
  EXPECT_EQ(c["summary"]["pending"], kScans - 2);
  EXPECT_FALSE(c["summary"]["complete"].get<bool>());
  // The rest, with other threads (results do not depend on them).
  r = run(args(parts, {"--threads", "1"}), "rest");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> lines = journal(parts);
  for (const auto& [id, n] : count(lines, "start")) EXPECT_EQ(n, 1) << id;
  EXPECT_EQ(count(lines, "done").size(), static_cast<std::size_t>(kScans));
  EXPECT_EQ(instances(parts), expected);
  c = read(parts / "campaign.json");
  EXPECT_TRUE(c["summary"]["complete"].get<bool>());
  for (const auto& t : c["tasks"]) EXPECT_TRUE(fs::exists(parts / t["result"].get<std::string>()));
}

TEST_F(Campaign, TilesReportAnInstanceThatOverlappingTilesFoundOnce) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  test::writeFile(dir_ / "scans.txt", "scan_4.ply\n");
  const fs::path tiles = dir_ / "tiles";
  const test::AppRun r = run(args(tiles, {"--threads", "2", "--tile-size", "1.0"}), "tiles");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json c = read(tiles / "campaign.json");
  ASSERT_GE(c["tasks"].size(), 4u);
  // Every instance any tile found (its own result.json).
  std::vector<std::pair<std::string, Eigen::Vector3d>> by_tiles;
  for (const auto& t : c["tasks"]) {
    EXPECT_EQ(t["state"], "done");
    ASSERT_TRUE(t.contains("core")) << t.dump();
    const json result = read(tiles / t["result"].get<std::string>());
    for (const auto& m : result["models"])
      for (const auto& i : m["instances"])
        by_tiles.emplace_back(m["name"].get<std::string>(), translation(i));
  }
  const json merged = c["scans"][0]["instances"];
  ASSERT_FALSE(merged.empty());
  // Padded tiles overlap: instances are found by several tiles, and reported once.
  EXPECT_LT(merged.size(), by_tiles.size());
  int found_by = 0;
  for (const auto& m : merged) found_by += m["found_by"].get<int>();
  EXPECT_EQ(found_by, static_cast<int>(by_tiles.size()));
  constexpr double kApart = 0.15;  // m: less than any two cartons of case 1 are apart
  for (const auto& [model, t] : by_tiles) {
    int matches = 0;
    for (const auto& m : merged)
      matches += m["model"] == model && (translation(m) - t).norm() < kApart;
    EXPECT_EQ(matches, 1) << model << " at " << t.transpose();
  }
}

TEST_F(Campaign, InstancesOfSeparateTasksCompeteForTheScanPoints) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  // The carton twice under two names, in two model groups: two tasks per scan find the same
  // cartons on the same scan points, and the merge keeps each once.
  test::writeFile(dir_ / "twins.txt", "carton.ply\ncarton.ply twin\n");
  const fs::path out = dir_ / "twins";
  const test::AppRun r =
      run({"--scans", (dir_ / "scans.txt").string(), "--models", (dir_ / "twins.txt").string(),
           "--out", out.string(), "--interval", "0.02", "--models-per-task", "1", "--threads", "2"},
          "twins");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json c = read(out / "campaign.json");
  std::size_t kept_total = 0;
  for (const auto& scan : c["scans"]) {
    SCOPED_TRACE(scan["name"].get<std::string>());
    // What each group's task found on its own.
    std::map<std::string, std::size_t> alone;
    for (const auto& id : scan["tasks"]) {
      const json result = read(out / "scans" / id.get<std::string>() / "result.json");
      for (const auto& m : result["models"]) alone[m["name"]] += m["instances"].size();
    }
    EXPECT_EQ(alone["carton"], alone["twin"]);
    // Equal scores: the first group's instance is kept, its twin dropped, sharing every voxel.
    EXPECT_EQ(scan["instances"].size(), alone["carton"]);
    for (const auto& i : scan["instances"]) EXPECT_EQ(i["model"], "carton") << i.dump();
    ASSERT_EQ(scan["dropped_by_competition"].size(), alone["twin"]);
    for (const auto& d : scan["dropped_by_competition"]) {
      EXPECT_EQ(d["model"], "twin");
      EXPECT_EQ(d["shared_fraction"].get<double>(), 1.0) << d.dump();
    }
    kept_total += scan["instances"].size();
  }
  EXPECT_GT(kept_total, 0u) << "no carton found: the competition is not tested";
}

TEST_F(Campaign, TilesOfAnOrganizedPcdReadTheirBlocksAndFindWhatWholeReadsFind) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  // The simulator's organized binary PCD of the same scan.
  fs::copy_file(dir_ / "sim4" / "scan.pcd", dir_ / "scan_4.pcd");
  test::writeFile(dir_ / "scans.txt", "scan_4.pcd\n");
  test::writeFile(dir_ / "carton.txt", "carton.ply\n");
  const fs::path blocks = dir_ / "blocks", whole = dir_ / "whole";
  // Each model's own d (no --interval): planned from the grid's spacing and mesh area.
  auto own_d = [&](const fs::path& out, std::vector<std::string> more) {
    std::vector<std::string> a = {"--scans",     (dir_ / "scans.txt").string(),
                                  "--models",    (dir_ / "carton.txt").string(),
                                  "--out",       out.string(),
                                  "--threads",   "2",
                                  "--tile-size", "1.0"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  const test::AppRun b = run(own_d(blocks, {"--grid-spacing", "0"}), "b");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.err.find("each tile reads its block of the scan's grid"), std::string::npos) << b.err;
  const test::AppRun w = run(own_d(whole, {"--tile-reads", "whole"}), "w");
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(w.err.find("each tile reads its block"), std::string::npos) << w.err;
  const json cb = read(blocks / "campaign.json"), cw = read(whole / "campaign.json");
  ASSERT_EQ(cb["tasks"].size(), cw["tasks"].size());
  ASSERT_GE(cb["tasks"].size(), 4u);
  // Tile by tile, the same instances: the blocks give the whole scan's surface in each tile.
  for (std::size_t k = 0; k < cb["tasks"].size(); ++k) {
    const json rb = read(blocks / cb["tasks"][k]["result"].get<std::string>());
    const json rw = read(whole / cw["tasks"][k]["result"].get<std::string>());
    ASSERT_EQ(rb["models"].size(), rw["models"].size());
    for (std::size_t m = 0; m < rb["models"].size(); ++m) {
      // The d planned from the grid alone is the one resolved on the whole scan's mesh.
      EXPECT_EQ(rb["models"][m]["sampling_interval"], rw["models"][m]["sampling_interval"])
          << cb["tasks"][k]["id"] << " " << rb["models"][m]["name"];
      EXPECT_EQ(rb["models"][m]["instances"], rw["models"][m]["instances"])
          << cb["tasks"][k]["id"] << " " << rb["models"][m]["name"];
    }
  }
  EXPECT_FALSE(instances(blocks).begin()->empty());
  EXPECT_EQ(instances(blocks), instances(whole));
  // Blocks thinned where the grid is denser than 3 d (--grid-spacing): the same cartons found,
  // each centre within 2 cm of where the whole grid puts it (a box's pose is one of its
  // symmetric ones, so centres are compared, not origins).
  const fs::path thinned = dir_ / "thinned";
  const test::AppRun t = run(own_d(thinned, {"--grid-spacing", "3"}), "t");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  int thinned_tiles = 0;
  std::string surfaces;
  const json ct = read(thinned / "campaign.json");
  for (const auto& task : ct["tasks"]) {
    const std::string surface =
        read(thinned / task["result"].get<std::string>())["scene_surface"].get<std::string>();
    thinned_tiles += surface.find("grid rows every") != std::string::npos;
    surfaces += surface + "\n";
  }
  EXPECT_GT(thinned_tiles, 0) << surfaces;
  TriangleMesh carton;
  ASSERT_TRUE(loadMesh((dir_ / "carton.ply").string(), carton));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : carton.vertices()) mean += v.cast<double>();
  mean /= static_cast<double>(carton.numVertices());
  auto centre = [&](const json& T) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) m(r, k) = T[r][k].get<double>();
    return Eigen::Vector3d((m * mean.homogeneous()).head<3>());
  };
  const json a = instances(blocks).begin().value(), c = instances(thinned).begin().value();
  ASSERT_EQ(a.size(), c.size()) << c.dump();
  for (const auto& i : a) {
    int near = 0;
    for (const auto& k : c) near += (centre(i[1]) - centre(k[1])).norm() < 0.02;
    EXPECT_EQ(near, 1) << i.dump();
  }
  // A bad value of the option is refused before any work.
  const test::AppRun bad = run(args(dir_ / "bad", {"--tile-reads", "rows"}), "bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--tile-reads must be blocks or whole, got 'rows'"), std::string::npos)
      << bad.err;
}

#ifdef PCL_SPINREC_MPIEXEC
/// mpirun as root in a container (CI), on this machine only.
std::vector<std::string> mpirunArgs(const std::vector<std::string>& campaign) {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  std::vector<std::string> a = {"--oversubscribe", "-np", "3", PCL_SPINREC_CAMPAIGN_APP};
  a.insert(a.end(), campaign.begin(), campaign.end());
  return a;
}

TEST_F(Campaign, MpiRanksGiveTheOneProcessInstancesAndSurviveAKilledWorker) {
  ASSERT_NO_FATAL_FAILURE(simulateScans());
  const fs::path local = dir_ / "local", mpi = dir_ / "mpi", killed = dir_ / "killed";
  test::AppRun r = run(args(local, {"--threads", "2"}), "local");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json expected = instances(local);
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(kScans));

  fs::create_directories(dir_ / "mpi_run");
  r = test::runApp(PCL_SPINREC_MPIEXEC, mpirunArgs(args(mpi)), dir_ / "mpi_run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(instances(mpi), expected);
  json c = read(mpi / "campaign.json");
  EXPECT_EQ(c["ranks"], 3);
  std::set<int> ranks;
  for (const auto& t : c["tasks"]) ranks.insert(t["rank"].get<int>());
  EXPECT_EQ(ranks, (std::set<int>{1, 2})) << "rank 0 schedules, ranks 1 and 2 run the tasks";

  // A worker killed once the first task is done: the job ends; run again, it completes.
  fs::create_directories(dir_ / "killed_run");
  const pid_t job =
      test::spawnApp(PCL_SPINREC_MPIEXEC, mpirunArgs(args(killed)), dir_ / "killed_run");
  ASSERT_GT(job, 0);
  std::set<std::string> done_before;
  long victim = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (victim < 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!fs::exists(killed / "journal.jsonl")) continue;
    std::vector<json> lines;
    try {
      lines = journal(killed);
    } catch (const std::exception&) {
      continue;  // a line being written
    }
    const std::map<std::string, int> done = count(lines, "done");
    if (done.empty()) continue;
    for (const auto& e : lines)  // the last task started that has not finished
      if (e.value("event", "") == "start" && !done.count(e.value("id", "")))
        victim = e.value("pid", -1L);
    for (const auto& [id, n] : done) done_before.insert(id);
  }
  ASSERT_GT(victim, 0) << "no task was running after the first one finished";
  ASSERT_EQ(kill(static_cast<pid_t>(victim), SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(job, &status, 0), job);
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the job went on without a rank";
  EXPECT_LT(done_before.size(), static_cast<std::size_t>(kScans));

  fs::create_directories(dir_ / "again_run");
  r = test::runApp(PCL_SPINREC_MPIEXEC, mpirunArgs(args(killed)), dir_ / "again_run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> lines = journal(killed);
  const std::map<std::string, int> starts = count(lines, "start"), done = count(lines, "done");
  EXPECT_EQ(done.size(), static_cast<std::size_t>(kScans));
  for (const auto& [id, n] : done) EXPECT_EQ(n, 1) << id;
  for (const std::string& id : done_before) EXPECT_EQ(starts.at(id), 1) << id << " was rerun";
  EXPECT_EQ(instances(killed), expected);
}
#endif

}  // namespace
}  // namespace pcl_spinrec
