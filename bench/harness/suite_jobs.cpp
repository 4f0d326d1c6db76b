// The suites' jobs: which data sets and methods each suite measures, in which order.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "harness/suites.h"

namespace pcl_spinrec::bench {
namespace {

json simTask(const std::string& preset, const std::string& model, double factor) {
  return {{"dataset", "sim"}, {"preset", preset}, {"model", model}, {"resolution_factor", factor}};
}

const char* kPeerNames[] = {"cg_hough", "cg_gc", "fpfh"};

/// Ours first for every data set (the rows that matter most get the suite's budget first),
/// then the peers.
void addOurs(std::vector<Job>& jobs, const std::string& prefix, const json& base) {
  json t = base;
  t["method"] = "inputs";
  jobs.push_back({prefix + "inputs", t, ""});
  t["method"] = "ours";
  jobs.push_back({prefix + "ours", t, ""});
}

void addPeers(std::vector<Job>& jobs, const std::string& prefix, const json& base) {
  json t = base;
  for (const char* p : kPeerNames) {
    t["method"] = p;
    jobs.push_back({prefix + p, t, prefix + "ours"});
  }
}

/// The peers' parameters on the generalization suite, as chosen on its tuning split (scenes
/// 1-30) by the sweep of docs/results.md (`--variant`): the variant with the highest average
/// precision there. Lengths are factors of the tutorials' scaled ones (runPclPeer()). CG +
/// Hough and FPFH + prerejective keep their tutorials' parameters: no variant tried did better.
const std::map<std::string, json> kGeneralizationPeerVariants = {
    {"cg_gc", {{"match_max_sq_dist", 0.5}, {"scene_ss_factor", 0.33}}}};

void paperTable1Jobs(bool full, std::vector<Job>& jobs) {
  const double f = full ? 1.0 : 0.15;
  const std::vector<std::pair<std::string, json>> sets = {
      {"case1/", simTask("case1", "carton", f)},
      {"case2/", simTask("case2", "jig", f)},
      {"case3/", simTask("case3", "force_feedback_device", full ? 1.0 : 0.1)}};
  // Per case ours then the peers: the peers of case 1 and 2 run in the same suite even when
  // case 3 (4.8M scan vertices) uses up the budget.
  for (const auto& [prefix, t] : sets) {
    addOurs(jobs, prefix, t);
    addPeers(jobs, prefix, t);
  }
}

void paperTable2Jobs(bool full, std::vector<Job>& jobs) {
  json t = simTask("distance_sweep", "force_feedback_device", full ? 1.0 : 0.25);
  t["method"] = "inputs";
  jobs.push_back({"inputs", t, ""});
  t["method"] = "core";
  t["variant"] = {{"resample", true}};
  jobs.push_back({"with_sampling", t, ""});
  t["variant"] = {{"resample", false}};
  jobs.push_back({"without_sampling", t, "with_sampling"});
}

void ablationJobs(bool full, std::vector<Job>& jobs) {
  json t = simTask("case1", "carton", full ? 1.0 : 0.15);
  t["method"] = "inputs";
  jobs.push_back({"inputs", t, ""});
  t["method"] = "ours";
  jobs.push_back({"default", t, ""});
  const std::vector<std::pair<std::string, json>> variants = {
      {"no_normal_averaging", {{"normal_averaging_iterations", 0}}},
      {"no_mrr (full-resolution comparison)", {{"coarse_level", 0}}},
      {"no_flat_image_filter", {{"max_planar_fraction", 1.0}}},
      {"with_planar_filter (4.5)", {{"planar_filter", true}}}};
  for (const auto& [name, v] : variants) {
    t["variant"] = v;
    jobs.push_back({name, t, "default"});
  }
  t["method"] = "core";
  t["variant"] = {{"resample", true}};
  jobs.push_back({"core_with_resampling", t, ""});
  t["variant"] = {{"resample", false}};
  jobs.push_back({"core_without_resampling", t, "core_with_resampling"});
}

void realJobs(bool full, std::vector<Job>& jobs) {
  // The PCL milk pair, chef in the UWA scan, the YCB-Video frame; the 10 bunny scans are the
  // real_bunny suites (with PCL's FPFH at 13 s a scan, all four methods on all ten scans
  // would take 11 minutes, over the 10 a suite may take).
  std::vector<std::pair<std::string, json>> sets = {{"milk/", {{"dataset", "milk"}}}};
  if (full) {
    sets.push_back({"chef/", {{"dataset", "chef"}}});
    sets.push_back({"ycb/", {{"dataset", "ycb"}}});
  }
  for (const auto& [prefix, t] : sets) {
    addOurs(jobs, prefix, t);
    addPeers(jobs, prefix, t);
  }
}

void generalizationJobs(const Options& o, bool full, std::vector<Job>& jobs) {
  // simulation/benchmark_scenes.h: seeds 1-30 the tuning split, 31-60 the evaluation split;
  // smoke: one scene of each at half the angular resolution. Ours on every scene first, then
  // each peer on every scene (so that a budget cut takes peers' rows, not ours).
  std::vector<int> seeds = o.seeds;
  if (seeds.empty())
    for (int k = 1; k <= 60; ++k)
      if (full || k == 1 || k == 31) seeds.push_back(k);
  std::vector<std::string> methods = o.methods;
  if (methods.empty()) {
    methods.push_back("ours");
    for (const char* p : kPeerNames) methods.push_back(p);
  }
  for (const auto& m : methods)
    for (int k : seeds) {
      const std::string prefix = "scene_" + std::to_string(k) + "/";
      json t = {{"dataset", "generalization"},
                {"scene_seed", k},
                {"resolution_factor", full ? 1.0 : 0.5},
                {"method", m}};
      const auto tuned = kGeneralizationPeerVariants.find(m);
      if (!o.variant.empty())
        t["variant"] = o.variant;
      else if (tuned != kGeneralizationPeerVariants.end())
        t["variant"] = tuned->second;
      jobs.push_back({prefix + m, t, m == "ours" ? "" : prefix + "ours"});
    }
}

void bunnyJobs(bool second, bool full, std::vector<Job>& jobs) {
  // The Stanford bunny scans 1-5 (real_bunny) and 6-10 (real_bunny_6_10) of
  // gt_model_T_scan.txt; smoke: the first scan of each half.
  const json t = {{"dataset", "bunny"}, {"first", second ? 5 : 0}, {"limit", full ? 5 : 1}};
  addOurs(jobs, "bunny/", t);
  addPeers(jobs, "bunny/", t);
}

}  // namespace

std::vector<Job> suiteJobs(const Options& o) {
  const bool full = o.size == "full";
  std::vector<Job> jobs;
  if (o.suite == "paper_table1")
    paperTable1Jobs(full, jobs);
  else if (o.suite == "paper_table2")
    paperTable2Jobs(full, jobs);
  else if (o.suite == "ablation")
    ablationJobs(full, jobs);
  else if (o.suite == "real")
    realJobs(full, jobs);
  else if (o.suite == "generalization")
    generalizationJobs(o, full, jobs);
  else if (o.suite == "real_bunny" || o.suite == "real_bunny_6_10")
    bunnyJobs(o.suite == "real_bunny_6_10", full, jobs);
  return jobs;
}

}  // namespace pcl_spinrec::bench
