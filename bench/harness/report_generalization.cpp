// The generalization suite's tables: recall, false instances and average precision per split
// and method, found / targets per object, and the precision-recall curves.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "harness/report.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::bench {
namespace {

/// Average precision of detections (score, true?) against `positives` targets: the area under
/// the precision-recall curve with precision made monotone (PASCAL VOC's all-points rule).
/// Writes the curve's points into `curve` (recall, precision), best score first.
double averagePrecision(std::vector<std::pair<double, bool>> detections, int positives,
                        std::vector<std::pair<double, double>>* curve) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> recall, precision;
  int tp = 0, fp = 0;
  for (const auto& [score, is_true] : detections) {
    (is_true ? tp : fp)++;
    recall.push_back(positives > 0 ? static_cast<double>(tp) / positives : 0.0);
    precision.push_back(static_cast<double>(tp) / (tp + fp));
  }
  if (curve) {
    curve->clear();
    for (std::size_t i = 0; i < recall.size(); ++i) curve->push_back({recall[i], precision[i]});
  }
  for (std::size_t i = precision.size(); i-- > 1;)
    precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double ap = 0.0, last = 0.0;
  for (std::size_t i = 0; i < recall.size(); ++i) {
    ap += (recall[i] - last) * precision[i];
    last = recall[i];
  }
  return ap;
}

struct Tally {
  int targets = 0, found = 0, false_instances = 0, cases = 0;
  std::set<int> scenes;
  std::vector<std::pair<double, bool>> detections;  ///< (score, true?), ignored ones left out
  std::vector<double> seconds;
};

/// The rows' cases tallied per method and split, and per method and object.
struct Tallies {
  std::vector<std::string> methods;                                         ///< in the rows' order
  std::map<std::string, std::map<std::string, Tally>> by_split, by_object;  // method -> key
  std::map<std::string, std::string> split_of_object;
};

void addCase(const json& c, Tally& t) {
  const json& e = c["evaluation"];
  t.targets += e["found"].get<int>() + e["missed"].get<int>();
  t.found += e["found"].get<int>();
  t.false_instances += e["false"].get<int>();
  t.cases += 1;
  t.scenes.insert(c["info"]["scene_seed"].get<int>());
  t.seconds.push_back(c["median_s"]);
  for (const auto& d : e["detections"])
    if (d["label"] != "ignored") t.detections.push_back({d["score"], d["label"] == "true"});
}

Tallies tallies(const json& rows) {
  Tallies ts;
  for (const auto& row : rows) {
    const std::string m = methodOf(row["label"]);
    if (std::find(ts.methods.begin(), ts.methods.end(), m) == ts.methods.end())
      ts.methods.push_back(m);
    if (!row.contains("cases")) continue;
    for (const auto& c : row["cases"]) {
      const std::string split = c["info"]["split"], object = c["info"]["object"];
      ts.split_of_object[object] = split;
      for (Tally* t : {&ts.by_split[m][split], &ts.by_object[m][object]}) addCase(c, *t);
    }
  }
  return ts;
}

std::string percent(int a, int b) {
  return b > 0 ? fmt("%.1f", 100.0 * a / b) + "%" : std::string("-");
}

const char kSplitTableHeader[] =
    "\n## Generalization: recall and false instances per split\n\n"
    "A target counts when >= 25% of the points it would get alone are seen and it has >= 300 "
    "scan points; found: ADD-S <= 10% of the object's diameter (BOP). An instance on a target "
    "that does not count is neither found nor false. False instances per scene: over the "
    "scenes in which the method ran (every query model of the scene, one of them absent from "
    "it). AP: area under the precision-recall curve over the method's own instance score "
    "(ours: the verification score; PCL's CG: correspondences in the cluster; FPFH: inliers).\n\n"
    "| split | method | scenes | targets | found | recall | false | false / scene | AP | median "
    "s per model |\n"
    "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";

/// The per-split table in `md`, and generalization_pr_<split>.dat: one gnuplot block per
/// method, a header line ("recall" and the method), then the curve.
void writeSplitTable(const Options& o, Tallies& ts, std::string& md) {
  md += kSplitTableHeader;
  for (const std::string split : {"tuning", "evaluation"}) {
    std::ofstream pr(fs::path(o.out) / ("generalization_pr_" + split + ".dat"));
    for (const auto& m : ts.methods) {
      if (!ts.by_split[m].count(split)) {
        md += "| " + split + " | " + m + " | 0 | | | not run | | | | |\n";
        continue;
      }
      const Tally& t = ts.by_split[m][split];
      std::vector<std::pair<double, double>> curve;
      const double ap = averagePrecision(t.detections, t.targets, &curve);
      const double scenes = static_cast<double>(t.scenes.size());
      md += "| " + split + " | " + m + " | " + std::to_string(t.scenes.size()) + " | " +
            std::to_string(t.targets) + " | " + std::to_string(t.found) + " | " +
            percent(t.found, t.targets) + " | " + std::to_string(t.false_instances) + " | " +
            fmt("%.2f", t.false_instances / scenes) + " | " + fmt("%.3f", ap) + " | " +
            fmt("%.2f", median(t.seconds)) + " |\n";
      pr << "recall " << m << '\n';
      for (const auto& [r, p] : curve) pr << r << ' ' << p << '\n';
      pr << "\n\n";
    }
  }
}

void writeObjectTable(Tallies& ts, std::string& md) {
  md +=
      "\n## Generalization per object\n\nfound / targets (false instances) per method; the "
      "false ones include those in scenes where the object is absent.\n\n| split | object |";
  for (const auto& m : ts.methods) md += " " + m + " |";
  md += "\n|---|---|";
  for (std::size_t k = 0; k < ts.methods.size(); ++k) md += "---:|";
  md += "\n";
  for (const std::string split : {"tuning", "evaluation"})
    for (const auto& [object, sp] : ts.split_of_object) {
      if (sp != split) continue;
      md += "| " + split + " | " + object + " |";
      for (const auto& m : ts.methods) {
        if (!ts.by_object[m].count(object)) {
          md += " - |";
          continue;
        }
        const Tally& t = ts.by_object[m][object];
        md += " " + std::to_string(t.found) + " / " + std::to_string(t.targets) + " (" +
              std::to_string(t.false_instances) + ") |";
      }
      md += "\n";
    }
}

}  // namespace

void writeGeneralization(const Options& o, const json& rows, std::string& md) {
  Tallies ts = tallies(rows);
  writeSplitTable(o, ts, md);
  writeObjectTable(ts, md);
}

}  // namespace pcl_spinrec::bench
