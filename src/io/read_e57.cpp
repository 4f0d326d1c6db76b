// readE57(): the common subset of ASTM E2807 (E57 1.0): the paged file with its CRC-32C per
// page, the XML section (parsed by pugixml) and the compressed-vector binary sections of the
// data3D scans, bit-packed as the standard's only codec writes them.
#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <pugixml.hpp>

#include "e57_format.h"
#include "mesh_readers.h"
#include "scan_readers.h"

namespace pcl_spinrec::io_detail {
namespace {

// ------------------------------------------------------------------------------------------
// The paged file: logical bytes are each 1024-byte page's first 1020, checked by its CRC.

class PagedFile {
 public:
  explicit PagedFile(std::string_view bytes)
      : bytes_(bytes), checked_((bytes.size() + e57::kPageSize - 1) / e57::kPageSize, false) {}

  std::uint64_t logicalSize() const { return bytes_.size() / e57::kPageSize * e57::kPagePayload; }

  /// Copies n logical bytes from `logical` into out; false with why when they run past the file
  /// or a page they touch fails its CRC.
  bool read(std::uint64_t logical, std::size_t n, char* out, std::string* why) {
    if (logical > logicalSize() || n > logicalSize() - logical)
      return fail(why, "logical bytes " + std::to_string(logical) + " to " +
                           std::to_string(logical + n) + " run past the end of the file (" +
                           std::to_string(logicalSize()) + " logical bytes)");
    while (n > 0) {
      const std::uint64_t page = logical / e57::kPagePayload;
      const std::size_t in_page = static_cast<std::size_t>(logical % e57::kPagePayload);
      if (!checkPage(page, why)) return false;
      const std::size_t take = std::min(n, e57::kPagePayload - in_page);
      std::memcpy(out, bytes_.data() + page * e57::kPageSize + in_page, take);
      out += take;
      logical += take;
      n -= take;
    }
    return true;
  }

 private:
  bool checkPage(std::uint64_t page, std::string* why) {
    if (checked_[page]) return true;
    const char* p = bytes_.data() + page * e57::kPageSize;
    const std::uint32_t stored = e57::readBigEndian32(p + e57::kPagePayload);
    const std::uint32_t computed = e57::crc32c(p, e57::kPagePayload);
    if (stored != computed)
      return fail(why, "page " + std::to_string(page) + " (bytes " +
                           std::to_string(page * e57::kPageSize) + " to " +
                           std::to_string((page + 1) * e57::kPageSize) +
                           ") fails its checksum: CRC-32C " + std::to_string(computed) +
                           ", the page stores " + std::to_string(stored) +
                           " (the file is damaged or was cut)");
    checked_[page] = true;
    return true;
  }

