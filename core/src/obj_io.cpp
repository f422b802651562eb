#include "loom/core/obj_io.hpp"

#include <Eigen/Dense>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <tuple>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::core {

const std::string detail::utf8_bom = "\xEF\xBB\xBF";

std::vector<std::string> detail::obj_tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream is(line);
  std::string w;
  while (is >> w) out.push_back(w);
  return out;
}

double detail::parse_obj_number(const std::string& tok, const std::string& file, int line) {
  const char* b = tok.c_str();
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(b, &end);
  if (end == b || *end != '\0')
    throw ParseError(file, line, "malformed number '" + tok + "'");
  if (!std::isfinite(d))
    throw ParseError(file, line, "non-finite coordinate '" + tok + "' (NaN or infinity)");
  return d;
}

namespace {



double parse_number(const std::string& tok, const std::string& file, int line) {
  return detail::parse_obj_number(tok, file, line);
}

int parse_index(const std::string& tok, int count, const char* what, const std::string& file,
                int line) {
  const char* b = tok.c_str();
  char* end = nullptr;
  long i = std::strtol(b, &end, 10);
  if (end == b || *end != '\0')
    throw ParseError(file, line, std::string("malformed ") + what + " index '" + tok + "'");
  // OBJ indices are 1-based; negative indices count back from the latest element.
  long r = i > 0 ? i - 1 : (i < 0 ? count + i : -1);
  if (r < 0 || r >= count)
    throw ParseError(file, line, std::string(what) + " index " + tok + " out of range (" +
                                     std::to_string(count) + " " + what + "s defined so far)");
  return static_cast<int>(r);
}

// Material coordinates from the mesh's own plane, for flat meshes without vt.
void material_from_plane(TriangleSoup& s, double flat_tolerance) {
  const int n = static_cast<int>(s.x.size());
  // The plane's normal from the faces' normals, each turned to agree with the largest one: a
  // flat mesh whose faces disagree in orientation still has its plane (validation then names the
  // inconsistent edges), and a closed surface is found not flat instead of having no normal.
  // Faces whose cross product overflows are left out (validation names their vertices).
  std::vector<Eigen::Vector3d> cross;
  cross.reserve(s.tris.size());
  Eigen::Vector3d largest = Eigen::Vector3d::Zero();
  for (const auto& t : s.tris) {
    const bool in_range = t[0] >= 0 && t[1] >= 0 && t[2] >= 0 && t[0] < n && t[1] < n && t[2] < n;
    Eigen::Vector3d c = in_range ? Eigen::Vector3d((s.x[t[1]] - s.x[t[0]]).cross(s.x[t[2]] - s.x[t[0]]))
                                 : Eigen::Vector3d::Zero();
    if (!c.allFinite()) c.setZero();
    if (c.norm() > largest.norm()) largest = c;
    cross.push_back(c);
  }
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  if (largest.norm() > 0)
    for (const auto& c : cross) normal += (c.dot(largest) < 0 ? -1.0 : 1.0) * (c / largest.norm());
  if (n == 0 || normal.norm() == 0.0 || !normal.allFinite()) {
    s.u.assign(n, Eigen::Vector2d::Zero());
    return;  // validation reports the degenerate triangles
  }
  normal.normalize();
  Eigen::Vector3d lo = s.x[0], hi = s.x[0], centroid = Eigen::Vector3d::Zero();
  for (const auto& p : s.x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    centroid += p;
  }
  centroid /= n;
  double diag = (hi - lo).norm();
  double worst = 0;
  int worst_i = 0;
  for (int i = 0; i < n; ++i) {
    double d = std::abs(normal.dot(s.x[i] - centroid));
    if (d > worst) worst = d, worst_i = i;
  }
  if (worst > flat_tolerance * diag)
    throw MeshError(s.source + ": the mesh has no vt and is not flat (vertex " +
                    std::to_string(worst_i) + " lies " + num(worst) +
                    " m off its plane); give material coordinates as vt");
  // u_x along world x projected into the plane (world y when x is along the normal).
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - normal.x() * normal;
  if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitY() - normal.y() * normal;
  e1.normalize();
  Eigen::Vector3d e2 = normal.cross(e1);
  s.u.resize(n);
  for (int i = 0; i < n; ++i) s.u[i] = Eigen::Vector2d(s.x[i].dot(e1), s.x[i].dot(e2));
}

// The Loom dialect has no ARCSim lines: every extra holds its default.
void default_extras(const TriangleSoup& s, ObjExtras& e) {
  e = ObjExtras{};
  const std::size_t n = s.x.size(), m = s.tris.size();
  e.node_label.assign(n, 0);
  e.node_velocity.assign(n, Eigen::Vector3d::Zero());
  e.node_plastic = s.x;
  e.vert_label.assign(n, 0);
  e.face_label.assign(m, 0);
  e.face_plastic_curvature.assign(m, Eigen::Matrix2d::Zero());
  e.face_damage.assign(m, 0.0);
}

// Material points from the faces' vt (obj_io.hpp, seams): a `v` used with vt of k different
// coordinates is k material vertices of one world node. Its first material point (the one
// whose smallest vt index is smallest) keeps the vertex's index; the others are appended after
// all `v`, ordered by their smallest vt index, and the soup's `node` says which `v` each vertex
// is (only when some `v` has two material points). This is the order write_obj produces, so a
// written mesh reads back in its own vertex order. The corners' vertex indices are updated.
void split_material_points(TriangleSoup& s, const std::vector<Eigen::Vector2d>& vt,
                           const std::vector<std::array<int, 3>>& corner_vt, double uv_scale) {
  const int n = static_cast<int>(s.x.size());
  // per vertex: its material points as (smallest vt index, coordinates)
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> points(n);
  auto point_of = [&](int v, int t) -> int {
    auto& ps = points[v];
    for (std::size_t k = 0; k < ps.size(); ++k)
      if (ps[k].second == vt[t]) {
        ps[k].first = std::min(ps[k].first, t);
        return static_cast<int>(k);
      }
    ps.push_back({t, vt[t]});
    return static_cast<int>(ps.size()) - 1;
  };
  for (std::size_t f = 0; f < s.tris.size(); ++f)
    for (int k = 0; k < 3; ++k) point_of(s.tris[f][k], corner_vt[f][k]);
  // order each vertex's points by smallest vt index; extras get indices after every `v`
  std::vector<std::tuple<int, int, int>> extras;  // (smallest vt, vertex, point)
  std::vector<std::vector<int>> order(n);          // per vertex: point -> rank
  for (int v = 0; v < n; ++v) {
    auto& ps = points[v];
    std::vector<int> idx(ps.size());
    for (std::size_t k = 0; k < ps.size(); ++k) idx[k] = static_cast<int>(k);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return ps[a].first < ps[b].first; });
    order[v].assign(ps.size(), 0);
    for (std::size_t r = 0; r < idx.size(); ++r) order[v][idx[r]] = static_cast<int>(r);
    for (std::size_t r = 1; r < idx.size(); ++r) extras.emplace_back(ps[idx[r]].first, v, idx[r]);
  }
  std::sort(extras.begin(), extras.end());
  std::vector<std::vector<int>> vertex_of(n);  // per vertex: point -> soup vertex
  s.u.assign(n, Eigen::Vector2d::Zero());
  for (int v = 0; v < n; ++v) {
    vertex_of[v].assign(points[v].size(), v);
    for (std::size_t k = 0; k < points[v].size(); ++k)
      if (order[v][k] == 0) s.u[v] = points[v][k].second * uv_scale;
  }
  if (!extras.empty()) {
    s.node.resize(n);
    for (int v = 0; v < n; ++v) s.node[v] = v;
  }
  for (const auto& [t, v, k] : extras) {
    vertex_of[v][k] = static_cast<int>(s.x.size());
    s.x.push_back(s.x[v]);
    s.x_line.push_back(s.x_line[v]);
    s.u.push_back(points[v][k].second * uv_scale);
    s.node.push_back(v);
  }
  for (std::size_t f = 0; f < s.tris.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = s.tris[f][k];
      for (std::size_t p = 0; p < points[v].size(); ++p)
        if (points[v][p].second == vt[corner_vt[f][k]]) s.tris[f][k] = vertex_of[v][p];
    }
}

