// Fuzzing the operations layer against the invariant checker (what is checked: fuzz.hpp).
#include "loom/remesh/fuzz.hpp"

#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/operations.hpp"
#include "eigen_points.hpp"

namespace loom::remesh {

using core::ClothMesh;
using core::EdgeId;
using core::FaceId;
using core::HalfedgeId;
using core::Mesh;
using core::Violation;
using core::VertexId;

std::vector<std::string> fuzz_mesh_names() { return {"sheet", "hole", "holes", "two-components", "seamed"}; }

namespace {

// The smallest n x n refinement of the unit sheet `s` (with its holes) with >= min_faces faces.
core::TriangleSoup sheet_with_at_least(core::SheetSpec s, long min_faces) {
  int n = std::max(2, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(min_faces) / 2.0))));
  for (;; ++n) {
    s.nx = s.ny = n;
    core::TriangleSoup soup = core::make_sheet(s);
    if (static_cast<long>(soup.tris.size()) >= min_faces) {
      soup.source = std::to_string(n) + "x" + std::to_string(n) + " sheet";
      return soup;
    }
  }
}

// A tube of two panels sewn along both long sides (seams: core::ClothMesh), with at least
// min_faces faces: each panel an n x 2n grid of the material rectangle [0, 0.5] x [0, 1]
// (panel B shifted by 0.75 in u), bent around a cylinder of circumference 1, A the front half
// and B the back half. A's right side is sewn to B's left side and B's right side to A's left
// side; both panels are counter-clockwise in u and face outwards.
core::TriangleSoup seamed_tube(long min_faces) {
  int n = 2;
  while (2L * 2 * n * (2 * n) < min_faces) ++n;
  const int nu = n, nv = 2 * n, cols = nu + 1;
  core::TriangleSoup s;
  const double radius = 1.0 / (2 * M_PI), width = 0.5, height = 1.0, shift = 0.75;
  auto world = [&](double angle, double z) {
    return Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), z);
  };
  for (int panel = 0; panel < 2; ++panel)
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        const int index = static_cast<int>(s.x.size());
        const double z = height * j / nv;
        s.u.emplace_back(panel * shift + width * i / nu, z);
        s.node.push_back(index);
        if (panel == 0) {
          s.x.push_back(world(M_PI * i / nu, z));
        } else if (i == 0) {  // sewn to A's right side: the same world point, bit for bit
          s.node.back() = j * cols + nu;
          s.x.push_back(s.x[s.node.back()]);
        } else if (i == nu) {  // sewn to A's left side
          s.node.back() = j * cols;
          s.x.push_back(s.x[s.node.back()]);
        } else {
          s.x.push_back(world(M_PI + M_PI * i / nu, z));
        }
      }
  for (int panel = 0; panel < 2; ++panel) {
    const int o = panel * cols * (nv + 1);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const int a = o + j * cols + i, b = a + 1, c = a + cols, d = c + 1;
        s.tris.push_back({a, b, d});
        s.tris.push_back({a, d, c});
      }
  }
  s.source = "tube of two " + std::to_string(nu) + "x" + std::to_string(nv) + " panels sewn along both sides";
  return s;
}

}  // namespace

core::TriangleSoup fuzz_mesh(const std::string& name, long min_faces) {
  if (min_faces < 1) throw Error("fuzz: the face count must be positive (got " + std::to_string(min_faces) + ")");
  core::SheetSpec s;
  if (name == "sheet") return sheet_with_at_least(s, min_faces);
  if (name == "hole") {
    s.holes.push_back({Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(0.6, 0.6)});
    return sheet_with_at_least(s, min_faces);
  }
  if (name == "holes") {
    s.holes.push_back({Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(0.4, 0.4)});
    s.holes.push_back({Eigen::Vector2d(0.6, 0.5), Eigen::Vector2d(0.9, 0.9)});
    return sheet_with_at_least(s, min_faces);
  }
  if (name == "seamed") return seamed_tube(min_faces);
  if (name == "two-components") {
    const long half = (min_faces + 1) / 2;
    core::TriangleSoup a = sheet_with_at_least(s, half), b = a;
    const int offset = static_cast<int>(a.x.size());
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      a.x.push_back(b.x[i] + Eigen::Vector3d(2, 0, 0));
      a.u.push_back(b.u[i] + Eigen::Vector2d(2, 0));
    }
    for (auto t : b.tris) a.tris.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    a.source = "two " + b.source + "s";
    return a;
  }
  std::string known;
  for (const auto& n : fuzz_mesh_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("fuzz: unknown mesh '" + name + "' (known: " + known + ", or an OBJ file)");
}

