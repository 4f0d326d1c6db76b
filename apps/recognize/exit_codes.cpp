#include "exit_codes.h"

#include <iostream>

#include "resources.h"

namespace pcl_spinrec::app {
namespace {
std::string& tool() {
  static std::string name = kTool;
  return name;
}
std::string& lastMessage() {
  static std::string message;
  return message;
}
}  // namespace

const std::string& lastErrorMessage() { return lastMessage(); }

void setToolName(const std::string& name) { tool() = name; }

int usageError(const std::string& message) {
  lastMessage() = message;
  std::cerr << tool() << ": " << message << " (run '" << tool() << " --help' for the options)\n";
  return kExitUsage;
}

int inputError(const std::string& message) {
  lastMessage() = message;
  std::cerr << tool() << ": " << message << "\n";
  return kExitUsage;
}

int interrupted() {
  std::cerr << tool() << ": interrupted; no output written\n";
  return kExitInterrupted;
}

}  // namespace pcl_spinrec::app
