#pragma once
// PNG files through libpng: 8-bit RGB, written atomically (temporary file, then rename).
#include <string>

#include "loom/experiments/render/image.hpp"

namespace loom::experiments::render {

// Throws loom::Error naming the path when the file cannot be written.
void write_png(const Image& img, const std::string& path);
// Reads any PNG libpng understands, converted to 8-bit RGB (alpha dropped, grey expanded).
// Throws loom::ParseError naming the path for a missing or corrupt file.
Image read_png(const std::string& path);

}  // namespace loom::experiments::render
