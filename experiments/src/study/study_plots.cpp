// A study's plots (DIR/plots/): faces over time, time per frame, minimum-angle histograms.
#include "loom/experiments/study/study_plots.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <algorithm>
#include <array>
#include <map>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/plot/telemetry_plots.hpp"
#include "loom/experiments/render/png.hpp"
#include "loom/experiments/render/run_dir.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/remesh/quality.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

template <class P>
double min_angle_of(const P& a, const P& b, const P& c, double area) {
  double angle = 0, aspect = 0;
  remesh::triangle_quality({(b - c).squaredNorm(), (c - a).squaredNorm(), (a - b).squaredNorm()}, area, angle,
                           aspect);
  return angle;
}

// Per scene with distances (DIR/runs/<id>/distance.json): the Hausdorff and mean distance to the
// reference variant against the median wall time per frame, one point per run (the reference at
// 0), so a sweep shows its accuracy / cost trade-off: <scene>_distance_vs_time.png.
void write_distance_plots(const std::vector<StudyRunStatus>& statuses, const fs::path& out_dir, StudyPlotsResult& result) {
  std::vector<std::string> scenes;
  std::map<std::string, std::vector<std::array<double, 3>>> points;  // scene -> (time, hausdorff, mean)
  std::map<std::string, std::string> reference_of;
  std::map<std::string, bool> is_reference;
  for (const auto& st : statuses)
    if (!st.run.distance_reference.empty()) is_reference[st.run.distance_reference] = true;
  for (const auto& st : statuses) {
    const fs::path dir = out_dir / "runs" / st.run.id;
    const std::string scene = fs::path(st.run.scene_file).stem().string();
    const bool ref = is_reference.count(st.run.id) > 0;
    if (st.run.distance_reference.empty() && !ref) continue;
    try {
      const core::json summary = load_run_summary(dir.string());
      if (!summary.contains("s_per_frame_median") || !summary["s_per_frame_median"].is_number()) continue;
      const double t = summary["s_per_frame_median"].get<double>();
      double h = 0, m = 0;
      if (!ref) {
        if (!fs::exists(dir / "distance.json")) continue;
        const core::json d = core::read_json_file((dir / "distance.json").string());
        if (d.value("reference", "") != st.run.distance_reference) continue;
        h = d["distance"]["hausdorff_max"].get<double>(), m = d["distance"]["mean_max"].get<double>();
        const std::string ref_id = d["reference"].get<std::string>();
        reference_of[scene] = ref_id.rfind(scene + "__", 0) == 0 ? ref_id.substr(scene.size() + 2) : ref_id;
      }
      if (!points.count(scene)) scenes.push_back(scene);
      points[scene].push_back({t, h, m});
    } catch (const std::exception& e) {
      result.missing.push_back(st.run.id + ": distance plot: " + e.what());
    }
  }
  for (const auto& scene : scenes) {
    auto& pts = points[scene];
    if (pts.size() < 2 || !reference_of.count(scene)) continue;
    std::sort(pts.begin(), pts.end());
    plot::Series hausdorff{"Hausdorff distance (max over frames)", {}, {}}, mean{"mean distance (max over frames)", {}, {}};
    for (const auto& p : pts)
      hausdorff.x.push_back(p[0]), hausdorff.y.push_back(p[1]), mean.x.push_back(p[0]), mean.y.push_back(p[2]);
    plot::PlotStyle style;
    style.title = scene + ": distance to " + reference_of[scene] + " against time";
    style.x_label = "wall time per frame (s, median)";
    style.y_label = "distance (m)";
    const std::string path = (out_dir / "plots" / (scene + "_distance_vs_time.png")).string();
    try {
      render::write_png(plot::line_plot({hausdorff, mean}, style), path);
      result.written.push_back(path);
    } catch (const Error& e) {
      result.missing.push_back(scene + ": distance plot: " + e.what());
    }
  }
}

}  // namespace

FrameAngles frame_min_angles(const std::string& obj_path) {
  const core::TriangleSoup soup = core::read_obj_soup(obj_path);
  FrameAngles out;
  out.material.reserve(soup.tris.size());
  out.world.reserve(soup.tris.size());
  for (const auto& t : soup.tris) {
    const auto &x0 = soup.x[t[0]], &x1 = soup.x[t[1]], &x2 = soup.x[t[2]];
    out.world.push_back(min_angle_of(x0, x1, x2, 0.5 * (x1 - x0).cross(x2 - x0).norm()));
    if (soup.u.size() == soup.x.size()) {
      const auto &u0 = soup.u[t[0]], &u1 = soup.u[t[1]], &u2 = soup.u[t[2]];
      const Eigen::Vector2d e1 = u1 - u0, e2 = u2 - u0;
      out.material.push_back(min_angle_of(u0, u1, u2, 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x())));
    }
  }
  return out;
}

