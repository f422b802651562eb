#pragma once
// Scene files (JSON): cloths, obstacles, handles, gravity, wind, timing, and the physics,
// collision and remeshing parameters. Parsed strictly into plain structs; see docs/SCENES.md.
// CGAL-free header.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "loom/core/obj_io.hpp"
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

// The explicit time derivative of a keyframe's pose (catmull_rom motions only): translation
// rate and scale rate. Without it the tangent is computed (experiments/sim/motion.hpp).
struct KeyframeVelocity {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();  // m/s
  double scale = 0.0;                                   // 1/s
};

// A pose x -> translate + scale R x at a time; motions interpolate poses between keyframes.
struct Keyframe {
  double time = 0.0;
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotate_axis = Eigen::Vector3d::UnitZ();
  double rotate_deg = 0.0;
  double scale = 1.0;
  bool velocity_given = false;
  KeyframeVelocity velocity;
};
// linear / smooth: translation blended with s or 3s² - 2s³ and rotation slerped, an identity
// keyframe implied at t = 0. catmull_rom: ARCSim's cubic Hermite spline on translation, scale
// and the quaternion components, Catmull-Rom tangents on non-uniform knots (zero at the first
// and last keyframe), constant hold outside the keyframes, no implied keyframe.
enum class Interpolation { Linear, Smooth, CatmullRom };
struct Motion {
  std::vector<Keyframe> keyframes;  // empty: static; sorted by time
  Interpolation interpolation = Interpolation::Smooth;
};

// Loom's OBJ, or ARCSim's dialect (core/obj_io.hpp: node/edge/face label lines, polygons,
// material coordinates (x, y) for corners without vt; for a cloth, uv_scale then scales all of
// them).
using core::ObjDialect;

struct ClothSpec {
  std::string mesh;  // OBJ file (relative to the scene file), or empty for a generated sheet
  ObjDialect obj_dialect = ObjDialect::Loom;
  SheetParams sheet;
  bool sheet_given = false;
  double uv_scale = 1.0;  // m per vt unit
  Transform transform;
  // Initial velocity v = velocity + angular_velocity x (x - velocity_origin), x after the transform.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s
  Eigen::Vector3d velocity_origin = Eigen::Vector3d::Zero();   // m
  // Vertices remeshing never removes: the initial boundary (preserve_boundary, as ARCSim does)
  // and any listed initial vertex ids.
  bool preserve_boundary = false;
  std::vector<int> preserve_vertices;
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
  // Time (s) from which the handle acts: the first step ending at or after start_time captures
  // its vertices where they are and holds them from then on. Before it they move freely.
  double start_time = 0.0;
  // Time (s) at which the handle lets its vertices go: from the first step starting at or after
  // end_time - dt/2 they move freely (and remeshing may remove them). Infinite: never.
  double end_time = std::numeric_limits<double>::infinity();
  // Soft handles only: after end_time the springs weaken over fade_time (s) with strength
  // w = (1 - (t - end_time) / (fade_time + fade_epsilon))^4 (ARCSIM_FORMAT.md §5.1) and let go
  // at end_time + fade_time.
  double fade_time = 0.0;
  // false: the target is motion(t) applied to the vertex's position at activation. true: the
  // motion acts relative to its own pose at activation t_a, target = T(t) T(t_a)^-1 x(t_a)
  // (ARCSim node handles).
  bool motion_relative = false;
};
// The ε in the fade denominator (ARCSim 0.2.1: 1e-6 s), so that fade_time 0 divides safely.
inline constexpr double handle_fade_epsilon = 1e-6;

struct ObstacleSpec {
  std::string mesh;  // OBJ file, relative to the scene file
  ObjDialect obj_dialect = ObjDialect::Loom;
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
  // How the scene was translated when it came from another format (ARCSim: warnings, ignored
  // features); written into a run's config.json. Not a scene key.
  core::json import_notes;
  std::vector<ClothSpec> cloths;
  std::vector<ObstacleSpec> obstacles;
  std::vector<HandleSpec> handles;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.8);  // m/s^2
  WindSpec wind;
  double frame_time = 0.04;  // s
  int frame_steps = 8;       // time steps per frame
  int end_frame = 100;
  // Threads of the parallel loops (core/parallel.hpp), >= 1; 0 (the key's "all", the default):
  // every core, oneTBB's default. Results do not depend on it. The command line applies it.
  int threads = 0;
  physics::IntegratorParams integrator;
  physics::ConstraintSolverParams solver;
  physics::CollisionParams collision;
};

