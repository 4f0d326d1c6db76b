#pragma once
/// \file resources.h
/// Resource options of pcl_spinrec_recognize: the --max-memory size and SIGINT / SIGTERM.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

namespace pcl_spinrec::app {

/// Parses a memory size: a number of bytes with an optional unit K, M, G, T (powers of 1024;
/// "KiB", "MB", "GiB", ... are read the same way, case-insensitive), or a percentage of
/// `physical_bytes` ("50%"). False with *why (naming --max-memory) on anything else, on 0 and
/// on sizes beyond 2^63 bytes.
bool parseMemorySize(const std::string& text, std::uint64_t physical_bytes, std::uint64_t& bytes,
                     std::string* why);

/// Standard output goes to /dev/null while this lives (POSIX file descriptors): around the
/// recognition, whose third-party code (pcl::Poisson's poisson4) may printf diagnostics there.
/// The app's own output is printed after the recognition; its progress goes to stderr.
/// QuietOutput(STDERR_FILENO, ...) silences stderr the same way (pcl_spinrec_campaign's ranks
/// but the first while they read the inputs); `enable` false: nothing is silenced.
class QuietOutput {
 public:
  explicit QuietOutput(int fd, bool enable = true);
  ~QuietOutput();
  QuietOutput(const QuietOutput&) = delete;
  QuietOutput& operator=(const QuietOutput&) = delete;

 private:
  int fd_, saved_ = -1;
};

class QuietStdout : public QuietOutput {
 public:
  QuietStdout();
};

/// Exit code of a run stopped by SIGINT / SIGTERM (128 + SIGINT, as shells report it).
constexpr int kExitInterrupted = 130;

/// Installs the interrupt handling; call first in main(), before any thread starts. SIGINT and
/// SIGTERM are blocked in every thread and received by a watcher thread: the first one sets
/// interruptFlag() (the library's cancel flag) and says so on stderr; if the process is still
/// running `grace_seconds` later (a stage that does not check the flag), the watcher removes
/// this process's staged temporaries in the output folder and exits with kExitInterrupted. A
/// second signal exits at once the same way. `tool` names the program in the message.
void installInterruptHandling(double grace_seconds,
                              const std::string& tool = "pcl_spinrec_recognize");

/// Keeps freed memory in the process for the next allocation (glibc: blocks below 64 MiB come
/// from the heap, which is trimmed only beyond 128 MiB free and grows by 16 MiB): the stages
/// allocate and free their buffers for every scene, and each first touch of a fresh page is a
/// page fault (a few microseconds in a virtual machine). Peak memory stays the same. Call first
/// in main(), before any thread starts; a MALLOC_*_ variable in the environment wins.
void keepFreedMemory();

/// Set once SIGINT or SIGTERM arrived.
const std::atomic<bool>& interruptFlag();

/// The folder whose staged temporaries ("*.part-PID*", StagedFiles) the watcher removes.
void setInterruptOutputFolder(const std::filesystem::path& folder);

}  // namespace pcl_spinrec::app
