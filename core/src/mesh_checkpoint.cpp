// The exact binary image of a ClothMesh (see mesh_checkpoint.hpp).
#include "loom/core/mesh_checkpoint.hpp"

#include <cstdint>
#include <istream>
#include <ostream>

#include "loom/core/binary_io.hpp"
#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"

namespace loom::core {

namespace {

constexpr std::uint32_t kMagicNoSeams = 0x4c4d4d31;  // "LMM1": images written before seams
constexpr std::uint32_t kMagic = 0x4c4d4d32;         // "LMM2": with each vertex's node and sewn flags
constexpr std::uint32_t kNone = 0xffffffffu;  // a null index
constexpr std::int32_t kMaxNode = 1 << 30;     // node ids of a readable image (a new id must not overflow)

using core::put_raw;
template <class T>
void put(std::ostream& out, const T& v) {
  put_raw(out, v);
}

// Indices are read with a bound: a damaged file must not index past the mesh.
class Reader : public BinaryReader {
 public:
  Reader(std::istream& in, const std::string& source) : BinaryReader(in, source, "mesh image") {}
  std::uint32_t index(const char* what, std::uint32_t bound) {
    const auto i = get<std::uint32_t>(what);
    if (i != kNone && i >= bound)
      fail(std::string(what) + " " + std::to_string(i) + " out of range (" + std::to_string(bound) + " elements)");
    return i;
  }
};

std::uint32_t raw(std::size_t idx, bool null) { return null ? kNone : static_cast<std::uint32_t>(idx); }

void put_tensor(std::ostream& out, const SizingTensor& t) {
  for (int k = 0; k < 4; ++k) put(out, t(k / 2, k % 2));
}

}  // namespace

bool write_mesh_image(ClothMesh& cm, std::ostream& out) {
  const bool compacted = cm.mesh().has_garbage();
  if (compacted) cm.collect_garbage();
  const Mesh& m = cm.mesh();
  const auto nv = static_cast<std::uint32_t>(m.num_vertices());
  const auto nh = static_cast<std::uint32_t>(m.num_halfedges());
  const auto nf = static_cast<std::uint32_t>(m.num_faces());
  bool sewn = cm.has_seams();
  for (std::uint32_t i = 0; i < nh && !sewn; ++i) sewn = cm.seam(HalfedgeId(i));
  put(out, sewn ? kMagic : kMagicNoSeams), put(out, nv), put(out, nh), put(out, nf);  // unchanged bytes without seams
  for (std::uint32_t i = 0; i < nv; ++i) {
    const VertexId v(i);
    const HalfedgeId h = m.halfedge(v);
    put(out, raw(h.idx(), h == Mesh::null_halfedge()));
    const Point3& x = cm.x(v);
    const Point3& x0 = cm.x0(v);
    const Vector3& vel = cm.velocity(v);
    const Point2& u = cm.u(v);
    for (double d : {x.x(), x.y(), x.z(), x0.x(), x0.y(), x0.z(), vel.x(), vel.y(), vel.z(), u.x(), u.y()}) put(out, d);
    put(out, static_cast<std::uint8_t>(cm.pinned(v))), put(out, static_cast<std::uint8_t>(cm.preserved(v)));
    put_tensor(out, cm.sizing(v));
  }
  for (std::uint32_t i = 0; i < nh; ++i) {
    const HalfedgeId h(i);
    const FaceId f = m.face(h);
    put(out, raw(m.target(h).idx(), false));
    put(out, raw(m.next(h).idx(), false));
    put(out, raw(f.idx(), f == Mesh::null_face()));
  }
  for (std::uint32_t i = 0; i < nf; ++i) {
    const FaceId f(i);
    put(out, raw(m.halfedge(f).idx(), false));
    put_tensor(out, cm.face_sizing(f));
  }
  if (sewn) {
    for (std::uint32_t i = 0; i < nv; ++i) put(out, static_cast<std::int32_t>(cm.node(VertexId(i))));
    for (std::uint32_t i = 0; i < nh; ++i) put(out, static_cast<std::uint8_t>(cm.seam(HalfedgeId(i))));
  }
  return compacted;
}

void read_mesh_image(std::istream& in, ClothMesh& cm, const std::string& source) {
  Reader r(in, source);
  const auto magic = r.get<std::uint32_t>("the header");
  if (magic != kMagic && magic != kMagicNoSeams) r.fail("bad magic number: not a Loom mesh image");
  const auto nv = r.get<std::uint32_t>("the vertex count");
  const auto nh = r.get<std::uint32_t>("the halfedge count");
  const auto nf = r.get<std::uint32_t>("the face count");
  if (nh % 2 != 0) r.fail("has an odd halfedge count " + std::to_string(nh));
  cm = ClothMesh();
  Mesh& m = cm.mesh();
  m.reserve(nv, nh / 2, nf);
  for (std::uint32_t i = 0; i < nv; ++i) m.add_vertex();
  for (std::uint32_t i = 0; i < nh / 2; ++i) m.add_edge();
  for (std::uint32_t i = 0; i < nf; ++i) m.add_face();
  for (std::uint32_t i = 0; i < nv; ++i) {
    const VertexId v(i);
    const std::uint32_t h = r.index("vertex halfedge", nh);
    m.set_halfedge(v, h == kNone ? Mesh::null_halfedge() : HalfedgeId(h));
    double d[11];
    for (double& x : d) x = r.get<double>("a vertex attribute");
    cm.x(v) = Point3(d[0], d[1], d[2]);
    cm.x0(v) = Point3(d[3], d[4], d[5]);
    cm.velocity(v) = Vector3(d[6], d[7], d[8]);
    cm.u(v) = Point2(d[9], d[10]);
    cm.set_pinned(v, r.get<std::uint8_t>("a pin flag") != 0);
    cm.set_preserved(v, r.get<std::uint8_t>("a preserve flag") != 0);
    for (int k = 0; k < 4; ++k) cm.sizing(v)(k / 2, k % 2) = r.get<double>("a sizing tensor");
  }
  for (std::uint32_t i = 0; i < nh; ++i) {
    const HalfedgeId h(i);
    const std::uint32_t t = r.index("halfedge target", nv);
    const std::uint32_t n = r.index("halfedge next", nh);
    const std::uint32_t f = r.index("halfedge face", nf);
    if (t == kNone || n == kNone) r.fail("halfedge " + std::to_string(i) + " has no target or no successor");
    m.set_target(h, VertexId(t));
    m.set_next(h, HalfedgeId(n));
    m.set_face(h, f == kNone ? Mesh::null_face() : FaceId(f));
  }
  for (std::uint32_t i = 0; i < nf; ++i) {
    const FaceId f(i);
    const std::uint32_t h = r.index("face halfedge", nh);
    if (h == kNone) r.fail("face " + std::to_string(i) + " has no halfedge");
    m.set_halfedge(f, HalfedgeId(h));
    for (int k = 0; k < 4; ++k) cm.face_sizing(f)(k / 2, k % 2) = r.get<double>("a face sizing tensor");
    const HalfedgeId h0(h);
    if (m.face(h0) != f || m.next(m.next(m.next(h0))) != h0)
      r.fail("face " + std::to_string(i) + " is not a triangle of its own halfedges");
  }
  if (magic == kMagicNoSeams) return;
  for (std::uint32_t i = 0; i < nv; ++i) {
    const auto node = r.get<std::int32_t>("a vertex node");
    if (node < -1 || node > kMaxNode) r.fail("vertex " + std::to_string(i) + " has node " + std::to_string(node));
    cm.set_node(VertexId(i), node);
  }
  for (std::uint32_t i = 0; i < nh; ++i) cm.set_seam(HalfedgeId(i), r.get<std::uint8_t>("a sewn flag") != 0);
}

}  // namespace loom::core
