#pragma once
/// \file scanner_model.h
/// The terrestrial laser scanner model: spherical ray grid, noise, dropout, and the meshing of the
/// organised grid into a scan mesh (the kind of mesh the paper's inputs were, §5.1). std + Eigen.
///
/// Frames: the scanner frame has x forward, y left, z up. Azimuth is measured from +x toward +y,
/// elevation from the xy plane toward +z. Grid column i is an azimuth step, grid row j an elevation
/// step with row 0 at the top (image order, as PCL's organised clouds). Cell k = j * width + i.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Everything about one scan: pose, angular grid, range limits, noise and dropout, seed, threads.
struct ScannerParams {
  Eigen::Matrix4f T_scene_scanner = Eigen::Matrix4f::Identity();  ///< scanner pose (metres)
  double azimuth_min_deg = -180.0;     ///< first column's lower edge (degrees)
  double azimuth_max_deg = 180.0;      ///< last column's upper edge (degrees)
  double elevation_min_deg = -60.0;    ///< lowest row's lower edge (degrees)
  double elevation_max_deg = 60.0;     ///< top row's upper edge (degrees)
  double azimuth_step_deg = 0.036;     ///< column spacing (degrees; 0.036° ≈ 6.3 mm at 10 m)
  double elevation_step_deg = 0.036;   ///< row spacing (degrees)
  double min_range = 0.1;              ///< closer hits are not returned (metres)
  double max_range = 30.0;             ///< farther hits are not returned (metres)
  double range_noise_sigma = 0.002;    ///< Gaussian range noise at 0 m, normal incidence (metres)
  double range_noise_per_metre = 0.0;  ///< σ grows by this much per metre of range (m/m)
  /// σ is multiplied by 1 + gain * (1/cos(incidence) - 1): weaker returns at oblique incidence.
  double incidence_noise_gain = 0.0;
  double angular_jitter = 1e-4;  ///< standard deviation of beam pointing error (radians)
  /// Returns at incidence (angle between ray and surface normal) above the start are dropped with
  /// a probability rising linearly to 1 at the end (degrees).
  double grazing_dropout_start_deg = 80.0;
  double grazing_dropout_end_deg = 88.0;  ///< see grazing_dropout_start_deg (degrees)
  std::uint64_t seed = 1;                 ///< all noise is keyed on (seed, cell index)
  int num_threads = 0;                    ///< 0 = OpenMP default; results do not depend on it

  /// False (with the reason in *why) for steps <= 0, empty ranges, negative noise, etc.
  bool validate(std::string* why = nullptr) const;
  int width() const;   ///< number of azimuth steps
  int height() const;  ///< number of elevation steps
  /// Unit ray direction of grid cell (col, row) in the scanner frame, without jitter.
  Eigen::Vector3d cellDirection(int col, int row) const;
  /// Range noise standard deviation at `range` (metres) and `incidence` (radians).
  double noiseSigma(double range, double incidence) const;
  /// Copy with both angular steps divided by `factor` (factor 0.5 = a quarter of the rays).
  ScannerParams scaledResolution(double factor) const;
};

/// The raw result of a scan: one entry per grid cell.
struct ScanGrid {
  int width = 0;      ///< azimuth steps
  int height = 0;     ///< elevation steps
  int first_row = 0;  ///< scanner row of this grid's row 0 (a band of a larger scan; else 0)
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();  ///< sensor origin in the scene (metres)
  float azimuth_step = 0.f;                          ///< radians
  float elevation_step = 0.f;                        ///< radians
  std::vector<Eigen::Vector3f> points;  ///< measured points, scene frame; NaN where no return
  std::vector<float> true_ranges;       ///< noise-free range along the cast ray; NaN: no return
  std::vector<int> labels;              ///< instance index of the return, -1 where none
  std::size_t rays = 0;                 ///< rays cast (width * height)
  std::size_t returns = 0;              ///< cells with a point
  std::size_t misses = 0;               ///< rays that hit nothing within max_range
  std::size_t out_of_range = 0;         ///< hits closer than min_range or beyond max_range
  std::size_t grazing_dropouts = 0;     ///< hits dropped at grazing incidence
  std::size_t backface_hits = 0;        ///< returns on the inside of a closed model
  bool valid(int cell) const { return labels[cell] >= 0; }
};

/// How the grid is triangulated (range-map meshing, literature §6).
struct ScanMeshParams {
  /// A triangle is dropped when an edge is longer than edge_factor * r * Δ, with r the larger
  /// range of its end points and Δ the angle between their rays (jump edges, literature §6).
  double edge_factor = 4.0;
  double max_grazing_deg = 80.0;  ///< drop a triangle seen more obliquely than this (degrees)
  double max_edge_length = 0.0;   ///< absolute cap on edge length; 0 = none (metres)
  bool validate(std::string* why = nullptr) const;
};

/// The scan mesh and where each of its vertices came from.
struct ScanMesh {
  TriangleMesh mesh;              ///< vertices = measured points used by a triangle
  std::vector<int> vertex_cell;   ///< grid cell of each mesh vertex
  std::vector<int> vertex_label;  ///< instance label of each mesh vertex
};

/// Two triangles per grid cell whose four corners returned, split along the shorter diagonal,
/// oriented toward the scanner. Decisions (edge length, grazing angle, diagonal) use the
/// noise-free positions so the mesh topology does not depend on the noise draw; the vertices are
/// the measured points. Vertices used by no triangle are left out.
ScanMesh meshScanGrid(const ScanGrid& grid, const ScanMeshParams& params);

}  // namespace pcl_spinrec
