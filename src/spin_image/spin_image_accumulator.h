#pragma once
// Private to the spin_image stage: accumulates the spin map of Eq. (1) for one oriented point,
// shared by computeSpinImage() and the grid batch so both give identical images.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "pcl_spinrec/core/spin_image.h"

namespace pcl_spinrec {
namespace detail {

class SpinImageAccumulator {
 public:
  explicit SpinImageAccumulator(const SpinImageParams& params)
      : pcl_(params.layout == SpinImageLayout::kPcl),
        width_(params.image_width),
        cols_(params.cols()),
        bin_(static_cast<double>(params.bin_size)),
        image_(static_cast<std::size_t>(params.descriptorSize()), 0.0) {
    const double kPi = 3.14159265358979323846;
    // PCL's support_angle_cos == 0 means "off"; Johnson's 180 deg accepts every normal.
    use_angle_ = pcl_ ? params.support_angle_deg < 90 : params.support_angle_deg < 180;
    cos_threshold_ = std::cos(static_cast<double>(params.support_angle_deg) * kPi / 180.0);
    inv_bin_ = 1.0 / bin_;
    extent_ = bin_ * width_;
    half_extent_ = 0.5 * extent_;
    extent_sq_ = extent_ * extent_;
    // The PCL pre-test only rejects: 1e-3 relative margin >> float rounding of the exact test.
    pre_extent_ = static_cast<float>(extent_ * (1 + 1e-3));
    pre_extent_sq_ = pre_extent_ * pre_extent_;
  }

  /// Starts an image for (p, n); false when n cannot be normalised.
  bool begin(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    const float len = n.norm();
    if (!std::isfinite(len) || !(len > 0)) return false;
    p_ = p;
    n_ = n / len;
    std::fill(image_.begin(), image_.end(), 0.0);
    return true;
  }

  void add(const Eigen::Vector3f& q, const Eigen::Vector3f& nq) {
    if (pcl_) {
      addPcl(q, nq);
    } else {
      addJohnson(q, nq);
    }
  }

  /// Writes the finished image; false when no weight landed on it.
  bool finish(float* out) const {
    double sum = 0;
    for (double v : image_) sum += v;
    if (!(sum > 0)) return false;
    // PCL normalises to sum 1; Johnson keeps raw weight sums (correlation ignores scale).
    const double scale = pcl_ ? 1.0 / sum : 1.0;
    for (std::size_t k = 0; k < image_.size(); ++k) out[k] = static_cast<float>(image_[k] * scale);
    return true;
  }

 private:
  // Mirrors pcl::SpinImageEstimation (rectangular) step by step, in the same float/double mix,
  // so that results agree to rounding (pcl_notes §1.2, steps 5-8). A cheap float pre-test with
  // a generous margin first drops points clearly outside the cylinder (about half of the
  // support sphere) before the normal is read; the exact PCL test follows for the rest.
  void addPcl(const Eigen::Vector3f& q, const Eigen::Vector3f& nq) {
    const Eigen::Vector3f d = q - p_;
    const float dot_axis = d.dot(n_);
    const float dist_sq = d.squaredNorm();
    // Negated so that NaN coordinates are rejected too.
    if (!(std::abs(dot_axis) <= pre_extent_ && dist_sq - dot_axis * dot_axis <= pre_extent_sq_))
      return;
    if (use_angle_) {
      const double c = n_.dot(nq);
      // Unoriented normals (|cos|); written so that a NaN normal is rejected.
      if (!(std::abs(c) >= cos_threshold_)) return;
    }
    const double norm = std::sqrt(dist_sq);
    if (norm < 10 * std::numeric_limits<double>::epsilon()) return;  // the origin itself
    const double cos_axis = std::max(-1.0, std::min(1.0, dot_axis / norm));
    const double beta = norm * cos_axis;                               // Eq. (1)
    const double alpha = norm * std::sqrt(1.0 - cos_axis * cos_axis);  // Eq. (1)
    if (std::abs(beta) >= extent_ || alpha >= extent_) return;         // outside the cylinder
    // floor() of non-negative values is a truncation; beta / bin + W >= 0 here.
    int beta_bin = static_cast<int>(beta * inv_bin_ + width_);
    int alpha_bin = static_cast<int>(alpha * inv_bin_);
    double a_pos = alpha;
    double b_pos = beta;
    // A point on the outer lattice line would need node W+1; PCL moves it just inside.
    if (alpha_bin >= width_) {
      alpha_bin = width_ - 1;
      a_pos = bin_ * (alpha_bin + 1) - std::numeric_limits<double>::epsilon();
    }
    if (beta_bin >= 2 * width_) {
      beta_bin = 2 * width_ - 1;
      b_pos = bin_ * (beta_bin - width_ + 1) - std::numeric_limits<double>::epsilon();
    }
    const double a = a_pos / bin_ - alpha_bin;
    const double b = b_pos / bin_ - (beta_bin - width_);
    double* row = image_.data() + static_cast<std::size_t>(alpha_bin) * cols_ + beta_bin;
    row[0] += (1 - a) * (1 - b);
    row[cols_] += a * (1 - b);
    row[1] += (1 - a) * b;
    row[cols_ + 1] += a * b;
  }

