#pragma once
// Parameters as plain structs, read from and written to JSON by one field list per struct.
//
// Each parameter struct P has a function `template <class V> void visit(V& v, P& p)` that names
// every field once: `v.field("size_min", p.size_min, Range::positive(), "m", "smallest edge")`.
// The same list drives reading (strict: unknown keys are rejected with the closest known key
// suggested, types and ranges are checked, every message carries the key path), writing the
// resolved configuration, and the parameter documentation (`loom params`).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::core {

using json = nlohmann::ordered_json;

// Closed or open numeric interval used to validate a field.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range nonnegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  static Range at_least(double a) { return {a, std::numeric_limits<double>::infinity(), false, false}; }
  bool contains(double x) const {
    if (std::isnan(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    if (hi_open ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
  std::string describe() const;
};

// Edit distance with adjacent transpositions (optimal string alignment), for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The closest of `known` to `key`, or "" when nothing is close.
std::string closest_key(const std::string& key, const std::vector<std::string>& known);
std::string json_type_name(const json& j);
std::string child_path(const std::string& path, const std::string& key);

// Reads one JSON object into a struct. Every field that the struct's visit() names is known;
// finish() rejects any other key. Absent keys keep the struct's default.
class JsonReadVisitor {
 public:
  static constexpr bool reading = true;
  static constexpr bool writing = false;
  JsonReadVisitor(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object())
      throw ConfigError(path_.empty() ? "(top level)" : path_,
                        "expected an object, got " + json_type_name(j_));
  }

  void field(const char* key, double& v, Range r, const char* unit, const char* doc) {
    if (const json* x = find(key)) {
      // "inf" and "-inf": how the resolved configuration writes infinities (JSON has none).
      const bool inf_text = x->is_string() && (*x == "inf" || *x == "-inf");
      if (!x->is_number() && !inf_text) type_error(key, "a number", *x);
      double d = inf_text ? (*x == "inf" ? 1.0 : -1.0) * std::numeric_limits<double>::infinity() : x->get<double>();
      if (!r.contains(d))
        throw ConfigError(child_path(path_, key), "value " + x->dump() + " is out of range " + r.describe() +
                                                      (unit && *unit ? std::string(" ") + unit : ""));
      v = d;
    }
  }
  void field(const char* key, int& v, Range r, const char* unit, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_number_integer()) type_error(key, "an integer", *x);
      // An int field holds at most 2^31 - 1: the range in the message is the one really enforced.
      Range eff = r;
      eff.lo = std::max(r.lo, static_cast<double>(std::numeric_limits<int>::min()));
      eff.hi = std::min(r.hi, static_cast<double>(std::numeric_limits<int>::max()));
      const bool fits = x->is_number_unsigned() ? x->get<unsigned long long>() <= static_cast<unsigned long long>(eff.hi)
                                                : eff.contains(static_cast<double>(x->get<long long>()));
      if (!fits || !eff.contains(x->get<double>()))
        throw ConfigError(child_path(path_, key), "value " + x->dump() + " is out of range " + eff.describe());
      v = static_cast<int>(x->get<long long>());
    }
  }
  void field(const char* key, bool& v, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_boolean()) type_error(key, "true or false", *x);
      v = x->get<bool>();
    }
  }
  void field(const char* key, std::string& v, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_string()) type_error(key, "a string", *x);
      v = x->get<std::string>();
    }
  }
  void field(const char* key, Eigen::Vector3d& v, const char* unit, const char* doc) {
    if (const json* x = find(key)) v = vec<3>(key, *x);
  }
  void field(const char* key, Eigen::Vector2d& v, const char* unit, const char* doc) {
    if (const json* x = find(key)) v = vec<2>(key, *x);
  }
  void field(const char* key, std::vector<int>& v, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_array()) type_error(key, "an array of integers", *x);
      v.clear();
      for (std::size_t i = 0; i < x->size(); ++i) {
        if (!(*x)[i].is_number_integer())
          throw ConfigError(child_path(path_, key) + "[" + std::to_string(i) + "]",
                            "expected an integer, got " + json_type_name((*x)[i]));
        v.push_back((*x)[i].get<int>());
      }
    }
  }
  void field(const char* key, std::vector<double>& v, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_array()) type_error(key, "an array of numbers", *x);
      v.clear();
      for (std::size_t i = 0; i < x->size(); ++i) {
        if (!(*x)[i].is_number() || !std::isfinite((*x)[i].get<double>()))
          throw ConfigError(child_path(path_, key) + "[" + std::to_string(i) + "]",
                            "expected a finite number, got " + json_type_name((*x)[i]));
        v.push_back((*x)[i].get<double>());
      }
    }
  }
  void field(const char* key, std::vector<std::string>& v, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_array()) type_error(key, "an array of strings", *x);
      v.clear();
      for (std::size_t i = 0; i < x->size(); ++i) {
        if (!(*x)[i].is_string())
          throw ConfigError(child_path(path_, key) + "[" + std::to_string(i) + "]",
                            "expected a string, got " + json_type_name((*x)[i]));
        v.push_back((*x)[i].get<std::string>());
      }
    }
  }
  // Free-form JSON (validated by the caller, e.g. study overrides checked against the scene).
  void field(const char* key, json& v, const char* doc) {
    if (const json* x = find(key)) v = *x;
  }
  // An enumeration written as one of the given strings.
  template <class E>
  void choice(const char* key, E& e, const std::vector<std::pair<const char*, E>>& names, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_string()) type_error(key, "a string", *x);
      std::string s = x->get<std::string>();
      std::vector<std::string> options;
      for (const auto& [n, val] : names) {
        if (s == n) {
          e = val;
          return;
        }
        options.push_back(n);
      }
      std::string list;
      for (const auto& o : options) list += (list.empty() ? "" : ", ") + ("'" + o + "'");
      std::string near = closest_key(s, options);
      throw ConfigError(child_path(path_, key), "unknown value '" + s + "' (one of " + list + ")" +
                                                    (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  }
  // A nested object.
  template <class T>
  void object(const char* key, T& sub, const char* doc) {
    if (const json* x = find(key)) {
      JsonReadVisitor child(*x, child_path(path_, key));
      visit(child, sub);
      child.finish();
    }
  }
  // A list of objects.
  template <class T>
  void list(const char* key, std::vector<T>& items, const char* doc) {
    if (const json* x = find(key)) {
      if (!x->is_array()) type_error(key, "an array", *x);
      items.clear();
      for (std::size_t i = 0; i < x->size(); ++i) {
        T item{};
        JsonReadVisitor child((*x)[i], child_path(path_, key) + "[" + std::to_string(i) + "]");
        visit(child, item);
        child.finish();
        items.push_back(std::move(item));
      }
    }
  }
  // Cross-field validation: fails with the key path when `ok` is false. The failure is raised by
  // finish(), after unknown keys (a misspelt key is the likelier cause of a failed check).
  void check(bool ok, const char* key, const std::string& what) {
    if (!ok && pending_key_.empty()) pending_key_ = child_path(path_, key), pending_what_ = what;
  }
  bool has(const char* key) const { return j_.contains(key); }

  // Rejects keys that visit() did not name, suggesting the closest known key.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (known_.count(it.key())) continue;
      std::vector<std::string> k(known_.begin(), known_.end());
      std::string near = closest_key(it.key(), k);
      throw ConfigError(child_path(path_, it.key()),
                        "unknown key" + (near.empty() ? std::string() : "; did you mean '" + near + "'?"));
    }
    if (!pending_key_.empty()) throw ConfigError(pending_key_, pending_what_);
  }
  const std::string& path() const { return path_; }

 private:
  const json* find(const char* key) {
    known_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  [[noreturn]] void type_error(const char* key, const char* expected, const json& got) const {
    throw ConfigError(child_path(path_, key), std::string("expected ") + expected + ", got " + json_type_name(got));
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const char* key, const json& x) const {
    if (!x.is_array() || x.size() != N) {
      throw ConfigError(child_path(path_, key), "expected an array of " + std::to_string(N) +
                                                    " numbers, got " + json_type_name(x));
    }
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!x[i].is_number() || !std::isfinite(x[i].get<double>()))
        throw ConfigError(child_path(path_, key) + "[" + std::to_string(i) + "]", "expected a finite number");
      out[i] = x[i].get<double>();
    }
    return out;
  }

  const json& j_;
  std::string path_;
  std::set<std::string> known_;
  std::string pending_key_, pending_what_;
};

