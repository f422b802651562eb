// ARCSim scene files: detection, reading, timing, and the top-level driver (ARCSIM_FORMAT.md §1).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "import_context.hpp"
#include "loom/core/errors.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;
using arcsim::Context;
using arcsim::Object;

namespace {
// Keys that only ARCSim scenes have at the top level, and only Loom's.
const char* const arcsim_top_keys[] = {"motions", "magic", "disable", "obs_friction", "friction", "end_time",
                                       "timestep", "save_frames", "duration", "morphs"};
const char* const loom_top_keys[] = {"integrator", "solver", "collision"};

}  // namespace

bool looks_like_arcsim(const core::json& j) {
  if (!j.is_object()) return false;
  for (const char* k : loom_top_keys)
    if (j.contains(k)) return false;
  for (const char* k : arcsim_top_keys)
    if (j.contains(k)) return true;
  if (j.contains("obstacles") && j["obstacles"].is_string()) return true;
  if (j.contains("cloths") && j["cloths"].is_array())
    for (const auto& c : j["cloths"])
      if (c.is_object() && (c.contains("materials") || c.contains("remeshing"))) return true;
  if (j.contains("handles") && j["handles"].is_array())
    for (const auto& h : j["handles"])
      if (h.is_object() && (h.contains("nodes") || h.contains("label") || h.contains("type"))) return true;
  return false;
}

core::json ArcsimImport::notes() const {
  core::json j;
  j["format"] = "arcsim";
  j["file"] = scene.file;
  j["warnings"] = warnings;
  j["ignored"] = ignored;
  return j;
}

namespace arcsim {

// end_time / frame_time is rounded up to whole frames; a quotient within this many frames above
// an integer is that integer (5 s / 0.04 s is 125.00000000000001 in floating point).
constexpr double end_frame_rounding = 1e-9;

std::string Context::resolve(const std::string& name, const std::string& key_path) const {
  if (name.empty()) log.reject(key_path, "empty file name");
  std::vector<fs::path> tried;
  fs::path p(name);
  if (p.is_absolute()) {
    tried.push_back(p);
  } else {
    tried.push_back((options.working_dir.empty() ? fs::current_path() : fs::path(options.working_dir)) / p);
    tried.push_back(fs::path(scene_dir.empty() ? "." : scene_dir) / p);
    tried.push_back(fs::path(scene_dir.empty() ? "." : scene_dir) / ".." / p);
  }
  std::error_code ec;
  for (const auto& t : tried)
    if (fs::is_regular_file(t, ec)) return fs::absolute(t).lexically_normal().string();
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.lexically_normal().string();
  log.reject(key_path, "file not found: '" + name + "' (tried " + list + ")");
}

Motion Context::motion(int index, const std::string& key_path) const {
  if (index == -1) return {};
  if (index < 0 || index >= static_cast<int>(motions.size()))
    log.reject(key_path, "motion " + std::to_string(index) + " does not exist (the scene has " +
                             std::to_string(motions.size()) + " motions)");
  return motions[index];
}

Transform read_transform(Object o) {
  Transform t;
  t.translate = o.vector("translate", 3, Eigen::Vector3d::Zero());
  const Eigen::VectorXd r = o.vector("rotate", 4, Eigen::Vector4d::Zero());
  t.scale = o.real("scale", 1.0);
  if (r[0] != 0.0) {
    if (r.tail<3>().norm() == 0.0)
      o.log().reject(o.key_path("rotate"), "a zero rotation axis with a non-zero angle (ARCSim would scale "
                                           "the points by cos²(angle/2) instead of rotating them)");
    t.rotate_deg = r[0];
    t.rotate_axis = r.tail<3>();
  }
  if (!(t.scale > 0) || !std::isfinite(t.scale))
    o.log().reject(o.key_path("scale"), "scale must be positive and finite, got " + arcsim::number(t.scale));
  o.finish();
  return t;
}

void read_timing(Object& top, Context& ctx) {
  Scene& s = ctx.scene;
  const double inf = std::numeric_limits<double>::infinity();
  double frame_time, end_time, end_frame;
  int frame_steps;
  if (top.has("frame_time")) {
    frame_time = top.real("frame_time", 0);
    frame_steps = top.integer("frame_steps", 1);
    end_time = top.real("end_time", inf);
    end_frame = top.real("end_frame", inf);
    if (top.has("duration")) {
      const double d = top.real("duration", inf);
      if (end_time == inf) {
        end_time = d;
        ctx.log.warn(top.key_path("duration"), "ARCSim 0.2.1 ignores 'duration' when 'frame_time' is given (the "
                                               "scene runs until stopped); Loom takes it as end_time");
      } else {
        ctx.log.warn(top.key_path("duration"), "ignored: 'end_time' is given (ARCSim 0.2.1 ignores it too)");
      }
    }
    for (const char* k : {"timestep", "save_frames"})
      if (top.has(k)) ctx.log.warn(top.key_path(k), "ignored because 'frame_time' is given (as ARCSim does)");
    top.mark("timestep");
    top.mark("save_frames");
  } else if (top.has("timestep")) {
    const double h = top.real("timestep", 0);
    frame_steps = top.integer("save_frames", 1);
    frame_time = h * frame_steps;
    end_time = top.real("duration", inf);
    end_frame = inf;
    for (const char* k : {"end_time", "end_frame", "frame_steps"})
      if (top.has(k)) ctx.log.warn(top.key_path(k), "ignored: with 'timestep' (and no 'frame_time') ARCSim reads "
                                                    "'save_frames' and 'duration' instead");
    for (const char* k : {"end_time", "end_frame", "frame_steps"}) top.mark(k);
  } else {
    ctx.log.reject("frame_time", "the scene gives neither 'frame_time' nor 'timestep', so it has no time step");
  }
  if (!(frame_time > 0) || !std::isfinite(frame_time))
    ctx.log.reject(top.has("frame_time") ? "frame_time" : "timestep", "the frame time must be positive, got " +
                                                                       arcsim::number(frame_time));
  if (frame_steps < 1) ctx.log.reject("frame_steps", "expected at least 1 step per frame, got " + std::to_string(frame_steps));
  s.frame_time = frame_time;
  s.frame_steps = frame_steps;
  // ARCSim stops once the time reaches end_time or the frame counter end_frame; frame 0 is the
  // initial state, so the last frame written is the first whose time is at or past end_time.
  const double by_time = end_time == inf ? inf : std::ceil(end_time / frame_time - end_frame_rounding);
  const double last = std::min(by_time, std::ceil(end_frame));
  if (last == inf) {
    if (ctx.options.frames_if_endless < 0)
      ctx.log.reject("end_time", "the scene has no end_time, end_frame or duration (ARCSim runs it until "
                                 "stopped): give one, or pass --frames N");
    s.end_frame = ctx.options.frames_if_endless;
  } else {
    if (last < 0 || last > std::numeric_limits<int>::max())
      ctx.log.reject("end_time", "the scene would end at frame " + arcsim::number(last));
    s.end_frame = static_cast<int>(last);
  }
}

}  // namespace arcsim

