// matchModel(): spin-image correspondences, grouping, verification (recognizeInstances()).
#include "pcl_spinrec/core/stages.h"

namespace pcl_spinrec {

RecognitionResult matchModel(const PreparedModel::Level& level, const PreparedScene& scene,
                             const PipelineParams& params, const ExecutionContext& ctx,
                             const CorrespondenceResult* found) {
  RecognitionResult result;
  if (level.image_points.empty()) {
    result.reason = "no model sample has a valid spin image";
    return result;
  }
  if (scene.image_points.empty()) {
    result.reason = "no scene sample has a valid spin image";
    return result;
  }
  RecognitionParams rp = params.recognition;
  rp.sampling_interval = scene.d;
  RecognitionInput input;
  input.model = &level.samples;
  input.scene = &scene.samples;
  input.model_images = &level.fine;
  input.scene_images = &scene.fine;
  if (params.coarse_level > 0) {
    input.model_coarse = &level.coarse;
    input.scene_coarse = &scene.coarse;
  }
  input.model_image_points = level.image_points;
  input.scene_image_points = scene.image_points;
  input.found = found;
  return recognizeInstances(input, rp, ctx);
}

}  // namespace pcl_spinrec
