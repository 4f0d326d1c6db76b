// The YCB-Video frame 000002 (issue 6 quality target: >= 3 of the 4 objects within 1 cm,
// symmetry-aware for the can). The
// models are 2621-point clouds sparser than d, so their surfaces are reconstructed
// (RecognizerParams::sparse_model_min_neighbors), and the reconstructions are much smoother
// than the depth frame, so their normals get extra averaging
// (RecognizerParams::max_extra_model_averaging). This test pins the count reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"
#include "support/ycb_frame.h"

namespace pcl_spinrec {
namespace {

const char* const kDir = "ycb_video_rgbd_frame000002/";

// The 640x480 depth grid rebuilt from the PLY's u, v pixel indices (float xyz, uchar label,
// ushort u, v per vertex; see the data set's README).

TEST(RecognizerYcb, FindsThreeOfTheFourObjectsInTheClutteredFrame) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  pcl::PointCloud<pcl::PointNormal> grid;
  ASSERT_TRUE(test::loadYcbFrameGrid(grid));
  SurfaceInput scene;
  std::string error;
  ASSERT_TRUE(surfaceFromCloud(grid, false, scene, &error)) << error;
  std::ifstream gt(test::dataPath(std::string(kDir) + "gt_poses_000002.txt"));
  ASSERT_TRUE(gt.good());
  std::string line;
  int objects = 0, found = 0, placed = 0, false_instances = 0;
  while (std::getline(gt, line)) {
    std::istringstream row(line);
    int cls = 0;
    std::string name;
    if (line.empty() || line[0] == '#' || !(row >> cls >> name)) continue;
    Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
    for (int k = 0; k < 12; ++k) row >> truth(k / 4, k % 4);
    if (!row) continue;
    ++objects;
    // The model: surface points, normals by PCA turned outward (away from the centroid).
    pcl::PointCloud<pcl::PointNormal> cloud;
    std::ifstream in(test::dataPath(std::string(kDir) + "models/" + name + "/points.xyz"));
    pcl::PointNormal p;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    while (in >> p.x >> p.y >> p.z) {
      cloud.push_back(p);
      centroid += p.getVector3fMap();
    }
    ASSERT_FALSE(cloud.empty()) << name;
    centroid /= static_cast<float>(cloud.size());
    cloud.sensor_origin_ = Eigen::Vector4f(centroid.x(), centroid.y(), centroid.z(), 1.f);
    SurfaceInput model;
    ASSERT_TRUE(surfaceFromCloud(cloud, false, model, &error)) << error;
    for (auto& q : *model.cloud) q.getNormalVector3fMap() *= -1.f;
    model.viewpoint.reset();

    RecognizerParams params;
    params.pipeline.num_threads = 2;
    Recognizer recognizer(params);
    recognizer.setModel(model);
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    ASSERT_TRUE(r.ok) << name << ": " << r.reason;
    EXPECT_TRUE(r.model_reconstructed) << name << ": " << r.model_note;
    // Found: ADD (the YCB-Video measure: mean distance of the model's points between the found
    // and the true pose) within 1 cm; for the can, symmetric about its axis, ADD-S (the distance
    // to the nearest model point of the other pose), which leaves its turn about the axis free.
    // Placed: the model centroid within 1 cm of the true one, whatever the orientation (the
    // measure this test used before it asked for ADD). Other instances are false, and so is
    // every instance within 1 cm of the truth but the first (the object found twice: without
    // RecognizerParams::merge_centroid_factor the sugar box comes out twice, turned by 108
    // degrees and right).
    const bool symmetric = name == "002_master_chef_can";
    const Eigen::Vector3f at = (truth * centroid.homogeneous()).head<3>();
    bool hit = false, near = false;
    int at_truth = 0;  // instances within 1 cm: more than one is the object found twice
    for (const auto& inst : r.instances) {
      const float e = ((inst.T_scene_model * centroid.homogeneous()).head<3>() - at).norm();
      std::vector<Eigen::Vector3f> posed, true_points;
      for (const auto& q : cloud) {
        const Eigen::Vector4f h(q.x, q.y, q.z, 1.f);
        posed.push_back((inst.T_scene_model * h).head<3>());
        true_points.push_back((truth * h).head<3>());
      }
      double add = 0.0, adds = 0.0;
      for (std::size_t i = 0; i < posed.size(); ++i) {
        add += (posed[i] - true_points[i]).norm();
        float nearest = std::numeric_limits<float>::infinity();
        for (const auto& other : posed)
          nearest = std::min(nearest, (other - true_points[i]).squaredNorm());
        adds += std::sqrt(nearest);
      }
      add /= static_cast<double>(cloud.size());
      adds /= static_cast<double>(cloud.size());
      const bool right = (symmetric ? adds : add) <= 0.01;
      if (right || e <= 0.01f)
        ++at_truth;
      else
        ++false_instances;
      hit = hit || right;
      near = near || right || e <= 0.01f;
      std::printf(
          "%s: instance %.1f mm from the truth (centroid), turned %.1f deg, ADD %.1f mm, "
          "ADD-S %.1f mm, score %.3f\n",
          name.c_str(), 1000.f * e, rotationDifferenceDeg(inst.T_scene_model, truth), 1000.0 * add,
          1000.0 * adds, inst.score);
    }
    found += hit;
    placed += near;
    false_instances += std::max(0, at_truth - 1);
    std::printf("%s: %s (%zu instances) %s\n", name.c_str(),
                hit ? "found" : (near ? "placed, wrong orientation" : "missed"), r.instances.size(),
                r.reason.c_str());
  }
  std::printf(
      "YCB frame 000002: %d of %d found (ADD / ADD-S for the can), %d placed within 1 cm, "
      "%d other instances\n",
      found, objects, placed, false_instances);
  EXPECT_EQ(objects, 4);
  // Reached: 3 of 4 by ADD (the sugar box, the pitcher; the can by ADD-S), all 4 placed (the
  // meat can turned by 178 degrees, ADD-S 2 mm); target 3 of 4.
  EXPECT_GE(found, 3);
  EXPECT_GE(placed, 4);
  // Reached: 2 (an instance 26 cm from the pitcher, score 0.19; one 8 cm from the meat can,
  // score 0.29). There were none before the correspondence cap went by rank alone
  // (CorrespondenceParams::rank_balanced_share 0.25 -> 1), which found the sugar box (before: 8 mm
  // off but turned by 108 degrees, ADD 83 mm) and the can (before: missed).
  EXPECT_LE(false_instances, 2);
}

}  // namespace
}  // namespace pcl_spinrec