ArcsimImport import_arcsim_scene(const std::string& path, const ArcsimImportOptions& opt) {
  const core::json j = core::parse_json_text(core::read_text_file(path), path, /*allow_comments=*/true);
  Context ctx;
  ctx.options = opt;
  ctx.scene_file = path;
  ctx.scene_dir = fs::path(path).parent_path().string();
  ctx.log.ignore_unsupported = opt.ignore_unsupported;
  ctx.log.file = path;
  if (!j.is_object()) ctx.log.reject("(top level)", "an ARCSim scene is a JSON object, got " + core::json_type_name(j));
  // Loom's defaults differ from ARCSim's where ARCSim has its own: start from ARCSim's.
  ctx.scene.gravity = Eigen::Vector3d::Zero();
  Object top(j, "", ctx.log);
  arcsim::read_disable(top, ctx);
  arcsim::read_timing(top, ctx);
  arcsim::read_cloths(top, ctx);
  arcsim::read_motions(top, ctx);
  arcsim::read_handles(top, ctx);
  arcsim::read_obstacles(top, ctx);
  arcsim::read_environment(top, ctx);
  top.finish();
  ctx.scene.file = path;
  ctx.scene.dir = ctx.scene_dir;
  ArcsimImport out;
  out.scene = std::move(ctx.scene);
  out.warnings = std::move(ctx.log.warnings);
  out.ignored = std::move(ctx.log.ignored);
  // The translated scene goes through Loom's own validation (ranges, cross references), so
  // anything the mapping let through is still checked, with Loom's key paths.
  const core::json loom = scene_to_json(out.scene);
  try {
    Scene checked = scene_from_json(loom, "", "");
    checked.file = out.scene.file;
    checked.dir = out.scene.dir;
    out.scene = std::move(checked);
  } catch (const ConfigError& e) {
    throw ConfigError(path + " (as a Loom scene): " + e.key_path(), std::string(e.what()).substr(e.key_path().size() + 2));
  }
  return out;
}

Scene load_any_scene(const std::string& path, SceneFormat format, const ArcsimImportOptions& opt,
                     ArcsimImport* import_out, bool* was_arcsim) {
  bool arcsim = format == SceneFormat::Arcsim;
  if (format == SceneFormat::Auto) {
    const std::string text = core::read_text_file(path);
    try {
      arcsim = looks_like_arcsim(core::parse_json_text(text, path));
    } catch (const ParseError&) {
      // Loom's files are strict JSON; a file that parses only with comments is ARCSim's dialect
      // (a syntax error either way propagates as it is).
      core::parse_json_text(text, path, /*allow_comments=*/true);
      arcsim = true;
    }
  }
  if (was_arcsim) *was_arcsim = arcsim;
  if (!arcsim) return load_scene(path);
  ArcsimImport imp = import_arcsim_scene(path, opt);
  Scene s = imp.scene;
  if (import_out) *import_out = std::move(imp);
  return s;
}

}  // namespace loom::experiments