  // Johnson & Hebert lattice (see SpinImageLayout::kJohnson). Geometry first (no normal read
  // for points outside the lattice), then the support angle.
  void addJohnson(const Eigen::Vector3f& q, const Eigen::Vector3f& nq) {
    const Eigen::Vector3f d = q - p_;
    const double dist_sq = d.squaredNorm();
    const double beta = d.dot(n_);  // Eq. (1)
    const double alpha_sq = dist_sq - beta * beta;
    // Negated so that NaN coordinates are rejected too.
    if (!(beta >= -half_extent_ && beta < half_extent_ && alpha_sq < extent_sq_)) return;
    if (!(dist_sq > 0)) return;  // the origin itself
    // Signed normals: the angle between n and n_x must be below the support angle.
    if (use_angle_ && !(static_cast<double>(n_.dot(nq)) > cos_threshold_)) return;
    const double alpha = std::sqrt(std::max(0.0, alpha_sq));  // Eq. (1)
    const double u = alpha * inv_bin_;
    const double v = beta * inv_bin_ + 0.5 * width_;
    const int c0 = std::min(static_cast<int>(u), width_ - 1);
    const int r0 = std::max(0, std::min(static_cast<int>(v), width_ - 1));  // v >= 0
    const double fu = u - c0;
    const double fv = v - r0;
    double* node = image_.data() + static_cast<std::size_t>(r0) * width_ + c0;
    const bool right = c0 + 1 < width_;
    const bool up = r0 + 1 < width_;
    node[0] += (1 - fu) * (1 - fv);
    if (right) node[1] += fu * (1 - fv);
    if (up) node[width_] += (1 - fu) * fv;
    if (right && up) node[width_ + 1] += fu * fv;
  }

  bool pcl_;
  int width_;
  int cols_;
  double bin_;
  double inv_bin_ = 0;
  double extent_ = 0;
  double half_extent_ = 0;
  double extent_sq_ = 0;
  float pre_extent_ = 0;
  float pre_extent_sq_ = 0;
  bool use_angle_ = false;
  double cos_threshold_ = 0;
  Eigen::Vector3f p_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f n_ = Eigen::Vector3f::UnitZ();
  std::vector<double> image_;
};

/// The weights a Johnson image of (p, n) would have in all and in its three rows around
/// beta = 0, without the image: the lattice and support-angle tests of
/// SpinImageAccumulator::addJohnson() and the same bilinear weights (dropped where the node is
/// missing), in float and without branches (the tests pass for about half of the points a ball
/// query visits, at random: as branches they cost more than the arithmetic). Agrees with the
/// image's sums to float rounding; for the batch's flat pre-test
/// (SpinImageBatchOptions::skip_flat_fraction), which allows for that with a margin.
class FlatWeight {
 public:
  explicit FlatWeight(const SpinImageParams& params)
      : width_(static_cast<float>(params.image_width)),
        mid_(params.image_width / 2),
        last_(params.image_width - 1) {
    const double kPi = 3.14159265358979323846;
    // Off: a threshold below every cosine.
    cos_threshold_ = params.support_angle_deg < 180
                         ? static_cast<float>(std::cos(
                               static_cast<double>(params.support_angle_deg) * kPi / 180.0))
                         : -2.f;
    const double bin = static_cast<double>(params.bin_size);
    inv_bin_ = static_cast<float>(1.0 / bin);
    half_extent_ = static_cast<float>(0.5 * bin * params.image_width);
    extent_sq_ = static_cast<float>(bin * params.image_width * bin * params.image_width);
  }

