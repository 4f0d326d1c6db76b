// Legacy VTK POLYDATA (ASCII): our own reader, because VTK's (behind pcl::io::loadPolygonFile)
// crashes on truncated files. Reads POINTS, POLYGONS, TRIANGLE_STRIPS and point NORMALS, in both
// the classic cell layout ("n i0 i1 ...") and the VTK 5.1 OFFSETS/CONNECTIVITY layout.
#include "mesh_readers.h"
#include "text_scan.h"

namespace pcl_spinrec::io_detail {
namespace {

class VtkParser {
 public:
  VtkParser(std::string_view body, RawMesh& mesh, std::string* why)
      : tokens_(body), mesh_(mesh), why_(why), budget_(body.size()) {}

  bool run() {
    std::string_view key;
    while (next(key)) {
      if (key == "POINTS") {
        if (!readPoints()) return false;
      } else if (key == "POLYGONS" || key == "TRIANGLE_STRIPS") {
        if (!readCells(key == "TRIANGLE_STRIPS", true)) return false;
      } else if (key == "VERTICES" || key == "LINES") {
        if (!readCells(false, false)) return false;
      } else if (key == "POINT_DATA") {
        std::size_t n = 0;
        if (!readCount(n)) return false;
        if (!readPointData(n)) return false;
        break;  // other attributes are not needed
      } else if (key == "CELL_DATA" || key == "METADATA" || key == "FIELD") {
        break;
      } else {
        return fail(why_, "unexpected " + quoteToken(key) + " in a VTK POLYDATA file");
      }
    }
    if (mesh_.vertices.empty()) return fail(why_, "the VTK file has no POINTS");
    return true;
  }

 private:
  bool truncated(const char* what) {
    return fail(why_, std::string("the file ends inside ") + what + " (truncated?)");
  }
  bool readCount(std::size_t& n) {
    std::string_view tok;
    long long value = 0;
    if (!next(tok) || !parseInt(tok, value) || value < 0)
      return fail(why_, "expected a count, got " + quoteToken(tok));
    if (static_cast<unsigned long long>(value) > budget_)
      return fail(why_, "a count of " + std::to_string(value) +
                            " is more than the file can hold (corrupt or truncated)");
    n = static_cast<std::size_t>(value);
    return true;
  }
  bool readInt(long long& value, const char* what) {
    std::string_view tok;
    if (!next(tok)) return truncated(what);
    if (!parseInt(tok, value))
      return fail(why_, std::string("non-integer ") + quoteToken(tok) + " in " + what);
    return true;
  }
  bool readVector(Eigen::Vector3f& p, const char* what) {
    std::string_view tok;
    for (int k = 0; k < 3; ++k) {
      if (!next(tok)) return truncated(what);
      if (!parseFloat(tok, p[k]))
        return fail(why_, std::string("non-number ") + quoteToken(tok) + " in " + what);
    }
    return true;
  }

  bool readPoints() {
    std::size_t n = 0;
    std::string_view type;
    if (!readCount(n)) return false;
    if (!next(type)) return truncated("POINTS");
    mesh_.vertices.resize(n);
    for (auto& p : mesh_.vertices)
      if (!readVector(p, "POINTS")) return false;
    return true;
  }

  // Emits one cell: a polygon (fan), a triangle strip, or nothing (vertices, lines).
  void emit(const std::vector<long long>& cell, bool strip, bool surface) {
    if (!surface) return;
    if (!strip) {
      mesh_.addPolygon(cell.data(), cell.size());
      return;
    }
    for (std::size_t k = 0; k + 2 < cell.size(); ++k) {
      // Every other strip triangle is reversed to keep one winding.
      const long long tri[3] = {cell[k], cell[k + 1 + (k & 1)], cell[k + 2 - (k & 1)]};
      mesh_.addPolygon(tri, 3);
    }
  }

