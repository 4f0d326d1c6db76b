// Writes the seed corpora of the fuzz targets: tiny meshes and clouds in every format the
// loaders read (written here, byte by byte, or by our PLY writer and PCL's PCD writer), the
// simulator's preset scenes, and seeded random bytes for the structured targets.
//
//   pcl_spinrec_fuzz_seeds OUT_DIR     -> OUT_DIR/<target>/seed_*
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/scan_io.h"
#include "pcl_spinrec/simulation/scene_description.h"

namespace fs = std::filesystem;

namespace {

// Extension selectors of fuzz_mesh_load (byte 0 & 7) and fuzz_cloud_load (byte 0 & 3: PCD, PLY,
// XYZ, PTS).
enum MeshFormat : std::uint8_t { kPly = 0, kObj = 1, kStl = 2, kOff = 3, kVtk = 4, kPcd = 5 };

struct Soup {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> f;
};

// A unit cube (12 triangles, closed) and a tetrahedron.
Soup cube() {
  Soup s;
  for (int i = 0; i < 8; ++i) s.v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : faces) s.f.emplace_back(t[0], t[1], t[2]);
  return s;
}
Soup tetrahedron() {
  Soup s;
  s.v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  s.f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return s;
}

bool writeFile(const fs::path& path, std::uint8_t selector, const std::string& body,
               bool with_selector = true) {
  std::ofstream out(path, std::ios::binary);
  if (with_selector) out.put(static_cast<char>(selector));
  out << body;
  return static_cast<bool>(out);
}

