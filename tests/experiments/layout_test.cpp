// The module boundaries of ARCHITECTURE.md, checked on the sources: physics never includes CGAL
// or remesh, remesh never includes physics, core depends on nothing of Loom's, and library code
// never calls exit() or writes to std::cout / std::cerr.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<std::pair<std::string, std::string>> sources(const std::string& module) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : fs::recursive_directory_iterator(loom::test::source_dir() + "/" + module)) {
    auto ext = e.path().extension();
    if (ext != ".cpp" && ext != ".hpp") continue;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    out.emplace_back(e.path().string(), ss.str());
  }
  return out;
}
void expect_none(const std::string& module, const std::regex& re, const std::string& what) {
  auto files = sources(module);
  ASSERT_FALSE(files.empty()) << module;
  for (const auto& [path, text] : files) EXPECT_FALSE(std::regex_search(text, re)) << path << " " << what;
}
}  // namespace

TEST(Layout, PhysicsSeesNoCgalAndNoRemesh) {
  expect_none("physics", std::regex(R"(#include\s*[<"](CGAL/|loom/remesh/|loom/experiments/))"), "includes CGAL, remesh or experiments");
  expect_none("physics", std::regex(R"(#include\s*[<"]loom/core/cloth_mesh\.hpp)"), "includes the CGAL mesh");
}

TEST(Layout, RemeshSeesNoPhysics) {
  expect_none("remesh", std::regex(R"(#include\s*[<"]loom/(physics|experiments)/)"), "includes physics or experiments");
}

TEST(Layout, CoreDependsOnNothingOfLoom) {
  expect_none("core", std::regex(R"(#include\s*[<"]loom/(remesh|physics|experiments)/)"), "includes a later module");
}

TEST(Layout, LibrariesNeitherExitNorPrint) {
  std::regex bad(R"((^|[^_a-zA-Z0-9.>:])(exit|abort)\s*\(|std::(exit|abort)\s*\(|std::(cout|cerr|clog)\s*<<|(^|[^_a-zA-Z0-9])printf\s*\()");
  for (const char* m : {"core", "remesh", "physics"}) expect_none(m, bad, "exits or prints");
  // In experiments only the command line (src/cli) and main.cpp print.
  for (const auto& [path, text] : sources("experiments")) {
    if (path.find("/src/cli/") != std::string::npos || path.find("main.cpp") != std::string::npos) continue;
    EXPECT_FALSE(std::regex_search(text, bad)) << path << " exits or prints";
  }
}
