#pragma once
/// \file resource_guard.h
/// Memory budget and cancellation shared by the stages of the recognition chain (std only).
///
/// Memory: before a stage allocates its large buffers (samples, spin images, similarity
/// matrices, the grouping's pair matrices) it estimates their size and refuses with a message
/// naming the parameter, the estimate and the budget when the estimate exceeds the budget
/// (ExecutionContext::max_memory_bytes; 0 = half of the physical memory). The estimates count
/// the stage's own buffers, not the inputs already in memory.
///
/// Cancellation: a `const std::atomic<bool>*` in the execution context (ExecutionContext::cancel,
/// execution_context.h). Long loops check it at every chunk of work and stop; the
/// stage then returns a failed result whose reason says it was cancelled. Setting the flag from
/// another thread, from a progress callback or from a signal handler (std::atomic<bool> is
/// lock-free) is safe.

#include <cstdint>
#include <string>

#include "pcl_spinrec/core/execution_context.h"

namespace pcl_spinrec {

/// Largest number of smoothing passes (normal averaging) accepted: beyond a few hundred passes
/// every normal of a component is the same, and 2^31 passes would never end.
constexpr int kMaxSmoothingIterations = 1000;

/// Physical memory of the machine in bytes (sysconf); 0 when unknown.
std::uint64_t physicalMemoryBytes();

/// The budget in bytes that `max_memory_bytes` stands for: itself when > 0, else half of the
/// physical memory (4 GiB when that is unknown).
std::uint64_t memoryBudgetBytes(std::uint64_t max_memory_bytes);

/// "1.5 GiB", "12.0 MiB", "830 B".
std::string formatBytes(double bytes);

/// True when `estimate_bytes` fits in the budget of `max_memory_bytes`; otherwise false and
/// *why = "<what> would need about <estimate> (<detail>), more than the memory budget
/// max_memory_bytes = <budget>; ...". `what` names the stage, `detail` how it was estimated
/// (e.g. "sampling interval d = 1e-09 on 312 m^2 of surface: 3e+20 samples").
bool checkMemoryBudget(const std::string& what, double estimate_bytes, const std::string& detail,
                       std::uint64_t max_memory_bytes, std::string* why);

}  // namespace pcl_spinrec
