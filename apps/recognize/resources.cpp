#include "resources.h"

#include <fcntl.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace fs = std::filesystem;

namespace pcl_spinrec::app {

bool parseMemorySize(const std::string& text, std::uint64_t physical_bytes, std::uint64_t& bytes,
                     std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why)
      *why = "--max-memory must be a size such as 4G, 512M, 1000000 (bytes) or 50% (of the " +
             std::string("physical memory), got '") + text + "'" + what;
    return false;
  };
  std::size_t pos = 0;
  while (pos < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[pos])) || text[pos] == '.'))
    ++pos;
  if (pos == 0) return fail("");
  const std::string number = text.substr(0, pos);
  if (number.find('.') != number.rfind('.')) return fail("");
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size() || !std::isfinite(value)) return fail("");
  std::string unit;
  for (char c : text.substr(pos))
    unit += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1.0;
  if (unit == "%") {
    if (!(value > 0.0 && value <= 100.0)) return fail(": a percentage must be in (0, 100]");
    if (physical_bytes == 0) return fail(": the physical memory size is unknown, give bytes");
    scale = static_cast<double>(physical_bytes) / 100.0;
  } else if (unit.empty() || unit == "B") {
    scale = 1.0;
  } else {
    const std::string units = "KMGTP";
    const auto k = units.find(unit[0]);
    const std::string rest = unit.substr(1);
    if (k == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB")) return fail("");
    scale = std::pow(1024.0, static_cast<double>(k + 1));
  }
  const double result = std::floor(value * scale);
  if (!(result >= 1.0)) return fail(": the budget must be at least 1 byte");
  if (!(result < 9.2e18)) return fail(": more than 2^63 bytes");
  bytes = static_cast<std::uint64_t>(result);
  return true;
}

namespace {

std::atomic<bool> g_interrupted{false};
std::mutex g_folder_mutex;
fs::path g_folder;

[[noreturn]] void removeTemporariesAndExit() {
  {
    std::lock_guard<std::mutex> lock(g_folder_mutex);
    const std::string tag = ".part-" + std::to_string(getpid());
    std::error_code ec;
    if (!g_folder.empty() && fs::is_directory(g_folder, ec))
      for (const auto& e : fs::directory_iterator(g_folder, ec))
        if (e.path().filename().string().find(tag) != std::string::npos) fs::remove(e.path(), ec);
  }
  _exit(kExitInterrupted);
}

}  // namespace

void keepFreedMemory() {
#if defined(M_MMAP_THRESHOLD) && defined(M_TRIM_THRESHOLD) && defined(M_TOP_PAD)
  constexpr int kMiB = 1 << 20;
  if (!std::getenv("MALLOC_MMAP_THRESHOLD_")) mallopt(M_MMAP_THRESHOLD, 64 * kMiB);
  if (!std::getenv("MALLOC_TRIM_THRESHOLD_")) mallopt(M_TRIM_THRESHOLD, 128 * kMiB);
  if (!std::getenv("MALLOC_TOP_PAD_")) mallopt(M_TOP_PAD, 16 * kMiB);
#endif
}

void installInterruptHandling(double grace_seconds, const std::string& tool) {
  const std::string message = tool + ": interrupted, stopping\n";
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // inherited by every thread started later
  std::thread([set, grace_seconds, message]() {
    int signal_number = 0;
    if (sigwait(&set, &signal_number) != 0) return;
    g_interrupted.store(true);
    (void)!write(STDERR_FILENO, message.data(), message.size());
    // Wait for the main thread to stop on its own, or for a second signal.
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_seconds);
    timespec step{0, 20 * 1000 * 1000};
    while (std::chrono::steady_clock::now() < deadline) {
      siginfo_t info;
      if (sigtimedwait(&set, &info, &step) > 0) break;
    }
    removeTemporariesAndExit();
  }).detach();
}

const std::atomic<bool>& interruptFlag() { return g_interrupted; }

void setInterruptOutputFolder(const fs::path& folder) {
  std::lock_guard<std::mutex> lock(g_folder_mutex);
  g_folder = folder;
}

QuietOutput::QuietOutput(int fd, bool enable) : fd_(fd) {
  if (!enable) return;
  std::fflush(nullptr);
  saved_ = ::dup(fd_);
  const int null = ::open("/dev/null", O_WRONLY);
  if (saved_ >= 0 && null >= 0) ::dup2(null, fd_);
  if (null >= 0) ::close(null);
}

QuietOutput::~QuietOutput() {
  std::fflush(nullptr);
  if (saved_ >= 0) {
    ::dup2(saved_, fd_);
    ::close(saved_);
  }
}

QuietStdout::QuietStdout() : QuietOutput(STDOUT_FILENO) {}

}  // namespace pcl_spinrec::app
