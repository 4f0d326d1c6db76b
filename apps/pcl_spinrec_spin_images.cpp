// pcl_spinrec_spin_images: computes spin images (paper §3.1, Eq. (1)) at chosen points of a mesh
// or point cloud and writes PNG tiles of the full image and of every level of its Haar
// multiresolution representation (§4.4), i.e. what the paper's Fig. 6 / Fig. 7 show.
//
// For each point i it writes into --output-dir:
//   spin_<i>_full.png          the full W x W image (level 0)
//   spin_<i>_level<L>.png      the block-averaged image of level L = 1..log2(W), same tile size
//   spin_<i>_mrr.png           all of them side by side, finest left
// Tiles are drawn with beta (height along the normal) upwards and alpha (distance from the
// normal axis) to the right; each tile is scaled to its own maximum, dark = high.
//
// Exit codes: 0 images written, 1 no valid spin image at any requested point, 2 bad usage/input.
#include <pcl/PolygonMesh.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/png_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_spinrec/core/haar.h"
#include "pcl_spinrec/core/spin_image.h"
#include "pcl_spinrec/core/triangle_mesh.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace pcl_spinrec;

namespace {

constexpr int kExitOk = 0, kExitNoImage = 1, kExitUsage = 2;

int usageError(const std::string& message) {
  std::cerr << "pcl_spinrec_spin_images: " << message << "\n"
            << "Run 'pcl_spinrec_spin_images --help' for the options.\n";
  return kExitUsage;
}

/// Oriented points read from the file, and the default bin size they suggest.
struct Surface {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // NaN where unknown
  double resolution = 0;                 // mesh: median edge length; cloud: sampling interval
  std::string kind;                      // "mesh" or "cloud"
};

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool hasField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  return pcl::getFieldIndex(cloud, name) >= 0;
}

/// Mesh: vertices + area-weighted vertex normals (TriangleMesh), polygons fan-triangulated.
bool surfaceFromMesh(const pcl::PolygonMesh& mesh, Surface* out, std::string* error) {
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(mesh.cloud, xyz);
  std::vector<Eigen::Vector3f> vertices(xyz.size());
  for (std::size_t i = 0; i < xyz.size(); ++i) vertices[i] = xyz[i].getVector3fMap();
  std::vector<Eigen::Vector3i> triangles;
  const int n = static_cast<int>(vertices.size());
  for (const pcl::Vertices& poly : mesh.polygons) {
    const auto& v = poly.vertices;
    for (std::size_t k = 2; k < v.size(); ++k) {
      const Eigen::Vector3i t(static_cast<int>(v[0]), static_cast<int>(v[k - 1]),
                              static_cast<int>(v[k]));
      if (t.minCoeff() < 0 || t.maxCoeff() >= n) continue;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      if (!vertices[t[0]].allFinite() || !vertices[t[1]].allFinite() || !vertices[t[2]].allFinite())
        continue;
      triangles.push_back(t);
    }
  }
  if (triangles.empty()) {
    *error = "the mesh has no valid triangle";
    return false;
  }
  TriangleMesh tm(vertices, triangles);
  tm.computeVertexNormals();
  out->points = tm.vertices();
  out->normals = tm.normals();
  out->resolution = tm.resolution();
  out->kind = "mesh";
  return true;
}

/// Cloud: the file's normals when it has them, else pcl::NormalEstimationOMP oriented toward the
/// viewpoint (the PCD's VIEWPOINT) (k nearest neighbours, or a radius when normal_radius > 0).
bool surfaceFromCloud(const pcl::PCLPointCloud2& blob, const Eigen::Vector3f& viewpoint,
                      int normal_k, double normal_radius, Surface* out, std::string* error) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::fromPCLPointCloud2(blob, *xyz);
  if (xyz->empty()) {
    *error = "the cloud has no points";
    return false;
  }
  out->points.resize(xyz->size());
  for (std::size_t i = 0; i < xyz->size(); ++i) out->points[i] = (*xyz)[i].getVector3fMap();
  out->normals.assign(xyz->size(), Eigen::Vector3f::Constant(NAN));
  if (hasField(blob, "normal_x") && hasField(blob, "normal_y") && hasField(blob, "normal_z")) {
    pcl::PointCloud<pcl::Normal> normals;
    pcl::fromPCLPointCloud2(blob, normals);
    for (std::size_t i = 0; i < normals.size(); ++i)
      out->normals[i] = normals[i].getNormalVector3fMap();
  } else {
    // Only finite points go to the estimator (NaN pixels of organized grids are dropped, and the
    // cloud is flattened so no OrganizedNeighbor search is chosen).
    pcl::PointCloud<pcl::PointXYZ>::Ptr finite(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<std::size_t> back;
    for (std::size_t i = 0; i < xyz->size(); ++i) {
      if (!out->points[i].allFinite()) continue;
      finite->push_back((*xyz)[i]);
      back.push_back(i);
    }
    if (finite->size() < 3) {
      *error = "the cloud has fewer than 3 finite points";
      return false;
    }
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(finite);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
    if (normal_radius > 0) {
      ne.setRadiusSearch(normal_radius);
    } else {
      ne.setKSearch(normal_k);
    }
    ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    for (std::size_t k = 0; k < normals.size(); ++k)
      out->normals[back[k]] = normals[k].getNormalVector3fMap();
  }
  out->resolution = estimateSamplingInterval(out->points);
  out->kind = "cloud";
  return true;
}

