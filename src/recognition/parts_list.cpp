#include "pcl_spinrec/recognition/parts_list.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/point_grid.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/resource_guard.h"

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

void PartsList::addModel(const std::string& name, SurfaceInput model, float sampling_interval) {
  names_.push_back(name);
  intervals_.push_back(sampling_interval);  // a bad one is refused by resolve(), with why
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
    RecognizerParams p = params_.recognizer;
    if (intervals_[m] != 0.f) p.pipeline.sampling_interval = intervals_[m];
    r.setParams(p);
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
    // Each model's level and images, then (stack_comparisons) one comparison of all their
    // images with the scene's, then the rest of each model's chain.
    std::vector<int> levels(group.size(), -1);
    for (std::size_t g = 0; g < group.size(); ++g) {
      const int m = group[g];
      PartsListModelResult& mr = out.models[static_cast<std::size_t>(m)];
      mr.scene = scene_index;
      if (!scene_ok) {
        mr.result.ok = true;  // as Recognizer::recognize() reports a scene without samples
        mr.result.reason = "scene at d = " + std::to_string(d) + ": " + why;
        mr.result.pipeline.sampling_interval = d;
        mr.result.warnings = resolved[static_cast<std::size_t>(m)].warnings;
        continue;
      }
      Recognizer& model = *models_[static_cast<std::size_t>(m)];
      const ResolvedParameters& rm = resolved[static_cast<std::size_t>(m)];
      if (store_.load) {
        const ModelRecord record = model.modelRecord(rm.d);
        std::shared_ptr<PreparedModel> kept;
        if (!store_.load(static_cast<std::size_t>(m), record, kept, &why))
          return refuse(std::move(out),
                        "model '" + names_[static_cast<std::size_t>(m)] + "': " + why, false);
        if (kept) model.setPreparedModel(std::move(kept), record);
      }
      levels[g] = model.beginOnScene(rm, scene, mr.result);
      if (mr.result.cancelled) return refuse(std::move(out), cancelledReason(), true);
    }
    std::vector<CorrespondenceResult> stacked;
    std::vector<int> stacked_of(group.size(), -1);  // index into `stacked`
    const auto ts = Clock::now();
    if (params_.stack_comparisons && scene_ok &&
        !stackComparisons(group, levels, scene, resolved, stacked, stacked_of, &why))
      return refuse(std::move(out), why, params_.recognizer.execution.cancelled());
    out.stacked_models.push_back(static_cast<int>(stacked.size()));
    out.stacked_seconds.push_back(stacked.empty() ? 0.0 : secondsSince(ts));
    for (std::size_t g = 0; g < group.size(); ++g) {
      if (levels[g] < 0) continue;
      const int m = group[g];
      PartsListModelResult& mr = out.models[static_cast<std::size_t>(m)];
      Recognizer& model = *models_[static_cast<std::size_t>(m)];
      const ResolvedParameters& rm = resolved[static_cast<std::size_t>(m)];
      model.finishOnScene(
          rm, scene, levels[g],
          stacked_of[g] >= 0 ? &stacked[static_cast<std::size_t>(stacked_of[g])] : nullptr,
          mr.result);
      if (mr.result.cancelled) return refuse(std::move(out), cancelledReason(), true);
      const std::shared_ptr<PreparedModel> prepared = model.preparedModel();
      if (store_.save && prepared && !prepared->levels.empty() &&
          !store_.save(static_cast<std::size_t>(m), *prepared, model.modelRecord(rm.d), &why))
        return refuse(std::move(out), "model '" + names_[static_cast<std::size_t>(m)] + "': " + why,
                      false);
    }
    out.scene_samples.push_back(std::move(scene.samples));
  }
  out.reference_scene =
      params_.compete ? competeForScanPoints(
                            out.models, out.scene_samples, out.scene_d,
                            params_.recognizer.pipeline.recognition.verification.min_valid_fraction)
                      : claimSceneSamples(out.models, out.scene_samples, out.scene_d);
  for (auto& mr : out.models)
    if (mr.shared_fraction.size() != mr.result.instances.size())
      mr.shared_fraction.assign(mr.result.instances.size(), 0.f);
  out.ok = true;
  return out;
}

