// ARCSim `handles[]` (§5) and `obstacles` (§4).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <regex>

#include "import_context.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::experiments::arcsim {

namespace fs = std::filesystem;

namespace {
const double inf = std::numeric_limits<double>::infinity();

// Nodes whose OBJ node label (`nl`) is `label`, in node order.
std::vector<int> labelled_nodes(const std::string& mesh, int label) {
  core::ObjReadOptions opt;
  opt.dialect = core::ObjDialect::Arcsim;
  core::ObjExtras extras;
  core::read_obj_soup(mesh, opt, &extras);
  std::vector<int> out;
  for (std::size_t i = 0; i < extras.node_label.size(); ++i)
    if (extras.node_label[i] == label) out.push_back(static_cast<int>(i));
  return out;
}

void read_node_handle(Object& o, Context& ctx) {
  HandleSpec h;
  h.cloth = o.integer("cloth", 0);
  if (h.cloth < 0 || h.cloth >= static_cast<int>(ctx.scene.cloths.size()))
    ctx.log.reject(o.key_path("cloth"), "cloth " + std::to_string(h.cloth) + " does not exist (the scene has " +
                                            std::to_string(ctx.scene.cloths.size()) + " cloths)");
  const int label = o.integer("label", -1);
  if (label != -1) {
    h.vertices = labelled_nodes(ctx.scene.cloths[h.cloth].mesh, label);
    if (o.has("nodes")) ctx.log.warn(o.key_path("nodes"), "ignored because 'label' is given (as ARCSim does)");
    o.mark("nodes");
    if (h.vertices.empty()) ctx.log.warn(o.key_path("label"), "no node has label " + std::to_string(label) + ": the handle holds nothing");
  } else {
    h.vertices = o.integers("nodes");
  }
  if (o.has("vertices"))
    ctx.log.warn(o.key_path("vertices"), "ARCSim 0.2.1 reads 'nodes', not 'vertices': this handle holds nothing there, "
                                         "and Loom drops it too");
  o.mark("vertices");
  h.soft = true;  // ARCSim's handles are penalty springs of magic.handle_stiffness
  h.motion = ctx.motion(o.integer("motion", -1), o.key_path("motion"));
  h.motion_relative = true;
  h.start_time = o.real("start_time", 0.0);
  h.end_time = o.real("end_time", inf);
  h.fade_time = o.real("fade_time", 0.0);
  if (h.start_time < 0) h.start_time = 0;  // the handle acts from the first step either way
  if (h.end_time < h.start_time)
    ctx.log.reject(o.key_path("end_time"), "ends (" + number(h.end_time) + " s) before it starts (" + number(h.start_time) + " s)");
  if (h.fade_time < 0) ctx.log.reject(o.key_path("fade_time"), "must not be negative, got " + number(h.fade_time));
  o.finish();
  if (h.vertices.empty()) return;  // ARCSim creates no handle either
  ctx.scene.handles.push_back(std::move(h));
}

// Expands a printf pattern with one integer field ("meshes/body%04d.obj") for i = 0, 1, ...
// until a file is missing (§4.2).
std::vector<std::string> expand_pattern(const std::string& pattern, const std::string& key, Context& ctx) {
  static const std::regex one_int("^[^%]*%0?[0-9]*d[^%]*$");
  if (!std::regex_match(pattern, one_int))
    ctx.log.reject(key, "an obstacle pattern needs exactly one integer field such as %04d, got '" + pattern + "'");
  std::vector<std::string> out;
  for (int i = 0;; ++i) {
    char buf[256];  // ARCSim truncates the expanded name to 255 characters
    std::snprintf(buf, sizeof buf, pattern.c_str(), i);
    const std::string name = buf;
    try {
      out.push_back(ctx.resolve(name, key));
    } catch (const ConfigError&) {
      break;
    }
  }
  if (out.empty()) ctx.log.reject(key, "no file matches the pattern '" + pattern + "' (none for index 0)");
  return out;
}
}  // namespace

void read_handles(Object& top, Context& ctx) {
  for (const auto& [path, e] : top.array("handles")) {
    Object o(*e, path, ctx.log);
    const std::string type = o.has("type") ? o.string("type") : "node";
    o.mark("type");
    if (type == "node") {
      read_node_handle(o, ctx);
    } else if (type == "circle") {
      ctx.log.unsupported(o.key_path("type"), "circle handles (`type`: \"circle\")");
    } else if (type == "glue") {
      ctx.log.unsupported(o.key_path("type"), "glue handles (`type`: \"glue\")");
    } else {
      ctx.log.reject(o.key_path("type"), "unknown handle type '" + type + "' (ARCSim has node, circle and glue)");
    }
  }
}

void read_obstacles(Object& top, Context& ctx) {
  if (top.has("obstacles") && top.raw("obstacles").is_string()) {
    const std::string pattern = top.raw("obstacles").get<std::string>();
    const std::vector<std::string> files = expand_pattern(pattern, "obstacles", ctx);
    for (std::size_t i = 0; i < files.size(); ++i) {
      ObstacleSpec ob;
      ob.mesh = files[i];
      ob.obj_dialect = ObjDialect::Arcsim;
      if (i < ctx.motions.size()) ob.motion = ctx.motions[i];
      ctx.scene.obstacles.push_back(std::move(ob));
    }
    return;
  }
  for (const auto& [path, e] : top.array("obstacles")) {
    Object o(*e, path, ctx.log);
    ObstacleSpec ob;
    ob.mesh = ctx.resolve(o.string("mesh"), o.key_path("mesh"));
    ob.obj_dialect = ObjDialect::Arcsim;
    ob.transform = read_transform(o.object("transform"));
    ob.motion = ctx.motion(o.integer("motion", -1), o.key_path("motion"));
    const double start = o.real("start_time", 0.0), end = o.real("end_time", inf);
    if (start > 0) ctx.log.unsupported(o.key_path("start_time"), "obstacles that appear during the run (`start_time`)");
    if (end < inf) ctx.log.unsupported(o.key_path("end_time"), "obstacles that vanish during the run (`end_time`)");
    o.finish();
    ctx.scene.obstacles.push_back(std::move(ob));
  }
}

}  // namespace loom::experiments::arcsim
