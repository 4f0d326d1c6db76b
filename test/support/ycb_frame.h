#pragma once
/// \file ycb_frame.h
/// The YCB-Video frame 000002 of ../shared/data as the tests read it: its points on their
/// 640 x 480 pixel grid (the reader is the evaluation library's; tests that include this link
/// it: pcl_spinrec_add_test(... EVALUATION)).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

#include "evaluation/datasets.h"
#include "support/test_data.h"

namespace pcl_spinrec::test {

/// The frame's folder under the data folder.
inline const char* ycbFrameDir() { return "ycb_video_rgbd_frame000002/"; }

/// scene_000002_cloud.ply on its pixel grid, NaN where the frame has no depth. False (with the
/// reason in `why` when given) when the file is missing or damaged.
inline bool loadYcbFrameGrid(pcl::PointCloud<pcl::PointNormal>& grid, std::string* why = nullptr) {
  return evaluation::loadYcbFrameGrid(
      dataPath(std::string(ycbFrameDir()) + "scene_000002_cloud.ply"), grid, why);
}

}  // namespace pcl_spinrec::test
