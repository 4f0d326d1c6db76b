#pragma once
/// \file benchmark_scenes.h
/// The scenes of the generalization benchmark (`scripts/bench.sh generalization`): random
/// cluttered floor scans generated from a fixed pool of objects, split once and for all into a
/// tuning split (defaults may be chosen on it) and an evaluation split (only reported).
///
/// Scene seeds 1-30 are the tuning split, 31-60 the evaluation split. A scene of the tuning
/// split has only tuning objects in it (as targets and as distractors), one of the evaluation
/// split only evaluation objects; both have procedural clutter (boxes, pipes, desks, shelves).
/// The same seed gives the same scene description on every machine (counter-based draws, no
/// std:: distributions). Units: metres. std + Eigen only.

#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/simulation/scene_description.h"

namespace pcl_spinrec {

/// One object of the benchmark's pool.
struct BenchmarkObject {
  std::string name;   ///< pool name, e.g. "fandisk"
  std::string model;  ///< procedural model name (procedural_models.h) or "file"
  std::string file;   ///< model "file": path relative to the data folder (../shared/data)
  float size = 0.f;   ///< longest side of its bounding box in the scene (metres); 0 = as built
  std::string split;  ///< "tuning" or "evaluation"
};

/// The pool, in a fixed order: every object mesh of ../shared/data (the CGAL parts but the blade,
/// a 129:1 sheet; the gear, the UWA parasaurolophus, the TUM rabbit, the Stanford bunny) and
/// the procedural carton, jig and force-feedback device.
const std::vector<BenchmarkObject>& benchmarkObjectPool();

/// "tuning" for seeds 1-30, "evaluation" for 31-60, "" for any other seed.
std::string benchmarkSplitOfSeed(int seed);

/// The pool object's mesh as the benchmark scenes use it (scaled to BenchmarkObject::size,
/// closed components outward, vertex normals), in its own frame. False (with *why) when the
/// file is missing or unreadable under `data_dir`.
bool buildBenchmarkObject(const BenchmarkObject& object, const std::string& data_dir,
                          TriangleMesh& out, std::string* why = nullptr);

/// Key of a pool object's mesh in SimulatedScene::models (simulated_scene.h).
std::string benchmarkModelKey(const BenchmarkObject& object);

/// One generated scene and what it holds.
struct BenchmarkScene {
  int seed = 0;
  std::string split;
  SceneDescription description;  ///< ready for simulateScene()
  /// Pool names of the models to recognize in it: each target object once, then one object of
  /// the split that is not in the scene at all (its instances are all false).
  std::vector<std::string> queries;
  std::vector<std::string> targets;      ///< pool name of each target instance (may repeat)
  std::vector<std::string> distractors;  ///< pool objects placed as clutter
  float distance = 0.f;                  ///< horizontal scanner-to-region-centre distance (metres)
  float point_spacing = 0.f;             ///< angular step times `distance` (metres)
  std::string noise_profile;             ///< name of the scanner noise model used
};

/// The scene of `seed` (1-60). Objects stand upright or lie on a side, at random yaw, without
/// overlapping footprints, on a floor 1.6 m wide and 1.2 m deep (sometimes before a wall); the
/// scanner stands 1.5 to 8 m from the region's centre, 1 to 1.8 m high, its window cropped to
/// the region, its angular step giving 3-6 mm between points at that distance. False (with
/// *why) for a seed outside 1-60 or an object file that cannot be read.
bool makeBenchmarkScene(int seed, const std::string& data_dir, BenchmarkScene& out,
                        std::string* why = nullptr);

}  // namespace pcl_spinrec
