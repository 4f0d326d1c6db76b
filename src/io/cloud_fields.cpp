#include "cloud_fields.h"

#include <cstdint>
#include <cstring>

namespace pcl_spinrec::io_detail {
namespace {

template <typename T>
float loadAs(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<float>(v);
}

}  // namespace

bool readFloatField(const pcl::PCLPointCloud2& cloud, const std::string& name,
                    std::vector<float>& values) {
  const pcl::PCLPointField* field = nullptr;
  for (const auto& f : cloud.fields)
    if (f.name == name) field = &f;
  if (!field) return false;
  using pcl::PCLPointField;
  std::size_t size = 0;
  switch (field->datatype) {
    case PCLPointField::INT8:
    case PCLPointField::UINT8:
      size = 1;
      break;
    case PCLPointField::INT16:
    case PCLPointField::UINT16:
      size = 2;
      break;
    case PCLPointField::INT32:
    case PCLPointField::UINT32:
    case PCLPointField::FLOAT32:
      size = 4;
      break;
    case PCLPointField::FLOAT64:
      size = 8;
      break;
    default:
      return false;
  }
  const std::size_t num_points = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (num_points == 0) {
    values.clear();
    return true;
  }
  if (field->offset + size > cloud.point_step ||
      cloud.data.size() < static_cast<std::size_t>(cloud.height - 1) * cloud.row_step +
                              static_cast<std::size_t>(cloud.width) * cloud.point_step)
    return false;
  values.resize(num_points);
  for (std::size_t row = 0; row < cloud.height; ++row) {
    for (std::size_t col = 0; col < cloud.width; ++col) {
      const std::uint8_t* p =
          cloud.data.data() + row * cloud.row_step + col * cloud.point_step + field->offset;
      float& out = values[row * cloud.width + col];
      switch (field->datatype) {
        case PCLPointField::INT8:
          out = loadAs<std::int8_t>(p);
          break;
        case PCLPointField::UINT8:
          out = loadAs<std::uint8_t>(p);
          break;
        case PCLPointField::INT16:
          out = loadAs<std::int16_t>(p);
          break;
        case PCLPointField::UINT16:
          out = loadAs<std::uint16_t>(p);
          break;
        case PCLPointField::INT32:
          out = loadAs<std::int32_t>(p);
          break;
        case PCLPointField::UINT32:
          out = loadAs<std::uint32_t>(p);
          break;
        case PCLPointField::FLOAT32:
          out = loadAs<float>(p);
          break;
        default:
          out = loadAs<double>(p);
          break;
      }
    }
  }
  return true;
}

}  // namespace pcl_spinrec::io_detail
