// Recognition on the 10 real Stanford bunny scans with ground truth (issue 6, quality target:
// 10 of 10 within 3 mm and 2 degrees). The scans are PLY point sets without faces or sensor
// position: normals by PCA, oriented toward the estimated view direction, Poisson-disk samples.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "evaluation/ground_truth.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

constexpr int kBunnyScansFound = 10;  // measured 2026-12-13: 10 of 10, 0.6-1.9 mm, 0.6-1.5 deg

TEST(RecognizerBunny, FindsTheModelInTheRealScans) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/gt_model_T_scan.txt");
  // gt_model_T_scan.txt: "<file> m00 ... m33" (row-major, p_model = T p_scan).
  std::map<std::string, Eigen::Matrix4f> truth;
  std::string error;
  ASSERT_TRUE(evaluation::readPoseTable(test::dataPath("stanford_bunny_scans/gt_model_T_scan.txt"),
                                        truth, &error))
      << error;
  ASSERT_EQ(truth.size(), 10u);
  SurfaceInput model;
  ASSERT_TRUE(loadSurface(test::dataPath("stanford_bunny_scans/reconstruction/bun_zipper.ply"),
                          model, &error))
      << error;
  int within = 0, reused = 0;
  // One Recognizer: the model is prepared for the first scan and kept for the others (J&H build
  // a model's images once).
  Recognizer recognizer;
  recognizer.setModel(model);
  for (const auto& [name, T_model_scan] : truth) {
    SurfaceInput scene;
    ASSERT_TRUE(loadSurface(test::dataPath("stanford_bunny_scans/data/" + name), scene, &error))
        << error;
    recognizer.setScene(scene);
    const RecognizerResult r = recognizer.recognize();
    ASSERT_TRUE(r.ok) << name << ": " << r.reason;
    reused += r.model_reused;
    const Eigen::Matrix4f expected = T_model_scan.inverse();  // model -> scan
    double dt = -1.0, dr = -1.0;
    if (!r.instances.empty()) {
      dt = translationDifference(r.instances.front().T_scene_model, expected);
      dr = rotationDifferenceDeg(r.instances.front().T_scene_model, expected);
    }
    const bool good = dt >= 0.0 && dt <= 0.003 && dr <= 2.0;
    within += good;
    std::printf("%-13s %zu instance(s)  best: %7.2f mm %7.2f deg  %s%s\n", name.c_str(),
                r.instances.size(), 1000.0 * dt, dr, good ? "ok" : "MISSED",
                r.instances.empty() ? (" (" + r.reason + ")").c_str() : "");
  }
  std::printf("bunny: %d of 10 within 3 mm and 2 deg (target 10)\n", within);
  EXPECT_EQ(reused, 9);  // every scan after the first (all give the same d)
  // The level reached (see the issue-6 closing note); raise it when recognition improves.
  EXPECT_GE(within, kBunnyScansFound);
}

}  // namespace
}  // namespace pcl_spinrec
