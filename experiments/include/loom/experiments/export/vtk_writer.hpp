#pragma once
// VTK XML files for ParaView: PolyData (.vtp) of triangles with per-point and per-cell arrays,
// stored inline as base64 ("binary" format, little-endian, UInt64 block headers, no compression),
// and collections (.pvd) listing one file per time step. The text is a function of the data only,
// so the same data gives the same bytes. CGAL-free header.
#include <string>
#include <vector>

#include "loom/core/mesh_arrays.hpp"

namespace loom::experiments::vtk {

// One data array: `components` values per tuple (point or cell), tuple after tuple.
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

struct PolyData {
  core::MatX3 points;       // n x 3
  core::MatX3i triangles;   // m x 3, 0-based point indices
  std::vector<DataArray> point_data, cell_data;
  double time = 0;          // s: written as the FieldData array TimeValue
};

// The .vtp text. Throws loom::Error naming the array whose size does not match its tuples.
std::string vtp_text(const PolyData& data);
// vtp_text written atomically (core::write_file_atomic).
void write_vtp(const std::string& path, const PolyData& data);

// One time step of a collection: the file (relative to the .pvd) and its time.
struct CollectionEntry {
  double time = 0;  // s
  std::string file;
};
std::string pvd_text(const std::vector<CollectionEntry>& entries);
void write_pvd(const std::string& path, const std::vector<CollectionEntry>& entries);

// Standard base64 (RFC 4648, with padding) of `size` bytes.
std::string base64(const unsigned char* bytes, std::size_t size);

}  // namespace loom::experiments::vtk
