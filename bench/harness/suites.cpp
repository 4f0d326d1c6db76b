// Running a suite: its jobs as child processes within the suite's budget, the rows they give,
// and the reports (report.h).
#include "harness/suites.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "harness/child_process.h"
#include "harness/report.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::bench {
namespace {

/// The median, min and max time of a case's runs, whether they found the same number of
/// instances, and the median of each stage.
void summarizeRuns(json& c) {
  std::vector<double> t;
  bool same = true;
  const int n0 = c["evaluation"]["instances"];
  for (const auto& run : c["runs"]) {
    t.push_back(run["seconds"]);
    if (run.contains("instances") && run["instances"] != n0) same = false;
  }
  c["median_s"] = median(t);
  c["min_s"] = *std::min_element(t.begin(), t.end());
  c["max_s"] = *std::max_element(t.begin(), t.end());
  c["deterministic"] = same;
  json stages = json::object();
  for (auto it = c["runs"][0]["stages"].begin(); it != c["runs"][0]["stages"].end(); ++it) {
    std::vector<double> s;
    for (const auto& run : c["runs"])
      if (run["stages"].contains(it.key())) s.push_back(run["stages"][it.key()]);
    stages[it.key()] = median(s);
  }
  c["median_stages"] = stages;
}

/// The row's status, and its cases when the child reported any, from child result `r` run with
/// time limit `limit`.
void takeChildResult(const ChildResult& r, double limit, json& row) {
  row["wall_s"] = r.seconds;
  row["peak_mib"] = r.peak_mib;
  const bool partial = r.output.is_object() && r.output.value("partial", false);
  if (r.timed_out && (!partial || !r.output.contains("cases"))) {
    row["status"] = "time-out after " + fmt("%.0f", limit) + " s";
  } else if (r.output.is_null()) {
    row["status"] = "failed (exit " + std::to_string(r.status) + ")";
  } else if (r.output.contains("error")) {
    row["status"] = "error: " + r.output["error"].get<std::string>();
  } else {
    row["status"] = r.timed_out ? "time-out after " + fmt("%.0f", limit) +
                                      " s: the runs it finished are reported"
                                : std::string("ok");
    row["input_seconds"] = r.output["input_seconds"];
    json cases = r.output["cases"];
    for (auto& c : cases) summarizeRuns(c);
    row["cases"] = cases;
  }
}

/// The row of `job`: run as a child within what is left of the suite's budget, or "not run".
json runJob(const Options& o, const Job& job, const std::string& self, Clock::time_point t_suite) {
  json task = job.task;
  task["runs"] = o.runs;
  task["threads"] = o.threads;
  task["seed"] = 1;
  json row = {{"label", job.label}, {"task", task}, {"baseline", job.baseline}};
  const double left = o.budget - since(t_suite);
  if (left < 5.0) {
    row["status"] = "not run: suite budget of " + fmt("%.0f", o.budget) + " s used up";
    std::fprintf(stderr, "%s: skipped (suite budget)\n", job.label.c_str());
    return row;
  }
  const std::string method = job.task.value("method", std::string());
  const bool peer = method.rfind("cg_", 0) == 0 || method == "fpfh" || method == "ppf";
  const double limit = std::min(peer ? o.peer_timeout : o.timeout, left);
  std::fprintf(stderr, "%s (limit %.0f s)\n", job.label.c_str(), limit);
  takeChildResult(runChild({self, "--task", task.dump()}, limit), limit, row);
  return row;
}

/// Ratios of each case's median time against the baseline row's (same run, same case).
void addBaselineRatios(json& rows) {
  std::map<std::string, std::map<std::string, double>> time_of;  // label -> case -> median
  for (const auto& row : rows)
    if (row.contains("cases"))
      for (const auto& c : row["cases"]) time_of[row["label"]][c["case"]] = c["median_s"];
  for (auto& row : rows) {
    if (!row.contains("cases") || row["baseline"] == "") continue;
    const auto& base = time_of[row["baseline"].get<std::string>()];
    for (auto& c : row["cases"]) {
      const auto it = base.find(c["case"].get<std::string>());
      if (it != base.end() && it->second > 0.0)
        c["time_ratio_vs_baseline"] = c["median_s"].get<double>() / it->second;
    }
  }
}

/// Only the reports again, from an earlier run's JSON (its rows, machine and version).
bool readEarlierRun(const Options& o, json& report, json& rows) {
  std::ifstream in(o.from_json);
  json old;
  try {
    in >> old;
    rows = old.at("rows");
  } catch (const std::exception& e) {
    std::cerr << "pcl_spinrec_bench: --from-json " << o.from_json << ": " << e.what() << "\n";
    return false;
  }
  for (const char* k : {"version", "cpu", "threads", "runs", "suite_seconds"})
    if (old.contains(k)) report[k] = old[k];
  report["rewritten_from"] = o.from_json;
  return true;
}

/// A suite of tasks: its rows (run now, or read with --from-json) into `report` and `md`.
int runTaskSuite(const Options& o, const std::string& self, Clock::time_point t_suite, json& report,
                 std::string& md) {
  const std::vector<Job> jobs = suiteJobs(o);
  if (jobs.empty()) {
    std::cerr << "pcl_spinrec_bench: unknown suite '" << o.suite
              << "' (paper_table1, paper_table2, ablation, real, real_bunny, real_bunny_6_10, "
                 "generalization, components)\n";
    return 2;
  }
  json rows = json::array();
  if (!o.from_json.empty()) {
    if (!readEarlierRun(o, report, rows)) return 2;
  } else {
    for (const auto& job : jobs) rows.push_back(runJob(o, job, self, t_suite));
    addBaselineRatios(rows);
  }
  report["rows"] = rows;
  writeSuiteExtras(o, rows, md);
  md += allRowsMarkdown(o, rows);
  return 0;
}

}  // namespace

int runSuite(const Options& o, const std::string& self) {
  fs::create_directories(o.out);
  const auto t_suite = Clock::now();
  json report = reportHeader(o);
  std::string md = markdownHeader(o, report);
  if (o.suite == "components") {
    runComponents(o, report, md);
  } else {
    const int status = runTaskSuite(o, self, t_suite, report, md);
    if (status != 0) return status;
  }
  if (o.from_json.empty()) report["suite_seconds"] = since(t_suite);
  md +=
      "\nSuite wall time: " + fmt("%.0f", report.value("suite_seconds", since(t_suite))) + " s.\n";
  const fs::path jp = fs::path(o.out) / (o.suite + ".json");
  const fs::path mp = fs::path(o.out) / (o.suite + ".md");
  std::ofstream(jp) << report.dump(1) << "\n";
  std::ofstream(mp) << md;
  std::fprintf(stderr, "wrote %s and %s (%.0f s)\n", jp.c_str(), mp.c_str(), since(t_suite));
  return 0;
}

}  // namespace pcl_spinrec::bench
