#pragma once
/// \file app_runner.h
/// Runs pcl_spinrec_recognize (path from CMake) as a child process, without a shell, and
/// collects its exit code, stdout and stderr; and small file helpers for the CLI tests.

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace pcl_spinrec::test {

struct AppRun {
  int exit_code = -1;  ///< the child's exit status; -1 if it did not exit normally
  std::string out, err;
  /// Non-empty lines of stderr.
  std::vector<std::string> errLines() const;
};

/// Starts the app with `args` without waiting for it (-1 when it cannot be started); stdout and
/// stderr go to `scratch`/app.stdout and app.stderr (not a terminal).
pid_t spawnRecognizeApp(const std::vector<std::string>& args, const std::filesystem::path& scratch);

/// Runs the app with `args` to its end (spawnRecognizeApp(), then waits) and collects its output.
AppRun runRecognizeApp(const std::vector<std::string>& args, const std::filesystem::path& scratch);

/// spawnRecognizeApp() and runRecognizeApp() of another program (e.g.
/// PCL_SPINREC_PREPARE_MODELS_APP).
pid_t spawnApp(const std::string& app, const std::vector<std::string>& args,
               const std::filesystem::path& scratch);
AppRun runApp(const std::string& app, const std::vector<std::string>& args,
              const std::filesystem::path& scratch);

/// A fresh empty folder under the system temporary directory, named after the running test.
std::filesystem::path freshTempDir(const std::string& name);

std::string readFile(const std::filesystem::path& path);
void writeFile(const std::filesystem::path& path, const std::string& content);

/// Names of the entries of `folder` (empty when it does not exist).
std::vector<std::string> listFolder(const std::filesystem::path& folder);

}  // namespace pcl_spinrec::test
