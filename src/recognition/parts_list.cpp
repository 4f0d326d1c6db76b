#include "pcl_spinrec/recognition/parts_list.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "pcl_spinrec/core/point_grid.h"

namespace pcl_spinrec {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

PartsListResult refuse(PartsListResult result, const std::string& reason, bool cancelled) {
  result.ok = false;
  result.cancelled = cancelled;
  result.reason = reason;
  PCL_ERROR("[pcl_spinrec::PartsList] %s\n", reason.c_str());
  return result;
}

/// Which models share a scene preparation: groups of model indices, each in ascending order of
/// its own d, starting at the smallest d not yet taken and holding the models within `factor`
/// of it. Models whose d did not resolve (d <= 0) get no group.
std::vector<std::vector<int>> groupByD(const std::vector<float>& d, float factor, bool share) {
  std::vector<int> order;
  for (int m = 0; m < static_cast<int>(d.size()); ++m)
    if (d[static_cast<std::size_t>(m)] > 0.f) order.push_back(m);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return d[static_cast<std::size_t>(a)] < d[static_cast<std::size_t>(b)];
  });
  std::vector<std::vector<int>> groups;
  for (int m : order) {
    const float dm = d[static_cast<std::size_t>(m)];
    if (share && !groups.empty() && dm <= factor * d[static_cast<std::size_t>(groups.back()[0])])
      groups.back().push_back(m);
    else
      groups.push_back({m});
  }
  return groups;
}

}  // namespace

bool PartsListParams::validate(std::string* why) const {
  if (!recognizer.validate(why)) return false;
  if (!(share_d_factor >= 1.f) || !std::isfinite(share_d_factor)) {
    if (why)
      *why = "share_d_factor must be a finite ratio >= 1 (1 = only equal d share), got " +
             std::to_string(share_d_factor);
    return false;
  }
  return true;
}

void PartsList::addModel(const std::string& name, SurfaceInput model) {
  names_.push_back(name);
  models_.push_back(std::make_unique<Recognizer>());
  models_.back()->setModel(std::move(model));
}

PartsListResult PartsList::recognize() const {
  PartsListResult out;
  std::string why;
  if (!params_.validate(&why)) return refuse(std::move(out), "invalid parameters: " + why, false);
  if (models_.empty()) return refuse(std::move(out), "no model: add one with addModel()", false);
  if (!scene_ || scene_->empty())
    return refuse(std::move(out), "no scene surface (empty mesh and cloud)", false);
  const std::size_t n = models_.size();
  out.models.resize(n);
  std::vector<ResolvedParameters> resolved(n);
  std::vector<float> own_d(n, 0.f);
  for (std::size_t m = 0; m < n; ++m) {
    Recognizer& r = *models_[m];
    out.models[m].name = names_[m];
    r.setParams(params_.recognizer);
    r.setScene(scene_);
    if (progress_) r.setProgressCallback(progress_);
    resolved[m] = r.resolve();
    if (resolved[m].ok) {
      own_d[m] = resolved[m].d;
    } else {
      RecognizerResult& res = out.models[m].result;
      res.reason = "model '" + names_[m] + "': " + resolved[m].reason;
      res.warnings = resolved[m].warnings;
    }
  }
  // The §4.5 planar filter compares the scene with one model: each model then has its own
  // preparation.
  const bool share = !params_.recognizer.pipeline.planar_filter;
  for (const std::vector<int>& group : groupByD(own_d, params_.share_d_factor, share)) {
    const int scene_index = static_cast<int>(out.scene_d.size());
    const float d = own_d[static_cast<std::size_t>(group[0])];
    // Members of a finer group's d resolve again at it (the memory guard at that d too).
    for (int m : group) {
      if (own_d[static_cast<std::size_t>(m)] == d) continue;
      RecognizerParams p = params_.recognizer;
      p.pipeline.sampling_interval = d;
      models_[static_cast<std::size_t>(m)]->setParams(p);
      resolved[static_cast<std::size_t>(m)] = models_[static_cast<std::size_t>(m)]->resolve();
    }
    const auto t0 = Clock::now();
    PreparedScene scene;
    const bool scene_ok = models_[static_cast<std::size_t>(group[0])]->prepareScene(
        resolved[static_cast<std::size_t>(group[0])], scene, &why);
    if (params_.recognizer.execution.cancelled())
      return refuse(std::move(out), cancelledReason(), true);
    out.scene_d.push_back(d);
    out.scene_seconds.push_back(secondsSince(t0));
    for (int m : group) {
      PartsListModelResult& mr = out.models[static_cast<std::size_t>(m)];
      mr.scene = scene_index;
      if (!scene_ok) {
        mr.result.ok = true;  // as Recognizer::recognize() reports a scene without samples
        mr.result.reason = "scene at d = " + std::to_string(d) + ": " + why;
        mr.result.pipeline.sampling_interval = d;
        mr.result.warnings = resolved[static_cast<std::size_t>(m)].warnings;
        continue;
      }
      mr.result = models_[static_cast<std::size_t>(m)]->recognizeOnScene(
          resolved[static_cast<std::size_t>(m)], scene);
      if (mr.result.cancelled) return refuse(std::move(out), cancelledReason(), true);
    }
    out.scene_samples.push_back(std::move(scene.samples));
  }
  if (params_.compete)
    competeForScanPoints(out.models, out.scene_samples, out.scene_d,
                         params_.recognizer.pipeline.recognition.verification.min_valid_fraction);
  for (auto& mr : out.models)
    if (mr.shared_fraction.size() != mr.result.instances.size())
      mr.shared_fraction.assign(mr.result.instances.size(), 0.f);
  out.ok = true;
  return out;
}

