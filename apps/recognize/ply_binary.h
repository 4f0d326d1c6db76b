#pragma once
/// \file ply_binary.h
/// Pieces of the binary little-endian PLY files the app writes with positions in the scene
/// file's frame (instances/<model>_<k>.ply, scan_points.ply): doubles when the scene was shifted
/// (a float cannot hold millimetres at 10^6 m), floats otherwise.

#include <Eigen/Core>
#include <cstring>
#include <string>

namespace pcl_spinrec::app {

/// Appends the bytes of `value` (little endian: the platforms we build on).
template <typename T>
void appendBinary(std::string& out, T value) {
  char bytes[sizeof value];
  std::memcpy(bytes, &value, sizeof value);
  out.append(bytes, sizeof value);
}

/// The header lines of x, y, z: `double` when `wide`, else `float`.
inline std::string plyPositionProperties(bool wide) {
  const std::string type = wide ? "double" : "float";
  return "property " + type + " x\nproperty " + type + " y\nproperty " + type + " z\n";
}

/// Appends a position as plyPositionProperties(wide) declares it.
inline void appendPlyPosition(std::string& out, const Eigen::Vector3d& p, bool wide) {
  for (int a = 0; a < 3; ++a) {
    if (wide)
      appendBinary(out, p[a]);
    else
      appendBinary(out, static_cast<float>(p[a]));
  }
}

}  // namespace pcl_spinrec::app
