#include "campaign.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_set>

#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/version.h"
#include "recognize/exit_codes.h"
#include "recognize/model_cache.h"
#include "recognize/params_json.h"
#include "recognize/progress.h"
#include "recognize/resources.h"
#include "recognize/scene_run.h"
#include "recognize/staged_files.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace pcl_spinrec::app {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string absolutePath(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  return (ec ? fs::path(path) : p).lexically_normal().string();
}

}  // namespace

std::string Campaign::journalPath() const { return (fs::path(out_dir) / "journal.jsonl").string(); }

std::string Campaign::modelsDir() const { return (fs::path(out_dir) / "models").string(); }

std::string Campaign::taskDir(const std::string& id) const {
  return (fs::path(out_dir) / "scans" / id).string();
}

json Campaign::definition() const {
  json d;
  d["scans"] = json::array();
  for (const auto& s : scans)
    d["scans"].push_back({{"file", absolutePath(s.path)}, {"name", s.name}});
  d["models"] = json::array();
  for (const auto& m : models)
    d["models"].push_back({{"file", absolutePath(m.path)}, {"name", m.name}, {"scale", m.scale}});
  d["groups"] = groups;
  d["tile_size"] = tile_size;
  d["tile_padding"] = tile_size > 0.0 ? tile_padding : 0.0;
  if (tile_size > 0.0 && tile_windows) d["grid_spacing_ratio"] = grid_spacing_ratio;
  json p = paramsToJson(params);
  p.erase("threads");  // results do not depend on it: a campaign may go on with other threads
  d["parameters"] = std::move(p);
  return d;
}

std::vector<CampaignScan> campaignScans(const std::vector<std::string>& paths) {
  std::vector<CampaignScan> out;
  std::map<std::string, int> seen;
  for (const auto& p : paths) {
    CampaignScan s;
    s.path = p;
    s.name = fs::path(p).stem().string();
    if (s.name.empty()) s.name = "scan";
    const int n = ++seen[s.name];
    if (n > 1) s.name += "_" + std::to_string(n);
    out.push_back(std::move(s));
  }
  return out;
}

void makeTasks(Campaign& c, std::size_t per_task) {
  c.groups.clear();
  c.group_names.clear();
  c.tasks.clear();
  const std::size_t n = c.models.size();
  if (per_task == 0 || per_task >= n) {
    std::vector<std::size_t> all(n);
    for (std::size_t m = 0; m < n; ++m) all[m] = m;
    c.groups.push_back(std::move(all));
    c.group_names.push_back("all");
  } else {
    for (std::size_t first = 0; first < n; first += per_task) {
      const std::size_t last = std::min(n, first + per_task);
      std::vector<std::size_t> g;
      for (std::size_t m = first; m < last; ++m) g.push_back(m);
      c.groups.push_back(std::move(g));
      c.group_names.push_back(last - first == 1 ? "models_" + std::to_string(first + 1)
                                                : "models_" + std::to_string(first + 1) + "-" +
                                                      std::to_string(last));
    }
  }
  for (std::size_t s = 0; s < c.scans.size(); ++s)
    for (std::size_t g = 0; g < c.groups.size(); ++g) {
      CampaignTask t;
      t.scan = s;
      t.group = g;
      t.id = c.groups.size() == 1 ? c.scans[s].name : c.scans[s].name + "/" + c.group_names[g];
      c.tasks.push_back(std::move(t));
    }
  c.model_centres.clear();
  c.merge_radius.clear();
  for (const PartsModel& m : c.models) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::AlignedBox3d box;
    const std::vector<Eigen::Vector3f> points = m.surface.positions();
    for (const auto& p : points) {
      sum += p.cast<double>();
      box.extend(p.cast<double>());
    }
    c.model_centres.push_back(points.empty() ? sum : sum / static_cast<double>(points.size()));
    c.merge_radius.push_back(points.empty() ? 0.0 : 0.5 * box.sizes().minCoeff());
  }
}

json CampaignTask::toJson() const {
  json j = {{"scan", scan}, {"group", group}, {"id", id}};
  if (crop) j["crop"] = *crop;
  if (core) j["core"] = *core;
  if (!model_d.empty()) j["model_d"] = model_d;
  if (window) j["window"] = {window->row, window->rows, window->col, window->cols};
  return j;
}

CampaignTask CampaignTask::fromJson(const json& j) {
  CampaignTask t;
  t.scan = j.value("scan", static_cast<std::size_t>(0));
  t.group = j.value("group", static_cast<std::size_t>(0));
  t.id = j.value("id", "");
  if (j.contains("crop")) t.crop = j["crop"].get<std::array<double, 6>>();
  if (j.contains("core")) t.core = j["core"].get<std::array<double, 4>>();
  if (j.contains("model_d")) t.model_d = j["model_d"].get<std::vector<float>>();
  if (j.contains("window")) {
    const auto w = j["window"].get<std::array<std::size_t, 4>>();
    t.window = GridWindow{w[0], w[1], w[2], w[3]};
  }
  return t;
}

