#pragma once
// State shared by the parts of the ARCSim scene translation (experiments/src/arcsim/*).
#include <string>
#include <vector>

#include "arcsim_json.hpp"
#include "loom/experiments/arcsim.hpp"

namespace loom::experiments::arcsim {

// ARCSim 0.2.1's own defaults for keys a scene may leave out (ARCSIM_FORMAT.md §1.3, §6.3).
namespace defaults {
inline constexpr double friction = 0.6;               // cloth-cloth Coulomb μ
inline constexpr double obs_friction = 0.3;           // cloth-obstacle Coulomb μ
inline constexpr double handle_stiffness = 1e3;       // N/m
inline constexpr double collision_stiffness = 1e9;    // N/m³
inline constexpr double repulsion_thickness = 1e-3;   // m
inline constexpr double projection_ratio = 0.1;       // projection_thickness / repulsion_thickness
inline constexpr double edge_flip_threshold = 1e-2;
inline constexpr double wind_density = 1.0;           // kg/m³
}  // namespace defaults

struct Context {
  ArcsimImportOptions options;
  std::string scene_file;
  std::string scene_dir;
  ImportLog log;
  Scene scene;
  std::vector<Motion> motions;  // `motions`, by 0-based index
  bool strain_limiting_disabled = false;
  bool remeshing_disabled = false;
  // Per cloth: the material area per vertex at the finest size (√3/2 size_min², the area a
  // vertex of an equilateral mesh of edge size_min owns), or of the initial mesh when remeshing
  // is off. ARCSim's collision_stiffness (N/m³, per unit contact area) times it is Loom's
  // per-pair repulsion stiffness (N/m).
  std::vector<double> vertex_area;

  // ARCSim opens names relative to its working directory (ARCSIM_FORMAT.md §1.1); Loom then
  // tries the scene file's folder and its parent. Absolute, normalised; rejects a missing file
  // naming every place tried.
  std::string resolve(const std::string& name, const std::string& key_path) const;
  // The motion `index` refers to (-1: none), or a rejection naming the key.
  Motion motion(int index, const std::string& key_path) const;
};

// The parts, in ARCSim's processing order (§1.3); `disable` first, since it decides what the
// cloths need.
void read_disable(Object& top, Context& ctx);
void read_timing(Object& top, Context& ctx);
void read_cloths(Object& top, Context& ctx);
void read_motions(Object& top, Context& ctx);
void read_handles(Object& top, Context& ctx);
void read_obstacles(Object& top, Context& ctx);
void read_environment(Object& top, Context& ctx);  // gravity, wind, friction, disable, magic, morphs

// `transform` objects (§2.1) into Loom's; `rotate` is [angle_deg, ax, ay, az].
Transform read_transform(Object o);

}  // namespace loom::experiments::arcsim
