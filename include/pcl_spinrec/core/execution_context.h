#pragma once
/// \file execution_context.h
/// What every stage runs with and no stage tunes: threads, seed, memory budget, cancellation,
/// progress (std only). The parameter structs of the stages hold only what a user tunes; the
/// context is set once per run (RecognizerParams::execution, or an adapter's
/// setNumberOfThreads()) and passed, never copied, to every stage that needs it.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace pcl_spinrec {

/// Largest thread count the stages accept (num_threads / setNumberOfThreads): more is refused,
/// not clamped (an OpenMP team of 2^31 threads would abort the process).
constexpr int kMaxThreads = 1024;

/// The cancellation flag a context points to.
using CancelFlag = std::atomic<bool>;

/// True when `flag` is set (a null flag is never set).
inline bool isCancelled(const CancelFlag* flag) {
  return flag != nullptr && flag->load(std::memory_order_relaxed);
}

/// The reason string of a cancelled stage.
inline const char* cancelledReason() { return "cancelled (the cancel flag was set)"; }

/// Progress report: stage name and fraction done in [0, 1]. Called from the calling thread.
using ProgressCallback = std::function<void(const std::string& stage, double fraction)>;

/// The execution context of a run. Thread counts never change a result; the seed drives every
/// random choice (same seed, same result).
struct ExecutionContext {
  int num_threads = 0;     ///< OpenMP threads of every stage (0 = all cores), in [0, kMaxThreads]
  std::uint64_t seed = 1;  ///< drives every random choice; same seed, same result
  /// Memory budget in bytes (0 = half of the physical memory): before resampling, the spin
  /// images, the correspondences and the grouping, the stages estimate their buffers and refuse
  /// with a reason naming max_memory_bytes, the estimate and the budget when they would exceed
  /// it (resource_guard.h).
  std::uint64_t max_memory_bytes = 0;
  /// Cancellation: when non-null and set, every long stage stops at its next check and its
  /// result says it was cancelled. May be set from another thread, a progress callback or a
  /// signal handler (std::atomic<bool> is lock-free).
  const CancelFlag* cancel = nullptr;
  ProgressCallback progress;  ///< stage name and fraction done, may be empty

  void report(const std::string& stage, double fraction) const {
    if (progress) progress(stage, fraction);
  }
  bool cancelled() const { return isCancelled(cancel); }
  /// True when usable (num_threads in [0, kMaxThreads]); otherwise `why` (if given) names the
  /// offending setting.
  bool validate(std::string* why = nullptr) const {
    if (num_threads >= 0 && num_threads <= kMaxThreads) return true;
    if (why)
      *why = "num_threads must be in [0, " + std::to_string(kMaxThreads) +
             "] (0 = all cores), got " + std::to_string(num_threads);
    return false;
  }
};

}  // namespace pcl_spinrec
