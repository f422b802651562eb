#pragma once
// Typed access to ARCSim scene JSON with ARCSim 0.2.1's type rules (ARCSIM_FORMAT.md §1.2):
// an integer field needs an integer literal (or true/false), a real field takes integer, real
// or boolean literals, null or absent means the default, fixed-length vectors must have exactly
// their length. Every key read is recorded so that the keys nobody read can be reported with a
// suggestion (ARCSim ignores them silently; Loom warns). Private to experiments/src/arcsim.
#include <Eigen/Core>
#include <set>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments::arcsim {

// Warnings and refusals collected while reading one scene.
struct ImportLog {
  bool ignore_unsupported = false;
  std::vector<std::string> warnings;
  std::vector<std::string> ignored;  // unsupported features skipped under --ignore-unsupported
  std::string file;                  // the scene file, prefixed to key paths in errors
  void warn(const std::string& key_path, const std::string& what);
  // A feature Loom does not implement: ConfigError naming the key and the feature, or (with
  // ignore_unsupported) recorded in `ignored`.
  void unsupported(const std::string& key_path, const std::string& feature);
  // An input ARCSim would crash on or misread: always a ConfigError.
  [[noreturn]] void reject(const std::string& key_path, const std::string& what) const;
};

// One JSON object of the scene, with the key path that leads to it.
class Object {
 public:
  Object(const core::json& j, std::string path, ImportLog& log);
  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  ImportLog& log() const { return log_; }

  // Present and not null.
  bool has(const std::string& key) const;
  const core::json& raw(const std::string& key);  // marks the key read; has(key) must hold
  void mark(const std::string& key) { read_.insert(key); }

  double real(const std::string& key, double fallback);
  int integer(const std::string& key, int fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);  // required
  // A list of exactly n reals (n = 2, 3, 4); absent or null: `fallback`.
  Eigen::VectorXd vector(const std::string& key, int n, const Eigen::VectorXd& fallback);
  std::vector<int> integers(const std::string& key);  // absent or null: empty (ARCSim's quirk)
  // Array elements (absent or null: none); each element's key path is key[i].
  std::vector<std::pair<std::string, const core::json*>> array(const std::string& key);
  // A nested object (absent or null: an empty one).
  Object object(const std::string& key);

  // Warns about every key of this object that was not read, with the closest read key. `known`
  // are further keys that are valid ARCSim keys but handled elsewhere.
  void finish(const std::vector<std::string>& known = {});

 private:
  const core::json& j_;
  std::string path_;
  ImportLog& log_;
  std::set<std::string> read_;
};

// A number for messages, with enough digits to tell values apart (12 significant).
std::string number(double x);

// The same type rules for a bare value at `path`.
double real_value(const core::json& j, const std::string& path, const ImportLog& log);
int integer_value(const core::json& j, const std::string& path, const ImportLog& log);

}  // namespace loom::experiments::arcsim
