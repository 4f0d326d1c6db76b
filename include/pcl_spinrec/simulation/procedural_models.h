#pragma once
/// \file procedural_models.h
/// CAD-like models generated in code (paper Table 1 objects and office clutter), so the demo and
/// the tests need no external data. std + Eigen only.
///
/// Every model is in metres, in its own frame: standing on z = 0, centred on the z axis, its
/// longest horizontal side along x. Each connected component is closed and outward-oriented;
/// an assembly is a set of touching or interpenetrating closed parts (its hidden inner faces are
/// never hit by a ray). The default `spacing` (max edge length, metres) gives vertex counts near
/// the paper's Table 1 models.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Corrugated carton 500 x 150 x 130 mm (Table 1 case 1) with bevelled edges and the seams
/// where the top and bottom flaps meet.
TriangleMesh makeCarton(float spacing = 0.008f);

/// Jig 120 x 40 x 24 mm (Table 1 case 2): a plate with two through-holes, two steps and two
/// bosses.
TriangleMesh makeJig(float spacing = 0.0035f);

/// Force-feedback-device-like assembly ~200 x 180 x 170 mm (Table 1 case 3): a bevelled base, a
/// turret, two arm links and a stylus.
TriangleMesh makeForceFeedbackDevice(float spacing = 0.007f);

/// Office desk 1.4 x 0.7 x 0.75 m: a top on four legs.
TriangleMesh makeDesk(float spacing = 0.05f);
/// Open shelf 0.9 x 0.35 x 1.8 m: two sides and five boards.
TriangleMesh makeShelf(float spacing = 0.05f);
/// Chair 0.45 x 0.45 x 0.9 m: a seat on four legs and a back.
TriangleMesh makeChair(float spacing = 0.03f);
/// Pipe lying along x (length and radius in metres), resting on z = 0.
TriangleMesh makePipe(float length = 2.0f, float radius = 0.05f, float spacing = 0.03f);
/// Closed box of `size` (metres).
TriangleMesh makeClutterBox(const Eigen::Vector3f& size, float spacing = 0.03f);
/// Machine-tool table 0.6 x 0.4 x 0.12 m: a bed with five rails forming T-slot-like grooves.
TriangleMesh makeMachineTable(float spacing = 0.01f);
/// Room of inner size (x, y, z) metres: floor, ceiling and four walls as closed slabs of
/// `wall_thickness`, inner floor at z = 0, centred on the z axis. From inside, one sees the
/// slabs' outward faces.
TriangleMesh makeRoom(const Eigen::Vector3f& inner_size, float wall_thickness = 0.1f,
                      float spacing = 0.5f);

/// Names accepted by makeProceduralModel().
std::vector<std::string> proceduralModelNames();

/// Options of the named models that take any (metres).
struct ProceduralModelArgs {
  Eigen::Vector3f size = Eigen::Vector3f::Zero();  ///< box / room size; zero = model default
  float length = 0.f;                              ///< pipe length; 0 = default
  float radius = 0.f;                              ///< pipe radius; 0 = default
  float spacing = 0.f;                             ///< max edge length; 0 = model default
};

/// Builds a model by name ("carton", "jig", "force_feedback_device", "desk", "shelf", "chair",
/// "pipe", "box", "machine_table", "room"). False (with *why) for an unknown name or bad args.
bool makeProceduralModel(const std::string& name, const ProceduralModelArgs& args,
                         TriangleMesh& out, std::string* why = nullptr);

}  // namespace pcl_spinrec