// The scene key `threads`: "all" (every core) or an integer in [1, kMaxThreads].
inline constexpr const char* kAllThreads = "all";
inline constexpr int kMaxThreads = 4096;  // far above any machine's cores: a larger count is a typo
// The thread count a `threads` value names: n >= 1, 0 for "all", -1 when it is neither (0, a
// negative or fractional number, another string or type, above kMaxThreads).
inline int threads_from_json(const core::json& j) {
  if (j.is_string()) return j.get<std::string>() == kAllThreads ? 0 : -1;
  if (!j.is_number_unsigned()) return -1;  // fractional, negative, or not a number
  const unsigned long long n = j.get<unsigned long long>();
  return n >= 1 && n <= static_cast<unsigned long long>(kMaxThreads) ? static_cast<int>(n) : -1;
}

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
  v.check(t.rotate_deg == 0.0 || t.rotate_axis.norm() > 0.0, "rotate_axis",
          "a zero rotation axis with a non-zero angle");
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
void visit(V& v, KeyframeVelocity& k) {
  v.field("translate", k.translate, "m/s", "rate of the translation");
  v.field("scale", k.scale, core::Range::any(), "1/s", "rate of the scale");
}
template <class V>
void visit(V& v, Keyframe& k) {
  v.field("time", k.time, core::Range::any(), "s", "keyframe time");
  v.field("translate", k.translate, "m", "translation at this time");
  v.field("rotate_axis", k.rotate_axis, "", "rotation axis");
  v.field("rotate_deg", k.rotate_deg, core::Range::any(), "deg", "rotation angle at this time");
  v.field("scale", k.scale, core::Range::nonnegative(), "", "uniform scale about the origin at this time");
  if constexpr (V::reading) k.velocity_given = v.has("velocity");
  if (k.velocity_given || V::reading) v.object("velocity", k.velocity, "explicit pose derivative (catmull_rom only)");
  v.check(k.rotate_deg == 0.0 || k.rotate_axis.norm() > 0.0, "rotate_axis",
          "a zero rotation axis with a non-zero angle");
}
template <class V>
void visit(V& v, Motion& m) {
  v.list("keyframes", m.keyframes, "rigid poses over time");
  v.choice("interpolation", m.interpolation,
           {{"smooth", Interpolation::Smooth}, {"linear", Interpolation::Linear}, {"catmull_rom", Interpolation::CatmullRom}},
           "between keyframes");
  for (std::size_t i = 0; i < m.keyframes.size(); ++i)
    v.check(m.interpolation == Interpolation::CatmullRom ||
                (m.keyframes[i].scale == 1.0 && !m.keyframes[i].velocity_given && m.keyframes[i].time >= 0),
            "keyframes", "keyframe " + std::to_string(i) + ": scale, velocity and negative times need "
            "interpolation catmull_rom");
  for (std::size_t i = 1; i < m.keyframes.size(); ++i)
    v.check(m.keyframes[i].time > m.keyframes[i - 1].time, "keyframes",
            "keyframe times must increase (keyframe " + std::to_string(i) + ")");
}
template <class V>
void visit(V& v, ClothSpec& c) {
  v.field("mesh", c.mesh, "OBJ file, relative to the scene file");
  v.choice("obj_dialect", c.obj_dialect, {{"loom", ObjDialect::Loom}, {"arcsim", ObjDialect::Arcsim}},
           "OBJ dialect of the mesh file");
  if constexpr (V::reading) c.sheet_given = v.has("sheet");
  // The resolved configuration of a cloth read from a file has no sheet (so that it reads back).
  if (!V::writing || c.mesh.empty()) v.object("sheet", c.sheet, "generated rectangular sheet");
  v.field("uv_scale", c.uv_scale, core::Range::positive(), "m", "material metres per vt unit");
  v.object("transform", c.transform, "placement in the world");
  v.field("velocity", c.velocity, "m/s", "initial velocity");
  v.field("angular_velocity", c.angular_velocity, "rad/s", "initial angular velocity about velocity_origin");
  v.field("velocity_origin", c.velocity_origin, "m", "centre of the initial rotation");
  v.field("preserve_boundary", c.preserve_boundary, "remeshing never removes the initial boundary vertices");
  v.field("preserve_vertices", c.preserve_vertices, "initial vertex ids remeshing never removes");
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
  if (!V::writing || h.region_given) v.object("region", h.region, "material-space box selecting vertices");
  v.field("soft", h.soft, "springs (handle_stiffness) instead of hard pins");
  v.object("motion", h.motion, "scripted rigid motion of the handle");
  v.field("start_time", h.start_time, core::Range::nonnegative(), "s", "activation time (captures the vertices then)");
  v.field("end_time", h.end_time, core::Range::nonnegative(), "s", "release time (absent: never released)");
  v.field("fade_time", h.fade_time, core::Range::nonnegative(), "s", "soft handles: springs fade out over this time after end_time");
  v.field("motion_relative", h.motion_relative, "the motion acts relative to its pose at activation (ARCSim)");
  v.check(h.start_time <= h.end_time, "start_time", "start_time exceeds end_time");
  v.check(h.fade_time == 0.0 || h.soft, "fade_time", "only soft handles can fade (set soft: true)");
  v.check(!h.vertices.empty() || h.region_given || !V::reading, "vertices",
          "a handle selects vertices by 'vertices' or 'region'");
}
template <class V>
void visit(V& v, ObstacleSpec& o) {
  v.field("mesh", o.mesh, "OBJ file, relative to the scene file");
  v.choice("obj_dialect", o.obj_dialect, {{"loom", ObjDialect::Loom}, {"arcsim", ObjDialect::Arcsim}},
           "OBJ dialect of the mesh file");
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
  {
    // An integer >= 1, or "all" (the default: every core, oneTBB's default); written the same way.
    core::json threads = s.threads > 0 ? core::json(s.threads) : core::json(kAllThreads);
    v.field("threads", threads,
            "threads of the parallel loops: an integer >= 1, or \"all\" (every core); results do not depend on it");
    const int n = threads_from_json(threads);
    v.check(n >= 0, "threads",
            "expected an integer in [1, " + std::to_string(kMaxThreads) + "] or \"" + kAllThreads + "\", got " +
                threads.dump());
    if (n >= 0) s.threads = n;
  }
  v.object("integrator", s.integrator, "implicit integrator");
  v.object("solver", s.solver, "augmented-Lagrangian solver");
  v.object("collision", s.collision, "collisions");
  v.check(!s.cloths.empty() || !V::reading, "cloths", "a scene needs at least one cloth");
  for (std::size_t i = 0; i < s.handles.size(); ++i)
    v.check(s.handles[i].cloth < static_cast<int>(s.cloths.size()), "handles",
            "handles[" + std::to_string(i) + "].cloth names cloth " +
                std::to_string(s.handles[i].cloth) + " but the scene has " +
                std::to_string(s.cloths.size()));
}

}  // namespace loom::experiments
