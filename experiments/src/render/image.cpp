#include "loom/experiments/render/image.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::experiments::render {

namespace {
// Largest image side accepted (pixels): guards against a mistyped --size allocating gigabytes.
constexpr int kMaxImageSide = 16384;

std::uint8_t to_byte(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return static_cast<std::uint8_t>(std::lround(v * 255.0));
}
}  // namespace

Colour lerp(const Colour& a, const Colour& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

Image::Image(int width, int height, Colour fill) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (1.." + std::to_string(kMaxImageSide) + " pixels per side)");
  rgb_.resize(3 * static_cast<std::size_t>(width) * height);
  const std::uint8_t r = to_byte(fill.r), g = to_byte(fill.g), b = to_byte(fill.b);
  for (std::size_t i = 0; i < rgb_.size(); i += 3) rgb_[i] = r, rgb_[i + 1] = g, rgb_[i + 2] = b;
}

Colour Image::colour(int x, int y) const {
  const std::uint8_t* p = pixel(x, y);
  return {p[0] / 255.0, p[1] / 255.0, p[2] / 255.0};
}

void Image::set(int x, int y, const Colour& c) {
  if (!contains(x, y)) return;
  std::uint8_t* p = &rgb_[3 * (static_cast<std::size_t>(y) * width_ + x)];
  p[0] = to_byte(c.r), p[1] = to_byte(c.g), p[2] = to_byte(c.b);
}

void Image::blend(int x, int y, const Colour& c, double alpha) {
  if (!contains(x, y)) return;
  set(x, y, lerp(colour(x, y), c, std::clamp(alpha, 0.0, 1.0)));
}

void fill_rect(Image& img, int x0, int y0, int w, int h, const Colour& c) {
  const int xa = std::max(0, x0), ya = std::max(0, y0);
  const int xb = std::min(img.width(), x0 + w), yb = std::min(img.height(), y0 + h);
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) img.set(x, y, c);
}

void stroke_rect(Image& img, int x0, int y0, int w, int h, const Colour& c, int t) {
  fill_rect(img, x0, y0, w, t, c);
  fill_rect(img, x0, y0 + h - t, w, t, c);
  fill_rect(img, x0, y0, t, h, c);
  fill_rect(img, x0 + w - t, y0, t, h, c);
}

void draw_line(Image& img, double x0, double y0, double x1, double y1, const Colour& c, double thickness) {
  // Distance-to-segment coverage over the segment's bounding box: simple and clipped for free.
  const double half = std::max(0.5, 0.5 * thickness);
  const int xa = std::max(0, static_cast<int>(std::floor(std::min(x0, x1) - half - 1)));
  const int xb = std::min(img.width() - 1, static_cast<int>(std::ceil(std::max(x0, x1) + half + 1)));
  const int ya = std::max(0, static_cast<int>(std::floor(std::min(y0, y1) - half - 1)));
  const int yb = std::min(img.height() - 1, static_cast<int>(std::ceil(std::max(y0, y1) + half + 1)));
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
  for (int y = ya; y <= yb; ++y)
    for (int x = xa; x <= xb; ++x) {
      double t = len2 > 0 ? ((x - x0) * dx + (y - y0) * dy) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double ex = x0 + t * dx - x, ey = y0 + t * dy - y;
      const double d = std::sqrt(ex * ex + ey * ey);
      const double coverage = std::clamp(half + 0.5 - d, 0.0, 1.0);
      if (coverage > 0) img.blend(x, y, c, coverage);
    }
}

void blit(Image& dst, const Image& src, int x, int y) {
  for (int j = 0; j < src.height(); ++j)
    for (int i = 0; i < src.width(); ++i)
      if (dst.contains(x + i, y + j)) dst.set(x + i, y + j, src.colour(i, j));
}

Image downsample(const Image& src, int factor) {
  if (factor <= 1) return src;
  if (src.width() % factor || src.height() % factor)
    throw Error("downsample: image " + std::to_string(src.width()) + "x" + std::to_string(src.height()) +
                " is not a multiple of " + std::to_string(factor));
  Image out(src.width() / factor, src.height() / factor);
  const double inv = 1.0 / (factor * factor);
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      double r = 0, g = 0, b = 0;
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) {
          const std::uint8_t* p = src.pixel(x * factor + i, y * factor + j);
          r += p[0], g += p[1], b += p[2];
        }
      out.set(x, y, {r * inv / 255.0, g * inv / 255.0, b * inv / 255.0});
    }
  return out;
}

}  // namespace loom::experiments::render
