#pragma once
/// \file child_process.h
/// One measurement in its own process: the parent reads the child's JSON from a pipe, takes its
/// peak memory from wait4()'s rusage, and kills it at the time limit.
#include <string>
#include <vector>

#include "harness/common.h"

namespace pcl_spinrec::bench {

struct ChildResult {
  bool timed_out = false;
  int status = 0;  ///< exit code, 128 + signal when killed, -1 when no pipe could be made
  double seconds = 0.0;
  double peak_mib = 0.0;  ///< max RSS
  json output;            ///< the last complete JSON line it printed (null when none)
};

/// Runs `args` (args[0] the executable's path), killing it after `timeout_s` seconds.
ChildResult runChild(const std::vector<std::string>& args, double timeout_s);

}  // namespace pcl_spinrec::bench