double defaultTilePadding(const Campaign& c) {
  double padding = 0.0;
  for (const PartsModel& m : c.models) {
    Eigen::AlignedBox3f box;
    for (const auto& p : m.surface.positions()) box.extend(p);
    if (box.isEmpty()) continue;
    const double diameter = box.diagonal().norm();
    const double d = c.params.pipeline.sampling_interval > 0.f
                         ? c.params.pipeline.sampling_interval
                         : diameter / c.params.pipeline.interval_divisor;
    padding = std::max(padding, diameter + 2.0 * d);
  }
  return padding;
}

namespace {

/// The scan keptScan() read last.
struct KeptScan {
  std::size_t index = static_cast<std::size_t>(-1);
  std::string path;
  SurfaceInput surface;
};

KeptScan& keptScanState() {
  static KeptScan kept;
  return kept;
}

}  // namespace

bool keptScan(const Campaign& c, std::size_t scan, SurfaceInput& out, std::string* why) {
  KeptScan& kept = keptScanState();
  if (kept.index != scan || kept.path != c.scans.at(scan).path) {
    forgetKeptScan();  // the previous scan's memory first
    SceneInput si;
    si.label = c.scans.at(scan).path;
    if (!loadScene(si, c.params, why)) return false;
    kept.surface = std::move(si.surface);
    kept.index = scan;
    kept.path = c.scans[scan].path;
  }
  out = kept.surface;
  return true;
}

void forgetKeptScan() { keptScanState() = KeptScan(); }