  std::string_view bytes_;
  std::vector<bool> checked_;
};

template <typename T>
T little(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// ------------------------------------------------------------------------------------------
// XML values: E57 writes numbers as element text, empty text meaning zero.

std::string_view trimmed(const char* text) {
  std::string_view s(text);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  return s;
}

bool parseNumber(const char* text, double& value) {
  const std::string_view s = trimmed(text);
  if (s.empty()) {
    value = 0.0;
    return true;
  }
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  return error == std::errc() && end == s.data() + s.size() && std::isfinite(value);
}

bool parseInteger(const char* text, std::int64_t& value) {
  const std::string_view s = trimmed(text);
  if (s.empty()) {
    value = 0;
    return true;
  }
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  return error == std::errc() && end == s.data() + s.size();
}

std::string where(const pugi::xml_node& node) { return "<" + std::string(node.name()) + ">"; }

/// A number element (Float, Integer or ScaledInteger) as a double; `fallback` when absent.
bool numberChild(const pugi::xml_node& parent, const char* name, double fallback, double& value,
                 std::string* why) {
  const pugi::xml_node node = parent.child(name);
  if (!node) {
    value = fallback;
    return true;
  }
  const std::string type = node.attribute("type").as_string();
  if (type == "ScaledInteger") {
    std::int64_t raw = 0;
    double scale = 1.0, offset = 0.0;
    if (!parseInteger(node.child_value(), raw) ||
        !parseNumber(node.attribute("scale").as_string("1"), scale) ||
        !parseNumber(node.attribute("offset").as_string("0"), offset))
      return fail(why, "the XML element " + where(node) + " holds no valid scaled integer");
    value = static_cast<double>(raw) * scale + offset;
    return true;
  }
  if (type != "Float" && type != "Integer")
    return fail(why, "the XML element " + where(node) + " has type '" + type +
                         "' where a number (Float, Integer, ScaledInteger) is expected");
  if (!parseNumber(node.child_value(), value))
    return fail(why, "the XML element " + where(node) + " holds '" +
                         std::string(node.child_value()) + "', not a number");
  return true;
}

// ------------------------------------------------------------------------------------------
// The point record: the prototype's terminal fields, one bytestream each, depth first.

enum class Role {
  kSkip,
  kX,
  kY,
  kZ,
  kRange,
  kAzimuth,
  kElevation,
  kInvalid,
  kIntensity,
  kRed,
  kGreen,
  kBlue,
  kRow,
  kColumn
};

struct Field {
  std::string name;
  Role role = Role::kSkip;
  enum Kind { kFloat, kInteger, kScaled } kind = kFloat;
  unsigned bits = 64;        ///< bits per value in the bytestream
  std::int64_t minimum = 0;  ///< integers: the packed value is value - minimum
  double scale = 1.0, offset = 0.0;
  // Decoder state across the packets (the bits of one value may straddle two).
  e57::Bits pending = 0;
  unsigned pending_bits = 0;
  std::uint64_t decoded = 0;
};

Role roleOf(const std::string& name) {
  static const std::pair<const char*, Role> kRoles[] = {{"cartesianX", Role::kX},
                                                        {"cartesianY", Role::kY},
                                                        {"cartesianZ", Role::kZ},
                                                        {"sphericalRange", Role::kRange},
                                                        {"sphericalAzimuth", Role::kAzimuth},
                                                        {"sphericalElevation", Role::kElevation},
                                                        {"cartesianInvalidState", Role::kInvalid},
                                                        {"sphericalInvalidState", Role::kInvalid},
                                                        {"intensity", Role::kIntensity},
                                                        {"colorRed", Role::kRed},
                                                        {"colorGreen", Role::kGreen},
                                                        {"colorBlue", Role::kBlue},
                                                        {"rowIndex", Role::kRow},
                                                        {"columnIndex", Role::kColumn}};
  for (const auto& [n, r] : kRoles)
    if (name == n) return r;
  return Role::kSkip;
}

bool collectFields(const pugi::xml_node& node, const std::string& path, int depth,
                   std::vector<Field>& fields, std::string* why) {
  if (depth > 16)
    return fail(why,
                "the point prototype nests structures deeper than 16 levels at '" + path + "'");
  for (const pugi::xml_node& child : node.children()) {
    if (child.type() != pugi::node_element) continue;
    const std::string type = child.attribute("type").as_string();
    const std::string name = path.empty() ? child.name() : path + "/" + child.name();
    if (type == "Structure" || type == "Vector") {
      if (!collectFields(child, name, depth + 1, fields, why)) return false;
      continue;
    }
    Field f;
    f.name = name;
    f.role = depth == 0 ? roleOf(child.name()) : Role::kSkip;
    if (type == "Float") {
      const std::string precision = child.attribute("precision").as_string("double");
      if (precision != "single" && precision != "double")
        return fail(why, "point field '" + name + "' has precision '" + precision +
                             "' (single or double expected)");
      f.kind = Field::kFloat;
      f.bits = precision == "single" ? 32 : 64;
    } else if (type == "Integer" || type == "ScaledInteger") {
      std::int64_t minimum = std::numeric_limits<std::int64_t>::min();
      std::int64_t maximum = std::numeric_limits<std::int64_t>::max();
      const pugi::xml_attribute lo = child.attribute("minimum"), hi = child.attribute("maximum");
      if ((lo && !parseInteger(lo.value(), minimum)) || (hi && !parseInteger(hi.value(), maximum)))
        return fail(why, "point field '" + name +
                             "' has a minimum or maximum that is not an "
                             "integer ('" +
                             std::string(lo.value()) + "', '" + std::string(hi.value()) + "')");
      if (maximum < minimum)
        return fail(why, "point field '" + name + "' has maximum " + std::to_string(maximum) +
                             " below its minimum " + std::to_string(minimum));
      const std::uint64_t range =
          static_cast<std::uint64_t>(maximum) - static_cast<std::uint64_t>(minimum);
      f.bits = 0;
      while (f.bits < 64 && (range >> f.bits) != 0) ++f.bits;
      f.minimum = minimum;
      f.kind = type == "Integer" ? Field::kInteger : Field::kScaled;
      if (type == "ScaledInteger" &&
          (!parseNumber(child.attribute("scale").as_string("1"), f.scale) ||
           !parseNumber(child.attribute("offset").as_string("0"), f.offset) || f.scale == 0.0))
        return fail(why, "point field '" + name +
                             "' has a scale or offset that is not a "
                             "finite number (or a zero scale)");
    } else if (type == "String") {
      // Each field has its own bytestream, so a String (a label, no geometry) is skipped by not
      // decoding its stream; it takes at least no bits of the recordCount check.
      f.role = Role::kSkip;
      f.bits = 0;
    } else {
      return fail(why, "point field '" + name + "' has type '" + type +
                           "': only Float, Integer, ScaledInteger and (skipped) String point "
                           "fields are read");
    }
    fields.push_back(std::move(f));
  }
  return true;
}

/// Where the decoded values of a scan go.
struct Columns {
  std::vector<Eigen::Vector3d>* points = nullptr;
  std::vector<std::uint8_t> invalid;
  std::vector<float> intensity;
  std::vector<std::array<double, 3>> colour;
  std::vector<std::int64_t> row, column;
};

void store(const Field& f, std::uint64_t record, double value, std::int64_t integer, Columns& c) {
  switch (f.role) {
    case Role::kX:
    case Role::kRange:
      (*c.points)[record].x() = value;
      break;
    case Role::kY:
    case Role::kAzimuth:
      (*c.points)[record].y() = value;
      break;
    case Role::kZ:
    case Role::kElevation:
      (*c.points)[record].z() = value;
      break;
    case Role::kInvalid:
      c.invalid[record] = integer == 0 ? 0 : 1;
      break;
    case Role::kIntensity:
      // (beyond float's range: infinite, as IEEE rounds it, without the undefined cast)
      c.intensity[record] = std::abs(value) <= std::numeric_limits<float>::max()
                                ? static_cast<float>(value)
                                : static_cast<float>(std::copysign(HUGE_VAL, value));
      break;
    case Role::kRed:
    case Role::kGreen:
    case Role::kBlue:
      c.colour[record][static_cast<int>(f.role) - static_cast<int>(Role::kRed)] = value;
      break;
    case Role::kRow:
      c.row[record] = integer;
      break;
    case Role::kColumn:
      c.column[record] = integer;
      break;
    case Role::kSkip:
      break;
  }
}

/// Feeds one packet's bytes of a field's bytestream into its decoder.
void decode(Field& f, const unsigned char* bytes, std::size_t n, std::uint64_t records,
            Columns& c) {
  if (f.role == Role::kSkip) return;
  const e57::Bits mask = f.bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << f.bits) - 1;
  for (std::size_t i = 0; i < n && f.decoded < records; ++i) {
    f.pending |= static_cast<e57::Bits>(bytes[i]) << f.pending_bits;
    f.pending_bits += 8;
    while (f.pending_bits >= f.bits && f.decoded < records) {
      const auto raw = static_cast<std::uint64_t>(f.pending & mask);
      f.pending >>= f.bits;
      f.pending_bits -= f.bits;
      double value = 0.0;
      std::int64_t integer = 0;
      if (f.kind == Field::kFloat) {
        if (f.bits == 32) {
          float v;
          const auto r32 = static_cast<std::uint32_t>(raw);
          std::memcpy(&v, &r32, sizeof v);
          value = v;
        } else {
          std::memcpy(&value, &raw, sizeof value);
        }
        integer = std::isfinite(value) ? static_cast<std::int64_t>(value != 0.0) : 1;
      } else {
        integer = static_cast<std::int64_t>(static_cast<std::uint64_t>(f.minimum) + raw);
        value = f.kind == Field::kScaled ? static_cast<double>(integer) * f.scale + f.offset
                                         : static_cast<double>(integer);
      }
      store(f, f.decoded++, value, integer, c);
    }
  }
}

/// Constant fields (minimum == maximum) take no bits: every record holds the minimum.
void fillConstant(Field& f, std::uint64_t records, Columns& c) {
  const double value = f.kind == Field::kScaled
                           ? static_cast<double>(f.minimum) * f.scale + f.offset
                           : static_cast<double>(f.minimum);
  for (std::uint64_t r = 0; r < records; ++r) store(f, r, value, f.minimum, c);
  f.decoded = records;
}

// ------------------------------------------------------------------------------------------
// One data3D scan.

bool readPose(const pugi::xml_node& scan, Eigen::Isometry3d& pose, bool& has_pose,
              std::string* why) {
  pose.setIdentity();
  const pugi::xml_node node = scan.child("pose");
  has_pose = static_cast<bool>(node);
  if (!node) return true;
  double w, x, y, z, tx, ty, tz;
  const pugi::xml_node r = node.child("rotation"), t = node.child("translation");
  if (!numberChild(r, "w", 1.0, w, why) || !numberChild(r, "x", 0.0, x, why) ||
      !numberChild(r, "y", 0.0, y, why) || !numberChild(r, "z", 0.0, z, why) ||
      !numberChild(t, "x", 0.0, tx, why) || !numberChild(t, "y", 0.0, ty, why) ||
      !numberChild(t, "z", 0.0, tz, why))
    return false;
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) < 1e-3))
    return fail(why, "the scan's pose has a rotation quaternion of length " + std::to_string(norm) +
                         " (a unit quaternion is expected)");
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(tx, ty, tz);
  return true;
}

