#pragma once
// Errors thrown at Loom's boundaries (files, configuration, user input, failed solves).
// Every message says what went wrong and where (file and line, key path, element id).
// Library code throws these; only the command line turns them into exit codes.
#include <stdexcept>
#include <string>

namespace loom {

// Base of every Loom error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file that cannot be read or parsed: the message carries `file:line: ...`.
class ParseError : public Error {
 public:
  ParseError(const std::string& file, int line, const std::string& what)
      : Error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what),
        file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

// A mesh that parses but cannot be a cloth (non-manifold, inverted material triangle, seams...).
class MeshError : public Error {
 public:
  using Error::Error;
};

// A remesh that cannot be carried out: a non-finite sizing tensor, a split loop that did not
// reach a valid mesh within its round cap; the message names the face or edge.
class RemeshError : public Error {
 public:
  using Error::Error;
};

// A configuration value that is unknown, of the wrong type or out of range: carries the key path.
class ConfigError : public Error {
 public:
  ConfigError(const std::string& key_path, const std::string& what)
      : Error(key_path + ": " + what), key_path_(key_path) {}
  const std::string& key_path() const { return key_path_; }

 private:
  std::string key_path_;
};

// A numerical failure during simulation (singular system, NaN, solver that did not converge).
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace loom