TriangleSoup parse_loom(std::istream& in, const std::string& file, const ObjReadOptions& opt) {
  TriangleSoup s;
  s.source = file;
  std::vector<Eigen::Vector2d> vt;
  std::vector<std::array<int, 3>> corner_vt;  // per face, the vt index of each corner (-1: none)
  int faces_with_vt = 0, faces_without_vt = 0;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (line == 1 && raw.rfind(detail::utf8_bom, 0) == 0) raw.erase(0, detail::utf8_bom.size());  // an editor's byte-order mark
    auto hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    auto tok = detail::obj_tokens(raw);
    if (tok.empty()) continue;
    const std::string& kw = tok[0];
    if (kw == "v") {
      if (tok.size() != 4 && tok.size() != 5)
        throw ParseError(file, line, "malformed vertex: expected 'v x y z'");
      s.x.emplace_back(parse_number(tok[1], file, line), parse_number(tok[2], file, line),
                       parse_number(tok[3], file, line));
      s.x_line.push_back(line);
    } else if (kw == "vt") {
      if (tok.size() < 3 || tok.size() > 4)
        throw ParseError(file, line, "malformed texture coordinate: expected 'vt u v'");
      vt.emplace_back(parse_number(tok[1], file, line), parse_number(tok[2], file, line));
    } else if (kw == "f") {
      if (tok.size() < 4) throw ParseError(file, line, "malformed face: fewer than 3 vertices");
      if (tok.size() > 4)
        throw ParseError(file, line,
                         "face with " + std::to_string(tok.size() - 1) +
                             " vertices: Loom reads triangles only and does not triangulate "
                             "(triangulate the mesh before loading it)");
      std::array<int, 3> tri{}, tvt{-1, -1, -1};
      int with_vt = 0;
      for (int k = 0; k < 3; ++k) {
        const std::string& c = tok[k + 1];
        auto slash = c.find('/');
        tri[k] = parse_index(c.substr(0, slash), static_cast<int>(s.x.size()), "vertex", file, line);
        if (slash == std::string::npos) continue;
        auto slash2 = c.find('/', slash + 1);
        std::string t = c.substr(slash + 1, slash2 == std::string::npos ? std::string::npos : slash2 - slash - 1);
        if (t.empty()) continue;
        tvt[k] = parse_index(t, static_cast<int>(vt.size()), "texture coordinate", file, line);
        ++with_vt;
      }
      if (with_vt != 0 && with_vt != 3)
        throw ParseError(file, line, "face gives texture coordinates for some corners only");
      (with_vt ? faces_with_vt : faces_without_vt)++;
      s.tris.push_back(tri);
      s.tri_line.push_back(line);
      corner_vt.push_back(tvt);
    } else if (kw == "vn" || kw == "vp" || kw == "o" || kw == "g" || kw == "s" ||
               kw == "usemtl" || kw == "mtllib" || kw == "l") {
      continue;
    } else {
      throw ParseError(file, line, "unknown OBJ statement '" + kw + "'");
    }
  }
  if (s.x.empty() && s.tris.empty()) throw ParseError(file, 0, "empty mesh file (no vertices, no faces)");
  if (s.tris.empty()) throw ParseError(file, 0, "mesh has vertices but no faces");
  if (faces_with_vt && faces_without_vt)
    throw ParseError(file, 0, "some faces have texture coordinates and some do not");

  if (!opt.material) return s;
  if (faces_with_vt && !opt.ignore_vt) {
    split_material_points(s, vt, corner_vt, opt.uv_scale);
  } else {
    material_from_plane(s, opt.flat_tolerance);
  }
  return s;
}

}  // namespace

