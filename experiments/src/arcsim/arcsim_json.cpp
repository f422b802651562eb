// ARCSim's JSON type rules (ARCSIM_FORMAT.md §1.2) and the import log.
#include "arcsim_json.hpp"

#include <iomanip>
#include <sstream>

#include "loom/core/errors.hpp"

namespace loom::experiments::arcsim {

namespace {
std::string where(const ImportLog& log, const std::string& key_path) {
  return log.file.empty() ? key_path : log.file + ": " + key_path;
}
std::string describe(const core::json& j) { return core::json_type_name(j); }
}  // namespace

std::string number(double x) {
  std::ostringstream os;
  os << std::setprecision(12) << x;
  return os.str();
}

void ImportLog::warn(const std::string& key_path, const std::string& what) {
  warnings.push_back(where(*this, key_path) + ": " + what);
}

void ImportLog::unsupported(const std::string& key_path, const std::string& feature) {
  if (ignore_unsupported) {
    ignored.push_back(where(*this, key_path) + ": " + feature);
    return;
  }
  throw ConfigError(where(*this, key_path),
                    feature + " is not supported yet (--ignore-unsupported runs without it)");
}

void ImportLog::reject(const std::string& key_path, const std::string& what) const {
  throw ConfigError(where(*this, key_path), what);
}

double real_value(const core::json& j, const std::string& path, const ImportLog& log) {
  if (j.is_boolean()) return j.get<bool>() ? 1.0 : 0.0;
  if (!j.is_number()) log.reject(path, "expected a number, got " + describe(j));
  return j.get<double>();
}

int integer_value(const core::json& j, const std::string& path, const ImportLog& log) {
  if (j.is_boolean()) return j.get<bool>() ? 1 : 0;
  if (j.is_number_float())
    log.reject(path, "expected an integer literal, got " + describe(j) +
                         " (ARCSim reads integer fields only from literals without '.' or 'e')");
  if (!j.is_number_integer()) log.reject(path, "expected an integer, got " + describe(j));
  const auto v = j.get<long long>();
  if (v < -2147483647LL || v > 2147483647LL) log.reject(path, "integer out of range: " + j.dump());
  return static_cast<int>(v);
}

Object::Object(const core::json& j, std::string path, ImportLog& log) : j_(j), path_(std::move(path)), log_(log) {
  if (!j_.is_object() && !j_.is_null()) log_.reject(path_.empty() ? "(top level)" : path_, "expected an object, got " + describe(j_));
}

bool Object::has(const std::string& key) const {
  return j_.is_object() && j_.contains(key) && !j_.at(key).is_null();
}

const core::json& Object::raw(const std::string& key) {
  read_.insert(key);
  return j_.at(key);
}

double Object::real(const std::string& key, double fallback) {
  read_.insert(key);
  if (!has(key)) return fallback;
  return real_value(j_.at(key), key_path(key), log_);
}

int Object::integer(const std::string& key, int fallback) {
  read_.insert(key);
  if (!has(key)) return fallback;
  return integer_value(j_.at(key), key_path(key), log_);
}

bool Object::boolean(const std::string& key, bool fallback) {
  read_.insert(key);
  if (!has(key)) return fallback;
  const core::json& v = j_.at(key);
  if (!v.is_boolean()) log_.reject(key_path(key), "expected true or false, got " + describe(v));
  return v.get<bool>();
}

std::string Object::string(const std::string& key) {
  read_.insert(key);
  if (!has(key)) log_.reject(key_path(key), "missing (required)");
  const core::json& v = j_.at(key);
  if (!v.is_string()) log_.reject(key_path(key), "expected a string, got " + describe(v));
  return v.get<std::string>();
}

Eigen::VectorXd Object::vector(const std::string& key, int n, const Eigen::VectorXd& fallback) {
  read_.insert(key);
  if (!has(key)) return fallback;
  const core::json& v = j_.at(key);
  if (!v.is_array() || static_cast<int>(v.size()) != n)
    log_.reject(key_path(key), "expected a list of exactly " + std::to_string(n) + " numbers, got " +
                                   (v.is_array() ? std::to_string(v.size()) + " elements" : describe(v)));
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out[i] = real_value(v[i], key_path(key) + "[" + std::to_string(i) + "]", log_);
  return out;
}

std::vector<int> Object::integers(const std::string& key) {
  std::vector<int> out;
  for (const auto& [p, e] : array(key)) out.push_back(integer_value(*e, p, log_));
  return out;
}

std::vector<std::pair<std::string, const core::json*>> Object::array(const std::string& key) {
  read_.insert(key);
  std::vector<std::pair<std::string, const core::json*>> out;
  if (!has(key)) return out;
  const core::json& v = j_.at(key);
  if (!v.is_array()) log_.reject(key_path(key), "expected a list, got " + describe(v));
  for (std::size_t i = 0; i < v.size(); ++i) out.emplace_back(key_path(key) + "[" + std::to_string(i) + "]", &v[i]);
  return out;
}

Object Object::object(const std::string& key) {
  read_.insert(key);
  static const core::json null_json;
  if (!has(key)) return Object(null_json, key_path(key), log_);
  return Object(j_.at(key), key_path(key), log_);
}

void Object::finish(const std::vector<std::string>& known) {
  if (!j_.is_object()) return;
  std::vector<std::string> names(read_.begin(), read_.end());
  names.insert(names.end(), known.begin(), known.end());
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (read_.count(it.key())) continue;
    bool is_known = false;
    for (const auto& k : known) is_known = is_known || k == it.key();
    if (is_known) continue;
    const std::string near = core::closest_key(it.key(), names);
    log_.warn(key_path(it.key()), "unknown ARCSim key, ignored as ARCSim ignores it" +
                                      (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
  }
}

}  // namespace loom::experiments::arcsim
