#include "pcl_spinrec/simulation/scanner_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pcl_spinrec {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

int stepsIn(double lo, double hi, double step) {
  return std::max(1, static_cast<int>(std::ceil((hi - lo) / step - 1e-9)));
}

}  // namespace

bool ScannerParams::validate(std::string* why) const {
  if (!T_scene_scanner.allFinite()) return fail(why, "T_scene_scanner is not finite");
  if (!(azimuth_step_deg > 0.0) || !(elevation_step_deg > 0.0))
    return fail(why, "angular steps must be > 0 degrees");
  if (!(azimuth_max_deg > azimuth_min_deg) || azimuth_max_deg - azimuth_min_deg > 360.0 + 1e-9)
    return fail(why, "azimuth range must be non-empty and at most 360 degrees");
  if (!(elevation_max_deg > elevation_min_deg) || elevation_min_deg < -90.0 ||
      elevation_max_deg > 90.0)
    return fail(why, "elevation range must be non-empty and within [-90, 90] degrees");
  if (!(min_range >= 0.0) || !(max_range > min_range))
    return fail(why, "ranges need 0 <= min_range < max_range");
  if (!(range_noise_sigma >= 0.0) || !(range_noise_per_metre >= 0.0) ||
      !(incidence_noise_gain >= 0.0) || !(angular_jitter >= 0.0))
    return fail(why, "noise parameters must be >= 0");
  if (!(grazing_dropout_start_deg >= 0.0) ||
      !(grazing_dropout_end_deg > grazing_dropout_start_deg) || grazing_dropout_end_deg > 90.0)
    return fail(why, "grazing dropout needs 0 <= start < end <= 90 degrees");
  const double cells = static_cast<double>(width()) * height();
  // 5e8 cells hold 10 GB of grid: more is a typo (or a resolution factor far too high).
  if (cells > 5.0e8) return fail(why, "grid has more than 5e8 cells (angular steps too small)");
  return true;
}

int ScannerParams::width() const {
  return stepsIn(azimuth_min_deg, azimuth_max_deg, azimuth_step_deg);
}

int ScannerParams::height() const {
  return stepsIn(elevation_min_deg, elevation_max_deg, elevation_step_deg);
}

