#pragma once
// An 8-bit RGB raster image and the few drawing primitives the renderer, the legend and the
// plots share (filled rectangles, thick lines, blits, box-filter downsampling).
// Pixel (0,0) is the top-left corner; x grows right, y grows down.
#include <cstdint>
#include <vector>

namespace loom::experiments::render {

// A colour with channels in [0,1] (clamped when stored).
struct Colour {
  double r = 0, g = 0, b = 0;
};

Colour lerp(const Colour& a, const Colour& b, double t);

class Image {
 public:
  Image() = default;
  // Throws loom::Error for a non-positive or absurdly large size.
  Image(int width, int height, Colour fill = {1, 1, 1});
  int width() const { return width_; }
  int height() const { return height_; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  // Channels of pixel (x,y) as bytes; (x,y) must be inside.
  const std::uint8_t* pixel(int x, int y) const { return &rgb_[3 * (static_cast<std::size_t>(y) * width_ + x)]; }
  Colour colour(int x, int y) const;
  // Pixels outside the image are ignored.
  void set(int x, int y, const Colour& c);
  // Blends `c` over the pixel with opacity `alpha` in [0,1].
  void blend(int x, int y, const Colour& c, double alpha);
  const std::vector<std::uint8_t>& bytes() const { return rgb_; }
  std::vector<std::uint8_t>& bytes() { return rgb_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> rgb_;  // row-major, 3 bytes per pixel
};

// Filled axis-aligned rectangle [x0, x0+w) x [y0, y0+h), clipped to the image.
void fill_rect(Image& img, int x0, int y0, int w, int h, const Colour& c);
// Rectangle outline of the given thickness (pixels), inside [x0, x0+w) x [y0, y0+h).
void stroke_rect(Image& img, int x0, int y0, int w, int h, const Colour& c, int thickness = 1);
// Line from (x0,y0) to (x1,y1) (pixel centres), `thickness` pixels wide, clipped.
void draw_line(Image& img, double x0, double y0, double x1, double y1, const Colour& c, double thickness = 1.0);
// Copies `src` into `dst` with its top-left corner at (x, y), clipped.
void blit(Image& dst, const Image& src, int x, int y);
// Averages factor x factor blocks (antialiasing of a supersampled render). Sizes must divide.
Image downsample(const Image& src, int factor);

}  // namespace loom::experiments::render
