// The suites' own tables beside "All rows": the time and stage data of every suite, and the
// paper's Table 1, §5.2-5.3 and Table 2 next to ours.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "harness/report.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::bench {
namespace {

/// Median seconds per case and method, and our stages per case, in the order the rows give.
struct SuiteTimes {
  std::vector<std::string> methods, case_names;
  std::map<std::string, std::map<std::string, double>> seconds;  // case -> method -> s
  std::map<std::string, json> stages;                            // case -> stages of ours/default
};

SuiteTimes suiteTimes(const json& rows) {
  SuiteTimes st;
  for (const auto& row : rows) {
    const std::string m = methodOf(row["label"]);
    if (m == "inputs") continue;
    if (std::find(st.methods.begin(), st.methods.end(), m) == st.methods.end())
      st.methods.push_back(m);
    for (const auto& [name, c] : casesOf(row)) {
      if (std::find(st.case_names.begin(), st.case_names.end(), name) == st.case_names.end())
        st.case_names.push_back(name);
      st.seconds[name][m] = c["median_s"];
      if (m == "ours" || m == "default" || m == "with_sampling")
        st.stages[name] = c["median_stages"];
    }
  }
  return st;
}

/// <suite>_time.dat: cases of rows that did not run still get a line (all "?").
void writeTimeDat(const Options& o, SuiteTimes& st) {
  std::ofstream td(fs::path(o.out) / (o.suite + "_time.dat"));
  td << "case";
  for (const auto& m : st.methods) td << ' ' << '"' << m << '"';
  td << '\n';
  for (const auto& cn : st.case_names) {
    td << '"' << cn << '"';
    for (const auto& m : st.methods) {
      const auto it = st.seconds[cn].find(m);
      td << ' ' << (it == st.seconds[cn].end() ? std::string("?") : fmt("%.4f", it->second));
    }
    td << '\n';
  }
}

/// <suite>_stages.dat: our stages per case (0 for a stage a case did not report).
void writeStagesDat(const Options& o, SuiteTimes& st) {
  std::vector<std::string> stage_names;
  for (const auto& [cn, s] : st.stages)
    for (auto it = s.begin(); it != s.end(); ++it)
      if (std::find(stage_names.begin(), stage_names.end(), it.key()) == stage_names.end())
        stage_names.push_back(it.key());
  std::ofstream sd(fs::path(o.out) / (o.suite + "_stages.dat"));
  sd << "case";
  for (const auto& s : stage_names) sd << " \"" << s << '"';
  sd << '\n';
  for (const auto& cn : st.case_names) {
    if (!st.stages.count(cn)) continue;
    sd << '"' << cn << '"';
    for (const auto& s : stage_names)
      sd << ' ' << (st.stages[cn].contains(s) ? fmt("%.4f", st.stages[cn][s].get<double>()) : "0");
    sd << '\n';
  }
}

std::string paperTable1Markdown(const json& rows) {
  struct Paper {
    std::string c, found;
    double seconds;
  };
  const std::vector<Paper> paper = {
      {"case1", "2 of 4", 175}, {"case2", "1 of 1", 559}, {"case3", "1 of 1", 780}};
  std::string md =
      "\n## Next to the paper (Table 1; Core 2 Quad 2.4 GHz)\n\n| case | paper found | paper "
      "time s | method | found | time s | paper / ours time "
      "|\n|---|---|---:|---|---|---:|---:|\n";
  for (const auto& p : paper)
    for (const auto& row : rows) {
      const std::string label = row["label"];
      if (label.rfind(p.c + "/", 0) != 0 || methodOf(label) == "inputs") continue;
      const auto cs = casesOf(row);
      std::string found = row.value("status", std::string("?")), time = "-", ratio = "-";
      if (cs.count(p.c)) {
        const json& e = cs.at(p.c)["evaluation"];
        found = std::to_string(e["found"].get<int>()) + " of " +
                std::to_string(e["found"].get<int>() + e["missed"].get<int>()) + " (" +
                std::to_string(e["false"].get<int>()) + " false)";
        const double s = cs.at(p.c)["median_s"];
        time = fmt("%.2f", s);
        ratio = fmt("%.1f", p.seconds / s);
      }
      md += "| " + p.c + " | " + p.found + " | " + fmt("%.0f", p.seconds) + " | " +
            methodOf(label) + " | " + found + " | " + time + " | " + ratio + " |\n";
    }
  return md;
}

const char kAblationMarkdown[] =
    "\n## Next to the paper (§5.2-5.3)\n\nPaper: the coarse-to-fine MRR comparison took 18.7% "
    "of the time of the full-resolution one; point filtering brought the time to 63%. Here: "
    "each variant's time over the default's (same run) in the `x baseline` column below; "
    "`no_mrr` over `default` is the inverse of the paper's 18.7% (i.e. 5.3 there), "
    "`with_planar_filter` over `default` compares with 0.63. The comparison stage alone: "
    "ablation_stages.dat / .png.\n";

/// Paper Table 2's cell of one device: recognized, correspondences on it / correct ones.
std::string table2Cell(const std::map<std::string, json>& targets, const std::string& name,
                       int* correct, int* on, int* found) {
  *correct = *on = *found = 0;
  if (!targets.count(name)) return std::string("not run");
  const json& tj = targets.at(name);
  *found = tj["found"].get<bool>();
  *on = tj.value("correspondences_on_target", 0);
  *correct = tj.value("correspondences_correct", 0);
  return std::string(*found ? "yes" : "no") + ", " + std::to_string(*on) + " / " +
         std::to_string(*correct);
}

/// Paper Table 2 next to ours, and paper_table2_distance.dat.
std::string paperTable2Markdown(const Options& o, const json& rows) {
  const int before[] = {71, 51, 88, 25, 0, 1}, after[] = {385, 245, 215, 260, 142, 68};
  std::map<std::string, json> with, without;  // target -> its evaluation
  for (const auto& row : rows) {
    const auto cs = casesOf(row);
    if (!cs.count("distance_sweep")) continue;
    auto& dst = row["label"] == "with_sampling" ? with : without;
    for (const auto& tj : cs.at("distance_sweep")["evaluation"]["targets"])
      dst[tj["truth"].get<std::string>()] = tj;
  }
  std::string md =
      "\n## Next to the paper (Table 2)\n\nOurs: recognized or not, then the correspondences "
      "of the whole scene (the capped list grouping starts from) whose scene point lies on "
      "that device (within 2 d of its model samples posed by the ground truth) / of those, the "
      "correct ones (the ground truth maps their model point within 2 d of the scene point). "
      "The paper counts correspondences to the object.\n\n| distance | paper before "
      "sampling | paper after | ours without sampling: recognized, on device / correct | ours "
      "with sampling: recognized, on device / correct |\n|---|---:|---:|---|---|\n";
  std::ofstream dd(fs::path(o.out) / "paper_table2_distance.dat");
  dd << "distance paper_before paper_after ours_without ours_with found_without found_with "
        "on_without on_with\n";
  for (int k = 0; k < 6; ++k) {
    const std::string name = "device_" + std::to_string(k + 2) + "m";
    int c_wo = 0, c_w = 0, o_wo = 0, o_w = 0, f_wo = 0, f_w = 0;
    const std::string t_wo = table2Cell(without, name, &c_wo, &o_wo, &f_wo),
                      t_w = table2Cell(with, name, &c_w, &o_w, &f_w);
    md += "| " + std::to_string(k + 2) + " m | " + std::to_string(before[k]) + " | " +
          std::to_string(after[k]) + " | " + t_wo + " | " + t_w + " |\n";
    dd << k + 2 << ' ' << before[k] << ' ' << after[k] << ' ' << c_wo << ' ' << c_w << ' ' << f_wo
       << ' ' << f_w << ' ' << o_wo << ' ' << o_w << '\n';
  }
  md += "\nPaper: recognized up to 6 m with sampling, up to 4 m without.\n";
  return md;
}

}  // namespace

void writeSuiteExtras(const Options& o, const json& rows, std::string& md) {
  if (o.suite == "generalization") {
    writeGeneralization(o, rows, md);
    return;
  }
  SuiteTimes st = suiteTimes(rows);
  writeTimeDat(o, st);
  writeStagesDat(o, st);
  if (o.suite == "paper_table1") md += paperTable1Markdown(rows);
  if (o.suite == "ablation") md += kAblationMarkdown;
  if (o.suite == "paper_table2") md += paperTable2Markdown(o, rows);
}

}  // namespace pcl_spinrec::bench
