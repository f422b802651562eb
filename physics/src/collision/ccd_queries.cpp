// Exact parsing of the CCD benchmark CSV files (see ccd_queries.hpp).
#include "loom/physics/collision/ccd_queries.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmpxx.h>

#include "loom/core/errors.hpp"

namespace fs = std::filesystem;

namespace loom::physics::collision {
namespace {

mpz_class parse_integer(const std::string& text, const std::string& file, int line, int column) {
  std::string s = text;
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  std::size_t start = s.find_first_not_of(" \t");
  s = start == std::string::npos ? "" : s.substr(start);
  bool ok = !s.empty();
  for (std::size_t i = 0; ok && i < s.size(); ++i)
    ok = std::isdigit(static_cast<unsigned char>(s[i])) || (i == 0 && s[i] == '-' && s.size() > 1);
  if (!ok) throw ParseError(file, line, "column " + std::to_string(column) + ": expected an integer, got '" + text + "'");
  return mpz_class(s, 10);
}

// num/den as a double, exactly: the denominator must be a positive power of two and the value
// representable.
double exact_double(const mpz_class& num, const mpz_class& den, const std::string& file, int line, int column) {
  if (sgn(den) <= 0 || mpz_popcount(den.get_mpz_t()) != 1)
    throw ParseError(file, line, "column " + std::to_string(column + 1) + ": denominator " + den.get_str() +
                                     " is not a positive power of two");
  mpq_class q(num, den);
  q.canonicalize();
  const double d = q.get_d();
  if (!std::isfinite(d) || mpq_class(d) != q)
    throw ParseError(file, line, "column " + std::to_string(column) + ": " + num.get_str() + "/" + den.get_str() +
                                     " is not exactly a double");
  return d;
}

}  // namespace

QueryKind query_kind_from_path(const std::string& path) {
  for (const auto& part : fs::path(path)) {
    if (part == "vertex-face") return QueryKind::VertexFace;
    if (part == "edge-edge") return QueryKind::EdgeEdge;
  }
  throw ParseError(path, 0, "cannot tell the query kind: expected a 'vertex-face' or 'edge-edge' folder in the path");
}

std::vector<CcdQuery> read_ccd_queries(const std::string& path, QueryKind kind) {
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::vector<CcdQuery> queries;
  CcdQuery current;
  current.kind = kind;
  int row = 0, line_no = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (cells.size() != 7)
      throw ParseError(path, line_no, "expected 7 comma-separated integers, got " + std::to_string(cells.size()));
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c) {
      const mpz_class num = parse_integer(cells[2 * c], path, line_no, 2 * c + 1);
      const mpz_class den = parse_integer(cells[2 * c + 1], path, line_no, 2 * c + 2);
      p[c] = exact_double(num, den, path, line_no, 2 * c + 1);
    }
    const mpz_class truth = parse_integer(cells[6], path, line_no, 7);
    if (truth != 0 && truth != 1)
      throw ParseError(path, line_no, "column 7: ground truth must be 0 or 1, got " + truth.get_str());
    if (row == 0) {
      current.line = line_no;
      current.collides = truth == 1;
    } else if (current.collides != (truth == 1)) {
      throw ParseError(path, line_no, "column 7: ground truth differs from the query's first row (line " +
                                          std::to_string(current.line) + ")");
    }
    current.points[row] = p;
    if (++row == 8) {
      queries.push_back(current);
      row = 0;
    }
  }
  if (row != 0)
    throw ParseError(path, line_no, "incomplete query: " + std::to_string(row) + " of 8 rows (started at line " +
                                        std::to_string(current.line) + ")");
  return queries;
}

std::vector<std::string> find_query_files(const std::vector<std::string>& roots) {
  std::vector<std::string> files;
  for (const auto& root : roots) {
    if (!fs::exists(root)) throw Error("no such file or folder: " + root);
    if (fs::is_regular_file(root)) {
      files.push_back(root);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(root))
      if (entry.is_regular_file() && entry.path().extension() == ".csv") found.push_back(entry.path().string());
    std::sort(found.begin(), found.end());  // directory order is not reproducible
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

CcdResult run_query(const CcdQuery& q, const CcdParams& params) {
  const auto& x = q.points;
  if (q.kind == QueryKind::VertexFace)
    return vertex_face_ccd(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], params);
  return edge_edge_ccd(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], params);
}

}  // namespace loom::physics::collision
