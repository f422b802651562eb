#include "loom/core/params_io.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace loom::core {

std::string Range::describe() const {
  auto num = [](double d) {
    if (std::isinf(d)) return std::string(d > 0 ? "inf" : "-inf");
    std::ostringstream os;
    os << d;
    return os.str();
  };
  if (std::isinf(lo) && std::isinf(hi)) return "";
  return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open || std::isinf(hi) ? ")" : "]");
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // d[i][j]: distance between the first i letters of a and the first j of b.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string closest_key(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : known) {
    std::size_t d = edit_distance(key, k);
    if (d < best_d || (d == best_d && k < best)) best_d = d, best = k;
  }
  // Close means at most a third of the key's letters changed (and at least one allowed).
  std::size_t limit = std::max<std::size_t>(2, (key.size() + 2) / 3);
  return best_d <= limit ? best : std::string();
}

std::string json_type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string (" + j.dump() + ")";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number (" + j.dump() + ")";
    default: return "an unsupported value";
  }
}

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

json parse_json_text(const std::string& text, const std::string& file, bool allow_comments) {
  try {
    return json::parse(text, nullptr, true, allow_comments);
  } catch (const json::parse_error& e) {
    std::size_t byte = std::min<std::size_t>(e.byte, text.size());
    int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(byte > 0 ? byte - 1 : 0), '\n'));
    std::string msg = e.what();
    auto pos = msg.find("syntax error");
    throw ParseError(file, line, "invalid JSON: " + (pos == std::string::npos ? msg : msg.substr(pos)));
  }
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw ParseError(path, 0, "not a regular file (a directory, device or pipe)");
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json read_json_file(const std::string& path, bool allow_comments) {
  return parse_json_text(read_text_file(path), path, allow_comments);
}

}  // namespace loom::core
