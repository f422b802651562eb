#include "loom/experiments/plot/telemetry_plots.hpp"

#include <algorithm>
#include <fstream>

#include "loom/core/errors.hpp"

namespace loom::experiments::plot {

namespace {
bool number_at(const core::json& row, const std::string& key, double& out) {
  auto it = row.find(key);
  if (it == row.end() || !it->is_number()) return false;
  out = it->get<double>();
  return true;
}
}  // namespace

Series telemetry_series(const std::vector<core::json>& rows, const std::string& x_key, const std::string& y_key,
                        std::string name) {
  Series s;
  s.name = std::move(name);
  for (const auto& r : rows) {
    double x, y;
    if (number_at(r, x_key, x) && number_at(r, y_key, y)) s.x.push_back(x), s.y.push_back(y);
  }
  return s;
}

Series phase_series(const std::vector<core::json>& rows, const std::string& x_key, const std::string& phase,
                    std::string name) {
  Series s;
  s.name = std::move(name);
  for (const auto& r : rows) {
    double x, y;
    auto ph = r.find("phases");
    if (number_at(r, x_key, x) && ph != r.end() && ph->is_object() && number_at(*ph, phase, y))
      s.x.push_back(x), s.y.push_back(y);
  }
  return s;
}

std::vector<double> telemetry_values(const std::vector<core::json>& rows, const std::string& key_path) {
  std::vector<std::string> keys;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key_path.find('.', start)) != std::string::npos; start = dot + 1)
    keys.push_back(key_path.substr(start, dot - start));
  keys.push_back(key_path.substr(start));
  std::vector<double> out;
  for (const auto& r : rows) {
    const core::json* node = &r;
    for (const auto& k : keys) {
      if (!node->is_object()) {
        node = nullptr;
        break;
      }
      auto it = node->find(k);
      node = it == node->end() ? nullptr : &*it;
      if (!node) break;
    }
    if (node && node->is_number()) out.push_back(node->get<double>());
  }
  return out;
}

std::vector<std::string> phase_names(const std::vector<core::json>& rows) {
  std::vector<std::string> names;
  for (const auto& r : rows) {
    auto ph = r.find("phases");
    if (ph == r.end() || !ph->is_object()) continue;
    for (auto it = ph->begin(); it != ph->end(); ++it)
      if (std::find(names.begin(), names.end(), it.key()) == names.end()) names.push_back(it.key());
  }
  return names;
}

Image faces_over_time_plot(const std::vector<NamedRun>& runs, PlotStyle style) {
  std::vector<Series> series;
  for (const auto& r : runs) series.push_back(telemetry_series(r.rows, "time", "faces", r.name));
  if (style.title.empty()) style.title = "faces over time";
  if (style.x_label.empty()) style.x_label = "simulated time (s)";
  if (style.y_label.empty()) style.y_label = "faces";
  return line_plot(series, style);
}

Image time_per_frame_plot(const std::vector<NamedRun>& runs, PlotStyle style) {
  std::vector<Series> series;
  for (const auto& r : runs) series.push_back(telemetry_series(r.rows, "frame", "wall_s", r.name.empty() ? "total" : r.name));
  if (runs.size() == 1)
    for (const auto& p : phase_names(runs[0].rows)) series.push_back(phase_series(runs[0].rows, "frame", p, p));
  if (style.title.empty()) style.title = "time per frame";
  if (style.x_label.empty()) style.x_label = "frame";
  if (style.y_label.empty()) style.y_label = "wall time (s)";
  return line_plot(series, style);
}

}  // namespace loom::experiments::plot
