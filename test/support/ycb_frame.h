#pragma once
/// \file ycb_frame.h
/// The YCB-Video frame 000002 of ../shared/data as the tests read it: its points on their
/// 640 x 480 pixel grid (header-only: the support library does not link PCL).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "support/test_data.h"

namespace pcl_spinrec::test {

/// The frame's folder under the data folder.
inline const char* ycbFrameDir() { return "ycb_video_rgbd_frame000002/"; }

/// scene_000002_cloud.ply (x y z float, then u v uint16 per 17-byte record after the header) on
/// its pixel grid, NaN where the frame has no depth. False when the file is missing or damaged.
inline bool loadYcbFrameGrid(pcl::PointCloud<pcl::PointNormal>& grid) {
  std::ifstream in(dataPath(std::string(ycbFrameDir()) + "scene_000002_cloud.ply"),
                   std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) n = std::stoul(line.substr(15));
  pcl::PointNormal nan;
  nan.x = nan.y = nan.z = std::numeric_limits<float>::quiet_NaN();
  grid = pcl::PointCloud<pcl::PointNormal>(640, 480, nan);
  char rec[17];
  for (std::size_t i = 0; i < n && in.read(rec, sizeof rec); ++i) {
    std::uint16_t u = 0, v = 0;
    std::memcpy(&u, rec + 13, 2);
    std::memcpy(&v, rec + 15, 2);
    if (u >= 640 || v >= 480) return false;
    std::memcpy(&grid.at(u, v).x, rec, 12);
  }
  grid.is_dense = false;
  return n > 0 && static_cast<bool>(in);
}

}  // namespace pcl_spinrec::test