Eigen::Vector3d ScannerParams::cellDirection(int col, int row) const {
  // Cell centres: the grid covers [min, max] with half a step of margin on each side.
  const double az = (azimuth_min_deg + (col + 0.5) * azimuth_step_deg) * kDegToRad;
  const double el = (elevation_max_deg - (row + 0.5) * elevation_step_deg) * kDegToRad;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

double ScannerParams::noiseSigma(double range, double incidence) const {
  const double cos_i = std::max(std::cos(incidence), 1e-3);
  return (range_noise_sigma + range_noise_per_metre * range) *
         (1.0 + incidence_noise_gain * (1.0 / cos_i - 1.0));
}

ScannerParams ScannerParams::scaledResolution(double factor) const {
  ScannerParams out = *this;
  if (factor > 0.0) {
    out.azimuth_step_deg /= factor;
    out.elevation_step_deg /= factor;
  }
  return out;
}

bool ScanMeshParams::validate(std::string* why) const {
  if (!(edge_factor > 0.0)) return fail(why, "edge_factor must be > 0");
  if (!(max_grazing_deg > 0.0 && max_grazing_deg < 90.0))
    return fail(why, "max_grazing_deg must be in (0, 90)");
  if (!(max_edge_length >= 0.0)) return fail(why, "max_edge_length must be >= 0 (0 = no cap)");
  return true;
}

namespace {

/// Triangulates the cells of a scan grid (meshScanGrid()), collecting the vertices it uses.
class GridMesher {
 public:
  GridMesher(const ScanGrid& grid, const ScanMeshParams& params, ScanMesh& out)
      : grid_(grid),
        out_(out),
        cos_grazing_(std::cos(params.max_grazing_deg * 3.14159265358979323846 / 180.0)),
        cap_(params.max_edge_length > 0.0 ? static_cast<float>(params.max_edge_length)
                                          : std::numeric_limits<float>::infinity()),
        k_(static_cast<float>(params.edge_factor)),
        d_az_(grid.azimuth_step),
        d_el_(grid.elevation_step),
        d_diag_(std::sqrt(d_az_ * d_az_ + d_el_ * d_el_)),
        cell_vertex_(grid.points.size(), -1) {}

  /// The one or two triangles of the grid cell whose top-left corner is (row, col).
  void meshCell(int row, int col) {
    const int w = grid_.width;
    const int c00 = row * w + col, c10 = c00 + 1, c01 = c00 + w, c11 = c01 + 1;
    if (!grid_.valid(c00) || !grid_.valid(c10) || !grid_.valid(c01) || !grid_.valid(c11)) {
      meshThreeCorners({c00, c10, c11, c01});
      return;
    }
    const Eigen::Vector3f p00 = ideal(c00), p10 = ideal(c10), p01 = ideal(c01), p11 = ideal(c11);
    const bool top = edgeOk(c00, c10, d_az_, p00, p10);
    const bool bottom = edgeOk(c01, c11, d_az_, p01, p11);
    const bool left = edgeOk(c00, c01, d_el_, p00, p01);
    const bool right = edgeOk(c10, c11, d_el_, p10, p11);
    // Split along the shorter diagonal: it follows the surface better across creases.
    if ((p00 - p11).squaredNorm() <= (p10 - p01).squaredNorm()) {
      if (edgeOk(c00, c11, d_diag_, p00, p11)) {
        if (top && right) addTriangle(c00, c10, c11, p00, p10, p11);
        if (left && bottom) addTriangle(c00, c11, c01, p00, p11, p01);
      }
    } else if (edgeOk(c10, c01, d_diag_, p10, p01)) {
      if (top && left) addTriangle(c00, c10, c01, p00, p10, p01);
      if (right && bottom) addTriangle(c10, c11, c01, p10, p11, p01);
    }
  }

  TriangleMesh mesh() { return TriangleMesh(std::move(vertices_), std::move(triangles_)); }

 private:
  /// Noise-free position of a cell: the measured point pulled back to the true range along
  /// its ray.
  Eigen::Vector3f ideal(int cell) const {
    const Eigen::Vector3f ray = grid_.points[cell] - grid_.origin;
    return grid_.origin + ray * (grid_.true_ranges[cell] / ray.norm());
  }

  /// Edge test: longer than k * r * delta means the two returns are not neighbours on one
  /// surface.
  bool edgeOk(int a, int b, float delta, const Eigen::Vector3f& pa,
              const Eigen::Vector3f& pb) const {
    const float r = std::max(grid_.true_ranges[a], grid_.true_ranges[b]);
    const float len = (pa - pb).norm();
    return len <= k_ * r * delta && len <= cap_;
  }

  int vertexOf(int cell) {
    if (cell_vertex_[cell] < 0) {
      cell_vertex_[cell] = static_cast<int>(vertices_.size());
      vertices_.push_back(grid_.points[cell]);
      out_.vertex_cell.push_back(cell);
      out_.vertex_label.push_back(grid_.labels[cell]);
    }
    return cell_vertex_[cell];
  }

  /// Keeps triangle (a, b, c) if it faces the scanner at less than the grazing limit; winds it
  /// so its normal points toward the scanner.
  void addTriangle(int a, int b, int c, const Eigen::Vector3f& pa, const Eigen::Vector3f& pb,
                   const Eigen::Vector3f& pc) {
    const Eigen::Vector3f n = (pb - pa).cross(pc - pa);
    const Eigen::Vector3f to_scanner = grid_.origin - (pa + pb + pc) / 3.f;
    const float nn = n.norm() * to_scanner.norm();
    if (!(nn > 0.f)) return;
    const float cos_view = n.dot(to_scanner) / nn;
    if (std::abs(cos_view) < cos_grazing_) return;
    if (cos_view > 0.f)
      triangles_.emplace_back(vertexOf(a), vertexOf(b), vertexOf(c));
    else
      triangles_.emplace_back(vertexOf(a), vertexOf(c), vertexOf(b));
  }

  /// A cell with an invalid corner: three valid corners (in cyclic order `cs`) still make one
  /// triangle, so the borders of holes stay tight.
  void meshThreeCorners(const std::array<int, 4>& cs) {
    int missing = -1, count = 0;
    for (int q = 0; q < 4; ++q) {
      if (grid_.valid(cs[q]))
        ++count;
      else
        missing = q;
    }
    if (count != 3) return;
    const int a = cs[(missing + 1) % 4], b = cs[(missing + 2) % 4], c = cs[(missing + 3) % 4];
    const Eigen::Vector3f pa = ideal(a), pb = ideal(b), pc = ideal(c);
    // a-b and b-c are grid edges; a-c is the diagonal.
    const float dab = (a - b == 1 || b - a == 1) ? d_az_ : d_el_;
    const float dbc = (b - c == 1 || c - b == 1) ? d_az_ : d_el_;
    if (edgeOk(a, b, dab, pa, pb) && edgeOk(b, c, dbc, pb, pc) && edgeOk(a, c, d_diag_, pa, pc))
      addTriangle(a, b, c, pa, pb, pc);
  }

  const ScanGrid& grid_;
  ScanMesh& out_;
  const double cos_grazing_;
  const float cap_, k_, d_az_, d_el_, d_diag_;
  std::vector<int> cell_vertex_;
  std::vector<Eigen::Vector3f> vertices_;
  std::vector<Eigen::Vector3i> triangles_;
};

}  // namespace

ScanMesh meshScanGrid(const ScanGrid& grid, const ScanMeshParams& params) {
  ScanMesh out;
  const int w = grid.width;
  const int h = grid.height;
  if (w < 2 || h < 2 || grid.points.size() != static_cast<std::size_t>(w) * h) return out;
  GridMesher mesher(grid, params, out);
  for (int row = 0; row + 1 < h; ++row)
    for (int col = 0; col + 1 < w; ++col) mesher.meshCell(row, col);
  out.mesh = mesher.mesh();
  return out;
}

}  // namespace pcl_spinrec
