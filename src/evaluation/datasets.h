#pragma once
/// \file datasets.h
/// Readers of the real data sets in ../shared/data that no general reader covers.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <string>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::evaluation {

/// A YCB-Video frame's cloud (scene_NNNNNN_cloud.ply: per vertex x y z float, a label uchar and
/// the pixel indices u v ushort, binary little-endian) put back on its `width` x `height` pixel
/// grid, NaN where the frame has no depth. False with `why` naming the file when it cannot be
/// read, has no vertices, is truncated or has a pixel index outside the grid.
bool loadYcbFrameGrid(const std::string& path, pcl::PointCloud<pcl::PointNormal>& grid,
                      std::string* why, int width = 640, int height = 480);

/// A YCB-Video model (models/<name>/points.xyz: the whole object's surface points) as the
/// library takes a model cloud (loadSurface() with SurfaceRole::kModel: normals by PCA turned
/// outward), and the points' centroid. False with `why` when it cannot be read.
bool loadYcbModel(const std::string& path, SurfaceInput& out, Eigen::Vector3f& centroid,
                  std::string* why, int num_threads = 0);

}  // namespace pcl_spinrec::evaluation
