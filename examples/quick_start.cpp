// Quick start: find a model mesh in a scene mesh with pcl_spinrec's PCL stages and PCL's ICP.
// Usage: pcl_spinrec_quick_start MODEL SCENE   (meshes: PLY, OBJ, STL, OFF, VTK, organized PCD)
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <iostream>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/features/spin_image_mrr.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/filters/normal_averaging.h"
#include "pcl_spinrec/mesh/mesh_conversions.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/recognition/spin_image_recognition.h"

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl_spinrec::SpinImageMRR256>;

// Normal averaging on the mesh (§4.2), then samples every d by fast marching (§4.3).
Cloud::Ptr uniformSamples(pcl_spinrec::TriangleMesh mesh, float d) {
  Cloud::Ptr vertices(new Cloud), averaged(new Cloud), samples(new Cloud);
  pcl_spinrec::toCloud(mesh, *vertices);
  auto shared = std::make_shared<const pcl_spinrec::TriangleMesh>(mesh);
  pcl_spinrec::NormalAveraging<pcl::PointNormal> averaging;
  averaging.setInputCloud(vertices);
  averaging.setInputMesh(shared);
  averaging.setIterations(2);
  averaging.filter(*averaged);
  std::vector<Eigen::Vector3f> normals;
  for (const auto& p : *averaged) normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  mesh.setNormals(normals);
  pcl_spinrec::FastMarchingResampler<pcl::PointNormal> resampler;
  resampler.setInputMesh(std::make_shared<const pcl_spinrec::TriangleMesh>(mesh));
  resampler.setSamplingInterval(d);
  resampler.filter(*samples);
  return samples;
}

// Spin images (Johnson layout, Haar MRR) of every sample, bin size d.
Features::Ptr spinImages(const Cloud::Ptr& samples, float d) {
  pcl_spinrec::SpinImageMRR<pcl::PointNormal, pcl::PointNormal, pcl_spinrec::SpinImageMRR256> spin;
  spin.setInputCloud(samples);
  spin.setInputNormals(samples);
  spin.setSearchMethod(
      pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
  spin.setBinSize(d);
  spin.setSupportAngleDegrees(100.f);
  Features::Ptr features(new Features);
  spin.compute(*features);
  return features;
}

int main(int argc, char** argv) {
  pcl_spinrec::TriangleMesh model, scene;
  std::string error;
  if (argc != 3 || !pcl_spinrec::loadMesh(argv[1], model, {}, nullptr, &error) ||
      !pcl_spinrec::loadMesh(argv[2], scene, {}, nullptr, &error)) {
    std::cerr << (argc != 3 ? "usage: pcl_spinrec_quick_start MODEL SCENE" : error) << "\n";
    return 2;
  }
  if (!model.hasNormals()) {
    model.computeVertexNormals();
    model.orientOutward();
  }
  if (!scene.hasNormals()) scene.computeVertexNormals();
  // Sampling interval d (the scene's point spacing, at least 1/60 of the model's diagonal) and
  // the memory-budget guard, as the Recognizer resolves them.
  pcl_spinrec::SurfaceRef model_ref, scene_ref;
  model_ref.mesh = &model;
  scene_ref.mesh = &scene;
  const pcl_spinrec::ResolvedParameters resolved = pcl_spinrec::resolveParameters(
      model_ref, scene_ref, model.vertices(), scene.vertices(), pcl_spinrec::PipelineParams(),
      pcl_spinrec::ExecutionContext());
  if (!resolved.ok) {
    std::cerr << resolved.reason << "\n";
    return 2;
  }
  const float d = resolved.d;
  const Cloud::Ptr model_samples = uniformSamples(model, d),
                   scene_samples = uniformSamples(scene, d);

  pcl_spinrec::SpinImageRecognition<pcl::PointNormal, pcl::PointNormal> recognition;
  recognition.setInputSource(model_samples);
  recognition.setInputTarget(scene_samples);
  recognition.setSamplingInterval(d);
  recognition.setSourceFeatures(spinImages(model_samples, d));
  recognition.setTargetFeatures(spinImages(scene_samples, d));
  Cloud aligned;
  recognition.align(aligned);
  std::cout << "d = " << d << ", found " << recognition.getInstances().size() << " instance(s)"
            << (recognition.hasConverged() ? "" : ": " + recognition.getReason()) << "\n";

  // Refine every instance with PCL's point-to-plane ICP.
  for (const auto& instance : recognition.getInstances()) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    icp.setInputSource(model_samples);
    icp.setInputTarget(scene_samples);
    icp.setMaxCorrespondenceDistance(2.0 * d);
    icp.align(aligned, instance.T_scene_model);
    std::cout << "score " << instance.score << ", ICP fitness " << icp.getFitnessScore()
              << ", T_scene_model =\n"
              << icp.getFinalTransformation() << "\n";
  }
  return recognition.hasConverged() ? 0 : 1;
}
