#pragma once
// Private: reading named float fields out of a pcl::PCLPointCloud2 without pcl::fromPCLPointCloud2,
// which prints a warning for every field the target point type has and the blob lacks.

#include <pcl/PCLPointCloud2.h>

#include <string>
#include <vector>

namespace pcl_spinrec::io_detail {

/// Values of field `name` (FLOAT32, FLOAT64 or an integer type; first element of the field) for
/// every point in row-major order. False when the cloud has no such field.
bool readFloatField(const pcl::PCLPointCloud2& cloud, const std::string& name,
                    std::vector<float>& values);

}  // namespace pcl_spinrec::io_detail
