// readLas(): ASPRS LAS 1.0-1.4, uncompressed point records, in double precision.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "mesh_readers.h"
#include "scan_readers.h"

namespace pcl_spinrec::io_detail {
namespace {

// Little-endian fields at a byte offset (the caller checked the size).
template <typename T>
T at(std::string_view bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

/// The smallest record of each point data format (LAS 1.4 R15, table of point formats).
constexpr std::size_t kMinRecord[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

/// Where a format's red, green, blue (uint16 each) start; 0 when it has none.
std::size_t rgbOffset(int format) {
  switch (format) {
    case 2:
      return 20;
    case 3:
    case 5:
      return 28;
    case 7:
    case 8:
    case 10:
      return 30;
    default:
      return 0;
  }
}

std::string offsetText(std::size_t offset) { return "byte " + std::to_string(offset); }

}  // namespace

bool readLas(std::string_view bytes, ScanData& scan, std::string* why) {
  scan = ScanData();
  if (bytes.size() < 4 || bytes.substr(0, 4) != "LASF")
    return fail(why, "not a LAS file: it does not start with \"LASF\"");
  if (bytes.size() < 227)
    return fail(why, "the LAS header is cut off: " + std::to_string(bytes.size()) +
                         " bytes, a LAS header has at least 227");
  const int major = at<std::uint8_t>(bytes, 24), minor = at<std::uint8_t>(bytes, 25);
  if (major != 1 || minor > 4)
    return fail(why, "LAS version " + std::to_string(major) + "." + std::to_string(minor) + " (" +
                         offsetText(24) + "): versions 1.0 to 1.4 are read");
  const std::size_t header_size = at<std::uint16_t>(bytes, 94);
  const std::size_t min_header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  if (header_size < min_header || header_size > bytes.size())
    return fail(why, "header size " + std::to_string(header_size) + " (" + offsetText(94) +
                         ") must be at least " + std::to_string(min_header) + " for LAS 1." +
                         std::to_string(minor) + " and within the file's " +
                         std::to_string(bytes.size()) + " bytes");
  const std::size_t data_offset = at<std::uint32_t>(bytes, 96);
  const int format_byte = at<std::uint8_t>(bytes, 104);
  // LASzip marks compressed records by setting bit 7 (and bit 6) of the format.
  if (format_byte & 0xC0)
    return fail(why, "compressed point records (LAZ, point format byte " +
                         std::to_string(format_byte) + " at " + offsetText(104) +
                         ") are not read. Decompress first, e.g. `laszip -i scan.laz -o scan.las` "
                         "or `pdal translate scan.laz scan.las`");
  const int format = format_byte;
  if (format > 10)
    return fail(why, "point data format " + std::to_string(format) + " (" + offsetText(104) +
                         ") is not defined; LAS 1.4 has formats 0 to 10");
  const std::size_t record = at<std::uint16_t>(bytes, 105);
  if (record < kMinRecord[format])
    return fail(why, "point record length " + std::to_string(record) + " (" + offsetText(105) +
                         ") is shorter than format " + std::to_string(format) + "'s " +
                         std::to_string(kMinRecord[format]) + " bytes");
  std::uint64_t count = at<std::uint32_t>(bytes, 107);
  if (minor >= 4) {
    const std::uint64_t count64 = at<std::uint64_t>(bytes, 247);
    if (count == 0 || count64 != 0) count = count64;
  }
  if (data_offset < header_size || data_offset > bytes.size())
    return fail(why, "offset to point data " + std::to_string(data_offset) + " (" + offsetText(96) +
                         ") must lie between the header's end (" + std::to_string(header_size) +
                         ") and the file's end (" + std::to_string(bytes.size()) + ")");
  const std::size_t available = (bytes.size() - data_offset) / record;
  if (count > available)
    return fail(why, "the header declares " + std::to_string(count) + " point records of " +
                         std::to_string(record) + " bytes from " + offsetText(data_offset) +
                         ", but the file holds only " + std::to_string(available));
  double scale[3], offset[3];
  for (int k = 0; k < 3; ++k) {
    scale[k] = at<double>(bytes, 131 + 8 * static_cast<std::size_t>(k));
    offset[k] = at<double>(bytes, 155 + 8 * static_cast<std::size_t>(k));
    // A scale outside [1e-12, 1e6] or an offset beyond 1e15 units is no survey's: their
    // coordinates would leave double's integer precision or float's range.
    if (!(std::abs(scale[k]) >= 1e-12 && std::abs(scale[k]) <= 1e6) ||
        !(std::abs(offset[k]) <= 1e15))
      return fail(why, std::string("the ") + "xyz"[k] + " scale factor or offset (" +
                           offsetText(131 + 8 * static_cast<std::size_t>(k)) + ", " +
                           offsetText(155 + 8 * static_cast<std::size_t>(k)) + ") is " +
                           std::to_string(scale[k]) + ", " + std::to_string(offset[k]) +
                           "; a LAS scale lies in [1e-12, 1e6] and an offset within 1e15");
  }
  const auto n = static_cast<std::size_t>(count);
  const std::size_t rgb = rgbOffset(format);
  scan.points.resize(n);
  scan.intensity.resize(n);
  std::uint16_t brightest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = data_offset + i * record;
    for (int k = 0; k < 3; ++k)
      scan.points[i](k) =
          static_cast<double>(at<std::int32_t>(bytes, r + 4 * static_cast<std::size_t>(k))) *
              scale[k] +
          offset[k];
    scan.intensity[i] = static_cast<float>(at<std::uint16_t>(bytes, r + 12));
    if (rgb)
      for (std::size_t k = 0; k < 3; ++k)
        brightest = std::max(brightest, at<std::uint16_t>(bytes, r + rgb + 2 * k));
  }
  if (rgb) {
    // LAS colours are 16-bit; files whose writers stored 8-bit values never exceed 255.
    const int down = brightest > 255 ? 8 : 0;
    scan.rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < 3; ++k)
        scan.rgb[i][k] = static_cast<std::uint8_t>(
            at<std::uint16_t>(bytes, data_offset + i * record + rgb + 2 * k) >> down);
  }
  scan.width = n;
  scan.height = 1;
  if (n == 0) return fail(why, "the LAS file holds no point record");
  return true;
}

}  // namespace pcl_spinrec::io_detail
