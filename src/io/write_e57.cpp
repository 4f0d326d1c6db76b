// saveE57(): scans as an E57 1.0 file (ASTM E2807) that readE57() and other E57 readers take:
// one compressed-vector section per scan (bit-packed, the standard's default codec), the XML
// section after them, every 1024-byte page closed by its CRC-32C.
#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "e57_format.h"
#include "io_common.h"
#include "pcl_spinrec/mesh/scan_io.h"

namespace pcl_spinrec {
namespace {

namespace e57 = io_detail::e57;

std::string number(double v) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, v);
  return error == std::errc() ? std::string(text, end) : std::string("0");
}

template <typename T>
void put(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(&bytes[offset], &value, sizeof value);
}

/// One bytestream of the record: `bits` per value, appended LSB first across the packets.
struct Stream {
  explicit Stream(unsigned bits_per_value) : bits(bits_per_value) {}
  unsigned bits;
  e57::Bits pending = 0;
  unsigned pending_bits = 0;
  std::string bytes;  ///< this packet's whole bytes

  void add(std::uint64_t value) {
    pending |= static_cast<e57::Bits>(value) << pending_bits;
    pending_bits += bits;
    while (pending_bits >= 8) {
      bytes.push_back(static_cast<char>(static_cast<unsigned char>(pending & 0xFF)));
      pending >>= 8;
      pending_bits -= 8;
    }
  }
  void flush() {
    if (pending_bits > 0) bytes.push_back(static_cast<char>(static_cast<unsigned char>(pending)));
    pending = 0;
    pending_bits = 0;
  }
};

unsigned bitsFor(std::uint64_t range) {
  unsigned bits = 0;
  while (bits < 64 && (range >> bits) != 0) ++bits;
  return bits;
}