bool PartsList::stackComparisons(const std::vector<int>& group, const std::vector<int>& levels,
                                 const PreparedScene& scene,
                                 const std::vector<ResolvedParameters>& resolved,
                                 std::vector<CorrespondenceResult>& stacked,
                                 std::vector<int>& stacked_of, std::string* why) const {
  std::vector<ModelImageSet> sets;
  std::vector<std::size_t> members;  // positions in `group`
  double rows = 0.0;
  const PipelineParams* pp = nullptr;
  for (std::size_t g = 0; g < group.size(); ++g) {
    if (levels[g] < 0) continue;
    const std::shared_ptr<PreparedModel> prepared =
        models_[static_cast<std::size_t>(group[g])]->preparedModel();
    const PreparedModel::Level& level = prepared->levels[static_cast<std::size_t>(levels[g])];
    if (level.image_points.empty()) continue;  // matchModel() says so on its own
    pp = &resolved[static_cast<std::size_t>(group[g])].pipeline;
    sets.push_back({&level.fine, pp->coarse_level > 0 ? &level.coarse : nullptr});
    members.push_back(g);
    rows += static_cast<double>(level.fine.rows());
  }
  if (sets.size() < 2 || scene.image_points.empty()) return true;  // nothing to share
  // The comparison's largest buffers, as one model's (findInstanceCorrespondences()) for all
  // the rows together.
  const ExecutionContext ctx = params_.recognizer.execution;
  const CorrespondenceParams& cp = pp->recognition.correspondences;
  const double bytes = comparisonBytes(rows, static_cast<double>(scene.fine.rows()), cp, ctx);
  if (!checkMemoryBudget("the stacked spin-image comparison", bytes,
                         std::to_string(static_cast<long long>(rows)) + " model images of " +
                             std::to_string(sets.size()) + " models",
                         ctx.max_memory_bytes, why))
    return false;
  stacked = findCorrespondencesStacked(sets, scene.fine,
                                       pp->coarse_level > 0 ? &scene.coarse : nullptr, cp, ctx);
  if (ctx.cancelled()) {
    if (why) *why = cancelledReason();
    return false;
  }
  for (std::size_t i = 0; i < members.size(); ++i) stacked_of[members[i]] = static_cast<int>(i);
  return true;
}

int referencePreparation(const std::vector<float>& scene_d) {
  int ref = -1;
  for (int g = 0; g < static_cast<int>(scene_d.size()); ++g)
    if (ref < 0 || scene_d[static_cast<std::size_t>(g)] < scene_d[static_cast<std::size_t>(ref)])
      ref = g;
  return ref;
}

int claimSceneSamples(std::vector<PartsListModelResult>& models,
                      const std::vector<SurfaceSamples>& scene_samples,
                      const std::vector<float>& scene_d) {
  const int ref = referencePreparation(scene_d);
  for (auto& mr : models) mr.claimed_samples.assign(mr.result.instances.size(), {});
  if (ref < 0 || static_cast<std::size_t>(ref) >= scene_samples.size()) return -1;
  const SurfaceSamples& reference = scene_samples[static_cast<std::size_t>(ref)];
  // Per other preparation, each reference sample's nearest sample there (within its d), built
  // when an instance of that preparation needs it.
  std::vector<std::vector<int>> nearest(scene_samples.size());
  auto nearestIn = [&](int g) -> const std::vector<int>& {
    std::vector<int>& map = nearest[static_cast<std::size_t>(g)];
    if (map.empty() && !reference.points.empty()) {
      const float d = scene_d[static_cast<std::size_t>(g)];
      const PointGrid grid(scene_samples[static_cast<std::size_t>(g)].points, std::max(d, 1e-9f));
      map.resize(reference.size());
      for (std::size_t f = 0; f < reference.size(); ++f)
        map[f] = grid.nearestWithin(reference.points[f], d);
    }
    return map;
  };
  for (auto& mr : models) {
    if (mr.scene < 0 || static_cast<std::size_t>(mr.scene) >= scene_samples.size()) continue;
    const std::size_t own = scene_samples[static_cast<std::size_t>(mr.scene)].size();
    std::vector<char> inlier(own, 0);
    for (std::size_t k = 0; k < mr.result.instances.size(); ++k) {
      const std::vector<int>& inliers = mr.result.instances[k].scene_inliers;
      std::vector<int>& claims = mr.claimed_samples[k];
      if (mr.scene == ref) {  // its own samples (scene_inliers are sorted and unique)
        for (int s : inliers)
          if (s >= 0 && static_cast<std::size_t>(s) < own) claims.push_back(s);
        continue;
      }
      for (int s : inliers)
        if (s >= 0 && static_cast<std::size_t>(s) < own) inlier[static_cast<std::size_t>(s)] = 1;
      const std::vector<int>& map = nearestIn(mr.scene);
      for (std::size_t f = 0; f < map.size(); ++f)
        if (map[f] >= 0 && inlier[static_cast<std::size_t>(map[f])])
          claims.push_back(static_cast<int>(f));
      for (int s : inliers)
        if (s >= 0 && static_cast<std::size_t>(s) < own) inlier[static_cast<std::size_t>(s)] = 0;
    }
  }
  return ref;
}

