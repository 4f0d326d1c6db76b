#include "command_line.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <locale>
#include <sstream>

#include "exit_codes.h"
#include "params_json.h"
#include "pcl_spinrec/core/resource_guard.h"
#include "pcl_spinrec/version.h"
#include "picture.h"
#include "resources.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace pcl_spinrec::app {
namespace {

/// True when the option was given on the command line (not just its default).
bool given(const po::variables_map& vm, const char* name) {
  return vm.count(name) > 0 && !vm[name].defaulted();
}

/// The options, writing into `cl`; their defaults are RecognizerParams'.
void addOptions(po::options_description& desc, CommandLine& cl) {
  const RecognizerParams defaults;
  cl.interval = defaults.pipeline.sampling_interval;
  cl.threads = defaults.execution.num_threads;
  cl.max_instances = defaults.pipeline.recognition.max_instances;
  cl.seed_text = std::to_string(defaults.execution.seed);  // parsed later: no wrap of -1
  // clang-format off
  desc.add_options()
    ("help,h", "print this help")
    ("model", po::value(&cl.model_list)->composing()->value_name("FILE"),
     "model mesh or cloud (PLY, OBJ, STL, OFF, VTK, PCD, XYZ/PTS/TXT; a cloud without normals is "
     "taken as a whole object: normals outward); repeat it for a parts list: every model in one "
     "run, their instances competing for the scan's surface, each model's files in "
     "DIR/<model name>/, result.json (every model's instances) and scene_labeled.ply beside them")
    ("models", po::value(&cl.models_file)->value_name("LIST"),
     "parts list file: one model per line, 'PATH [NAME [SCALE]]' (path relative to the file; "
     "name default: the file's stem; SCALE multiplies the model's coordinates; # comments), "
     "or a folder (every model file in it, named by its stem), after any --model")
    ("scene", po::value(&cl.scene_list)->composing()->value_name("FILE"),
     "scene mesh or cloud (same formats; organized PCD is meshed); repeat it for several "
     "scenes: the model is prepared once, each scene gets its own result (with --out, in "
     "DIR/<scene file name>/)")
    ("scenes", po::value(&cl.scenes_file)->value_name("LIST"),
     "text file of scene paths, one per line (relative to the file; # comments), after any "
     "--scene")
    ("model-cache", po::value(&cl.model_cache)->value_name("DIR"),
     "keep the prepared model (samples, spin images) in DIR/<model name>.spinrec-model (each "
     "model of a parts list by its name; pcl_spinrec_prepare_models fills it beforehand): read "
     "it when it is there and fits (same model file, parameters and d; otherwise exit 2 with "
     "what differs), write it after the run when it was built")
    ("demo", "simulate the built-in scene (paper case 1: four cartons with clutter, scanned by "
             "the TLS simulator) and recognize the carton in it; no files needed")
    ("params", po::value(&cl.params_path)->value_name("FILE"),
     "JSON file of recognition parameters (keys as --print-params prints them; absent keys keep "
     "their default); the options below override it")
    ("print-params", "print the parameters that would be used (defaults, then --params, then "
                     "the options) as a --params file and exit")
    ("interval", po::value(&cl.interval)->default_value(cl.interval)->value_name("D"),
     "sampling interval d (input units); 0 = max(scene point spacing, model diagonal / 60)")
    ("out", po::value(&cl.out_dir)->value_name("DIR"),
     "folder for result.json, model_in_scene.ply, scene_labeled.ply and result.png (created; "
     "the files appear only when all are complete)")
    ("image-size", po::value(&cl.image_size)->default_value(cl.image_size)->value_name("WxH"),
     "size of result.png, WIDTHxHEIGHT in pixels")
    ("threads", po::value(&cl.threads)->default_value(cl.threads)->value_name("N"),
     "threads; 0 = all cores")
    ("seed", po::value(&cl.seed_text)->default_value(cl.seed_text)->value_name("S"),
     "seed of every random choice")
    ("max-memory", po::value(&cl.max_memory)->default_value(cl.max_memory)->value_name("SIZE"),
     "memory budget of the recognition: bytes, or with a unit K, M, G, T (powers of 1024), or a "
     "percentage of the physical memory; a run whose estimated buffers (samples ~ area / d^2, "
     "spin images, similarity matrices) exceed it is refused (exit 2) before they are allocated")
    ("gt", po::value(&cl.gt_paths)->composing()->value_name("FILE"),
     "ground_truth.json (as pcl_spinrec_simulate_scan writes it): prints pose errors and "
     "found / missed / false counts; with several scenes, one --gt per scene in their order")
    ("max-instances",
     po::value(&cl.max_instances)->default_value(cl.max_instances)->value_name("K"),
     "report at most K; 0 = all")
    ("planar-filter", "skip spin images of scene samples in planar regions larger than the "
     "model's largest (paper 4.5; meshes only); with --out, also writes planar_regions.ply "
     "(regions coloured, removed ones red)")
    ("scan", po::value(&cl.scan)->value_name("N"),
     "the scan of a scene file with several (PTX, E57), counted from 0")
    ("shift", po::value(&cl.shift_text)->value_name("X,Y,Z"),
     "subtract this from the scene file's coordinates before the float work (default for PTX, E57 "
     "and LAS: the bounding-box centre when a coordinate exceeds 10^4); result.json records "
     "it as scene_shift and gives poses in the file's frame")
    ("viewpoint", po::value(&cl.viewpoint_text)->value_name("X,Y,Z"),
     "the scanner position in the scene file's coordinates, overriding the file's (PCD "
     "VIEWPOINT, PTX or E57 scanner) or giving one it lacks: normals face it and the "
     "verification's line of sight starts there")
    ("model-scale", po::value(&cl.model_scale_text)->value_name("S"),
     "multiply the model's coordinates by S (> 0), e.g. 0.001 for a model in mm and a scene in "
     "m; with a parts list, every model (times its own SCALE)")
    ("model-units", po::value(&cl.model_units)->value_name("U"),
     "the model's units (mm, cm, m, in, ft); with --scene-units the model is scaled into the "
     "scene's (times --model-scale)")
    ("scene-units", po::value(&cl.scene_units)->value_name("U"),
     "the scene's units (mm, cm, m, in, ft), with --model-units")
    ("crop", po::value(&cl.crop_text)->value_name("XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX"),
     "use only the part of the scene inside this box (the scene file's coordinates, before any "
     "shift): mesh triangles with all three corners inside, cloud points inside")
    ("version", "print the version and exit")
    ("quiet", "no progress on stderr")
    ("verbose", "also show PCL's own console messages");
  // clang-format on
}

/// "x,y,z": three finite numbers, nothing else.
bool parseTriple(const std::string& text, Eigen::Vector3d& out) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  char comma1 = 0, comma2 = 0;
  if (!(in >> out.x() >> comma1 >> out.y() >> comma2 >> out.z()) || comma1 != ',' || comma2 != ',')
    return false;
  in >> std::ws;
  return in.eof() && out.allFinite();
}

