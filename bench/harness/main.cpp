// pcl_spinrec_bench: the evaluation harness of issue 9. Runs a named suite (paper_table1,
// paper_table2, ablation, real, real_bunny, real_bunny_6_10, generalization, components) at a
// size (smoke or full) and writes <out>/<suite>.json, <out>/<suite>.md and gnuplot data files
// <out>/<suite>_*.dat.
//
// Every measurement (one data set x one method) runs in a child process (this program again,
// with --task): the parent reads the child's JSON from a pipe, takes its peak memory from
// wait4()'s rusage, and kills it at the time limit (reported as a time-out, never shrunk). A child
// prepares the inputs once and runs the method --runs times; times are medians. Peak memory of a
// child includes its inputs: the "inputs" task of each data set measures that baseline alone.
//
// Usage: pcl_spinrec_bench --suite S [--size smoke|full] [--out DIR] [--runs N] [--threads T]
//                          [--timeout SEC] [--budget SEC] [--gbench-dir DIR]
//
// Layout: tasks.cpp (the child: cases.cpp builds the inputs, methods_ours.cpp and
// methods_pcl.cpp run the methods, evaluate.cpp scores them), suites.cpp and suite_jobs.cpp
// (the parent: jobs, child processes), report*.cpp (JSON and Markdown).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "harness/common.h"
#include "harness/options.h"
#include "harness/suites.h"
#include "harness/tasks.h"
#include "pcl_spinrec/simulation/benchmark_scenes.h"

namespace fs = std::filesystem;
using pcl_spinrec::bench::json;
using pcl_spinrec::bench::Options;

namespace {

/// One item of --methods or --seeds into `o`; false (with the message printed) when unknown.
bool addListItem(const std::string& option, const std::string& item, Options& o) {
  if (option == "--methods") {
    const std::vector<std::string> known = {"ours",  "ours_parts", "cg_hough",
                                            "cg_gc", "fpfh",       "ppf"};
    if (std::find(known.begin(), known.end(), item) == known.end()) {
      std::cerr << "pcl_spinrec_bench: --methods: unknown method '" << item
                << "' (ours, ours_parts, cg_hough, cg_gc, fpfh, ppf)\n";
      return false;
    }
    o.methods.push_back(item);
  } else {
    const int seed = std::atoi(item.c_str());
    if (pcl_spinrec::benchmarkSplitOfSeed(seed).empty()) {
      std::cerr << "pcl_spinrec_bench: --seeds: '" << item
                << "' is not a benchmark scene seed (1-60)\n";
      return false;
    }
    o.seeds.push_back(seed);
  }
  return true;
}

using Setter = void (*)(Options&, const std::string&);

/// The options that take one value (all but --variant, --methods and --seeds).
const std::map<std::string, Setter> kValueOptions = {
    {"--suite", [](Options& o, const std::string& v) { o.suite = v; }},
    {"--size", [](Options& o, const std::string& v) { o.size = v; }},
    {"--out", [](Options& o, const std::string& v) { o.out = v; }},
    {"--runs", [](Options& o, const std::string& v) { o.runs = std::stoi(v); }},
    {"--threads", [](Options& o, const std::string& v) { o.threads = std::stoi(v); }},
    {"--timeout", [](Options& o, const std::string& v) { o.timeout = std::stod(v); }},
    {"--budget", [](Options& o, const std::string& v) { o.budget = std::stod(v); }},
    {"--peer-timeout", [](Options& o, const std::string& v) { o.peer_timeout = std::stod(v); }},
    {"--from-json", [](Options& o, const std::string& v) { o.from_json = v; }},
    {"--gbench-dir", [](Options& o, const std::string& v) { o.gbench_dir = v; }}};

/// The command line into `o`: 0, or 2 (with the message printed) on a bad option.
int parseArguments(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "pcl_spinrec_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (const auto setter = kValueOptions.find(a); setter != kValueOptions.end()) {
      setter->second(o, value());
    } else if (a == "--variant") {
      try {
        o.variant = json::parse(value());
      } catch (const std::exception& e) {
        std::cerr << "pcl_spinrec_bench: --variant: not JSON (" << e.what() << ")\n";
        return 2;
      }
    } else if (a == "--methods" || a == "--seeds") {
      std::stringstream list(value());
      std::string item;
      while (std::getline(list, item, ','))
        if (!addListItem(a, item, o)) return 2;
    } else {
      std::cerr << "pcl_spinrec_bench: unknown option '" << a
                << "'\nusage: pcl_spinrec_bench --suite S [--size smoke|full] [--out DIR] "
                   "[--runs N] [--threads T] [--timeout S] [--budget S] [--peer-timeout S] "
                   "[--gbench-dir DIR] [--methods M,M,...] [--seeds K,K,...] [--from-json FILE] "
                   "[--variant JSON]\n";
      return 2;
    }
  }
  return 0;
}

/// The defaults of what the command line left at 0, by size and suite.
void applyDefaults(Options& o) {
  // Smoke checks that it runs, not speed. The generalization suite's times are medians over its
  // 60 scenes, one run each.
  if (o.runs <= 0) o.runs = o.size == "full" && o.suite != "generalization" ? 3 : 1;
  if (o.timeout <= 0) o.timeout = o.size == "full" ? 300 : 60;
  if (o.budget <= 0) o.budget = o.size != "full" ? 120 : o.suite == "generalization" ? 5400 : 590;
  // A peer's job may take as long as ours (PCL's FPFH on five bunny scans: 3 x 5 x 13 s).
  if (o.peer_timeout <= 0) o.peer_timeout = o.size == "full" ? 300 : 60;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--task") {
    try {
      return pcl_spinrec::bench::runTask(argv[2]);
    } catch (const std::exception& e) {
      std::cout << json({{"error", std::string("exception: ") + e.what()}}).dump() << std::endl;
      return 3;
    }
  }
  Options o;
  if (const int status = parseArguments(argc, argv, o); status != 0) return status;
  if (o.suite.empty() || (o.size != "smoke" && o.size != "full")) {
    std::cerr << "pcl_spinrec_bench: give --suite and --size smoke|full\n";
    return 2;
  }
  applyDefaults(o);
  if (o.threads <= 0) {
    std::cerr << "pcl_spinrec_bench: --threads must be >= 1\n";
    return 2;
  }
  return pcl_spinrec::bench::runSuite(o, fs::read_symlink("/proc/self/exe").string());
}