  bool begin(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    const float len = n.norm();
    if (!std::isfinite(len) || !(len > 0)) return false;
    p_ = p;
    n_ = n / len;
    total_ = flat_ = 0.0;
    return true;
  }

  /// Adds `count` points given as coordinate arrays (x, y, z) with their unit normals
  /// (nx, ny, nz): structure of arrays, so that the loop vectorises.
  void addRun(const float* x, const float* y, const float* z, const float* nx, const float* ny,
              const float* nz, std::size_t count) {
    const float px = p_.x(), py = p_.y(), pz = p_.z();
    const float ax = n_.x(), ay = n_.y(), az = n_.z();
    const float mid = static_cast<float>(mid_), last = static_cast<float>(last_);
    const float half = half_extent_, extent_sq = extent_sq_, inv_bin = inv_bin_, width = width_,
                cos_threshold = cos_threshold_;
    float total = 0.f, flat = 0.f;
    const auto n = static_cast<std::ptrdiff_t>(count);
#pragma omp simd reduction(+ : total, flat)
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      // (Plain selects instead of std::min / std::max and short-circuit tests: no control
      // flow in the loop, so that it vectorises.)
      const float dx = x[k] - px, dy = y[k] - py, dz = z[k] - pz;
      const float dist_sq = dx * dx + dy * dy + dz * dz;
      const float beta = dx * ax + dy * ay + dz * az;
      const float alpha_sq = dist_sq - beta * beta;
      const float c = ax * nx[k] + ay * ny[k] + az * nz[k];
      const int in = (beta >= -half) & (beta < half) & (alpha_sq < extent_sq) & (dist_sq > 0.f) &
                     (c > cos_threshold);
      // Column weight: 1, less the part that would go to the missing column W.
      const float u = std::sqrt(alpha_sq > 0.f ? alpha_sq : 0.f) * inv_bin;
      const float rest = width - u;
      const float column = rest < 1.f ? rest : 1.f;
      const float v0 = beta * inv_bin + 0.5f * width;
      const float v1 = v0 > 0.f ? v0 : 0.f;
      const float v = v1 < width ? v1 : width;
      // Row r0 = floor(v) (v >= 0) gets 1 - fv, row r0 + 1 (when it exists) fv.
      const float f0 = static_cast<float>(static_cast<int>(v));
      const float r0 = f0 < last ? f0 : last;
      const float fv = v - r0;
      const float in_rows = r0 == last ? 1.f - fv : 1.f;
      const float low = ((r0 >= mid - 1.f) & (r0 <= mid + 1.f)) ? 1.f - fv : 0.f;
      const float high = ((r0 >= mid - 2.f) & (r0 <= mid)) ? fv : 0.f;
      const float w = in ? column : 0.f;
      total += w * in_rows;
      flat += w * (low + high);
    }
    total_ += total;
    flat_ += flat;
  }

  double total() const { return total_; }
  double flat() const { return flat_; }

 private:
  float width_;
  int mid_;
  int last_;
  float cos_threshold_ = -2.f;
  float inv_bin_ = 0;
  float half_extent_ = 0;
  float extent_sq_ = 0;
  Eigen::Vector3f p_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f n_ = Eigen::Vector3f::UnitZ();
  double total_ = 0;
  double flat_ = 0;
};

}  // namespace detail
}  // namespace pcl_spinrec