/// Metres per unit of mm, cm, m, in, ft; 0 for anything else.
double metresPerUnit(const std::string& unit) {
  if (unit == "mm") return 0.001;
  if (unit == "cm") return 0.01;
  if (unit == "m") return 1.0;
  if (unit == "in") return 0.0254;
  if (unit == "ft") return 0.3048;
  return 0.0;
}

/// "a,b,c,d,e,f": six finite numbers, nothing else.
bool parseSix(const std::string& text, std::array<double, 6>& out) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  for (std::size_t k = 0; k < 6; ++k) {
    char comma = ',';
    if ((k > 0 && !(in >> comma)) || comma != ',' || !(in >> out[k]) || !std::isfinite(out[k]))
      return false;
  }
  in >> std::ws;
  return in.eof();
}

/// --model-scale, --model-units / --scene-units, --crop: kContinue or the usage error.
int checkScaleAndCrop(CommandLine& cl) {
  const po::variables_map& vm = cl.vm;
  if (cl.demo && (vm.count("model-scale") || vm.count("model-units") || vm.count("scene-units") ||
                  vm.count("crop")))
    return usageError(
        "--demo builds its own model and scene: --model-scale, --model-units, --scene-units and "
        "--crop apply to --model and --scene files");
  double scale = 1.0;
  if (vm.count("model-scale")) {
    std::istringstream in(cl.model_scale_text);
    in.imbue(std::locale::classic());
    if (!(in >> scale) || !(in >> std::ws).eof() || !std::isfinite(scale) || !(scale > 0.0))
      return usageError("--model-scale must be a finite number > 0, got '" + cl.model_scale_text +
                        "'");
  }
  if (vm.count("model-units") != vm.count("scene-units"))
    return usageError(
        "give --model-units and --scene-units together (the model is scaled from "
        "its units into the scene's)");
  double units = 1.0;
  if (vm.count("model-units")) {
    for (const std::string* u : {&cl.model_units, &cl.scene_units})
      if (metresPerUnit(*u) == 0.0)
        return usageError("--model-units / --scene-units must be mm, cm, m, in or ft, got '" + *u +
                          "'");
    units = metresPerUnit(cl.model_units) / metresPerUnit(cl.scene_units);
  }
  cl.model_factor = scale * units;
  if (vm.count("crop")) {
    std::array<double, 6> box{};
    if (!parseSix(cl.crop_text, box))
      return usageError("--crop must be six finite numbers XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX, got '" +
                        cl.crop_text + "'");
    for (int a = 0; a < 3; ++a)
      if (!(box[static_cast<std::size_t>(a)] < box[static_cast<std::size_t>(a + 3)]))
        return usageError("--crop: each minimum must be below its maximum, got '" + cl.crop_text +
                          "'");
    cl.crop = box;
  }
  return kContinue;
}

