// pcl_spinrec_simulate_scan: simulates a terrestrial laser scan of a preset or a scene file and
// writes the scan mesh, the organised cloud, the models and the ground truth (issue 5).
//
//   pcl_spinrec_simulate_scan --preset case1 --out /tmp/case1
//   pcl_spinrec_simulate_scan --scene my_scene.json --out out --seed 3 --resolution-factor 0.5
//   pcl_spinrec_simulate_scan --preset room --add-model part.off --model-scale 0.2 --count 3 ...
//   pcl_spinrec_simulate_scan --benchmark-scene 31 --data-dir ../shared/data --out scene31
//   pcl_spinrec_simulate_scan --preset large_station --stream --out station   (108M rays)
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_spinrec/simulation/benchmark_scenes.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "pcl_spinrec/version.h"

namespace po = boost::program_options;
using namespace pcl_spinrec;

namespace {

// "a,b,c,d" -> four floats; false on anything else.
bool parseRegion(const std::string& text, Eigen::Vector4f& out) {
  std::stringstream in(text);
  std::string item;
  int k = 0;
  while (std::getline(in, item, ',')) {
    if (k >= 4) return false;
    try {
      std::size_t used = 0;
      out[k++] = std::stof(item, &used);
      if (used != item.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return k == 4 && out[2] > out[0] && out[3] > out[1];
}

// Progress bar on stderr, redrawn at most every 2%.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled) {}
  void operator()(double fraction) {
    if (!enabled_) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent < last_ + 2 && percent < 100) return;
    last_ = percent;
    std::fprintf(stderr, "\rscanning: %3d%%", percent);
    if (percent >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  int last_ = -2;
};

/// The command line.
struct Options {
  std::string preset, scene_file, out_dir, region_text, data_dir, scan_formats_text;
  std::vector<std::string> scan_formats;  ///< --scan-formats, split
  int benchmark_seed = 0;
  bool benchmark = false;      ///< --benchmark-scene given
  bool seed_defaulted = true;  ///< no --seed
  bool quiet = false;
  bool stream = false;  ///< --stream
  std::vector<std::string> add_models;
  SimulationOptions simulation;
  float model_scale = 1.f;
  int count = 1;
};

/// Returned by the steps of main() when the run goes on (any other value is the exit code).
constexpr int kContinue = -1;

void addOptions(po::options_description& desc, Options& o) {
  // clang-format off
  desc.add_options()
    ("help,h", "this help")
    ("list-presets", "print the compiled-in presets and exit")
    ("preset", po::value(&o.preset), "compiled-in scene: case1, case2, case3, distance_sweep, room, parts_list, "
     "large_station (needs --stream)")
    ("scene", po::value(&o.scene_file), "scene JSON file (format: scenes/README.md)")
    ("benchmark-scene", po::value(&o.benchmark_seed),
     "scene K (1-60) of the generalization benchmark (1-30 tuning split, 31-60 evaluation; "
     "noise seed K unless --seed is given); its object files are read from --data-dir")
    ("data-dir", po::value(&o.data_dir),
     "the shared data folder for --benchmark-scene and for scenes whose files are in it "
     "(\"files_from\": \"data_dir\", e.g. --preset parts_list; default: $PCL_SPINREC_DATA_DIR)")
    ("out", po::value(&o.out_dir), "output folder (created)")
    ("scan-formats", po::value(&o.scan_formats_text)->value_name("LIST"),
     "also write the scan as scanner files, a comma-separated list of ptx, e57, las "
     "(scan.ptx: the grid with the scanner pose; scan.e57: the grid with its pose; scan.las: the "
     "returns at 0.1 mm), in ground_truth.json's frame")
    ("seed", po::value(&o.simulation.seed)->default_value(1), "noise and placement seed")
    ("resolution-factor", po::value(&o.simulation.resolution_factor)->default_value(1.0),
     "angular steps divided by this (0.5 = a quarter of the rays)")
    ("noise", po::value(&o.simulation.noise_sigma)->default_value(-1.0),
     "range noise sigma in metres (< 0: the scene's)")
    ("threads", po::value(&o.simulation.num_threads)->default_value(0), "threads (0 = all)")
    ("add-model", po::value(&o.add_models)->multitoken(),
     "mesh file(s) (PLY, OBJ, STL, OFF, VTK) placed at random non-overlapping upright poses")
    ("model-scale", po::value(&o.model_scale)->default_value(1.f),
     "scale of the --add-model files to metres (e.g. 0.001 for millimetres)")
    ("count", po::value(&o.count)->default_value(1), "copies of each --add-model file")
    ("region", po::value(&o.region_text)->default_value("-1,-1.5,3.5,1.5"),
     "floor region xmin,ymin,xmax,ymax (metres) for --add-model; default fits the room preset")
    ("stream", "cast the grid in bands and write each to scan.pcd at once, without a scan mesh "
     "(scan.pcd, models/*.ply, ground_truth.json only): memory for one band, for stations too "
     "large to hold; needed above 50M rays")
    ("quiet,q", "no progress on stderr");
  // clang-format on
}

/// Parses and checks the options: kContinue, or the exit code (--help, --list-presets, 2 on
/// bad usage).
int parseOptions(int argc, char** argv, Options& o) {
  po::options_description desc("pcl_spinrec_simulate_scan " PCL_SPINREC_VERSION_STRING
                               ": simulated terrestrial laser scan with ground truth\nOptions");
  addOptions(desc, o);
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "error: " << e.what() << "\n" << desc << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (vm.count("list-presets")) {
    for (const auto& name : presetNames()) std::cout << name << "\n";
    return 0;
  }
  o.benchmark = vm.count("benchmark-scene") > 0;
  o.seed_defaulted = vm["seed"].defaulted();
  o.quiet = vm.count("quiet") > 0;
  o.stream = vm.count("stream") > 0;
  if (static_cast<int>(!o.preset.empty()) + static_cast<int>(!o.scene_file.empty()) +
          static_cast<int>(o.benchmark) !=
      1) {
    std::cerr << "error: give exactly one of --preset NAME, --scene FILE or --benchmark-scene K\n";
    return 2;
  }
  if (o.data_dir.empty()) {
    const char* env = std::getenv("PCL_SPINREC_DATA_DIR");
    if (env && *env) o.data_dir = env;
  }
  if (o.benchmark && o.data_dir.empty()) {
    std::cerr << "error: --benchmark-scene needs --data-dir DIR (the folder with cgal_meshes/, "
                 "pcl/, ...) or PCL_SPINREC_DATA_DIR\n";
    return 2;
  }
  if (o.out_dir.empty()) {
    std::cerr << "error: --out DIR is required\n";
    return 2;
  }
  if (vm.count("scan-formats")) {
    std::stringstream list(o.scan_formats_text);
    for (std::string format; std::getline(list, format, ',');) {
      if (!isSimulatedScanFormat(format)) {
        std::cerr << "error: --scan-formats: '" << format
                  << "' is not one of ptx, e57, las (a comma-separated list, e.g. ptx,e57)\n";
        return 2;
      }
      o.scan_formats.push_back(format);
    }
    if (o.scan_formats.empty()) {
      std::cerr << "error: --scan-formats: give at least one of ptx, e57, las\n";
      return 2;
    }
    if (o.stream) {
      std::cerr << "error: --scan-formats needs the whole grid in memory; --stream writes "
                   "scan.pcd only (drop one of the two)\n";
      return 2;
    }
  }
  return kContinue;
}

/// --add-model: each file placed `count` times at random in the --region of the floor.
int addRandomModels(const Options& o, SceneDescription& scene) {
  Eigen::Vector4f region;
  if (!parseRegion(o.region_text, region)) {
    std::cerr << "error: --region: expected xmin,ymin,xmax,ymax with max > min\n";
    return 2;
  }
  if (!(o.model_scale > 0.f) || o.count < 1) {
    std::cerr << "error: --model-scale must be > 0 and --count >= 1\n";
    return 2;
  }
  for (const auto& file : o.add_models) {
    RandomPlacementSpec spec;
    spec.object.model = "file";
    spec.object.file = file;
    spec.object.scale = o.model_scale;
    spec.object.name = std::filesystem::path(file).stem().string();
    spec.count = o.count;
    spec.region_min << region[0], region[1], 0.f;
    spec.region_max << region[2], region[3], 0.f;
    scene.random_objects.push_back(spec);
  }
  return kContinue;
}

/// The scene of --benchmark-scene, --preset or --scene, with the --add-model files: kContinue,
/// or the exit code.
int loadScene(Options& o, SceneDescription& scene) {
  std::string why;
  bool loaded = false;
  if (o.benchmark) {
    BenchmarkScene benchmark;
    loaded = makeBenchmarkScene(o.benchmark_seed, o.data_dir, benchmark, &why);
    scene = benchmark.description;
    if (o.seed_defaulted) o.simulation.seed = static_cast<std::uint64_t>(o.benchmark_seed);
  } else {
    loaded = o.preset.empty() ? loadSceneFile(o.scene_file, scene, &why)
                              : loadPreset(o.preset, scene, &why);
  }
  if (!loaded) {
    std::cerr << "error: " << why << "\n";
    return 1;
  }
  if (scene.files_from_data_dir) {
    if (o.data_dir.empty()) {
      std::cerr << "error: scene '" << scene.name
                << "' reads its meshes from the shared data folder: give --data-dir DIR (the "
                   "folder with cgal_meshes/, pcl/, ...) or PCL_SPINREC_DATA_DIR\n";
      return 2;
    }
    scene.base_dir = o.data_dir;
  }
  return o.add_models.empty() ? kContinue : addRandomModels(o, scene);
}

void printScanMeshBounds(const TriangleMesh& mesh) {
  Eigen::Vector3f lo = mesh.vertices().front(), hi = lo;
  for (const auto& v : mesh.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3f size = hi - lo;
  std::printf("scan mesh bounds: [%.3f %.3f %.3f] .. [%.3f %.3f %.3f] m (%.3f x %.3f x %.3f m)\n",
              lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), size.x(), size.y(), size.z());
}

/// The scan's rays, mesh, instances and times on stdout (`seconds`: simulation wall time).
void printSummary(const SimulatedScene& result, const SimulationOptions& options, double seconds,
                  const std::string& out_dir, const std::vector<std::string>& scan_formats) {
  const auto& g = result.grid;
  std::printf("scene %s, seed %llu, resolution factor %g, noise sigma %g m\n", result.name.c_str(),
              static_cast<unsigned long long>(options.seed), options.resolution_factor,
              result.scanner.range_noise_sigma);
  std::printf("grid %d x %d = %zu rays: %zu points, %zu misses, %zu out of range, %zu grazing\n",
              g.width, g.height, g.rays, g.returns, g.misses, g.out_of_range, g.grazing_dropouts);
  if (result.streamed)
    std::printf("scan mesh: none (--stream)\n");
  else
    std::printf("scan mesh: %zu vertices, %zu triangles\n", result.scan_mesh.numVertices(),
                result.scan_mesh.numTriangles());
  if (!result.scan_mesh.empty()) printScanMeshBounds(result.scan_mesh);
  std::printf("%-20s %-22s %-10s %10s %10s %8s\n", "instance", "model", "role", "points",
              "mesh_vert", "visible");
  for (const auto& t : result.truth) {
    char visible[16] = "-";
    if (std::isfinite(t.visible_fraction))
      std::snprintf(visible, sizeof visible, "%.3f", t.visible_fraction);
    const std::string mesh_vertices =
        result.streamed ? "-" : std::to_string(t.scan_mesh_vertices);  // no mesh when streamed
    std::printf("%-20s %-22s %-10s %10zu %10s %8s\n", t.name.c_str(), t.model.c_str(),
                t.role.c_str(), t.scan_points, mesh_vertices.c_str(), visible);
  }
  std::printf(
      "time: %.2f s total; ray casting %.2f s (%.2f M rays/s, visibility rays included), "
      "meshing %.2f s\n",
      seconds, result.scan_seconds, g.rays / result.scan_seconds / 1e6, result.mesh_seconds);
  std::string scan_files;
  for (const std::string& format : scan_formats) scan_files += ", scan." + format;
  std::printf("wrote %s/{%sscan.pcd%s, models/*.ply, ground_truth.json}\n", out_dir.c_str(),
              result.streamed ? "" : "scan_mesh.ply, ", scan_files.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parseOptions(argc, argv, o); code != kContinue) return code;
  SceneDescription scene;
  if (const int code = loadScene(o, scene); code != kContinue) return code;

  const SimulationOptions& options = o.simulation;
  const ScannerParams scanner = scene.scanner.scaledResolution(options.resolution_factor);
  std::fprintf(stderr, "scene '%s': %d x %d rays\n", scene.name.c_str(), scanner.width(),
               scanner.height());
  // Above this many rays the grid, its mesh and the organised cloud would take about 70 bytes a
  // ray (7 GB for 100M): such a scan is streamed to disk or not simulated.
  constexpr double kMaxHeldRays = 50e6;
  const double rays = static_cast<double>(scanner.width()) * scanner.height();
  if (!o.stream && rays > kMaxHeldRays) {
    std::fprintf(stderr,
                 "error: %.1fM rays would need about %.1f GB in memory; give --stream (scan.pcd "
                 "written band by band, no scan mesh) or a --resolution-factor of at most %.3g\n",
                 rays / 1e6, rays * 70 / 1e9,
                 std::sqrt(kMaxHeldRays / rays) * options.resolution_factor);
    return 2;
  }
  Progress progress(!o.quiet);
  const auto start = std::chrono::steady_clock::now();
  SimulatedScene result;
  std::string why;
  const bool simulated =
      o.stream ? streamSimulatedScene(scene, options, o.out_dir, result, &why,
                                      [&](double f) { progress(f); })
               : simulateScene(scene, options, result, &why, [&](double f) { progress(f); });
  if (!simulated) {
    std::cerr << "error: " << why << "\n";
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.stream && !writeSimulatedScene(result, options, o.out_dir, &why, o.scan_formats)) {
    std::cerr << "error: " << why << "\n";
    return 1;
  }
  for (const auto& w : result.warnings) std::cerr << "warning: " << w << "\n";
  printSummary(result, options, seconds, o.out_dir, o.scan_formats);
  return 0;
}
