#include "io_common.h"

#include <fcntl.h>
#include <unistd.h>

#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "mesh_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {

bool readFileBytes(const std::string& path, std::string& bytes, std::string* why) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return fail(why, "the file does not exist");
  if (std::filesystem::is_directory(status)) return fail(why, "this is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(why, "the file cannot be opened (permissions?)");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return fail(why, "reading the file failed");
  bytes = buffer.str();
  return true;
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

namespace {

// PCL's PCDReader keeps reading header lines after DATA while they look like header lines
// (keywords matched by prefix), even in a binary body; a body that starts like that sends it
// into the binary data as text (a 100 TB string request, found by
// fuzz_mesh_load). It skips comment lines there as in the header, so a body line starting with
// '#' hides the next one (a COUNT of 15555 read from a binary body, found by fuzz_cloud_load).
// Returns the keyword such a body starts with, or an empty view.
std::string_view headerLikeBodyStart(std::string_view body) {
  static constexpr std::string_view kKeywords[] = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                                   "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                                   "VIEWPOINT", "POINTS", "DATA"};
  LineReader lines(body);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.next(line) && lines.lineNumber() <= 64) {
    splitTokens(line, tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    for (std::string_view key : kKeywords)
      if (tok[0].substr(0, key.size()) == key) return key;
    return {};
  }
  return {};
}

}  // namespace

namespace {

constexpr long long kMaxPcdCount = 1LL << 20;   // values of one field (PCL's largest: 1980)
constexpr long long kMaxPcdPoints = 1LL << 40;  // WIDTH, HEIGHT, POINTS

/// What the PCD header lines before DATA said.
struct PcdHeader {
  std::size_t num_fields = 0, num_sizes = 0, num_types = 0, num_counts = 0;
  long long width = -1, height = 1, points = -1;
  std::vector<long long> sizes, counts;
};

/// Reads one header line other than DATA (`tok[0]` is its keyword) into `h`.
bool readPcdHeaderLine(const std::vector<std::string_view>& tok, const std::string& where,
                       PcdHeader& h, std::string* why) {
  const std::string_view key = tok[0];
  const std::size_t n = tok.size() - 1;
  if (key == "VERSION" || key == "VIEWPOINT") return true;
  if (key == "FIELDS") {
    h.num_fields = n;
  } else if (key == "SIZE" || key == "COUNT") {
    auto& list = key == "SIZE" ? h.sizes : h.counts;
    list.clear();
    for (std::size_t i = 1; i < tok.size(); ++i) {
      long long v = 0;
      if (!parseInt(tok[i], v) || v < 1 || (key == "SIZE" && v > 8) ||
          (key == "COUNT" && v > kMaxPcdCount))
        return fail(why, where + ": bad " + std::string(key) + " value " + quoteToken(tok[i]) +
                             (key == "SIZE" ? " (1 to 8)" : " (1 to 1048576)"));
      list.push_back(v);
    }
    (key == "SIZE" ? h.num_sizes : h.num_counts) = n;
  } else if (key == "TYPE") {
    for (std::size_t i = 1; i < tok.size(); ++i)
      if (tok[i] != "F" && tok[i] != "I" && tok[i] != "U")
        return fail(why, where + ": TYPE must be F, I or U, got " + quoteToken(tok[i]));
    h.num_types = n;
  } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
    long long v = 0;
    if (n != 1 || !parseInt(tok[1], v) || v < 0 || v > kMaxPcdPoints)
      return fail(why, where + ": " + std::string(key) +
                           " needs one integer from 0 to 2^40 (1099511627776)");
    (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
  } else {
    return fail(why,
                where + ": unknown PCD header keyword " + quoteToken(key) + " (not a PCD file?)");
  }
  return true;
}

/// The lists agree in length and WIDTH x HEIGHT = POINTS; sets the values and bytes per point.
bool checkPcdLayout(const PcdHeader& h, std::size_t& values, std::size_t& point_bytes,
                    std::string* why) {
  if (h.num_fields == 0 || h.num_sizes != h.num_fields || h.num_types != h.num_fields ||
      (h.num_counts != 0 && h.num_counts != h.num_fields))
    return fail(why, "the PCD header's FIELDS, SIZE, TYPE and COUNT lists differ in length");
  if (h.width < 0 || h.points < 0) return fail(why, "the PCD header lacks WIDTH or POINTS");
  // Each of WIDTH, HEIGHT, POINTS is at most 2^40: the product is compared without overflow.
  if ((h.height > 0 && h.width > h.points / h.height) || h.width * h.height != h.points)
    return fail(why, "the PCD header says WIDTH x HEIGHT = " + std::to_string(h.width) + " x " +
                         std::to_string(h.height) + " but POINTS = " + std::to_string(h.points));
  values = point_bytes = 0;  // per point; SIZE <= 8, COUNT <= 2^20 and <= 64 lines of fields
  for (std::size_t i = 0; i < h.sizes.size(); ++i) {
    const auto count = static_cast<std::size_t>(h.counts.empty() ? 1 : h.counts[i]);
    values += count;
    point_bytes += static_cast<std::size_t>(h.sizes[i]) * count;
  }
  const auto num_points = static_cast<std::size_t>(h.points);
  if (point_bytes > 0 && num_points > std::numeric_limits<std::size_t>::max() / point_bytes)
    return fail(why, "the PCD header describes " + std::to_string(h.points) + " points of " +
                         std::to_string(point_bytes) + " bytes: more than 2^64 bytes");
  return true;
}

/// The compressed body's two little-endian uint32 (compressed and uncompressed size) agree
/// with the header and the bytes present.
bool checkCompressedPcdBody(std::string_view rest, std::size_t num_points, std::size_t need,
                            std::string* why) {
  const std::size_t body = rest.size();
  if (body < 8) return fail(why, "the compressed PCD body is missing (truncated?)");
  const auto* b = reinterpret_cast<const unsigned char*>(rest.data());
  auto u32 = [](const unsigned char* q) {
    return static_cast<std::size_t>(q[0]) | (static_cast<std::size_t>(q[1]) << 8) |
           (static_cast<std::size_t>(q[2]) << 16) | (static_cast<std::size_t>(q[3]) << 24);
  };
  const std::size_t compressed = u32(b), uncompressed = u32(b + 4);
  if (uncompressed != need)
    return fail(why, "the compressed PCD body says it unpacks to " + std::to_string(uncompressed) +
                         " bytes but " + std::to_string(num_points) + " points need " +
                         std::to_string(need) + " (corrupt file)");
  if (body - 8 < compressed)
    return fail(why, "the compressed PCD body has " + std::to_string(body - 8) +
                         " bytes but its size field says " + std::to_string(compressed) +
                         " (truncated?)");
  return true;
}

/// The DATA line `tok` and the body after it (`rest`) against the header `h`.
bool checkPcdData(const std::vector<std::string_view>& tok, const std::string& where,
                  const PcdHeader& h, std::string_view rest, std::string* why) {
  if (tok.size() != 2 || (tok[1] != "ascii" && tok[1] != "binary" && tok[1] != "binary_compressed"))
    return fail(why, where + ": DATA must be ascii, binary or binary_compressed");
  std::size_t values = 0, point_bytes = 0;
  if (!checkPcdLayout(h, values, point_bytes, why)) return false;
  const std::string_view odd_start = headerLikeBodyStart(rest);
  if (!odd_start.empty())
    return fail(why, "the PCD body after the DATA line starts like a header line (" +
                         quoteToken(odd_start) + "): corrupt file");
  const std::size_t body = rest.size();
  const auto num_points = static_cast<std::size_t>(h.points);
  const std::string points = std::to_string(h.points);
  // ASCII: every value takes at least one byte, so a body shorter than that is truncated
  // (and PCL's reader would first allocate the whole cloud the header announces).
  if (tok[1] == "ascii" && values > 0 && num_points > body / values)
    return fail(why, "the ASCII PCD body has " + std::to_string(body) + " bytes, too few for " +
                         points + " points of " + std::to_string(values) + " values (truncated?)");
  if (tok[1] == "binary" && body < num_points * point_bytes)
    return fail(why, "the binary PCD body has " + std::to_string(body) + " bytes but " + points +
                         " points need " + std::to_string(num_points * point_bytes) +
                         " (truncated?)");
  // PCL's reader allocates the body's uncompressed size even for 0 points (1.8 GB for a header
  // of POINTS 0, found by fuzz_cloud_load): a body that is there is checked.
  if (tok[1] == "binary_compressed" && (num_points > 0 || !rest.empty()))
    return checkCompressedPcdBody(rest, num_points, num_points * point_bytes, why);
  return true;
}

}  // namespace

bool checkPcdHeader(std::string_view bytes, std::string* why) {
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<std::string_view> seen;
  PcdHeader header;
  while (lines.next(line)) {
    if (lines.lineNumber() > 64) break;
    if (!looksLikeText(line)) return fail(why, "binary data in the PCD header (not a PCD file?)");
    splitTokens(line, tok);
    // PCL's reader stops at a line of only blanks (spaces, tabs, a CR): silently 0 points after
    // it, and a SEGV when it is the first line (found by fuzz_cloud_load). An empty line is fine;
    // one of a lone CR (which LineReader strips) is not (a SEGV, found by fuzz_cloud_load).
    const std::size_t end = static_cast<std::size_t>(line.data() - bytes.data()) + line.size();
    const bool lone_cr = line.empty() && end < bytes.size() && bytes[end] == '\r';
    if (tok.empty() && (!line.empty() || lone_cr))
      return fail(why, "PCD header line " + std::to_string(lines.lineNumber()) +
                           " holds only blanks, which PCL's PCD reader cannot parse");
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = "PCD header line " + std::to_string(lines.lineNumber());
    // PCL's reader lets a repeated line override the first one (FIELDS twice with different
    // lengths sent it into a std::length_error, found by fuzz_cloud_load): a header names each
    // keyword once.
    if (std::find(seen.begin(), seen.end(), tok[0]) != seen.end())
      return fail(why,
                  where + ": the PCD header repeats " + quoteToken(tok[0]) + " (corrupt file)");
    seen.push_back(tok[0]);
    if (tok[0] == "DATA") return checkPcdData(tok, where, header, lines.rest(), why);
    if (!readPcdHeaderLine(tok, where, header, why)) return false;
  }
  return fail(why, "no DATA line in the PCD header (truncated or not a PCD file)");
}

bool readPcd(const std::string& path, std::string_view bytes, pcl::PCLPointCloud2& blob,
             Eigen::Vector3f& viewpoint, std::string* why) {
  if (!checkPcdHeader(bytes, why)) return false;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  pcl::PCDReader reader;
  // Whatever our header check lets through, an exception out of PCL's reader (std::length_error,
  // std::bad_alloc, ...) is a corrupt file to the caller, never a terminate().
  try {
    if (reader.read(path, blob, origin, orientation, version) < 0)
      return fail(why, "PCL's PCD reader rejected the body (truncated or corrupt data)");
  } catch (const std::exception& e) {
    return fail(why, std::string("PCL's PCD reader failed (") + e.what() + "): corrupt file");
  }
  viewpoint = origin.head<3>();
  return true;
}

namespace {

/// Closes a POSIX file descriptor at scope exit.
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

/// Reads exactly `n` bytes at `offset`; false on an error or a short read.
bool readAt(int fd, char* out, std::size_t n, std::size_t offset) {
  while (n > 0) {
    const ssize_t got = ::pread(fd, out, n, static_cast<off_t>(offset));
    if (got <= 0) return false;
    out += got;
    n -= static_cast<std::size_t>(got);
    offset += static_cast<std::size_t>(got);
  }
  return true;
}

}  // namespace

bool readPcdGridWindow(const std::string& path, const std::optional<GridWindow>& window,
                       pcl::PointCloud<pcl::PointXYZ>& grid, Eigen::Vector3f& viewpoint,
                       std::size_t& width, std::size_t& height, std::string* why) {
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return fail(why, "the file cannot be read (" + ec.message() + ")");
  FileDescriptor file;
  file.fd = ::open(path.c_str(), O_RDONLY);
  if (file.fd < 0) return fail(why, "the file cannot be opened (permissions?)");
  // The header: at most 64 lines, read from the first 64 KiB.
  std::string head(std::min<std::size_t>(file_bytes, 1 << 16), '\0');
  if (!readAt(file.fd, head.data(), head.size(), 0)) return fail(why, "reading the file failed");
  LineReader lines(head);
  std::string_view line;
  std::vector<std::string_view> tok;
  PcdHeader header;
  std::vector<std::string> names, types;
  viewpoint.setZero();
  std::size_t body = 0;
  bool data = false;
  while (!data && lines.next(line) && lines.lineNumber() <= 64) {
    splitTokens(line, tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = "PCD header line " + std::to_string(lines.lineNumber());
    if (tok[0] == "DATA") {
      if (tok.size() != 2 || tok[1] != "binary")
        return fail(why, where +
                             ": a block of the grid is read from PCD files with DATA binary "
                             "only, this one has DATA " +
                             (tok.size() > 1 ? std::string(tok[1]) : std::string("(none)")) +
                             " (convert it, e.g. with pcl_convert_pcd_ascii_binary, or read it "
                             "whole)");
      body = head.size() - lines.rest().size();
      data = true;
      break;
    }
    if (!readPcdHeaderLine(tok, where, header, why)) return false;
    if (tok[0] == "FIELDS") names.assign(tok.begin() + 1, tok.end());
    if (tok[0] == "TYPE") types.assign(tok.begin() + 1, tok.end());
    if (tok[0] == "VIEWPOINT") {
      double v[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k)
        if (tok.size() < 4 || !parseDouble(tok[static_cast<std::size_t>(k) + 1], v[k]) ||
            !std::isfinite(v[k]))
          return fail(why, where + ": VIEWPOINT needs seven numbers (tx ty tz qw qx qy qz)");
      viewpoint = Eigen::Vector3d(v[0], v[1], v[2]).cast<float>();
    }
  }
  if (!data) return fail(why, "no DATA line in the first 64 lines of the PCD header");
  std::size_t values = 0, point_bytes = 0;
  if (!checkPcdLayout(header, values, point_bytes, why)) return false;
  width = static_cast<std::size_t>(header.width);
  height = static_cast<std::size_t>(header.height);
  if (height < 2) return fail(why, "the PCD cloud is not organized (HEIGHT 1): it has no grid");
  const auto points = static_cast<std::size_t>(header.points);
  if (file_bytes < body || (file_bytes - body) / point_bytes < points)
    return fail(why, "the binary PCD body has " + std::to_string(file_bytes - body) +
                         " bytes but " + std::to_string(points) + " points need " +
                         std::to_string(points * point_bytes) + " (truncated?)");
  // The byte offset and size of x, y and z in a point.
  std::size_t offset[3] = {0, 0, 0}, size[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const std::string axis(1, static_cast<char>('x' + k));
    std::size_t at = 0;
    bool found = false;
    for (std::size_t f = 0; f < names.size() && !found; ++f) {
      const auto bytes = static_cast<std::size_t>(header.sizes[f]);
      const auto count =
          header.counts.empty() ? std::size_t{1} : static_cast<std::size_t>(header.counts[f]);
      if (names[f] == axis) {
        if (types[f] != "F" || (bytes != 4 && bytes != 8) || count != 1)
          return fail(why, "the PCD field " + axis + " must be one float (TYPE F, SIZE 4 or 8)");
        offset[k] = at;
        size[k] = bytes;
        found = true;
      }
      at += bytes * count;
    }
    if (!found) return fail(why, "the PCD file has no field " + axis);
  }
  const GridWindow w = window.value_or(GridWindow{0, height, 0, width});
  const std::size_t row = w.row, rows = w.rows, col = w.col, cols = w.cols;
  if (rows == 0 || cols == 0 || row > height || rows > height - row || col > width ||
      cols > width - col)
    return fail(why, "the block of rows " + std::to_string(row) + " to " +
                         std::to_string(row + rows) + " and columns " + std::to_string(col) +
                         " to " + std::to_string(col + cols) + " is not inside the " +
                         std::to_string(width) + " x " + std::to_string(height) + " grid");
  if (rows > std::numeric_limits<std::uint32_t>::max() ||
      cols > std::numeric_limits<std::uint32_t>::max())
    return fail(why, "the block has more than 2^32 rows or columns");
  grid = pcl::PointCloud<pcl::PointXYZ>(static_cast<std::uint32_t>(cols),
                                        static_cast<std::uint32_t>(rows));
  std::vector<char> buffer(cols * point_bytes);
  for (std::size_t r = 0; r < rows; ++r) {
    if (!readAt(file.fd, buffer.data(), buffer.size(),
                body + ((row + r) * width + col) * point_bytes))
      return fail(why, "reading row " + std::to_string(row + r) + " failed");
    for (std::size_t c = 0; c < cols; ++c) {
      const char* q = buffer.data() + c * point_bytes;
      float xyz[3];
      for (int k = 0; k < 3; ++k) {
        if (size[k] == 4) {
          std::memcpy(&xyz[k], q + offset[k], 4);
        } else {
          double v;
          std::memcpy(&v, q + offset[k], 8);
          xyz[k] = static_cast<float>(v);
        }
      }
      grid.at(static_cast<int>(c), static_cast<int>(r)).getVector3fMap() << xyz[0], xyz[1], xyz[2];
    }
  }
  return true;
}

std::string errorMessage(const char* function, const std::string& path, const std::string& problem,
                         const char* hint) {
  std::string message = std::string("pcl_spinrec::") + function + ": '" + path + "': " + problem;
  if (hint && *hint) message += ". " + std::string(hint);
  return message;
}

bool writeFileAtomically(const char* function, const std::string& path, const std::string& bytes,
                         std::string* error) {
  const std::string temp = path + ".tmp" + std::to_string(::getpid());
  auto failWith = [&](const std::string& problem) {
    std::remove(temp.c_str());
    if (error) *error = errorMessage(function, path, problem, "");
    return false;
  };
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return failWith("cannot create '" + temp + "' (does the folder exist? permissions?)");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return failWith("writing failed (disk full?)");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0)
    return failWith("cannot rename '" + temp + "' to the final name");
  return true;
}

}  // namespace pcl_spinrec::io_detail
