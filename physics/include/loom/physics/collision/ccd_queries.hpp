#pragma once
// Reading the CCD benchmark queries (Wang et al. 2021 format, ../shared/data/ccd-queries/README.md):
// 8 rows of `xnum,xden,ynum,yden,znum,zden,truth` per query, rationals with power-of-two
// denominators, each converted exactly to a double. CGAL-free.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "loom/physics/collision/ccd.hpp"

namespace loom::physics::collision {

enum class QueryKind { VertexFace, EdgeEdge };

struct CcdQuery {
  QueryKind kind = QueryKind::VertexFace;
  // Row order of the file: VF v, f0, f1, f2 at t0 then at t1; EE ea0, ea1, eb0, eb1 at t0 then t1.
  std::array<Eigen::Vector3d, 8> points;
  bool collides = false;  // ground truth
  int line = 0;           // first line of the query in its file
};

// The kind from the folder name: a path component `vertex-face` or `edge-edge`; throws ParseError.
QueryKind query_kind_from_path(const std::string& path);
// Parses one CSV file; throws ParseError (file:line) on any malformed row.
std::vector<CcdQuery> read_ccd_queries(const std::string& path, QueryKind kind);
// Every *.csv under the given folders (recursively; a file argument is taken as is), sorted.
std::vector<std::string> find_query_files(const std::vector<std::string>& roots);
// Runs the matching CCD test on a query.
CcdResult run_query(const CcdQuery& q, const CcdParams& params = {});

}  // namespace loom::physics::collision
