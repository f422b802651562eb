// `loom ccd`: the summary line, exit codes, and file:line errors for malformed query files.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string last_line(const std::string& out) {
  std::string s = out;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s.substr(s.rfind('\n') == std::string::npos ? 0 : s.rfind('\n') + 1);
}

// A vertex falling through a face, truth column `truth`.
std::string vertex_face_query(int truth) {
  const std::string rows[8] = {"1,4,1,4,1,1", "0,1,0,1,0,1", "1,1,0,1,0,1", "0,1,1,1,0,1",
                               "1,4,1,4,-1,1", "0,1,0,1,0,1", "1,1,0,1,0,1", "0,1,1,1,0,1"};
  std::string text;
  for (const auto& r : rows) text += r + "," + std::to_string(truth) + "\n";
  return text;
}

}  // namespace

TEST(CcdCli, BenchmarkQueriesHaveNoFalseNegatives) {
  const std::string root = loom::test::source_dir() + "/tests/data/ccd-queries";
  ASSERT_TRUE(fs::exists(root)) << root;
  const auto r = loom::test::run_loom("ccd " + root);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::smatch m;
  const std::string line = last_line(r.out);
  ASSERT_TRUE(std::regex_match(line, m, std::regex(R"(queries=(\d+) positives=(\d+) false_negatives=(\d+) false_positives=(\d+) us_per_query=([0-9.]+))")))
      << line;
  EXPECT_EQ(std::stol(m[1]), 5029);
  EXPECT_EQ(std::stol(m[2]), 329);
  EXPECT_EQ(std::stol(m[3]), 0);
}

TEST(CcdCli, CountsAndExitCodeOnConstructedQueries) {
  const std::string dir = loom::test::temp_dir();
  fs::create_directories(dir + "/scene/vertex-face");
  loom::test::write_text(dir + "/scene/vertex-face", "a.csv", vertex_face_query(1) + vertex_face_query(1));
  auto r = loom::test::run_loom("ccd " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(last_line(r.out).substr(0, 56), "queries=2 positives=2 false_negatives=0 false_positives=") << r.out;
  // The same collision labelled as a miss is a false positive, not an error.
  loom::test::write_text(dir + "/scene/vertex-face", "b.csv", vertex_face_query(0));
  r = loom::test::run_loom("ccd " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(last_line(r.out).find("queries=3 positives=2 false_negatives=0 false_positives=1 "), std::string::npos)
      << r.out;
  // A query labelled as a collision that the test (rightly) rejects is counted as a false
  // negative and makes the run fail with exit code 1.
  std::string miss = vertex_face_query(1);
  for (std::size_t at = 0; (at = miss.find("1,4,1,4,", at)) != std::string::npos; at += 8) miss.replace(at, 8, "2,1,1,4,");
  loom::test::write_text(dir + "/scene/vertex-face", "c.csv", miss);
  r = loom::test::run_loom("ccd " + dir);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("FALSE NEGATIVE " + dir + "/scene/vertex-face/c.csv:1"), std::string::npos) << r.out;
  EXPECT_NE(last_line(r.out).find("queries=4 positives=3 false_negatives=1 false_positives=1 "), std::string::npos)
      << r.out;
}

TEST(CcdCli, MalformedCsvGivesFileAndLine) {
  const std::string dir = loom::test::temp_dir();
  fs::create_directories(dir + "/vertex-face");
  std::string text = vertex_face_query(1);
  text.replace(text.find("1,1,0,1,0,1,1"), 13, "1,3,0,1,0,1,1");  // line 3: denominator 3
  const auto path = loom::test::write_text(dir + "/vertex-face", "bad.csv", text);
  const auto r = loom::test::run_loom("ccd " + dir);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path + ":3:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("power of two"), std::string::npos) << r.out;
}

TEST(CcdCli, UsageAndMissingFolder) {
  auto r = loom::test::run_loom("ccd");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("usage: loom ccd"), std::string::npos) << r.out;
  r = loom::test::run_loom("ccd /nonexistent/folder");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("no such file or folder: /nonexistent/folder"), std::string::npos) << r.out;
  r = loom::test::run_loom("ccd --bogus x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown option"), std::string::npos) << r.out;
}
