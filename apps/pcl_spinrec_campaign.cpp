// pcl_spinrec_campaign: the scans of a survey against a parts list, as tasks of one scan and
// one group of models, in one process or over the ranks of an MPI job; a campaign that stopped
// goes on where it was when run again (DIR/journal.jsonl). Documented in docs/campaign.md.
//
//   pcl_spinrec_campaign --scans scans.txt --models parts.txt --out DIR
//   mpirun -np 5 pcl_spinrec_campaign --scans scans.txt --models parts.txt --out DIR
//
// Exit codes: 0 every task done, 1 every task ran but some failed twice (campaign.json names
// them), 2 bad usage or input, 3 stopped by --max-tasks (run again to go on), 130 interrupted.
#include <pcl/console/print.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "campaign/campaign.h"
#include "recognize/command_line.h"
#include "recognize/exit_codes.h"
#include "recognize/params_json.h"
#include "recognize/resources.h"
#include "recognize/scene_run.h"
#ifdef PCL_SPINREC_WITH_MPI
#include "campaign/campaign_mpi.h"
#endif

namespace fs = std::filesystem;
namespace po = boost::program_options;
using namespace pcl_spinrec;

namespace {

struct Options {
  std::vector<std::string> scans, models;
  std::string scans_file, models_file, out_dir, params_path, image_size = "960x720";
  float interval = 0.f;
  double tile_size = 0.0, tile_padding = -1.0, grid_spacing = 1.0;
  std::string tile_reads = "blocks";
  int threads = 0, max_attempts = 2;
  std::size_t models_per_task = 0, max_tasks = 0;
  std::uint64_t seed = 0;
  bool seed_given = false, threads_given = false;
};

const char* const kExitCodes =
    "Exit codes: 0 every task done, 1 every task ran but some failed twice (campaign.json names "
    "them), 2 bad usage or input, 3 stopped by --max-tasks (run again to go on), 130 "
    "interrupted (run again to go on).\n";

/// kContinue, or the exit code (--help, bad usage).
int parseOptions(int argc, char** argv, Options& o, int& width, int& height) {
  po::options_description desc(
      "pcl_spinrec_campaign: the scans of a survey against a parts list, in one process or as "
      "the ranks of an MPI job (mpirun / srun); run again to go on after a stop\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "this help")
    ("scans", po::value(&o.scans_file)->value_name("LIST"),
     "file listing the scans, one path per line (relative to the file; # comments)")
    ("scan", po::value(&o.scans)->composing()->value_name("FILE"), "a scan; may be repeated")
    ("models", po::value(&o.models_file)->value_name("LIST"),
     "parts list, 'PATH [NAME [SCALE]]' per line, or a folder of model files (as "
     "pcl_spinrec_recognize --models)")
    ("model", po::value(&o.models)->composing()->value_name("FILE"), "a model; may be repeated")
    ("out", po::value(&o.out_dir)->value_name("DIR"),
     "campaign folder: journal.jsonl, campaign.json, models/, scans/<scan>/ (created; with MPI "
     "on a file system every rank sees)")
    ("models-per-task", po::value(&o.models_per_task)->default_value(0)->value_name("N"),
     "models of one task (consecutive ones of the list; 0 = all: one task per scan, the models "
     "competing for its points)")
    ("tile-size", po::value(&o.tile_size)->default_value(0.0)->value_name("S"),
     "cut each scan into tiles: square cores of side S in x and y (the scan file's units), each "
     "read with a padding around it; an instance found by overlapping tiles is reported once "
     "(0 = whole scans)")
    ("tile-padding", po::value(&o.tile_padding)->value_name("P"),
     "the padding of a tile (default: the largest model's diameter plus 2 d)")
    ("tile-reads", po::value(&o.tile_reads)->default_value("blocks")->value_name("HOW"),
     "blocks: a tile of an organized binary PCD scan reads its block of the grid alone, and "
     "the scan is not held in memory; whole: every tile is cut from the whole scan in memory "
     "(other scan files are always read whole)")
    ("grid-spacing", po::value(&o.grid_spacing)->default_value(1.0)->value_name("R"),
     "tiles read as blocks: where the grid is denser than R times d (the smallest d of the "
     "task's models), only every k-th row and m-th column are meshed, k and m as large as that "
     "spacing allows (0 = every grid point)")
    ("max-tasks", po::value(&o.max_tasks)->default_value(0)->value_name("N"),
     "start at most N tasks in this run, leave the rest for the next (0 = all)")
    ("max-attempts", po::value(&o.max_attempts)->default_value(2)->value_name("N"),
     "attempts of a failing task before it is reported failed")
    ("params", po::value(&o.params_path)->value_name("FILE"),
     "parameters as JSON (as pcl_spinrec_recognize --params)")
    ("interval", po::value(&o.interval)->value_name("D"),
     "sampling interval d in the files' units (default 0: each model's own)")
    ("seed", po::value(&o.seed), "seed of every random choice (as pcl_spinrec_recognize --seed)")
    ("threads", po::value(&o.threads)->default_value(0),
     "threads per task (0 = the cores, shared by the worker ranks of a machine)")
    ("image-size", po::value(&o.image_size)->value_name("WxH"), "each task's result.png size")
    ("verbose", "PCL's own messages too (they are silenced otherwise)");
  // clang-format on
  po::variables_map vm;
  const int parsed = app::parseToolOptions(desc, argc, argv, vm, kExitCodes);
  if (parsed != app::kContinue) return parsed;
  if (!vm.count("verbose")) pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  o.seed_given = vm.count("seed") > 0;
  o.threads_given = !vm["threads"].defaulted();
  if (o.scans.empty() && o.scans_file.empty())
    return app::usageError("give the scans: --scans LIST or --scan FILE (repeated)");
  if (o.models.empty() && o.models_file.empty())
    return app::usageError("give the models: --models LIST or --model FILE (repeated)");
  if (o.out_dir.empty()) return app::usageError("--out DIR is required");
  if (!(o.interval >= 0.f))
    return app::usageError("--interval must be >= 0 (0: each model's own d)");
  if (o.threads < 0) return app::usageError("--threads must be >= 0");
  if (o.max_attempts < 1) return app::usageError("--max-attempts must be >= 1");
  if (!(o.tile_size >= 0.0) || !std::isfinite(o.tile_size))
    return app::usageError("--tile-size must be a finite number >= 0 (0: whole scans)");
  if (vm.count("tile-padding") && (!(o.tile_padding >= 0.0) || !std::isfinite(o.tile_padding)))
    return app::usageError("--tile-padding must be a finite number >= 0");
  if (!(o.grid_spacing >= 0.0) || !std::isfinite(o.grid_spacing))
    return app::usageError("--grid-spacing must be a finite number >= 0 (0: every grid point)");
  if (o.tile_reads != "blocks" && o.tile_reads != "whole")
    return app::usageError("--tile-reads must be blocks or whole, got '" + o.tile_reads + "'");
  if (std::sscanf(o.image_size.c_str(), "%dx%d", &width, &height) != 2 || width < 16 ||
      height < 16 || width > 8192 || height > 8192)
    return app::usageError("--image-size must be WxH with 16 <= W, H <= 8192, got '" +
                           o.image_size + "'");
  return app::kContinue;
}

/// The options, the parameters, the scans and the models (read before any work): kContinue or
/// the exit code.
int setUp(int argc, char** argv, app::Campaign& c) {
  Options o;
  int code = parseOptions(argc, argv, o, c.width, c.height);
  if (code != app::kContinue) return code;
  std::string why;
  if (!o.params_path.empty() && !app::loadParamsFile(o.params_path, c.params, &why))
    return app::inputError(why);
  if (o.interval > 0.f) c.params.pipeline.sampling_interval = o.interval;
  if (o.threads_given) c.params.execution.num_threads = o.threads;
  if (o.seed_given) c.params.execution.seed = o.seed;
  if (!c.params.validate(&why)) return app::inputError("invalid parameters: " + why);
  c.params_path = o.params_path;
  c.out_dir = o.out_dir;
  c.max_attempts = o.max_attempts;
  c.max_tasks = o.max_tasks;
  for (int k = 0; k < argc; ++k) c.argv.emplace_back(argv[k]);

  std::vector<std::string> scans = o.scans;
  if (!o.scans_file.empty() && !app::readSceneList(o.scans_file, scans, &why))
    return app::inputError("--scans: " + why);
  for (const auto& s : scans)
    if (!fs::is_regular_file(s)) return app::inputError("--scan '" + s + "': no such file");
  c.scans = app::campaignScans(scans);

  app::CommandLine cl;  // the parts list as pcl_spinrec_recognize reads it
  cl.model_list = o.models;
  cl.models_file = o.models_file;
  code = app::loadPartsModels(cl, c.params, c.models);
  if (code != app::kContinue) return code;
  app::makeTasks(c, o.models_per_task);
  c.tile_size = o.tile_size;
  c.tile_windows = o.tile_reads == "blocks";
  c.grid_spacing_ratio = o.grid_spacing;
  c.tile_padding = o.tile_padding >= 0.0 ? o.tile_padding : app::defaultTilePadding(c);
  return app::kContinue;
}

#ifdef PCL_SPINREC_WITH_MPI
/// Threads of a worker rank when --threads is 0: the machine's cores shared among its
/// `local_workers` worker ranks, but no more than the cores the launcher bound the rank to
/// (mpirun binds each rank to one core when there are at most 2 ranks, unless --bind-to none).
int workerThreads(int local_workers) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  int share = std::max(1, cores / std::max(1, local_workers));
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0)
    share = std::min(share, std::max(1, CPU_COUNT(&set)));
  return share;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  app::setToolName("pcl_spinrec_campaign");
  app::keepFreedMemory();
  // A task stops at its next cancellation check; the grace lets the ranks journal it.
  app::installInterruptHandling(10.0, "pcl_spinrec_campaign");
#ifdef PCL_SPINREC_WITH_MPI
  app::MpiSession mpi(&argc, &argv, app::launchedByMpi());
  const int rank = mpi.rank();
#else
  const int rank = 0;
#endif
  app::Campaign c;
  int code;
  {
    const app::QuietOutput quiet(STDERR_FILENO, rank != 0);  // one message, not one per rank
    code = setUp(argc, argv, c);
  }
  std::string why;
  // Tiles: rank 0 reads each scan once for its extent; the workers get each task's box with it.
  if (code == app::kContinue && rank == 0 && c.tile_size > 0.0 && !app::makeTiledTasks(c, &why))
    code = app::inputError("--tile-size: " + why);
#ifdef PCL_SPINREC_WITH_MPI
  if (mpi.size() > 1) app::forgetKeptScan();  // rank 0 runs no task
#endif
#ifdef PCL_SPINREC_WITH_MPI
  if (!mpi.allOk(code == app::kContinue)) return code == app::kContinue ? app::kExitUsage : code;
  if (mpi.size() > 1) {
    const int local_workers = mpi.localWorkers();  // (collective: every rank takes part)
    if (c.params.execution.num_threads == 0 && rank != 0)
      c.params.execution.num_threads = workerThreads(local_workers);
    code = app::runCampaignMpi(c, mpi, &why);
  } else {
    code = app::runCampaignLocal(c, &why);
  }
#else
  if (code != app::kContinue) return code;
  code = app::runCampaignLocal(c, &why);
#endif
  if (rank != 0) return code;
  if (code == app::kExitUsage) return app::inputError(why);
  if (code == app::kExitInterrupted) {
    std::cerr << "pcl_spinrec_campaign: interrupted; run the same command again to go on\n";
    return code;
  }
  std::printf("campaign %s: %zu scan(s) x %zu model group(s) = %zu task(s); %s\n",
              c.out_dir.c_str(), c.scans.size(), c.groups.size(), c.tasks.size(),
              code == app::kCampaignComplete ? "all done"
              : code == app::kCampaignFailed ? "some failed (see campaign.json)"
                                             : "some left for the next run");
  // The totals as campaign.json has them (every task of every run so far).
  std::ifstream in(fs::path(c.out_dir) / "campaign.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("summary")) {
    const nlohmann::json& sum = j["summary"];
    std::printf("  tasks: %d done, %d failed, %d pending; %d instance(s)\n", sum.value("done", 0),
                sum.value("failed", 0), sum.value("pending", 0), sum.value("instances", 0));
    for (const auto& scan : j.value("scans", nlohmann::json::array())) {
      std::map<std::string, int> per_model;
      for (const auto& inst : scan.value("instances", nlohmann::json::array()))
        ++per_model[inst.value("model", "")];
      std::string line = "  " + scan.value("name", "") + ":";
      if (per_model.empty()) line += " none";
      for (const auto& [model, n] : per_model) line += " " + model + " x" + std::to_string(n);
      std::printf("%s\n", line.c_str());
    }
  }
  std::printf("  wrote %s/campaign.json\n", c.out_dir.c_str());
  return code;
}
