#pragma once
/// \file exit_codes.h
/// Exit codes of pcl_spinrec_recognize and the one-line messages on stderr that go with them
/// (kExitInterrupted is in resources.h).

#include <string>

namespace pcl_spinrec::app {

/// The program's name, in its messages and in result.json.
constexpr const char* kTool = "pcl_spinrec_recognize";

constexpr int kExitFound = 0, kExitNone = 1, kExitUsage = 2;
/// Returned by the steps of main() when the run goes on (any other value is the exit code).
constexpr int kContinue = -1;

/// The name the messages below start with (kTool unless set: pcl_spinrec_prepare_models).
void setToolName(const std::string& name);

/// Bad usage (an option): one line on stderr, exit 2.
int usageError(const std::string& message);

/// Bad input (a file, a parameter value): one line on stderr, exit 2.
int inputError(const std::string& message);

/// The message of the last usageError() or inputError() of this process ("" before any): what
/// a campaign task records when it fails.
const std::string& lastErrorMessage();

/// Stopped by SIGINT / SIGTERM: one line, exit 130 (the staged files remove themselves).
int interrupted();

}  // namespace pcl_spinrec::app
