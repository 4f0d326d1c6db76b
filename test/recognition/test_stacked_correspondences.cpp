// The stacked comparison of a parts list (findCorrespondencesStacked(),
// forEachStackedOverlapSumsTile()): several models' images against one scene in one pass give
// each model exactly what it gets compared alone, whatever the thread count, the models' sizes
// against the tile size, or which models compare coarse to fine.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <tuple>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/similarity.h"
#include "support/random_images.h"

namespace pcl_spinrec {
namespace {

using test::blockSums;
using test::randomImages;

// `scene` rows copied into a model, lightly perturbed: planted matches.
void plant(ImageMatrix& model, const ImageMatrix& scene, int count, std::mt19937& rng) {
  std::uniform_int_distribution<int> pick_scene(0, static_cast<int>(scene.rows()) - 1);
  std::uniform_int_distribution<int> pick_model(0, static_cast<int>(model.rows()) - 1);
  std::normal_distribution<float> noise(0.f, 0.05f);
  for (int k = 0; k < count; ++k) {
    const int m = pick_model(rng), s = pick_scene(rng);
    for (int b = 0; b < scene.cols(); ++b)
      model(m, b) = scene(s, b) > 0.f ? std::max(0.01f, scene(s, b) + noise(rng)) : 0.f;
  }
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectSame(const CorrespondenceResult& stacked, const CorrespondenceResult& alone,
                const std::string& what) {
  EXPECT_EQ(stacked.reason, alone.reason) << what;
  EXPECT_TRUE(sameBits(stacked.lambda, alone.lambda)) << what;
  EXPECT_TRUE(sameBits(stacked.coarse_lambda, alone.coarse_lambda)) << what;
  EXPECT_EQ(stacked.coarse_pairs, alone.coarse_pairs) << what;
  EXPECT_EQ(stacked.fine_pairs, alone.fine_pairs) << what;
  EXPECT_EQ(stacked.outliers, alone.outliers) << what;
  EXPECT_EQ(stacked.flops, alone.flops) << what;
  ASSERT_EQ(stacked.correspondences.size(), alone.correspondences.size()) << what;
  for (std::size_t i = 0; i < alone.correspondences.size(); ++i) {
    const SimilarityCorrespondence &a = stacked.correspondences[i], &b = alone.correspondences[i];
    EXPECT_EQ(a.model, b.model) << what << " #" << i;
    EXPECT_EQ(a.scene, b.scene) << what << " #" << i;
    EXPECT_TRUE(sameBits(a.similarity, b.similarity)) << what << " #" << i;
  }
}

struct Models {
  std::vector<ImageMatrix> fine, coarse;
};

// Models of 1, 37, 256, 300 and 700 rows (one tile, a part of one, exactly one, and ragged
// ones), with planted matches in the larger ones.
Models someModels(const ImageMatrix& scene, std::mt19937& rng) {
  Models out;
  for (int rows : {300, 1, 700, 37, 256}) {
    ImageMatrix m = randomImages(rows, 256, 0.4f, rng);
    if (rows > 30) plant(m, scene, rows / 10, rng);
    out.coarse.push_back(blockSums(m, 16));
    out.fine.push_back(std::move(m));
  }
  return out;
}

TEST(StackedComparison, TileSumsAreTheOnesEachModelGetsAlone) {
  std::mt19937 rng(11);
  const ImageMatrix scene = randomImages(1100, 256, 0.3f, rng);
  const Models models = someModels(scene, rng);
  SimilarityParams params;
  params.model_tile = 128;
  params.scene_tile = 256;
  ExecutionContext ctx;
  ctx.num_threads = 2;
  // (model, row, scene) -> N, Σpq of the stacked pass.
  std::map<std::tuple<int, int, int>, std::pair<float, float>> stacked;
  std::mutex mutex;  // the visits come from the pass's threads
  std::vector<const ImageMatrix*> left;
  for (const ImageMatrix& m : models.fine) left.push_back(&m);
  const ImageMatrix wrong = randomImages(5, 100, 0.4f, rng);  // other bins: skipped
  left.insert(left.begin() + 2, &wrong);
  left.push_back(nullptr);
  const double flops = forEachStackedOverlapSumsTile(
      left, scene, params,
      [&](int k, int m0, int s0, const OverlapSums& sums) {
        const std::lock_guard<std::mutex> lock(mutex);
        for (int i = 0; i < sums.rows(); ++i)
          for (int j = 0; j < sums.cols(); ++j)
            stacked[{k, m0 + i, s0 + j}] = {sums.n(i, j), sums.spq(i, j)};
      },
      ctx);
  double expected_flops = 0.0;
  std::size_t expected_entries = 0;
  for (std::size_t k = 0; k < left.size(); ++k) {
    if (left[k] == &wrong || !left[k]) continue;
    expected_entries += static_cast<std::size_t>(left[k]->rows() * scene.rows());
    int mismatches = 0;
    expected_flops += forEachOverlapSumsTile(
        *left[k], scene, params,
        [&](int m0, int s0, const OverlapSums& sums) {
          const std::lock_guard<std::mutex> lock(mutex);
          for (int i = 0; i < sums.rows(); ++i)
            for (int j = 0; j < sums.cols(); ++j) {
              const auto it = stacked.find({static_cast<int>(k), m0 + i, s0 + j});
              if (it == stacked.end() || !sameBits(it->second.first, sums.n(i, j)) ||
                  !sameBits(it->second.second, sums.spq(i, j)))
                ++mismatches;
            }
        },
        ctx);
    EXPECT_EQ(mismatches, 0) << "model " << k;
  }
  EXPECT_EQ(stacked.size(), expected_entries);  // nothing of the skipped models
  EXPECT_EQ(flops, expected_flops);
}

TEST(StackedComparison, EachModelGetsExactlyWhatItGetsComparedAlone) {
  std::mt19937 rng(5);
  const ImageMatrix scene = randomImages(1300, 256, 0.3f, rng);
  const ImageMatrix scene_coarse = blockSums(scene, 16);
  const Models models = someModels(scene, rng);
  const ImageMatrix wrong = randomImages(20, 100, 0.4f, rng);
  for (int threads : {1, 2}) {
    for (float fraction : {0.2f, 1.f}) {
      CorrespondenceParams params;
      params.candidate_fraction = fraction;
      params.distribution_sample = 400;  // fewer than the scene's images: a seeded sample
      params.max_correspondences = 150;  // the cap and its by-rank share take part
      ExecutionContext ctx;
      ctx.num_threads = threads;
      ctx.seed = 9;
      std::vector<ModelImageSet> sets;
      for (std::size_t k = 0; k < models.fine.size(); ++k)
        // The second model without coarse images: it compares at full resolution only.
        sets.push_back({&models.fine[k], k == 1 ? nullptr : &models.coarse[k]});
      sets.push_back({&wrong, nullptr});  // bins unlike the scene's: refused alone as well
      const std::vector<CorrespondenceResult> stacked =
          findCorrespondencesStacked(sets, scene, &scene_coarse, params, ctx);
      ASSERT_EQ(stacked.size(), sets.size());
      std::size_t found = 0;
      for (std::size_t k = 0; k < sets.size(); ++k) {
        const CorrespondenceResult alone =
            findCorrespondences(*sets[k].fine, scene, sets[k].coarse, &scene_coarse, params, ctx);
        expectSame(stacked[k], alone,
                   "model " + std::to_string(k) + ", " + std::to_string(threads) +
                       " thread(s), candidate fraction " + std::to_string(fraction));
        found += alone.correspondences.size();
      }
      EXPECT_FALSE(stacked.back().reason.empty());
      EXPECT_GT(found, 100u);  // the planted matches came out: the comparison compared
    }
  }
}

TEST(StackedComparison, BadParametersAndNoModelGiveReasonsNotACrash) {
  std::mt19937 rng(2);
  const ImageMatrix scene = randomImages(50, 256, 0.3f, rng);
  const ImageMatrix model = randomImages(10, 256, 0.4f, rng);
  EXPECT_TRUE(findCorrespondencesStacked({}, scene, nullptr, CorrespondenceParams()).empty());
  CorrespondenceParams bad;
  bad.candidate_fraction = 0.f;
  const auto refused =
      findCorrespondencesStacked({{&model, nullptr}, {nullptr, nullptr}}, scene, nullptr, bad);
  ASSERT_EQ(refused.size(), 2u);
  for (const CorrespondenceResult& r : refused) {
    EXPECT_NE(r.reason.find("candidate_fraction"), std::string::npos) << r.reason;
    EXPECT_TRUE(r.correspondences.empty());
  }
  const auto none = findCorrespondencesStacked({{nullptr, nullptr}, {&model, nullptr}},
                                               ImageMatrix(), nullptr, CorrespondenceParams());
  ASSERT_EQ(none.size(), 2u);
  EXPECT_EQ(none[0].reason, "no model or scene spin images to compare");
  EXPECT_EQ(none[1].reason, "no model or scene spin images to compare");
}

}  // namespace
}  // namespace pcl_spinrec
