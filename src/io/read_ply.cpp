// PLY (ASCII and binary, either byte order): our own reader, because PCL's reads past the end
// of truncated files. Vertex x y z (+ nx ny nz) and the face vertex_indices list are used; other
// elements and properties are skipped by their declared types.
#include <cstdint>
#include <cstring>
#include <limits>

#include "mesh_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {
namespace {

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

bool parseType(std::string_view name, PlyType& type) {
  struct Entry {
    const char* a;
    const char* b;
    PlyType t;
  };
  static const Entry kTypes[] = {
      {"char", "int8", PlyType::kInt8},        {"uchar", "uint8", PlyType::kUInt8},
      {"short", "int16", PlyType::kInt16},     {"ushort", "uint16", PlyType::kUInt16},
      {"int", "int32", PlyType::kInt32},       {"uint", "uint32", PlyType::kUInt32},
      {"float", "float32", PlyType::kFloat32}, {"double", "float64", PlyType::kFloat64}};
  for (const Entry& e : kTypes)
    if (name == e.a || name == e.b) {
      type = e.t;
      return true;
    }
  return false;
}

std::size_t typeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
  PlyType value_type = PlyType::kFloat32;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kLittle, kBig };

// Reads one value of any PLY type from the body, ASCII or binary; false at the end of data or on
// text that is not a number.
class ValueReader {
 public:
  ValueReader(std::string_view body, PlyFormat format)
      : body_(body), format_(format), tokens_(body) {}

  bool read(PlyType type, double& value) {
    if (format_ == PlyFormat::kAscii) {
      std::string_view token;
      return tokens_.next(token) && parseDouble(token, value);
    }
    const std::size_t n = typeSize(type);
    if (pos_ + n > body_.size()) return false;
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + pos_, n);
    pos_ += n;
    if (bigEndianFile() != hostIsBigEndian())
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    switch (type) {
      case PlyType::kInt8:
        value = static_cast<std::int8_t>(raw[0]);
        break;
      case PlyType::kUInt8:
        value = raw[0];
        break;
      case PlyType::kInt16:
        value = load<std::int16_t>(raw);
        break;
      case PlyType::kUInt16:
        value = load<std::uint16_t>(raw);
        break;
      case PlyType::kInt32:
        value = load<std::int32_t>(raw);
        break;
      case PlyType::kUInt32:
        value = load<std::uint32_t>(raw);
        break;
      case PlyType::kFloat32:
        value = load<float>(raw);
        break;
      case PlyType::kFloat64:
        value = load<double>(raw);
        break;
    }
    return true;
  }

  /// Bytes (binary) left; for ASCII a loose upper bound on the values left.
  std::size_t remaining() const { return body_.size() - pos_; }

 private:
  template <typename T>
  static T load(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }
  static bool hostIsBigEndian() {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 0;
  }
  bool bigEndianFile() const { return format_ == PlyFormat::kBig; }

  std::string_view body_;
  PlyFormat format_;
  TokenReader tokens_;
  std::size_t pos_ = 0;
};