namespace {

// A fan longer than this many halfedges is reported as broken (a circulation that never closes).
constexpr int kFanGuard = 10000;

std::uint64_t bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

bool finite(double a, double b, double c) { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Eigen::Vector2d ab = b - a;
  double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

template <class T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// ------------------------------------------------------------------ the unchanged check

// What one recorded value is: the element kind and the field, for the message.
enum class Field : std::uint8_t {
  LiveVertices, LiveEdges, LiveFaces, AllocatedVertices, AllocatedEdges, AllocatedFaces,
  RemovedVertices, RemovedEdges, RemovedFaces, Garbage,
  VRemoved, VHalfedge, Xx, Xy, Xz, Ux, Uy, X0x, X0y, X0z, Vx, Vy, Vz, Pinned, Preserved,
  S00, S01, S10, S11, Node,
  HRemoved, HNext, HPrev, HTarget, HFace, HSeam,
  FRemoved, FHalfedge, FS00, FS01, FS10, FS11,
};

const char* field_name(Field f) {
  static const char* names[] = {
      "live vertices", "live edges", "live faces", "allocated vertices", "allocated edges", "allocated faces",
      "removed vertices", "removed edges", "removed faces", "garbage flag",
      "removed flag", "halfedge", "x.x", "x.y", "x.z", "u.x", "u.y", "x0.x", "x0.y", "x0.z",
      "velocity.x", "velocity.y", "velocity.z", "pinned", "preserved",
      "sizing(0,0)", "sizing(0,1)", "sizing(1,0)", "sizing(1,1)", "node",
      "removed flag", "next", "prev", "target", "face", "seam",
      "removed flag", "halfedge", "face sizing(0,0)", "face sizing(0,1)", "face sizing(1,0)", "face sizing(1,1)",
  };
  return names[static_cast<int>(f)];
}

const char* element_name(Field f) {
  if (f < Field::VRemoved) return "mesh";
  if (f < Field::HRemoved) return "vertex";
  if (f < Field::FRemoved) return "halfedge";
  return "face";
}

struct Entry {
  std::uint64_t value;
  std::uint32_t element;
  Field field;
};

// The elements an operation on one edge reads or may write: both endpoints, their one-rings,
// every halfedge around those vertices (and its opposite) and every face around them with its
// halfedges.
struct Region {
  std::vector<VertexId> vs;
  std::vector<HalfedgeId> hs;
  std::vector<FaceId> fs;
};

void collect_region(const Mesh& m, EdgeId e, Region& r) {
  r.vs.clear(), r.hs.clear(), r.fs.clear();
  const HalfedgeId h = m.halfedge(e);
  for (VertexId v : {m.source(h), m.target(h)}) {
    r.vs.push_back(v);
    if (!m.is_isolated(v))
      for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) r.vs.push_back(m.source(g));
  }
  sort_unique(r.vs);
  for (VertexId v : r.vs) {
    if (m.is_isolated(v)) continue;
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
      r.hs.push_back(g);
      r.hs.push_back(m.opposite(g));
      if (m.is_border(g)) continue;
      r.fs.push_back(m.face(g));
      r.hs.push_back(m.next(g));
      r.hs.push_back(m.prev(g));
    }
  }
  sort_unique(r.hs);
  sort_unique(r.fs);
}

void record_counts(const Mesh& m, std::vector<Entry>& out) {
  out.clear();
  auto put = [&](std::uint64_t v, Field f) { out.push_back({v, 0, f}); };
  put(m.number_of_vertices(), Field::LiveVertices);
  put(m.number_of_edges(), Field::LiveEdges);
  put(m.number_of_faces(), Field::LiveFaces);
  put(m.num_vertices(), Field::AllocatedVertices);
  put(m.num_edges(), Field::AllocatedEdges);
  put(m.num_faces(), Field::AllocatedFaces);
  put(m.number_of_removed_vertices(), Field::RemovedVertices);
  put(m.number_of_removed_edges(), Field::RemovedEdges);
  put(m.number_of_removed_faces(), Field::RemovedFaces);
  put(m.has_garbage(), Field::Garbage);
}

std::uint64_t index_bits(std::uint32_t i) { return i; }

