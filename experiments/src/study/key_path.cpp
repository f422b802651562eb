#include "loom/experiments/study/key_path.hpp"

#include <cctype>

namespace loom::experiments {

std::vector<KeyPathStep> parse_key_path(const std::string& path) {
  std::vector<KeyPathStep> steps;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) { throw ConfigError(path, "malformed key path: " + why); };
  if (path.empty()) bad("empty");
  while (i < path.size()) {
    if (path[i] == '[') {
      auto close = path.find(']', i);
      if (close == std::string::npos) bad("unclosed '['");
      std::string inside = path.substr(i + 1, close - i - 1);
      KeyPathStep s;
      if (inside == "*") {
        s.index = -2;
      } else {
        if (inside.empty()) bad("empty index");
        for (char c : inside)
          if (!std::isdigit(static_cast<unsigned char>(c))) bad("index '" + inside + "' is not a number");
        s.index = std::stoi(inside);
      }
      steps.push_back(s);
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
    } else {
      std::size_t end = path.find_first_of(".[", i);
      if (end == std::string::npos) end = path.size();
      KeyPathStep s;
      s.key = path.substr(i, end - i);
      if (s.key.empty()) bad("empty key");
      steps.push_back(s);
      i = end;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) bad("ends with '.'");
      }
    }
  }
  return steps;
}

namespace {
int set_steps(core::json& node, const std::vector<KeyPathStep>& steps, std::size_t k, const std::string& path,
              const core::json& value) {
  if (k == steps.size()) {
    node = value;
    return 1;
  }
  const KeyPathStep& s = steps[k];
  if (!s.key.empty()) {
    if (node.is_null()) node = core::json::object();
    if (!node.is_object()) throw ConfigError(path, "step '" + s.key + "' runs through " + core::json_type_name(node));
    return set_steps(node[s.key], steps, k + 1, path, value);
  }
  if (!node.is_array()) throw ConfigError(path, "an index step runs through " + core::json_type_name(node));
  if (s.index == -2) {
    int n = 0;
    for (auto& e : node) n += set_steps(e, steps, k + 1, path, value);
    return n;
  }
  if (s.index >= static_cast<int>(node.size()))
    throw ConfigError(path, "index " + std::to_string(s.index) + " outside an array of " + std::to_string(node.size()));
  return set_steps(node[static_cast<std::size_t>(s.index)], steps, k + 1, path, value);
}
}  // namespace

int set_by_key_path(core::json& doc, const std::string& path, const core::json& value) {
  return set_steps(doc, parse_key_path(path), 0, path, value);
}

const core::json* get_by_key_path(const core::json& doc, const std::string& path) {
  const core::json* node = &doc;
  for (const auto& s : parse_key_path(path)) {
    if (!s.key.empty()) {
      if (!node->is_object() || !node->contains(s.key)) return nullptr;
      node = &(*node)[s.key];
    } else {
      if (s.index < 0 || !node->is_array() || s.index >= static_cast<int>(node->size())) return nullptr;
      node = &(*node)[static_cast<std::size_t>(s.index)];
    }
  }
  return node;
}

}  // namespace loom::experiments