StudyPlotsResult write_study_plots(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir,
                                   const StudyPlotParams& params) {
  StudyPlotsResult result;
  const fs::path plots = fs::path(out_dir) / "plots";
  fs::create_directories(plots);
  // Scenes in first-seen order (a study's runs are ordered scene by scene).
  std::vector<std::string> scenes;
  std::map<std::string, std::vector<plot::NamedRun>> by_scene;
  for (const auto& st : statuses) {
    const fs::path dir = fs::path(out_dir) / "runs" / st.run.id;
    const std::string scene = fs::path(st.run.scene_file).stem().string();
    if (!by_scene.count(scene)) scenes.push_back(scene);
    auto& runs = by_scene[scene];
    try {
      runs.push_back({st.run.variant, read_telemetry((dir / "telemetry.jsonl").string())});
    } catch (const Error& e) {
      result.missing.push_back(st.run.id + ": " + e.what());
      continue;
    }
    try {
      const std::vector<int> frames = render::list_frames(dir.string());
      const FrameAngles angles = frame_min_angles(render::cloth_frame_path(dir.string(), frames.back()));
      plot::HistogramStyle style;
      style.bins = params.histogram_bins;
      style.lo = 0.0;
      style.hi = params.histogram_max_deg;
      style.title = st.run.id + ": minimum angle, frame " + std::to_string(frames.back());
      style.x_label = "triangle minimum angle (degrees)";
      style.y_label = "% of triangles";
      std::vector<plot::Histogram> hists;
      if (!angles.material.empty()) hists.push_back({"material space", angles.material});
      hists.push_back({"world space", angles.world});
      const std::string path = (plots / ("quality_" + st.run.id + ".png")).string();
      render::write_png(plot::histogram_plot(hists, style), path);
      result.written.push_back(path);
    } catch (const Error& e) {
      result.missing.push_back(st.run.id + ": " + e.what());
    }
  }
  // Wall time per frame against vertices over every run (frames after the first, by vertices).
  std::vector<plot::Series> cost;
  for (const auto& scene : scenes)
    for (const auto& r : by_scene[scene]) {
      std::vector<std::pair<double, double>> pts;
      for (const auto& row : r.rows)
        if (row.value("frame", 0) > 0 && row.contains("vertices") && row.contains("wall_s"))
          pts.emplace_back(row["vertices"].get<double>(), row["wall_s"].get<double>());
      std::sort(pts.begin(), pts.end());
      plot::Series s;
      s.name = scenes.size() > 1 ? scene + " " + r.name : r.name;
      for (const auto& [v, w] : pts) s.x.push_back(v), s.y.push_back(w);
      if (!pts.empty()) cost.push_back(std::move(s));
    }
  if (!cost.empty()) {
    plot::PlotStyle style;
    style.title = "wall time per frame against vertices";
    style.x_label = "vertices";
    style.y_label = "wall time per frame (s)";
    style.line_width = 1.0;
    const std::string path = (plots / "time_vs_vertices.png").string();
    render::write_png(plot::line_plot(cost, style), path);
    result.written.push_back(path);
  }
  for (const auto& scene : scenes) {
    auto& runs = by_scene[scene];
    if (runs.empty()) continue;
    try {
    plot::PlotStyle faces;
    faces.title = scene + ": faces over time";
    const std::string f = (plots / (scene + "_faces.png")).string();
    render::write_png(plot::faces_over_time_plot(runs, faces), f);
    plot::PlotStyle time;
    time.title = scene + ": wall time per frame";
    const std::string t = (plots / (scene + "_time_per_frame.png")).string();
    render::write_png(plot::time_per_frame_plot(runs, time), t);
    result.written.push_back(f);
    result.written.push_back(t);
    } catch (const Error& e) {
      result.missing.push_back(scene + ": " + e.what());
    }
  }
  write_distance_plots(statuses, out_dir, result);
  return result;
}

}  // namespace loom::experiments
