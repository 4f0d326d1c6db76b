#include "exit_codes.h"

#include <iostream>

#include "resources.h"

namespace pcl_spinrec::app {

int usageError(const std::string& message) {
  std::cerr << kTool << ": " << message << " (run '" << kTool << " --help' for the options)\n";
  return kExitUsage;
}

int inputError(const std::string& message) {
  std::cerr << kTool << ": " << message << "\n";
  return kExitUsage;
}

int interrupted() {
  std::cerr << kTool << ": interrupted; no output written\n";
  return kExitInterrupted;
}

}  // namespace pcl_spinrec::app
