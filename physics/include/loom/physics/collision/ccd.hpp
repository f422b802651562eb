#pragma once
// Continuous collision detection (METHOD.md §5) for vertex-face and edge-edge pairs on linear
// trajectories, with no false negatives. CGAL-free.
//
// The pair's separation vector F(t, u, v) (vertex minus face point, or point on edge a minus
// point on edge b) is multilinear in the time t and the two contact parameters (u, v), so the
// image of a parameter box lies in the convex hull of the images of its 8 corners. A box is
// discarded only when, in some coordinate (or along the pair's plane normal at t = 0 or t = 1),
// all 8 corner values are certified to have the same strict sign: each sign comes from a
// floating-point evaluation with a rigorous forward error bound, and from exact integer
// arithmetic (GMP; inputs and corners are dyadic) when the bound cannot decide. A box whose
// image is narrower than `tolerance` (or that can no longer be split) is a contact: boxes are
// refined depth first until one is found or all are discarded, so every true contact is
// reported. The boxes starting earlier than that contact are then refined earliest first (at
// most `toi_boxes` of them); the time of impact is the smallest start time left, a lower bound
// of the earliest contact time.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "loom/core/params_io.hpp"

namespace loom::physics::collision {

struct CcdParams {
  double tolerance = 1e-6;   // m: image-box width (each coordinate) reported as contact
  int max_depth = 50;        // bisections per parameter (t, u, v); at most 50 keeps corners exact doubles
  int max_boxes = 1000000;   // boxes examined before giving up with a (conservative) contact
  int toi_boxes = 20000;     // further boxes spent tightening the time of impact of a contact
  double toi_time_bias = 16; // while tightening the time of impact, weight of t when choosing the split
  bool exact_only = false;   // skip the floating-point filter (every sign from GMP); for testing
};

template <class V>
void visit(V& v, CcdParams& p) {
  v.field("tolerance", p.tolerance, core::Range::positive(), "m", "CCD image-box width accepted as contact");
  v.field("max_depth", p.max_depth, core::Range::closed(1, 50), "", "CCD bisections per parameter");
  v.field("max_boxes", p.max_boxes, core::Range::at_least(1), "", "CCD boxes before a conservative contact");
  v.field("toi_boxes", p.toi_boxes, core::Range::at_least(0), "", "CCD boxes spent tightening the time of impact");
  v.field("toi_time_bias", p.toi_time_bias, core::Range::positive(), "", "CCD preference for time splits while tightening the time of impact");
  v.field("exact_only", p.exact_only, "CCD without the floating-point filter (testing)");
}

struct CcdResult {
  bool hit = false;      // the primitives may touch during [0, 1] (certainly, if they do)
  double toi = 1.0;      // lower bound of the earliest contact time when hit (1 when no hit)
  double u = 0.0;        // contact parameters of the earliest contact box found: VF barycentric
  double v = 0.0;        //   weights of f1, f2 (f0 gets 1-u-v); EE: positions along edges a, b
  bool capped = false;   // hit only because max_boxes was reached (still conservative)
  std::int64_t boxes = 0;           // parameter boxes examined
  std::int64_t exact_signs = 0;     // corner signs the filter left to GMP (not those decided exactly in doubles)
};

using Vec3 = Eigen::Vector3d;

// Vertex p against triangle (f0, f1, f2); `*0` at t = 0, `*1` at t = 1, moving linearly.
CcdResult vertex_face_ccd(const Vec3& p0, const Vec3& f00, const Vec3& f10, const Vec3& f20,
                          const Vec3& p1, const Vec3& f01, const Vec3& f11, const Vec3& f21,
                          const CcdParams& params = {});
// Edge (a0, a1) against edge (b0, b1).
CcdResult edge_edge_ccd(const Vec3& a00, const Vec3& a10, const Vec3& b00, const Vec3& b10,
                        const Vec3& a01, const Vec3& a11, const Vec3& b01, const Vec3& b11,
                        const CcdParams& params = {});

// Flat-array forms: x0, x1 are n x 3 positions at the start and end of the step.
CcdResult vertex_face_ccd(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, int vertex,
                          const std::array<int, 3>& face, const CcdParams& params = {});
CcdResult edge_edge_ccd(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1,
                        const std::array<int, 2>& edge_a, const std::array<int, 2>& edge_b,
                        const CcdParams& params = {});

}  // namespace loom::physics::collision