/// --interval, --threads, --seed, ...: the values and combinations that make no sense (exit 2).
int checkOptions(CommandLine& cl) {
  const po::variables_map& vm = cl.vm;
  if (cl.demo && (vm.count("model") || vm.count("models") || vm.count("scene") ||
                  vm.count("scenes") || vm.count("gt") || vm.count("model-cache")))
    return usageError(
        "--demo builds its own model, scene and ground truth: do not combine it "
        "with --model, --models, --scene, --scenes, --gt or --model-cache");
  cl.model_path = cl.model_list.empty() ? std::string() : cl.model_list.front();
  if (vm.count("quiet") && vm.count("verbose"))
    return usageError("--quiet and --verbose contradict each other: give one");
  if (cl.print_params && (cl.demo || vm.count("out")))
    return usageError(
        "--print-params only prints the parameters: do not combine it with "
        "--demo or --out");
  if (!cl.demo && !cl.print_params &&
      ((cl.model_path.empty() && cl.models_file.empty()) ||
       (cl.scene_list.empty() && cl.scenes_file.empty())))
    return usageError("give --model (or --models) and --scene (or --demo)");
  if (!(cl.interval >= 0.f) || !std::isfinite(cl.interval))
    return usageError("--interval must be a finite length >= 0, got " +
                      std::to_string(cl.interval));
  if (cl.threads < 0 || cl.threads > kMaxThreads)
    return usageError("--threads must be in [0, " + std::to_string(kMaxThreads) + "], got " +
                      std::to_string(cl.threads));
  const std::string& seed_text = cl.seed_text;
  if (seed_text.empty() || seed_text.size() > 19 ||
      seed_text.find_first_not_of("0123456789") != std::string::npos)
    return usageError("--seed must be an integer from 0 to 10^19 - 1, got '" + seed_text + "'");
  cl.seed = std::stoull(seed_text);
  if (cl.max_instances < 0) return usageError("--max-instances must be >= 0");
  std::string why;
  if (!parseMemorySize(cl.max_memory, physicalMemoryBytes(), cl.max_memory_bytes, &why))
    return usageError(why);
  if (!parseImageSize(cl.image_size, cl.width, cl.height, &why)) return usageError(why);
  if (vm.count("scan") && cl.scan < 0)
    return usageError("--scan must be a scan index >= 0, got " + std::to_string(cl.scan));
  if (vm.count("shift")) {
    Eigen::Vector3d shift;
    if (!parseTriple(cl.shift_text, shift))
      return usageError("--shift must be three finite numbers X,Y,Z, got '" + cl.shift_text + "'");
    cl.shift = shift;
  }
  if (vm.count("viewpoint")) {
    Eigen::Vector3d viewpoint;
    if (!parseTriple(cl.viewpoint_text, viewpoint))
      return usageError("--viewpoint must be three finite numbers X,Y,Z, got '" +
                        cl.viewpoint_text + "'");
    cl.viewpoint = viewpoint;
  }
  if (const int code = checkScaleAndCrop(cl); code != kContinue) return code;
  if (cl.demo && (vm.count("scan") || vm.count("shift") || vm.count("viewpoint")))
    return usageError(
        "--demo scans its own scene: --scan, --shift and --viewpoint apply to --scene files");
  if (!cl.out_dir.empty() && fs::exists(cl.out_dir) && !fs::is_directory(cl.out_dir))
    return usageError("--out '" + cl.out_dir + "' is a file, not a folder");
  return kContinue;
}

}  // namespace