// Writes a struct's fields (the resolved configuration).
class JsonWriteVisitor {
 public:
  static constexpr bool reading = false;
  static constexpr bool writing = true;
  json out = json::object();

  void field(const char* key, double& v, Range, const char*, const char*) { out[key] = finite_or_string(v); }
  void field(const char* key, int& v, Range, const char*, const char*) { out[key] = v; }
  void field(const char* key, bool& v, const char*) { out[key] = v; }
  void field(const char* key, std::string& v, const char*) { out[key] = v; }
  void field(const char* key, Eigen::Vector3d& v, const char*, const char*) { out[key] = {v.x(), v.y(), v.z()}; }
  void field(const char* key, Eigen::Vector2d& v, const char*, const char*) { out[key] = {v.x(), v.y()}; }
  void field(const char* key, std::vector<int>& v, const char*) { out[key] = v; }
  void field(const char* key, json& v, const char*) { out[key] = v; }
  void field(const char* key, std::vector<std::string>& v, const char*) { out[key] = v; }
  void field(const char* key, std::vector<double>& v, const char*) { out[key] = v; }
  template <class E>
  void choice(const char* key, E& e, const std::vector<std::pair<const char*, E>>& names, const char*) {
    for (const auto& [n, val] : names)
      if (val == e) out[key] = n;
  }
  template <class T>
  void object(const char* key, T& sub, const char*) {
    JsonWriteVisitor w;
    visit(w, sub);
    out[key] = std::move(w.out);
  }
  template <class T>
  void list(const char* key, std::vector<T>& items, const char*) {
    json a = json::array();
    for (auto& it : items) {
      JsonWriteVisitor w;
      visit(w, it);
      a.push_back(std::move(w.out));
    }
    out[key] = std::move(a);
  }
  void check(bool, const char*, const std::string&) const {}
  bool has(const char*) const { return true; }

