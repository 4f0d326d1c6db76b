// The components suite: the Google Benchmark binaries of bench/ (spin images, fast marching,
// recognition), run as children, their JSON gathered into one table.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "harness/child_process.h"
#include "harness/suites.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::bench {
namespace {

struct Bin {
  std::string dir, name, filter;
  std::vector<std::string> args;
};

/// Smoke: the smallest inputs of each (the fast-marching scan at 400 x 300 rays, with d scaled
/// like the ray spacing, 2300 / 400 x 4 mm: the output count goes with area / d²).
std::vector<Bin> componentBinaries(bool full) {
  return {{"spin_image",
           "bench_spin_image",
           full ? "." : "Estimation/keypoints:10000|Pcl153/keypoints:10000/threads:2",
           {}},
          {"fast_marching", "bench_fast_marching", ".",
           full ? std::vector<std::string>{}
                : std::vector<std::string>{"--columns=400", "--rows=300", "--interval=0.023"}},
          {"recognition",
           "bench_recognition",
           full ? "EigenSgemm|SimilarityAllPairs|Correspondences"
                : "EigenSgemm|SimilarityAllPairs|StackedCorrespondences/threads:2/stacked:1",
           {}}};
}

/// The benchmark's user counters, "name=value " each.
std::string countersCell(const json& bm) {
  static const std::vector<std::string> skip = {"name",
                                                "run_name",
                                                "run_type",
                                                "repetitions",
                                                "threads",
                                                "aggregate_name",
                                                "real_time",
                                                "cpu_time",
                                                "time_unit",
                                                "iterations",
                                                "family_index",
                                                "per_family_instance_index",
                                                "repetition_index",
                                                "aggregate_unit"};
  std::string counters;
  for (auto it = bm.begin(); it != bm.end(); ++it) {
    if (std::find(skip.begin(), skip.end(), it.key()) != skip.end()) continue;
    if (it->is_number()) counters += it.key() + "=" + fmt("%.4g", it->get<double>()) + " ";
  }
  return counters;
}

/// Runs binary `b` (3 repetitions, medians); its rows into `md` and `all`, its peak memory into
/// `report`.
void runBinary(const Options& o, const Bin& b, json& report, std::string& md, json& all) {
  const std::string exe = (fs::path(o.gbench_dir) / b.dir / b.name).string();
  if (!fs::exists(exe)) {
    md += "| " + b.name + " | not built | | |\n";
    return;
  }
  const std::string json_path = (fs::path(o.out) / ("components_" + b.name + ".json")).string();
  std::vector<std::string> args = {exe,
                                   "--benchmark_filter=" + b.filter,
                                   "--benchmark_repetitions=3",
                                   "--benchmark_report_aggregates_only=true",
                                   "--benchmark_out_format=json",
                                   "--benchmark_out=" + json_path};
  args.insert(args.end(), b.args.begin(), b.args.end());
  std::fprintf(stderr, "components: %s\n", b.name.c_str());
  const ChildResult r = runChild(args, o.timeout);
  std::ifstream in(json_path);
  json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    md += "| " + b.name + " | " + (r.timed_out ? "time-out" : "failed") + " | | |\n";
    return;
  }
  for (const auto& bm : j["benchmarks"]) {
    if (bm.value("aggregate_name", "") != "median") continue;
    md += "| " + bm["name"].get<std::string>() + " | " +
          fmt("%.4g", bm["real_time"].get<double>()) + " | " + bm.value("time_unit", "") + " | " +
          countersCell(bm) + "|\n";
    all.push_back(bm);
  }
  report["peak_mib"][b.name] = r.peak_mib;
}

}  // namespace

int runComponents(const Options& o, json& report, std::string& md) {
  md += "| benchmark | real time (median) | unit | counters |\n|---|---:|---|---|\n";
  json all = json::array();
  for (const auto& b : componentBinaries(o.size == "full")) runBinary(o, b, report, md, all);
  report["benchmarks"] = all;
  return 0;
}

}  // namespace pcl_spinrec::bench
