#pragma once
// ARCSim 0.2.1 scene files (../shared/design/ARCSIM_FORMAT.md; docs/SCENES.md "For ARCSim
// users"): recognised by their keys, translated into a Loom Scene. Every ARCSim key is mapped,
// refused with the feature it needs ("plasticity (yield_curv) is not supported yet"), or, when
// ARCSim itself ignores it, reported as a warning. CGAL-free header.
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/experiments/scene.hpp"

namespace loom::experiments {

enum class SceneFormat { Auto, Loom, Arcsim };

struct ArcsimImportOptions {
  // Skip unsupported features instead of refusing the scene; they are listed in `ignored`.
  bool ignore_unsupported = false;
  // The folder ARCSim would resolve relative file names against (its working directory; the
  // process's own when empty). Names that do not exist there are tried against the scene file's
  // folder, then against that folder's parent (the ARCSim root when the scene is in conf/).
  std::string working_dir;
  // Frames to run when the scene has no end (ARCSim runs such scenes until stopped); < 0: the
  // scene must give end_time, end_frame or duration.
  int frames_if_endless = -1;
  // ARCSim's magic.collision_stiffness (N/m³, per unit contact area) converted to Loom's per-pair
  // repulsion stiffness k = collision_stiffness · A_ref / 2 (docs/SCENES.md) replaces Loom's
  // default k. Off by default: at ARCSim's default (1e9) that is 1e5-1e6 N/m at cloth sizes, and
  // Loom's contact step is robust only up to about 1e3 N/m (its own default), so the import keeps
  // Loom's k and reports the converted value as a warning.
  bool apply_collision_stiffness = false;
};

struct ArcsimImport {
  Scene scene;
  std::vector<std::string> warnings;  // ARCSim accepts these, but they are probably not meant
  std::vector<std::string> ignored;   // unsupported features skipped (ignore_unsupported)
  // {"format": "arcsim", "file": ..., "warnings": [...], "ignored": [...]} for config.json.
  core::json notes() const;
};

// True when the JSON looks like an ARCSim scene: keys only ARCSim has (cloths[].materials,
// cloths[].remeshing, motions, magic, disable, obs_friction, end_time, timestep, duration,
// handles[].nodes, an obstacle pattern string), and none only Loom has.
bool looks_like_arcsim(const core::json& j);

// Reads the scene file (JSON with // and /* */ comments), then translates it. Throws
// ParseError (syntax, with line) or ConfigError (file: key path: what).
ArcsimImport import_arcsim_scene(const std::string& path, const ArcsimImportOptions& opt = {});

// Reads a scene in either format (Auto: ARCSim if the file only parses as JSON with comments or
// looks_like_arcsim). `import` receives the ARCSim notes when the file was an ARCSim scene.
Scene load_any_scene(const std::string& path, SceneFormat format, const ArcsimImportOptions& opt,
                     ArcsimImport* import_out, bool* was_arcsim);

}  // namespace loom::experiments