bool loadSurface(const std::string& path, int normal_k, double normal_radius, Surface* out,
                 std::string* error) {
  if (!fs::exists(path)) {
    *error = "'" + path + "' does not exist";
    return false;
  }
  const std::string ext = lowerExtension(path);
  std::string why;
  bool ok = false;
  if (ext == ".pcd") {
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    if (pcl::io::loadPCDFile(path, blob, origin, orientation) != 0) {
      why = "PCL could not read it as PCD";
    } else {
      ok = surfaceFromCloud(blob, origin.head<3>(), normal_k, normal_radius, out, &why);
    }
  } else if (ext == ".ply" || ext == ".obj") {
    pcl::PolygonMesh mesh;
    const int rc =
        ext == ".ply" ? pcl::io::loadPLYFile(path, mesh) : pcl::io::loadOBJFile(path, mesh);
    if (rc < 0) {
      why = "PCL could not read it";
    } else if (mesh.polygons.empty()) {
      // A PLY without faces is a point cloud; its viewpoint is unknown, use the origin.
      ok =
          surfaceFromCloud(mesh.cloud, Eigen::Vector3f::Zero(), normal_k, normal_radius, out, &why);
    } else {
      ok = surfaceFromMesh(mesh, out, &why);
    }
  } else {
    why = "unknown extension '" + ext + "' (use .pcd, .ply or .obj)";
  }
  if (!ok) *error = "cannot use '" + path + "': " + why;
  return ok;
}

/// Parses "3,17,42" into indices.
bool parseIndices(const std::string& text, std::vector<long>* out) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (!end || *end != '\0' || v < 0) return false;
    out->push_back(v);
  }
  return !out->empty();
}

/// A grey tile: `rows` x `cols` values (row-major) drawn as `rows*scale` x `cols*scale` pixels
/// (row 0 at the bottom), dark = high, scaled to the tile's own maximum.
struct Tile {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;
};

Tile drawTile(const std::vector<float>& values, int rows, int cols, int scale) {
  Tile t;
  t.width = cols * scale;
  t.height = rows * scale;
  t.pixels.assign(static_cast<std::size_t>(t.width) * t.height, 255);
  float max_v = 0;
  for (float v : values) max_v = std::max(max_v, v);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float v = values[static_cast<std::size_t>(r) * cols + c];
      const float f = max_v > 0 ? std::max(0.f, v) / max_v : 0.f;
      const auto grey = static_cast<unsigned char>(std::lround(255.0 * (1.0 - f)));
      const int y0 = (rows - 1 - r) * scale;
      for (int y = y0; y < y0 + scale; ++y)
        std::fill_n(t.pixels.begin() + static_cast<std::ptrdiff_t>(y) * t.width + c * scale, scale,
                    grey);
    }
  }
  return t;
}

/// Tiles next to each other, separated by a grey gap.
Tile strip(const std::vector<Tile>& tiles, int gap) {
  Tile s;
  for (const Tile& t : tiles) {
    s.width += t.width + (s.width > 0 ? gap : 0);
    s.height = std::max(s.height, t.height);
  }
  s.pixels.assign(static_cast<std::size_t>(s.width) * s.height, 128);
  int x0 = 0;
  for (const Tile& t : tiles) {
    for (int y = 0; y < t.height; ++y)
      std::copy_n(t.pixels.begin() + static_cast<std::ptrdiff_t>(y) * t.width, t.width,
                  s.pixels.begin() + static_cast<std::ptrdiff_t>(y) * s.width + x0);
    x0 += t.width + gap;
  }
  return s;
}