std::string readBack(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string obj(const Soup& s, bool quads) {
  std::ostringstream o;
  o << "# seed\n";
  for (const auto& v : s.v) o << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& v : s.v) o << "vn " << v.x() - 0.5f << ' ' << v.y() - 0.5f << ' ' << 1 << '\n';
  if (quads) {
    o << "f 1//1 2//2 4//4 3//3\nf -1 -2 -3\n";
  } else {
    for (const auto& t : s.f) o << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  return o.str();
}

std::string off(const Soup& s, bool colour) {
  std::ostringstream o;
  o << (colour ? "COFF\n" : "OFF\n") << s.v.size() << ' ' << s.f.size() << " 0\n";
  for (const auto& v : s.v) {
    o << v.x() << ' ' << v.y() << ' ' << v.z();
    if (colour) o << " 255 0 0 255";
    o << '\n';
  }
  for (const auto& t : s.f) o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return o.str();
}

Eigen::Vector3f faceNormal(const Soup& s, const Eigen::Vector3i& t) {
  return (s.v[t[1]] - s.v[t[0]]).cross(s.v[t[2]] - s.v[t[0]]).normalized();
}

std::string stlAscii(const Soup& s) {
  std::ostringstream o;
  o << "solid seed\n";
  for (const auto& t : s.f) {
    const Eigen::Vector3f n = faceNormal(s, t);
    o << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k)
      o << "   vertex " << s.v[t[k]].x() << ' ' << s.v[t[k]].y() << ' ' << s.v[t[k]].z() << '\n';
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid seed\n";
  return o.str();
}

std::string stlBinary(const Soup& s) {
  std::string o(80, ' ');
  std::memcpy(o.data(), "seed binary stl", 15);
  auto put = [&o](const void* p, std::size_t n) { o.append(static_cast<const char*>(p), n); };
  const auto count = static_cast<std::uint32_t>(s.f.size());
  put(&count, 4);
  for (const auto& t : s.f) {
    const Eigen::Vector3f n = faceNormal(s, t);
    put(n.data(), 12);
    for (int k = 0; k < 3; ++k) put(s.v[t[k]].data(), 12);
    const std::uint16_t attributes = 0;
    put(&attributes, 2);
  }
  return o;
}

std::string vtk(const Soup& s) {
  std::ostringstream o;
  o << "# vtk DataFile Version 3.0\nseed\nASCII\nDATASET POLYDATA\nPOINTS " << s.v.size()
    << " float\n";
  for (const auto& v : s.v) o << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  o << "POLYGONS " << s.f.size() << ' ' << 4 * s.f.size() << '\n';
  for (const auto& t : s.f) o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return o.str();
}

std::string plyCloudAscii() {
  return "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
         "end_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 2\n";
}

// A 4 x 3 organized grid (one NaN), or 5 unorganized points with normals, through PCL's writer.
void pcdSeeds(const fs::path& dir, const char* prefix, bool with_selector, std::uint8_t selector,
              int* count) {
  pcl::PointCloud<pcl::PointXYZ> grid(4, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) grid.at(c, r) = pcl::PointXYZ(0.1f * c, 0.1f * r, 1.f);
  grid.at(2, 1).x = std::numeric_limits<float>::quiet_NaN();
  grid.is_dense = false;
  grid.sensor_origin_ = Eigen::Vector4f(0.f, 0.f, 0.f, 1.f);
  pcl::PointCloud<pcl::PointNormal> points;
  for (int i = 0; i < 5; ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = Eigen::Vector3f(0.1f * i, 0.05f * i * i, 0.f);
    p.getNormalVector3fMap() = Eigen::Vector3f(0.f, 0.f, 1.f);
    p.curvature = 0.f;
    points.push_back(p);
  }
  const fs::path scratch = dir / "scratch.pcd";
  pcl::PCDWriter writer;
  for (int mode = 0; mode < 3; ++mode) {
    for (int which = 0; which < 2; ++which) {
      const int rc = which == 0
                         ? (mode == 0   ? writer.writeASCII(scratch.string(), grid)
                            : mode == 1 ? writer.writeBinary(scratch.string(), grid)
                                        : writer.writeBinaryCompressed(scratch.string(), grid))
                         : (mode == 0   ? writer.writeASCII(scratch.string(), points)
                            : mode == 1 ? writer.writeBinary(scratch.string(), points)
                                        : writer.writeBinaryCompressed(scratch.string(), points));
      if (rc != 0) continue;
      writeFile(dir / (std::string(prefix) + std::to_string((*count)++)), selector,
                readBack(scratch), with_selector);
    }
  }
  fs::remove(scratch);
}

void randomSeeds(const fs::path& dir, int count, std::size_t max_size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    const std::size_t size = 16 + rng() % max_size;
    std::string bytes(size, '\0');
    for (auto& b : bytes) b = static_cast<char>(rng() & 0xff);
    writeFile(dir / ("seed_random_" + std::to_string(i)), 0, bytes, false);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " OUT_DIR\n";
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* target :
       {"fuzz_mesh_load", "fuzz_cloud_load", "fuzz_scan_load", "fuzz_e57_load", "fuzz_scene_json",
        "fuzz_resample", "fuzz_spin_image", "fuzz_recognizer"})
    fs::create_directories(root / target);

  // Meshes: each format of each soup, with the default options (selector high bits 0) and one
  // variant with other options so both option paths start covered.
  const fs::path mesh_dir = root / "fuzz_mesh_load";
  int n = 0;
  for (const Soup& s : {cube(), tetrahedron()}) {
    const pcl_spinrec::TriangleMesh mesh(s.v, s.f);
    for (bool binary : {false, true}) {
      const fs::path ply = mesh_dir / "scratch.ply";
      std::string error;
      if (!pcl_spinrec::saveMeshPLY(ply.string(), mesh, binary, &error)) {
        std::cerr << error << '\n';
        return 1;
      }
      writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kPly, readBack(ply));
      fs::remove(ply);
    }
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kObj, obj(s, false));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kObj | 0x30, obj(s, true));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kStl, stlAscii(s));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kStl | 0x48, stlBinary(s));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kOff, off(s, false));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kOff | 0x80, off(s, true));
    writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kVtk, vtk(s));
  }
  writeFile(mesh_dir / ("seed_" + std::to_string(n++)), kPly, plyCloudAscii());
  pcdSeeds(mesh_dir, "seed_pcd_", true, kPcd, &n);

  // Clouds: PLY (selector 1) and PCD (selector 0).
  const fs::path cloud_dir = root / "fuzz_cloud_load";
  int c = 0;
  writeFile(cloud_dir / ("seed_" + std::to_string(c++)), 1, plyCloudAscii());
  {
    const pcl_spinrec::TriangleMesh mesh(tetrahedron().v, tetrahedron().f);
    const fs::path ply = cloud_dir / "scratch.ply";
    if (pcl_spinrec::saveMeshPLY(ply.string(), mesh, true))
      writeFile(cloud_dir / ("seed_" + std::to_string(c++)), 1, readBack(ply));
    fs::remove(ply);
  }
  pcdSeeds(cloud_dir, "seed_pcd_", true, 0, &c);
  // ASCII clouds (selectors 2 and 6: XYZ, automatic and given shift; 3: PTS): the column counts
  // the reader tells apart, a georeferenced cloud, comments and commas.
  for (const std::uint8_t selector : {std::uint8_t{2}, std::uint8_t{6}})
    for (const char* text : {"0 0 0\n1 0 0\n0 1 0\n", "0 0 0 0 0 1\n1 0 0 0 0.6 0.8\n",
                             "# x y z i r g b nx ny nz\n0 0 0 1 2 3 4 1 0 0\n1,1,1,5,6,7,8,0,1,0\n",
                             "600000.125 5000000.5 300.25 0.5\n600000.375 5000000.75 300.5 0.25\n"})
      writeFile(cloud_dir / ("seed_" + std::to_string(c++)), selector, text);
  writeFile(cloud_dir / ("seed_" + std::to_string(c++)), 3,
            "2\n0 0 0 -1200 10 20 30\n1 1 1 5 10 20 30\n");

  // Scanner formats: PTX (selector bit 0 clear) of one and of two small scans, LAS (bit 0 set)
  // at georeferenced coordinates; as clouds (bit 1 clear) and meshes (bit 1 set), shift
  // automatic (bit 4 clear) and given.
  const fs::path scan_dir = root / "fuzz_scan_load";
  int t = 0;
  {
    pcl_spinrec::PtxScan grid;
    grid.columns = 4;
    grid.rows = 3;
    for (std::size_t k = 0; k < 12; ++k)
      grid.points.emplace_back(3.0, 0.01 * double(k / 3), 0.01 * double(k % 3));
    grid.points[4] = Eigen::Vector3d::Constant(std::nan(""));
    pcl_spinrec::PtxScan moved = grid;
    moved.registration.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);
    moved.scanner = Eigen::Vector3d(1, 2, 3);
    for (auto& p : moved.points) p += Eigen::Vector3d(1, 2, 3);
    std::vector<Eigen::Vector3d> geo;
    for (int k = 0; k < 6; ++k) geo.emplace_back(6e5 + 0.01 * k, 5e6 - 0.02 * k, 100.0 + k);
    const fs::path scratch = scan_dir / "scratch";
    // (PTX?, two scans?)
    const std::vector<std::pair<bool, bool>> files = {{true, false}, {true, true}, {false, false}};
    for (const auto& [ptx, two] : files) {
      std::string error;
      std::vector<pcl_spinrec::PtxScan> scans = {grid};
      if (two) scans.push_back(moved);
      const bool ok = ptx ? pcl_spinrec::savePTX(scratch.string(), scans, &error)
                          : pcl_spinrec::saveLAS(scratch.string(), geo, 1e-3, nullptr, &error);
      if (!ok) {
        std::cerr << error << '\n';
        return 1;
      }
      const std::string bytes = readBack(scratch);
      const std::uint8_t format = ptx ? 0 : 1;
      for (std::uint8_t options : {0x00, 0x02, 0x06, 0x12})
        writeFile(scan_dir / ("seed_" + std::to_string(t++)), format | options, bytes);
      fs::remove(scratch);
    }
  }

  // E57: a grid scan with a pose (double coordinates), and two scans with scaled-integer
  // coordinates and intensity; selector bit 0 set (pages resealed after a mutation) and clear,
  // as clouds and meshes, all scans and one.
  const fs::path e57_dir = root / "fuzz_e57_load";
  {
    pcl_spinrec::E57Scan grid;
    grid.columns = 4;
    grid.rows = 3;
    for (std::size_t k = 0; k < 12; ++k)
      grid.points.emplace_back(3.0, 0.01 * double(k % 4), 0.01 * double(k / 4));
    grid.points[5] = Eigen::Vector3d::Constant(std::nan(""));
    grid.pose.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);
    for (auto& p : grid.points) p += Eigen::Vector3d(1, 2, 3);
    pcl_spinrec::E57Scan list;
    for (int k = 0; k < 6; ++k) list.points.emplace_back(6e5 + 0.01 * k, 5e6 - 0.02 * k, 1.0 * k);
    list.intensity.assign(6, 0.5f);
    const fs::path scratch = e57_dir / "scratch";
    int e = 0;
    for (const bool two : {false, true}) {
      pcl_spinrec::E57WriteOptions options;
      options.scaled_integer_step = two ? 1e-3 : 0.0;
      std::vector<pcl_spinrec::E57Scan> scans = {grid};
      if (two) scans.push_back(list);
      std::string error;
      if (!pcl_spinrec::saveE57(scratch.string(), scans, options, &error)) {
        std::cerr << error << '\n';
        return 1;
      }
      const std::string bytes = readBack(scratch);
      for (std::uint8_t selector : {0x01, 0x00, 0x03, 0x05, 0x09})
        writeFile(e57_dir / ("seed_" + std::to_string(e++)), selector, bytes);
      // The intensity declared a String (skipped by the reader), the same length of XML; the
      // pages resealed by the target (selector bit 0).
      const std::string from = "<intensity type=\"Float\" precision=\"single\"/>";
      std::string to = "<intensity type=\"String\"";
      to += std::string(from.size() - to.size() - 2, ' ') + "/>";
      if (const std::size_t at = bytes.find(from); at != std::string::npos) {
        std::string labelled = bytes;
        labelled.replace(at, from.size(), to);
        writeFile(e57_dir / ("seed_" + std::to_string(e++)), 0x01, labelled);
      }
      fs::remove(scratch);
    }
  }

  // Scenes: the compiled-in presets and a minimal scene.
  const fs::path scene_dir = root / "fuzz_scene_json";
  for (const std::string& name : pcl_spinrec::presetNames()) {
    std::string text;
    if (pcl_spinrec::presetJson(name, text))
      writeFile(scene_dir / ("seed_" + name), 0, text, false);
  }
  writeFile(scene_dir / "seed_minimal", 0,
            "{\"name\": \"m\", \"units\": \"m\", \"objects\": [{\"name\": \"a\", \"model\": "
            "\"box\", \"size\": [1, 1, 1], \"position\": [3, 0, 0]}]}",
            false);

  randomSeeds(root / "fuzz_resample", 16, 200, 1);
  randomSeeds(root / "fuzz_spin_image", 16, 600, 2);
  randomSeeds(root / "fuzz_recognizer", 16, 800, 3);
  std::cerr << "seeds: " << n << " meshes, " << c << " clouds, " << t << " scans, "
            << pcl_spinrec::presetNames().size() + 1 << " scenes, 48 random\n";
  return 0;
}
