#pragma once
/// \file evaluate.h
/// The "evaluation" of one case in a task's JSON: found, missed and false instances against the
/// case's truth (evaluation::matchInstances()), per target the matched (or nearest) instance's
/// error, and per instance its label and score for precision-recall.
#include "harness/cases.h"
#include "harness/common.h"
#include "harness/methods.h"

namespace pcl_spinrec::bench {

json evaluate(const Case& c, const Found& f);

}  // namespace pcl_spinrec::bench
