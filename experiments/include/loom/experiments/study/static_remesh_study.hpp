#pragma once
// The static part of a study (`"static_remesh"` in a study file, docs/STUDIES.md): the unit
// square remeshed to constant anisotropic metrics over anisotropy ratios and angles, once per
// remesher variant (for example with and without the quality passes), measured in the metric.
// Runs in-process (each case takes well under a second) and writes DIR/static/summary.csv,
// DIR/static/summary.md and one metric minimum-angle histogram per case (all variants overlaid)
// to DIR/plots/static_r<ratio>_a<angle>.png. CGAL-free header.
#include <iosfwd>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments {

struct StaticVariantSpec {
  std::string name;
  core::json set = core::json::object();  // key path into the remesh parameters -> value
};

struct StaticRemeshSpec {
  std::vector<double> ratios;      // anisotropy hx / hy (1 = isotropic); empty: no static part
  std::vector<double> angles_deg;  // direction of the long axis hx, degrees
  double size = 0.1;               // hx, m (hy = size / ratio)
  int start_nx = 2, start_ny = 2;  // the start mesh: `loom sheet --nx --ny` (unit square)
  std::vector<StaticVariantSpec> variants;  // empty: one variant "default"
  int histogram_bins = 30;         // bins of the histograms over 0 .. 60°
};

template <class V>
void visit(V& v, StaticVariantSpec& s) {
  v.field("name", s.name, "variant name (letters, digits, _ - .)");
  v.field("set", s.set, "object of key path into the remesh parameters (\"improve.smooth_sweeps\") -> value");
  v.check(!s.name.empty() || !V::reading, "name", "a static variant needs a name");
}

template <class V>
void visit(V& v, StaticRemeshSpec& s) {
  v.field("ratios", s.ratios, "anisotropy ratios hx/hy of the constant metrics (>= 1)");
  v.field("angles_deg", s.angles_deg, "directions of the long axis, degrees");
  v.field("size", s.size, core::Range::positive(), "m", "hx, the long size; hy = size / ratio");
  v.field("start_nx", s.start_nx, core::Range::closed(1, 1000), "", "start sheet cells in x");
  v.field("start_ny", s.start_ny, core::Range::closed(1, 1000), "", "start sheet cells in y");
  v.list("variants", s.variants, "remesher variants (default: one, the defaults)");
  v.field("histogram_bins", s.histogram_bins, core::Range::closed(1, 1000), "", "histogram bins over 0..60 degrees");
  for (double r : s.ratios) v.check(r >= 1, "ratios", "an anisotropy ratio must be at least 1 (got " + core::json(r).dump() + ")");
  v.check(s.ratios.empty() || !s.angles_deg.empty() || !V::reading, "angles_deg", "static_remesh needs at least one angle");
}

// One case's result.
struct StaticCaseResult {
  std::string variant;
  double ratio = 1, angle_deg = 0;
  std::string size_spec;            // `loom remesh --size` form: hx,hy,deg
  long faces = 0;
  double metric_p5 = 0, metric_min = 0, metric_min_unforced = 0;  // metric minimum angle, degrees
  double corner_bound = 0;          // the square's smallest corner angle in the metric, degrees
  double material_aspect_min = 0, edge_max = 0, share_in_half_one = 0;
  long relocations = 0, quality_swaps = 0;
  double seconds = 0;               // remesh wall time
  std::vector<double> metric_angles;  // per-triangle metric minimum angle, degrees
};

// Checks that every variant's settings make valid remesh parameters (load_study calls it, so a
// wrong key path is reported with the study file before anything runs); throws ConfigError
// naming static_remesh.variants.<name>.set.<key path>.
void check_static_variants(const StaticRemeshSpec& spec);

// Every case of the static part, variants outer, ratios, then angles; throws ConfigError naming
// the variant and key path for a setting the remesh parameters do not have.
std::vector<StaticCaseResult> run_static_remesh_study(const StaticRemeshSpec& spec);

// DIR/static/summary.csv, DIR/static/summary.md and DIR/plots/static_r<R>_a<A>.png; returns the
// PNG paths written.
std::vector<std::string> write_static_remesh_outputs(const StaticRemeshSpec& spec,
                                                     const std::vector<StaticCaseResult>& results,
                                                     const std::string& out_dir);

}  // namespace loom::experiments
