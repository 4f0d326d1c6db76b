// The reports' header and the "All rows" table (the suites' own tables: report_suites.cpp and
// report_generalization.cpp).
#include "harness/report.h"

#include <fstream>
#include <thread>

#include "pcl_spinrec/version.h"

namespace pcl_spinrec::bench {
namespace {

/// The line of a row without cases: inputs only, or why it did not run.
std::string rowWithoutCasesMarkdown(const json& row) {
  const std::string label = row["label"];
  if (row["status"] == "ok")
    return "| | " + label + " | | | | inputs only (" +
           fmt("%.1f", row.value("input_seconds", 0.0)) + " s) | | | " +
           fmt("%.0f", row.value("peak_mib", 0.0)) + " | |\n";
  return "| | " + label + " | | | | | " + row["status"].get<std::string>() + " | | " +
         fmt("%.0f", row.value("peak_mib", 0.0)) + " | |\n";
}

/// Per target, the matched (or, marked `~`, the nearest) instance's error in mm / deg; the
/// model fraction within 3 mm without ground truth.
std::string errorsCell(const json& e) {
  std::string errs;
  if (e.contains("targets")) {
    for (const auto& t : e["targets"]) {
      const double dt = t["translation_error"], dr = t["rotation_error_deg"];
      errs += (t["found"].get<bool>() ? "" : "~") +
              (dt < 0 ? std::string("none") : fmt("%.1f", 1000 * dt) + "/" + fmt("%.1f", dr)) + " ";
    }
  } else if (e.contains("fraction_within_3mm")) {
    errs =
        "model within 3 mm: " + fmt("%.1f", 100.0 * e["fraction_within_3mm"].get<double>()) + "%";
  }
  return errs;
}

/// The case's reason, whether its runs differ and whether the time limit cut them short.
std::string noteCell(const Options& o, const json& c) {
  std::string note = c.value("reason", std::string());
  if (!c.value("deterministic", true)) note += " (runs differ)";
  if (c["runs"].size() < static_cast<std::size_t>(o.runs))
    note = std::to_string(c["runs"].size()) + " of " + std::to_string(o.runs) +
           " runs before the time limit; " + note;
  if (note.size() > 60) note = note.substr(0, 57) + "...";
  return note;
}

std::string caseMarkdown(const Options& o, const json& row, const json& c) {
  const json& e = c["evaluation"];
  const auto num = [&](const char* k) {
    return e.contains(k) && e[k].is_number() ? std::to_string(e[k].get<int>()) : std::string("-");
  };
  return "| " + c["case"].get<std::string>() + " | " + row["label"].get<std::string>() + " | " +
         num("found") + " | " + num("missed") + " | " + num("false") + " | " + errorsCell(e) +
         "| " + fmt("%.2f", c["median_s"].get<double>()) + " (" +
         fmt("%.2f", c["min_s"].get<double>()) + "-" + fmt("%.2f", c["max_s"].get<double>()) +
         ") | " +
         (c.contains("time_ratio_vs_baseline")
              ? fmt("%.2f", c["time_ratio_vs_baseline"].get<double>())
              : std::string("")) +
         " | " + fmt("%.0f", row.value("peak_mib", 0.0)) + " | " + noteCell(o, c) + " |\n";
}

}  // namespace

json reportHeader(const Options& o) {
  json report;
  report["suite"] = o.suite;
  report["size"] = o.size;
  report["version"] = PCL_SPINREC_VERSION_STRING;
  report["threads"] = o.threads;
  report["runs"] = o.runs;
  report["timeout_s"] = o.timeout;
  report["budget_s"] = o.budget;
  report["peer_timeout_s"] = o.peer_timeout;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      report["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  report["hardware_threads"] = std::thread::hardware_concurrency();
  return report;
}

std::string markdownHeader(const Options& o, const json& report) {
  std::string md = "# Suite " + o.suite + " (" + o.size + ")\n\n";
  if (o.suite == "components")
    md += "pcl_spinrec " PCL_SPINREC_VERSION_STRING ", " + report.value("cpu", std::string("?")) +
          ": the Google Benchmark binaries of bench/, median of 3 repetitions each.\n\n";
  else
    md += "pcl_spinrec " PCL_SPINREC_VERSION_STRING ", " + report.value("cpu", std::string("?")) +
          ", " + std::to_string(o.threads) + " threads, median of " + std::to_string(o.runs) +
          " runs per row; peak memory = max RSS of the row's child process (inputs included: "
          "see the `inputs` rows).\n\n";
  return md;
}

std::map<std::string, json> casesOf(const json& row) {
  std::map<std::string, json> out;
  if (row.contains("cases"))
    for (const auto& c : row["cases"]) out[c["case"].get<std::string>()] = c;
  return out;
}

std::string methodOf(const std::string& label) {
  const auto slash = label.rfind('/');
  return slash == std::string::npos ? label : label.substr(slash + 1);
}

std::string allRowsMarkdown(const Options& o, const json& rows) {
  std::string md =
      "\n## All rows\n\n"
      "| case | method | found | missed | false | errors (mm / deg) per target | time s "
      "(median, min-max) | x baseline | peak MiB | note |\n"
      "|---|---|---:|---:|---:|---|---:|---:|---:|---|\n";
  for (const auto& row : rows) {
    if (!row.contains("cases") || row["cases"].empty()) {
      md += rowWithoutCasesMarkdown(row);
      continue;
    }
    for (const auto& c : row["cases"]) md += caseMarkdown(o, row, c);
  }
  md +=
      "\nErrors: " + std::string(o.suite == "generalization" ? "ADD-S (mm)" : "translation (mm)") +
      " / rotation (deg) of the instance matched to each target, "
      "symmetry-aware; `~` marks a target not found, with the nearest instance's error; `none`: "
      "no instance at all. x baseline: median time over the baseline row's (ours, or the "
      "default variant) in this run. Parameters of every row: in " +
      o.suite + ".json (rows[].cases[].params).\n";
  return md;
}

}  // namespace pcl_spinrec::bench
