#pragma once
/// \file recognition.h
/// From spin images of model and scene samples to verified object instances (paper §3.2,
/// Fig. 3): correspondences -> geometric-consistency groups -> pose per group -> verification
/// (Eq. 2) -> merged instances. std + Eigen only; ICP refinement with PCL is the adapter's job.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/core/correspondences.h"
#include "pcl_spinrec/core/grouping.h"
#include "pcl_spinrec/core/verification.h"

namespace pcl_spinrec {

struct RecognitionParams {
  /// Sampling interval d of model and scene samples (input units, > 0). The length defaults
  /// of grouping and verification derive from it.
  float sampling_interval = 0.f;
  CorrespondenceParams correspondences;
  GroupingParams grouping;          ///< `resolution` is set from sampling_interval
  VerificationParams verification;  ///< `resolution` is set from sampling_interval
  /// Groups verified, largest first (a count). The group of a true instance need not be among
  /// the largest: a near-symmetric object at the wrong turn, or the object's flat faces laid
  /// into the scan's planes, make many larger groups, so by default up to 2000 are verified.
  int max_hypotheses = 2000;
  /// Two verified instances are the same when their poses differ by less than
  /// merge_translation (input units; 0 = 4 d) and merge_rotation_deg, or when they share more
  /// than merge_shared_fraction of the smaller one's scene inliers.
  float merge_translation = 0.f;
  float merge_rotation_deg = 10.f;
  float merge_shared_fraction = 0.5f;
  int max_instances = 0;  ///< 0 = all
  /// Before a hypothesis becomes an instance (it passed verification and is no duplicate of a
  /// kept one), its whole lines of sight are checked (Verifier::lineOfSight(), needs the
  /// scanner position in `verification`): it is rejected when the samples the scanner would have
  /// seen through (surface behind them, or nothing on the ray) exceed
  /// verification.max_free_space_violations × its valid pairs: a pose standing in the open in
  /// front of the surface it was matched to, or sunk into it.
  bool line_of_sight_test = true;
  /// The line-of-sight test's stricter bound on see-through alone (a scanned surface farther
  /// along the ray of an unmatched sample: the beam passed where the model's surface would be):
  /// more than this × the valid pairs rejects the candidate (a fraction). Rays that end in
  /// nothing are not counted here: behind any real object lies its own shadow. A true pose has
  /// some too: model samples on its silhouette, where the beam grazes past the object's edge
  /// onto what lies behind, and range noise: on the generalization benchmark's tuning split the
  /// true poses have a median of 0.3%, one in ten more than 1.5%, up to 2.4% (docs/results.md).
  /// A near-symmetric model's wrong turn typically sees through 1.5-2%, which is why the turns
  /// are compared by their see-through as well (symmetry_see_through_check).
  float line_of_sight_max_see_through = 0.03f;
  /// A hypothesis' pose comes from its group's correspondences and the verifier's refinement
  /// from the pairs spread around them; a fraction of d off the true fit, a true pose shows
  /// see-through along its silhouette. With this on, a candidate that fails the line-of-sight
  /// test is refined (four rounds of the verifier's least squares, each from every pair the
  /// previous pose matches) and tested again at the refined pose, which it keeps when it has
  /// at least as many valid pairs. Chosen on the generalization benchmark's tuning split
  /// (docs/results.md).
  bool line_of_sight_refine = true;
  /// Near-symmetric models (a carton of 150 x 130 mm cross-section, a box, a cylinder): the
  /// local shape that spin images see cannot tell a pose from the same pose turned by a quarter
  /// or half turn that maps the model's bounding box (nearly) onto itself. For each accepted
  /// hypothesis, the turns of the 24 axis-aligned rotations about the model's bounding-box
  /// centre whose turned box extents agree within `symmetry_extent_tolerance` × the longest
  /// extent are also verified (with the verifier's least-squares refinement), and the turn with
  /// the most pairs fitting within d / 3 along the scene normal replaces the hypothesis when it
  /// has more than `symmetry_min_gain` × as many as the hypothesis itself. 0 = off.
  float symmetry_extent_tolerance = 0.3f;
  float symmetry_min_gain = 1.02f;
  /// With the line-of-sight test on and a scanner position known, a turn replaces the
  /// hypothesis only when the scanner would not have seen through more of it: its samples with
  /// scan surface behind them on the ray, per valid pair, are no more than the hypothesis' own.
  /// The shape cannot tell a box from its half turn, the beam can: the turn that puts model
  /// surface where the scanner looked past it is the wrong one.
  bool symmetry_see_through_check = true;

