#pragma once
// Key paths into JSON documents: `cloths[0].remesh.sizing.size_min`, with `[*]` for every element
// of an array (`cloths[*].remesh.sizing.criteria.compression`). Studies use them to make variants.
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments {

struct KeyPathStep {
  std::string key;  // object key; empty for an array step
  int index = -1;   // array index; -2 for [*]
};

// Throws ConfigError(path) for a malformed path.
std::vector<KeyPathStep> parse_key_path(const std::string& path);

// Sets the value at `path`, creating missing objects on the way. Throws ConfigError naming the
// path when it runs through a non-object, or indexes outside an array. Returns how many places
// were set (more than one with [*]).
int set_by_key_path(core::json& doc, const std::string& path, const core::json& value);

// The value at `path`, or nullptr when any step is missing ([*] not allowed).
const core::json* get_by_key_path(const core::json& doc, const std::string& path);

}  // namespace loom::experiments
