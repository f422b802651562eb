// The corpus of bad inputs (tests/data/bad/*.json): every case runs the `loom` program on hostile
// input and must end with the expected exit code and a message that contains each expected
// fragment, within 2 s and 200 MB (no crash, hang or runaway). A case:
//   {"name": "...", "args": ["check", "@DATA@/obj/bom.obj"], "exit": 2, "output": ["fragment", ...]}
// @DATA@ is tests/data/bad/inputs, @TMP@ a fresh empty folder for the case.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "loom/core/params_io.hpp"
#include "process_support.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;

namespace {

constexpr double kTimeLimitS = 2.0;     // the corpus's promise per case
constexpr long kMemoryLimitMiB = 200;   // peak resident memory per case
constexpr double kKillAfterS = 20.0;    // a case still running then is a hang
constexpr std::size_t kAddressSpaceCap = std::size_t{2} << 30;  // a runaway stops here instead of filling the machine

struct BadCase {
  std::string name;  // manifest:name
  std::vector<std::string> args;
  int exit_code = 2;
  std::vector<std::string> output;
  std::string error;  // a manifest that cannot be read: the case fails with this
};

// gtest prints a case by its name rather than its bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

std::vector<BadCase> load_cases() {
  std::vector<BadCase> cases;
  const fs::path dir = fs::path(loom::test::source_dir()) / "tests/data/bad";
  std::vector<fs::path> manifests;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json") manifests.push_back(e.path());
  std::sort(manifests.begin(), manifests.end());
  for (const fs::path& m : manifests) {
    const std::string stem = m.stem().string();
    try {
      const json j = loom::core::read_json_file(m.string());
      for (const json& c : j.at("cases")) {
        BadCase b;
        b.name = stem + ":" + c.at("name").get<std::string>();
        b.args = c.at("args").get<std::vector<std::string>>();
        b.exit_code = c.at("exit").get<int>();
        if (c.contains("output")) b.output = c["output"].get<std::vector<std::string>>();
        cases.push_back(b);
      }
    } catch (const std::exception& e) {
      BadCase b;
      b.name = stem + ":manifest";
      b.error = m.string() + ": " + e.what();
      cases.push_back(b);
    }
  }
  return cases;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

std::string test_name(const BadCase& c) {
  std::string n;
  for (char ch : c.name) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, FailsClearlyWithinLimits) {
  const BadCase& c = GetParam();
  ASSERT_TRUE(c.error.empty()) << c.error;
  const std::string data = loom::test::source_dir() + "/tests/data/bad/inputs";
  const std::string tmp = loom::test::temp_dir();
  std::vector<std::string> argv = {LOOM_LOOM_EXE};
  std::string shown = "loom";
  for (const std::string& a : c.args) {
    argv.push_back(replace_all(replace_all(a, "@DATA@", data), "@TMP@", tmp));
    shown += " " + argv.back();
  }
  SCOPED_TRACE(shown);
  const auto r = loom::test::run_process(argv, tmp + "/../" + test_name(c) + ".log", kKillAfterS, kAddressSpaceCap);
  ASSERT_FALSE(r.timed_out) << "still running after " << kKillAfterS << " s:\n" << r.output;
  ASSERT_EQ(r.signal, 0) << "ended by signal " << r.signal << " (a crash):\n" << r.output;
  EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
  for (const std::string& f : c.output) EXPECT_NE(r.output.find(f), std::string::npos) << "no '" << f << "' in:\n" << r.output;
  EXPECT_LT(r.wall_s, kTimeLimitS) << r.output;
  EXPECT_LT(r.max_rss_kib / 1024, kMemoryLimitMiB) << r.output;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return test_name(info.param); });

// The corpus is the issue's promise: at least 60 cases.
TEST(BadInputCorpus, HasAtLeastSixtyCases) { EXPECT_GE(load_cases().size(), 60u); }

}  // namespace