bool makeTiledTasks(Campaign& c, std::string* why) {
  const double size = c.tile_size, pad = c.tile_padding;
  std::vector<CampaignTask> tiled;
  for (std::size_t s = 0; s < c.scans.size(); ++s) {
    // An organized binary PCD whose tiles read their blocks: planned from its grid of points
    // alone (16 bytes a point), never meshed whole. Any other scan is read whole and kept.
    pcl::PointCloud<pcl::PointXYZ> grid;
    const bool by_grid = c.tile_windows && fs::path(c.scans[s].path).extension() == ".pcd" &&
                         loadPcdGrid(c.scans[s].path, grid, std::nullopt, nullptr);
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3f> points;
    std::vector<float> model_d(c.models.size(), 0.f);
    if (by_grid) {
      // Each model's d as on the whole scan: the grid mesh's vertices are its finite points in
      // row-major order, and its area is summed band by band.
      points.reserve(grid.size());
      for (const auto& q : grid)
        if (q.getVector3fMap().allFinite()) points.push_back(q.getVector3fMap());
      const float spacing = medianNeighborSpacing(points);
      const double area = organizedMeshArea(grid, MeshLoadOptions().organized_max_edge_factor);
      for (std::size_t m = 0; m < c.models.size(); ++m) {
        const float d = sceneSamplingInterval(
            spacing, area, boundingExtent(c.models[m].surface.positions()), c.params.pipeline);
        if (d > 0.f && std::isfinite(d)) model_d[m] = d;
      }
    } else {
      SurfaceInput surface;
      if (!keptScan(c, s, surface, why)) return false;
      // The extent and the occupied cores in the file's coordinates (the shift added back).
      shift = surface.shift;
      points = surface.positions();
      // Each model's d on the whole scan (its point spacing, its area under the sample bound).
      const auto whole = std::make_shared<const SurfaceInput>(std::move(surface));
      for (std::size_t m = 0; m < c.models.size(); ++m) {
        Recognizer r(c.params);
        r.setModel(c.models[m].surface);
        r.setScene(whole);
        const ResolvedParameters resolved = r.resolve();
        if (resolved.ok) model_d[m] = resolved.d;
      }
    }
    double x0 = std::numeric_limits<double>::max(), y0 = x0;
    double x1 = std::numeric_limits<double>::lowest(), y1 = x1;
    for (const auto& p : points) {
      x0 = std::min(x0, p.x() + shift.x());
      y0 = std::min(y0, p.y() + shift.y());
      x1 = std::max(x1, p.x() + shift.x());
      y1 = std::max(y1, p.y() + shift.y());
    }
    // At most kMaxTiles cores per scan: a tile size far below the scan's extent is a mistake
    // (a unit slip), not a campaign of billions of tasks.
    constexpr double kMaxTiles = 1e5;
    const double cells =
        (std::floor((x1 - x0) / size) + 1.0) * (std::floor((y1 - y0) / size) + 1.0);
    if (!(cells <= kMaxTiles)) {
      std::ostringstream m;
      m << size << " cuts scan '" << c.scans[s].path << "' (" << (x1 - x0) << " x " << (y1 - y0)
        << " in x and y) into " << cells << " tiles, more than " << kMaxTiles
        << ": give a larger tile size (in the scan file's units)";
      *why = m.str();
      return false;
    }
    const long nx = static_cast<long>(std::floor((x1 - x0) / size)) + 1;
    const long ny = static_cast<long>(std::floor((y1 - y0) / size)) + 1;
    std::vector<char> occupied(static_cast<std::size_t>(nx * ny), 0);
    for (const auto& p : points) {
      const long i = std::min(nx - 1, static_cast<long>((p.x() + shift.x() - x0) / size));
      const long j = std::min(ny - 1, static_cast<long>((p.y() + shift.y() - y0) / size));
      occupied[static_cast<std::size_t>(j * nx + i)] = 1;
    }
    // An organized binary PCD: each tile's block of the grid (rows and columns of the points
    // inside its crop box, 2 more on each side: MeshLoadOptions::grid_window).
    std::vector<std::array<long, 4>> block;  // per core: first row, last row, first, last column
    if (by_grid) {
      block.assign(occupied.size(),
                   {std::numeric_limits<long>::max(), -1, std::numeric_limits<long>::max(), -1});
      for (long r = 0; r < static_cast<long>(grid.height); ++r)
        for (long col = 0; col < static_cast<long>(grid.width); ++col) {
          const Eigen::Vector3f p =
              grid.at(static_cast<int>(col), static_cast<int>(r)).getVector3fMap();
          if (!p.allFinite()) continue;
          // The cores whose crop box (core grown by pad in x and y) may hold p, one more on
          // each side against rounding; the test below decides.
          const long i0 = std::max(0L, static_cast<long>(std::ceil((p.x() - x0 - pad) / size)) - 2);
          const long i1 =
              std::min(nx - 1, static_cast<long>(std::floor((p.x() - x0 + pad) / size)) + 1);
          const long j0 = std::max(0L, static_cast<long>(std::ceil((p.y() - y0 - pad) / size)) - 2);
          const long j1 =
              std::min(ny - 1, static_cast<long>(std::floor((p.y() - y0 + pad) / size)) + 1);
          for (long j = j0; j <= j1; ++j)
            for (long i = i0; i <= i1; ++i) {
              // The test of cropSurface() on the task's crop box, in floats as there.
              const double cx0 = x0 + static_cast<double>(i) * size,
                           cy0 = y0 + static_cast<double>(j) * size;
              if (p.x() < static_cast<float>(cx0 - pad) ||
                  p.x() > static_cast<float>(cx0 + size + pad) ||
                  p.y() < static_cast<float>(cy0 - pad) ||
                  p.y() > static_cast<float>(cy0 + size + pad))
                continue;
              auto& b = block[static_cast<std::size_t>(j * nx + i)];
              b = {std::min(b[0], r), std::max(b[1], r), std::min(b[2], col), std::max(b[3], col)};
            }
        }
      for (auto& b : block)
        if (b[1] >= 0)
          b = {std::max(0L, b[0] - 2), std::min(static_cast<long>(grid.height) - 1, b[1] + 2),
               std::max(0L, b[2] - 2), std::min(static_cast<long>(grid.width) - 1, b[3] + 2)};
    }
    std::size_t tiles = 0;
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        if (!occupied[static_cast<std::size_t>(j * nx + i)]) continue;
        ++tiles;
        const double cx0 = x0 + static_cast<double>(i) * size,
                     cy0 = y0 + static_cast<double>(j) * size;
        const std::array<double, 4> core = {cx0, cy0, cx0 + size, cy0 + size};
        const std::array<double, 6> crop = {core[0] - pad, core[1] - pad, -1e30,
                                            core[2] + pad, core[3] + pad, 1e30};
        for (std::size_t g = 0; g < c.groups.size(); ++g) {
          CampaignTask t;
          t.scan = s;
          t.group = g;
          t.id = c.scans[s].name + "/tile_" + std::to_string(i) + "_" + std::to_string(j);
          if (c.groups.size() > 1) t.id += "/" + c.group_names[g];
          t.crop = crop;
          t.core = core;
          for (std::size_t m : c.groups[g]) t.model_d.push_back(model_d[m]);
          if (!block.empty() && block[static_cast<std::size_t>(j * nx + i)][1] >= 0) {
            const auto& b = block[static_cast<std::size_t>(j * nx + i)];
            t.window = GridWindow{
                static_cast<std::size_t>(b[0]), static_cast<std::size_t>(b[1] - b[0] + 1),
                static_cast<std::size_t>(b[2]), static_cast<std::size_t>(b[3] - b[2] + 1)};
          }
          tiled.push_back(std::move(t));
        }
      }
    std::cerr << "scan " << c.scans[s].name << ": " << points.size() << " points, " << tiles
              << " tile(s) of " << size << " (grid " << nx << " x " << ny << ", padding " << pad
              << (block.empty() ? "" : "; each tile reads its block of the scan's grid") << ")\n";
  }
  c.tasks = std::move(tiled);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Journal

Journal::~Journal() {
  if (file_) std::fclose(file_);
}

