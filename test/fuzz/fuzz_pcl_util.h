#pragma once
// PCL side of the fuzz helpers.

#include <pcl/console/print.h>

#include "fuzz_util.h"

namespace pcl_spinrec::fuzz {

/// Silences PCL's console (PCL_ERROR from rejected inputs is expected, thousands per second).
inline void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

}  // namespace pcl_spinrec::fuzz