void writeTile(const fs::path& path, const Tile& t) {
  pcl::io::saveCharPNGFile(path.string(), t.pixels.data(), t.width, t.height, 1);
}

/// The command line.
struct Options {
  std::string input, output_dir = ".", indices_text, layout_name = "johnson";
  int random_count = 4, width = 16, min_points = 4, scale = 0, normal_k = 12;
  unsigned seed = 1;
  float bin_size = 0, support_angle = 60;
  double normal_radius = 0;
};

/// Returned by the steps of main() when the run goes on (any other value is the exit code).
constexpr int kContinue = -1;

void addOptions(po::options_description& options, Options& o) {
  // clang-format off
  options.add_options()
    ("help,h", "this help")
    ("input", po::value(&o.input),
     "mesh (.ply/.obj with faces) or cloud (.pcd, .ply without faces)")
    ("output-dir,o", po::value(&o.output_dir)->default_value(o.output_dir), "where the PNGs go")
    ("indices,i", po::value(&o.indices_text), "comma-separated point indices, e.g. 10,200,3000")
    ("random,n", po::value(&o.random_count)->default_value(o.random_count),
     "without --indices: this many random points with a finite normal")
    ("seed", po::value(&o.seed)->default_value(o.seed), "seed of the random choice")
    ("layout", po::value(&o.layout_name)->default_value(o.layout_name),
     "johnson (W x W, with MRR levels) or pcl (pcl::SpinImageEstimation's (W+1) x (2W+1))")
    ("width,w", po::value(&o.width)->default_value(o.width),
     "image width W (johnson: a power of two)")
    ("bin-size,b", po::value(&o.bin_size)->default_value(o.bin_size),
     "bin size in input units; 0 = mesh resolution (median edge) or cloud sampling interval")
    ("support-angle,a", po::value(&o.support_angle)->default_value(o.support_angle),
     "support angle in degrees (johnson: 180 = off; pcl: 90 = off)")
    ("min-points", po::value(&o.min_points)->default_value(o.min_points),
     "fewer support points give no image")
    ("normal-k", po::value(&o.normal_k)->default_value(o.normal_k),
     "clouds without normals: neighbours for NormalEstimation")
    ("normal-radius", po::value(&o.normal_radius)->default_value(o.normal_radius),
     "clouds without normals: radius for NormalEstimation instead of k (input units)")
    ("scale", po::value(&o.scale)->default_value(o.scale),
     "pixels per full-resolution bin; 0 = 256 / W");
  // clang-format on
}

/// Parses the options: kContinue, or the exit code (--help, bad usage).
int parseOptions(int argc, char** argv, Options& o) {
  po::options_description options("pcl_spinrec_spin_images [options] <mesh-or-cloud>");
  addOptions(options, o);
  po::positional_options_description positional;
  positional.add("input", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(options).positional(positional).run(),
              vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return kExitOk;
  }
  if (o.input.empty()) return usageError("no input file given");
  return kContinue;
}

/// The spin image parameters of the options (all but the bin size, which may come from the
/// input); resolves --scale 0. kContinue, or the exit code.
int spinImageParams(Options& o, SpinImageParams& params) {
  if (o.layout_name == "johnson") {
    params.layout = SpinImageLayout::kJohnson;
    params.store_mrr = true;
  } else if (o.layout_name == "pcl") {
    params.layout = SpinImageLayout::kPcl;
  } else {
    return usageError("--layout must be 'johnson' or 'pcl', got '" + o.layout_name + "'");
  }
  params.image_width = o.width;
  params.support_angle_deg = o.support_angle;
  params.min_support_points = o.min_points;
  if (o.scale <= 0) o.scale = std::max(1, 256 / std::max(1, o.width));
  if (o.scale > 64) return usageError("--scale must be at most 64");
  if (o.normal_k < 3) return usageError("--normal-k must be at least 3");
  if (o.bin_size < 0 || !std::isfinite(o.bin_size)) return usageError("--bin-size must be >= 0");
  return kContinue;
}

