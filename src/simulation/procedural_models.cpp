#include "pcl_spinrec/simulation/procedural_models.h"

#include <cmath>

#include "pcl_spinrec/simulation/mesh_builder.h"

namespace pcl_spinrec {
namespace {

constexpr float kPi = 3.14159265358979323846f;

Eigen::Matrix4f translation(float x, float y, float z) {
  return poseFromXyzRpy({x, y, z}, Eigen::Vector3f::Zero());
}

TriangleMesh placed(const TriangleMesh& part, const Eigen::Matrix4f& T) {
  return transformedMesh(part, T);
}

// Rectangle with its four corners cut at 45 degrees (bevelled edges once extruded).
std::vector<Eigen::Vector2f> chamferedRectangle(float width, float depth, float chamfer) {
  const float x = width / 2.f, y = depth / 2.f, c = chamfer;
  return {{-x + c, -y}, {x - c, -y}, {x, -y + c}, {x, y - c},
          {x - c, y},   {-x + c, y}, {-x, y - c}, {-x, -y + c}};
}

}  // namespace

TriangleMesh makeCarton(float spacing) {
  // Cross-section in (y, z): 150 x 130 mm with 4 mm bevels and 6 mm wide, 2 mm deep V seams where
  // the flaps meet on top and bottom; extruded along x over 500 mm.
  const float hy = 0.075f, h = 0.13f, b = 0.004f, sw = 0.003f, sd = 0.002f;
  const std::vector<Eigen::Vector2f> profile = {
      {-hy + b, 0.f}, {-sw, 0.f},   {0.f, sd},    {sw, 0.f}, {hy - b, 0.f},
      {hy, b},        {hy, h - b},  {hy - b, h},  {sw, h},   {0.f, h - sd},
      {-sw, h},       {-hy + b, h}, {-hy, h - b}, {-hy, b}};
  const PlanarMesh section = starPolygonMesh(profile, {0.f, h / 2.f}, spacing);
  const TriangleMesh prism = extrudePlanarMesh(section, -0.25f, 0.25f, spacing);
  // (u, v, w) -> (x = w, y = u, z = v): a cyclic permutation, so a rotation (orientation kept).
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  return transformedMesh(prism, T);
}

TriangleMesh makeJig(float spacing) {
  // Plate 120 x 40 x 12 mm with two 8 mm through-holes, welded from three cells.
  PlanarMesh top = rectangleWithHoleMesh({-0.06f, -0.02f}, {-0.03f, 0.02f}, 0.004f, spacing);
  weldInto(top, rectangleMesh({-0.03f, -0.02f}, {0.03f, 0.02f}, spacing));
  weldInto(top, rectangleWithHoleMesh({0.03f, -0.02f}, {0.06f, 0.02f}, 0.004f, spacing));
  std::vector<TriangleMesh> parts;
  parts.push_back(extrudePlanarMesh(top, 0.f, 0.012f, spacing));
  // Two steps (to 18 and 24 mm) and two bosses (8 mm, 6 mm high) on the plate.
  parts.push_back(placed(makeBox({0.06f, 0.04f, 0.006f}, spacing), translation(0.f, 0.f, 0.012f)));
  parts.push_back(
      placed(makeBox({0.03f, 0.025f, 0.006f}, spacing), translation(0.f, -0.0075f, 0.018f)));
  parts.push_back(
      placed(makeCylinder(0.004f, 0.006f, spacing), translation(-0.052f, 0.012f, 0.012f)));
  parts.push_back(
      placed(makeCylinder(0.004f, 0.006f, spacing), translation(0.052f, -0.012f, 0.012f)));
  return concatenateMeshes(parts);
}

TriangleMesh makeForceFeedbackDevice(float spacing) {
  std::vector<TriangleMesh> parts;
  // Bevelled base 200 x 180 x 40 mm.
  parts.push_back(extrudePlanarMesh(
      starPolygonMesh(chamferedRectangle(0.2f, 0.18f, 0.02f), Eigen::Vector2f::Zero(), spacing),
      0.f, 0.04f, spacing));
  // Turret on the base, then two links and the stylus, each starting inside the previous part.
  parts.push_back(placed(makeCylinder(0.04f, 0.035f, spacing), translation(-0.02f, 0.f, 0.04f)));
  const float link1 = 0.085f, link2 = 0.08f, stylus = 0.09f;
  const float a1 = 25.f * kPi / 180.f, a2 = 100.f * kPi / 180.f, a3 = 160.f * kPi / 180.f;
  const Eigen::Vector3f p1(-0.02f, 0.f, 0.07f);
  const Eigen::Vector3f p2 = p1 + link1 * Eigen::Vector3f(std::sin(a1), 0.f, std::cos(a1));
  const Eigen::Vector3f p3 = p2 + link2 * Eigen::Vector3f(std::sin(a2), 0.f, std::cos(a2));
  parts.push_back(placed(makeBox({0.026f, 0.026f, link1 + 0.01f}, spacing),
                         poseFromXyzRpy(p1, {0.f, a1, 0.f})));
  parts.push_back(
      placed(makeBox({0.02f, 0.02f, link2 + 0.01f}, spacing), poseFromXyzRpy(p2, {0.f, a2, 0.f})));
  parts.push_back(
      placed(makeCylinder(0.007f, stylus, spacing), poseFromXyzRpy(p3, {0.f, a3, 0.f})));
  return concatenateMeshes(parts);
}

TriangleMesh makeDesk(float spacing) {
  std::vector<TriangleMesh> parts;
  parts.push_back(placed(makeBox({1.4f, 0.7f, 0.03f}, spacing), translation(0.f, 0.f, 0.72f)));
  for (float sx : {-1.f, 1.f})
    for (float sy : {-1.f, 1.f})
      parts.push_back(
          placed(makeBox({0.05f, 0.05f, 0.72f}, spacing), translation(sx * 0.65f, sy * 0.3f, 0.f)));
  return concatenateMeshes(parts);
}

TriangleMesh makeShelf(float spacing) {
  std::vector<TriangleMesh> parts;
  for (float sx : {-1.f, 1.f})
    parts.push_back(
        placed(makeBox({0.02f, 0.35f, 1.8f}, spacing), translation(sx * 0.44f, 0.f, 0.f)));
  for (float z : {0.02f, 0.45f, 0.9f, 1.35f, 1.76f})
    parts.push_back(placed(makeBox({0.86f, 0.35f, 0.02f}, spacing), translation(0.f, 0.f, z)));
  return concatenateMeshes(parts);
}

TriangleMesh makeChair(float spacing) {
  std::vector<TriangleMesh> parts;
  parts.push_back(placed(makeBox({0.45f, 0.45f, 0.04f}, spacing), translation(0.f, 0.f, 0.44f)));
  for (float sx : {-1.f, 1.f})
    for (float sy : {-1.f, 1.f})
      parts.push_back(
          placed(makeBox({0.03f, 0.03f, 0.44f}, spacing), translation(sx * 0.2f, sy * 0.2f, 0.f)));
  parts.push_back(placed(makeBox({0.45f, 0.03f, 0.42f}, spacing), translation(0.f, -0.21f, 0.48f)));
  return concatenateMeshes(parts);
}

TriangleMesh makePipe(float length, float radius, float spacing) {
  // Cylinder along z turned onto x (Ry(90°) maps z to x), centred and resting on z = 0.
  const Eigen::Matrix4f T = poseFromXyzRpy({-length / 2.f, 0.f, radius}, {0.f, kPi / 2.f, 0.f});
  return transformedMesh(makeCylinder(radius, length, spacing), T);
}

TriangleMesh makeClutterBox(const Eigen::Vector3f& size, float spacing) {
  return makeBox(size, spacing);
}

TriangleMesh makeMachineTable(float spacing) {
  std::vector<TriangleMesh> parts;
  parts.push_back(makeBox({0.6f, 0.4f, 0.08f}, spacing));
  for (float y : {-0.16f, -0.08f, 0.f, 0.08f, 0.16f})
    parts.push_back(placed(makeBox({0.6f, 0.05f, 0.04f}, spacing), translation(0.f, y, 0.08f)));
  return concatenateMeshes(parts);
}

TriangleMesh makeRoom(const Eigen::Vector3f& inner_size, float wall_thickness, float spacing) {
  const float X = inner_size.x(), Y = inner_size.y(), Z = inner_size.z(), t = wall_thickness;
  std::vector<TriangleMesh> parts;
  parts.push_back(placed(makeBox({X + 2 * t, Y + 2 * t, t}, spacing), translation(0.f, 0.f, -t)));
  parts.push_back(placed(makeBox({X + 2 * t, Y + 2 * t, t}, spacing), translation(0.f, 0.f, Z)));
  for (float s : {-1.f, 1.f}) {
    parts.push_back(placed(makeBox({t, Y, Z}, spacing), translation(s * (X + t) / 2.f, 0.f, 0.f)));
    parts.push_back(
        placed(makeBox({X + 2 * t, t, Z}, spacing), translation(0.f, s * (Y + t) / 2.f, 0.f)));
  }
  return concatenateMeshes(parts);
}

std::vector<std::string> proceduralModelNames() {
  return {"carton", "jig", "force_feedback_device", "desk", "shelf", "chair",
          "pipe",   "box", "machine_table",         "room"};
}

bool makeProceduralModel(const std::string& name, const ProceduralModelArgs& args,
                         TriangleMesh& out, std::string* why) {
  const float s = args.spacing;
  if (s < 0.f || !std::isfinite(s)) {
    if (why) *why = "spacing must be >= 0 metres";
    return false;
  }
  const bool has_size = (args.size.array() > 0.f).all();
  if (name == "carton") {
    out = s > 0.f ? makeCarton(s) : makeCarton();
  } else if (name == "jig") {
    out = s > 0.f ? makeJig(s) : makeJig();
  } else if (name == "force_feedback_device") {
    out = s > 0.f ? makeForceFeedbackDevice(s) : makeForceFeedbackDevice();
  } else if (name == "desk") {
    out = s > 0.f ? makeDesk(s) : makeDesk();
  } else if (name == "shelf") {
    out = s > 0.f ? makeShelf(s) : makeShelf();
  } else if (name == "chair") {
    out = s > 0.f ? makeChair(s) : makeChair();
  } else if (name == "pipe") {
    out = makePipe(args.length > 0.f ? args.length : 2.f, args.radius > 0.f ? args.radius : 0.05f,
                   s > 0.f ? s : 0.03f);
  } else if (name == "box") {
    if (!has_size) {
      if (why) *why = "model 'box' needs a positive \"size\" [x, y, z] in metres";
      return false;
    }
    out = makeClutterBox(args.size, s > 0.f ? s : 0.03f);
  } else if (name == "machine_table") {
    out = s > 0.f ? makeMachineTable(s) : makeMachineTable();
  } else if (name == "room") {
    if (!has_size) {
      if (why) *why = "model 'room' needs a positive \"size\" [x, y, z] in metres";
      return false;
    }
    out = makeRoom(args.size, 0.1f, s > 0.f ? s : 0.5f);
  } else {
    if (why) *why = "unknown procedural model '" + name + "'";
    return false;
  }
  return true;
}

}  // namespace pcl_spinrec
