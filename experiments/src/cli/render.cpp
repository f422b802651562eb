// loom render RUN_DIR [--frames K,...] [--size WxH] [--view x,y,z] [--wire] ...: headless pictures.
#include <cmath>
#include <filesystem>
#include <memory>
#include <cstdlib>
#include <tuple>
#include <ostream>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/plot/telemetry_plots.hpp"
#include "loom/experiments/progress.hpp"
#include "loom/experiments/render/png.hpp"
#include "loom/experiments/render/render_run.hpp"

namespace loom::experiments {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

double to_number(const std::string& s, const std::string& flag) {
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end || !std::isfinite(d))
    throw Error("--" + flag + ": expected a number, got '" + s + "'");
  return d;
}

int to_int(const std::string& s, const std::string& flag) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end == s.c_str() || *end || v < 0 || v > 1000000000)
    throw Error("--" + flag + ": expected a non-negative integer, got '" + s + "'");
  return static_cast<int>(v);
}

std::pair<int, int> parse_size(const std::string& s, const std::string& flag) {
  const auto x = s.find('x');
  if (x == std::string::npos) throw Error("--" + flag + ": expected WxH (for example 800x600), got '" + s + "'");
  const int w = to_int(s.substr(0, x), flag), h = to_int(s.substr(x + 1), flag);
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    throw Error("--" + flag + ": " + s + " is out of range (16..8192 pixels per side)");
  return {w, h};
}

}  // namespace

int cmd_render(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  const std::string usage =
      "usage: loom render RUN_DIR [--frames K,...] [--count N] [--size WxH] [--tile WxH] [--view x,y,z] [--wire] "
      "[--size-range MIN,MAX] [--fit auto|cloth|all] [--no-montage] [--no-plots]";
  Args args(argv, {{"frames", true}, {"count", true}, {"size", true}, {"tile", true}, {"view", true},
                   {"wire", false}, {"size-range", true}, {"no-montage", false}, {"no-plots", false}, {"fit", true}});
  if (args.positional().size() != 1) throw Error(usage);
  render::RenderRunOptions opt;
  if (args.has("frames")) {
    for (const auto& k : split(args.get("frames"), ',')) opt.frames.push_back(to_int(k, "frames"));
    if (opt.frames.empty()) throw Error("--frames: give at least one frame number");
  }
  if (args.has("count")) {
    opt.spread_count = to_int(args.get("count"), "count");
    if (opt.spread_count < 1) throw Error("--count: must be at least 1");
  }
  if (args.has("size")) std::tie(opt.params.width, opt.params.height) = parse_size(args.get("size"), "size");
  if (args.has("tile")) std::tie(opt.tile_width, opt.tile_height) = parse_size(args.get("tile"), "tile");
  if (args.has("view")) {
    const auto parts = split(args.get("view"), ',');
    if (parts.size() != 3) throw Error("--view: expected x,y,z (direction from the scene to the eye), got '" + args.get("view") + "'");
    for (int i = 0; i < 3; ++i) opt.params.camera.view[i] = to_number(parts[i], "view");
    if (opt.params.camera.view.norm() == 0.0) throw Error("--view: the direction must not be zero");
    opt.view_given = true;
  }
  if (args.has("size-range")) {
    const auto parts = split(args.get("size-range"), ',');
    if (parts.size() != 2) throw Error("--size-range: expected MIN,MAX in metres, got '" + args.get("size-range") + "'");
    const double lo = to_number(parts[0], "size-range"), hi = to_number(parts[1], "size-range");
    if (!(lo > 0 && hi > lo)) throw Error("--size-range: need 0 < MIN < MAX, got '" + args.get("size-range") + "'");
    opt.size_range = std::make_pair(lo, hi);
  }
  const std::string fit = args.get("fit", "auto");
  if (fit != "all" && fit != "cloth" && fit != "auto")
    throw Error("--fit: expected 'auto', 'cloth' or 'all', got '" + fit + "'");
  opt.fit = fit == "all" ? render::RenderRunOptions::Fit::All
            : fit == "cloth" ? render::RenderRunOptions::Fit::Cloth
                             : render::RenderRunOptions::Fit::Auto;
  opt.params.wireframe = args.has("wire");
  opt.montage = !args.has("no-montage");

  const std::string run_dir = args.positional()[0];
  // Telemetry is read before any image is written, so a malformed file fails early.
  const std::string telemetry = (std::filesystem::path(run_dir) / "telemetry.jsonl").string();
  std::vector<core::json> rows;
  const bool plots = !args.has("no-plots") && std::filesystem::exists(telemetry);
  if (plots) rows = plot::read_telemetry(telemetry);

  // Progress on the error stream: a bar on a terminal, one closing line otherwise.
  std::unique_ptr<ProgressReporter> progress;
  ProgressParams pp;
  pp.unit = "images";
  opt.on_image = [&](int done, int total) {
    if (!progress) progress = std::make_unique<ProgressReporter>(err, total, "render", ProgressMode::Auto, pp);
    progress->update(done);
    if (done == total) progress->finish();
  };
  const render::RenderRunResult r = render::render_run(run_dir, opt);
  out << "rendered " << r.images.size() << " frame" << (r.images.size() == 1 ? "" : "s") << " (size scale "
      << r.colours.size_min << ".." << r.colours.size_max << " m):\n";
  for (const auto& p : r.images) out << "  " << p << "\n";
  if (!r.montage.empty()) out << "montage: " << r.montage << "\n";
  if (plots && !rows.empty()) {
    const std::string dir = (std::filesystem::path(run_dir) / "render").string();
    render::write_png(plot::faces_over_time_plot({{"", rows}}), dir + "/faces.png");
    render::write_png(plot::time_per_frame_plot({{"", rows}}), dir + "/time_per_frame.png");
    out << "plots: " << dir << "/faces.png, " << dir << "/time_per_frame.png\n";
  }
  return 0;
}

}  // namespace loom::experiments