std::uint64_t bitsOf(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

std::uint64_t bitsOf(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

// A GUID-shaped name derived from the bytes it names (the file stays the same for the same
// input, as a seeded run's outputs must).
std::string guidOf(const std::string& salt, std::size_t index) {
  std::uint64_t h = 1469598103934665603ull ^ index;
  for (const char ch : salt) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  char text[48];
  std::snprintf(text, sizeof text, "{%08X-%04X-%04X-%04X-%012llX}", static_cast<unsigned>(h >> 32),
                static_cast<unsigned>((h >> 16) & 0xFFFF), static_cast<unsigned>(h & 0xFFFF),
                static_cast<unsigned>(index & 0xFFFF),
                static_cast<unsigned long long>(h & 0xFFFFFFFFFFFFull));
  return text;
}

std::string cdata(std::string text) {
  for (std::size_t at; (at = text.find("]]>")) != std::string::npos;) text.replace(at, 3, "]] >");
  return "<![CDATA[" + text + "]]>";
}

}  // namespace

bool saveE57(const std::string& path, const std::vector<E57Scan>& scans,
             const E57WriteOptions& options, std::string* error) {
  auto refuse = [&](const std::string& problem) {
    if (error) *error = io_detail::errorMessage("saveE57", path, problem, "");
    return false;
  };
  if (scans.empty()) return refuse("no scan to write");
  const double step = options.scaled_integer_step;
  if (!(step >= 0.0) || !std::isfinite(step))
    return refuse(
        "E57WriteOptions::scaled_integer_step must be 0 (double coordinates) or a "
        "positive step in input units (got " +
        number(step) + ")");

  std::string logical(e57::kHeaderSize, '\0');
  std::string xml_scans;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const E57Scan& s = scans[k];
    const std::string which = "scan " + std::to_string(k);
    const bool organized = s.rows > 0 || s.columns > 0;
    if (organized && s.rows * s.columns != s.points.size())
      return refuse(which + ": " + std::to_string(s.points.size()) + " points for a grid of " +
                    std::to_string(s.rows) + " rows x " + std::to_string(s.columns) + " columns");
    if (!s.intensity.empty() && s.intensity.size() != s.points.size())
      return refuse(which + ": " + std::to_string(s.intensity.size()) + " intensities for " +
                    std::to_string(s.points.size()) + " points");
    const Eigen::Matrix3d r = s.pose.topLeftCorner<3, 3>();
    if (!s.pose.allFinite() || !(r.transpose() * r).isIdentity(1e-6) || !(r.determinant() > 0) ||
        !s.pose.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
      return refuse(which + ": the pose is not a rigid transform (a rotation and a translation)");
    const Eigen::Isometry3d pose(s.pose);
    const Eigen::Isometry3d to_local = pose.inverse();

    // Coordinates in the scanner's frame, and the integer range they need.
    std::vector<Eigen::Vector3d> local(s.points.size());
    std::vector<std::array<std::int64_t, 3>> raw(step > 0.0 ? s.points.size() : 0);
    std::int64_t lo = 0, hi = 0;
    bool any = false;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (!s.points[i].allFinite()) continue;
      local[i] = to_local * s.points[i];
      if (step > 0.0)
        for (int a = 0; a < 3; ++a) {
          const double q = std::round(local[i][a] / step);
          if (!(std::abs(q) < 4.0e18))
            return refuse(which + ": coordinate " + number(local[i][a]) +
                          " does not fit a 64-bit integer at step " + number(step));
          raw[i][a] = static_cast<std::int64_t>(q);
          lo = any ? std::min(lo, raw[i][a]) : raw[i][a];
          hi = any ? std::max(hi, raw[i][a]) : raw[i][a];
          any = true;
        }
    }
    float i_lo = 0.f, i_hi = 0.f;
    for (std::size_t i = 0; i < s.intensity.size(); ++i) {
      if (!std::isfinite(s.intensity[i]))
        return refuse(which + ": intensity of point " + std::to_string(i) + " is not finite");
      i_lo = i == 0 ? s.intensity[i] : std::min(i_lo, s.intensity[i]);
      i_hi = i == 0 ? s.intensity[i] : std::max(i_hi, s.intensity[i]);
    }

    // Streams in the prototype's order: x, y, z, invalid state, [intensity], [row, column].
    const unsigned coordinate_bits =
        step > 0.0 ? bitsFor(static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo)) : 64;
    std::vector<Stream> streams(3, Stream(coordinate_bits));
    streams.emplace_back(2);
    if (!s.intensity.empty()) streams.emplace_back(32);
    if (organized) {
      streams.emplace_back(bitsFor(s.rows - 1));
      streams.emplace_back(bitsFor(s.columns - 1));
    }
    unsigned record_bits = 0;
    for (const Stream& st : streams) record_bits += st.bits;
    const std::size_t table = 6 + 2 * streams.size();
    const std::size_t room = e57::kMaxPacket - table - 2 * streams.size() - 3;
    const std::size_t per_packet = std::max<std::size_t>(1, room * 8 / record_bits);

    while (logical.size() % 4 != 0) logical.push_back('\0');
    const std::size_t section = logical.size();
    logical.append(e57::kSectionHeaderSize, '\0');
    logical[section] = 1;  // compressed vector section
    put<std::uint64_t>(logical, section + 16,
                       e57::physicalOffset(section + e57::kSectionHeaderSize));
    const std::size_t n = s.points.size();
    for (std::size_t first = 0; first < n; first += per_packet) {
      const std::size_t last = std::min(n, first + per_packet);
      for (std::size_t i = first; i < last; ++i) {
        const bool valid = s.points[i].allFinite();
        for (int a = 0; a < 3; ++a) {
          if (step > 0.0)
            streams[a].add(
                valid ? static_cast<std::uint64_t>(raw[i][a]) - static_cast<std::uint64_t>(lo) : 0);
          else
            streams[a].add(bitsOf(valid ? local[i][a] : 0.0));
        }
        streams[3].add(valid ? 0 : 2);
        std::size_t next = 4;
        if (!s.intensity.empty()) streams[next++].add(bitsOf(s.intensity[i]));
        if (organized) {
          streams[next++].add(i / s.columns);
          streams[next].add(i % s.columns);
        }
      }
      if (last == n)
        for (Stream& st : streams) st.flush();
      const std::size_t packet = logical.size();
      logical.append(table, '\0');
      logical[packet] = 1;  // data packet
      put<std::uint16_t>(logical, packet + 4, static_cast<std::uint16_t>(streams.size()));
      for (std::size_t t = 0; t < streams.size(); ++t) {
        put<std::uint16_t>(logical, packet + 6 + 2 * t,
                           static_cast<std::uint16_t>(streams[t].bytes.size()));
        logical += streams[t].bytes;
        streams[t].bytes.clear();
      }
      while ((logical.size() - packet) % 4 != 0) logical.push_back('\0');
      put<std::uint16_t>(logical, packet + 2,
                         static_cast<std::uint16_t>(logical.size() - packet - 1));
    }
    put<std::uint64_t>(logical, section + 8, logical.size() - section);

    // The scan's XML.
    const Eigen::Quaterniond q(pose.linear());
    std::string coordinate;
    if (step > 0.0)
      coordinate = " type=\"ScaledInteger\" minimum=\"" + std::to_string(lo) + "\" maximum=\"" +
                   std::to_string(hi) + "\" scale=\"" + number(step) + "\"/>\n";
    else
      coordinate = " type=\"Float\" precision=\"double\"/>\n";
    std::string x = "    <vectorChild type=\"Structure\">\n";
    x += "      <guid type=\"String\">" + cdata(guidOf(path, k)) + "</guid>\n";
    x += "      <name type=\"String\">" + cdata(s.name.empty() ? which : s.name) + "</name>\n";
    x += "      <pose type=\"Structure\">\n        <rotation type=\"Structure\">\n";
    x += "          <w type=\"Float\">" + number(q.w()) + "</w>\n";
    x += "          <x type=\"Float\">" + number(q.x()) + "</x>\n";
    x += "          <y type=\"Float\">" + number(q.y()) + "</y>\n";
    x += "          <z type=\"Float\">" + number(q.z()) + "</z>\n        </rotation>\n";
    x += "        <translation type=\"Structure\">\n";
    x += "          <x type=\"Float\">" + number(pose.translation().x()) + "</x>\n";
    x += "          <y type=\"Float\">" + number(pose.translation().y()) + "</y>\n";
    x += "          <z type=\"Float\">" + number(pose.translation().z()) + "</z>\n";
    x += "        </translation>\n      </pose>\n";
    if (!s.intensity.empty())
      x += "      <intensityLimits type=\"Structure\">\n        <intensityMinimum type=\"Float\">" +
           number(i_lo) + "</intensityMinimum>\n        <intensityMaximum type=\"Float\">" +
           number(i_hi) + "</intensityMaximum>\n      </intensityLimits>\n";
    if (organized)
      x += "      <indexBounds type=\"Structure\">\n        <rowMaximum type=\"Integer\">" +
           std::to_string(s.rows - 1) + "</rowMaximum>\n        <columnMaximum type=\"Integer\">" +
           std::to_string(s.columns - 1) + "</columnMaximum>\n      </indexBounds>\n";
    x += "      <points type=\"CompressedVector\" fileOffset=\"" +
         std::to_string(e57::physicalOffset(section)) + "\" recordCount=\"" + std::to_string(n) +
         "\">\n        <prototype type=\"Structure\">\n";
    x += "          <cartesianX" + coordinate + "          <cartesianY" + coordinate +
         "          <cartesianZ" + coordinate;
    x += "          <cartesianInvalidState type=\"Integer\" minimum=\"0\" maximum=\"2\"/>\n";
    if (!s.intensity.empty()) x += "          <intensity type=\"Float\" precision=\"single\"/>\n";
    if (organized) {
      x += "          <rowIndex type=\"Integer\" minimum=\"0\" maximum=\"" +
           std::to_string(s.rows - 1) + "\"/>\n";
      x += "          <columnIndex type=\"Integer\" minimum=\"0\" maximum=\"" +
           std::to_string(s.columns - 1) + "\"/>\n";
    }
    x += "        </prototype>\n        <codecs type=\"Vector\" allowHeterogeneousChildren=\"1\">"
         "</codecs>\n      </points>\n    </vectorChild>\n";
    xml_scans += x;
  }

  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml += "<e57Root type=\"Structure\" xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\">\n";
  xml +=
      "  <formatName type=\"String\">" + cdata("ASTM E57 3D Imaging Data File") + "</formatName>\n";
  xml += "  <guid type=\"String\">" + cdata(guidOf(path, scans.size() + 1)) + "</guid>\n";
  xml += "  <versionMajor type=\"Integer\">1</versionMajor>\n";
  xml += "  <versionMinor type=\"Integer\">0</versionMinor>\n";
  xml += "  <e57LibraryVersion type=\"String\">" + cdata("pcl_spinrec saveE57") +
         "</e57LibraryVersion>\n";
  xml += "  <coordinateMetadata type=\"String\"></coordinateMetadata>\n";
  xml +=
      "  <data3D type=\"Vector\" allowHeterogeneousChildren=\"1\">\n" + xml_scans + "  </data3D>\n";
  xml += "  <images2D type=\"Vector\" allowHeterogeneousChildren=\"1\"></images2D>\n</e57Root>\n";
  while (logical.size() % 4 != 0) logical.push_back('\0');
  const std::size_t xml_at = logical.size();
  logical += xml;

  const std::size_t pages = (logical.size() + e57::kPagePayload - 1) / e57::kPagePayload;
  std::memcpy(&logical[0], "ASTM-E57", 8);
  put<std::uint32_t>(logical, 8, 1);
  put<std::uint32_t>(logical, 12, 0);
  put<std::uint64_t>(logical, 16, pages * e57::kPageSize);
  put<std::uint64_t>(logical, 24, e57::physicalOffset(xml_at));
  put<std::uint64_t>(logical, 32, xml.size());
  put<std::uint64_t>(logical, 40, e57::kPageSize);
  logical.resize(pages * e57::kPagePayload, '\0');

  std::string file(pages * e57::kPageSize, '\0');
  for (std::size_t p = 0; p < pages; ++p) {
    char* page = &file[p * e57::kPageSize];
    std::memcpy(page, logical.data() + p * e57::kPagePayload, e57::kPagePayload);
    const std::uint32_t crc = e57::crc32c(page, e57::kPagePayload);
    for (int b = 0; b < 4; ++b)
      page[e57::kPagePayload + b] = static_cast<char>((crc >> (24 - 8 * b)) & 0xFF);
  }
  return io_detail::writeFileAtomically("saveE57", path, file, error);
}

}  // namespace pcl_spinrec
