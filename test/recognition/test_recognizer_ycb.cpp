// The YCB-Video frame 000002 (issue 6 quality target: >= 3 of the 4 objects within 1 cm,
// symmetry-aware for the can). The
// models are 2621-point clouds sparser than d, so their surfaces are reconstructed
// (RecognizerParams::sparse_model_min_neighbors), and the reconstructions are much smoother
// than the depth frame, so their normals get extra averaging
// (RecognizerParams::max_extra_model_averaging). This test pins the count reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/parts_list.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"
#include "support/ycb_frame.h"

namespace pcl_spinrec {
namespace {

const char* const kDir = "ycb_video_rgbd_frame000002/";

/// The frame as a meshed surface and its ground-truth poses; false with `error` otherwise.
bool loadFrame(SurfaceInput& scene, std::vector<evaluation::TruthPose>& poses, std::string* error) {
  pcl::PointCloud<pcl::PointNormal> grid;
  if (!test::loadYcbFrameGrid(grid)) {
    *error = "the YCB frame grid could not be read";
    return false;
  }
  return surfaceFromCloud(grid, false, scene, error) &&
         evaluation::readYcbPoses(test::dataPath(std::string(kDir) + "gt_poses_000002.txt"), poses,
                                  error);
}

/// tallyYcbInstances() of a recognizer's instances.
test::YcbTally tally(const std::string& name, const std::vector<RecognizerInstance>& instances,
                     const evaluation::PoseDistance& distance, const Eigen::Matrix4f& truth,
                     const Eigen::Vector3f& centroid) {
  std::vector<Eigen::Matrix4f> poses;
  std::vector<float> scores;
  for (const auto& inst : instances) {
    poses.push_back(inst.T_scene_model);
    scores.push_back(inst.score);
  }
  return test::tallyYcbInstances(name, poses, scores, distance, truth, centroid);
}

TEST(RecognizerYcb, FindsThreeOfTheFourObjectsInTheClutteredFrame) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  SurfaceInput scene;
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(loadFrame(scene, poses, &error)) << error;
  int objects = 0, found = 0, placed = 0, false_instances = 0;
  for (const evaluation::TruthPose& object : poses) {
    const std::string& name = object.name;
    const Eigen::Matrix4f& truth = object.T_scene_model;
    ++objects;
    // The model: surface points, normals by PCA turned outward (away from the centroid).
    SurfaceInput model;
    Eigen::Vector3f centroid;
    ASSERT_TRUE(evaluation::loadYcbModel(
        test::dataPath(std::string(kDir) + "models/" + name + "/points.xyz"), model, centroid,
        &error, 2))
        << error;
    const evaluation::PoseDistance distance(model.positions(), truth);

    RecognizerParams params;
    params.execution.num_threads = 2;
    Recognizer recognizer(params);
    recognizer.setModel(model);
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    ASSERT_TRUE(r.ok) << name << ": " << r.reason;
    EXPECT_TRUE(r.model_reconstructed) << name << ": " << r.model_note;
    // Found: ADD (the YCB-Video measure: mean distance of the model's points between the found
    // and the true pose) within 1 cm, ADD-S for the can (tally()). Every instance within 1 cm
    // of the truth but the first is false too (the object found twice: without
    // RecognizerParams::merge_centroid_factor the sugar box comes out twice, turned by 108
    // degrees and right).
    const test::YcbTally t = tally(name, r.instances, distance, truth, centroid);
    const bool hit = t.found, near = t.placed;
    found += hit;
    placed += near;
    false_instances += t.false_instances + std::max(0, t.at_truth - 1);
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
  // meat can turned by 179 degrees, ADD-S 2 mm); target 3 of 4.
  EXPECT_GE(found, 3);
  EXPECT_GE(placed, 4);
  // Reached: 1 (an instance 27 cm from the pitcher, score 0.19, its scan surface continuing
  // beyond it at 2.3% of its inliers, under RecognizerParams::max_surface_continuation 0.03);
  // target 0.
  EXPECT_LE(false_instances, 1);
}

// The sugar box is a box to spin images: its half turn about the long axis fits the frame's
// points as well as the right pose, and by the pairs within d / 3 of the scene surface slightly
// better. The scanner tells them apart: the half turn puts model surface where the camera saw
// the table behind it. RecognitionParams::symmetry_see_through_check keeps the turn from
// replacing a pose it sees through more than; without it the box comes out at its half turn.
TEST(RecognizerYcb, TheSugarBoxHalfTurnSeesThroughMoreAndIsNotTaken) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  SurfaceInput scene;
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(loadFrame(scene, poses, &error)) << error;
  const auto box = std::find_if(poses.begin(), poses.end(), [](const evaluation::TruthPose& p) {
    return p.name == "004_sugar_box";
  });
  ASSERT_NE(box, poses.end());
  SurfaceInput model;
  Eigen::Vector3f centroid;
  ASSERT_TRUE(evaluation::loadYcbModel(
      test::dataPath(std::string(kDir) + "models/004_sugar_box/points.xyz"), model, centroid,
      &error, 2))
      << error;
  const evaluation::PoseDistance distance(model.positions(), box->T_scene_model);
  // The smallest ADD and ADD-S (m) over the instances, with the check on or off.
  auto bestErrors = [&](bool check) {
    RecognizerParams params;
    params.execution.num_threads = 2;
    params.pipeline.recognition.symmetry_see_through_check = check;
    Recognizer recognizer(params);
    recognizer.setModel(model);
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    EXPECT_TRUE(r.ok) << r.reason;
    std::pair<double, double> best(1e9, 1e9);
    for (const auto& inst : r.instances) {
      const double add = distance.add(inst.T_scene_model), adds = distance.adds(inst.T_scene_model);
      best = {std::min(best.first, add), std::min(best.second, adds)};
      std::printf(
          "sugar box, check %d: turned %.1f deg from the truth, ADD %.1f mm, ADD-S %.1f mm\n",
          check, rotationDifferenceDeg(inst.T_scene_model, box->T_scene_model), 1000.0 * add,
          1000.0 * adds);
    }
    return best;
  };
  // With the check: the right pose. Without: the box is still placed on its points (ADD-S within
  // 1 cm), but turned (ADD beyond it), so the check is what tells the two apart.
  const auto with = bestErrors(true), without = bestErrors(false);
  EXPECT_LE(with.first, 0.01);
  EXPECT_LE(without.second, 0.01);
  EXPECT_GT(without.first, 0.01);
}

// The four objects as one parts list: each keeps its own d unless another's is within
// PartsListParams::share_d_factor, and the instances of all four compete for the frame's
// surface, so that one object's points do not also carry an instance of another model.
TEST(RecognizerYcb, TheFourObjectsAsOnePartsList) {
  PCL_SPINREC_REQUIRE_DATA("ycb_video_rgbd_frame000002/scene_000002_cloud.ply");
  SurfaceInput scene;
  std::vector<evaluation::TruthPose> poses;
  std::string error;
  ASSERT_TRUE(loadFrame(scene, poses, &error)) << error;
  PartsListParams params;
  params.recognizer.execution.num_threads = 2;
  PartsList parts(params);
  std::vector<Eigen::Vector3f> centroids(poses.size());
  std::vector<evaluation::PoseDistance> distances;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    SurfaceInput model;
    ASSERT_TRUE(evaluation::loadYcbModel(
        test::dataPath(std::string(kDir) + "models/" + poses[k].name + "/points.xyz"), model,
        centroids[k], &error, 2))
        << error;
    distances.emplace_back(model.positions(), poses[k].T_scene_model);
    parts.addModel(poses[k].name, std::move(model));
  }
  parts.setScene(scene);
  const PartsListResult r = parts.recognize();
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(r.models.size(), poses.size());
  int found = 0, false_instances = 0, dropped = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const PartsListModelResult& m = r.models[k];
    ASSERT_TRUE(m.result.ok) << m.name << ": " << m.result.reason;
    ASSERT_EQ(m.shared_fraction.size(), m.result.instances.size());
    const test::YcbTally t =
        tally(m.name, m.result.instances, distances[k], poses[k].T_scene_model, centroids[k]);
    found += t.found;
    false_instances += t.false_instances + std::max(0, t.at_truth - 1);
    dropped += m.dropped_by_competition;
    std::printf(
        "%s: scene preparation %d (d = %.2f mm), %zu instances, %d dropped by the "
        "competition\n",
        m.name.c_str(), m.scene, 1000.f * r.scene_d[static_cast<std::size_t>(m.scene)],
        m.result.instances.size(), m.dropped_by_competition);
  }
  std::printf("parts list: %d of %zu found, %d false, %d dropped, %zu scene preparations\n", found,
              poses.size(), false_instances, dropped, r.scene_d.size());
  // Reached: 3 of 4 (as alone: the meat can turned by 179 degrees) and no false instance: the
  // pitcher's second instance, 27 cm off on the chef can's side, kept alone, lies on surface
  // that better instances hold. Each object's d is set by its size here (the frame's points are
  // 1-2 mm apart), four different d: four scene preparations.
  EXPECT_EQ(found, 3);
  EXPECT_EQ(false_instances, 0);
  EXPECT_EQ(dropped, 1);
  EXPECT_EQ(r.scene_d.size(), 4u);
}

}  // namespace
}  // namespace pcl_spinrec