// Every value of the region's elements, bit for bit, in a fixed order.
void record_region(const ClothMesh& cm, const Region& r, std::vector<Entry>& out) {
  const Mesh& m = cm.mesh();
  for (VertexId v : r.vs) {
    const std::uint32_t id = v.idx();
    auto put = [&](std::uint64_t value, Field f) { out.push_back({value, id, f}); };
    put(m.is_removed(v), Field::VRemoved);
    put(index_bits(m.halfedge(v).idx()), Field::VHalfedge);
    const auto &x = cm.x(v), &x0 = cm.x0(v);
    const auto& u = cm.u(v);
    const auto& vel = cm.velocity(v);
    put(bits(x.x()), Field::Xx), put(bits(x.y()), Field::Xy), put(bits(x.z()), Field::Xz);
    put(bits(u.x()), Field::Ux), put(bits(u.y()), Field::Uy);
    put(bits(x0.x()), Field::X0x), put(bits(x0.y()), Field::X0y), put(bits(x0.z()), Field::X0z);
    put(bits(vel.x()), Field::Vx), put(bits(vel.y()), Field::Vy), put(bits(vel.z()), Field::Vz);
    put(cm.pinned(v), Field::Pinned), put(cm.preserved(v), Field::Preserved);
    const auto& s = cm.sizing(v);
    put(bits(s(0, 0)), Field::S00), put(bits(s(0, 1)), Field::S01), put(bits(s(1, 0)), Field::S10),
        put(bits(s(1, 1)), Field::S11);
    put(static_cast<std::uint64_t>(static_cast<std::int64_t>(cm.node(v))), Field::Node);
  }
  for (HalfedgeId h : r.hs) {
    const std::uint32_t id = h.idx();
    auto put = [&](std::uint64_t value, Field f) { out.push_back({value, id, f}); };
    put(m.is_removed(h), Field::HRemoved);
    put(index_bits(m.next(h).idx()), Field::HNext);
    put(index_bits(m.prev(h).idx()), Field::HPrev);
    put(index_bits(m.target(h).idx()), Field::HTarget);
    put(index_bits(m.face(h).idx()), Field::HFace);
    put(cm.seam(h), Field::HSeam);
  }
  for (FaceId f : r.fs) {
    const std::uint32_t id = f.idx();
    auto put = [&](std::uint64_t value, Field fl) { out.push_back({value, id, fl}); };
    put(m.is_removed(f), Field::FRemoved);
    put(index_bits(m.halfedge(f).idx()), Field::FHalfedge);
    const auto& s = cm.face_sizing(f);
    put(bits(s(0, 0)), Field::FS00), put(bits(s(0, 1)), Field::FS01), put(bits(s(1, 0)), Field::FS10),
        put(bits(s(1, 1)), Field::FS11);
  }
}

// Appends one violation per changed value (at most `max_reported`, then a count).
void compare_records(const std::vector<Entry>& before, const std::vector<Entry>& after, std::vector<Violation>& out) {
  constexpr std::size_t max_reported = 8;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < before.size() && i < after.size(); ++i) {
    if (before[i].value == after[i].value) continue;
    if (++changed > max_reported) continue;
    const Entry& b = before[i];
    std::string where = element_name(b.field);
    if (b.field >= Field::VRemoved) where += " " + std::to_string(b.element);
    out.push_back({"refused_operation_changed_mesh", where,
                   std::string(field_name(b.field)) + " changed (bits " + std::to_string(b.value) + " -> " +
                       std::to_string(after[i].value) + ")"});
  }
  if (changed > max_reported)
    out.push_back({"refused_operation_changed_mesh", "mesh",
                   std::to_string(changed - max_reported) + " more values changed"});
}

// ------------------------------------------------------------------ the touched-star check

class LocalChecker {
 public:
  LocalChecker(const ClothMesh& cm, const core::InvariantReference& ref) : cm_(cm), m_(cm.mesh()), ref_(ref) {}

