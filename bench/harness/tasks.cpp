#include "harness/tasks.h"

#include <pcl/console/print.h>

#include <cstdio>
#include <iostream>
#include <vector>

#include "harness/cases.h"
#include "harness/common.h"
#include "harness/evaluate.h"
#include "harness/methods.h"

namespace pcl_spinrec::bench {

Found runMethod(const MethodSpec& m, const Case& c, bool with_features) {
  if (m.method == "ours") return runOurs(m, c, with_features);
  if (m.method == "core") return runCore(m, c);
  if (m.method == "cg_hough" || m.method == "cg_gc" || m.method == "fpfh") return runPclPeer(m, c);
  if (m.method == "ppf") return runPpf(m, c);
  Found f;
  f.reason = "unknown method " + m.method;
  return f;
}

namespace {

MethodSpec methodOfTask(const json& task) {
  MethodSpec m;
  m.method = task.at("method");
  m.variant = task.value("variant", json::object());
  m.threads = task.value("threads", 0);
  m.seed = task.value("seed", 1);
  return m;
}

/// Every reported pose, row-major (the before/after comparisons of a refactoring:
/// scripts/compare_poses.py).
json posesJson(const std::vector<Eigen::Matrix4f>& poses) {
  json out = json::array();
  for (const auto& T : poses) {
    json row = json::array();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) row.push_back(T(i, j));
    out.push_back(row);
  }
  return out;
}

/// What the report keeps of a case's first run: its evaluation, counts, parameters and poses.
json firstRunJson(const Case& c, const Found& f) {
  json first = {{"evaluation", evaluate(c, f)},
                {"info", c.info},
                {"counts", f.counts},
                {"params", f.params},
                {"reason", f.reason}};
  first["poses"] = posesJson(f.poses);
  return first;
}

/// Runs `m` `runs` times on `c`; after every run prints the partial report (`out` with the
/// finished cases `per_case` and this one so far). Returns this case's JSON.
json runCase(const MethodSpec& m, const Case& c, int runs, const json& out, const json& per_case) {
  json runs_j = json::array();
  json first;
  for (int r = 0; r < runs; ++r) {
    std::fprintf(stderr, "  %s %s run %d/%d ...\n", c.name.c_str(), m.method.c_str(), r + 1, runs);
    const Found f = runMethod(m, c, r == 0);
    json rj = {{"seconds", f.seconds}, {"stages", f.stages}};
    if (r == 0)
      first = firstRunJson(c, f);
    else
      rj["instances"] = f.poses.size();  // deterministic for a seed: the same instances
    runs_j.push_back(rj);
    // Partial report after every run: a time-out keeps what was measured.
    json partial = out;
    partial["cases"] = per_case;
    json cur = first;
    cur["case"] = c.name;
    cur["runs"] = runs_j;
    partial["cases"].push_back(cur);
    partial["partial"] = true;
    std::cout << partial.dump() << std::endl;
  }
  first["case"] = c.name;
  first["runs"] = runs_j;
  return first;
}

}  // namespace

int runTask(const std::string& text) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  json task = json::parse(text);
  std::vector<Case> cases;
  std::string why;
  const auto t0 = Clock::now();
  const bool ok = loadCases(task, cases, &why);
  json out;
  out["input_seconds"] = since(t0);
  if (!ok) {
    out["error"] = why;
    std::cout << out.dump() << std::endl;
    return 3;
  }
  const MethodSpec m = methodOfTask(task);
  json per_case = json::array();
  if (m.method == "ours_parts") {
    // One run with every case's model (runOursParts()); runs > 1 are not repeated.
    std::vector<Found> found;
    if (!runOursParts(m, cases, found, &why)) {
      out["error"] = why;
      std::cout << out.dump() << std::endl;
      return 3;
    }
    for (std::size_t k = 0; k < cases.size(); ++k) {
      json first = firstRunJson(cases[k], found[k]);
      first["case"] = cases[k].name;
      first["runs"] = json::array({{{"seconds", found[k].seconds}, {"stages", found[k].stages}}});
      per_case.push_back(std::move(first));
    }
  } else if (m.method != "inputs") {
    const int runs = task.value("runs", 3);
    for (const auto& c : cases) per_case.push_back(runCase(m, c, runs, out, per_case));
  }
  out["cases"] = per_case;
  std::cout << out.dump() << std::endl;
  return 0;
}

}  // namespace pcl_spinrec::bench
