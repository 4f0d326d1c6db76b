#pragma once
/// \file symmetry.h
/// Rotational self-symmetries of a model, for symmetry-aware pose errors: a box-like carton
/// turned 180° about one of its axes is the same surface, so a pose that differs from the truth
/// by such a turn is not an error (the "symmetry-aware error"). std + Eigen only.

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

using Poses = std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>>;

/// The identity and those of the 180° turns about the three axes of the model's bounding box
/// (through its centre) that map the model's surface onto itself: the surface is sampled every
/// `spacing` (input units, > 0) and a turn is kept when 98% of the turned samples lie within
/// `tolerance` (input units) of a sample. Model frame (S maps model points to model points).
Poses findModelSymmetries(const TriangleMesh& model, float spacing, float tolerance);

/// Rotation (degrees) and translation errors of `estimate` against `truth` (both model ->
/// scene), the smallest over truth · S for S in `symmetries` (as many as given; the identity
/// alone when empty), by rotation first, then translation.
void symmetricPoseError(const Eigen::Matrix4f& estimate, const Eigen::Matrix4f& truth,
                        const Poses& symmetries, double* rotation_deg, double* translation);

}  // namespace pcl_spinrec