bool readScan(PagedFile& file, const pugi::xml_node& node, std::size_t index, ScanData& scan,
              std::string* why) {
  const std::string which = "scan " + std::to_string(index);
  auto failScan = [&](const std::string& problem) { return fail(why, which + ": " + problem); };
  const pugi::xml_node points = node.child("points");
  if (!points || std::string(points.attribute("type").as_string()) != "CompressedVector")
    return failScan("it has no <points> compressed vector");
  std::int64_t file_offset = -1, record_count = -1;
  if (!parseInteger(points.attribute("fileOffset").as_string("-1"), file_offset) ||
      file_offset < 0 ||
      !parseInteger(points.attribute("recordCount").as_string("-1"), record_count) ||
      record_count < 0)
    return failScan("<points> needs a fileOffset and a recordCount >= 0");
  std::string why_fields;
  std::vector<Field> fields;
  if (!collectFields(points.child("prototype"), "", 0, fields, &why_fields))
    return failScan(why_fields);
  const pugi::xml_node codecs = points.child("codecs");
  if (codecs &&
      codecs.find_child([](const pugi::xml_node& n) { return n.type() == pugi::node_element; }))
    return failScan("it names codecs; only the default bit-pack codec is read");
  bool cartesian = false, spherical = false;
  bool has[14] = {};
  for (const Field& f : fields) has[static_cast<int>(f.role)] = true;
  cartesian = has[static_cast<int>(Role::kX)] && has[static_cast<int>(Role::kY)] &&
              has[static_cast<int>(Role::kZ)];
  spherical = has[static_cast<int>(Role::kRange)] && has[static_cast<int>(Role::kAzimuth)] &&
              has[static_cast<int>(Role::kElevation)];
  if (!cartesian && !spherical)
    return failScan(
        "its points have neither cartesianX/Y/Z nor sphericalRange/Azimuth/"
        "Elevation fields");

  // The section header, then its data packets.
  const std::uint64_t section_start = e57::logicalOffset(static_cast<std::uint64_t>(file_offset));
  char header[e57::kSectionHeaderSize];
  std::string problem;
  if (!file.read(section_start, sizeof header, header, &problem))
    return failScan("its binary section header (fileOffset " + std::to_string(file_offset) +
                    ") cannot be read: " + problem);
  if (header[0] != 1)
    return failScan("the binary section at byte " + std::to_string(file_offset) + " has id " +
                    std::to_string(static_cast<int>(header[0])) +
                    " (1, a compressed vector, expected)");
  const auto section_length = little<std::uint64_t>(header + 8);
  const std::uint64_t section_end = section_start + section_length;
  if (section_length < sizeof header || section_end < section_start ||
      section_end > file.logicalSize())
    return failScan("the binary section's length " + std::to_string(section_length) + " (byte " +
                    std::to_string(file_offset + 8) + ") does not fit the file");
  const std::uint64_t data_start = e57::logicalOffset(little<std::uint64_t>(header + 16));
  if (data_start < section_start + sizeof header || data_start > section_end)
    return failScan("the binary section's data offset (byte " + std::to_string(file_offset + 16) +
                    ") lies outside the section");

  const auto records = static_cast<std::uint64_t>(record_count);
  std::uint64_t bits_per_record = 0;
  for (const Field& f : fields) bits_per_record += f.bits;
  if (records > 0 &&
      (bits_per_record == 0 || records > (section_end - data_start) * 8 / bits_per_record))
    return failScan("recordCount " + std::to_string(records) + " needs " +
                    std::to_string(bits_per_record) + " bits per record, more than the " +
                    std::to_string(section_end - data_start) + " bytes of its binary section hold");

  scan.points.assign(records, Eigen::Vector3d::Zero());
  Columns c;
  c.points = &scan.points;
  if (has[static_cast<int>(Role::kInvalid)]) c.invalid.assign(records, 0);
  if (has[static_cast<int>(Role::kIntensity)]) c.intensity.assign(records, 0.f);
  const bool colour = has[static_cast<int>(Role::kRed)] && has[static_cast<int>(Role::kGreen)] &&
                      has[static_cast<int>(Role::kBlue)];
  if (colour) c.colour.assign(records, {0.0, 0.0, 0.0});
  const bool grid = has[static_cast<int>(Role::kRow)] && has[static_cast<int>(Role::kColumn)];
  if (grid) {
    c.row.assign(records, 0);
    c.column.assign(records, 0);
  }
  // Fields of an incomplete set (a row index without the column index, a colour channel
  // without the others) or of the set not used (spherical beside Cartesian) are skipped.
  for (Field& f : fields) {
    const bool used =
        f.role == Role::kX || f.role == Role::kY || f.role == Role::kZ ? cartesian
        : f.role == Role::kRange || f.role == Role::kAzimuth || f.role == Role::kElevation
            ? !cartesian
        : f.role == Role::kRed || f.role == Role::kGreen || f.role == Role::kBlue ? colour
        : f.role == Role::kRow || f.role == Role::kColumn                         ? grid
                                                                                  : true;
    if (!used) f.role = Role::kSkip;
  }
  for (Field& f : fields)
    if (f.bits == 0) fillConstant(f, records, c);

  std::vector<char> packet;
  for (std::uint64_t at = data_start; at < section_end;) {
    char head[4];
    if (section_end - at < 4 || !file.read(at, 4, head, &problem))
      return failScan("a packet header at logical byte " + std::to_string(at) +
                      " runs past the binary section");
    const int type = static_cast<unsigned char>(head[0]);
    const std::uint64_t length = std::uint64_t{little<std::uint16_t>(head + 2)} + 1;
    if (length > section_end - at)
      return failScan("the packet at logical byte " + std::to_string(at) + " is " +
                      std::to_string(length) + " bytes long, past the section's end");
    if (type == 1) {  // data packet
      packet.resize(length);
      if (!file.read(at, length, packet.data(), &problem)) return failScan(problem);
      if (length < 6) return failScan("a data packet shorter than its header");
      const std::size_t streams = little<std::uint16_t>(packet.data() + 4);
      if (streams != fields.size())
        return failScan("the data packet at logical byte " + std::to_string(at) + " has " +
                        std::to_string(streams) + " bytestreams for the prototype's " +
                        std::to_string(fields.size()) + " fields");
      std::size_t offset = 6 + 2 * streams;
      if (offset > length) return failScan("a data packet's bytestream table is cut off");
      for (std::size_t s = 0; s < streams; ++s) {
        const std::size_t n = little<std::uint16_t>(packet.data() + 6 + 2 * s);
        if (n > length - offset)
          return failScan("bytestream " + std::to_string(s) +
                          " of the data packet at logical "
                          "byte " +
                          std::to_string(at) + " runs past the packet");
        decode(fields[s], reinterpret_cast<const unsigned char*>(packet.data() + offset), n,
               records, c);
        offset += n;
      }
    } else if (type != 0 && type != 2) {  // 0: index packet, 2: empty packet
      return failScan("unknown packet type " + std::to_string(type) + " at logical byte " +
                      std::to_string(at) + " (0 index, 1 data, 2 empty expected)");
    }
    at += length;
  }
  for (const Field& f : fields)
    if (f.role != Role::kSkip && f.decoded < records)
      return failScan("field '" + f.name + "' has " + std::to_string(f.decoded) +
                      " values in the binary section for " + std::to_string(records) +
                      " records (the file is cut or inconsistent)");

  // Spherical -> cartesian (E57: azimuth about +z from +x, elevation up from the xy plane).
  if (!cartesian)
    for (Eigen::Vector3d& p : scan.points) {
      const double r = p.x(), az = p.y(), el = p.z();
      p = Eigen::Vector3d(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az),
                          r * std::sin(el));
    }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < c.invalid.size(); ++i)
    if (c.invalid[i]) scan.points[i] = Eigen::Vector3d::Constant(nan);

  Eigen::Isometry3d pose;
  bool has_pose = false;
  std::string why_pose;
  if (!readPose(node, pose, has_pose, &why_pose)) return failScan(why_pose);
  for (Eigen::Vector3d& p : scan.points)
    if (p.allFinite()) p = pose * p;
  if (has_pose || !cartesian) scan.scanner = pose.translation();

  scan.intensity = std::move(c.intensity);
  if (colour) {
    // Colours are scaled from the scan's colorLimits (default 0..255) to 0..255.
    const pugi::xml_node limits = node.child("colorLimits");
    double lo[3], hi[3];
    const char* names[3][2] = {{"colorRedMinimum", "colorRedMaximum"},
                               {"colorGreenMinimum", "colorGreenMaximum"},
                               {"colorBlueMinimum", "colorBlueMaximum"}};
    for (int k = 0; k < 3; ++k) {
      std::string why_limits;
      if (!numberChild(limits, names[k][0], 0.0, lo[k], &why_limits) ||
          !numberChild(limits, names[k][1], 255.0, hi[k], &why_limits))
        return failScan(why_limits);
      if (!(hi[k] > lo[k])) lo[k] = 0.0, hi[k] = 255.0;
    }
    scan.rgb.resize(records);
    for (std::size_t i = 0; i < records; ++i)
      for (int k = 0; k < 3; ++k) {
        double v = (c.colour[i][k] - lo[k]) / (hi[k] - lo[k]);
        v = v >= 0.0 ? std::min(v, 1.0) : 0.0;  // (NaN -> 0) the limits bound the channel
        scan.rgb[i][k] = static_cast<std::uint8_t>(std::lround(v * 255.0));
      }
  }
  scan.width = scan.points.size();
  scan.height = 1;
  if (grid && records > 0) {
    std::int64_t rows = 0, cols = 0;
    // Indices beyond 2^32 make no scanner grid (and rows x columns could not be counted).
    constexpr std::int64_t kMaxIndex = std::int64_t{1} << 32;
    bool indexable = true;
    for (std::size_t i = 0; i < records; ++i) {
      if (c.row[i] < 0 || c.column[i] < 0)
        return failScan("record " + std::to_string(i) + " has a negative row or column index");
      indexable = indexable && c.row[i] < kMaxIndex && c.column[i] < kMaxIndex;
      rows = std::max(rows, std::min(c.row[i], kMaxIndex) + 1);
      cols = std::max(cols, std::min(c.column[i], kMaxIndex) + 1);
    }
    // A grid is kept when it is not mostly empty (a sparse index set lists points, it does not
    // mesh); otherwise the points stay an unorganized list, as they are in the file.
    const double cells = static_cast<double>(rows) * static_cast<double>(cols);
    if (indexable && rows > 1 && cols > 1 && cells <= 16.0 * static_cast<double>(records)) {
      std::vector<Eigen::Vector3d> gridded(static_cast<std::size_t>(cells),
                                           Eigen::Vector3d::Constant(nan));
      std::vector<float> intensity(scan.intensity.empty() ? 0 : gridded.size(), 0.f);
      std::vector<std::array<std::uint8_t, 3>> rgb(scan.rgb.empty() ? 0 : gridded.size());
      std::vector<bool> taken(gridded.size(), false);
      for (std::size_t i = 0; i < records; ++i) {
        const auto cell = static_cast<std::size_t>(c.row[i] * cols + c.column[i]);
        if (taken[cell])
          return failScan("records share the grid cell row " + std::to_string(c.row[i]) +
                          ", column " + std::to_string(c.column[i]) + " (record " +
                          std::to_string(i) + ")");
        taken[cell] = true;
        gridded[cell] = scan.points[i];
        if (!intensity.empty()) intensity[cell] = scan.intensity[i];
        if (!rgb.empty()) rgb[cell] = scan.rgb[i];
      }
      scan.points = std::move(gridded);
      scan.intensity = std::move(intensity);
      scan.rgb = std::move(rgb);
      scan.width = static_cast<std::size_t>(cols);
      scan.height = static_cast<std::size_t>(rows);
    }
  }
  return true;
}

}  // namespace

