#include "png_decode.h"

#include <png.h>

#include <cstdio>
#include <memory>

namespace pcl_spinrec::test {

bool decodePng(const std::string& path, DecodedPng& out, std::string* why) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    if (why) *why = "'" + path + "': " + image.message;
    return false;
  }
  image.format = PNG_FORMAT_RGB;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.assign(PNG_IMAGE_SIZE(image), 0);
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    if (why) *why = "'" + path + "': " + image.message;
    png_image_free(&image);
    return false;
  }
  return true;
}

}  // namespace pcl_spinrec::test
