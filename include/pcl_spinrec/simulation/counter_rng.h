#pragma once
/// \file counter_rng.h
/// Counter-based random numbers: every draw is a pure function of (seed, ray index, stream), so a
/// scan is the same whatever the thread count or the order in which rays are cast. std only.

#include <cmath>
#include <cstdint>

namespace pcl_spinrec {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer with full avalanche.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// 64 random bits for draw `stream` of ray `index` under `seed`. Two rounds of mixing keep
/// neighbouring counters (index, index + 1) uncorrelated.
inline std::uint64_t counterBits(std::uint64_t seed, std::uint64_t index, std::uint32_t stream) {
  return mix64(mix64(seed) ^ mix64((index << 4) | (stream & 0xfu)));
}

/// Uniform double in the open interval (0, 1) (53 random bits, never exactly 0 or 1).
inline double counterUniform(std::uint64_t seed, std::uint64_t index, std::uint32_t stream) {
  return (static_cast<double>(counterBits(seed, index, stream) >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal draw from streams `stream` and `stream + 1` (Box-Muller, cosine branch).
inline double counterNormal(std::uint64_t seed, std::uint64_t index, std::uint32_t stream) {
  const double u1 = counterUniform(seed, index, stream);
  const double u2 = counterUniform(seed, index, stream + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace pcl_spinrec
