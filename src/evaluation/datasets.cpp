#include "evaluation/datasets.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

namespace pcl_spinrec::evaluation {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace

bool loadYcbFrameGrid(const std::string& path, pcl::PointCloud<pcl::PointNormal>& grid,
                      std::string* why, int width, int height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(why, "cannot read " + path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) n = std::stoul(line.substr(15));
  if (n == 0) return fail(why, path + ": no vertices");
  pcl::PointNormal nan;
  nan.x = nan.y = nan.z = std::numeric_limits<float>::quiet_NaN();
  grid = pcl::PointCloud<pcl::PointNormal>(static_cast<std::uint32_t>(width),
                                           static_cast<std::uint32_t>(height), nan);
  char record[17];  // x y z (3 x float), label (uchar), u v (2 x ushort)
  for (std::size_t i = 0; i < n && in.read(record, sizeof record); ++i) {
    std::uint16_t u = 0, v = 0;
    std::memcpy(&u, record + 13, 2);
    std::memcpy(&v, record + 15, 2);
    if (u >= width || v >= height)
      return fail(why, path + ": pixel index (" + std::to_string(u) + ", " + std::to_string(v) +
                           ") outside the " + std::to_string(width) + " x " +
                           std::to_string(height) + " grid");
    std::memcpy(&grid.at(u, v).x, record, 12);
  }
  grid.is_dense = false;
  if (!in) return fail(why, path + ": truncated");
  return true;
}

bool loadYcbModel(const std::string& path, SurfaceInput& out, Eigen::Vector3f& centroid,
                  std::string* why, int num_threads) {
  if (!loadSurface(path, out, why, num_threads, 16, SurfaceRole::kModel)) return false;
  if (!out.cloud || out.cloud->empty()) return fail(why, "no points in " + path);
  centroid.setZero();
  std::size_t finite = 0;
  for (const auto& q : *out.cloud)
    if (q.getVector3fMap().allFinite()) {
      centroid += q.getVector3fMap();
      ++finite;
    }
  if (finite > 0) centroid /= static_cast<float>(finite);
  return true;
}

}  // namespace pcl_spinrec::evaluation
