#pragma once
/// \file report.h
/// The reports of a suite: <suite>.json's header, <suite>.md (the suite's own comparison
/// tables, then every row), and gnuplot data files <suite>_*.dat.
#include <map>
#include <string>

#include "harness/common.h"
#include "harness/options.h"

namespace pcl_spinrec::bench {

/// The JSON report's facts about the run: suite, size, version, limits, CPU, threads.
json reportHeader(const Options& o);

/// The Markdown report's title and what its numbers are (from `report`'s CPU).
std::string markdownHeader(const Options& o, const json& report);

/// The suite's own tables appended to `md`, with their gnuplot data: <suite>_time.dat (case x
/// method median seconds, "?" = missing) and <suite>_stages.dat (our stages per case), the
/// paper's tables side by side, or the generalization suite's (writeGeneralization()).
void writeSuiteExtras(const Options& o, const json& rows, std::string& md);

/// The generalization suite's tables: per split and method (recall, false instances per scene,
/// average precision, median time), per object, and the precision-recall curves
/// (generalization_pr_<split>.dat, one gnuplot block per method) (report_generalization.cpp).
void writeGeneralization(const Options& o, const json& rows, std::string& md);

/// The "All rows" table: one line per case of every row, and what its columns mean.
std::string allRowsMarkdown(const Options& o, const json& rows);

/// The row's cases by name (empty when the row did not run).
std::map<std::string, json> casesOf(const json& row);

/// The method (or variant) part of a row label: after its last '/'.
std::string methodOf(const std::string& label);

}  // namespace pcl_spinrec::bench
