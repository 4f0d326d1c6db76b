#include "picture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_spinrec::app {

bool parseImageSize(const std::string& text, int& width, int& height, std::string* why) {
  const auto x = text.find_first_of("xX");
  auto number = [](const std::string& s, int& out) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos)
      return false;
    out = std::stoi(s);
    return true;
  };
  int w = 0, h = 0;
  if (x == std::string::npos || !number(text.substr(0, x), w) || !number(text.substr(x + 1), h)) {
    if (why)
      *why = "--image-size must be WIDTHxHEIGHT in pixels (e.g. 960x720), got '" + text + "'";
    return false;
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192) {
    if (why) *why = "--image-size: width and height must be 16 to 8192 pixels, got '" + text + "'";
    return false;
  }
  width = w;
  height = h;
  return true;
}

Eigen::Vector3i instanceColor(std::size_t k) {
  static const int palette[][3] = {{230, 60, 50},  {40, 170, 70},  {50, 110, 230}, {240, 170, 30},
                                   {170, 60, 200}, {30, 190, 190}, {250, 110, 180}};
  const auto& c = palette[k % 7];
  return {c[0], c[1], c[2]};
}

PictureView pictureView(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& center,
                        const Eigen::Vector3f& eye) {
  PictureView v;
  v.eye = eye;
  Eigen::Vector3f forward = center - eye;
  if (forward.norm() < 1e-9f) forward = Eigen::Vector3f::UnitX();
  forward.normalize();
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  // Looking along z: a camera frame (depth sensors, PCL scenes), where y points down.
  const bool along_z = std::abs(forward.dot(up)) > 0.95f;
  if (along_z) up = -Eigen::Vector3f::UnitY();
  Eigen::Vector3f right = forward.cross(up).normalized();
  up = right.cross(forward);
  // A floor scan seen from a tripod: the scene is flat (its height well under its width) and
  // fills a band of the scanner's view far wider than high (at most a third of the height a
  // picture of its width would have), the rest of the picture white. Looked at from above
  // instead (x to the right, y up), from high enough to hold the whole floor.
  if (!along_z && !points.empty()) {
    Eigen::Vector3f lo = points.front(), hi = points.front();
    float lo_u = std::numeric_limits<float>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      const Eigen::Vector3f q = p - eye;
      const float z = q.dot(forward);
      if (!(z > 0.f)) continue;
      lo_u = std::min(lo_u, q.dot(right) / z);
      hi_u = std::max(hi_u, q.dot(right) / z);
      lo_v = std::min(lo_v, q.dot(up) / z);
      hi_v = std::max(hi_v, q.dot(up) / z);
    }
    const Eigen::Vector3f extent = hi - lo;
    const float width = std::max(extent.x(), extent.y());
    const bool flat = extent.z() < 0.25f * width;
    const bool band = hi_u > lo_u && (hi_v - lo_v) < (hi_u - lo_u) / 3.f;
    if (flat && band && width > 0.f) {
      v.eye = Eigen::Vector3f(0.5f * (lo.x() + hi.x()), 0.5f * (lo.y() + hi.y()),
                              hi.z() + 1.5f * width);
      v.forward = -Eigen::Vector3f::UnitZ();
      v.up = Eigen::Vector3f::UnitY();
      v.right = Eigen::Vector3f::UnitX();
      v.from_above = true;
      return v;
    }
  }
  v.forward = forward;
  v.up = up;
  v.right = right;
  return v;
}

std::vector<unsigned char> renderModels(const OrientedPoints& scene, float d,
                                        const std::vector<PictureModel>& models,
                                        const Eigen::Vector3f& eye, int width, int height) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<unsigned char> rgb(pixels * 3, 255);
  std::vector<float> depth(pixels, std::numeric_limits<float>::infinity());
  if (scene.size() == 0) return rgb;
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  for (const auto& p : scene.points) center += p;
  center /= static_cast<float>(scene.size());
  const PictureView view = pictureView(scene.points, center, eye);
  const Eigen::Vector3f& forward = view.forward;
  const Eigen::Vector3f& right = view.right;
  const Eigen::Vector3f& up = view.up;
  const Eigen::Vector3f& camera = view.eye;
  // Focal length and image centre so that the scene's angular extent fills the picture.
  float lo_u = std::numeric_limits<float>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
  for (const auto& p : scene.points) {
    const Eigen::Vector3f v = p - camera;
    const float z = v.dot(forward);
    if (!(z > 0.f)) continue;
    const float tu = v.dot(right) / z, tv = v.dot(up) / z;
    lo_u = std::min(lo_u, tu);
    hi_u = std::max(hi_u, tu);
    lo_v = std::min(lo_v, tv);
    hi_v = std::max(hi_v, tv);
  }
  if (!(hi_u >= lo_u)) return rgb;  // nothing in front of the eye
  const float span_u = std::max(hi_u - lo_u, 1e-6f), span_v = std::max(hi_v - lo_v, 1e-6f);
  const float focal =
      0.94f * std::min(static_cast<float>(width) / span_u, static_cast<float>(height) / span_v);
  const float mid_u = 0.5f * (lo_u + hi_u), mid_v = 0.5f * (lo_v + hi_v);
  const float spacing = d;
  auto splat = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3i& c,
                   float bias) {
    const Eigen::Vector3f v = p - camera;
    const float z = v.dot(forward);
    if (!(z > 0.f)) return;
    const float u = static_cast<float>(width) / 2.f + focal * (v.dot(right) / z - mid_u);
    const float w = static_cast<float>(height) / 2.f - focal * (v.dot(up) / z - mid_v);
    if (!(std::abs(u) < 1e6f && std::abs(w) < 1e6f)) return;  // far off-screen or NaN
    const int radius = std::clamp(static_cast<int>(focal * spacing / z * 0.6f), 1, 6);
    const float shade = 0.35f + 0.65f * std::abs(n.dot(v.normalized()));
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = static_cast<int>(u) + dx, y = static_cast<int>(w) + dy;
        if (x < 0 || y < 0 || x >= width || y >= height) continue;
        const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                              static_cast<std::size_t>(x);
        if (z - bias >= depth[k]) continue;
        depth[k] = z - bias;
        for (int ch = 0; ch < 3; ++ch)
          rgb[3 * k + ch] =
              static_cast<unsigned char>(std::clamp(static_cast<float>(c[ch]) * shade, 0.f, 255.f));
      }
  };
  for (std::size_t i = 0; i < scene.size(); ++i)
    splat(scene.points[i], scene.normals[i], {200, 200, 200}, 0.f);
  for (const PictureModel& m : models) {
    if (!m.samples) continue;
    for (const Eigen::Matrix4f& T : m.poses) {
      const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
      const Eigen::Vector3f t = T.topRightCorner<3, 1>();
      for (std::size_t i = 0; i < m.samples->size(); ++i)
        splat(R * m.samples->points[i] + t, R * m.samples->normals[i], m.colour, 2.f * spacing);
    }
  }
  return rgb;
}

std::vector<unsigned char> renderPicture(const RecognizerResult& r, const Eigen::Vector3f& eye,
                                         int width, int height) {
  // One entry per instance: each in its own colour.
  std::vector<PictureModel> models;
  for (std::size_t k = 0; k < r.instances.size(); ++k)
    models.push_back({&r.pipeline.model_samples, {r.instances[k].T_scene_model}, instanceColor(k)});
  return renderModels(r.pipeline.scene_samples, r.pipeline.sampling_interval, models, eye, width,
                      height);
}

}  // namespace pcl_spinrec::app
