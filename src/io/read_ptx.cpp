// readPtx(): Leica PTX scans (ASCII grids with the scanner pose), and chooseShift().
#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh_readers.h"
#include "scan_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {
namespace {

/// A PTX grid larger than this many points is refused (2^31: the grid's indices are int).
constexpr double kMaxPtxPoints = 2147483647.0;

/// The next line that is not blank, split into tokens; false at the end of the text.
bool nextLine(LineReader& lines, std::vector<std::string_view>& tokens) {
  std::string_view line;
  while (lines.next(line)) {
    splitTokens(line, tokens);
    if (!tokens.empty()) return true;
  }
  return false;
}

/// `count` numbers on the next line, as `what` (for the message).
bool readNumbers(LineReader& lines, std::vector<std::string_view>& tokens, std::size_t count,
                 const char* what, double* out, std::string* why) {
  if (!nextLine(lines, tokens))
    return fail(why, std::string("the file ends where the header's ") + what + " should be");
  if (tokens.size() != count)
    return fail(why, "line " + std::to_string(lines.lineNumber()) + ": the header's " + what +
                         " should be " + std::to_string(count) + " numbers, found " +
                         std::to_string(tokens.size()));
  for (std::size_t i = 0; i < count; ++i)
    if (!parseDouble(tokens[i], out[i]) || !std::isfinite(out[i]))
      return fail(why, "line " + std::to_string(lines.lineNumber()) + ": " + quoteToken(tokens[i]) +
                           " in the header's " + what + " is not a finite number");
  return true;
}

}  // namespace

bool readPtx(std::string_view bytes, std::vector<ScanData>& scans, std::string* why) {
  scans.clear();
  if (!looksLikeText(bytes)) return fail(why, "not a text file (PTX is ASCII)");
  LineReader lines(bytes);
  std::vector<std::string_view> tokens;
  while (nextLine(lines, tokens)) {
    const std::size_t header_line = lines.lineNumber();
    const std::string scan_name = "scan " + std::to_string(scans.size() + 1);
    long long columns = 0, rows = 0;
    if (tokens.size() != 1 || !parseInt(tokens[0], columns) || columns <= 0)
      return fail(why, "line " + std::to_string(header_line) + ": " + scan_name +
                           " should start with its column count (one positive integer)");
    if (!nextLine(lines, tokens) || tokens.size() != 1 || !parseInt(tokens[0], rows) || rows <= 0)
      return fail(why, "line " + std::to_string(lines.lineNumber()) + ": " + scan_name +
                           "'s row count (one positive integer) expected after its column count");
    if (static_cast<double>(columns) * static_cast<double>(rows) > kMaxPtxPoints)
      return fail(why, scan_name + " declares " + std::to_string(columns) + " x " +
                           std::to_string(rows) + " points, more than 2^31");
    double position[3], axes[9], matrix[16];
    if (!readNumbers(lines, tokens, 3, "scanner position", position, why)) return false;
    for (int a = 0; a < 3; ++a)
      if (!readNumbers(lines, tokens, 3, "scanner axis", axes + 3 * a, why)) return false;
    for (int r = 0; r < 4; ++r)
      if (!readNumbers(lines, tokens, 4, "registration matrix row", matrix + 4 * r, why))
        return false;
    // Row-vector convention: p' = [x y z 1] M, the translation in the last row.
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) rotation(j, i) = matrix[4 * i + j];
      translation(i) = matrix[12 + i];
    }
    const std::size_t n = static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows);
    // Each point line has at least 3 numbers of at least 2 bytes ("0 "): no more points than
    // the bytes left allow, before reserving.
    if (static_cast<double>(n) * 6.0 > static_cast<double>(lines.rest().size()) + 6.0)
      return fail(why, scan_name + " declares " + std::to_string(n) + " points, but only " +
                           std::to_string(lines.rest().size()) + " bytes follow its header");
    ScanData scan;
    scan.width = static_cast<std::size_t>(columns);
    scan.height = static_cast<std::size_t>(rows);
    scan.scanner = Eigen::Vector3d(position[0], position[1], position[2]);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    scan.points.assign(n, Eigen::Vector3d::Constant(nan));
    std::size_t columns_per_line = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // The file lists column by column; the grid is row-major (row r, column c at r * columns
      // + c), as PCL's organized clouds.
      const std::size_t at = (i % scan.height) * scan.width + i / scan.height;
      if (!nextLine(lines, tokens))
        return fail(why, "the file ends after " + std::to_string(i) + " of " + scan_name + "'s " +
                             std::to_string(n) + " points (line " +
                             std::to_string(lines.lineNumber()) + ")");
      if (i == 0) {
        columns_per_line = tokens.size();
        if (columns_per_line != 3 && columns_per_line != 4 && columns_per_line != 7)
          return fail(why, "line " + std::to_string(lines.lineNumber()) + ": a PTX point is " +
                               "x y z, x y z intensity or x y z intensity r g b; found " +
                               std::to_string(columns_per_line) + " values");
        if (columns_per_line >= 4) scan.intensity.assign(n, 0.f);
        if (columns_per_line == 7) scan.rgb.assign(n, {});
      } else if (tokens.size() != columns_per_line) {
        return fail(why, "line " + std::to_string(lines.lineNumber()) + ": " +
                             std::to_string(tokens.size()) + " values, the points before it " +
                             std::to_string(columns_per_line));
      }
      double v[7];
      for (std::size_t k = 0; k < columns_per_line; ++k)
        if (!parseDouble(tokens[k], v[k]))
          return fail(why, "line " + std::to_string(lines.lineNumber()) + ": " +
                               quoteToken(tokens[k]) + " is not a number");
      const Eigen::Vector3d local(v[0], v[1], v[2]);
      const bool no_return = local.isZero(0.0) || !local.allFinite();
      if (!no_return) scan.points[at] = rotation * local + translation;
      if (columns_per_line >= 4) scan.intensity[at] = static_cast<float>(v[3]);
      if (columns_per_line == 7) {
        std::array<std::uint8_t, 3> c{};
        for (int k = 0; k < 3; ++k) {
          if (!(v[4 + k] >= 0.0 && v[4 + k] <= 255.0))
            return fail(why, "line " + std::to_string(lines.lineNumber()) +
                                 ": a colour value must lie in [0, 255], found " +
                                 quoteToken(tokens[static_cast<std::size_t>(4 + k)]));
          c[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(v[4 + k]));
        }
        scan.rgb[at] = c;
      }
    }
    scans.push_back(std::move(scan));
  }
  if (scans.empty())
    return fail(why, "no scan in the file (a PTX scan starts with its column count)");
  return true;
}

