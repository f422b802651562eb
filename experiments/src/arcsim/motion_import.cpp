// ARCSim `motions`: keyframe lists, or a motion file (ARCSIM_FORMAT.md §3).
#include <cmath>
#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "import_context.hpp"
#include "loom/core/errors.hpp"
#include "loom/experiments/sim/motion.hpp"

namespace loom::experiments::arcsim {

namespace {
// A quaternion (w, x, y, z) back into axis and angle (degrees), keeping its sign: w < 0 is an
// angle above 180° so that the interpolated channels are exactly ARCSim's.
void set_rotation(Keyframe& k, const Eigen::Vector4d& q_in) {
  const Eigen::Vector4d q = q_in / q_in.norm();
  const double s = q.tail<3>().norm();
  if (s == 0.0 && q[0] > 0) {
    k.rotate_deg = 0.0;
    return;
  }
  k.rotate_deg = 2.0 * std::atan2(s, q[0]) * 180.0 / M_PI;
  k.rotate_axis = s > 0 ? Eigen::Vector3d(q.tail<3>() / s) : Eigen::Vector3d::UnitZ();
}

Keyframe read_keyframe(Object o, Context& ctx) {
  Keyframe k;
  if (!o.has("time")) ctx.log.reject(o.key_path("time"), "missing (required)");
  k.time = o.real("time", 0.0);
  const Transform t = read_transform(o.object("transform"));
  k.translate = t.translate;
  k.rotate_axis = t.rotate_axis;
  k.rotate_deg = t.rotate_deg;
  k.scale = t.scale;
  if (o.has("velocity")) {
    Object v = o.object("velocity");
    k.velocity_given = true;
    k.velocity.translate = v.vector("translate", 3, Eigen::Vector3d::Zero());
    k.velocity.scale = v.real("scale", 1.0);
    if (k.velocity.scale == 1.0) {
      // §3.3: ARCSim reads a scale rate of exactly 1 (also the default) as 0.
      if (v.has("scale")) ctx.log.warn(v.key_path("scale"), "a scale rate of exactly 1 is read as 0 by ARCSim (so here)");
      k.velocity.scale = 0.0;
    }
    const Eigen::VectorXd r = v.vector("rotate", 4, Eigen::Vector4d::Zero());
    if (r[0] != 0.0)
      ctx.log.unsupported(v.key_path("rotate"), "a rotational keyframe velocity (ARCSim 0.2.1 uses it as a unit "
                                                "quaternion derivative)");
    v.finish();
  }
  o.finish();
  return k;
}

void check_keys(const Motion& m, const std::string& path, Context& ctx) {
  for (std::size_t i = 1; i < m.keyframes.size(); ++i) {
    if (!(m.keyframes[i].time > m.keyframes[i - 1].time))
      ctx.log.reject(path + "[" + std::to_string(i) + "].time",
                     "keyframe times must increase strictly (" + number(m.keyframes[i - 1].time) + " then " +
                         number(m.keyframes[i].time) + ")");
    if (keyframe_quaternion(m.keyframes[i]).dot(keyframe_quaternion(m.keyframes[i - 1])) < 0)
      ctx.log.warn(path + "[" + std::to_string(i) + "].transform.rotate",
                   "more than 180° from the previous keyframe in quaternion space: ARCSim interpolates "
                   "through a near-zero quaternion here (so does Loom)");
  }
}

// A `.mot` file (§3.5): "label N", then per body a header, N translations, a header, N
// quaternions (scalar first). Bodies become motions with keyframes at i / fps.
std::vector<Motion> read_mot_file(const std::string& file, double fps, const Transform& tr, Context& ctx) {
  std::ifstream in(file);
  if (!in) throw ParseError(file, 0, "cannot open file");
  std::string line;
  int lineno = 0;
  auto next_nonblank = [&](std::string& out) {
    while (std::getline(in, out)) {
      ++lineno;
      if (out.find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  };
  if (!next_nonblank(line)) throw ParseError(file, lineno, "empty motion file");
  std::istringstream head(line);
  std::string label;
  long n = -1;
  if (!(head >> label >> n) || n < 1) throw ParseError(file, lineno, "expected 'NumFrames: N' with N >= 1");
  auto numbers = [&](int count) {
    std::string l;
    if (!std::getline(in, l)) throw ParseError(file, lineno + 1, "the file ends inside a block");
    ++lineno;
    std::istringstream ss(l);
    std::vector<double> v(count);
    for (double& x : v)
      if (!(ss >> x) || !std::isfinite(x)) throw ParseError(file, lineno, "expected " + std::to_string(count) + " numbers");
    return v;
  };
  std::vector<Motion> out;
  while (next_nonblank(line)) {  // body header
    std::vector<std::vector<double>> pos, rot;
    for (long i = 0; i < n; ++i) pos.push_back(numbers(3));
    if (!next_nonblank(line)) throw ParseError(file, lineno, "missing the orientation block of body " + std::to_string(out.size()));
    for (long i = 0; i < n; ++i) rot.push_back(numbers(4));
    Motion m;
    m.interpolation = Interpolation::CatmullRom;
    Eigen::Vector4d prev = Eigen::Vector4d::Zero();
    const Eigen::Quaterniond R = Eigen::Quaterniond(Eigen::AngleAxisd(
        tr.rotate_deg * M_PI / 180.0, tr.rotate_deg == 0.0 ? Eigen::Vector3d::UnitZ() : tr.rotate_axis.normalized()));
    for (long i = 0; i < n; ++i) {
      Eigen::Vector4d q(rot[i][0], rot[i][1], rot[i][2], rot[i][3]);
      if (q.norm() == 0.0) throw ParseError(file, 0, "body " + std::to_string(out.size()) + " key " + std::to_string(i) + ": zero quaternion");
      if (i > 0 && q.dot(prev) < 0) q = -q;  // sign cleanup, motion files only
      prev = q;
      // The scene transform after the body pose: T_i <- transform o T_i.
      const Eigen::Quaterniond qi(q[0], q[1], q[2], q[3]);
      const Eigen::Quaterniond qc = R * qi;
      Keyframe k;
      k.time = static_cast<double>(i) / fps;
      k.translate = tr.translate + tr.scale * (R * Eigen::Vector3d(pos[i][0], pos[i][1], pos[i][2]));
      k.scale = tr.scale;
      set_rotation(k, Eigen::Vector4d(qc.w(), qc.x(), qc.y(), qc.z()));
      m.keyframes.push_back(k);
    }
    out.push_back(std::move(m));
  }
  if (out.empty()) throw ParseError(file, lineno, "no body in the motion file");
  (void)ctx;
  return out;
}
}  // namespace

void read_motions(Object& top, Context& ctx) {
  if (top.has("motions") && top.raw("motions").is_object()) {
    Object o = top.object("motions");
    const std::string file = ctx.resolve(o.string("motfile"), o.key_path("motfile"));
    if (!o.has("fps")) ctx.log.reject(o.key_path("fps"), "missing (required)");
    const double fps = o.real("fps", 0.0);
    if (!(fps > 0) || !std::isfinite(fps)) ctx.log.reject(o.key_path("fps"), "must be positive, got " + number(fps));
    const Transform tr = read_transform(o.object("transform"));
    o.finish();
    ctx.motions = read_mot_file(file, fps, tr, ctx);
    return;
  }
  for (const auto& [path, e] : top.array("motions")) {
    Motion m;
    m.interpolation = Interpolation::CatmullRom;
    if (!e->is_array() && !e->is_null()) ctx.log.reject(path, "a motion is a list of keyframes, got " + core::json_type_name(*e));
    if (e->is_array())
      for (std::size_t i = 0; i < e->size(); ++i)
        m.keyframes.push_back(read_keyframe(Object((*e)[i], path + "[" + std::to_string(i) + "]", ctx.log), ctx));
    check_keys(m, path, ctx);
    ctx.motions.push_back(std::move(m));
  }
}

}  // namespace loom::experiments::arcsim
