#pragma once
/// \file diagnostics.h
/// What the reports record beside the found poses, not timed: the correspondences on each
/// target (paper Table 2), the verification's evidence for each found instance and for each
/// true pose, and the hypotheses near each true pose (variant key "diagnose_groups").
#include <vector>

#include "harness/cases.h"
#include "harness/common.h"
#include "harness/methods.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec::bench {

/// Found::on_target and Found::correct from the chain's correspondences (sampling interval `d`).
void countTargetCorrespondences(const Case& c, const PipelineResult& r, float d, Found& f);

/// Found::features of our instances: the line-of-sight counts of each final pose
/// (Verifier::lineOfSight() on all its Eq. (2) matches), its verified normal spread, and the
/// fraction of its scene inliers that a better instance already holds.
std::vector<json> instanceFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                   const Case& c);

/// Found::truth_features: the verifier of `r`'s samples on each true pose of `c`.
std::vector<json> truthFeatures(const RecognizerResult& r, const RecognizerParams& p,
                                const Case& c);

/// With the variant key "diagnose_groups": per target, the pose hypotheses of `r`'s own
/// correspondences (hypothesize() again on its samples, as the run grouped them) that lie near
/// the true pose (model centre within 10% of the diameter, rotation within 15 degrees, up to the
/// model's symmetries), their rank, size, correct members and what verification makes of them.
/// Adds "groups" to each of `truth_features` (one per target).
void diagnoseGroups(const RecognizerResult& r, const RecognizerParams& p, const Case& c,
                    std::vector<json>& truth_features);

}  // namespace pcl_spinrec::bench
