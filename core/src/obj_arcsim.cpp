// The ARCSim 0.2.1 OBJ dialect (../shared/design/ARCSIM_FORMAT.md §7, §9.2-§9.3): per-element
// lines into ObjExtras, ARCSim's fan triangulation of polygons, u = (x, y) for corners without
// vt, and a ParseError for every input the reference would silently get wrong.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <climits>
#include <limits>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::core {

namespace {

// A material-space point: a `vt` line, or one made by a face corner from its node's (x, y).
struct Vert {
  Eigen::Vector2d coord;  // as written: vt (u, v) before uv_scale, or the node's (x, y)
  int vt = -1;            // 0-based vt number; -1 for a point made from (x, y)
  int node = -1;          // the node it is attached to, -1 while unused
  int label = 0;          // vl, or the node label inherited when made from (x, y)
  int line = 0;           // where it was made
};

// Who made an edge: an `e` line (index into ObjExtras::edges) or a face (edge = -1).
struct EdgeOrigin {
  int edge = -1;
  int line = 0;
};

struct Corner {
  int node;
  int vt;  // 0-based, -1 when the corner gives none
};



// The smallest interior angle of triangle (a, b, c), in [0, pi]; 0 when degenerate.
double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  auto angle = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return std::atan2(p.cross(q).norm(), p.dot(q));  // atan2(0, 0) = 0 for a zero side
  };
  return std::min({angle(b - a, c - a), angle(c - b, a - b), angle(a - c, b - c)});
}

class ArcsimReader {
 public:
  ArcsimReader(const std::string& file, const ObjReadOptions& opt) : file_(file), opt_(opt) {
    soup_.source = file;
  }

  void line(const std::string& text, int line_no) {
    line_ = line_no;
    std::string raw = text;
    auto hash = raw.find('#');  // whole-line and trailing comments
    if (hash != std::string::npos) raw.resize(hash);
    tok_ = detail::obj_tokens(raw);
    if (tok_.empty()) return;
    const std::string& kw = tok_[0];
    if (kw == "v") return node();
    if (kw == "vt") return vert();
    if (kw == "f") return face();
    if (kw == "e") return edge();
    if (kw == "vl") return void(last_vert("vl").label = integer(1, "vl <label>"));
    if (kw == "ny") return node_plastic();
    if (kw == "nv" || kw == "vv") return node_velocity();
    if (kw == "nl") return void(extras_.node_label[last_node()] = integer(1, "nl <label>"));
    if (kw == "ea") return void(last_edge().rest_angle = numbers(1, "ea <angle>")[0]);
    if (kw == "ed") return edge_damage();
    if (kw == "el") return void(last_edge().label = integer(1, "el <label>"));
    if (kw == "tl" || kw == "fl") return face_label();
    if (kw == "ts" || kw == "fs") return face_curvature();
    if (kw == "td" || kw == "fd") return face_damage();
    if (ignored(kw)) return;
    throw ParseError(file_, line_, "unknown OBJ statement '" + kw + "'");
  }

  TriangleSoup finish(ObjExtras* extras) {
    if (soup_.x.empty() && soup_.tris.empty())
      throw ParseError(file_, 0, "empty mesh file (no vertices, no faces)");
    if (soup_.tris.empty()) throw ParseError(file_, 0, "mesh has vertices but no faces");
    if (reads_material()) material();
    const int n = static_cast<int>(soup_.x.size());
    extras_.vert_label.assign(n, 0);
    for (int i = 0; i < n; ++i)
      if (reads_material() && first_vert_[i] >= 0) extras_.vert_label[i] = verts_[first_vert_[i]].label;
    if (opt_.material && first_velocity_line_ > 0)
      extras_.warnings.push_back(file_ + ":" + std::to_string(first_velocity_line_) +
                                 ": non-zero node velocity (nv/vv): ARCSim 0.2.1 overwrites a "
                                 "cloth's node velocities with the scene's cloth velocity");
    if (extras) *extras = std::move(extras_);
    return std::move(soup_);
  }

