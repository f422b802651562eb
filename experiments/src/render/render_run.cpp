#include "loom/experiments/render/render_run.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/montage.hpp"
#include "loom/experiments/render/png.hpp"
#include "loom/experiments/render/run_dir.hpp"

namespace fs = std::filesystem;

namespace loom::experiments::render {

namespace {
std::string frame_png(const std::string& dir, int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05d.png", frame);
  return (fs::path(dir) / buf).string();
}
}  // namespace

RenderRunResult render_run(const std::string& run_dir, const RenderRunOptions& opt) {
  const RunIndex index = index_run(run_dir);
  const std::vector<int>& all = index.frames;
  RenderRunResult r;
  if (opt.frames.empty()) {
    r.frames = spread_frames(all, opt.spread_count);
  } else {
    for (int f : opt.frames) {
      if (!std::binary_search(all.begin(), all.end(), f))
        throw Error("frame " + std::to_string(f) + " is not in " + run_dir + "/frames (frames " +
                    std::to_string(all.front()) + ".." + std::to_string(all.back()) + ", " +
                    std::to_string(all.size()) + " files)");
      if (std::find(r.frames.begin(), r.frames.end(), f) == r.frames.end()) r.frames.push_back(f);  // once each
    }
  }
  const int total = static_cast<int>(r.frames.size()) * (opt.montage ? 2 : 1);
  int done = 0;
  auto tick = [&] {
    if (opt.on_image) opt.on_image(++done, total);
  };
  if (opt.on_image) opt.on_image(0, total);
  // Load everything first so a malformed frame fails before any image is written.
  std::vector<FrameGeometry> geometry;
  for (int f : r.frames) geometry.push_back(load_frame(index, f));
  const Bounds cloth_box = run_bounds(index, true);
  Bounds framing = cloth_box;
  if (opt.fit != RenderRunOptions::Fit::Cloth) {
    Bounds all = cloth_box;  // plus every obstacle file (the cloth files are not scanned again)
    for (int f : index.frames)
      for (const auto& path : obstacle_frame_paths(index, f)) all.add(scan_obj_bounds(path));
    const double ratio = (all.hi - all.lo).norm() / std::max((cloth_box.hi - cloth_box.lo).norm(), 1e-300);
    if (opt.fit == RenderRunOptions::Fit::All || ratio <= opt.auto_fit_ratio) framing = all;
  }
  const RunHints hints = read_run_hints(run_dir);

  RenderParams p = opt.params;
  if (hints.gravity && hints.gravity->norm() > 0) p.camera.up = -hints.gravity->normalized();
  if (!opt.view_given && hints.gravity && std::abs(hints.gravity->normalized().y()) > 0.9) {
    // A y-up world: the default view, rotated from z-up to y-up.
    const Eigen::Vector3d v = p.camera.view;
    p.camera.view = Eigen::Vector3d(v.x(), v.z(), -v.y());
  }
  if (opt.size_range) {
    p.colours.size_min = opt.size_range->first, p.colours.size_max = opt.size_range->second;
  } else if (hints.size_min && hints.size_max && *hints.size_min > 0 && *hints.size_max >= *hints.size_min) {
    p.colours.size_min = *hints.size_min, p.colours.size_max = *hints.size_max;
  } else {
    const auto [lo, hi] = material_size_range(geometry);
    if (hi > 0) p.colours.size_min = lo, p.colours.size_max = std::max(hi, lo * 1.0001);
  }
  r.colours = p.colours;

  const fs::path out_dir = fs::path(run_dir) / "render";
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create " + out_dir.string() + ": " + ec.message());

  for (const auto& g : geometry) {
    RenderParams fp = p;
    fp.label = "frame " + std::to_string(g.frame);
    const std::string path = frame_png(out_dir.string(), g.frame);
    write_png(render_frame(g, framing, fp), path);
    r.images.push_back(path);
    tick();
  }
  if (opt.montage) {
    RenderParams tp = p;
    tp.legend = false;
    tp.label.clear();
    tp.width = opt.tile_width > 0 ? opt.tile_width : std::max(64, p.width / 2);
    tp.height = opt.tile_height > 0 ? opt.tile_height : std::max(64, p.height / 2);
    std::vector<Image> tiles;
    std::vector<std::string> labels;
    bool obstacles = false;
    for (const auto& g : geometry) {
      tiles.push_back(render_frame(g, framing, tp));
      tick();
      labels.push_back("frame " + std::to_string(g.frame));
      obstacles = obstacles || !g.obstacles.empty();
    }
    MontageLegend legend;
    legend.width = p.legend_width * std::max(1, tp.height / 900 + 1);
    legend.colours = p.colours;
    legend.obstacles = obstacles;
    legend.obstacle_colour = p.obstacle;
    r.montage = (out_dir / "montage.png").string();
    write_png(make_montage(tiles, labels, legend), r.montage);
  }
  return r;
}

}  // namespace loom::experiments::render
