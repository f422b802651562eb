// Reading the CCD benchmark CSV files exactly, errors with file:line, and zero false negatives
// on the shared benchmark queries.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/ccd_queries.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;

namespace {

// One vertex-face query: the vertex falls through the face (truth 1).
std::string falling_vertex_rows() {
  return "1,4,1,4,1,1,1\n"   // v(t0) = (0.25, 0.25, 1)
         "0,1,0,1,0,1,1\n"   // f0
         "1,1,0,1,0,1,1\n"   // f1
         "0,1,1,1,0,1,1\n"   // f2
         "1,4,1,4,-1,1,1\n"  // v(t1) = (0.25, 0.25, -1)
         "0,1,0,1,0,1,1\n"
         "1,1,0,1,0,1,1\n"
         "0,1,1,1,0,1,1\n";
}

std::string expect_parse_error(const std::string& text, const std::string& needle) {
  const std::string dir = loom::test::temp_dir();
  const std::string path = loom::test::write_text(dir, "q.csv", text);
  try {
    col::read_ccd_queries(path, col::QueryKind::VertexFace);
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no ParseError for: " << needle;
  return "";
}

}  // namespace

TEST(CollisionQueries, ParsesExactRationals) {
  const std::string dir = loom::test::temp_dir();
  // 2^-60 and a 53-bit numerator over 2^55: both exactly doubles but not short decimals.
  std::string rows = falling_vertex_rows();
  rows.replace(0, rows.find('\n'), "1,1152921504606846976,9007199254740991,36028797018963968,1,1,1");
  const auto path = loom::test::write_text(dir, "q.csv", rows + falling_vertex_rows());
  const auto qs = col::read_ccd_queries(path, col::QueryKind::VertexFace);
  ASSERT_EQ(qs.size(), 2u);
  EXPECT_EQ(qs[0].points[0].x(), std::ldexp(1.0, -60));
  EXPECT_EQ(qs[0].points[0].y(), std::ldexp(9007199254740991.0, -55));
  EXPECT_EQ(qs[1].line, 9);
  EXPECT_TRUE(qs[1].collides);
  EXPECT_EQ(qs[1].points[4].z(), -1.0);
  EXPECT_TRUE(col::run_query(qs[1]).hit);
}

TEST(CollisionQueries, KindFromFolderName) {
  EXPECT_EQ(col::query_kind_from_path("a/vertex-face/data_0_0.csv"), col::QueryKind::VertexFace);
  EXPECT_EQ(col::query_kind_from_path("a/edge-edge/data_0_0.csv"), col::QueryKind::EdgeEdge);
  EXPECT_THROW(col::query_kind_from_path("a/other/data.csv"), loom::ParseError);
}

TEST(CollisionQueries, MalformedFilesGiveFileAndLine) {
  const std::string good = falling_vertex_rows();
  std::string bad = good;
  bad.replace(bad.find("0,1,0,1,0,1,1\n"), 14, "0,1,0,1,0,1\n");
  EXPECT_NE(expect_parse_error(bad, "expected 7 comma-separated integers").find(":2:"), std::string::npos);
  bad = good;
  bad.replace(bad.find("1,1,0,1,0,1,1\n"), 14, "1,3,0,1,0,1,1\n");
  EXPECT_NE(expect_parse_error(bad, "not a positive power of two").find(":3:"), std::string::npos);
  bad = good;
  bad.replace(bad.find("1,1,0,1,0,1,1\n"), 14, "9007199254740993,1,0,1,0,1,1\n");
  EXPECT_NE(expect_parse_error(bad, "not exactly a double").find(":3:"), std::string::npos);
  bad = good;
  bad.replace(bad.find("0,1,1,1,0,1,1\n"), 14, "0,1,x,1,0,1,1\n");
  EXPECT_NE(expect_parse_error(bad, "expected an integer").find(":4:"), std::string::npos);
  bad = good;
  bad.replace(bad.rfind("0,1,1,1,0,1,1\n"), 14, "0,1,1,1,0,1,0\n");
  EXPECT_NE(expect_parse_error(bad, "ground truth differs").find(":8:"), std::string::npos);
  bad = good;
  bad.replace(bad.find("0,1,0,1,0,1,1\n"), 14, "0,1,0,1,0,1,2\n");
  EXPECT_NE(expect_parse_error(bad, "must be 0 or 1").find(":2:"), std::string::npos);
  EXPECT_NE(expect_parse_error(good.substr(0, good.size() - 14), "incomplete query").find(":7:"), std::string::npos);
  EXPECT_THROW(col::read_ccd_queries("/nonexistent/q.csv", col::QueryKind::EdgeEdge), loom::ParseError);
}

TEST(CollisionQueries, BenchmarkQueriesHaveNoFalseNegatives) {
  const std::string root = loom::test::source_dir() + "/tests/data/ccd-queries";  // MIT, see its LICENSE
  ASSERT_TRUE(std::filesystem::exists(root)) << root;
  const auto files = col::find_query_files({root});
  ASSERT_FALSE(files.empty());
  long queries = 0, positives = 0, false_negatives = 0, false_positives = 0;
  for (const auto& f : files)
    for (const auto& q : col::read_ccd_queries(f, col::query_kind_from_path(f))) {
      const auto r = col::run_query(q);
      ++queries;
      positives += q.collides;
      if (q.collides && !r.hit) ADD_FAILURE() << "false negative " << f << ":" << q.line;
      false_negatives += q.collides && !r.hit;
      false_positives += !q.collides && r.hit;
    }
  EXPECT_EQ(false_negatives, 0);
  EXPECT_GT(positives, 0);
  // A conservative test may report near misses, but not most of the non-colliding queries.
  EXPECT_LT(false_positives, (queries - positives) / 20);
  std::cout << "queries " << queries << " positives " << positives << " false positives " << false_positives << "\n";
}
