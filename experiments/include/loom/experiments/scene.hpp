#pragma once
// Scene files (JSON): cloths, obstacles, handles, gravity, wind, timing, and the physics,
// collision and remeshing parameters. Parsed strictly into plain structs; see docs/SCENES.md.
// CGAL-free header.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/core/sheet.hpp"
#include "loom/physics/params.hpp"
#include "loom/remesh/params.hpp"

namespace loom::experiments {

// x_world = translate + R(rotate_axis, rotate_deg) * (scale * x).
struct Transform {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotate_axis = Eigen::Vector3d::UnitZ();
  double rotate_deg = 0.0;
  double scale = 1.0;
};

struct HoleBox {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

struct SheetParams {
  double width = 1.0;
  double height = 1.0;
  int nx = 10;
  int ny = 10;
  core::DiagonalPattern pattern = core::DiagonalPattern::Alternating;
  std::vector<HoleBox> holes;
};

// A rigid pose at a time; motions interpolate poses between keyframes.
struct Keyframe {
  double time = 0.0;
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotate_axis = Eigen::Vector3d::UnitZ();
  double rotate_deg = 0.0;
};
enum class Interpolation { Linear, Smooth };
struct Motion {
  std::vector<Keyframe> keyframes;  // empty: static; sorted by time
  Interpolation interpolation = Interpolation::Smooth;
};

struct ClothSpec {
  std::string mesh;  // OBJ file (relative to the scene file), or empty for a generated sheet
  SheetParams sheet;
  bool sheet_given = false;
  double uv_scale = 1.0;  // m per vt unit
  Transform transform;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // initial velocity, m/s
  physics::Material material;
  remesh::RemeshParams remesh;
};

// Selects cloth vertices (by initial vertex id, by material-space box, or both) and holds them:
// pinned (hard) or pulled by springs (soft), optionally moved by a rigid motion.
struct HandleSpec {
  int cloth = 0;
  std::vector<int> vertices;
  bool region_given = false;
  HoleBox region;
  bool soft = false;
  Motion motion;
  // Time (s) at which the handle lets its vertices go: from the first step starting at or after
  // end_time - dt/2 they move freely (and remeshing may remove them). Infinite: never.
  double end_time = std::numeric_limits<double>::infinity();
};

struct ObstacleSpec {
  std::string mesh;  // OBJ file, relative to the scene file
  Transform transform;
  Motion motion;
};

struct WindSpec {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  double density = 1.0;                                 // ρ of the normal term, kg/m^3
  double drag = 0.0;                                    // tangential drag, kg/(m^2 s)
};

struct Scene {
  std::string file;  // the scene file, when read from one
  std::string dir;   // its folder: relative paths resolve against it
  std::vector<ClothSpec> cloths;
  std::vector<ObstacleSpec> obstacles;
  std::vector<HandleSpec> handles;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.8);  // m/s^2
  WindSpec wind;
  double frame_time = 0.04;  // s
  int frame_steps = 8;       // time steps per frame
  int end_frame = 100;
  physics::IntegratorParams integrator;
  physics::ConstraintSolverParams solver;
  physics::CollisionParams collision;
};

// Reads and validates a scene file. Throws ParseError (JSON syntax, with line) or ConfigError
// (unknown key with a suggestion, wrong type, out-of-range value, missing file; with key path).
Scene load_scene(const std::string& path);
// The same from JSON already in memory; `dir` resolves relative file names.
Scene scene_from_json(const core::json& j, const std::string& file, const std::string& dir);
// The resolved configuration: every field with its value (defaults filled in).
core::json scene_to_json(const Scene& s);
// One line per parameter: key path, default, unit, range, meaning.
std::vector<std::string> scene_parameter_docs();

template <class V>
void visit(V& v, Transform& t) {
  v.field("translate", t.translate, "m", "translation");
  v.field("rotate_axis", t.rotate_axis, "", "rotation axis");
  v.field("rotate_deg", t.rotate_deg, core::Range::any(), "deg", "rotation angle");
  v.field("scale", t.scale, core::Range::positive(), "", "uniform scale");
}
template <class V>
void visit(V& v, HoleBox& h) {
  v.field("min", h.min, "m", "lower corner in material space");
  v.field("max", h.max, "m", "upper corner in material space");
  v.check(h.min.x() < h.max.x() && h.min.y() < h.max.y(), "max", "box max must exceed min");
}
template <class V>
void visit(V& v, SheetParams& s) {
  v.field("width", s.width, core::Range::positive(), "m", "material width");
  v.field("height", s.height, core::Range::positive(), "m", "material height");
  v.field("nx", s.nx, core::Range::at_least(1), "", "cells along width");
  v.field("ny", s.ny, core::Range::at_least(1), "", "cells along height");
  v.choice("pattern", s.pattern,
           {{"alternating", core::DiagonalPattern::Alternating}, {"uniform", core::DiagonalPattern::Uniform}},
           "diagonal pattern");
  v.list("holes", s.holes, "material-space boxes whose faces are removed");
}
template <class V>
void visit(V& v, Keyframe& k) {
  v.field("time", k.time, core::Range::nonnegative(), "s", "keyframe time");
  v.field("translate", k.translate, "m", "translation at this time");
  v.field("rotate_axis", k.rotate_axis, "", "rotation axis");
  v.field("rotate_deg", k.rotate_deg, core::Range::any(), "deg", "rotation angle at this time");
}
template <class V>
void visit(V& v, Motion& m) {
  v.list("keyframes", m.keyframes, "rigid poses over time");
  v.choice("interpolation", m.interpolation,
           {{"smooth", Interpolation::Smooth}, {"linear", Interpolation::Linear}}, "between keyframes");
  for (std::size_t i = 1; i < m.keyframes.size(); ++i)
    v.check(m.keyframes[i].time > m.keyframes[i - 1].time, "keyframes",
            "keyframe times must increase (keyframe " + std::to_string(i) + ")");
}
template <class V>
void visit(V& v, ClothSpec& c) {
  v.field("mesh", c.mesh, "OBJ file, relative to the scene file");
  if constexpr (V::reading) c.sheet_given = v.has("sheet");
  v.object("sheet", c.sheet, "generated rectangular sheet");
  v.field("uv_scale", c.uv_scale, core::Range::positive(), "m", "material metres per vt unit");
  v.object("transform", c.transform, "placement in the world");
  v.field("velocity", c.velocity, "m/s", "initial velocity");
  v.object("material", c.material, "material");
  v.object("remesh", c.remesh, "adaptive remeshing");
  v.check(c.mesh.empty() != !c.sheet_given || !V::reading, "mesh",
          "give exactly one of 'mesh' (an OBJ file) and 'sheet'");
}
template <class V>
void visit(V& v, HandleSpec& h) {
  v.field("cloth", h.cloth, core::Range::at_least(0), "", "cloth index");
  v.field("vertices", h.vertices, "initial vertex ids (0-based)");
  if constexpr (V::reading) h.region_given = v.has("region");
  v.object("region", h.region, "material-space box selecting vertices");
  v.field("soft", h.soft, "springs (handle_stiffness) instead of hard pins");
  v.object("motion", h.motion, "scripted rigid motion of the handle");
  v.field("end_time", h.end_time, core::Range::nonnegative(), "s", "release time (absent: never released)");
  v.check(!h.vertices.empty() || h.region_given || !V::reading, "vertices",
          "a handle selects vertices by 'vertices' or 'region'");
}
template <class V>
void visit(V& v, ObstacleSpec& o) {
  v.field("mesh", o.mesh, "OBJ file, relative to the scene file");
  v.object("transform", o.transform, "placement");
  v.object("motion", o.motion, "scripted rigid motion");
  v.check(!o.mesh.empty() || !V::reading, "mesh", "an obstacle needs a mesh file");
}
template <class V>
void visit(V& v, WindSpec& w) {
  v.field("velocity", w.velocity, "m/s", "wind velocity");
  v.field("density", w.density, core::Range::nonnegative(), "kg/m^3", "air density (normal term)");
  v.field("drag", w.drag, core::Range::nonnegative(), "kg/(m^2 s)", "tangential drag");
}
template <class V>
void visit(V& v, Scene& s) {
  v.list("cloths", s.cloths, "cloth pieces");
  v.list("obstacles", s.obstacles, "rigid obstacles");
  v.list("handles", s.handles, "pins and scripted handles");
  v.field("gravity", s.gravity, "m/s^2", "gravity");
  v.object("wind", s.wind, "wind and air drag");
  v.field("frame_time", s.frame_time, core::Range::positive(), "s", "time per frame");
  v.field("frame_steps", s.frame_steps, core::Range::at_least(1), "", "time steps per frame");
  v.field("end_frame", s.end_frame, core::Range::at_least(0), "", "last frame");
  v.object("integrator", s.integrator, "implicit integrator");
  v.object("solver", s.solver, "augmented-Lagrangian solver");
  v.object("collision", s.collision, "collisions");
  v.check(!s.cloths.empty() || !V::reading, "cloths", "a scene needs at least one cloth");
  // Contacts between different cloths are neither detected nor resolved yet (each cloth is its
  // own implicit system): refuse such scenes instead of letting cloths pass through each other.
  v.check(s.cloths.size() <= 1 || !s.collision.enabled || !V::reading, "cloths",
          "collisions between different cloths are not supported yet: use one cloth per scene, or "
          "set collision.enabled to false");
  for (std::size_t i = 0; i < s.handles.size(); ++i)
    v.check(s.handles[i].cloth < static_cast<int>(s.cloths.size()), "handles",
            "handles[" + std::to_string(i) + "].cloth names cloth " +
                std::to_string(s.handles[i].cloth) + " but the scene has " +
                std::to_string(s.cloths.size()));
}

}  // namespace loom::experiments