 private:
  static json finite_or_string(double v) {
    if (std::isfinite(v)) return v;
    return std::isnan(v) ? json("nan") : json(v > 0 ? "inf" : "-inf");
  }
};

// Parameter documentation: one line per field, `key.path  default  unit  range  doc`.
class DocVisitor {
 public:
  static constexpr bool reading = false;
  static constexpr bool writing = false;
  explicit DocVisitor(std::string prefix = "") : prefix_(std::move(prefix)) {}
  std::vector<std::string> lines;

  void field(const char* key, double& v, Range r, const char* unit, const char* doc) {
    add(key, std::isfinite(v) ? json(v).dump() : num(v), unit, r.describe(), doc);
  }
  void field(const char* key, int& v, Range r, const char* unit, const char* doc) {
    add(key, std::to_string(v), unit, r.describe(), doc);
  }
  void field(const char* key, bool& v, const char* doc) { add(key, v ? "true" : "false", "", "", doc); }
  void field(const char* key, std::string& v, const char* doc) { add(key, "\"" + v + "\"", "", "", doc); }
  void field(const char* key, Eigen::Vector3d& v, const char* unit, const char* doc) {
    add(key, json({v.x(), v.y(), v.z()}).dump(), unit, "", doc);
  }
  void field(const char* key, Eigen::Vector2d& v, const char* unit, const char* doc) {
    add(key, json({v.x(), v.y()}).dump(), unit, "", doc);
  }
  void field(const char* key, std::vector<int>& v, const char* doc) { add(key, json(v).dump(), "", "", doc); }
  void field(const char* key, json& v, const char* doc) { add(key, v.dump(), "", "", doc); }
  void field(const char* key, std::vector<std::string>& v, const char* doc) { add(key, json(v).dump(), "", "", doc); }
  void field(const char* key, std::vector<double>& v, const char* doc) { add(key, json(v).dump(), "", "", doc); }
  template <class E>
  void choice(const char* key, E& e, const std::vector<std::pair<const char*, E>>& names, const char* doc) {
    std::string cur, all;
    for (const auto& [n, val] : names) {
      if (val == e) cur = n;
      all += (all.empty() ? "" : "|") + std::string(n);
    }
    add(key, "\"" + cur + "\"", "", all, doc);
  }
  template <class T>
  void object(const char* key, T& sub, const char* doc) {
    DocVisitor d(prefix_ + key + ".");
    visit(d, sub);
    lines.insert(lines.end(), d.lines.begin(), d.lines.end());
  }
  template <class T>
  void list(const char* key, std::vector<T>& items, const char* doc) {
    T item{};
    DocVisitor d(prefix_ + key + "[].");
    visit(d, item);
    lines.push_back(prefix_ + key + "[]  (list)  " + doc);
    lines.insert(lines.end(), d.lines.begin(), d.lines.end());
  }
  void check(bool, const char*, const std::string&) const {}
  bool has(const char*) const { return true; }

 private:
  void add(const char* key, const std::string& def, const char* unit, const std::string& range,
           const char* doc) {
    std::string s = prefix_ + key + "  default " + def;
    if (unit && *unit) s += "  [" + std::string(unit) + "]";
    if (!range.empty()) s += "  " + range;
    s += "  " + std::string(doc);
    lines.push_back(std::move(s));
  }
  std::string prefix_;
};

// Reads a whole struct strictly from `j` (the top level of a file or a nested object).
template <class T>
void read_params(const json& j, T& p, const std::string& path = "") {
  JsonReadVisitor r(j, path);
  visit(r, p);
  r.finish();
}

template <class T>
json params_to_json(const T& p) {
  JsonWriteVisitor w;
  T copy = p;
  visit(w, copy);
  return std::move(w.out);
}

// Parses JSON text; throws ParseError with file and line on a syntax error. With
// `allow_comments`, `//` and `/* */` comments are whitespace (the ARCSim scene and material
// dialect); Loom's own files are strict JSON.
json parse_json_text(const std::string& text, const std::string& file, bool allow_comments = false);
json read_json_file(const std::string& path, bool allow_comments = false);
// A whole text file; ParseError(path, 0) when it is not a regular file or cannot be opened.
std::string read_text_file(const std::string& path);

}  // namespace loom::core
