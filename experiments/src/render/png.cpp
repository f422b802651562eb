#include "loom/experiments/render/png.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "loom/core/errors.hpp"

namespace loom::experiments::render {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// libpng is C: it reports errors by longjmp. The two functions below hold no C++ objects with
// destructors between setjmp and the libpng calls, so the jump is well-defined; they return
// false with libpng's message in `err`.
constexpr std::size_t kErrLen = 256;
constexpr int kMaxSide = 16384;  // pixels, as for Image

void on_png_error(png_structp png, png_const_charp msg) {
  char* err = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(err, kErrLen, "%s", msg ? msg : "unknown libpng error");
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

bool write_rows(std::FILE* f, const Image& img, char* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, on_png_error, on_png_warning);
  if (!png) return std::snprintf(err, kErrLen, "libpng init failed"), false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return std::snprintf(err, kErrLen, "libpng init failed"), false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, img.width(), img.height(), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < img.height(); ++y) png_write_row(png, img.pixel(0, y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool read_rows(std::FILE* f, std::vector<std::uint8_t>* rgb, int* w, int* h, char* err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, err, on_png_error, on_png_warning);
  if (!png) return std::snprintf(err, kErrLen, "libpng init failed"), false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return std::snprintf(err, kErrLen, "libpng init failed"), false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  *w = static_cast<int>(png_get_image_width(png, info));
  *h = static_cast<int>(png_get_image_height(png, info));
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (depth == 16) png_set_strip_16(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<png_size_t>(3) * static_cast<png_size_t>(*w)) {
    std::snprintf(err, kErrLen, "unsupported PNG layout");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (*w <= 0 || *h <= 0 || *w > kMaxSide || *h > kMaxSide) {
    std::snprintf(err, kErrLen, "image size %dx%d is out of range", *w, *h);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  rgb->resize(static_cast<std::size_t>(3) * *w * *h);
  for (int pass = 0; pass < passes; ++pass)  // interlaced files revisit every row once per pass
    for (int y = 0; y < *h; ++y) png_read_row(png, rgb->data() + static_cast<std::size_t>(3) * *w * y, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const Image& img, const std::string& path) {
  if (img.width() <= 0 || img.height() <= 0) throw Error("write_png " + path + ": empty image");
  const std::string tmp = path + ".tmp";
  char err[kErrLen] = {0};
  {
    FilePtr f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw Error("cannot write " + tmp + " (does the folder exist?)");
    if (!write_rows(f.get(), img, err)) throw Error("cannot write PNG " + path + ": " + err);
    if (std::fflush(f.get()) != 0) throw Error("write failed for " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename " + tmp + " to " + path);
}

Image read_png(const std::string& path) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw ParseError(path, 0, "cannot open file");
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw ParseError(path, 0, "not a PNG file");
  std::vector<std::uint8_t> rgb;
  int w = 0, h = 0;
  char err[kErrLen] = {0};
  if (!read_rows(f.get(), &rgb, &w, &h, err)) throw ParseError(path, 0, std::string("corrupt PNG: ") + err);
  Image img(w, h);
  img.bytes() = std::move(rgb);
  return img;
}

}  // namespace loom::experiments::render