  // Checks `centres` and their one-rings (see fuzz.hpp); appends violations to `out`.
  void check(const std::vector<VertexId>& centres, std::vector<Violation>& out) {
    const long euler = static_cast<long>(m_.number_of_vertices()) - static_cast<long>(m_.number_of_edges()) +
                       static_cast<long>(m_.number_of_faces());
    if (euler != ref_.euler_characteristic)
      out.push_back({"euler_characteristic", "mesh",
                     std::to_string(euler) + " (reference " + std::to_string(ref_.euler_characteristic) + ")"});
    region_.clear();
    for (VertexId c : centres) {
      if (!valid(c)) {
        out.push_back({"invalid_halfedge", vid(c), "the operation's vertex does not exist"});
        continue;
      }
      region_.push_back(c);
      std::vector<HalfedgeId> fan;
      if (!fan_of(c, fan, out)) continue;
      for (HalfedgeId h : fan) region_.push_back(m_.source(h));
    }
    sort_unique(region_);
    fan_halfedges_.clear();
    faces_.clear();
    for (VertexId v : region_) check_vertex(v, out);
    if (!out.empty()) return;
    // One fan per vertex: every halfedge of a visited face that ends at a region vertex lies
    // in that vertex's fan (a second fan touching this star would break this).
    sort_unique(fan_halfedges_);
    sort_unique(faces_);
    for (FaceId f : faces_) {
      HalfedgeId h = m_.halfedge(f);
      for (int k = 0; k < 3; ++k, h = m_.next(h)) {
        VertexId t = m_.target(h);
        if (std::binary_search(region_.begin(), region_.end(), t) &&
            !std::binary_search(fan_halfedges_.begin(), fan_halfedges_.end(), h))
          out.push_back({"non_manifold_vertex", vid(t),
                         "halfedge " + std::to_string(h.idx()) + " of face " + std::to_string(f.idx()) +
                             " ends at it outside its fan"});
      }
    }
    if (cm_.has_seams()) check_seams(out);
  }

 private:
  static std::string vid(VertexId v) { return "vertex " + std::to_string(v.idx()); }

  // Seams around the region: a node's vertices at one world point, and every sewn halfedge of
  // the region with exactly one partner (core::check_invariants checks the whole mesh).
  void check_seams(std::vector<Violation>& out) const {
    for (VertexId v : region_) {
      const int node = cm_.node(v);
      if (node < 0) continue;
      const auto& members = cm_.node_vertices(node);
      if (members.size() < 2) out.push_back({"seam_vertex", vid(v), "alone on node " + std::to_string(node)});
      for (VertexId w : members)
        if (cm_.x(w) != cm_.x(v)) out.push_back({"seam_open", vid(v), "node " + std::to_string(node) + " has " + vid(w) + " elsewhere"});
      for (HalfedgeId h : CGAL::halfedges_around_source(v, m_)) {
        if (!cm_.seam(h)) continue;
        const auto back = cm_.sewn_halfedges(cm_.node(m_.target(h)), node, h);
        if (back.size() != 1 || m_.is_border(h) || !m_.is_border(m_.opposite(h)))
          out.push_back({"seam_partner", "halfedge " + std::to_string(h.idx()),
                         std::to_string(back.size()) + " sewn partners (one expected)"});
      }
    }
  }

  bool valid(VertexId v) const { return v != Mesh::null_vertex() && m_.has_valid_index(v) && !m_.is_removed(v); }
  bool valid(HalfedgeId h) const { return h != Mesh::null_halfedge() && m_.has_valid_index(h) && !m_.is_removed(h); }
  bool valid(FaceId f) const { return f != Mesh::null_face() && m_.has_valid_index(f) && !m_.is_removed(f); }

  // The halfedges into v, walked from halfedge(v); false (with a violation) when the walk is
  // broken.
  bool fan_of(VertexId v, std::vector<HalfedgeId>& fan, std::vector<Violation>& out) const {
    if (m_.is_isolated(v)) {
      out.push_back({"isolated_vertex", vid(v), "belongs to no face"});
      return false;
    }
    HalfedgeId h0 = m_.halfedge(v), h = h0;
    if (!valid(h) || m_.target(h) != v) {
      out.push_back({"invalid_halfedge", vid(v), "its halfedge does not point to it"});
      return false;
    }
    do {
      fan.push_back(h);
      HalfedgeId n = m_.next(h);
      if (!valid(n) || !valid(m_.opposite(n)) || m_.target(m_.opposite(n)) != v) {
        out.push_back({"invalid_halfedge", vid(v), "its fan is broken at halfedge " + std::to_string(h.idx())});
        return false;
      }
      h = m_.opposite(n);
    } while (h != h0 && static_cast<int>(fan.size()) <= kFanGuard);
    if (h != h0) {
      out.push_back({"non_manifold_vertex", vid(v), "its fan never closes"});
      return false;
    }
    return true;
  }

