// Spin-image similarity (J&H) and correspondence selection: matrix path vs direct oracle,
// quartile outliers, planted matches found with and without the coarse-to-fine step.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/similarity.h"
#include "support/random_images.h"

namespace pcl_spinrec {
namespace {

using test::blockSums;
using test::randomImages;

TEST(Similarity, MatrixPathEqualsDirectPerPairComputation) {
  std::mt19937 rng(3);
  const ImageMatrix model = randomImages(70, 256, 0.4f, rng);
  const ImageMatrix scene = randomImages(530, 256, 0.3f, rng);  // several ragged tiles
  SimilarityParams params;
  params.lambda = 3.f;
  params.model_tile = 32;
  params.scene_tile = 100;
  const ImageMatrix all = similarityMatrix(model, scene, params);
  double max_error = 0.0;
  int compared = 0;
  for (int i = 0; i < model.rows(); ++i)
    for (int j = 0; j < scene.rows(); ++j) {
      const float direct = pairSimilarity(model.row(i).data(), scene.row(j).data(), 256, params);
      if (direct == kNoSimilarity) {
        EXPECT_EQ(all(i, j), kNoSimilarity);
        continue;
      }
      max_error = std::max(max_error, double(std::abs(all(i, j) - direct)));
      ++compared;
    }
  EXPECT_GT(compared, 30000);
  EXPECT_LE(max_error, 1e-5);
}

TEST(Similarity, IdenticalImagesScoreHighestAndLambdaPenalisesSmallOverlap) {
  std::mt19937 rng(5);
  const ImageMatrix a = randomImages(1, 256, 0.5f, rng);
  ImageMatrix scaled = 3.f * a;  // correlation ignores scale
  SimilarityParams params;
  const float self = pairSimilarity(a.data(), scaled.data(), 256, params);
  const ImageMatrix other = randomImages(1, 256, 0.5f, rng);
  EXPECT_GT(self, 10.f);  // R -> 1
  EXPECT_GT(self, pairSimilarity(a.data(), other.data(), 256, params));
  // Same correlation, smaller overlap: λ lowers C more.
  params.lambda = 50.f;
  ImageMatrix half = a;
  half.rightCols(128).setZero();
  const float c_full = pairSimilarity(a.data(), scaled.data(), 256, params);
  const float c_half = pairSimilarity(half.data(), half.data(), 256, params);
  EXPECT_LT(c_half, c_full);
  // Too little overlap: no similarity at all.
  ImageMatrix tiny = ImageMatrix::Zero(1, 256);
  tiny(0, 0) = tiny(0, 1) = tiny(0, 2) = 1.f;
  EXPECT_EQ(pairSimilarity(tiny.data(), a.data(), 256, params), kNoSimilarity);
}

TEST(Similarity, AntiCorrelatedImagesAreNoMatch) {
  ImageMatrix p(1, 16), q(1, 16);
  for (int k = 0; k < 16; ++k) {
    p(0, k) = 1.f + k;
    q(0, k) = 17.f - k;
  }
  SimilarityParams params;
  EXPECT_LE(pairSimilarity(p.data(), q.data(), 16, params), 0.f);
}

TEST(Similarity, ResultDoesNotDependOnThreadsAndBarelyOnTiles) {
  std::mt19937 rng(8);
  const ImageMatrix model = randomImages(90, 64, 0.5f, rng);
  const ImageMatrix scene = randomImages(300, 64, 0.5f, rng);
  const SimilarityParams params;
  SimilarityParams other_tiles;
  ExecutionContext one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  other_tiles.model_tile = 17;
  other_tiles.scene_tile = 33;
  const ImageMatrix reference = similarityMatrix(model, scene, params, one);
  // Same tiles, other thread count: bit-identical.
  EXPECT_TRUE((reference.array() == similarityMatrix(model, scene, params, two).array()).all());
  // Other tiles change the products' summation order only: equal to rounding.
  const ImageMatrix retiled = similarityMatrix(model, scene, other_tiles);
  for (int i = 0; i < reference.rows(); ++i)
    for (int j = 0; j < reference.cols(); ++j) {
      if (reference(i, j) == kNoSimilarity) {
        EXPECT_EQ(retiled(i, j), kNoSimilarity);
      } else {
        EXPECT_NEAR(retiled(i, j), reference(i, j), 1e-5f);
      }
    }
}

// The comparison stage tests C against thresholds through bounds on R per overlap N; the test
// must agree with computing C, on both sides of the threshold, strict and not, for thresholds
// where the variance term decides (C < 0) and where the correlation does.
TEST(Similarity, BoundOnCorrelationAgreesWithTheSimilarityTest) {
  std::mt19937 rng(17);
  const ImageMatrix model = randomImages(40, 64, 0.5f, rng);
  ImageMatrix scene = randomImages(300, 64, 0.4f, rng);
  // Some close copies, so that thresholds near the top of the range are crossed too.
  std::normal_distribution<float> noise(0.f, 0.3f);
  for (int m = 0; m < 40; ++m)
    for (int k = 0; k < 64; ++k)
      scene(5 * m, k) = model(m, k) > 0.f ? std::max(0.01f, model(m, k) + noise(rng)) : 0.f;
  SimilarityParams params;
  params.lambda = 12.f;
  int passed = 0, failed = 0, undecided = 0, ties = 0;
  // The last two are C of every anti-correlated pair (R clamped to 0) of overlap 20 and 33:
  // such ties are frequent, and must be decided exactly as C decides them.
  for (float threshold : {-3.f, -0.4f, 0.f, 0.3f, 1.5f, 4.f, -(params.lambda / (20.f - 3.f)),
                          -(params.lambda / (33.f - 3.f))})
    for (bool strict : {false, true}) {
      const SimilarityBound bound(threshold, strict, params.lambda, params.min_overlap, 64);
      for (int i = 0; i < model.rows(); ++i)
        for (int j = 0; j < scene.rows(); ++j) {
          const float* p = model.row(i).data();
          const float* q = scene.row(j).data();
          float n = 0, sp = 0, sq = 0, spq = 0, sp2 = 0, sq2 = 0;
          for (int k = 0; k < 64; ++k) {
            if (!(p[k] > 0.f) || !(q[k] > 0.f)) continue;
            n += 1;
            sp += p[k];
            sq += q[k];
            spq += p[k] * q[k];
            sp2 += p[k] * p[k];
            sq2 += q[k] * q[k];
          }
          const float c = similarityFromSums(n, sp, sq, spq, sp2, sq2, params);
          const bool expected = strict ? c > threshold : c >= threshold;
          const float r = correlationFromSums(n, sp, sq, spq, sp2, sq2, params.min_overlap);
          // Ties at R = 0 are exact and frequent; near the threshold otherwise (including a
          // float C that rounds a tiny atanh(R)^2 away), rounding may go either way.
          const bool tie_at_zero = c == threshold && r == 0.f;
          ties += tie_at_zero;
          if (c != kNoSimilarity && !tie_at_zero && std::abs(c - threshold) < 1e-4f) {
            ++undecided;
            continue;
          }
          EXPECT_EQ(bound.passes(n, r), expected)
              << "threshold " << threshold << " strict " << strict << " C " << c << " N " << n;
          (expected ? passed : failed) += 1;
        }
    }
  EXPECT_GT(passed, 5000);
  EXPECT_GT(failed, 5000);
  EXPECT_LT(undecided, 50);
  EXPECT_GT(ties, 20);
  // A NaN threshold lets nothing through; neither does a pair that cannot be compared.
  const SimilarityBound nan_bound(std::nanf(""), false, 1.f, 4, 64);
  EXPECT_FALSE(nan_bound.passes(30.f, 0.9f));
  const SimilarityBound open(-1e30f, false, 1.f, 4, 64);
  EXPECT_TRUE(open.passes(30.f, 0.f));
  EXPECT_FALSE(open.passes(30.f, -1.f));
  EXPECT_FALSE(open.passes(2.f, 0.5f));   // below min_overlap
  EXPECT_FALSE(open.passes(65.f, 0.5f));  // beyond the bins the bound was made for
}

TEST(Similarity, DefaultLambdaIsHalfTheMedianOverlap) {
  // Every image has data in exactly the first 40 bins: every overlap is 40.
  ImageMatrix model = ImageMatrix::Zero(30, 64);
  model.leftCols(40).setConstant(1.f);
  EXPECT_FLOAT_EQ(defaultLambda(model, 1), 20.f);
}

TEST(QuartileOutliers, KnownHistogram) {
  std::vector<float> values;
  for (int v = 1; v <= 100; ++v) values.push_back(static_cast<float>(v));
  // Q1 = 25.75, Q3 = 75.25 (linear interpolation), IQR = 49.5 -> 75.25 + 3 * 49.5 = 223.75.
  EXPECT_FLOAT_EQ(quartileOutlierThreshold(values, 3.f), 223.75f);
  values.push_back(std::numeric_limits<float>::quiet_NaN());
  values.push_back(kNoSimilarity);  // non-finite values are left out of the quartiles
  EXPECT_FLOAT_EQ(quartileOutlierThreshold(values, 3.f), 223.75f);
  EXPECT_TRUE(std::isinf(quartileOutlierThreshold({1.f, 2.f}, 3.f)));
}

class PlantedMatches : public ::testing::TestWithParam<bool> {};

TEST_P(PlantedMatches, AreFoundAndOnlyThey) {
  const bool coarse_to_fine = GetParam();
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 0.05f);
  const int num_model = 60, num_scene = 3000;
  const ImageMatrix model = randomImages(num_model, 256, 0.35f, rng);
  ImageMatrix scene = randomImages(num_scene, 256, 0.35f, rng);
  // Scene image 40 + 7m is a noisy copy of model image m.
  for (int m = 0; m < num_model; ++m) {
    for (int k = 0; k < 256; ++k)
      scene(40 + 7 * m, k) = model(m, k) > 0.f ? std::max(0.01f, model(m, k) + noise(rng)) : 0.f;
  }
  CorrespondenceParams params;
  params.distribution_sample = 500;
  params.max_correspondences = 0;
  // J&H's filter chain: quartile outliers, then half of the best (off by default); without the
  // second, a few chance outliers of random images come through too.
  params.relative_similarity = 0.5f;
  const ImageMatrix model_coarse = blockSums(model, 16), scene_coarse = blockSums(scene, 16);
  const CorrespondenceResult found =
      coarse_to_fine ? findCorrespondences(model, scene, &model_coarse, &scene_coarse, params)
                     : findCorrespondences(model, scene, nullptr, nullptr, params);
  int correct = 0;
  for (const auto& c : found.correspondences) correct += (c.scene == 40 + 7 * c.model);
  EXPECT_EQ(correct, num_model);
  EXPECT_EQ(found.correspondences.size(), static_cast<std::size_t>(num_model));
  EXPECT_GT(found.lambda, 0.f);
  if (coarse_to_fine) {
    // Only the candidate fraction was compared at full resolution.
    EXPECT_LT(found.fine_pairs, std::size_t(0.3 * num_model * num_scene));
    EXPECT_EQ(found.coarse_pairs, std::size_t(num_model) * num_scene);
  } else {
    EXPECT_EQ(found.fine_pairs, std::size_t(num_model) * num_scene);
  }
  for (std::size_t i = 1; i < found.correspondences.size(); ++i)
    EXPECT_GE(found.correspondences[i - 1].similarity, found.correspondences[i].similarity);
}

INSTANTIATE_TEST_SUITE_P(FullAndCoarseToFine, PlantedMatches, ::testing::Bool());

// Coarse to fine with partial views: the scene copy of each model image keeps only its first
// quarter of columns (a surface seen in part: 64 of 256 bins, 16 of 64 coarse ones), with noise
// (R ≈ 0.97, atanh(R)² ≈ 4.4), among scene images with data everywhere and no likeness. The
// coarse comparison must rank the copies by likeness, not by overlap: with the full images' λ
// (128) on the coarse images, λ/(N − 3) is 9.8 for a copy and 2.1 for any other image, and no
// copy reaches the candidates; with the coarse images' own λ (32), 2.5 and 0.5.
TEST(CoarseToFine, PartialViewsSurviveTheCandidateCut) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> value(0.1f, 5.f);
  std::normal_distribution<float> noise(0.f, 0.35f);
  const int num_model = 30, num_scene = 2000, width = 16;
  ImageMatrix model(num_model, width * width), scene(num_scene, width * width);
  for (int i = 0; i < num_model; ++i)
    for (int k = 0; k < width * width; ++k) model(i, k) = value(rng);
  for (int j = 0; j < num_scene; ++j)
    for (int k = 0; k < width * width; ++k) scene(j, k) = value(rng);
  auto copyOf = [](int m) { return 40 + 7 * m; };
  for (int m = 0; m < num_model; ++m)
    for (int k = 0; k < width * width; ++k)
      scene(copyOf(m), k) = k % width < width / 4 ? std::max(0.01f, model(m, k) + noise(rng)) : 0.f;
  const ImageMatrix model_coarse = blockSums(model, width), scene_coarse = blockSums(scene, width);

