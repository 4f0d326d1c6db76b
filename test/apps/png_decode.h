#pragma once
/// \file png_decode.h
/// Reads a PNG with libpng (Debian libpng-dev) into 8-bit RGB, for the result.png tests.

#include <string>
#include <vector>

namespace pcl_spinrec::test {

struct DecodedPng {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  ///< row-major, 3 bytes per pixel
};

/// False (with *why) when the file is missing or not a readable PNG.
bool decodePng(const std::string& path, DecodedPng& out, std::string* why);

}  // namespace pcl_spinrec::test
