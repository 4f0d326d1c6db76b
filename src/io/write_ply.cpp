// saveMeshPLY(): write under a temporary name, then rename, so a crash or a full disk never
// leaves a half-written mesh under the final name.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>

#include "io_common.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace pcl_spinrec {
namespace {

template <typename T>
void putLittle(std::ofstream& out, T value) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  if (first == 0)  // big-endian host
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  out.write(reinterpret_cast<const char*>(raw), sizeof(T));
}

void writeBody(std::ofstream& out, const TriangleMesh& mesh, bool binary) {
  const bool normals = mesh.hasNormals();
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment written by pcl_spinrec\n"
      << "element vertex " << mesh.numVertices() << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  out << "element face " << mesh.numTriangles() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  out << std::setprecision(std::numeric_limits<float>::max_digits10);
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices()[v];
    if (binary) {
      for (int k = 0; k < 3; ++k) putLittle(out, p[k]);
      if (normals)
        for (int k = 0; k < 3; ++k) putLittle(out, mesh.normals()[v][k]);
    } else {
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (normals) {
        const Eigen::Vector3f& n = mesh.normals()[v];
        out << ' ' << n.x() << ' ' << n.y() << ' ' << n.z();
      }
      out << '\n';
    }
  }
  for (const auto& tri : mesh.triangles()) {
    if (binary) {
      putLittle(out, static_cast<std::uint8_t>(3));
      for (int k = 0; k < 3; ++k) putLittle(out, static_cast<std::int32_t>(tri[k]));
    } else {
      out << "3 " << tri[0] << ' ' << tri[1] << ' ' << tri[2] << '\n';
    }
  }
}

}  // namespace

bool saveMeshPLY(const std::string& path, const TriangleMesh& mesh, bool binary,
                 std::string* error) {
  const std::string temp = path + ".tmp" + std::to_string(::getpid());
  auto failWith = [&](const std::string& problem) {
    std::remove(temp.c_str());
    if (error) *error = io_detail::errorMessage("saveMeshPLY", path, problem, "");
    return false;
  };
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return failWith("cannot create '" + temp + "' (does the folder exist? permissions?)");
    writeBody(out, mesh, binary);
    out.flush();
    if (!out) return failWith("writing failed (disk full?)");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0)
    return failWith("cannot rename '" + temp + "' to the final name");
  return true;
}

}  // namespace pcl_spinrec
