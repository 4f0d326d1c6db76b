// OFF (Object File Format, the CGAL meshes) and Wavefront OBJ: line-based text formats.
#include <limits>

#include "mesh_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {

bool fail(std::string* why, std::string message) {
  if (why) *why = std::move(message);
  return false;
}

void RawMesh::addPolygon(const long long* corners, std::size_t n) {
  ++faces;
  if (n < 3) {
    ++short_faces;
    return;
  }
  if (n > 3) ++polygons_triangulated;
  // Indices beyond int range are clamped to its ends: still out of range, so they are reported
  // and dropped like any other bad index (negative ones keep their value for the message).
  auto narrow = [](long long i) {
    constexpr long long lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
    return static_cast<int>(i < lo ? lo : (i > hi ? hi : i));
  };
  for (std::size_t k = 1; k + 1 < n; ++k)
    triangles.emplace_back(narrow(corners[0]), narrow(corners[k]), narrow(corners[k + 1]));
}

bool readOff(std::string_view bytes, RawMesh& mesh, std::string* why) {
  if (!looksLikeText(bytes))
    return fail(why,
                "binary data where an ASCII OFF file was expected (binary OFF is not supported)");
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> tok;
  // Next non-empty line with comments removed, split into tokens.
  auto nextTokens = [&]() {
    while (lines.next(line)) {
      splitTokens(stripComment(line), tok);
      if (!tok.empty()) return true;
    }
    return false;
  };
  if (!nextTokens()) return fail(why, "the file is empty");
  // A malformed last line is most likely a cut-off file.
  const auto cutHint = [&]() {
    return lines.rest().empty() ? std::string(" (the file ends here: truncated?)") : std::string();
  };
  // Header keyword: [ST][C][N]OFF; the counts may follow on the same line.
  const std::string_view key = tok[0];
  if (key.size() < 3 || key.substr(key.size() - 3) != "OFF" ||
      key.find_first_not_of("STCN") < key.size() - 3)
    return fail(why, "not an OFF file: the first line is " + quoteToken(key) +
                         ", expected OFF, COFF, NOFF or STOFF");
  if (tok.size() > 1 && tok[1] == "BINARY")
    return fail(why, "binary OFF is not supported; convert it to ASCII OFF or PLY");
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    if (!nextTokens()) return fail(why, "the file ends before the vertex and face counts");
    counts = tok;
  }
  long long num_v = 0, num_f = 0;
  if (counts.size() < 2 || !parseInt(counts[0], num_v) || !parseInt(counts[1], num_f) ||
      num_v < 0 || num_f < 0)
    return fail(why, "line " + std::to_string(lines.lineNumber()) +
                         ": expected 'numVertices numFaces numEdges'");
  // Every vertex line takes at least 6 bytes: refuse counts the file cannot hold.
  if (static_cast<unsigned long long>(num_v) + static_cast<unsigned long long>(num_f) >
      bytes.size())
    return fail(why, "the header announces " + std::to_string(num_v) + " vertices and " +
                         std::to_string(num_f) +
                         " faces, more than the file can hold (truncated?)");
  mesh.variant = std::string(key);
  mesh.vertices.reserve(static_cast<std::size_t>(num_v));
  for (long long v = 0; v < num_v; ++v) {
    if (!nextTokens())
      return fail(why, "the file ends after " + std::to_string(v) + " of " + std::to_string(num_v) +
                           " vertices (truncated?)");
    Eigen::Vector3f p;
    if (tok.size() < 3 || !parseFloat(tok[0], p.x()) || !parseFloat(tok[1], p.y()) ||
        !parseFloat(tok[2], p.z()))
      return fail(why, "line " + std::to_string(lines.lineNumber()) + ": vertex " +
                           std::to_string(v) + " is not 'x y z'" + cutHint());
    mesh.vertices.push_back(p);
  }
  std::vector<long long> corners;
  for (long long f = 0; f < num_f; ++f) {
    if (!nextTokens())
      return fail(why, "the file ends after " + std::to_string(f) + " of " + std::to_string(num_f) +
                           " faces (truncated?)");
    long long n = 0;
    if (!parseInt(tok[0], n) || n < 0 || static_cast<std::size_t>(n) + 1 > tok.size())
      return fail(why, "line " + std::to_string(lines.lineNumber()) + ": face " +
                           std::to_string(f) + " is not 'n i1 ... in'" + cutHint());
    corners.resize(static_cast<std::size_t>(n));
    for (long long k = 0; k < n; ++k)
      if (!parseInt(tok[static_cast<std::size_t>(k) + 1], corners[static_cast<std::size_t>(k)]))
        return fail(why, "line " + std::to_string(lines.lineNumber()) + ": face " +
                             std::to_string(f) + " has a non-integer index");
    // Tokens after the indices are an optional face colour.
    mesh.addPolygon(corners.data(), corners.size());
  }
  return true;
}

bool readObj(std::string_view bytes, RawMesh& mesh, std::string* why) {
  if (!looksLikeText(bytes)) return fail(why, "binary data where a text OBJ file was expected");
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<long long> corners;
  mesh.variant = "ascii";
  while (lines.next(line)) {
    splitTokens(stripComment(line), tok);
    if (tok.empty()) continue;
    const std::string where = "line " + std::to_string(lines.lineNumber());
    if (tok[0] == "v") {
      Eigen::Vector3f p;
      // "v x y z [w]" or the common colour extension "v x y z r g b": the first three count.
      if (tok.size() < 4 || !parseFloat(tok[1], p.x()) || !parseFloat(tok[2], p.y()) ||
          !parseFloat(tok[3], p.z()))
        return fail(why, where + ": vertex is not 'v x y z'");
      mesh.vertices.push_back(p);
    } else if (tok[0] == "f") {
      corners.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) {
        // "i", "i/t", "i//n" or "i/t/n": the position index comes first; negative is relative.
        const std::string_view index = tok[k].substr(0, tok[k].find('/'));
        long long i = 0;
        if (!parseInt(index, i) || i == 0)
          return fail(why, where + ": face index " + quoteToken(tok[k]) + " is not a vertex index");
        corners.push_back(i > 0 ? i - 1 : static_cast<long long>(mesh.vertices.size()) + i);
      }
      mesh.addPolygon(corners.data(), corners.size());
    }
    // vt, vn, g, o, s, usemtl, mtllib, l, p: not needed for the surface.
  }
  return true;
}

}  // namespace pcl_spinrec::io_detail
