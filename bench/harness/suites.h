#pragma once
/// \file suites.h
/// The parent's side of pcl_spinrec_bench: a suite is a list of jobs (one data set x one
/// method), each run as a child process (this program again, with --task) within the suite's
/// time budget; the rows it gathers go to <out>/<suite>.json and <out>/<suite>.md.
#include <string>
#include <vector>

#include "harness/common.h"
#include "harness/options.h"

namespace pcl_spinrec::bench {

struct Job {
  std::string label;  ///< row label (method / variant)
  json task;
  std::string baseline;  ///< label of the row its time ratio is against ("" = none)
};

/// The jobs of suite `o.suite` at size `o.size`, ours before the peers; empty for an unknown
/// suite (and for "components", which runs no tasks).
std::vector<Job> suiteJobs(const Options& o);

/// Runs suite `o.suite` (`self`: this program's path, for the children) and writes its reports;
/// 0, or 2 for an unknown suite or an unreadable --from-json file.
int runSuite(const Options& o, const std::string& self);

/// The components suite: the Google Benchmark binaries under `o.gbench_dir`, their JSON, one
/// table in `md` (components.cpp).
int runComponents(const Options& o, json& report, std::string& md);

}  // namespace pcl_spinrec::bench
