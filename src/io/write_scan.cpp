// savePTX(), saveLAS(), saveAsciiCloud(): the scanner formats and ASCII clouds written from
// double-precision points, atomically (a temporary name beside the file, then rename).
#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "io_common.h"
#include "pcl_spinrec/mesh/scan_io.h"

namespace pcl_spinrec {
namespace {

void appendLine(std::string& out, const char* format, double a, double b, double c) {
  char line[160];
  std::snprintf(line, sizeof line, format, a, b, c);
  out += line;
}

template <typename T>
void put(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(&bytes[offset], &value, sizeof value);
}

}  // namespace

bool savePTX(const std::string& path, const std::vector<PtxScan>& scans, std::string* error) {
  auto refuse = [&](const std::string& problem) {
    if (error) *error = io_detail::errorMessage("savePTX", path, problem, "");
    return false;
  };
  if (scans.empty()) return refuse("no scan to write");
  std::string text;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const PtxScan& s = scans[k];
    const std::string name = "scan " + std::to_string(k);
    if (s.columns == 0 || s.rows == 0 || s.points.size() != s.columns * s.rows)
      return refuse(name + " has " + std::to_string(s.points.size()) + " points for " +
                    std::to_string(s.columns) + " x " + std::to_string(s.rows) + " directions");
    if (!s.intensity.empty() && s.intensity.size() != s.points.size())
      return refuse(name + " has " + std::to_string(s.intensity.size()) + " intensities for " +
                    std::to_string(s.points.size()) + " points");
    const Eigen::Matrix3d rotation = s.registration.topLeftCorner<3, 3>();
    const Eigen::Vector3d translation = s.registration.topRightCorner<3, 1>();
    if (!s.registration.allFinite() || !s.scanner.allFinite() ||
        !(rotation.transpose() * rotation).isIdentity(1e-9) || rotation.determinant() < 0.0 ||
        !s.registration.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
      return refuse(name + "'s registration is not a finite rigid transform");
    text += std::to_string(s.columns) + "\n" + std::to_string(s.rows) + "\n";
    appendLine(text, "%.7f %.7f %.7f\n", s.scanner.x(), s.scanner.y(), s.scanner.z());
    for (int a = 0; a < 3; ++a)  // the scanner's axes in the common frame
      appendLine(text, "%.9f %.9f %.9f\n", rotation(0, a), rotation(1, a), rotation(2, a));
    // Row-vector convention, as PTX has it: the rows are the rotated axes, then the translation.
    for (int a = 0; a < 3; ++a) {
      appendLine(text, "%.9f %.9f %.9f", rotation(0, a), rotation(1, a), rotation(2, a));
      text += " 0\n";
    }
    appendLine(text, "%.7f %.7f %.7f", translation.x(), translation.y(), translation.z());
    text += " 1\n";
    for (std::size_t j = 0; j < s.points.size(); ++j) {
      const std::size_t i = (j % s.rows) * s.columns + j / s.rows;  // column by column
      const double value = s.intensity.empty() ? 0.5 : static_cast<double>(s.intensity[i]);
      if (!s.points[i].allFinite()) {
        appendLine(text, "0 0 0 %.6f\n", value, 0.0, 0.0);
        continue;
      }
      const Eigen::Vector3d local = rotation.transpose() * (s.points[i] - translation);
      appendLine(text, "%.7f %.7f %.7f", local.x(), local.y(), local.z());
      appendLine(text, " %.6f\n", value, 0.0, 0.0);
    }
  }
  return io_detail::writeFileAtomically("savePTX", path, text, error);
}

bool saveLAS(const std::string& path, const std::vector<Eigen::Vector3d>& points, double scale,
             const std::vector<float>* intensity, std::string* error) {
  LasWriteOptions options;
  options.scale = scale;
  if (intensity) options.intensity = *intensity;
  return saveLAS(path, points, options, error);
}

bool saveLAS(const std::string& path, const std::vector<Eigen::Vector3d>& points,
             const LasWriteOptions& options, std::string* error) {
  auto refuse = [&](const std::string& problem) {
    if (error) *error = io_detail::errorMessage("saveLAS", path, problem, "");
    return false;
  };
  const double scale = options.scale;
  const std::vector<float>& intensity = options.intensity;
  if (!(scale > 0.0) || !std::isfinite(scale)) return refuse("the scale must be finite and > 0");
  if (!intensity.empty() && intensity.size() != points.size())
    return refuse(std::to_string(intensity.size()) + " intensities for " +
                  std::to_string(points.size()) + " points");
  for (const LasExtraField& f : options.extra) {
    if (f.name.empty() || f.name.size() > 32 || f.description.size() > 32)
      return refuse("extra field '" + f.name +
                    "': its name must have 1 to 32 characters and its description at most 32");
    if (f.values.size() != points.size())
      return refuse("extra field '" + f.name + "' has " + std::to_string(f.values.size()) +
                    " values for " + std::to_string(points.size()) + " points");
  }
  if (points.size() > std::numeric_limits<std::uint32_t>::max())
    return refuse("more points than LAS 1.2 counts (2^32 - 1)");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return refuse("point " + std::to_string(i) + " is not finite");
    if (!intensity.empty() && !(intensity[i] >= 0.f && intensity[i] <= 65535.f))
      return refuse("intensity " + std::to_string(intensity[i]) + " of point " + std::to_string(i) +
                    " is outside LAS's [0, 65535]");
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  if (points.empty()) lo = hi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d offset(std::floor(lo.x()), std::floor(lo.y()), std::floor(lo.z()));
  const double reach = (hi - offset).maxCoeff() / scale;
  if (!(reach < 2147483647.0))
    return refuse("the points span more than 2^31 steps of the scale " + std::to_string(scale) +
                  ": use a larger scale");
  // Header, then (with extra fields) one variable-length record: a 54-byte VLR header and a
  // 192-byte Extra Bytes descriptor per field.
  constexpr std::size_t kHeader = 227, kVlrHeader = 54, kDescriptor = 192, kRecord0 = 20;
  const std::size_t fields = options.extra.size();
  const std::size_t vlr = fields ? kVlrHeader + kDescriptor * fields : 0;
  const std::size_t data = kHeader + vlr, record = kRecord0 + 4 * fields;
  if (record > std::numeric_limits<std::uint16_t>::max() ||
      kDescriptor * fields > std::numeric_limits<std::uint16_t>::max())
    return refuse(std::to_string(fields) + " extra fields do not fit a LAS record");
  std::string bytes(data + record * points.size(), '\0');
  std::memcpy(&bytes[0], "LASF", 4);
  put<std::uint8_t>(bytes, 24, 1);
  put<std::uint8_t>(bytes, 25, 2);
  std::memcpy(&bytes[58], "pcl_spinrec", 11);  // generating software
  put<std::uint16_t>(bytes, 94, static_cast<std::uint16_t>(kHeader));
  put<std::uint32_t>(bytes, 96, static_cast<std::uint32_t>(data));
  put<std::uint32_t>(bytes, 100, fields ? 1u : 0u);  // number of variable-length records
  put<std::uint8_t>(bytes, 104, 0);
  put<std::uint16_t>(bytes, 105, static_cast<std::uint16_t>(record));
  put<std::uint32_t>(bytes, 107, static_cast<std::uint32_t>(points.size()));
  put<std::uint32_t>(bytes, 111, static_cast<std::uint32_t>(points.size()));  // all first returns
  for (int k = 0; k < 3; ++k) {
    const auto o = static_cast<std::size_t>(k);
    put<double>(bytes, 131 + 8 * o, scale);
    put<double>(bytes, 155 + 8 * o, offset(k));
    put<double>(bytes, 179 + 16 * o, hi(k));  // max x, max y, max z
    put<double>(bytes, 187 + 16 * o, lo(k));  // min x, min y, min z
  }
  if (fields) {
    std::memcpy(&bytes[kHeader + 2], "LASF_Spec", 9);  // user ID (after 2 reserved bytes)
    put<std::uint16_t>(bytes, kHeader + 18, 4);        // record ID 4: Extra Bytes
    put<std::uint16_t>(bytes, kHeader + 20, static_cast<std::uint16_t>(kDescriptor * fields));
    std::memcpy(&bytes[kHeader + 22], "extra point fields", 18);
    for (std::size_t f = 0; f < fields; ++f) {
      const std::size_t d = kHeader + kVlrHeader + kDescriptor * f;
      const LasExtraField& field = options.extra[f];
      put<std::uint8_t>(bytes, d + 2, 6);  // data type 6: signed 32-bit integer
      std::memcpy(&bytes[d + 4], field.name.data(), field.name.size());
      std::memcpy(&bytes[d + 160], field.description.data(), field.description.size());
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t r = data + i * record;
    for (int k = 0; k < 3; ++k)
      put<std::int32_t>(
          bytes, r + 4 * static_cast<std::size_t>(k),
          static_cast<std::int32_t>(std::llround((points[i](k) - offset(k)) / scale)));
    if (!intensity.empty())
      put<std::uint16_t>(bytes, r + 12, static_cast<std::uint16_t>(std::lround(intensity[i])));
    put<std::uint8_t>(bytes, r + 14, 0x09);  // return 1 of 1
    for (std::size_t f = 0; f < fields; ++f)
      put<std::int32_t>(bytes, r + kRecord0 + 4 * f, options.extra[f].values[i]);
  }
  return io_detail::writeFileAtomically("saveLAS", path, bytes, error);
}

namespace {

/// The shortest decimal text that reads back to the same value (std::to_chars).
template <typename T>
void appendNumber(std::string& out, T value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  out.append(text, result.ptr);
}

}  // namespace

bool saveAsciiCloud(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const AsciiCloudFields& fields, std::string* error) {
  auto refuse = [&](const std::string& problem) {
    if (error) *error = io_detail::errorMessage("saveAsciiCloud", path, problem, "");
    return false;
  };
  const std::string format = io_detail::lowerExtension(path);
  if (format != "xyz" && format != "pts" && format != "txt")
    return refuse("unknown extension '" + format + "' (expected .xyz, .pts or .txt)");
  auto count = [&](std::size_t n, const char* what) {
    return n == 0 || n == points.size() ? std::string()
                                        : std::to_string(n) + " " + what + " for " +
                                              std::to_string(points.size()) + " points";
  };
  for (const std::string& problem :
       {count(fields.intensity.size(), "intensities"), count(fields.rgb.size(), "colours"),
        count(fields.normals.size(), "normals")})
    if (!problem.empty()) return refuse(problem);
  const bool intensity = !fields.intensity.empty() || !fields.rgb.empty();
  std::string text;
  if (format == "pts") text = std::to_string(points.size()) + "\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return refuse("point " + std::to_string(i) + " is not finite");
    for (int k = 0; k < 3; ++k) {
      if (k) text += ' ';
      appendNumber(text, points[i](k));
    }
    if (intensity) {
      text += ' ';
      appendNumber(text, fields.intensity.empty() ? 0.f : fields.intensity[i]);
    }
    if (!fields.rgb.empty())
      for (const std::uint8_t c : fields.rgb[i]) text += ' ' + std::to_string(c);
    if (!fields.normals.empty()) {
      if (!fields.normals[i].allFinite())
        return refuse("the normal of point " + std::to_string(i) + " is not finite");
      for (int k = 0; k < 3; ++k) {
        text += ' ';
        appendNumber(text, fields.normals[i](k));
      }
    }
    text += '\n';
  }
  return io_detail::writeFileAtomically("saveAsciiCloud", path, text, error);
}

}  // namespace pcl_spinrec