/// The points to image: --indices, or --random ones (sorted) among those with a finite normal.
/// kContinue, or the exit code.
int choosePoints(const Options& o, const Surface& surface, std::vector<long>& chosen) {
  if (!o.indices_text.empty()) {
    if (!parseIndices(o.indices_text, &chosen))
      return usageError("--indices must be comma-separated non-negative integers");
    for (long i : chosen) {
      if (i >= static_cast<long>(surface.points.size())) {
        return usageError("index " + std::to_string(i) + " is out of range (the input has " +
                          std::to_string(surface.points.size()) + " points)");
      }
    }
    return kContinue;
  }
  std::vector<long> usable;
  for (std::size_t i = 0; i < surface.points.size(); ++i)
    if (surface.points[i].allFinite() && surface.normals[i].allFinite())
      usable.push_back(static_cast<long>(i));
  if (usable.empty()) return usageError("no point of the input has a finite normal");
  std::mt19937 rng(o.seed);
  std::shuffle(usable.begin(), usable.end(), rng);
  usable.resize(std::min<std::size_t>(usable.size(), static_cast<std::size_t>(o.random_count)));
  std::sort(usable.begin(), usable.end());
  chosen = usable;
  return kContinue;
}

SpinImageBatchResult spinImagesAt(const Surface& surface, const std::vector<long>& chosen,
                                  const SpinImageParams& params) {
  std::vector<Eigen::Vector3f> keys, key_normals;
  for (long i : chosen) {
    keys.push_back(surface.points[i]);
    key_normals.push_back(surface.normals[i]);
  }
  return computeSpinImages(surface.points, surface.normals, keys, key_normals, params);
}

/// The PNGs of the spin image `d` (`size` values) of point `index`, named `stem`_*.png.
void writeImages(const float* d, int size, long index, const std::string& stem,
                 const SpinImageParams& params, int width, int scale) {
  std::vector<Tile> tiles;
  if (params.layout == SpinImageLayout::kPcl) {
    // PCL rows are alpha, columns beta: transpose so that beta is vertical as for Johnson.
    const int rows = params.rows(), cols = params.cols();
    std::vector<float> t(static_cast<std::size_t>(size));
    for (int a = 0; a < rows; ++a)
      for (int b = 0; b < cols; ++b) t[static_cast<std::size_t>(b) * rows + a] = d[a * cols + b];
    tiles.push_back(drawTile(t, cols, rows, scale));
    writeTile(stem + "_full.png", tiles[0]);
    std::printf("point %ld: wrote %s_full.png\n", index, stem.c_str());
    return;
  }
  const int levels = haarLevels(width);
  for (int level = 0; level <= levels; ++level) {
    const int side = width >> level;
    std::vector<float> img(static_cast<std::size_t>(side) * side);
    reconstructLevel(d, width, level, img.data());
    tiles.push_back(drawTile(img, side, side, scale << level));
    writeTile(level == 0 ? stem + "_full.png" : stem + "_level" + std::to_string(level) + ".png",
              tiles.back());
  }
  writeTile(stem + "_mrr.png", strip(tiles, std::max(2, scale / 2)));
  std::printf("point %ld: wrote %s_full.png, _level1..%d.png, _mrr.png\n", index, stem.c_str(),
              levels);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parseOptions(argc, argv, o); code != kContinue) return code;
  SpinImageParams params;
  if (const int code = spinImageParams(o, params); code != kContinue) return code;

  Surface surface;
  std::string error;
  if (!loadSurface(o.input, o.normal_k, o.normal_radius, &surface, &error))
    return usageError(error);
  params.bin_size = o.bin_size > 0 ? o.bin_size : static_cast<float>(surface.resolution);
  std::string why;
  if (!params.validate(&why)) return usageError(why);
  std::vector<long> chosen;
  if (const int code = choosePoints(o, surface, chosen); code != kContinue) return code;

  const SpinImageBatchResult result = spinImagesAt(surface, chosen, params);
  if (!result.ok) return usageError(result.error);
  std::error_code ec;
  fs::create_directories(o.output_dir, ec);
  if (ec) return usageError("cannot create '" + o.output_dir + "': " + ec.message());

  std::printf("%s: %zu points (%s), layout %s, W = %d, bin size %g, support angle %g deg\n",
              o.input.c_str(), surface.points.size(), surface.kind.c_str(), o.layout_name.c_str(),
              o.width, params.bin_size, params.support_angle_deg);
  int written = 0;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const std::string stem =
        (fs::path(o.output_dir) / ("spin_" + std::to_string(chosen[k]))).string();
    if (!result.valid[k]) {
      std::printf("point %ld: no spin image (no finite normal or fewer than %d support points)\n",
                  chosen[k], params.min_support_points);
      continue;
    }
    const int size = result.descriptor_size;
    writeImages(result.descriptors.data() + k * static_cast<std::size_t>(size), size, chosen[k],
                stem, params, o.width, o.scale);
    ++written;
  }
  return written > 0 ? kExitOk : kExitNoImage;
}
