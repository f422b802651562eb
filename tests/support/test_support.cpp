#include "test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace loom::test {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int count_lines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

std::vector<std::string> telemetry_untimed(const std::string& run_dir) {
  std::vector<std::string> out;
  std::ifstream in(run_dir + "/telemetry.jsonl");
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    for (const char* timing : {"wall_s", "phases", "collision_seconds", "improve_s"}) j.erase(timing);
    out.push_back(j.dump());
  }
  return out;
}

std::vector<nlohmann::json> read_telemetry(const std::string& run_dir) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run_dir + "/telemetry.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

std::vector<Eigen::Vector3d> obj_vertices(const std::string& path) {
  std::vector<Eigen::Vector3d> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("v ", 0) == 0) {
      std::istringstream ss(line.substr(2));
      Eigen::Vector3d p;
      ss >> p.x() >> p.y() >> p.z();
      out.push_back(p);
    }
  return out;
}

CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CommandResult run_loom(const std::string& args) { return run_command(std::string(LOOM_LOOM_EXE) + " " + args); }

std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "loom";
  for (char& c : name)
    if (c == '/') c = '_';
  fs::path d = fs::temp_directory_path() / ("loom-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write_text(const std::string& dir, const std::string& name, const std::string& text) {
  fs::path p = fs::path(dir) / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string source_dir() { return LOOM_SOURCE_DIR; }

std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* env = std::getenv("LOOM_SEED")) return std::strtoull(env, nullptr, 10);
  return fallback;
}

bool has_violation(const std::vector<core::Violation>& vs, const std::string& kind, const std::string& where_part) {
  for (const auto& v : vs)
    if (v.kind == kind && v.where.find(where_part) != std::string::npos) return true;
  return false;
}

}  // namespace loom::test