  void check_vertex(VertexId v, std::vector<Violation>& out) {
    if (!valid(v)) {
      out.push_back({"invalid_halfedge", vid(v), "a ring vertex does not exist"});
      return;
    }
    const auto &x = cm_.x(v), &x0 = cm_.x0(v);
    const auto& vel = cm_.velocity(v);
    if (!finite(x.x(), x.y(), x.z()) || !finite(x0.x(), x0.y(), x0.z()) || !finite(vel.x(), vel.y(), vel.z()) ||
        !std::isfinite(cm_.u(v).x()) || !std::isfinite(cm_.u(v).y()))
      out.push_back({"non_finite_value", vid(v), "x, u, x0 or velocity is NaN or infinite"});
    std::vector<HalfedgeId> fan;
    if (!fan_of(v, fan, out)) return;
    int borders = 0;
    std::vector<std::uint32_t> sources;
    for (HalfedgeId h : fan) {
      fan_halfedges_.push_back(h);
      const HalfedgeId n = m_.next(h), p = m_.prev(h);
      if (!valid(p) || m_.prev(n) != h || m_.next(p) != h) {
        out.push_back({"invalid_halfedge", "halfedge " + std::to_string(h.idx()), "next and prev disagree"});
        continue;
      }
      if (m_.target(p) != m_.target(m_.opposite(h)))
        out.push_back({"inconsistent_orientation", "halfedge " + std::to_string(h.idx()),
                       "face cycle does not chain head to tail"});
      sources.push_back(m_.source(h).idx());
      if (m_.is_border(h)) {
        ++borders;
        continue;
      }
      const FaceId f = m_.face(h);
      if (!valid(f) || m_.face(n) != f || m_.face(p) != f || !valid(m_.halfedge(f)) || m_.face(m_.halfedge(f)) != f) {
        out.push_back({"invalid_halfedge", "halfedge " + std::to_string(h.idx()), "its face pointers disagree"});
        continue;
      }
      if (m_.next(n) != p) {
        out.push_back({"non_triangle_face", "face " + std::to_string(f.idx()), "is not a triangle"});
        continue;
      }
      faces_.push_back(f);
      const auto o = CGAL::orientation(cm_.u(v), cm_.u(m_.target(n)), cm_.u(m_.target(m_.next(n))));
      if (o == CGAL::NEGATIVE)
        out.push_back({"inverted_material_triangle", "face " + std::to_string(f.idx()), "clockwise in u"});
      else if (o == CGAL::COLLINEAR)
        out.push_back({"degenerate_material_triangle", "face " + std::to_string(f.idx()), "zero area in u"});
    }
    if (borders > 1)
      out.push_back({"non_manifold_vertex", vid(v), std::to_string(borders) + " border crossings"});
    std::sort(sources.begin(), sources.end());
    for (std::size_t i = 1; i < sources.size(); ++i)
      if (sources[i] == sources[i - 1])
        out.push_back({"duplicate_edge", "edge " + std::to_string(sources[i]) + "-" + std::to_string(v.idx()),
                       "two edges join the same pair of vertices"});
    if (borders == 0) return;
    if (!m_.is_border(m_.halfedge(v)))
      out.push_back({"invalid_halfedge", vid(v), "a boundary vertex's halfedge is not its incoming border halfedge"});
    const double tol = ref_.boundary_rel_tolerance * ref_.bbox_diagonal;
    const Eigen::Vector2d p = ev(cm_.u(v));
    double best = INFINITY;
    for (const auto& s : ref_.boundary_segments) {
      best = std::min(best, point_segment_distance(p, s[0], s[1]));
      if (best <= tol) break;
    }
    if (best > tol)
      out.push_back({"boundary_moved", vid(v), "boundary vertex lies " + num(best) + " m off the reference boundary"});
  }

  const ClothMesh& cm_;
  const Mesh& m_;
  const core::InvariantReference& ref_;
  std::vector<VertexId> region_;
  std::vector<HalfedgeId> fan_halfedges_;
  std::vector<FaceId> faces_;
};

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("fuzz: " + what);
}

void validate(const FuzzOptions& o) {
  require(o.ops >= 0, "ops must be non-negative (got " + std::to_string(o.ops) + ")");
  require(o.target_faces >= 0, "target_faces must be non-negative (got " + std::to_string(o.target_faces) + ")");
  require(o.band >= 0 && o.band < 1, "band must lie in [0, 1) (got " + num(o.band) + ")");
  require(o.aspect_min >= 0 && o.aspect_min <= 1, "aspect_min must lie in [0, 1] (got " + num(o.aspect_min) + ")");
  require(std::isfinite(o.metric_size) && o.metric_size > 0, "metric_size must be positive (got " + num(o.metric_size) + ")");
  require(std::isfinite(o.metric_anisotropy) && o.metric_anisotropy >= 1,
          "metric_anisotropy must be >= 1 (got " + num(o.metric_anisotropy) + ")");
  require(std::isfinite(o.metric_angle_deg), "metric_angle_deg must be finite");
  require(o.candidates >= 1, "candidates must be >= 1 (got " + std::to_string(o.candidates) + ")");
  for (auto [name, v] : {std::pair<const char*, double>{"flip_share", o.flip_share},
                         {"relocate_share", o.relocate_share}, {"counter_share", o.counter_share},
                         {"wild_share", o.wild_share}})
    require(v >= 0 && v <= 1, std::string(name) + " must lie in [0, 1] (got " + num(v) + ")");
  require(o.full_check_every >= 0, "full_check_every must be non-negative (got " + std::to_string(o.full_check_every) + ")");
}

}  // namespace