TriangleSoup parse_obj(std::istream& in, const std::string& file, const ObjReadOptions& opt,
                       ObjExtras* extras) {
  if (!(opt.uv_scale > 0) || !std::isfinite(opt.uv_scale))
    throw Error(file + ": uv_scale must be positive and finite (got " + num(opt.uv_scale) + ")");
  if (opt.dialect == ObjDialect::Arcsim) return detail::parse_obj_arcsim(in, file, opt, extras);
  TriangleSoup s = parse_loom(in, file, opt);
  if (extras) default_extras(s, *extras);
  return s;
}

TriangleSoup read_obj_soup(const std::string& path, const ObjReadOptions& opt, ObjExtras* extras) {
  // A directory, device or FIFO is refused before reading (/dev/zero would never end).
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw ParseError(path, 0, "not a regular file (a directory, device or pipe)");
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open file");
  return parse_obj(in, path, opt, extras);
}

ClothMesh read_obj(const std::string& path, const ObjReadOptions& opt) {
  return build_cloth_mesh(read_obj_soup(path, opt));
}

// One `v` per world node and one `vt` per vertex (seams: obj_io.hpp). The first vertex of each
// node in the mesh's vertex order takes the next `v` and the `vt` of the same number; the other
// vertices of shared nodes follow as further `vt`, in vertex order (the order
// split_material_points reads them back in). Without seams: `v` i and `vt` i are vertex i.
void write_obj(const ClothMesh& cm, std::ostream& out, double uv_scale) {
  const Mesh& m = cm.mesh();
  out << std::setprecision(17);
  std::vector<int> v_of(m.num_vertices(), -1), vt_of(m.num_vertices(), -1);
  std::map<int, int> v_of_node;
  std::vector<VertexId> primaries, extras;
  for (VertexId v : m.vertices()) {
    const int node = cm.node(v);
    auto it = node >= 0 ? v_of_node.find(node) : v_of_node.end();
    if (it != v_of_node.end()) {
      v_of[v.idx()] = it->second;
      extras.push_back(v);
      continue;
    }
    primaries.push_back(v);
    v_of[v.idx()] = vt_of[v.idx()] = static_cast<int>(primaries.size());
    if (node >= 0) v_of_node[node] = v_of[v.idx()];
  }
  int next_vt = static_cast<int>(primaries.size());
  for (VertexId v : extras) vt_of[v.idx()] = ++next_vt;
  for (VertexId v : primaries) {
    const Point3& p = cm.x(v);
    out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  for (const auto* list : {&primaries, &extras})
    for (VertexId v : *list) out << "vt " << cm.u(v).x() / uv_scale << ' ' << cm.u(v).y() / uv_scale << '\n';
  for (FaceId f : m.faces()) {
    auto vs = cm.face_vertices(f);
    out << 'f';
    for (VertexId v : vs) out << ' ' << v_of[v.idx()] << '/' << vt_of[v.idx()];
    out << '\n';
  }
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  // On any failure the temporary is removed and the message carries the system's reason.
  auto fail = [&](const std::string& what, int error) {
    std::remove(tmp.c_str());
    throw Error(what + ": " + std::strerror(error));
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) fail("cannot write " + path + " (creating " + tmp + ")", errno);
  errno = 0;
  const std::size_t written = text.empty() ? 0 : std::fwrite(text.data(), 1, text.size(), f);
  const int write_error = written == text.size() ? 0 : (errno ? errno : EIO);
  const int flush_error = std::fflush(f) == 0 ? 0 : errno;
  const int close_error = std::fclose(f) == 0 ? 0 : errno;
  if (write_error || flush_error || close_error)
    fail("cannot write " + path + " (writing " + tmp + ")", write_error ? write_error : flush_error ? flush_error : close_error);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " to " + path, errno);
}

