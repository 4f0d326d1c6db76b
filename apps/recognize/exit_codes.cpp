#include "exit_codes.h"

#include <iostream>

#include "resources.h"

namespace pcl_spinrec::app {
namespace {
std::string& tool() {
  static std::string name = kTool;
  return name;
}
}  // namespace

void setToolName(const std::string& name) { tool() = name; }

int usageError(const std::string& message) {
  std::cerr << tool() << ": " << message << " (run '" << tool() << " --help' for the options)\n";
  return kExitUsage;
}

int inputError(const std::string& message) {
  std::cerr << tool() << ": " << message << "\n";
  return kExitUsage;
}

int interrupted() {
  std::cerr << tool() << ": interrupted; no output written\n";
  return kExitInterrupted;
}

}  // namespace pcl_spinrec::app