  bool readCells(bool strip, bool surface) {
    std::size_t num_cells = 0, size = 0;
    if (!readCount(num_cells) || !readCount(size)) return false;
    std::vector<long long> cell;
    std::string_view tok;
    const bool have_token = next(tok);
    if (have_token && tok == "OFFSETS") {
      // VTK 5.1: "OFFSETS type" + num_cells offsets, then "CONNECTIVITY type" + size indices.
      std::vector<long long> offsets(num_cells);
      if (!next(tok)) return truncated("OFFSETS");
      for (auto& o : offsets)
        if (!readInt(o, "OFFSETS")) return false;
      if (!next(tok) || tok != "CONNECTIVITY" || !next(tok))
        return fail(why_, "OFFSETS without CONNECTIVITY");
      std::vector<long long> connectivity(size);
      for (auto& c : connectivity)
        if (!readInt(c, "CONNECTIVITY")) return false;
      for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
        if (offsets[c] < 0 || offsets[c + 1] < offsets[c] ||
            offsets[c + 1] > static_cast<long long>(size))
          return fail(why_, "cell offsets are not increasing within CONNECTIVITY");
        cell.assign(connectivity.begin() + offsets[c], connectivity.begin() + offsets[c + 1]);
        emit(cell, strip, surface);
      }
      return true;
    }
    // Classic layout: num_cells records "n i0 ... i(n-1)", `size` integers in all.
    if (num_cells == 0) {
      if (have_token) pending_ = tok;  // the next section's keyword
      return true;
    }
    if (!have_token) return truncated("cells");
    std::size_t used = 0;
    for (std::size_t c = 0; c < num_cells; ++c) {
      long long n = 0;
      if (c == 0) {
        if (!parseInt(tok, n)) return fail(why_, "non-integer " + quoteToken(tok) + " in cells");
      } else if (!readInt(n, "cells")) {
        return false;
      }
      used += 1 + static_cast<std::size_t>(n < 0 ? 0 : n);
      if (n < 0 || used > size) return fail(why_, "cell sizes exceed the declared cell list size");
      cell.resize(static_cast<std::size_t>(n));
      for (auto& i : cell)
        if (!readInt(i, "cells")) return false;
      emit(cell, strip, surface);
    }
    return true;
  }

  bool readPointData(std::size_t n) {
    std::string_view key, name, type;
    if (!next(key) || key != "NORMALS") return true;  // only normals are used
    if (!next(name) || !next(type)) return truncated("NORMALS");
    if (n != mesh_.vertices.size())
      return fail(why_, "POINT_DATA count differs from the number of POINTS");
    mesh_.normals.resize(n);
    for (auto& normal : mesh_.normals)
      if (!readVector(normal, "NORMALS")) return false;
    return true;
  }

  // Token stream with one token of look-ahead (the classic/5.1 cell layouts differ after the
  // counts).
  bool next(std::string_view& token) {
    if (!pending_.empty()) {
      token = pending_;
      pending_ = {};
      return true;
    }
    return tokens_.next(token);
  }

  TokenReader tokens_;
  std::string_view pending_;
  RawMesh& mesh_;
  std::string* why_;
  std::size_t budget_;
};

}  // namespace

bool readVtk(std::string_view bytes, RawMesh& mesh, std::string* why) {
  LineReader lines(bytes);
  std::string_view line;
  if (!lines.next(line) || line.substr(0, 22) != "# vtk DataFile Version")
    return fail(why, "not a legacy VTK file: the first line is not '# vtk DataFile Version x.y'");
  std::string_view title, encoding, dataset;
  if (!lines.next(title) || !lines.next(encoding) || !lines.next(dataset))
    return fail(why, "the VTK header is incomplete (truncated?)");
  std::vector<std::string_view> tok;
  splitTokens(encoding, tok);
  if (tok.size() != 1 || !equalsIgnoreCase(tok[0], "ASCII"))
    return fail(why, "only ASCII legacy VTK is supported (this one is " + quoteToken(encoding) +
                         "); convert it to ASCII VTK or PLY");
  splitTokens(dataset, tok);
  if (tok.size() != 2 || tok[0] != "DATASET" || tok[1] != "POLYDATA")
    return fail(why, "only 'DATASET POLYDATA' is supported, got " + quoteToken(dataset));
  const std::string_view body = lines.rest();
  if (!looksLikeText(body)) return fail(why, "binary data in the body of an ASCII VTK file");
  mesh.variant = "ascii";
  return VtkParser(body, mesh, why).run();
}

}  // namespace pcl_spinrec::io_detail