void write_obj(const ClothMesh& cm, const std::string& path, double uv_scale) {
  std::ostringstream os;
  write_obj(cm, os, uv_scale);
  write_file_atomic(path, os.str());
}

void write_obj(const MatX3& x, const MatX2& u, const MatX3i& faces, const std::string& path, double uv_scale) {
  if (u.rows() != x.rows()) throw Error("write_obj: " + std::to_string(x.rows()) + " positions but " +
                                        std::to_string(u.rows()) + " material coordinates");
  std::ostringstream out;
  out << std::setprecision(17);
  for (int i = 0; i < x.rows(); ++i) out << "v " << x(i, 0) << ' ' << x(i, 1) << ' ' << x(i, 2) << '\n';
  for (int i = 0; i < u.rows(); ++i) out << "vt " << u(i, 0) / uv_scale << ' ' << u(i, 1) / uv_scale << '\n';
  for (int f = 0; f < faces.rows(); ++f) {
    out << 'f';
    for (int k = 0; k < 3; ++k) {
      const int v = faces(f, k);
      if (v < 0 || v >= x.rows()) throw Error("write_obj: face " + std::to_string(f) + " names vertex " + std::to_string(v));
      out << ' ' << v + 1 << '/' << v + 1;
    }
    out << '\n';
  }
  write_file_atomic(path, out.str());
}

void write_obj(const MatX3& x, const MatX6& face_u, const MatX3i& faces, const std::string& path, double uv_scale) {
  if (face_u.rows() != faces.rows())
    throw Error("write_obj: " + std::to_string(faces.rows()) + " faces but " + std::to_string(face_u.rows()) +
                " rows of corner material coordinates");
  std::ostringstream out;
  out << std::setprecision(17);
  for (int i = 0; i < x.rows(); ++i) out << "v " << x(i, 0) << ' ' << x(i, 1) << ' ' << x(i, 2) << '\n';
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) out << "vt " << face_u(f, 2 * k) / uv_scale << ' ' << face_u(f, 2 * k + 1) / uv_scale << '\n';
  for (int f = 0; f < faces.rows(); ++f) {
    out << 'f';
    for (int k = 0; k < 3; ++k) {
      const int v = faces(f, k);
      if (v < 0 || v >= x.rows()) throw Error("write_obj: face " + std::to_string(f) + " names vertex " + std::to_string(v));
      out << ' ' << v + 1 << '/' << 3 * f + k + 1;
    }
    out << '\n';
  }
  write_file_atomic(path, out.str());
}

}  // namespace loom::core