bool Journal::open(const Campaign& c, std::vector<TaskState>& states, std::string* why) {
  path_ = c.journalPath();
  states.assign(c.tasks.size(), TaskState());
  std::error_code ec;
  fs::create_directories(c.out_dir, ec);
  if (ec) {
    *why = "--out '" + c.out_dir + "': cannot create the folder (" + ec.message() + ")";
    return false;
  }
  const json definition = c.definition();
  bool fresh = true, torn = false;
  if (fs::exists(path_)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) {
      *why = "cannot read the journal '" + path_ + "'";
      return false;
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    torn = !text.empty() && text.back() != '\n';
    std::vector<std::string> lines;
    std::istringstream split(text);
    for (std::string line; std::getline(split, line);)
      if (!line.empty()) lines.push_back(line);
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const std::string where = "the journal '" + path_ + "' line " + std::to_string(k + 1);
      json e = json::parse(lines[k], nullptr, false);
      if (e.is_discarded() || !e.is_object()) {
        if (k + 1 == lines.size() && torn) break;  // cut short by a stop while it was written
        *why = where + " is not a JSON object: the file is damaged (remove it to start over)";
        return false;
      }
      const std::string event = e.value("event", "");
      if (k == 0) {
        if (event != "campaign" || !e.contains("definition")) {
          *why = where + " is not a campaign's first line (remove the file to start over)";
          return false;
        }
        if (e["definition"] != definition) {
          *why = "'" + path_ +
                 "' is the journal of another campaign (its scans, models, model groups or "
                 "parameters differ from these): give another --out, or remove the folder to "
                 "start over";
          return false;
        }
        continue;
      }
      const std::size_t t = e.value("task", static_cast<std::size_t>(-1));
      if (t >= states.size() || e.value("id", "") != c.tasks[t].id) {
        *why = where + ": no such task in this campaign (the file is damaged)";
        return false;
      }
      TaskState& s = states[t];
      if (event == "start") {
        ++s.attempts;
        s.rank = e.value("rank", -1);
        s.host = e.value("host", "");
      } else if (event == "done") {
        s.done = true;
        s.exit_code = e.value("exit", -1);
        s.seconds = e.value("seconds", 0.0);
        s.instances = e.value("instances", static_cast<std::size_t>(0));
        s.rank = e.value("rank", -1);
        s.host = e.value("host", "");
      } else if (event == "failed") {
        s.last_error = e.value("why", "");
        s.seconds = e.value("seconds", 0.0);
      } else if (event == "stopped") {
        s.attempts = std::max(0, s.attempts - 1);
      } else {
        *why = where + ": unknown event '" + event + "' (the file is damaged)";
        return false;
      }
    }
    fresh = lines.empty();
  }
  file_ = std::fopen(path_.c_str(), "ab");
  if (!file_) {
    *why = "cannot write the journal '" + path_ + "' (" + std::strerror(errno) + ")";
    return false;
  }
  if (torn && std::fputc('\n', file_) == EOF) {
    *why = "cannot write the journal '" + path_ + "'";
    return false;
  }
  if (fresh) return append({{"event", "campaign"}, {"definition", definition}}, why);
  return true;
}

