#pragma once
// Helpers shared by the fuzz targets: a per-process scratch file for loaders that take a path,
// and bounded geometry drawn from the fuzzer's bytes.

#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace pcl_spinrec::fuzz {

/// Writes `bytes` to a scratch file of this process with extension `ext` and returns its path.
/// /dev/shm when it exists (no disk traffic), else /tmp.
inline std::string writeScratch(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path =
      dir + "/pcl_spinrec_fuzz_" + std::to_string(getpid()) + "." + std::string(ext);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return path;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

/// A float that is usually a small lattice value (so that coincident points, degenerate and
/// duplicate triangles are common), sometimes any bit pattern (NaN, Inf, denormals, huge).
inline float latticeOrRaw(FuzzedDataProvider& in, float step) {
  const std::uint8_t mode = in.ConsumeIntegral<std::uint8_t>();
  if (mode < 240) return static_cast<float>(static_cast<std::int8_t>(mode ^ 0x5a) % 16) * step;
  const auto bits = in.ConsumeIntegral<std::uint32_t>();
  float value;
  static_assert(sizeof(value) == sizeof(bits));
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

inline Eigen::Vector3f point(FuzzedDataProvider& in, float step) {
  const float x = latticeOrRaw(in, step);
  const float y = latticeOrRaw(in, step);
  const float z = latticeOrRaw(in, step);
  return {x, y, z};
}

/// A parameter value: mostly a plausible one in [lo, hi], sometimes a hostile one (0, negative,
/// NaN, Inf, huge, tiny).
inline float parameter(FuzzedDataProvider& in, float lo, float hi) {
  const std::uint8_t mode = in.ConsumeIntegral<std::uint8_t>();
  switch (mode % 16) {
    case 0:
      return 0.f;
    case 1:
      return -lo - 1.f;
    case 2:
      return std::nanf("");
    case 3:
      return INFINITY;
    case 4:
      return 1e30f;
    case 5:
      return 1e-30f;
    default:
      return in.ConsumeFloatingPointInRange<float>(lo, hi);
  }
}

}  // namespace pcl_spinrec::fuzz
