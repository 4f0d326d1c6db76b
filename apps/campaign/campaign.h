#pragma once
/// \file campaign.h
/// pcl_spinrec_campaign: the scans of a survey (stations) against a parts list, as tasks of one
/// scan and one group of models, run in one process or spread over the ranks of an MPI job
/// (campaign_mpi.h). Every started and finished task is appended to DIR/journal.jsonl, so a
/// campaign that stopped (interrupted, a rank lost, --max-tasks) goes on where it was when it
/// is run again: finished tasks are not rerun, a task that failed twice is reported and not
/// tried again. docs/campaign.md describes the files.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdio>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"
#include "recognize/parts_run.h"

namespace pcl_spinrec::app {

/// Exit codes of pcl_spinrec_campaign (2, bad usage or input, and 130, interrupted, as
/// pcl_spinrec_recognize).
constexpr int kCampaignComplete = 0;    ///< every task finished
constexpr int kCampaignFailed = 1;      ///< every task ran; some failed twice (campaign.json)
constexpr int kCampaignIncomplete = 3;  ///< stopped by --max-tasks: run again to go on

/// One scan of the campaign.
struct CampaignScan {
  std::string path;  ///< the file
  std::string name;  ///< its folder under DIR: the file's stem (made unique with _2, _3, ...)
};

/// One task: a scan (or a tile of it) against one group of models.
struct CampaignTask {
  std::size_t scan = 0, group = 0;
  /// "<scan name>[/tile_<i>_<j>][/<group name>]", also its folder under DIR/scans.
  std::string id;
  /// A tile: the part of the scan read (xmin, ymin, zmin, xmax, ymax, zmax, the scan file's
  /// coordinates: the tile's core grown by the padding in x and y, all of z) ...
  std::optional<std::array<double, 6>> crop;
  /// ... and its core (xmin, ymin, xmax, ymax): the cores cut the scan without overlap.
  std::optional<std::array<double, 4>> core;
  /// A tile: the d each model of the group resolved to on the whole scan (in group order; 0 =
  /// the tile resolves it), so that a tile samples the scan as the whole scan's run would.
  std::vector<float> model_d;
  /// A tile of an organized binary PCD scan: the block of its grid that holds every point of
  /// `crop` with 2 rows and columns more on each side, read alone (MeshLoadOptions::grid_window);
  /// unset: the tile is cut from the whole scan read into memory.
  std::optional<GridWindow> window;
  nlohmann::json toJson() const;
  static CampaignTask fromJson(const nlohmann::json& j);
};

/// What the command line gave, and the tasks it makes.
struct Campaign {
  std::vector<std::string> argv;
  std::string out_dir;
  std::vector<CampaignScan> scans;
  std::vector<PartsModel> models;  ///< read (and scaled) before any work
  /// Model indices of each group (consecutive models of the list, --models-per-task).
  std::vector<std::vector<std::size_t>> groups;
  std::vector<std::string> group_names;  ///< "all", or "models_1-3" (1-based list positions)
  std::vector<CampaignTask> tasks;       ///< scan-major: every group of scan 0, then scan 1 ...
  RecognizerParams params;
  std::string params_path;
  int width = 960, height = 720;  ///< each task's result.png
  /// Attempts of a task before it is reported failed (a run that stopped while the task was
  /// running counts as one).
  int max_attempts = 2;
  /// Tasks started by this run at most (0 = all); the others are left for the next run.
  std::size_t max_tasks = 0;
  /// Tiles (makeTiledTasks()): the side of a tile's core in x and y (scan file units; 0 = no
  /// tiles) and the padding around it (the largest model's diameter plus 2 d).
  double tile_size = 0.0, tile_padding = 0.0;
  /// Tiles of organized binary PCD scans read as blocks of rows (true), or cut from the whole
  /// scan held in memory (false; every other scan file is read whole).
  bool tile_windows = true;
  /// Tiles read as grid blocks: a grid denser than this times the smallest d of the task's
  /// models is thinned by whole rows and columns before meshing (MeshLoadOptions::
  /// grid_max_spacing; unitless; 0 = every grid point meshed). 1: a tile's mesh is about as
  /// dense as its samples, as for a scan whose point spacing sets the default d (argued, not
  /// chosen on a benchmark split: the benchmark has no tiled runs).
  double grid_spacing_ratio = 1.0;
  /// Each model's centre in its own frame (the mean of its points, scaled) and its merge
  /// radius: half the smallest side of its bounding box (scan units). Two instances of a model
  /// that tasks of one scan found (overlapping tiles) with their centres closer than that are
  /// one instance: the copies of a solid box cannot lie closer (for shapes that nest, such as
  /// stacked bowls, they can, and such copies would be merged).
  std::vector<Eigen::Vector3d> model_centres;
  std::vector<double> merge_radius;

