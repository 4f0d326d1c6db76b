#pragma once
// Private: parsers that turn a file's bytes into a raw vertex/triangle soup. Each returns false
// with the problem (without the path; loadMesh adds it) in *why. None prints, none throws, none
// trusts a count in a header before checking it against the bytes that are left.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pcl_spinrec::io_detail {

/// What a mesh file holds before cleaning.
struct RawMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  ///< per vertex from the file, or empty
  std::vector<Eigen::Vector3i> triangles;
  bool has_face_element = true;           ///< false for a PLY with no face element (a cloud)
  std::string variant;                    ///< e.g. "binary_little_endian", "ascii"
  std::size_t faces = 0;                  ///< faces read (before triangulation)
  std::size_t polygons_triangulated = 0;  ///< faces with more than 3 corners, fan-triangulated
  std::size_t short_faces = 0;            ///< faces with fewer than 3 corners (skipped)
  std::vector<std::string> warnings;

  /// Fan triangulation (0, i, i+1) of a polygon; counts faces with fewer than 3 corners.
  void addPolygon(const long long* corners, std::size_t n);
};

bool readOff(std::string_view bytes, RawMesh& mesh, std::string* why);
bool readObj(std::string_view bytes, RawMesh& mesh, std::string* why);
bool readStl(std::string_view bytes, RawMesh& mesh, std::string* why);
bool readPly(std::string_view bytes, RawMesh& mesh, std::string* why);
bool readVtk(std::string_view bytes, RawMesh& mesh, std::string* why);

/// Sets *why (when given) and returns false: `return fail(why, "...")`.
bool fail(std::string* why, std::string message);

}  // namespace pcl_spinrec::io_detail
