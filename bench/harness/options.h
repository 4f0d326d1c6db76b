#pragma once
/// \file options.h
/// The command line of pcl_spinrec_bench (main.cpp parses it; the suites and reports read it).
#include <string>
#include <vector>

#include "harness/common.h"

namespace pcl_spinrec::bench {

struct Options {
  std::string suite, size = "smoke", out = "bench/results", gbench_dir;
  int runs = 0, threads = 2;
  double timeout = 0, budget = 0;  ///< seconds: of one measurement, of the whole suite
  double peer_timeout = 0;         ///< limit of a peer's measurement (they can take very long)
  /// generalization suite: its methods (default ours and PCL's three; "ppf" = OpenCV's PPF) and
  /// scene seeds (default 1-60; smoke 1 and 31).
  std::vector<std::string> methods;
  std::vector<int> seeds;
  std::string from_json;          ///< rewrite the reports of this earlier run's JSON, run nothing
  json variant = json::object();  ///< generalization suite: parameter overrides for every job
};

}  // namespace pcl_spinrec::bench