  std::string journalPath() const;
  std::string modelsDir() const;  ///< DIR/models: the prepared models, prepared once
  std::string taskDir(const std::string& id) const;  ///< DIR/scans/<task id>
  /// The scans, models, groups and parameters: the journal's first line, compared when a
  /// campaign is run again.
  nlohmann::json definition() const;
};

/// Scan names (the files' stems, made unique) for `paths`.
std::vector<CampaignScan> campaignScans(const std::vector<std::string>& paths);

/// Groups of `per_task` consecutive models (0 or more than the list: one group) and the tasks
/// of every scan with every group; the model centres.
void makeTasks(Campaign& c, std::size_t per_task);

/// The largest model's diameter (bounding-box diagonal) plus 2 d, d being the --interval or
/// that model's own (its diagonal / interval_divisor, Recognizer::resolve() without a scan):
/// the padding that keeps every instance whole in the tile its centre lies in.
double defaultTilePadding(const Campaign& c);

/// Replaces the tasks by tiles of c.tile_size (> 0): each scan is read (for its extent in x and
/// y, which cores hold points, and the d each model resolves to on it), cut into a grid of
/// square cores from its minimum corner, and every core with points becomes a task per group.
/// An organized binary PCD's tiles get the block of its grid they read (c.tile_windows), and
/// the scan is not kept in memory for them. Progress on stderr. False with *why when a scan
/// cannot be read.
bool makeTiledTasks(Campaign& c, std::string* why);

/// What the journal says of one task.
struct TaskState {
  bool done = false;
  int attempts = 0;    ///< starts, less the ones stopped by an interruption
  int exit_code = -1;  ///< of the finished run: 0 instances found, 1 none
  double seconds = 0.0;
  int rank = -1;
  std::string host, last_error;
  std::size_t instances = 0;
};

/// The campaign's journal, DIR/journal.jsonl: one JSON object per line, appended and flushed
/// to the disk line by line. Lines: {"event": "campaign", "definition": ...} first, then
/// "start" (task, rank, pid, host), "done" (task, exit, seconds, instances), "failed" (task,
/// why) and "stopped" (task; interrupted, not counted as an attempt).
class Journal {
 public:
  Journal() = default;
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Reads the journal of `c` (when there is one) into `states` (one per task) and opens it
  /// for appending; a new journal starts with the definition line. False with *why when it
  /// cannot be read or written, or holds another campaign's definition. A last line cut short
  /// (a process killed while writing it) is ignored.
  bool open(const Campaign& c, std::vector<TaskState>& states, std::string* why);
  /// Appends one line (and flushes it to the disk). False with *why when it cannot.
  bool append(const nlohmann::json& line, std::string* why);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

/// The outcome of one task, as a worker reports it.
struct TaskOutcome {
  std::size_t task = 0;
  int exit_code = 2;  ///< 0 instances found, 1 none, 2 failed, 130 interrupted
  double seconds = 0.0;
  std::size_t instances = 0;
  std::string why;  ///< the error of a failed task
  nlohmann::json toJson() const;
  static TaskOutcome fromJson(const nlohmann::json& j);
};

/// Scan `scan` as read (before any crop), copied into `out`: the file is read only when it is
/// not the scan read last by this process (the tiles of one scan follow one another). False
/// with *why when it cannot be read.
bool keptScan(const Campaign& c, std::size_t scan, SurfaceInput& out, std::string* why);
/// Frees the scan keptScan() holds (rank 0 of an MPI job, which runs no task, after tiling).
void forgetKeptScan();

/// Runs `task` (task number `index`) in this process on `c.params.execution.num_threads`
/// threads: the scan read (its tile's box only), the group's models recognized in it
/// (pcl_spinrec_recognize's parts list, prepared models read from DIR/models when they fit),
/// the files written into its folder. Nothing on stdout.
TaskOutcome runCampaignTask(const Campaign& c, std::size_t index, const CampaignTask& task);

/// Prepares every model at the d it resolves to alone (or the --interval) and writes it to
/// DIR/models/<name>.spinrec-model, unless a file that fits is there. Progress on stderr.
/// False with *why when a model cannot be prepared or written.
bool prepareCampaignModels(const Campaign& c, std::string* why);

/// The tasks' order and their journal lines, shared by the one-process run and the MPI
/// scheduler: which task is next, what a finished one means (done, retried once, reported
/// failed, stopped).
class CampaignScheduler {
 public:
  CampaignScheduler(const Campaign& c, Journal& journal, std::vector<TaskState> states);
  /// The next task to start, or none (all started, --max-tasks reached, or interrupted).
  std::optional<std::size_t> next();
  /// Task `task` started on `rank` (process `pid` on `host`): journalled.
  bool started(std::size_t task, int rank, long pid, const std::string& host, std::string* why);
  /// Task `outcome.task` ended on `rank`: journalled as done, failed (and queued once more when
  /// it has attempts left) or stopped (interrupted).
  bool finished(const TaskOutcome& outcome, int rank, const std::string& host, std::string* why);
  /// Tasks started and not finished.
  std::size_t running() const { return running_; }
  const std::vector<TaskState>& states() const { return states_; }
  /// A line on stderr per finished task: "task 3 of 12 scanA/all: done on rank 1 in 4.2 s ...".
  void report(const TaskOutcome& outcome, int rank) const;

 private:
  const Campaign& c_;
  Journal& journal_;
  std::vector<TaskState> states_;
  std::deque<std::size_t> queue_;
  std::size_t started_ = 0, running_ = 0;
};

/// This machine's name ("" when it has none), for the journal.
std::string hostName();

/// Every task in this process, in order: the campaign's exit code (kCampaignComplete, ...).
int runCampaignLocal(Campaign& c, std::string* why);

/// DIR/campaign.json from the journal's states and each finished task's result.json: every
/// scan with its instances of every model (those of overlapping tiles merged: merge_radius),
/// every task with its state, the totals. False with
/// *why when it cannot be written.
bool writeCampaignJson(const Campaign& c, const std::vector<TaskState>& states, int ranks,
                       double seconds, std::string* why);

/// The exit code for the tasks' states: complete, failed, or incomplete.
int campaignExitCode(const Campaign& c, const std::vector<TaskState>& states);

}  // namespace pcl_spinrec::app
