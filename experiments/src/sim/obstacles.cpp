#include "loom/experiments/sim/obstacles.hpp"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/soup.hpp"
#include "loom/experiments/sim/motion.hpp"
#include "loom/physics/collision/obstacle_surface.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {
// Separation and one-sided contact need an inside: every edge of an obstacle must join exactly
// two faces. Returns what is wrong with the first edge that does not (with OBJ lines), or "".
std::string closed_surface_problem(const core::TriangleSoup& soup) {
  std::map<std::pair<int, int>, std::vector<int>> faces_of;
  std::vector<std::pair<int, int>> order;  // edges in the order the faces name them
  for (int f = 0; f < static_cast<int>(soup.tris.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = soup.tris[f][k], b = soup.tris[f][(k + 1) % 3];
      auto& fs = faces_of[{std::min(a, b), std::max(a, b)}];
      if (fs.empty()) order.emplace_back(std::min(a, b), std::max(a, b));
      fs.push_back(f);
    }
  int boundary = 0, non_manifold = 0;
  std::pair<int, int> first_boundary{-1, -1}, first_non_manifold{-1, -1};
  for (const auto& e : order) {
    const std::size_t n = faces_of[e].size();
    if (n == 1 && boundary++ == 0) first_boundary = e;
    if (n > 2 && non_manifold++ == 0) first_non_manifold = e;
  }
  auto edge = [&](const std::pair<int, int>& e) {
    return "edge " + std::to_string(e.first) + "-" + std::to_string(e.second) + " (" +
           core::vertex_where(soup, e.first) + ", " + core::vertex_where(soup, e.second) + ")";
  };
  auto faces = [&](const std::pair<int, int>& e) {
    std::string s;
    for (int f : faces_of[e]) s += (s.empty() ? "" : ", ") + core::face_where(soup, f);
    return s;
  };
  if (non_manifold)
    return "the obstacle is not a manifold surface: " + edge(first_non_manifold) + " is shared by " +
           std::to_string(faces_of[first_non_manifold].size()) + " faces (" + faces(first_non_manifold) + ")" +
           (non_manifold > 1 ? "; " + std::to_string(non_manifold) + " such edges in all" : std::string());
  if (boundary)
    return "the obstacle is open: " + edge(first_boundary) + " is a boundary edge, used only by " +
           faces(first_boundary) + (boundary > 1 ? " (" + std::to_string(boundary) + " boundary edges in all)" : "") +
           "; obstacles must be closed, outward-facing surfaces (every edge shared by two faces)";
  return "";
}
}  // namespace

Obstacles::Obstacles(const Scene& scene) {
  for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
    const ObstacleSpec& o = scene.obstacles[k];
    core::ObjReadOptions opt;
    opt.material = false;
    opt.dialect = o.obj_dialect;
    core::TriangleSoup soup = core::read_obj_soup(o.mesh, opt);
    core::MatX3 x(static_cast<int>(soup.x.size()), 3);
    for (int i = 0; i < x.rows(); ++i) x.row(i) = apply_transform(o.transform, soup.x[i]).transpose();
    core::MatX3i t(static_cast<int>(soup.tris.size()), 3);
    for (int i = 0; i < t.rows(); ++i) {
      const auto& tr = soup.tris[i];
      if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2])
        throw ConfigError("obstacles[" + std::to_string(k) + "].mesh",
                          o.mesh + ": face " + std::to_string(i) + " repeats a vertex");
      t.row(i) << tr[0], tr[1], tr[2];
    }
    const std::string closed = closed_surface_problem(soup);
    if (!closed.empty()) throw ConfigError("obstacles[" + std::to_string(k) + "].mesh", o.mesh + ": " + closed);
    // One-sided contact (physics/collision/obstacle_surface.hpp): the faces must say where outside is.
    const std::string problem = physics::collision::obstacle_orientation_problem(x, t);
    if (!problem.empty()) throw ConfigError("obstacles[" + std::to_string(k) + "].mesh", o.mesh + ": " + problem);
    placed_.push_back(std::move(x));
    tris_.push_back(std::move(t));
    motions_.push_back(o.motion);
  }
}

core::MatX3 Obstacles::positions(int k, double t) const {
  const core::MatX3& x = placed_[k];
  if (motions_[k].keyframes.empty()) return x;
  Pose p = motion_pose(motions_[k], t);
  core::MatX3 out(x.rows(), 3);
  for (int i = 0; i < x.rows(); ++i) out.row(i) = p.apply(x.row(i).transpose()).transpose();
  return out;
}

core::MatX3 Obstacles::velocities(int k, double t0, double t1) const {
  if (motions_[k].keyframes.empty() || !(t1 > t0)) return core::MatX3::Zero(placed_[k].rows(), 3);
  return (positions(k, t1) - positions(k, t0)) / (t1 - t0);
}

std::string Obstacles::frame_name(int k, int frame) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "obstacle_%d_%05d.obj", k, frame);
  return buf;
}

void Obstacles::write_frame(const std::string& run_dir, int frame, double t) const {
  for (int k = 0; k < size(); ++k) {
    core::MatX3 x = positions(k, t);
    std::ostringstream os;
    os << std::setprecision(17);
    for (int i = 0; i < x.rows(); ++i) os << "v " << x(i, 0) << ' ' << x(i, 1) << ' ' << x(i, 2) << '\n';
    for (int i = 0; i < tris_[k].rows(); ++i)
      os << "f " << tris_[k](i, 0) + 1 << ' ' << tris_[k](i, 1) + 1 << ' ' << tris_[k](i, 2) + 1 << '\n';
    core::write_file_atomic((fs::path(run_dir) / "frames" / frame_name(k, frame)).string(), os.str());
  }
}

}  // namespace loom::experiments