  bool validate(std::string* why = nullptr) const;
};

struct RecognizedInstance {
  Eigen::Matrix4f T_scene_model = Eigen::Matrix4f::Identity();  ///< model -> scene
  float score = 0.f;  ///< fraction of the model samples verified (Eq. 2 spreading)
  int inliers = 0;    ///< verified (model sample, scene sample) pairs
  float rms = 0.f;    ///< RMS distance of the inlier pairs (input units)
  std::vector<SimilarityCorrespondence> correspondences;  ///< the group it came from
  std::vector<std::pair<int, int>> inlier_pairs;          ///< (model sample, scene sample)
};

struct RecognitionResult {
  std::vector<RecognizedInstance> instances;  ///< sorted by score, best first
  std::size_t correspondences = 0;
  /// Those correspondences (model / scene sample indices, C of the images), strongest first:
  /// what grouping started from, for evaluation (e.g. how many lie on a known object).
  std::vector<SimilarityCorrespondence> matches;
  std::size_t groups = 0;
  std::size_t hypotheses_verified = 0;
  std::size_t hypotheses_accepted = 0;
  std::size_t rejected_line_of_sight = 0;  ///< see RecognitionParams::line_of_sight_test
  float lambda = 0.f;                      ///< λ of the full-resolution comparison
  float coarse_lambda = 0.f;               ///< λ of the coarse one (0 without it)
  double comparison_flops = 0.0;
  std::size_t fine_pairs = 0, coarse_pairs = 0;
  std::string reason;                 ///< why there is no instance, when there is none
  bool cancelled = false;             ///< stopped by ExecutionContext::cancel
  bool out_of_memory_budget = false;  ///< refused by ExecutionContext::max_memory_bytes
  /// Wall time of the stages (seconds).
  double seconds_correspondences = 0.0, seconds_grouping = 0.0, seconds_verification = 0.0;
};

/// Model and scene samples with the spin images of some of them. Row r of `model_images`
/// belongs to sample `model_image_points[r]` (likewise for the scene); coarse matrices are
/// optional (nullptr: full-resolution comparison of all pairs).
struct RecognitionInput {
  const OrientedPoints* model = nullptr;
  const OrientedPoints* scene = nullptr;
  const ImageMatrix* model_images = nullptr;
  const ImageMatrix* scene_images = nullptr;
  const ImageMatrix* model_coarse = nullptr;
  const ImageMatrix* scene_coarse = nullptr;
  std::vector<int> model_image_points;
  std::vector<int> scene_image_points;
  /// The comparison of these images done already (a parts list's findCorrespondencesStacked()
  /// of several models against this scene; rows of model_images / scene_images): used instead
  /// of comparing again. Null: compared here.
  const CorrespondenceResult* found = nullptr;
};

/// Correspondences -> hypotheses -> verification -> selection: the four stages below in order.
/// `ctx`: the threads of every stage, the seed of the correspondences' random choices, the
/// memory budget (the correspondences and the grouping's pair matrices are refused when they
/// would exceed it) and the cancel flag (set: stops at the next check, the reason says so).
RecognitionResult recognizeInstances(const RecognitionInput& input, const RecognitionParams& params,
                                     const ExecutionContext& ctx = ExecutionContext());

/// The largest buffers of comparing `model_rows` model images with `scene_rows` scene images
/// (bytes): the model x distribution-sample similarity matrices (fine and coarse) and one tile
/// set per thread (ctx.num_threads). What the correspondence stage checks against
/// ctx.max_memory_bytes.
double comparisonBytes(double model_rows, double scene_rows, const CorrespondenceParams& params,
                       const ExecutionContext& ctx);

/// Stage 1 (§3.2, §4.4): correspondences between the model's and the scene's spin images, as
/// sample indices (model, scene), strongest first. Fills `result`'s comparison statistics,
/// `matches` and `seconds_correspondences`; empty with `result.reason` when there is none, when
/// the comparison would exceed ctx.max_memory_bytes or when cancelled.
std::vector<SimilarityCorrespondence> findInstanceCorrespondences(const RecognitionInput& input,
                                                                  const RecognitionParams& params,
                                                                  const ExecutionContext& ctx,
                                                                  RecognitionResult& result);

/// Pose hypotheses: the geometric-consistency groups (largest first, at most max_hypotheses) and,
/// of the groups whose poses agree within d and 3 degrees, the largest as their representative
/// with the correspondences of all of them as its seeds.
struct Hypotheses {
  GroupingResult groups;
  int count = 0;                                        ///< groups considered
  std::vector<int> representatives;                     ///< groups verified, in order
  std::vector<std::vector<std::pair<int, int>>> seeds;  ///< per group (representatives only)
};

/// Stage 2: groups the correspondences (§3.2) into Hypotheses. False with `result.reason` when
/// no group results, the grouping would exceed ctx.max_memory_bytes, or when cancelled.
bool hypothesize(const std::vector<SimilarityCorrespondence>& correspondences,
                 const OrientedPoints& model, const OrientedPoints& scene,
                 const RecognitionParams& params, const ExecutionContext& ctx, Hypotheses& out,
                 RecognitionResult& result);

/// Stage 3: verification (Eq. 2) of every representative hypothesis, in parallel; one result per
/// group (only the representatives' are filled).
std::vector<VerificationResult> verifyHypotheses(const Hypotheses& hypotheses,
                                                 const Verifier& verifier,
                                                 const ExecutionContext& ctx,
                                                 RecognitionResult& result);

/// Stage 4: the accepted hypotheses, most pairs first, become instances unless they duplicate a
/// kept one (pose within merge_translation / merge_rotation_deg, or more than
/// merge_shared_fraction of its scene inliers shared), fail the line-of-sight test (after the
/// refinement of line_of_sight_refine), or turn (near-symmetric models) into a kept one.
/// Appends to result.instances.
void selectInstances(std::vector<VerificationResult>& verified, const Hypotheses& hypotheses,
                     const std::vector<SimilarityCorrespondence>& correspondences,
                     const Verifier& verifier, const OrientedPoints& model,
                     const OrientedPoints& scene, const RecognitionParams& params,
                     const ExecutionContext& ctx, RecognitionResult& result);

/// Rotation angle (degrees) and translation distance between two poses.
double rotationDifferenceDeg(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b);
double translationDifference(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b);

}  // namespace pcl_spinrec