bool Journal::append(const json& line, std::string* why) {
  const std::string text = line.dump() + "\n";
  if (!file_ || std::fwrite(text.data(), 1, text.size(), file_) != text.size() ||
      std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
    *why = "cannot append to the journal '" + path_ + "' (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Tasks

json TaskOutcome::toJson() const {
  return {{"task", task},
          {"exit", exit_code},
          {"seconds", seconds},
          {"instances", instances},
          {"why", why}};
}

TaskOutcome TaskOutcome::fromJson(const json& j) {
  TaskOutcome o;
  o.task = j.value("task", static_cast<std::size_t>(0));
  o.exit_code = j.value("exit", 2);
  o.seconds = j.value("seconds", 0.0);
  o.instances = j.value("instances", static_cast<std::size_t>(0));
  o.why = j.value("why", "");
  return o;
}

namespace {

/// Instances of every model in a parts list's result.json.
std::size_t countInstances(const json& result) {
  std::size_t n = 0;
  if (result.contains("models") && result["models"].is_array())
    for (const auto& m : result["models"])
      if (m.contains("instances") && m["instances"].is_array()) n += m["instances"].size();
  return n;
}

bool readJson(const fs::path& path, json& out, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read '" + path.string() + "'";
    return false;
  }
  out = json::parse(in, nullptr, false);
  if (out.is_discarded()) {
    *why = "'" + path.string() + "' is not JSON";
    return false;
  }
  return true;
}

}  // namespace

TaskOutcome runCampaignTask(const Campaign& c, std::size_t index, const CampaignTask& t) {
  TaskOutcome out;
  out.task = index;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    std::vector<PartsModel> models;
    for (std::size_t m : c.groups.at(t.group)) models.push_back(c.models.at(m));
    for (std::size_t k = 0; k < models.size() && k < t.model_d.size(); ++k)
      models[k].interval = t.model_d[k];
    std::vector<SceneInput> scenes(1);
    scenes[0].label = c.scans.at(t.scan).path;
    scenes[0].out_dir = c.taskDir(t.id);
    scenes[0].crop = t.crop;
    if (t.window) {  // a tile that reads its block of the scan's grid (then crops it)
      scenes[0].load.grid_window = t.window;
      float d = 0.f;  // the smallest d of the task's models
      for (float md : t.model_d)
        if (md > 0.f && (d == 0.f || md < d)) d = md;
      scenes[0].load.grid_max_spacing = static_cast<float>(c.grid_spacing_ratio) * d;
      // Only the grid near the crop box is meshed (the block may span much more of the grid).
      if (t.crop) {
        const std::array<double, 6>& b = *t.crop;
        scenes[0].load.grid_keep_box =
            std::make_pair(Eigen::Vector3d(b[0], b[1], b[2]).cast<float>(),
                           Eigen::Vector3d(b[3], b[4], b[5]).cast<float>());
      }
    } else if (t.crop) {  // a tile: its box of the scan this process read last (or reads now)
      std::string why;
      if (!keptScan(c, t.scan, scenes[0].surface, &why) || !finishScene(scenes[0], &why)) {
        out.exit_code = kExitUsage;
        out.why = why;
        out.seconds = secondsSince(t0);
        return out;
      }
    }
    SceneRun run;
    run.argv = c.argv;
    run.params = c.params;
    run.params.execution.cancel = &interruptFlag();
    run.params_path = c.params_path;
    run.width = c.width;
    run.height = c.height;
    Progress progress(stderr, false, true);
    int code;
    {
      const QuietStdout quiet;  // the parts list's table: campaign.json has it
      code = recognizePartsScenes(models, scenes, run, progress, c.modelsDir(),
                                  ModelCacheUse::kReadIfFits);
    }
    out.exit_code = code;
    if (code == kExitFound || code == kExitNone) {
      json result;
      std::string why;
      if (!readJson(fs::path(c.taskDir(t.id)) / "result.json", result, &why)) {
        out.exit_code = kExitUsage;
        out.why = why;
      } else {
        out.instances = countInstances(result);
      }
    } else if (code != kExitInterrupted) {
      out.exit_code = kExitUsage;
      out.why = lastErrorMessage();
    }
  } catch (const std::exception& e) {
    out.exit_code = kExitUsage;
    out.why = std::string("error: ") + e.what();
  }
  out.seconds = secondsSince(t0);
  return out;
}

