#pragma once
/// \file tasks.h
/// The child's side of pcl_spinrec_bench: one task (`--task JSON`: a data set, a method, runs,
/// threads, seed, variant) prepares its cases once, runs the method --runs times on each and
/// prints its JSON on stdout, one line per finished run (marked "partial") and the full one
/// last: a parent that kills it at the time limit keeps what was measured.
#include <string>

namespace pcl_spinrec::bench {

/// Runs the task given as JSON text; 0, or 3 when its inputs cannot be built.
int runTask(const std::string& text);

}  // namespace pcl_spinrec::bench