void competeForScanPoints(std::vector<PartsListModelResult>& models,
                          const std::vector<SurfaceSamples>& scene_samples,
                          const std::vector<float>& scene_d, float min_score) {
  struct Entry {
    int model, instance;
    float score;
  };
  std::vector<Entry> entries;
  for (int m = 0; m < static_cast<int>(models.size()); ++m) {
    const PartsListModelResult& mr = models[static_cast<std::size_t>(m)];
    if (mr.scene < 0 || mr.scene >= static_cast<int>(scene_samples.size())) continue;
    for (int k = 0; k < static_cast<int>(mr.result.instances.size()); ++k)
      entries.push_back({m, k, mr.result.instances[static_cast<std::size_t>(k)].score});
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.score > b.score; });
  // Per preparation, the samples kept instances hold; per kept instance, its samples' points
  // (for the instances of other preparations).
  std::vector<std::vector<char>> held(scene_samples.size());
  for (std::size_t g = 0; g < scene_samples.size(); ++g) held[g].assign(scene_samples[g].size(), 0);
  // Kept instances' points in grids of the largest query radius (max d / sqrt(2)).
  struct Kept {
    int scene;
    PointGrid grid;
  };
  float largest_d = 0.f;
  for (float d : scene_d) largest_d = std::max(largest_d, d);
  const float cell = std::max(largest_d, 1e-9f) / std::sqrt(2.f);
  std::vector<Kept> kept;
  std::vector<std::vector<char>> keep(models.size());
  std::vector<std::vector<float>> shared(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    keep[m].assign(models[m].result.instances.size(), 0);
    shared[m].assign(models[m].result.instances.size(), 0.f);
  }
  for (const Entry& e : entries) {
    PartsListModelResult& mr = models[static_cast<std::size_t>(e.model)];
    const RefinedInstance& inst = mr.result.instances[static_cast<std::size_t>(e.instance)];
    const int g = mr.scene;
    const SurfaceSamples& samples = scene_samples[static_cast<std::size_t>(g)];
    std::size_t taken = 0, valid = 0;
    for (int s : inst.scene_inliers) {
      if (s < 0 || static_cast<std::size_t>(s) >= samples.size()) continue;
      ++valid;
      bool is_held = held[static_cast<std::size_t>(g)][static_cast<std::size_t>(s)] != 0;
      for (std::size_t k = 0; k < kept.size() && !is_held; ++k) {
        if (kept[k].scene == g) continue;
        const float r = std::max(scene_d[static_cast<std::size_t>(g)],
                                 scene_d[static_cast<std::size_t>(kept[k].scene)]) /
                        std::sqrt(2.f);
        is_held = kept[k].grid.nearestWithin(samples.points[static_cast<std::size_t>(s)], r) >= 0;
      }
      taken += is_held;
    }
    const float fraction = valid > 0 ? static_cast<float>(taken) / static_cast<float>(valid) : 0.f;
    if (e.score * (1.f - fraction) < min_score) {
      ++mr.dropped_by_competition;
      continue;
    }
    keep[static_cast<std::size_t>(e.model)][static_cast<std::size_t>(e.instance)] = 1;
    shared[static_cast<std::size_t>(e.model)][static_cast<std::size_t>(e.instance)] = fraction;
    std::vector<Eigen::Vector3f> points;
    for (int s : inst.scene_inliers) {
      if (s < 0 || static_cast<std::size_t>(s) >= samples.size()) continue;
      held[static_cast<std::size_t>(g)][static_cast<std::size_t>(s)] = 1;
      points.push_back(samples.points[static_cast<std::size_t>(s)]);
    }
    kept.push_back({g, PointGrid(points, cell)});
  }
  for (std::size_t m = 0; m < models.size(); ++m) {
    std::vector<RefinedInstance>& instances = models[m].result.instances;
    std::vector<RefinedInstance> remaining;
    std::vector<float> fractions;
    for (std::size_t k = 0; k < instances.size(); ++k)
      if (keep[m][k]) {
        remaining.push_back(std::move(instances[k]));
        fractions.push_back(shared[m][k]);
      }
    instances = std::move(remaining);
    models[m].shared_fraction = std::move(fractions);
    if (instances.empty() && models[m].dropped_by_competition > 0 &&
        models[m].result.reason.empty())
      models[m].result.reason = "every instance lay on the scan surface of a better instance";
  }
}

}  // namespace pcl_spinrec