bool prepareCampaignModels(const Campaign& c, std::string* why) {
  for (const PartsModel& m : c.models) {
    ModelCache cache;
    if (!openModelCache(c.modelsDir(), m.path, cache, why, m.name, m.scale)) return false;
    if (fs::exists(cache.file)) continue;  // prepared by an earlier run of this campaign
    const auto t0 = std::chrono::steady_clock::now();
    RecognizerParams params = c.params;
    params.execution.cancel = &interruptFlag();
    std::shared_ptr<PreparedModel> prepared;
    if (!prepareModelFile(m.surface, params, cache, prepared, why)) {
      *why = m.where + ": model '" + m.path + "': " + *why;
      return false;
    }
    std::cerr << "model " << m.name << ": prepared at d = " << prepared->d << " in "
              << secondsSince(t0) << " s -> " << cache.file << "\n";
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Scheduling

namespace {

double wallClock() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

CampaignScheduler::CampaignScheduler(const Campaign& c, Journal& journal,
                                     std::vector<TaskState> states)
    : c_(c), journal_(journal), states_(std::move(states)) {
  for (std::size_t t = 0; t < states_.size(); ++t)
    if (!states_[t].done && states_[t].attempts < c_.max_attempts) queue_.push_back(t);
}

std::optional<std::size_t> CampaignScheduler::next() {
  if (interruptFlag() || queue_.empty()) return std::nullopt;
  if (c_.max_tasks > 0 && started_ >= c_.max_tasks) return std::nullopt;
  const std::size_t t = queue_.front();
  queue_.pop_front();
  return t;
}

bool CampaignScheduler::started(std::size_t task, int rank, long pid, const std::string& host,
                                std::string* why) {
  TaskState& s = states_.at(task);
  ++s.attempts;
  s.rank = rank;
  s.host = host;
  ++started_;
  ++running_;
  return journal_.append({{"event", "start"},
                          {"task", task},
                          {"id", c_.tasks[task].id},
                          {"attempt", s.attempts},
                          {"rank", rank},
                          {"pid", pid},
                          {"host", host},
                          {"time", wallClock()}},
                         why);
}

bool CampaignScheduler::finished(const TaskOutcome& o, int rank, const std::string& host,
                                 std::string* why) {
  TaskState& s = states_.at(o.task);
  if (running_ > 0) --running_;
  json line = {{"task", o.task}, {"id", c_.tasks[o.task].id}, {"rank", rank},
               {"host", host},   {"seconds", o.seconds},      {"time", wallClock()}};
  s.seconds = o.seconds;
  if (o.exit_code == kExitFound || o.exit_code == kExitNone) {
    s.done = true;
    s.exit_code = o.exit_code;
    s.instances = o.instances;
    line["event"] = "done";
    line["exit"] = o.exit_code;
    line["instances"] = o.instances;
  } else if (o.exit_code == kExitInterrupted) {
    s.attempts = std::max(0, s.attempts - 1);  // not the task's fault
    line["event"] = "stopped";
  } else {
    s.last_error = o.why;
    line["event"] = "failed";
    line["why"] = o.why;
    if (s.attempts < c_.max_attempts) queue_.push_back(o.task);  // once more, after the others
  }
  return journal_.append(line, why);
}

void CampaignScheduler::report(const TaskOutcome& o, int rank) const {
  const TaskState& s = states_.at(o.task);
  std::ostringstream line;
  line << "task " << (o.task + 1) << " of " << c_.tasks.size() << " " << c_.tasks[o.task].id
       << ": ";
  if (s.done)
    line << o.instances << " instance(s)";
  else if (o.exit_code == kExitInterrupted)
    line << "stopped";
  else
    line << "failed (attempt " << s.attempts << " of " << c_.max_attempts << "): " << o.why;
  line << " on rank " << rank << " in " << o.seconds << " s\n";
  std::cerr << line.str();
}

int campaignExitCode(const Campaign& c, const std::vector<TaskState>& states) {
  bool pending = false, failed = false;
  for (const auto& s : states) {
    if (s.done) continue;
    if (s.attempts >= c.max_attempts)
      failed = true;
    else
      pending = true;
  }
  if (pending) return kCampaignIncomplete;
  return failed ? kCampaignFailed : kCampaignComplete;
}

std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}

int runCampaignLocal(Campaign& c, std::string* why) {
  const auto t0 = std::chrono::steady_clock::now();
  Journal journal;
  std::vector<TaskState> states;
  if (!journal.open(c, states, why)) return kExitUsage;
  if (!prepareCampaignModels(c, why)) return interruptFlag() ? kExitInterrupted : kExitUsage;
  CampaignScheduler scheduler(c, journal, std::move(states));
  const std::string host = hostName();
  while (const std::optional<std::size_t> t = scheduler.next()) {
    if (!scheduler.started(*t, 0, static_cast<long>(::getpid()), host, why)) return kExitUsage;
    const TaskOutcome outcome = runCampaignTask(c, *t, c.tasks[*t]);
    if (!scheduler.finished(outcome, 0, host, why)) return kExitUsage;
    scheduler.report(outcome, 0);
  }
  if (!writeCampaignJson(c, scheduler.states(), 1, secondsSince(t0), why)) return kExitUsage;
  if (interruptFlag()) return kExitInterrupted;
  return campaignExitCode(c, scheduler.states());
}

// ---------------------------------------------------------------------------------------------
// campaign.json

namespace {

/// The model's centre at the pose of `inst` (result.json's, in the scan file's frame).
Eigen::Vector3d posedCentre(const Eigen::Vector3d& centre, const json& inst) {
  const json& T = inst.at("T_scene_model");
  Eigen::Vector3d out;
  for (int r = 0; r < 3; ++r) {
    out[r] = T[r][3].get<double>();
    for (int k = 0; k < 3; ++k) out[r] += T[r][k].get<double>() * centre[k];
  }
  return out;
}

/// A cube of the scan's space (its integer coordinates at the scan's voxel side).
using Voxel = std::array<std::int64_t, 3>;

struct VoxelHash {
  std::size_t operator()(const Voxel& v) const {
    const auto u = [](std::int64_t x) { return static_cast<std::uint64_t>(x); };
    return static_cast<std::size_t>(u(v[0]) * 73856093u ^ u(v[1]) * 19349663u ^
                                    u(v[2]) * 83492791u);
  }
};

/// The voxels (side `side`, the scan file's frame) of the scan points that a task's
/// scan_points.ply labels with each (model, instance) of its result, sorted and unique. A
/// missing file gives none; a file this tool did not write, or a truncated one, is an error.
bool scanPointClaims(const fs::path& path, double side,
                     std::map<std::pair<int, int>, std::vector<Voxel>>& out, std::string* why) {
  out.clear();
  std::ifstream in(path, std::ios::binary);
  if (!in) return true;
  auto bad = [&](const std::string& problem) {
    *why = "'" + path.string() + "': " + problem + " (remove the task's folder and its lines in " +
           "journal.jsonl to run it again)";
    return false;
  };
  std::size_t count = 0, record = 0;
  bool vertex = false;
  int offset[5] = {-1, -1, -1, -1, -1};  // x, y, z, model, instance
  bool wide = false;
  for (std::string line; std::getline(in, line) && line != "end_header";) {
    std::istringstream words(line);
    std::string word, type, name;
    words >> word;
    if (word == "element") {
      words >> name >> count;
      vertex = name == "vertex";
      if (!vertex) return bad("an element other than vertex");
    } else if (word == "property" && vertex) {
      words >> type >> name;
      const std::size_t size = type == "double" ? 8 : (type == "float" || type == "int") ? 4 : 0;
      if (size == 0) return bad("a property of type '" + type + "'");
      const char* names[5] = {"x", "y", "z", "model", "instance"};
      for (int k = 0; k < 5; ++k)
        if (name == names[k]) offset[k] = static_cast<int>(record);
      if (name == "x") wide = type == "double";
      record += size;
    }
  }
  if (!in || std::count(offset, offset + 5, -1) > 0) return bad("not a labelled scan_points.ply");
  std::vector<char> bytes(record * 65536);
  for (std::size_t done = 0; done < count;) {
    const std::size_t n = std::min<std::size_t>(65536, count - done);
    if (!in.read(bytes.data(), static_cast<std::streamsize>(n * record)))
      return bad("truncated: " + std::to_string(count) + " points announced");
    for (std::size_t i = 0; i < n; ++i) {
      const char* r = bytes.data() + i * record;
      std::int32_t model, instance;
      std::memcpy(&model, r + offset[3], 4);
      std::memcpy(&instance, r + offset[4], 4);
      if (instance < 0) continue;
      Voxel v;
      bool inside = true;  // a finite point, within the integer range of the voxels
      for (int a = 0; a < 3 && inside; ++a) {
        double x;
        if (wide) {
          std::memcpy(&x, r + offset[a], 8);
        } else {
          float f;
          std::memcpy(&f, r + offset[a], 4);
          x = f;
        }
        const double cell = std::floor(x / side);
        inside = std::abs(cell) < 9e18;  // false for NaN too
        if (inside) v[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(cell);
      }
      if (inside) out[{model, instance}].push_back(v);
    }
    done += n;
  }
  for (auto& [key, voxels] : out) {
    std::sort(voxels.begin(), voxels.end());
    voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  }
  return true;
}

/// One instance a task found, before the instances of a scan's tasks are merged.
struct Found {
  std::size_t model = 0;
  double score = 0.0;
  Eigen::Vector3d centre;
  std::vector<Voxel> claims;  ///< the voxels of the scan points it explains in its task
  json placed;
};

/// The instances of one scan's tasks, best score first (then in task order), competing for the
/// scan's surface. An instance is the same as a kept one of its model whose centre lies within
/// that model's merge radius (Campaign::merge_radius: the same instance found by overlapping
/// tiles; it counts in the kept one's "found_by"). Otherwise it is dropped when more than
/// `shared_fraction` of its claimed voxels are claimed by kept instances of any model
/// (listed in `dropped`), and kept else.
json mergeFound(const Campaign& c, std::vector<Found> found, double shared_fraction,
                json& dropped) {
  std::stable_sort(found.begin(), found.end(),
                   [](const Found& a, const Found& b) { return a.score > b.score; });
  std::vector<Found*> kept;
  std::unordered_set<Voxel, VoxelHash> claimed;
  dropped = json::array();
  for (Found& f : found) {
    Found* same = nullptr;
    for (Found* k : kept)
      if (k->model == f.model && (k->centre - f.centre).norm() < c.merge_radius[f.model]) {
        same = k;
        break;
      }
    if (same) {
      same->placed["found_by"] = same->placed["found_by"].get<int>() + 1;
      continue;
    }
    const auto shared = static_cast<std::size_t>(std::count_if(
        f.claims.begin(), f.claims.end(), [&](const Voxel& v) { return claimed.count(v) > 0; }));
    if (!f.claims.empty() &&
        static_cast<double>(shared) > shared_fraction * static_cast<double>(f.claims.size())) {
      json d = f.placed;
      d["shared_fraction"] = static_cast<double>(shared) / static_cast<double>(f.claims.size());
      dropped.push_back(std::move(d));
      continue;
    }
    claimed.insert(f.claims.begin(), f.claims.end());
    f.placed["found_by"] = 1;
    kept.push_back(&f);
  }
  json out = json::array();
  for (Found* k : kept) out.push_back(std::move(k->placed));
  return out;
}

}  // namespace

bool writeCampaignJson(const Campaign& c, const std::vector<TaskState>& states, int ranks,
                       double seconds, std::string* why) {
  json j;
  j["tool"] = "pcl_spinrec_campaign";
  j["version"] = PCL_SPINREC_VERSION_STRING;
  j["command_line"] = c.argv;
  j["ranks"] = ranks;
  j["run_seconds"] = seconds;
  j["models"] = json::array();
  for (std::size_t g = 0; g < c.groups.size(); ++g)
    for (std::size_t m : c.groups[g])
      j["models"].push_back({{"name", c.models[m].name},
                             {"file", c.models[m].path},
                             {"scale", c.models[m].scale},
                             {"group", c.group_names[g]}});
  std::size_t done = 0, failed = 0, pending = 0, instances = 0;
  double task_seconds = 0.0;
  j["tasks"] = json::array();
  std::vector<json> scans(c.scans.size());
  std::vector<std::vector<Found>> found(c.scans.size());
  // Each scan's voxel side for the competition: twice its finest d (every task samples its
  // surface at least that densely).
  std::vector<double> voxel(c.scans.size(), 0.0);
  std::vector<std::pair<std::size_t, json>> results;  // (task, result.json) of the done tasks
  for (std::size_t s = 0; s < c.scans.size(); ++s)
    scans[s] = {{"name", c.scans[s].name},
                {"file", c.scans[s].path},
                {"tasks", json::array()},
                {"instances", json::array()}};
  for (std::size_t t = 0; t < c.tasks.size(); ++t) {
    const CampaignTask& task = c.tasks[t];
    const TaskState& st = states.at(t);
    const std::string state =
        st.done ? "done" : (st.attempts >= c.max_attempts ? "failed" : "pending");
    done += st.done;
    failed += state == "failed";
    pending += state == "pending";
    const fs::path folder = fs::path("scans") / task.id;
    json e = {{"id", task.id},
              {"scan", c.scans[task.scan].name},
              {"group", c.group_names[task.group]},
              {"state", state},
              {"attempts", st.attempts},
              {"rank", st.rank},
              {"host", st.host},
              {"seconds", st.seconds}};
    if (!st.last_error.empty()) e["error"] = st.last_error;
    if (st.done) {
      task_seconds += st.seconds;
      e["result"] = (folder / "result.json").string();
      json result;
      if (!readJson(fs::path(c.out_dir) / folder / "result.json", result, why)) return false;
      for (const auto& m : result.value("models", json::array())) {
        const double d = m.value("sampling_interval", 0.0);
        if (d > 0.0 && (voxel[task.scan] == 0.0 || 2.0 * d < voxel[task.scan]))
          voxel[task.scan] = 2.0 * d;
      }
      results.emplace_back(t, std::move(result));
      e["instances"] = st.instances;
    }
    if (task.core) e["core"] = *task.core;
    scans[task.scan]["tasks"].push_back(task.id);
    j["tasks"].push_back(std::move(e));
  }
  for (const auto& [t, result] : results) {
    const CampaignTask& task = c.tasks[t];
    const fs::path folder = fs::path(c.out_dir) / "scans" / task.id;
    std::map<std::pair<int, int>, std::vector<Voxel>> claims;
    bool any = false;
    for (const auto& m : result.value("models", json::array()))
      any = any || !m.value("instances", json::array()).empty();
    if (any && voxel[task.scan] > 0.0 &&
        !scanPointClaims(folder / "scan_points.ply", voxel[task.scan], claims, why))
      return false;
    const json models = result.value("models", json::array());
    for (std::size_t listed = 0; listed < models.size(); ++listed) {
      const json& m = models[listed];
      const std::string name = m.value("name", "");
      std::size_t model = 0;
      while (model < c.models.size() && c.models[model].name != name) ++model;
      if (model == c.models.size()) continue;
      const json list = m.value("instances", json::array());
      for (std::size_t k = 0; k < list.size(); ++k) {
        const json& inst = list[k];
        if (!inst.contains("T_scene_model")) continue;
        Found f;
        f.model = model;
        f.score = inst.value("score", 0.0);
        f.centre = posedCentre(c.model_centres[model], inst);
        // scan_points.ply labels a point with its model's position in the task's list and the
        // instance's position in that model's list.
        const auto it = claims.find({m.value("model", static_cast<int>(listed)),
                                     inst.value("instance", static_cast<int>(k))});
        if (it != claims.end()) f.claims = std::move(it->second);
        f.placed = {{"model", name}, {"task", task.id}};
        for (const char* key : {"instance", "T_scene_model", "translation", "rotation_axis",
                                "rotation_angle_deg", "score", "inliers", "rms"})
          if (inst.contains(key)) f.placed[key] = inst[key];
        found[task.scan].push_back(std::move(f));
      }
    }
  }
  for (std::size_t k = 0; k < scans.size(); ++k) {
    json dropped;
    scans[k]["instances"] = mergeFound(
        c, std::move(found[k]), c.params.pipeline.recognition.merge_shared_fraction, dropped);
    scans[k]["dropped_by_competition"] = std::move(dropped);
    instances += scans[k]["instances"].size();
  }
  j["scans"] = scans;
  j["summary"] = {{"scans", c.scans.size()}, {"models", c.models.size()},
                  {"tasks", c.tasks.size()}, {"done", done},
                  {"failed", failed},        {"pending", pending},
                  {"instances", instances},  {"task_seconds", task_seconds},
                  {"complete", pending == 0}};
  StagedFiles files{fs::path(c.out_dir)};
  return files.prepare(why) && files.add("campaign.json", j.dump(2) + "\n", why) &&
         files.commit(why);
}

}  // namespace pcl_spinrec::app