bool readE57(std::string_view bytes, std::vector<ScanData>& scans, std::string* why) {
  scans.clear();
  if (bytes.size() < 8 || bytes.substr(0, 8) != "ASTM-E57")
    return fail(why, "not an E57 file: it does not start with \"ASTM-E57\"");
  if (bytes.size() < e57::kPageSize)
    return fail(why, "the file is " + std::to_string(bytes.size()) +
                         " bytes, less than one 1024-byte E57 page (cut off?)");
  const auto major = little<std::uint32_t>(bytes.data() + 8);
  const auto length = little<std::uint64_t>(bytes.data() + 16);
  const auto xml_offset = little<std::uint64_t>(bytes.data() + 24);
  const auto xml_length = little<std::uint64_t>(bytes.data() + 32);
  const auto page_size = little<std::uint64_t>(bytes.data() + 40);
  if (major != 1)
    return fail(why, "E57 major version " + std::to_string(major) + " (byte 8): version 1 is read");
  if (page_size != e57::kPageSize)
    return fail(why, "page size " + std::to_string(page_size) + " (byte 40): E57 1.0 has 1024");
  if (length != bytes.size() || length % e57::kPageSize != 0)
    return fail(why, "the header gives the file length " + std::to_string(length) +
                         " (byte 16), the file has " + std::to_string(bytes.size()) +
                         " bytes (a whole number of 1024-byte pages is expected: cut off?)");
  PagedFile file(bytes);
  const std::uint64_t xml_start = e57::logicalOffset(xml_offset);
  if (xml_length == 0 || xml_start > file.logicalSize() ||
      xml_length > file.logicalSize() - xml_start)
    return fail(why, "the XML section (offset " + std::to_string(xml_offset) + ", length " +
                         std::to_string(xml_length) + ", bytes 24 and 32) does not fit the file");
  std::string xml(static_cast<std::size_t>(xml_length), '\0');
  if (!file.read(xml_start, xml.size(), xml.data(), why)) return false;
  pugi::xml_document document;
  const pugi::xml_parse_result parsed = document.load_buffer(xml.data(), xml.size());
  if (!parsed)
    return fail(why, std::string("the XML section does not parse: ") + parsed.description() +
                         " at its character " + std::to_string(parsed.offset));
  const pugi::xml_node root = document.child("e57Root");
  if (!root) return fail(why, "the XML section has no <e57Root> element");
  const pugi::xml_node data3d = root.child("data3D");
  std::size_t index = 0;
  for (const pugi::xml_node& child : data3d.children()) {
    if (child.type() != pugi::node_element) continue;
    ScanData scan;
    if (!readScan(file, child, index++, scan, why)) return false;
    scans.push_back(std::move(scan));
  }
  if (scans.empty()) return fail(why, "the file holds no data3D scan");
  return true;
}

}  // namespace pcl_spinrec::io_detail