 private:
  static bool ignored(const std::string& kw) {
    static const char* const kIgnored[] = {"vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "vu", "t"};
    for (const char* k : kIgnored)
      if (kw == k) return true;
    return false;
  }

  bool reads_material() const { return opt_.material; }
  bool uses_vt() const { return opt_.material && !opt_.ignore_vt; }
  int node_count() const { return static_cast<int>(soup_.x.size()); }

  [[noreturn]] void fail(const std::string& what) const { throw ParseError(file_, line_, what); }

  // Exactly `count` numbers after the keyword (`count_alt` also allowed when non-negative).
  std::vector<double> numbers(std::size_t count, const char* form, int count_alt = -1) const {
    const std::size_t given = tok_.size() - 1;
    if (given != count && (count_alt < 0 || given != static_cast<std::size_t>(count_alt)))
      fail(std::string("malformed '") + tok_[0] + "' line: expected '" + form + "'");
    std::vector<double> out;
    for (std::size_t k = 1; k <= count; ++k) out.push_back(detail::parse_obj_number(tok_[k], file_, line_));
    for (std::size_t k = count + 1; k <= given; ++k) detail::parse_obj_number(tok_[k], file_, line_);
    return out;
  }

  int to_int(const std::string& t) const {
    const char* b = t.c_str();
    char* end = nullptr;
    long v = std::strtol(b, &end, 10);
    if (end == b || *end != '\0' || v < INT_MIN || v > INT_MAX) fail("malformed integer '" + t + "'");
    return static_cast<int>(v);
  }

  int integer(std::size_t count, const char* form) const {
    if (tok_.size() - 1 != count) fail(std::string("malformed '") + tok_[0] + "' line: expected '" + form + "'");
    return to_int(tok_[1]);
  }

  // A 1-based OBJ index into `count` elements, returned 0-based.
  int index(const std::string& t, int count, const char* what) const {
    const char* b = t.c_str();
    char* end = nullptr;
    long i = std::strtol(b, &end, 10);
    if (end == b || *end != '\0') fail(std::string("malformed ") + what + " index '" + t + "'");
    if (i < 0)
      fail(std::string(what) + " index " + t + ": negative (relative) OBJ indices are not supported "
           "in the ARCSim dialect");
    if (i == 0 || i > count)
      fail(std::string(what) + " index " + t + " out of range (" + std::to_string(count) + " " + what +
           "s defined so far)");
    return static_cast<int>(i - 1);
  }

  std::string before_any(const char* what) const {
    return "'" + tok_[0] + "' before any " + what + " (it modifies the last " + what + ")";
  }

  int last_node() const {
    if (soup_.x.empty()) fail(before_any("vertex"));
    return node_count() - 1;
  }

  Vert& last_vert(const char* kw) {
    if (verts_.empty()) fail(before_any("texture coordinate (vt)"));
    if (verts_.back().vt < 0)
      fail(std::string("'") + kw + "' after the face at line " + std::to_string(verts_.back().line) +
           " made a material point from a vertex without vt: ARCSim would label that point; "
           "put the line right after its vt");
    return verts_.back();
  }

  ObjExtras::Edge& last_edge() {
    if (edge_of_.empty()) fail(before_any("edge"));
    if (last_edge_from_face_ >= 0)
      fail("'" + tok_[0] + "' after the face at line " + std::to_string(last_edge_from_face_) +
           " created new edges: ARCSim would modify the last of them; give the edge with an 'e' line "
           "before the faces and put this line right after it");
    return extras_.edges.back();
  }

  int last_triangle() {
    if (soup_.tris.empty()) fail(before_any("face"));
    if (last_polygon_corners_ > 3)
      extras_.warnings.push_back(file_ + ":" + std::to_string(line_) + ": '" + tok_[0] +
                                 "' after the " + std::to_string(last_polygon_corners_) +
                                 "-corner polygon at line " + std::to_string(last_polygon_line_) +
                                 " applies only to the last triangle of its fan (as in ARCSim 0.2.1)");
    return static_cast<int>(soup_.tris.size()) - 1;
  }

  void node() {
    auto p = numbers(3, "v x y z", 4);
    soup_.x.emplace_back(p[0], p[1], p[2]);
    soup_.x_line.push_back(line_);
    extras_.node_label.push_back(0);
    extras_.node_velocity.push_back(Eigen::Vector3d::Zero());
    extras_.node_plastic.push_back(soup_.x.back());
    first_vert_.push_back(-1);
  }

  void vert() {
    auto c = numbers(2, "vt u v", 3);
    Vert v;
    v.coord = Eigen::Vector2d(c[0], c[1]);
    v.vt = static_cast<int>(vt_vert_.size());
    v.line = line_;
    vt_vert_.push_back(static_cast<int>(verts_.size()));
    verts_.push_back(v);
  }

  void node_plastic() {
    auto p = numbers(3, "ny x y z");
    const int n = last_node();
    extras_.node_plastic[n] = Eigen::Vector3d(p[0], p[1], p[2]);
    if (extras_.node_plastic[n] != soup_.x[n]) extras_.has_plastic_data = true;
  }

  void node_velocity() {
    auto p = numbers(3, "nv vx vy vz");
    const int n = last_node();
    extras_.node_velocity[n] = Eigen::Vector3d(p[0], p[1], p[2]);
    if (!extras_.node_velocity[n].isZero(0.0) && first_velocity_line_ == 0) first_velocity_line_ = line_;
  }

  void edge() {
    if (tok_.size() != 3) fail("malformed 'e' line: expected 'e i j'");
    const int a = index(tok_[1], node_count(), "vertex"), b = index(tok_[2], node_count(), "vertex");
    if (a == b) fail("edge from vertex " + tok_[1] + " to itself");
    auto [it, inserted] = edge_of_.emplace(std::minmax(a, b), EdgeOrigin{static_cast<int>(extras_.edges.size()), line_});
    if (!inserted)
      fail("duplicate edge " + tok_[1] + "-" + tok_[2] + ": already made by " +
           (it->second.edge >= 0 ? "the 'e' line" : "the face") + " at line " + std::to_string(it->second.line) +
           " ('e' lines must precede the faces that use the edge)");
    ObjExtras::Edge e;
    e.a = a;
    e.b = b;
    e.line = line_;
    extras_.edges.push_back(e);
    last_edge_from_face_ = -1;
  }

  void edge_damage() {
    const double d = numbers(1, "ed <damage>")[0];
    last_edge().damage = d;
    if (d != 0.0) extras_.has_plastic_data = true;
  }

  void face_label() {
    const int label = integer(1, "tl <material index>");
    if (label < 0) fail("negative face label (material index) " + tok_[1]);
    extras_.face_label[last_triangle()] = label;
  }

  void face_curvature() {
    auto c = numbers(4, "ts S00 S01 S10 S11");
    Eigen::Matrix2d S;
    S << c[0], c[1], c[2], c[3];
    extras_.face_plastic_curvature[last_triangle()] = S;
    if (!S.isZero(0.0)) extras_.has_plastic_data = true;
  }

  void face_damage() {
    const double d = numbers(1, "td <damage>")[0];
    extras_.face_damage[last_triangle()] = d;
    if (d != 0.0) extras_.has_plastic_data = true;
  }

  Corner corner(const std::string& c) const {
    auto slash = c.find('/');
    Corner k{index(c.substr(0, slash), node_count(), "vertex"), -1};
    if (slash == std::string::npos) return k;
    auto slash2 = c.find('/', slash + 1);
    std::string t = c.substr(slash + 1, slash2 == std::string::npos ? std::string::npos : slash2 - slash - 1);
    if (!t.empty()) k.vt = index(t, static_cast<int>(vt_vert_.size()), "texture coordinate");
    return k;
  }

  std::string vert_name(int vi) const {
    const Vert& v = verts_[vi];
    return v.vt >= 0 ? "vt " + std::to_string(v.vt + 1)
                     : "the point made from its x, y at line " + std::to_string(v.line);
  }

  // §7.2: the corner's vert (given, the node's first, or made from (x, y)), attached to its node.
  void attach_vert(const Corner& k) {
    const int n = k.node;
    int vi;
    if (k.vt >= 0 && uses_vt()) {
      vi = vt_vert_[k.vt];
    } else if (first_vert_[n] >= 0) {
      vi = first_vert_[n];
    } else {
      Vert v;
      v.coord = soup_.x[n].head<2>();
      v.label = extras_.node_label[n];
      v.line = line_;
      vi = static_cast<int>(verts_.size());
      verts_.push_back(v);
    }
    Vert& v = verts_[vi];
    if (v.node >= 0 && v.node != n)
      fail("vt " + std::to_string(v.vt + 1) + " is used with two vertices (" + std::to_string(v.node + 1) +
           " and " + std::to_string(n + 1) + ")");
    v.node = n;
    const int first = first_vert_[n];
    if (first < 0) {
      first_vert_[n] = vi;
    } else if (first != vi && verts_[first].coord != v.coord) {
      fail("seams (node " + std::to_string(n + 1) + " used with " + vert_name(first) + " and " +
           vert_name(vi) + ") are not supported yet: Loom's cloth has one material point per vertex");
    }
  }

  // §7.3: the first root whose fan has the largest smallest interior angle (world positions).
  int fan_root(const std::vector<Corner>& cs) const {
    const int k = static_cast<int>(cs.size());
    int root = 0;
    double best = -1.0;  // below every angle, so the first root wins ties
    for (int r = 0; r < k; ++r) {
      double worst = std::numeric_limits<double>::infinity();
      for (int j = 1; j + 1 < k; ++j)
        worst = std::min(worst, min_angle(soup_.x[cs[r].node], soup_.x[cs[(r + j) % k].node],
                                          soup_.x[cs[(r + j + 1) % k].node]));
      if (worst > best) best = worst, root = r;
    }
    return root;
  }

  void face() {
    if (tok_.size() < 4) fail("malformed face: fewer than 3 vertices");
    ++face_count_;
    std::vector<Corner> cs;
    for (std::size_t t = 1; t < tok_.size(); ++t) cs.push_back(corner(tok_[t]));
    for (std::size_t i = 0; i < cs.size(); ++i)
      for (std::size_t j = i + 1; j < cs.size(); ++j)
        if (cs[i].node == cs[j].node)
          fail("face " + std::to_string(face_count_) + " uses vertex " + std::to_string(cs[i].node + 1) + " twice");
    if (reads_material())
      for (const Corner& c : cs) attach_vert(c);

    const int k = static_cast<int>(cs.size()), root = fan_root(cs);
    bool new_edges = false;
    for (int j = 1; j + 1 < k; ++j) {
      std::array<int, 3> tri{cs[root].node, cs[(root + j) % k].node, cs[(root + j + 1) % k].node};
      auto P = [&](int i) {
        const Eigen::Vector3d& p = soup_.x[tri[i]];
        return Point3(p.x(), p.y(), p.z());
      };
      if (CGAL::collinear(P(0), P(1), P(2)))
        fail("face " + std::to_string(face_count_) + (k > 3 ? " (a " + std::to_string(k) + "-corner polygon)" : "") +
             " is degenerate in world space: vertices " + std::to_string(tri[0] + 1) + ", " +
             std::to_string(tri[1] + 1) + ", " + std::to_string(tri[2] + 1) + " are collinear");
      for (int e = 0; e < 3; ++e)
        new_edges |= edge_of_.emplace(std::minmax(tri[e], tri[(e + 1) % 3]), EdgeOrigin{-1, line_}).second;
      soup_.tris.push_back(tri);
      soup_.tri_line.push_back(line_);
      extras_.face_label.push_back(0);
      extras_.face_plastic_curvature.push_back(Eigen::Matrix2d::Zero());
      extras_.face_damage.push_back(0.0);
    }
    if (new_edges) last_edge_from_face_ = line_;
    last_polygon_corners_ = k;
    last_polygon_line_ = line_;
  }

  // Material coordinates: every vt used, u = the node's first vert.
  void material() {
    if (uses_vt())
      for (const Vert& v : verts_)
        if (v.vt >= 0 && v.node < 0)
          throw ParseError(file_, v.line, "vt " + std::to_string(v.vt + 1) + " is used by no face");
    soup_.u.resize(soup_.x.size());
    for (int i = 0; i < node_count(); ++i) {
      const int fv = first_vert_[i];
      if (fv < 0)  // an isolated vertex: validate_soup reports it
        soup_.u[i] = soup_.x[i].head<2>();
      else
        soup_.u[i] = verts_[fv].vt >= 0 ? Eigen::Vector2d(verts_[fv].coord * opt_.uv_scale) : verts_[fv].coord;
    }
  }

  const std::string& file_;
  const ObjReadOptions& opt_;
  int line_ = 0;
  std::vector<std::string> tok_;
  TriangleSoup soup_;
  ObjExtras extras_;
  std::vector<Vert> verts_;       // every material point, in creation order
  std::vector<int> vt_vert_;      // vt number -> index in verts_
  std::vector<int> first_vert_;   // per node: its first vert (index in verts_), -1 if none yet
  std::map<std::pair<int, int>, EdgeOrigin> edge_of_;  // (min, max) node pair -> who made it
  int last_edge_from_face_ = -1;  // line of the face that made the last edge; -1 if an e line did
  int face_count_ = 0;            // f lines so far
  int last_polygon_corners_ = 0, last_polygon_line_ = 0;
  int first_velocity_line_ = 0;   // first non-zero nv/vv, 0 if none
};

}  // namespace

TriangleSoup detail::parse_obj_arcsim(std::istream& in, const std::string& name, const ObjReadOptions& opt,
                                      ObjExtras* extras) {
  ArcsimReader reader(name, opt);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    if (line == 0 && raw.rfind(detail::utf8_bom, 0) == 0) raw.erase(0, detail::utf8_bom.size());
    reader.line(raw, ++line);
  }
  return reader.finish(extras);
}

}  // namespace loom::core
