// savePTX(), saveLAS(): the scanner formats written from double-precision points, atomically
// (a temporary name beside the file, then rename).
#include <Eigen/Geometry>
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
  auto refuse = [&](const std::string& problem) {
    if (error) *error = io_detail::errorMessage("saveLAS", path, problem, "");
    return false;
  };
  if (!(scale > 0.0) || !std::isfinite(scale)) return refuse("the scale must be finite and > 0");
  if (intensity && intensity->size() != points.size())
    return refuse(std::to_string(intensity->size()) + " intensities for " +
                  std::to_string(points.size()) + " points");
  if (points.size() > std::numeric_limits<std::uint32_t>::max())
    return refuse("more points than LAS 1.2 counts (2^32 - 1)");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return refuse("point " + std::to_string(i) + " is not finite");
    if (intensity && !((*intensity)[i] >= 0.f && (*intensity)[i] <= 65535.f))
      return refuse("intensity " + std::to_string((*intensity)[i]) + " of point " +
                    std::to_string(i) + " is outside LAS's [0, 65535]");
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  if (points.empty()) lo = hi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d offset(std::floor(lo.x()), std::floor(lo.y()), std::floor(lo.z()));
  const double reach = (hi - offset).maxCoeff() / scale;
  if (!(reach < 2147483647.0))
    return refuse("the points span more than 2^31 steps of the scale " + std::to_string(scale) +
                  ": use a larger scale");
  constexpr std::size_t kHeader = 227, kRecord = 20;
  std::string bytes(kHeader + kRecord * points.size(), '\0');
  std::memcpy(&bytes[0], "LASF", 4);
  put<std::uint8_t>(bytes, 24, 1);
  put<std::uint8_t>(bytes, 25, 2);
  std::memcpy(&bytes[58], "pcl_spinrec", 11);  // generating software
  put<std::uint16_t>(bytes, 94, static_cast<std::uint16_t>(kHeader));
  put<std::uint32_t>(bytes, 96, static_cast<std::uint32_t>(kHeader));
  put<std::uint8_t>(bytes, 104, 0);
  put<std::uint16_t>(bytes, 105, static_cast<std::uint16_t>(kRecord));
  put<std::uint32_t>(bytes, 107, static_cast<std::uint32_t>(points.size()));
  put<std::uint32_t>(bytes, 111, static_cast<std::uint32_t>(points.size()));  // all first returns
  for (int k = 0; k < 3; ++k) {
    const auto o = static_cast<std::size_t>(k);
    put<double>(bytes, 131 + 8 * o, scale);
    put<double>(bytes, 155 + 8 * o, offset(k));
    put<double>(bytes, 179 + 16 * o, hi(k));  // max x, max y, max z
    put<double>(bytes, 187 + 16 * o, lo(k));  // min x, min y, min z
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t r = kHeader + i * kRecord;
    for (int k = 0; k < 3; ++k)
      put<std::int32_t>(
          bytes, r + 4 * static_cast<std::size_t>(k),
          static_cast<std::int32_t>(std::llround((points[i](k) - offset(k)) / scale)));
    if (intensity)
      put<std::uint16_t>(bytes, r + 12, static_cast<std::uint16_t>(std::lround((*intensity)[i])));
    put<std::uint8_t>(bytes, r + 14, 0x09);  // return 1 of 1
  }
  return io_detail::writeFileAtomically("saveLAS", path, bytes, error);
}

}  // namespace pcl_spinrec
