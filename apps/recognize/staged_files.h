#pragma once
/// \file staged_files.h
/// All-or-nothing output: every file is first written under a temporary name in the target
/// folder ("name.part-PID"), and only when all of them are complete are they renamed, the
/// designated last file (result.json) last. A failure or an early exit removes the temporaries,
/// so the folder never holds a half-written or mixed set from this run.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace pcl_spinrec::app {

class StagedFiles {
 public:
  explicit StagedFiles(std::filesystem::path folder) : folder_(std::move(folder)) {}
  ~StagedFiles() { discard(); }
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;

  /// Creates the folder (and parents) if needed.
  bool prepare(std::string* why);
  /// Stages `name` (a file name, or a path below the folder such as "instances/a.ply", whose
  /// subfolder is created) with `content`.
  bool add(const std::string& name, const std::string& content, std::string* why);
  /// Stages `name` written by `write(temporary_path)` (e.g. a PNG encoder); the temporary must
  /// exist and be non-empty afterwards.
  bool addWith(const std::string& name,
               const std::function<bool(const std::string& temporary_path)>& write,
               std::string* why);
  /// Renames every staged file to its final name, in the order staged.
  bool commit(std::string* why);
  /// Removes the temporaries not yet committed.
  void discard();

 private:
  std::filesystem::path temporaryPath(const std::string& name) const;

  std::filesystem::path folder_;
  std::vector<std::string> names_;
};

}  // namespace pcl_spinrec::app