int parseToolOptions(const po::options_description& desc, int argc, char** argv,
                     po::variables_map& vm, const std::string& help_footer) {
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << desc << "\n" << help_footer;
    return 0;
  }
  return kContinue;
}

int parseCommandLine(int argc, char** argv, CommandLine& cl) {
  po::options_description desc(
      "pcl_spinrec_recognize: finds every instance of a model in a scene (spin images, paper "
      "Fig. 3).\nUsage: pcl_spinrec_recognize --model MODEL --scene SCENE [options]\n"
      "       pcl_spinrec_recognize --demo [options]\n"
      "Lengths are in the input files' units.\nOptions");
  addOptions(desc, cl);
  try {
    po::store(po::parse_command_line(argc, argv, desc), cl.vm);
    po::notify(cl.vm);
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  if (cl.vm.count("help")) {
    std::cout << desc
              << "\nExit codes: 0 instances found, 1 none found, 2 bad usage or input, 130 "
                 "interrupted (SIGINT or SIGTERM: stops within a second, writes no file).\n";
    return kExitFound;
  }
  if (cl.vm.count("version")) {
    std::cout << "pcl_spinrec_recognize " << PCL_SPINREC_VERSION_STRING << "\n";
    return kExitFound;
  }
  cl.argv = std::vector<std::string>(argv, argv + argc);
  cl.demo = cl.vm.count("demo") > 0;
  cl.print_params = cl.vm.count("print-params") > 0;
  return checkOptions(cl);
}

int resolveParameters(const CommandLine& cl, RecognizerParams& params) {
  const po::variables_map& vm = cl.vm;
  std::string why;
  if (!cl.params_path.empty() && !loadParamsFile(cl.params_path, params, &why))
    return inputError(why);
  if (given(vm, "interval")) params.pipeline.sampling_interval = cl.interval;
  if (given(vm, "threads")) params.execution.num_threads = cl.threads;
  if (given(vm, "seed")) params.execution.seed = cl.seed;
  if (given(vm, "max-instances")) params.pipeline.recognition.max_instances = cl.max_instances;
  if (vm.count("planar-filter")) params.pipeline.planar_filter = true;
  if (given(vm, "max-memory")) params.execution.max_memory_bytes = cl.max_memory_bytes;
  if (!params.validate(&why))
    return inputError(
        "invalid parameters" +
        (cl.params_path.empty() ? std::string() : " (--params '" + cl.params_path + "')") + ": " +
        why);
  if (cl.print_params) {
    std::cout << paramsToJson(params).dump(2) << "\n";
    return kExitFound;
  }
  return kContinue;
}

}  // namespace pcl_spinrec::app