  CorrespondenceParams params;
  params.distribution_sample = 500;
  params.max_correspondences = 0;
  const CorrespondenceResult found =
      findCorrespondences(model, scene, &model_coarse, &scene_coarse, params);
  EXPECT_FLOAT_EQ(found.lambda, 128.f);        // every model image has data in all 256 bins
  EXPECT_FLOAT_EQ(found.coarse_lambda, 32.f);  // and in all 64 coarse ones
  std::set<int> with_copy;
  for (const auto& c : found.correspondences)
    if (c.scene == copyOf(c.model)) with_copy.insert(c.model);
  EXPECT_EQ(with_copy.size(), static_cast<std::size_t>(num_model));
  EXPECT_LT(found.fine_pairs, std::size_t(0.3 * num_model * num_scene));

  // A given λ is scaled by the bin ratio for the coarse images.
  params.auto_lambda = false;
  params.similarity.lambda = 40.f;
  const CorrespondenceResult given =
      findCorrespondences(model, scene, &model_coarse, &scene_coarse, params);
  EXPECT_FLOAT_EQ(given.lambda, 40.f);
  EXPECT_FLOAT_EQ(given.coarse_lambda, 10.f);
}

// The cap by rank: model images 0-19 each have five close copies in the scene, 20-39 one noisy
// copy each. A cap of 60 filled by strength takes only copies of 0-19; with half of it by rank,
// every model image's best match is kept.
TEST(CorrespondenceCap, ByRankKeepsEveryModelImagesBestMatch) {
  std::mt19937 rng(5);
  std::normal_distribution<float> small(0.f, 0.02f), large(0.f, 0.6f);
  const int num_model = 40, num_scene = 2000;
  const ImageMatrix model = randomImages(num_model, 256, 0.35f, rng);
  ImageMatrix scene = randomImages(num_scene, 256, 0.35f, rng);
  auto plant = [&](int m, int row, std::normal_distribution<float>& noise) {
    for (int k = 0; k < 256; ++k)
      scene(row, k) = model(m, k) > 0.f ? std::max(0.01f, model(m, k) + noise(rng)) : 0.f;
  };
  for (int m = 0; m < 20; ++m)
    for (int c = 0; c < 5; ++c) plant(m, 100 + 10 * m + c, small);
  for (int m = 20; m < 40; ++m) plant(m, 1000 + 10 * m, large);
  auto modelsWithTheirCopy = [&](float share) {
    CorrespondenceParams params;
    params.distribution_sample = 500;
    params.max_correspondences = 60;
    params.rank_balanced_share = share;
    const CorrespondenceResult r = findCorrespondences(model, scene, nullptr, nullptr, params);
    EXPECT_EQ(r.correspondences.size(), 60u);
    std::set<int> models;
    for (const auto& c : r.correspondences) {
      const bool copy = c.model < 20
                            ? (c.scene >= 100 + 10 * c.model && c.scene < 105 + 10 * c.model)
                            : c.scene == 1000 + 10 * c.model;
      if (copy) models.insert(c.model);
    }
    for (std::size_t i = 1; i < r.correspondences.size(); ++i)
      EXPECT_GE(r.correspondences[i - 1].similarity, r.correspondences[i].similarity);
    return models.size();
  };
  EXPECT_LE(modelsWithTheirCopy(0.f), 20u);
  EXPECT_EQ(modelsWithTheirCopy(0.5f), 40u);
  EXPECT_EQ(modelsWithTheirCopy(1.f), 40u);
}

TEST(Correspondences, BadInputGivesAReasonNotACrash) {
  CorrespondenceParams params;
  const ImageMatrix empty;
  EXPECT_FALSE(findCorrespondences(empty, empty, nullptr, nullptr, params).reason.empty());
  params.candidate_fraction = 0.f;
  std::mt19937 rng(1);
  const ImageMatrix m = randomImages(5, 16, 0.5f, rng);
  const auto result = findCorrespondences(m, m, nullptr, nullptr, params);
  EXPECT_TRUE(result.correspondences.empty());
  EXPECT_NE(result.reason.find("candidate_fraction"), std::string::npos);
}

}  // namespace
}  // namespace pcl_spinrec
