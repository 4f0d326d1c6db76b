#pragma once
/// \file scan_simulator.h
/// Casts the scanner's ray grid (scanner_model.h) against a set of posed triangle meshes through
/// a BVH (Embree, kept out of this header). std + Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/simulation/scanner_model.h"

namespace pcl_spinrec {

/// Per-instance outcome of a scan.
struct InstanceScanStats {
  std::size_t points = 0;  ///< returns labelled with this instance
  /// Returns the instance would give with nothing else in the scene (same rays, same noise and
  /// dropout draws); only counted for instances added with track_visibility.
  std::size_t unoccluded_points = 0;
  bool tracked = false;  ///< unoccluded_points was counted
  /// points / unoccluded_points in [0, 1]; NaN when not tracked or never in view.
  double visibleFraction() const;
};

/// Ray-casting laser scan simulator. Add instances (model mesh + T_scene_model), then scan() as
/// often as needed; the BVH is built once on the first scan after a change.
///
/// Each ray's noise, jitter and dropout are keyed on (seed, cell index) with a counter-based
/// generator, so a scan is byte-identical for a seed whatever the thread count.
class ScanSimulator {
 public:
  ScanSimulator();
  ~ScanSimulator();
  ScanSimulator(ScanSimulator&&) noexcept;
  ScanSimulator& operator=(ScanSimulator&&) noexcept;
  ScanSimulator(const ScanSimulator&) = delete;
  ScanSimulator& operator=(const ScanSimulator&) = delete;

  /// Adds `model` (model frame) placed by T_scene_model; returns its instance label (0, 1, ...).
  /// With track_visibility the scan also counts the instance's unoccluded returns (one extra ray
  /// per grid cell inside its bounding cone), which gives its visible fraction.
  int addInstance(const TriangleMesh& model, const Eigen::Matrix4f& T_scene_model,
                  bool track_visibility = true);
  std::size_t numInstances() const;
  /// Axis-aligned bounds of instance `label` in the scene frame (metres); NaN for a bad label.
  void instanceBounds(int label, Eigen::Vector3f& lo, Eigen::Vector3f& hi) const;

  /// Casts one ray per grid cell. False (with *why) for invalid params or an Embree failure.
  /// `stats` (optional) gets one entry per instance; `progress` (optional) is called from one
  /// thread with the fraction of rows done.
  bool scan(const ScannerParams& params, ScanGrid& grid,
            std::vector<InstanceScanStats>* stats = nullptr, std::string* why = nullptr,
            const std::function<void(double)>& progress = nullptr);

  /// Casts the rays of grid rows [row_begin, row_end) only, for a scan too large to hold:
  /// `band` gets those rows (band.height = row_end - row_begin, band.first_row = row_begin) and
  /// their counts. Noise is keyed on the whole grid's cell indices, so bands scanned one after
  /// another equal scan()'s grid row for row. False (with *why) for invalid params, an empty or
  /// out-of-grid row range, or an Embree failure.
  bool scanRows(const ScannerParams& params, int row_begin, int row_end, ScanGrid& band,
                std::string* why = nullptr);

  /// Counts each tracked instance's unoccluded returns into `stats` (resized to one entry per
  /// instance; `points` is left as it is, so a caller adds up the labels of its bands), as scan()
  /// does. False (with *why) for invalid params or an Embree failure.
  bool unoccludedStats(const ScannerParams& params, std::vector<InstanceScanStats>& stats,
                       std::string* why = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pcl_spinrec