bool readScanFile(const std::string& format, std::string_view bytes, int scan,
                  std::vector<ScanData>& scans, std::string* why) {
  scans.clear();
  if (format == "las") {
    scans.emplace_back();
    if (!readLas(bytes, scans[0], why)) return false;
  } else if (format == "e57") {
    if (!readE57(bytes, scans, why)) return false;
  } else if (!readPtx(bytes, scans, why)) {
    return false;
  }
  if (scan >= 0) {
    if (static_cast<std::size_t>(scan) >= scans.size())
      return fail(why, "scan " + std::to_string(scan) + " asked for, but the file holds " +
                           std::to_string(scans.size()) + " scan(s) (numbered from 0)");
    ScanData chosen = std::move(scans[static_cast<std::size_t>(scan)]);
    scans.clear();
    scans.push_back(std::move(chosen));
  }
  // An E57 scan may declare recordCount 0 (found by fuzz_e57_load): nothing to load is an error,
  // as for the other formats.
  std::size_t points = 0;
  for (const ScanData& s : scans) points += s.points.size();
  if (points == 0)
    return fail(why, scan >= 0 ? "scan " + std::to_string(scan) + " holds no point"
                               : std::string("the file's scans hold no point"));
  return true;
}

Eigen::Vector3d chooseShift(const std::vector<ScanData>& scans,
                            const std::optional<Eigen::Vector3d>& given) {
  if (given) return *given;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  double largest = 0.0;
  for (const ScanData& s : scans)
    for (const Eigen::Vector3d& p : s.points) {
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      largest = std::max(largest, p.cwiseAbs().maxCoeff());
    }
  if (!(largest > kAutoShiftAbove)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d centre = 0.5 * lo + 0.5 * hi;  // (lo + hi overflows near 1e308)
  return Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), std::round(centre.z()));
}

}  // namespace pcl_spinrec::io_detail
