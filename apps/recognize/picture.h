#pragma once
/// \file picture.h
/// result.png of pcl_spinrec_recognize: a small software point renderer (no display, no VTK)
/// showing the scene samples in grey and each recognized instance's model in its colour.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::app {

/// Parses "WxH" (e.g. "960x720"; 'X' also accepted) with 16 <= W, H <= 8192.
bool parseImageSize(const std::string& text, int& width, int& height, std::string* why);

/// Colour of instance k (cycles through a 7-colour palette), RGB 0..255.
Eigen::Vector3i instanceColor(std::size_t k);

/// Where result.png looks from and along which axes.
struct PictureView {
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  Eigen::Vector3f forward = Eigen::Vector3f::UnitX(), right = -Eigen::Vector3f::UnitY(),
                  up = Eigen::Vector3f::UnitZ();
  bool from_above = false;  ///< a floor scan: looked at from above, x right, y up
};

/// The view of a scene: from `eye` (the scanner, or the origin) toward `center`, z up (y down
/// when looking along z, a camera frame); but from above when the scene is flat (its height
/// under a quarter of its width) and fills only a thin band of the scanner's view (less than a
/// third as high as wide, as a floor seen at a grazing angle).
PictureView pictureView(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& center,
                        const Eigen::Vector3f& eye);

/// RGB pixels (row-major, top row first, 3 bytes per pixel) of the scene samples seen as
/// pictureView() says (from `eye` toward their centroid, or from above a floor scan), with every
/// instance's transformed model samples drawn over them, instance k in instanceColor(k). A white
/// picture when there are no scene samples.
std::vector<unsigned char> renderPicture(const RecognizerResult& result, const Eigen::Vector3f& eye,
                                         int width, int height);

/// One model's instances in a picture of several models: its samples, each instance's pose and
/// the colour it is drawn in.
struct PictureModel {
  const OrientedPoints* samples = nullptr;
  std::vector<Eigen::Matrix4f> poses;
  Eigen::Vector3i colour = Eigen::Vector3i::Zero();
};

/// renderPicture() of `scene` samples (spacing `d`) with the instances of several models, each
/// model in its own colour (a parts list's result.png).
std::vector<unsigned char> renderModels(const OrientedPoints& scene, float d,
                                        const std::vector<PictureModel>& models,
                                        const Eigen::Vector3f& eye, int width, int height);

}  // namespace pcl_spinrec::app
