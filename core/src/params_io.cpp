#include "loom/core/params_io.hpp"

#include <algorithm>
#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "loom/core/format.hpp"

namespace loom::core {

std::string Range::describe() const {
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
    case json::value_t::array: return "an array of " + std::to_string(j.size());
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

namespace {

int line_at(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(byte), '\n'));
}

// A second look at text that nlohmann::json has parsed (or stopped on with a number overflow):
// it walks the structure with line numbers and key paths, which the library does not report,
// to refuse what the library accepts silently (a repeated key, where the last one would win)
// and to place what it refuses without a position (a number beyond a double's range).
class JsonScanner {
 public:
  JsonScanner(const std::string& text, const std::string& file, bool allow_comments)
      : t_(text), file_(file), comments_(allow_comments) {
    for (std::size_t k = 0; k < t_.size(); ++k)
      if (t_[k] == '\n') newlines_.push_back(k);
  }

  void run() {
    skip();
    if (i_ < t_.size()) value("");
  }

 private:
  struct Frame {
    std::size_t index = 0;                // next array element
    std::map<std::string, int> key_line;  // object keys seen so far, with their lines
  };

  void skip() {
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++i_;
      } else if (comments_ && c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '/') {
        while (i_ < t_.size() && t_[i_] != '\n') ++i_;
      } else if (comments_ && c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '*') {
        const std::size_t end = t_.find("*/", i_ + 2);
        i_ = end == std::string::npos ? t_.size() : end + 2;
      } else {
        return;
      }
    }
  }
  // The raw text of a string literal starting at i_ (at its quote), escapes kept.
  std::string string_token() {
    std::size_t j = i_ + 1;
    while (j < t_.size() && t_[j] != '"') j += t_[j] == '\\' ? 2 : 1;
    std::string s = t_.substr(i_ + 1, std::min(j, t_.size()) - i_ - 1);
    i_ = std::min(j + 1, t_.size());
    return s;
  }
  void number(const std::string& path) {
    const std::size_t start = i_;
    while (i_ < t_.size() && t_[i_] != '\0' && std::strchr("+-0123456789.eE", t_[i_])) ++i_;
    const std::string tok = t_.substr(start, i_ - start);
    if (!std::isfinite(std::strtod(tok.c_str(), nullptr)))
      throw ParseError(file_, line(start),
                       (path.empty() ? std::string("the value ") : path + ": the number ") + tok +
                           " is out of range (a double holds magnitudes up to about 1.8e308)");
  }
  void value(const std::string& path) {
    skip();
    if (i_ >= t_.size()) return;
    const char c = t_[i_];
    if (c == '{' || c == '[') {
      container(path, c == '{');
    } else if (c == '"') {
      string_token();
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      number(path);
    } else {
      while (i_ < t_.size() && std::isalpha(static_cast<unsigned char>(t_[i_]))) ++i_;  // true, false, null
    }
  }
  void container(const std::string& path, bool object) {
    Frame f;
    ++i_;
    for (;;) {
      skip();
      if (i_ >= t_.size()) return;
      if (t_[i_] == (object ? '}' : ']')) {
        ++i_;
        return;
      }
      if (t_[i_] == ',') {
        ++i_;
        continue;
      }
      if (object) {
        if (t_[i_] != '"') return;  // not JSON: the library has reported it already
        const int at = line(i_);
        const std::string key = string_token();
        const std::string child = child_path(path, key);
        auto [it, fresh] = f.key_line.emplace(key, at);
        if (!fresh)
          throw ParseError(file_, at,
                           "duplicate key '" + child + "' (first at line " + std::to_string(it->second) +
                               ", again at line " + std::to_string(at) + "): each key may appear only once");
        skip();
        if (i_ < t_.size() && t_[i_] == ':') ++i_;
        value(child);
      } else {
        value(path + "[" + std::to_string(f.index++) + "]");
      }
    }
  }

  int line(std::size_t byte) const {
    return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), byte) - newlines_.begin());
  }

  const std::string& t_;
  const std::string& file_;
  bool comments_;
  std::vector<std::size_t> newlines_;
  std::size_t i_ = 0;
};

}  // namespace

json parse_json_text(const std::string& text, const std::string& file, bool allow_comments) {
  json j;
  try {
    j = json::parse(text, nullptr, true, allow_comments);
  } catch (const json::parse_error& e) {
    std::size_t byte = std::min<std::size_t>(e.byte, text.size());
    int line = line_at(text, byte > 0 ? byte - 1 : 0);
    std::string msg = e.what();
    auto pos = msg.find("syntax error");
    throw ParseError(file, line, "invalid JSON: " + (pos == std::string::npos ? msg : msg.substr(pos)));
  } catch (const json::out_of_range&) {
    // a number beyond a double's range (1e999): the scanner names its line and key path
    JsonScanner(text, file, allow_comments).run();
    throw ParseError(file, 0, "a number is out of range (a double holds magnitudes up to about 1.8e308)");
  }
  JsonScanner(text, file, allow_comments).run();
  return j;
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
