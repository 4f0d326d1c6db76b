#pragma once
/// \file command_line.h
/// The options of pcl_spinrec_recognize (docs/app.md): parsed, checked, and turned into the
/// RecognizerParams of the run.

#include <Eigen/Core>
#include <array>
#include <boost/program_options.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::app {

/// The command line: the options as given, and the values parseCommandLine() converts.
struct CommandLine {
  std::vector<std::string> argv;
  boost::program_options::variables_map vm;
  std::string model_path, scenes_file, out_dir, params_path, model_cache, image_size = "960x720";
  /// Every --model given (model_path is the first); --models: a parts list file.
  std::vector<std::string> model_list;
  std::string models_file;
  std::vector<std::string> scene_list, gt_paths;
  std::string max_memory = "50%";
  float interval = 0.f;
  int threads = 0, max_instances = 0;
  std::string seed_text;
  bool demo = false, print_params = false;
  /// --scan N (the scan of a multi-scan PTX scene; -1 = none given), --shift x,y,z.
  int scan = -1;
  std::string shift_text;
  std::optional<Eigen::Vector3d> shift;  ///< from shift_text
  /// --viewpoint x,y,z: the scanner position in the scene file's coordinates.
  std::string viewpoint_text;
  std::optional<Eigen::Vector3d> viewpoint;  ///< from viewpoint_text
  /// --model-scale S, --model-units U, --scene-units U (mm, cm, m, in, ft): the model's
  /// coordinates are multiplied by model_factor = S x (U_model / U_scene) (1 when none given).
  std::string model_scale_text, model_units, scene_units;
  double model_factor = 1.0;
  /// --crop xmin,ymin,zmin,xmax,ymax,zmax: the box of the scene kept, in the file's coordinates.
  std::string crop_text;
  std::optional<std::array<double, 6>> crop;
  std::uint64_t seed = 0, max_memory_bytes = 0;  ///< from seed_text, max_memory
  int width = 0, height = 0;                     ///< from image_size
};

/// Several models (--model repeated or --models): a parts list (parts_run.h).
inline bool isPartsList(const CommandLine& cl) {
  return cl.model_list.size() > 1 || !cl.models_file.empty();
}

/// Parses and checks the options: kContinue, or the exit code (--help, bad usage).
int parseCommandLine(int argc, char** argv, CommandLine& cl);

/// The other tools' parsing: `argv` by `desc` into `vm`. kContinue; 0 after printing `desc` and
/// `help_footer` for --help; or the exit code of the usage error (an unknown option, a bad value).
int parseToolOptions(const boost::program_options::options_description& desc, int argc, char** argv,
                     boost::program_options::variables_map& vm,
                     const std::string& help_footer = "");

/// Parameters: defaults, then the --params file, then the options given on the command line.
/// kContinue, or the exit code (a bad file or value, --print-params).
int resolveParameters(const CommandLine& cl, RecognizerParams& params);

}  // namespace pcl_spinrec::app
