// The static part of a study: the unit square remeshed to constant anisotropic metrics.
#include "loom/experiments/study/static_remesh_study.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/sheet.hpp"
#include "loom/experiments/plot/plot.hpp"
#include "loom/experiments/render/png.hpp"
#include "loom/experiments/study/key_path.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

// The remesh parameters of a variant: the defaults with the variant's key paths set.
remesh::RemeshParams variant_params(const StaticVariantSpec& v) {
  core::json j = core::params_to_json(remesh::RemeshParams{});
  if (!v.set.is_object()) throw ConfigError("static_remesh.variants." + v.name + ".set", "expected an object of key path -> value");
  for (auto it = v.set.begin(); it != v.set.end(); ++it)
    if (set_by_key_path(j, it.key(), it.value()) == 0)
      throw ConfigError("static_remesh.variants." + v.name + ".set." + it.key(), "matched no remesh parameter");
  remesh::RemeshParams p;
  core::read_params(j, p, "static_remesh.variants." + v.name + ".set");
  return p;
}

// The square's smallest corner angle (degrees) in the constant metric M: its corners measure the
// angle between the axes and its supplement.
double corner_bound_deg(const Eigen::Matrix2d& M) {
  const double c = M(0, 1) / std::sqrt(M(0, 0) * M(1, 1));
  const double a = std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
  return std::min(a, 180 - a);
}

std::string label(double x) {
  std::ostringstream os;
  os << x;
  std::string s = os.str();
  for (char& c : s)
    if (c == '.') c = 'p';
  return s;
}

}  // namespace

void check_static_variants(const StaticRemeshSpec& spec) {
  for (const auto& v : spec.variants) variant_params(v);
}

std::vector<StaticCaseResult> run_static_remesh_study(const StaticRemeshSpec& spec) {
  std::vector<StaticVariantSpec> variants = spec.variants;
  if (variants.empty()) variants.push_back({"default", core::json::object()});
  std::vector<StaticCaseResult> out;
  for (const auto& v : variants) {
    const remesh::RemeshParams params = variant_params(v);
    for (double ratio : spec.ratios)
      for (double angle : spec.angles_deg) {
        StaticCaseResult r;
        r.variant = v.name;
        r.ratio = ratio;
        r.angle_deg = angle;
        const double hy = spec.size / ratio;
        std::ostringstream sz;
        sz << std::setprecision(12) << spec.size << "," << hy << "," << angle;
        r.size_spec = sz.str();
        const remesh::MetricField metric = remesh::anisotropic_metric(spec.size, hy, angle);
        core::SheetSpec sheet;
        sheet.nx = spec.start_nx;
        sheet.ny = spec.start_ny;
        core::ClothMesh mesh = core::build_cloth_mesh(core::make_sheet(sheet));
        const auto t0 = std::chrono::steady_clock::now();
        const remesh::RemeshStats st = remesh::remesh_static(mesh, params, metric);
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const remesh::QualityReport q = remesh::measure_quality(mesh);
        r.faces = static_cast<long>(q.triangles);
        r.metric_p5 = q.metric.min_angle_deg.p5;
        r.metric_min = q.metric.min_angle_deg.min;
        r.metric_min_unforced = q.metric_min_angle_unforced_deg;
        r.corner_bound = corner_bound_deg(metric(Eigen::Vector2d(0.5, 0.5)));
        r.material_aspect_min = q.material.aspect.min;
        r.edge_max = q.edge_size.max;
        r.share_in_half_one = q.edge_size.share_in_half_one;
        r.relocations = st.relocations;
        r.quality_swaps = st.quality_swaps;
        r.metric_angles = remesh::metric_min_angles_deg(mesh);
        out.push_back(std::move(r));
      }
  }
  return out;
}

std::vector<std::string> write_static_remesh_outputs(const StaticRemeshSpec& spec,
                                                     const std::vector<StaticCaseResult>& results,
                                                     const std::string& out_dir) {
  const fs::path dir = fs::path(out_dir) / "static", plots = fs::path(out_dir) / "plots";
  fs::create_directories(dir);
  fs::create_directories(plots);
  std::ostringstream csv, md;
  csv << "variant,ratio,angle_deg,size_spec,faces,metric_min_angle_p5,metric_min_angle_min,metric_min_angle_unforced,"
         "corner_bound_deg,material_aspect_min,edge_max,share_in_half_one,relocations,quality_swaps,seconds\n";
  md << "| variant | ratio | angle | faces | p5 metric min angle | min | min (unforced) | corner bound | "
        "material aspect min | max edge | edges in [0.5, 1] | relocations | swaps |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  csv << std::setprecision(6);
  md << std::fixed;
  for (const auto& r : results) {
    csv << r.variant << "," << r.ratio << "," << r.angle_deg << ",\"" << r.size_spec << "\"," << r.faces << ","
        << r.metric_p5 << "," << r.metric_min << "," << r.metric_min_unforced << "," << r.corner_bound << ","
        << r.material_aspect_min << "," << r.edge_max << "," << r.share_in_half_one << "," << r.relocations << ","
        << r.quality_swaps << "," << r.seconds << "\n";
    md << "| " << r.variant << " | " << std::setprecision(0) << r.ratio << ":1 | " << std::setprecision(1) << r.angle_deg
       << "° | " << r.faces << " | " << r.metric_p5 << "° | " << r.metric_min << "° | " << r.metric_min_unforced
       << "° | " << r.corner_bound << "° | " << std::setprecision(3) << r.material_aspect_min << " | " << r.edge_max
       << " | " << r.share_in_half_one << " | " << r.relocations << " | " << r.quality_swaps << " |\n";
  }
  core::write_file_atomic((dir / "summary.csv").string(), csv.str());
  core::write_file_atomic((dir / "summary.md").string(), md.str());
  std::vector<std::string> written;
  for (double ratio : spec.ratios)
    for (double angle : spec.angles_deg) {
      std::vector<plot::Histogram> hists;
      for (const auto& r : results)
        if (r.ratio == ratio && r.angle_deg == angle) hists.push_back({r.variant, r.metric_angles});
      if (hists.empty()) continue;
      plot::HistogramStyle style;
      style.bins = spec.histogram_bins;
      style.lo = 0.0;
      style.hi = 60.0;
      std::ostringstream title;
      title << "unit square, metric " << ratio << ":1 at " << angle << " deg: metric minimum angle";
      style.title = title.str();
      style.x_label = "triangle minimum angle in the metric (degrees)";
      style.y_label = "% of triangles";
      const std::string path = (plots / ("static_r" + label(ratio) + "_a" + label(angle) + ".png")).string();
      render::write_png(plot::histogram_plot(hists, style), path);
      written.push_back(path);
    }
  return written;
}

}  // namespace loom::experiments