bool parseHeader(std::string_view bytes, PlyFormat& format, std::vector<PlyElement>& elements,
                 std::size_t& body_offset, std::string* why) {
  if (bytes.substr(0, 3) != "ply" || (bytes.size() > 3 && bytes[3] != '\n' && bytes[3] != '\r'))
    return fail(why, "not a PLY file: it does not start with the line 'ply'");
  const std::size_t end = bytes.find("end_header");
  if (end == std::string_view::npos)
    return fail(why, "the PLY header has no 'end_header' line (truncated or not PLY)");
  std::size_t newline = bytes.find('\n', end);
  if (newline == std::string_view::npos)
    return fail(why, "the file ends right after 'end_header' with no data");
  body_offset = newline + 1;
  const std::string_view header = bytes.substr(0, end);
  if (!looksLikeText(header)) return fail(why, "the PLY header contains binary data");
  LineReader lines(header);
  std::string_view line;
  std::vector<std::string_view> tok;
  bool have_format = false;
  lines.next(line);  // "ply"
  while (lines.next(line)) {
    splitTokens(line, tok);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    const std::string where = "PLY header line " + std::to_string(lines.lineNumber());
    if (tok[0] == "format") {
      if (tok.size() < 2) return fail(why, where + ": 'format' without a value");
      if (tok[1] == "ascii")
        format = PlyFormat::kAscii;
      else if (tok[1] == "binary_little_endian")
        format = PlyFormat::kLittle;
      else if (tok[1] == "binary_big_endian")
        format = PlyFormat::kBig;
      else
        return fail(why, where + ": unknown format " + quoteToken(tok[1]));
      have_format = true;
    } else if (tok[0] == "element") {
      long long count = 0;
      if (tok.size() != 3 || !parseInt(tok[2], count) || count < 0)
        return fail(why, where + ": expected 'element <name> <count>'");
      elements.push_back({std::string(tok[1]), static_cast<std::size_t>(count), {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) return fail(why, where + ": 'property' before any 'element'");
      PlyProperty prop;
      if (tok.size() == 5 && tok[1] == "list") {
        prop.is_list = true;
        if (!parseType(tok[2], prop.count_type) || !parseType(tok[3], prop.value_type))
          return fail(why, where + ": unknown list type");
        prop.name = std::string(tok[4]);
      } else if (tok.size() == 3 && parseType(tok[1], prop.value_type)) {
        prop.name = std::string(tok[2]);
      } else {
        return fail(why, where + ": expected 'property <type> <name>' or a list property");
      }
      elements.back().properties.push_back(prop);
    } else {
      return fail(why, where + ": unknown keyword " + quoteToken(tok[0]));
    }
  }
  if (!have_format) return fail(why, "the PLY header has no 'format' line");
  return true;
}

int findProperty(const PlyElement& element, std::initializer_list<const char*> names) {
  for (std::size_t i = 0; i < element.properties.size(); ++i)
    for (const char* name : names)
      if (element.properties[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

namespace {

/// Which properties of an element the mesh takes (-1: none).
struct ElementRoles {
  bool is_vertex = false, is_face = false;
  int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iface = -1;
  bool hasNormals() const { return inx >= 0 && iny >= 0 && inz >= 0; }
};

/// The roles of `element`'s properties; refuses a vertex element without x, y, z, a second
/// vertex element and a face element without an index list.
bool elementRoles(const PlyElement& element, bool have_vertices, ElementRoles& roles,
                  std::string* why) {
  roles = ElementRoles();
  roles.is_vertex = element.name == "vertex";
  roles.is_face = element.name == "face";
  if (roles.is_vertex) {
    roles.ix = findProperty(element, {"x"});
    roles.iy = findProperty(element, {"y"});
    roles.iz = findProperty(element, {"z"});
    if (roles.ix < 0 || roles.iy < 0 || roles.iz < 0)
      return fail(why, "the vertex element has no x, y, z");
    // A second vertex element (one with normals, one without) would leave the normals out of
    // step with the vertices.
    if (have_vertices) return fail(why, "the PLY file has more than one 'vertex' element");
    roles.inx = findProperty(element, {"nx", "normal_x"});
    roles.iny = findProperty(element, {"ny", "normal_y"});
    roles.inz = findProperty(element, {"nz", "normal_z"});
  }
  if (roles.is_face) {
    roles.iface = findProperty(element, {"vertex_indices", "vertex_index"});
    if (roles.iface < 0 || !element.properties[roles.iface].is_list)
      return fail(why, "the face element has no 'vertex_indices' list");
  }
  return true;
}

/// Reads record `r` of `element`: scalar properties into `row`, the face's index list into
/// `corners` (other lists are read and dropped).
bool readRecord(ValueReader& reader, const PlyElement& element, std::size_t r, int iface,
                std::vector<double>& row, std::vector<long long>& corners, std::string* why) {
  const auto truncated = [&]() {
    return fail(why, "the data ends inside " + element.name + " " + std::to_string(r) + " of " +
                         std::to_string(element.count) + " (truncated?)");
  };
  for (std::size_t p = 0; p < element.properties.size(); ++p) {
    const PlyProperty& prop = element.properties[p];
    if (!prop.is_list) {
      if (!reader.read(prop.value_type, row[p])) return truncated();
      continue;
    }
    double n = 0.0;
    if (!reader.read(prop.count_type, n)) return truncated();
    if (!(n >= 0.0) || n > static_cast<double>(reader.remaining()))
      return fail(why, element.name + " " + std::to_string(r) + ": list length " +
                           std::to_string(n) + " is impossible here (corrupt file?)");
    const auto len = static_cast<std::size_t>(n);
    if (static_cast<int>(p) == iface) corners.resize(len);
    for (std::size_t k = 0; k < len; ++k) {
      double value = 0.0;
      if (!reader.read(prop.value_type, value)) return truncated();
      if (static_cast<int>(p) != iface) continue;
      if (!(value >= -9.0e18 && value <= 9.0e18) ||
          value != static_cast<double>(static_cast<long long>(value)))
        return fail(why, "face " + std::to_string(r) + ": index " + std::to_string(value) +
                             " is not an integer");
      corners[k] = static_cast<long long>(value);
    }
  }
  return true;
}

}  // namespace

bool readPly(std::string_view bytes, RawMesh& mesh, std::string* why) {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  if (!parseHeader(bytes, format, elements, body_offset, why)) return false;
  const std::string_view body = bytes.substr(body_offset);
  if (format == PlyFormat::kAscii && !looksLikeText(body))
    return fail(why, "binary data in the body of an ASCII PLY file");
  mesh.variant = format == PlyFormat::kAscii    ? "ascii"
                 : format == PlyFormat::kLittle ? "binary_little_endian"
                                                : "binary_big_endian";
  ValueReader reader(body, format);
  mesh.has_face_element = false;
  bool have_vertices = false;
  std::vector<double> row;
  std::vector<long long> corners;
  for (const PlyElement& element : elements) {
    // Every record takes at least one byte (binary) or two characters (ASCII): a count beyond
    // that is a corrupt header, refused before anything is allocated.
    if (element.count > reader.remaining())
      return fail(why, "element '" + element.name + "' announces " + std::to_string(element.count) +
                           " records but only " + std::to_string(reader.remaining()) +
                           " bytes remain (truncated?)");
    ElementRoles roles;
    if (!elementRoles(element, have_vertices, roles, why)) return false;
    if (roles.is_vertex) {
      have_vertices = true;
      mesh.vertices.reserve(element.count);
      if (roles.hasNormals()) mesh.normals.reserve(element.count);
    }
    if (roles.is_face) mesh.has_face_element = true;
    row.assign(element.properties.size(), 0.0);
    for (std::size_t r = 0; r < element.count; ++r) {
      if (!readRecord(reader, element, r, roles.iface, row, corners, why)) return false;
      if (roles.is_vertex) {
        mesh.vertices.emplace_back(row[roles.ix], row[roles.iy], row[roles.iz]);
        if (roles.hasNormals())
          mesh.normals.emplace_back(row[roles.inx], row[roles.iny], row[roles.inz]);
      } else if (roles.is_face) {
        mesh.addPolygon(corners.data(), corners.size());
      }
    }
  }
  if (!have_vertices) return fail(why, "the PLY file has no 'vertex' element");
  return true;
}

}  // namespace pcl_spinrec::io_detail