FuzzResult run_fuzz(ClothMesh& cm, const FuzzOptions& opt) {
  validate(opt);
  Mesh& m = cm.mesh();
  FuzzResult r;
  const core::InvariantReference ref = core::make_reference(cm);
  r.before = core::check_invariants(cm, &ref);
  r.after = r.before;
  r.full_checks = 1;
  r.faces_initial = r.faces_min = r.faces_max = r.faces_final = static_cast<long>(cm.num_faces());
  r.target_faces = opt.target_faces > 0 ? opt.target_faces
                                         : std::lround(static_cast<double>(r.faces_initial) / (1 - opt.band));
  if (!r.before.ok()) {
    r.ok = false;
    r.op = "initial mesh";
    r.violations = r.before.violations;
    return r;
  }
  if (m.number_of_edges() == 0) return r;

  // The metric, scaled to the mesh: principal sizes from the mean material edge length.
  double length = 0;
  for (EdgeId e : m.edges()) length += (ev(cm.u(m.vertex(e, 0))) - ev(cm.u(m.vertex(e, 1)))).norm();
  length /= static_cast<double>(m.number_of_edges());
  const double hx = opt.metric_size * length, hy = hx / opt.metric_anisotropy;
  const double a = opt.metric_angle_deg * M_PI / 180.0;
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const core::SizingTensor metric = R * Eigen::Vector2d(1 / (hx * hx), 1 / (hy * hy)).asDiagonal() * R.transpose();
  for (VertexId v : m.vertices()) cm.sizing(v) = metric;

  RemeshParams params;
  params.sizing.aspect_min = opt.aspect_min;
  // Fuzzing exercises topology: every operation legal in material space, whatever the world
  // shape of an OBJ's mesh (the world-deviation and strain refusals only refuse, they never
  // change a mesh; relocation keeps its world-deviation bound, as it always had).
  params.flip_max_world_deviation = std::numeric_limits<double>::infinity();
  params.collapse_max_world_deviation = std::numeric_limits<double>::infinity();
  params.improve.max_strain_change = std::numeric_limits<double>::infinity();
  MeshOperations ops(cm, params);
  LocalChecker local(cm, ref);
  // Reference corners, for the collapse check: a collapse must not remove one.
  std::set<std::pair<double, double>> corners;
  for (const auto& c : ref.boundary_corners) corners.insert({c.x(), c.y()});
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 1);
  auto random_edge = [&]() {
    std::uniform_int_distribution<std::size_t> pick(0, m.num_edges() - 1);
    EdgeId e;
    do e = EdgeId(static_cast<Mesh::size_type>(pick(rng)));
    while (m.is_removed(e));
    return e;
  };
  auto boundary = [&](VertexId v) { return m.is_border(v, true); };
  // Guided choices among `candidates` random edges.
  auto longest_edge = [&]() {
    EdgeId best = random_edge();
    double size = ops.edge_size(m.halfedge(best));
    for (int c = 1; c < opt.candidates; ++c) {
      EdgeId e = random_edge();
      double s = ops.edge_size(m.halfedge(e));
      if (s > size) best = e, size = s;
    }
    return best;
  };
  // Collapse direction: an interior vertex goes into a boundary one; an interior edge between
  // two boundary vertices is not a candidate (it is always refused) unless nothing else came up.
  auto collapse_halfedge = [&](EdgeId e, bool& admissible) {
    const int side = coin(rng);
    const HalfedgeId h = m.halfedge(e);
    admissible = true;
    if (m.is_border(e)) return m.halfedge(e, side);
    const bool bs = boundary(m.source(h)), bt = boundary(m.target(h));
    if (bs && bt) admissible = false;
    if (bs != bt) return bs ? m.opposite(h) : h;
    return m.halfedge(e, side);
  };
  auto shortest_halfedge = [&]() {
    HalfedgeId best;
    double size = INFINITY;
    bool found = false;
    for (int c = 0; c < opt.candidates; ++c) {
      EdgeId e = random_edge();
      bool admissible;
      HalfedgeId h = collapse_halfedge(e, admissible);
      double s = ops.edge_size(h);
      if (c == 0 || (admissible && (!found || s < size))) best = h, size = s, found = admissible;
    }
    return best;
  };
  // How convex the quad of interior edge e is: the smaller signed area of the two triangles the
  // flip would make, over the squared new diagonal (floating point; only ranks candidates).
  auto flip_room = [&](EdgeId e) {
    const HalfedgeId h = m.halfedge(e);
    const Eigen::Vector2d ui = ev(cm.u(m.source(h))), uj = ev(cm.u(m.target(h))),
                          uk = ev(cm.u(m.target(m.next(h)))), ul = ev(cm.u(m.target(m.next(m.opposite(h)))));
    auto cross = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
    const double d2 = (ul - uk).squaredNorm();
    return d2 > 0 ? std::min(cross(ul - uk, uj - uk), cross(uk - ul, ui - ul)) / d2 : -INFINITY;
  };
  // The first candidate failing the anisotropic Delaunay test, else the interior candidate whose
  // quad is the most convex.
  auto flip_edge = [&]() {
    EdgeId best = random_edge();
    double room = m.is_border(best) ? -INFINITY : flip_room(best);
    if (ops.should_flip(best)) return best;
    for (int c = 1; c < opt.candidates; ++c) {
      EdgeId e = random_edge();
      if (ops.should_flip(e)) return e;
      if (m.is_border(e)) continue;
      const double r = flip_room(e);
      if (r > room) best = e, room = r;
    }
    return best;
  };

  // Face-count limits. An operation changes the count by at most 2 (a split adds 2, or 1 on the
  // boundary; a collapse removes as many), so switching phase, and turning a split or collapse
  // into the other, 2 faces before a limit keeps the count within [shrink_to, grow_to].
  const double grow_to = (1 + opt.band) * static_cast<double>(r.target_faces);
  const double shrink_to = (1 - opt.band) * static_cast<double>(r.target_faces);
  constexpr double max_face_change = 2;
  bool growing = true;
  r.phases = 1;
  Region region;
  std::vector<Entry> counts_before, counts_after, values_before, values_after;
  std::vector<Violation> found, found_by_op;
  std::vector<VertexId> centres;
  enum Kind { Split, Flip, Collapse, Relocate };
  static const char* kind_name[] = {"split", "flip", "collapse", "relocate"};
  // Relocation targets: part of the way to the neighbours' centroid (guided), or a random point
  // of the one-ring's bounding box grown by half its size on every side (unguided).
  auto relocation_target = [&](VertexId v, bool guided) {
    const Eigen::Vector2d uv = ev(cm.u(v));
    Eigen::Vector2d c = Eigen::Vector2d::Zero(), lo = uv, hi = uv;
    int n = 0;
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
      const Eigen::Vector2d q = ev(cm.u(m.source(g)));
      c += q, ++n;
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
    if (guided) return Eigen::Vector2d(uv + (1 - unit(rng)) * (c / n - uv));  // s in (0, 1]
    const Eigen::Vector2d pad = 0.5 * (hi - lo);
    lo -= pad, hi += pad;
    const double tx = unit(rng), ty = unit(rng);
    return Eigen::Vector2d(lo.x() + tx * (hi.x() - lo.x()), lo.y() + ty * (hi.y() - lo.y()));
  };

  for (long i = 0; i < opt.ops; ++i) {
    const double faces = static_cast<double>(cm.num_faces());
    const bool may_split = faces + max_face_change <= grow_to, may_collapse = faces - max_face_change >= shrink_to;
    if (growing && !may_split) growing = false, ++r.phases;
    else if (!growing && !may_collapse) growing = true, ++r.phases;

    Kind kind;
    const bool wild = unit(rng) < opt.wild_share;
    if (wild) {
      kind = static_cast<Kind>(std::uniform_int_distribution<int>(0, 3)(rng));
      ++r.wild;
    } else if (unit(rng) < opt.flip_share) {
      kind = Flip;
    } else if (unit(rng) < opt.relocate_share) {
      kind = Relocate;
    } else {
      const bool with_phase = unit(rng) >= opt.counter_share;
      kind = growing == with_phase ? Split : Collapse;
    }
    if (kind == Split && !may_split) kind = Collapse;
    else if (kind == Collapse && !may_collapse) kind = Split;
    EdgeId e;
    HalfedgeId h;
    VertexId moved;
    Eigen::Vector2d to = Eigen::Vector2d::Zero();
    if (kind == Relocate) {
      e = random_edge();
      moved = m.vertex(e, coin(rng));
      to = relocation_target(moved, !wild);
    } else if (wild) {
      e = random_edge();
      h = m.halfedge(e, coin(rng));
    } else if (kind == Flip) {
      e = flip_edge();
    } else if (kind == Split) {
      e = longest_edge();
    } else {
      h = shortest_halfedge();
      e = m.edge(h);
    }

    collect_region(m, e, region);
    record_counts(m, counts_before);
    values_before.clear();
    record_region(cm, region, values_before);

    std::string what = std::string(wild ? "wild " : "") + kind_name[kind] + " of ";
    if (kind == Relocate)
      what += "vertex " + std::to_string(moved.idx()) + " to u (" + num(to.x()) + ", " + num(to.y()) + ")";
    else if (kind == Collapse)
      what += "halfedge " + std::to_string(h.idx()) + " (vertex " + std::to_string(m.source(h).idx()) + " into " +
              std::to_string(m.target(h).idx()) + ")";
    else
      what += "edge " + std::to_string(e.idx()) + " (vertices " + std::to_string(m.vertex(e, 0).idx()) + "-" +
              std::to_string(m.vertex(e, 1).idx()) + ")";
    OpStatus status;
    centres.clear();
    found_by_op.clear();
    if (kind == Split) {
      SplitResult s = ops.split(e);
      status = s.status;
      centres.push_back(s.vertex);
      if (s.partner != VertexId()) {  // a sewn edge's other half
        centres.push_back(s.partner);
        ++r.seam_splits;
      }
    } else if (kind == Relocate) {
      status = ops.relocate(moved, to);
      centres.push_back(moved);
    } else if (kind == Flip) {
      status = ops.flip(e);
      if (!m.is_removed(e)) centres = {m.vertex(e, 0), m.vertex(e, 1)};  // the new diagonal
    } else {
      const core::Point2 removed_u = cm.u(m.source(h));
      CollapseResult c = ops.collapse(h);
      status = c.status;
      centres.push_back(c.survivor);
      if (c.partner != VertexId()) {  // along a seam: the other side's survivor
        centres.push_back(c.partner);
        ++r.seam_collapses;
      }
      if (status == OpStatus::Done && corners.count({removed_u.x(), removed_u.y()}) && cm.u(c.survivor) != removed_u)
        found_by_op.push_back({"boundary_corner_missing", "u (" + num(removed_u.x()) + ", " + num(removed_u.y()) + ")",
                               "the collapse removed a corner of the material boundary"});
    }
    const bool done = status == OpStatus::Done;
    if (opt.after_operation) {
      FuzzEvent ev{i, kind_name[kind], done, e.idx(), {}};
      if (done)
        for (VertexId c : centres) ev.touched.push_back(c.idx());
      opt.after_operation(cm, ev);
    }
    FuzzOpCounts& tally = kind == Split ? r.split : kind == Flip ? r.flip : kind == Collapse ? r.collapse : r.relocate;
    ++r.attempted;
    found.clear();
    if (done) {
      ++tally.performed;
      ++r.local_checks;
      found = found_by_op;
      local.check(centres, found);
    } else {
      ++tally.refused;
      ++r.refused;
      ++r.refused_by[std::string(kind_name[kind]) + ":" + to_string(status)];
      ++r.unchanged_checks;
      record_counts(m, counts_after);
      compare_records(counts_before, counts_after, found);
      if (found.empty()) {
        values_after.clear();
        record_region(cm, region, values_after);
        compare_records(values_before, values_after, found);
      }
    }
    const long nf = static_cast<long>(cm.num_faces());
    r.faces_min = std::min(r.faces_min, nf);
    r.faces_max = std::max(r.faces_max, nf);
    const bool last = i + 1 == opt.ops;
    if (found.empty() && (last || (opt.full_check_every > 0 && (i + 1) % opt.full_check_every == 0))) {
      ++r.full_checks;
      r.after = core::check_invariants(cm, &ref);
      found = r.after.violations;
    }
    if (!found.empty()) {
      if (r.after.violations.empty()) {  // found locally: report the whole mesh's state too
        ++r.full_checks;
        r.after = core::check_invariants(cm, &ref);
      }
      r.ok = false;
      r.op_index = i;
      r.op = (done ? "" : "refused ") + what + (growing ? ", growing" : ", shrinking");
      r.violations = found;
      break;
    }
  }
  r.splits = r.split.performed;
  r.flips = r.flip.performed;
  r.collapses = r.collapse.performed;
  r.relocations = r.relocate.performed;
  r.faces_final = static_cast<long>(cm.num_faces());
  return r;
}

}  // namespace loom::remesh
