// loadMesh() on arbitrary bytes. Byte 0 picks the extension (so the same bytes reach every
// parser) and the load options; the rest is the file. Any crash, hang, leak or sanitizer report
// is a bug: a bad file must give false and a message.
#include <cstdint>
#include <string>

#include "fuzz_pcl_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace {
constexpr const char* kExtensions[] = {"ply", "obj", "stl", "off", "vtk", "pcd"};
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  const std::uint8_t selector = data[0];
  const std::string path =
      pcl_spinrec::fuzz::writeScratch(data + 1, size - 1, kExtensions[(selector & 7) % 6]);
  pcl_spinrec::MeshLoadOptions options;
  options.merge_coincident_vertices = (selector & 0x08) == 0;
  options.drop_out_of_range_faces = (selector & 0x10) != 0;
  using Orientation = pcl_spinrec::MeshLoadOptions::NormalOrientation;
  static constexpr Orientation kOrientations[] = {Orientation::kAuto, Orientation::kOutward,
                                                  Orientation::kTowardViewpoint,
                                                  Orientation::kKeepFile};
  options.orientation = kOrientations[(selector >> 5) & 3];
  if (selector & 0x80) options.viewpoint = Eigen::Vector3f(0.f, 0.f, 10.f);

  pcl_spinrec::TriangleMesh mesh;
  pcl_spinrec::MeshLoadReport report;
  std::string error;
  const bool ok = pcl_spinrec::loadMesh(path, mesh, options, &report, &error);
  // Contract: failure leaves the mesh empty and says why; success gives a consistent mesh.
  if (!ok && (!mesh.empty() || error.empty())) __builtin_trap();
  if (ok) {
    if (mesh.empty() || !mesh.hasNormals()) __builtin_trap();
    for (const auto& t : mesh.triangles())
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= mesh.numVertices()) __builtin_trap();
  }
  return 0;
}
