#pragma once
// The 0.4 m sheet hanging from two soft corner handles and pushed by a sphere of radius 0.05 that
// sweeps through it at 1 m/s (5 mm a step, half the repulsion distance), for 8 frames: the
// contact scene of RunAdaptive and of the stretch sweep (push_stretch_slow.cpp).
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace loom::test {

inline std::string push_scene(double size_min, const std::string& improve = "{}") {
  const std::string sphere = source_dir() + "/experiments/scenes/meshes/sphere.obj";
  std::ostringstream s;
  s.precision(17);
  s << R"({
    "cloths": [{"sheet": {"width": 0.4, "height": 0.4, "nx": 2, "ny": 2},
                "transform": {"rotate_axis": [1, 0, 0], "rotate_deg": 90, "translate": [-0.2, 0, -0.2]},
                "remesh": {"sizing": {"size_min": )"
    << size_min << R"(, "size_max": 0.1}, "improve": )" << improve << R"(}}],
    "handles": [{"cloth": 0, "region": {"min": [-0.001, 0.399], "max": [0.001, 0.401]}, "soft": true},
                {"cloth": 0, "region": {"min": [0.399, 0.399], "max": [0.401, 0.401]}, "soft": true}],
    "obstacles": [{"mesh": ")"
    << sphere << R"(", "transform": {"scale": 0.1, "translate": [0, 0.08, 0]},
                   "motion": {"interpolation": "linear",
                              "keyframes": [{"time": 0.0, "translate": [0, 0, 0]}, {"time": 0.4, "translate": [0, -0.4, 0]}]}}],
    "end_frame": 8
  })";
  return s.str();
}

}  // namespace loom::test
