// VTK XML PolyData and collection files.
#include "loom/experiments/export/vtk_writer.hpp"

#include <cstdint>
#include <cstring>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::experiments::vtk {

namespace {

// Little-endian bytes of a block: its UInt64 byte count, then the values.
class Block {
 public:
  void put_u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void put_f64(double d) {
    std::uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    put_u64(bits);
  }
  void put_i32(std::int32_t v) {
    const auto u = static_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<unsigned char>(u >> (8 * i)));
  }
  std::string encoded() const { return base64(bytes_.data(), bytes_.size()); }

 private:
  std::vector<unsigned char> bytes_;
};

// `tuples` > 0 writes NumberOfTuples (which FieldData arrays need).
std::string float_array(const std::string& name, int components, const double* values, std::size_t count,
                        std::size_t tuples = 0) {
  Block b;
  b.put_u64(count * sizeof(double));
  for (std::size_t i = 0; i < count; ++i) b.put_f64(values[i]);
  std::string s = "        <DataArray type=\"Float64\"";
  if (!name.empty()) s += " Name=\"" + name + "\"";
  if (tuples > 0) s += " NumberOfTuples=\"" + std::to_string(tuples) + "\"";
  s += " NumberOfComponents=\"" + std::to_string(components) + "\" format=\"binary\">\n          " + b.encoded() +
       "\n        </DataArray>\n";
  return s;
}

std::string int_array(const std::string& name, const std::vector<std::int32_t>& values) {
  Block b;
  b.put_u64(values.size() * sizeof(std::int32_t));
  for (std::int32_t v : values) b.put_i32(v);
  return "        <DataArray type=\"Int32\" Name=\"" + name + "\" format=\"binary\">\n          " + b.encoded() +
         "\n        </DataArray>\n";
}

std::string arrays(const std::string& tag, const std::vector<DataArray>& list, long tuples) {
  if (list.empty()) return "";
  std::string s = "      <" + tag + ">\n";
  for (const DataArray& a : list) {
    if (a.components < 1 || static_cast<long>(a.values.size()) != tuples * a.components)
      throw Error("VTK " + tag + " array '" + a.name + "': " + std::to_string(a.values.size()) + " values for " +
                  std::to_string(tuples) + " tuples of " + std::to_string(a.components) + " components");
    s += float_array(a.name, a.components, a.values.data(), a.values.size());
  }
  return s + "      </" + tag + ">\n";
}

// The characters XML attributes cannot hold as they are.
std::string xml_escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string base64(const unsigned char* bytes, std::size_t size) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < size ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < size ? bytes[i + 2] : 0;
    const std::uint32_t w = (b0 << 16) | (b1 << 8) | b2;
    out += alphabet[(w >> 18) & 63];
    out += alphabet[(w >> 12) & 63];
    out += i + 1 < size ? alphabet[(w >> 6) & 63] : '=';
    out += i + 2 < size ? alphabet[w & 63] : '=';
  }
  return out;
}

std::string vtp_text(const PolyData& d) {
  const long n = d.points.rows(), m = d.triangles.rows();
  std::vector<std::int32_t> connectivity, offsets;
  connectivity.reserve(3 * m);
  offsets.reserve(m);
  for (long f = 0; f < m; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = d.triangles(f, k);
      if (v < 0 || v >= n)
        throw Error("VTK polydata: triangle " + std::to_string(f) + " names point " + std::to_string(v) + " of " +
                    std::to_string(n));
      connectivity.push_back(v);
    }
    offsets.push_back(static_cast<std::int32_t>(3 * (f + 1)));
  }
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      "  <PolyData>\n"
      "    <FieldData>\n";
  const double time = d.time;
  s += float_array("TimeValue", 1, &time, 1, 1);
  s += "    </FieldData>\n";
  s += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
       "NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(m) + "\">\n";
  s += arrays("PointData", d.point_data, n);
  s += arrays("CellData", d.cell_data, m);
  s += "      <Points>\n" + float_array("", 3, d.points.data(), static_cast<std::size_t>(3 * n)) + "      </Points>\n";
  s += "      <Polys>\n" + int_array("connectivity", connectivity) + int_array("offsets", offsets) + "      </Polys>\n";
  s += "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return s;
}

void write_vtp(const std::string& path, const PolyData& data) { core::write_file_atomic(path, vtp_text(data)); }

std::string pvd_text(const std::vector<CollectionEntry>& entries) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const CollectionEntry& e : entries)
    s += "    <DataSet timestep=\"" + num(e.time) + "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
  return s + "  </Collection>\n</VTKFile>\n";
}

void write_pvd(const std::string& path, const std::vector<CollectionEntry>& entries) {
  core::write_file_atomic(path, pvd_text(entries));
}

}  // namespace loom::experiments::vtk