int competeForScanPoints(std::vector<PartsListModelResult>& models,
                         const std::vector<SurfaceSamples>& scene_samples,
                         const std::vector<float>& scene_d, float min_score) {
  const int ref = claimSceneSamples(models, scene_samples, scene_d);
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
  // The reference samples the kept instances hold.
  std::vector<char> held(ref >= 0 ? scene_samples[static_cast<std::size_t>(ref)].size() : 0, 0);
  std::vector<std::vector<char>> keep(models.size());
  std::vector<std::vector<float>> shared(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    keep[m].assign(models[m].result.instances.size(), 0);
    shared[m].assign(models[m].result.instances.size(), 0.f);
  }
  for (const Entry& e : entries) {
    PartsListModelResult& mr = models[static_cast<std::size_t>(e.model)];
    std::vector<int>& claims = mr.claimed_samples[static_cast<std::size_t>(e.instance)];
    std::size_t taken = 0;
    for (int f : claims) taken += held[static_cast<std::size_t>(f)] != 0;
    const float fraction =
        claims.empty() ? 0.f : static_cast<float>(taken) / static_cast<float>(claims.size());
    if (e.score * (1.f - fraction) < min_score) {
      ++mr.dropped_by_competition;
      continue;
    }
    keep[static_cast<std::size_t>(e.model)][static_cast<std::size_t>(e.instance)] = 1;
    shared[static_cast<std::size_t>(e.model)][static_cast<std::size_t>(e.instance)] = fraction;
    // It keeps the free samples only: no sample is claimed by two kept instances.
    std::vector<int> free;
    free.reserve(claims.size() - taken);
    for (int f : claims)
      if (!held[static_cast<std::size_t>(f)]) {
        held[static_cast<std::size_t>(f)] = 1;
        free.push_back(f);
      }
    claims = std::move(free);
  }
  for (std::size_t m = 0; m < models.size(); ++m) {
    std::vector<RefinedInstance>& instances = models[m].result.instances;
    std::vector<RefinedInstance> remaining;
    std::vector<float> fractions;
    std::vector<std::vector<int>> claims;
    for (std::size_t k = 0; k < instances.size(); ++k)
      if (keep[m][k]) {
        remaining.push_back(std::move(instances[k]));
        fractions.push_back(shared[m][k]);
        claims.push_back(std::move(models[m].claimed_samples[k]));
      }
    instances = std::move(remaining);
    models[m].shared_fraction = std::move(fractions);
    models[m].claimed_samples = std::move(claims);
    if (instances.empty() && models[m].dropped_by_competition > 0 &&
        models[m].result.reason.empty())
      models[m].result.reason = "every instance lay on the scan surface of a better instance";
  }
  return ref;
}

}  // namespace pcl_spinrec
