// Simulation checkpoints: the exact state at a frame boundary (see simulation.hpp).
#include <cstdint>
#include <istream>
#include <ostream>

#include "loom/core/binary_io.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/mesh_checkpoint.hpp"
#include "loom/experiments/sim/simulation.hpp"

namespace loom::experiments {

namespace {

constexpr std::uint64_t kMagic = 0x31504b434d4f4f4cull;  // "LOOMCKP1"

template <class T>
void put(std::ostream& out, const T& v) {
  core::put_raw(out, v);
}
void put_string(std::ostream& out, const std::string& s) {
  put(out, static_cast<std::uint64_t>(s.size()));
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

class Reader : public core::BinaryReader {
 public:
  Reader(std::istream& in, const std::string& source) : BinaryReader(in, source, "checkpoint") {}
  std::string string(const char* what) {
    const auto n = count(what, std::uint64_t{1} << 32);
    std::string s(n, '\0');
    if (n && !stream().read(s.data(), static_cast<std::streamsize>(n))) fail(std::string("truncated while reading ") + what);
    return s;
  }
};

}  // namespace

void Simulation::write_checkpoint(std::ostream& out, const std::string& context) {
  put(out, kMagic);
  put_string(out, context);
  put(out, frame_), put(out, time_), put(out, steps_);
  put(out, static_cast<std::uint64_t>(cloths_.size()));
  for (int c = 0; c < num_cloths(); ++c) {
    // A mesh with removed elements is compacted by the image: rebuild its state on the new
    // numbering, exactly as reading the checkpoint will.
    if (core::write_mesh_image(*cloths_[c].mesh, out)) resync_from_mesh(c);
    const Eigen::VectorXd& w = cloths_[c].integrator->warm_start();
    put(out, static_cast<std::uint64_t>(w.size()));
    for (Eigen::Index i = 0; i < w.size(); ++i) put(out, w[i]);
  }
  put(out, static_cast<std::uint64_t>(handles_.size()));
  for (const ResolvedHandle& h : handles_) {
    put(out, static_cast<std::uint8_t>(h.active)), put(out, static_cast<std::uint8_t>(h.released));
    put(out, static_cast<std::uint64_t>(h.mesh_vertices.size()));
    for (int v : h.mesh_vertices) put(out, static_cast<std::int64_t>(v));
    put(out, static_cast<std::uint64_t>(h.rest_positions.size()));
    for (const auto& p : h.rest_positions) put(out, p.x()), put(out, p.y()), put(out, p.z());
    put(out, static_cast<std::uint64_t>(h.rest_u.size()));
    for (const auto& p : h.rest_u) put(out, p.x()), put(out, p.y());
  }
  put(out, kMagic);  // a complete file ends as it starts
}

void Simulation::read_checkpoint(std::istream& in, const std::string& context, const std::string& source) {
  Reader r(in, source);
  if (r.get<std::uint64_t>("the header") != kMagic) r.fail("is not a Loom checkpoint (bad magic number)");
  if (r.string("the run context") != context)
    r.fail("was written for another scene or other options than this run's; resume with the same scene "
           "file and options, or start again with --overwrite");
  const int frame = r.get<int>("the frame");
  const double time = r.get<double>("the time");
  const long steps = r.get<long>("the step count");
  if (r.count("the cloth count", 1u << 20) != cloths_.size()) r.fail("has another number of cloths than the scene");
  std::vector<Eigen::VectorXd> warm(cloths_.size());
  for (int c = 0; c < num_cloths(); ++c) {
    core::read_mesh_image(in, *cloths_[c].mesh, source);
    warm[c].resize(static_cast<Eigen::Index>(r.count("the warm-start length", std::uint64_t{1} << 32)));
    for (Eigen::Index i = 0; i < warm[c].size(); ++i) warm[c][i] = r.get<double>("the warm start");
  }
  if (r.count("the handle count", 1u << 20) != handles_.size()) r.fail("has another number of handles than the scene");
  for (ResolvedHandle& h : handles_) {
    h.active = r.get<std::uint8_t>("a handle flag") != 0;
    h.released = r.get<std::uint8_t>("a handle flag") != 0;
    h.mesh_vertices.resize(r.count("the handle vertex count", 1u << 30));
    for (int& v : h.mesh_vertices) v = static_cast<int>(r.get<std::int64_t>("a handle vertex"));
    h.rest_positions.resize(r.count("the handle position count", 1u << 30));
    for (auto& p : h.rest_positions)
      for (int k = 0; k < 3; ++k) p[k] = r.get<double>("a handle position");
    h.rest_u.resize(r.count("the handle material point count", 1u << 30));
    for (auto& p : h.rest_u)
      for (int k = 0; k < 2; ++k) p[k] = r.get<double>("a handle material point");
  }
  if (r.get<std::uint64_t>("the trailer") != kMagic) r.fail("is damaged (bad trailer)");
  frame_ = frame, time_ = time, steps_ = steps;
  for (int c = 0; c < num_cloths(); ++c) {
    resync_from_mesh(c);
    cloths_[c].integrator->set_warm_start(warm[c]);
    const core::MeshArrays& a = cloths_[c].arrays;
    for (const ResolvedHandle& h : handles_)
      if (h.cloth == c && !h.released)
        for (int v : h.mesh_vertices)
          if (v < 0 || v >= static_cast<int>(a.index.to_dense.size()) || a.index.to_dense[v] < 0)
            r.fail("names handle vertex " + std::to_string(v) + ", which cloth " + std::to_string(c) + " does not have");
  }
}

}  // namespace loom::experiments
