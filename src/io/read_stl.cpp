// STL, binary and ASCII. STL stores three corners per facet and no shared vertices; loadMesh
// merges coincident corners afterwards so that the mesh is connected.
#include <cstdint>
#include <cstring>

#include "mesh_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {
namespace {

constexpr std::size_t kHeaderBytes = 84;  // 80-byte comment + uint32 facet count
constexpr std::size_t kFacetBytes = 50;   // normal, 3 corners (12 floats) + uint16 attribute

float readLittleFloat(const unsigned char* p) {
  const std::uint32_t bits =
      static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
      (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

bool startsWithSolid(std::string_view bytes) {
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && bytes.substr(first, 5) == "solid";
}

void readBinary(std::string_view bytes, std::size_t facets, RawMesh& mesh) {
  mesh.variant = "binary";
  mesh.vertices.reserve(3 * facets);
  mesh.triangles.reserve(facets);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + kHeaderBytes;
  for (std::size_t f = 0; f < facets; ++f, data += kFacetBytes) {
    const int base = static_cast<int>(mesh.vertices.size());
    for (int c = 0; c < 3; ++c) {
      const unsigned char* corner = data + 12 + 12 * c;  // the stored facet normal is skipped
      mesh.vertices.emplace_back(readLittleFloat(corner), readLittleFloat(corner + 4),
                                 readLittleFloat(corner + 8));
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  mesh.faces = facets;
}

bool readAscii(std::string_view bytes, RawMesh& mesh, std::string* why) {
  if (!looksLikeText(bytes)) return fail(why, "binary data after an ASCII 'solid' header");
  mesh.variant = "ascii";
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<long long> corners;
  bool in_solid = false, in_facet = false, ended = false;
  while (lines.next(line)) {
    splitTokens(line, tok);
    if (tok.empty()) continue;
    const std::string where = "line " + std::to_string(lines.lineNumber());
    const std::string_view key = tok[0];
    if (key == "solid") {
      in_solid = true;
      ended = false;
    } else if (!in_solid) {
      return fail(why, where + ": " + quoteToken(key) + " outside 'solid ... endsolid'");
    } else if (key == "facet") {
      if (in_facet) return fail(why, where + ": 'facet' inside an unfinished facet");
      in_facet = true;
      corners.clear();
    } else if (key == "vertex") {
      Eigen::Vector3f p;
      if (!in_facet || tok.size() != 4 || !parseFloat(tok[1], p.x()) ||
          !parseFloat(tok[2], p.y()) || !parseFloat(tok[3], p.z()))
        return fail(why, where + ": expected 'vertex x y z' inside a facet");
      corners.push_back(static_cast<long long>(mesh.vertices.size()));
      mesh.vertices.push_back(p);
    } else if (key == "endfacet") {
      if (!in_facet) return fail(why, where + ": 'endfacet' without 'facet'");
      if (corners.size() < 3)
        return fail(
            why, where + ": facet with " + std::to_string(corners.size()) + " vertices (needs 3)");
      mesh.addPolygon(corners.data(), corners.size());
      in_facet = false;
    } else if (key == "endsolid") {
      if (in_facet) return fail(why, where + ": 'endsolid' inside an unfinished facet");
      in_solid = false;
      ended = true;
    } else if (key != "outer" && key != "endloop") {
      return fail(why, where + ": unexpected " + quoteToken(key) + " in ASCII STL");
    }
  }
  if (!ended)
    return fail(why, "the file ends before 'endsolid' after " +
                         std::to_string(mesh.triangles.size()) + " facets (truncated?)");
  return true;
}

}  // namespace

bool readStl(std::string_view bytes, RawMesh& mesh, std::string* why) {
  // A binary file is recognised by its exact size; some binary exporters also begin the
  // comment with "solid", so the size test comes first.
  std::size_t facets = 0;
  if (bytes.size() >= kHeaderBytes) {
    const auto* count = reinterpret_cast<const unsigned char*>(bytes.data()) + 80;
    facets = static_cast<std::size_t>(count[0]) | (static_cast<std::size_t>(count[1]) << 8) |
             (static_cast<std::size_t>(count[2]) << 16) |
             (static_cast<std::size_t>(count[3]) << 24);
    if (kHeaderBytes + kFacetBytes * facets == bytes.size()) {
      readBinary(bytes, facets, mesh);
      return true;
    }
  }
  if (startsWithSolid(bytes)) return readAscii(bytes, mesh, why);
  if (bytes.size() < kHeaderBytes)
    return fail(why, "only " + std::to_string(bytes.size()) +
                         " bytes: too short for binary STL (84-byte header) and not ASCII "
                         "('solid ...')");
  return fail(why, "not a valid STL file: as binary STL the header announces " +
                       std::to_string(facets) + " facets, which need " +
                       std::to_string(kHeaderBytes + kFacetBytes * facets) +
                       " bytes, but the file has " + std::to_string(bytes.size()) +
                       " (truncated or not STL), and it does not start with 'solid'");
}

}  // namespace pcl_spinrec::io_detail
