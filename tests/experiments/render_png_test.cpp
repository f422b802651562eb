// PNG files and images: round trip through libpng, bad files, text drawing, drawing primitives.
#include <gtest/gtest.h>

#include <fstream>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/font.hpp"
#include "loom/experiments/render/image.hpp"
#include "loom/experiments/render/png.hpp"
#include "test_support.hpp"

using namespace loom::experiments::render;

TEST(RenderPng, RoundTripKeepsSizeAndEveryPixel) {
  const std::string dir = loom::test::temp_dir();
  Image img(37, 21, {0.2, 0.4, 0.6});
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.set(x, y, {x / 36.0, y / 20.0, ((x + y) % 2) ? 1.0 : 0.0});
  const std::string path = dir + "/a.png";
  write_png(img, path);
  const Image back = read_png(path);
  ASSERT_EQ(back.width(), 37);
  ASSERT_EQ(back.height(), 21);
  EXPECT_EQ(back.bytes(), img.bytes());
}

TEST(RenderPng, BadFilesGiveClearErrors) {
  const std::string dir = loom::test::temp_dir();
  try {
    read_png(dir + "/missing.png");
    FAIL();
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  const std::string junk = loom::test::write_text(dir, "junk.png", "this is not a png at all");
  try {
    read_png(junk);
    FAIL();
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG"), std::string::npos) << e.what();
  }
  // A real PNG cut short: libpng's error comes back as a ParseError, not a crash.
  write_png(Image(64, 64, {0.3, 0.3, 0.3}), dir + "/whole.png");
  std::ifstream in(dir + "/whole.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(read_png(dir + "/cut.png"), loom::ParseError);
  EXPECT_THROW(write_png(Image(4, 4), dir + "/no/such/folder/x.png"), loom::Error);
  EXPECT_THROW(Image(0, 10), loom::Error);
}

TEST(RenderFont, TextHasTheStatedWidthAndInk) {
  EXPECT_EQ(text_width(""), 0);
  EXPECT_EQ(text_width("A"), 5);
  EXPECT_EQ(text_width("frame 12"), 8 * 6 - 1);
  EXPECT_EQ(text_width("ab", 2), 22);
  Image img(60, 12, {1, 1, 1});
  draw_text(img, 1, 1, "H1", {0, 0, 0});
  int ink = 0, outside = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const bool dark = img.pixel(x, y)[0] < 128;
      ink += dark;
      if (dark && (x < 1 || x >= 1 + text_width("H1") || y < 1 || y >= 1 + text_height())) ++outside;
    }
  EXPECT_EQ(ink, 17 + 10);  // 'H' has 17 lit cells, '1' has 10
  EXPECT_EQ(outside, 0);
  // Every printable character has a glyph; others fall back to '?'.
  for (char c = 33; c < 127; ++c) {
    int bits = 0;
    for (int r = 0; r < kGlyphHeight; ++r) bits += __builtin_popcount(glyph_rows(c)[r]);
    EXPECT_GT(bits, 0) << "'" << c << "'";
  }
  EXPECT_EQ(glyph_rows('\t'), glyph_rows('?'));
}

TEST(RenderImage, LinesAndDownsampling) {
  Image img(40, 40, {1, 1, 1});
  draw_line(img, 5, 20, 35, 20, {0, 0, 0}, 3);
  EXPECT_LT(img.pixel(20, 20)[0], 10);
  EXPECT_GT(img.pixel(20, 25)[0], 245);
  const Image half = downsample(img, 2);
  EXPECT_EQ(half.width(), 20);
  EXPECT_EQ(half.height(), 20);
  EXPECT_LT(half.pixel(10, 10)[0], 128);
  EXPECT_THROW(downsample(Image(5, 4), 2), loom::Error);
}
