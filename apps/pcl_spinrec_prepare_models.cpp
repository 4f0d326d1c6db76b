// pcl_spinrec_prepare_models: prepares the models of a parts list once (resampling, normal
// averaging, spin images at every level a scene can ask for) and writes each to
// DIR/<model name>.spinrec-model, the files pcl_spinrec_recognize --model-cache DIR reads.
//
//   pcl_spinrec_prepare_models --models parts.txt --out lib/
//   pcl_spinrec_recognize --models parts.txt --model-cache lib/ --scene scan.ply --out result/
//
// A model is prepared at the d it resolves to alone (from its size) unless --interval gives
// one; a scan whose point spacing is larger resolves each model to that spacing instead, and
// pcl_spinrec_recognize then refuses the file with both values (prepare with --interval).
// Exit codes: 0 all written, 1 a model could not be prepared or written, 2 bad usage or input.
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"
#include "recognize/command_line.h"
#include "recognize/exit_codes.h"
#include "recognize/model_cache.h"
#include "recognize/params_json.h"
#include "recognize/parts_run.h"

namespace po = boost::program_options;
using namespace pcl_spinrec;

namespace {

struct Options {
  std::vector<std::string> models;
  std::string models_file, out_dir, params_path;
  float interval = 0.f;
  int threads = 0;
  std::uint64_t seed = 0;
  bool seed_given = false, threads_given = false;
};

/// kContinue, or the exit code (--help, bad usage).
int parseOptions(int argc, char** argv, Options& o) {
  po::options_description desc(
      "pcl_spinrec_prepare_models: prepare the models of a parts list once for "
      "pcl_spinrec_recognize --model-cache DIR\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "this help")
    ("model", po::value(&o.models)->composing()->value_name("FILE"),
     "model mesh or cloud (as pcl_spinrec_recognize --model); may be repeated")
    ("models", po::value(&o.models_file)->value_name("LIST"),
     "parts list file, 'PATH [NAME [SCALE]]' per line, or a folder of model files (as "
     "pcl_spinrec_recognize --models)")
    ("out", po::value(&o.out_dir)->value_name("DIR"),
     "folder for the prepared models, DIR/<model name>.spinrec-model (created)")
    ("params", po::value(&o.params_path)->value_name("FILE"),
     "parameters as JSON (as pcl_spinrec_recognize --params): give the recognition runs the same")
    ("interval", po::value(&o.interval)->value_name("D"),
     "sampling interval d in the model files' units (default 0: each model's own, from its size)")
    ("seed", po::value(&o.seed), "seed of the resampling (as pcl_spinrec_recognize --seed)")
    ("threads", po::value(&o.threads)->default_value(0), "threads (0 = all)");
  // clang-format on
  po::variables_map vm;
  const int parsed = app::parseToolOptions(desc, argc, argv, vm);
  if (parsed != app::kContinue) return parsed;
  o.seed_given = vm.count("seed") > 0;
  o.threads_given = !vm["threads"].defaulted();
  if (o.models.empty() && o.models_file.empty())
    return app::usageError("give the models: --model FILE (repeated) or --models LIST");
  if (o.out_dir.empty()) return app::usageError("--out DIR is required");
  if (!(o.interval >= 0.f))
    return app::usageError("--interval must be >= 0 (0: each model's own d)");
  if (o.threads < 0) return app::usageError("--threads must be >= 0");
  return app::kContinue;
}

}  // namespace

int main(int argc, char** argv) {
  app::setToolName("pcl_spinrec_prepare_models");
  Options o;
  int code = parseOptions(argc, argv, o);
  if (code != app::kContinue) return code;
  RecognizerParams params;
  std::string why;
  if (!o.params_path.empty() && !app::loadParamsFile(o.params_path, params, &why))
    return app::inputError(why);
  if (o.interval > 0.f) params.pipeline.sampling_interval = o.interval;
  if (o.threads_given) params.execution.num_threads = o.threads;  // else the --params file's
  if (o.seed_given) params.execution.seed = o.seed;
  if (!params.validate(&why)) return app::inputError("invalid parameters: " + why);

  app::CommandLine cl;
  cl.model_list = o.models;
  cl.models_file = o.models_file;
  std::vector<app::PartsModel> models;
  code = app::loadPartsModels(cl, params, models);  // every file read before any work
  if (code != app::kContinue) return code;

  int failed = 0;
  for (const app::PartsModel& m : models) {
    app::ModelCache cache;
    if (!app::openModelCache(o.out_dir, m.path, cache, &why, m.name, m.scale))
      return app::inputError("--out: " + why);
    std::cerr << "model " << m.name << ": " << m.surface.description << "\n";
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<PreparedModel> prepared;
    if (!app::prepareModelFile(m.surface, params, cache, prepared, &why)) {
      std::cerr << "error: " << m.where << ": model '" << m.path << "': " << why << "\n";
      ++failed;
      continue;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: d = %g, %zu samples, %zu levels with spin images, %.2f s -> %s\n",
                m.name.c_str(), prepared->d, prepared->levels.front().samples.size(),
                app::levelsWithImages(*prepared), seconds, cache.file.c_str());
  }
  return failed > 0 ? 1 : 0;
}
