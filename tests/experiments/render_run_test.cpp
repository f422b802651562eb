// `loom render RUN_DIR`: frame images, montage, framing over the whole run, colours, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/montage.hpp"
#include "loom/experiments/render/png.hpp"
#include "loom/experiments/render/run_dir.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace loom::experiments::render;
using loom::test::run_loom;

namespace {

std::string frame_file(int f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05d", f);
  return buf;
}

// An n x n sheet of side 0.4 m (material = rest world), moved by `shift` along x and sagging.
std::string sheet_obj(int n, double shift, double sag) {
  std::ostringstream o;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = 0.4 * i / n, v = 0.4 * j / n;
      const double r2 = (u - 0.2) * (u - 0.2) + (v - 0.2) * (v - 0.2);
      o << "v " << u + shift << " " << v << " " << 0.3 - sag * r2 << "\n";
    }
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) o << "vt " << 0.4 * i / n << " " << 0.4 * j / n << "\n";
  auto id = [&](int i, int j) { return j * (n + 1) + i + 1; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i, j + 1), d = id(i + 1, j + 1);
      o << "f " << a << "/" << a << " " << b << "/" << b << " " << d << "/" << d << "\n";
      o << "f " << a << "/" << a << " " << d << "/" << d << " " << c << "/" << c << "\n";
    }
  return o.str();
}

// A closed box (no vt, not flat): an obstacle.
std::string box_obj(double x0, double y0, double z0, double x1, double y1, double z1) {
  std::ostringstream o;
  for (int k = 0; k < 8; ++k)
    o << "v " << ((k & 1) ? x1 : x0) << " " << ((k & 2) ? y1 : y0) << " " << ((k & 4) ? z1 : z0) << "\n";
  const int f[12][3] = {{1, 3, 4}, {1, 4, 2}, {5, 6, 8}, {5, 8, 7}, {1, 2, 6}, {1, 6, 5},
                        {3, 7, 8}, {3, 8, 4}, {1, 5, 7}, {1, 7, 3}, {2, 4, 8}, {2, 8, 6}};
  for (const auto& t : f) o << "f " << t[0] << " " << t[1] << " " << t[2] << "\n";
  return o.str();
}

// frames 0..count-1: the sheet slides along x over a static box.
std::string make_run(int count, int n = 8) {
  const std::string dir = loom::test::temp_dir() + "/run";
  fs::create_directories(dir + "/frames");
  for (int f = 0; f < count; ++f) {
    loom::test::write_text(dir + "/frames", frame_file(f) + ".obj", sheet_obj(n, 0.05 * f, 0.5 * f / count));
    loom::test::write_text(dir + "/frames", "obstacle_0_" + frame_file(f) + ".obj", box_obj(0.1, 0.1, 0.0, 0.3, 0.3, 0.2));
  }
  loom::test::write_text(dir, "config.json",
                         R"({"gravity": [0, 0, -9.8], "cloths": [{"remesh": {"sizing": {"size_min": 0.01, "size_max": 0.2}}}]})");
  return dir;
}

bool is_background(const std::uint8_t* p) { return p[0] > 250 && p[1] > 250 && p[2] > 250; }

struct Census {
  long cloth_red = 0, cloth_blue = 0, grey = 0, coloured = 0;
  int xmin = 1 << 30, xmax = -1;
};
// Counts pixels of the 3D view (left of the legend, below the label).
Census census(const Image& img, int view_width) {
  Census c;
  for (int y = 24; y < img.height(); ++y)
    for (int x = 0; x < view_width; ++x) {
      const auto* p = img.pixel(x, y);
      if (is_background(p)) continue;
      const int spread = std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]});
      if (spread < 12) ++c.grey;
      else if (p[0] > p[2] + 30) ++c.cloth_red;
      else if (p[2] > p[0] + 30) ++c.cloth_blue;
      if (spread >= 12) c.xmin = std::min(c.xmin, x), c.xmax = std::max(c.xmax, x), ++c.coloured;
    }
  return c;
}

}  // namespace

TEST(RenderRun, DefaultRenderSpreadsFramesAndWritesMontage) {
  const std::string dir = make_run(9);
  const auto r = run_loom(dir);
  ASSERT_EQ(r.exit_code, 2) << r.out;  // no subcommand given: usage error
  const auto ok = run_loom("render " + dir);
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  // 6 of 9 frames, first and last included.
  std::vector<int> written;
  for (int f = 0; f < 9; ++f)
    if (fs::exists(dir + "/render/" + frame_file(f) + ".png")) written.push_back(f);
  EXPECT_EQ(written.size(), 6u);
  EXPECT_EQ(written.front(), 0);
  EXPECT_EQ(written.back(), 8);
  for (int f : written) {
    const Image img = read_png(dir + "/render/" + frame_file(f) + ".png");
    EXPECT_EQ(img.width(), 800);
    EXPECT_EQ(img.height(), 600);
  }
  const Image m = read_png(dir + "/render/montage.png");
  const MontageLayout l = montage_layout(6, 400, 300, 140);
  EXPECT_EQ(l.cols, 3);
  EXPECT_EQ(l.rows, 2);
  EXPECT_EQ(m.width(), l.width);
  EXPECT_EQ(m.height(), l.height);
  EXPECT_NE(ok.out.find("montage.png"), std::string::npos) << ok.out;
  // Not a terminal: the progress reporter writes one plain closing line (6 frames + 6 tiles).
  EXPECT_NE(ok.out.find("render: 12/12 images (100%)"), std::string::npos) << ok.out;
  EXPECT_EQ(ok.out.find('\r'), std::string::npos);
}

TEST(RenderRun, ChosenFramesSizesAndFramingIndependentOfTheSelection) {
  const std::string dir = make_run(6);
  auto r = run_loom("render " + dir + " --frames 1,4,1 --size 320x240 --tile 100x80");  // repeats render once
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/render/00001.png"));
  EXPECT_TRUE(fs::exists(dir + "/render/00004.png"));
  EXPECT_FALSE(fs::exists(dir + "/render/00000.png"));
  const Image f1 = read_png(dir + "/render/00001.png");
  EXPECT_EQ(f1.width(), 320);
  EXPECT_EQ(f1.height(), 240);
  const Image m = read_png(dir + "/render/montage.png");
  EXPECT_EQ(m.width(), 2 * 100 + 140);
  EXPECT_EQ(m.height(), 80);
  // The camera is framed on all frames: frame 4 alone renders byte-identically.
  r = run_loom("render " + dir + " --frames 4 --size 320x240 --no-montage");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Image again = read_png(dir + "/render/00004.png");
  r = run_loom("render " + dir + " --frames 1,4 --size 320x240 --no-montage");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read_png(dir + "/render/00004.png").bytes(), again.bytes());
}

TEST(RenderRun, SequenceDoesNotJumpAndMovingClothMovesOnScreen) {
  const std::string dir = make_run(6);
  ASSERT_EQ(run_loom("render " + dir + " --frames 0,5 --no-montage").exit_code, 0);
  const Image a = read_png(dir + "/render/00000.png"), b = read_png(dir + "/render/00005.png");
  const Census ca = census(a, 800 - 140), cb = census(b, 800 - 140);
  EXPECT_GT(ca.grey, 200);  // the grey obstacle box is visible
  EXPECT_GT(cb.grey, 200);
  // The sheet slides +x by 0.25 m; with the default view +x points to the right of the screen.
  EXPECT_GT(cb.xmax, ca.xmax + 20);
  EXPECT_GT(cb.xmin, ca.xmin + 20);
}

TEST(RenderRun, FittingOnTheClothAloneIgnoresAHugeObstacle) {
  const std::string dir = make_run(2);
  // A floor 100 m wide under the sheet: framed on everything, the sheet shrinks to a few pixels.
  loom::test::write_text(dir + "/frames", "obstacle_1_00000.obj", box_obj(-50, -50, -1, 50, 50, -0.9));
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage --fit all").exit_code, 0);
  const Census all = census(read_png(dir + "/render/00000.png"), 660);
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage --fit cloth").exit_code, 0);
  const Census cloth = census(read_png(dir + "/render/00000.png"), 660);
  EXPECT_GT(cloth.xmax - cloth.xmin, 300);  // the sheet fills the view
  EXPECT_GT(cloth.coloured, 20 * all.coloured);
  EXPECT_GT(all.coloured, 0);  // still visible, just small
  // The default (auto) frames the cloth when the scene is far larger than it...
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage").exit_code, 0);
  EXPECT_EQ(census(read_png(dir + "/render/00000.png"), 660).coloured, cloth.coloured);
  // ...and everything when the obstacles are of the cloth's size (the run's own 0.2 m box).
  fs::remove(dir + "/frames/obstacle_1_00000.obj");
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage").exit_code, 0);
  const Census near = census(read_png(dir + "/render/00000.png"), 660);
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage --fit all").exit_code, 0);
  EXPECT_EQ(census(read_png(dir + "/render/00000.png"), 660).coloured, near.coloured);
  const auto bad = run_loom("render " + dir + " --frames 0 --fit most");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("--fit: expected 'auto', 'cloth' or 'all'"), std::string::npos) << bad.out;
}

TEST(RenderRun, ColourScaleDecidesBlueOrRed) {
  const std::string dir = make_run(2, 4);  // triangles of 0.1 m legs: sqrt(2A) = 0.1 m
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage --size-range 0.01,0.1").exit_code, 0);
  const Census big = census(read_png(dir + "/render/00000.png"), 660);
  EXPECT_GT(big.cloth_blue, 1000);
  EXPECT_LT(big.cloth_red, big.cloth_blue / 20);
  ASSERT_EQ(run_loom("render " + dir + " --frames 0 --no-montage --size-range 0.1,1").exit_code, 0);
  const Census small = census(read_png(dir + "/render/00000.png"), 660);
  EXPECT_GT(small.cloth_red, 1000);
  EXPECT_LT(small.cloth_blue, small.cloth_red / 20);
}

TEST(RenderRun, ConfigSizeRangeIsUsedByDefault) {
  const std::string dir = make_run(2, 4);
  const auto r = run_loom("render " + dir + " --frames 0 --no-montage");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("size scale 0.01..0.2 m"), std::string::npos) << r.out;
  fs::remove(dir + "/config.json");  // then the frames' own range
  const auto r2 = run_loom("render " + dir + " --frames 0 --no-montage");
  ASSERT_EQ(r2.exit_code, 0) << r2.out;
  EXPECT_NE(r2.out.find("size scale 0.1..0.1"), std::string::npos) << r2.out;
}

TEST(RenderRun, ErrorsAreClearAndNeverCrash) {
  const std::string base = loom::test::temp_dir();
  auto expect_error = [](const std::string& args, const std::string& needle) {
    const auto r = run_loom(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << args << "\n" << r.out;
  };
  expect_error("render " + base + "/nope", "does not exist");
  fs::create_directories(base + "/empty");
  expect_error("render " + base + "/empty", "has no frames/ folder");
  fs::create_directories(base + "/empty/frames");
  loom::test::write_text(base + "/empty/frames", "notes.txt", "x");
  expect_error("render " + base + "/empty", "no cloth frames");
  expect_error("render", "usage: loom render");

  const std::string dir = make_run(4);
  expect_error("render " + dir + " --frames 7", "frame 7 is not in");
  expect_error("render " + dir + " --frames 1,x", "--frames");
  expect_error("render " + dir + " --size 10", "expected WxH");
  expect_error("render " + dir + " --size 4x4", "out of range");
  expect_error("render " + dir + " --view 0,0,0", "must not be zero");
  expect_error("render " + dir + " --view 1,2", "expected x,y,z");
  expect_error("render " + dir + " --colour red", "unknown option");
  expect_error("render " + dir + " --fit floor", "--fit: expected 'auto', 'cloth' or 'all'");
  // A malformed frame names its file and line; nothing is half-written for it.
  loom::test::write_text(dir + "/frames", "00002.obj", "v 0 0 0\nv 1 0 0\nv 0 1 zz\nf 1 2 3\n");
  expect_error("render " + dir + " --frames 2", "00002.obj:3");
  EXPECT_FALSE(fs::exists(dir + "/render/00002.png"));
  loom::test::write_text(dir + "/frames", "00002.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_error("render " + dir + " --frames 2", "out of range");
  loom::test::write_text(dir + "/frames", "00002.obj", "");
  expect_error("render " + dir + " --frames 2", "empty mesh");
  // A cloth frame without vt that is not flat has no material coordinates to colour by.
  loom::test::write_text(dir + "/frames", "00002.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n");
  expect_error("render " + dir + " --frames 2", "no vt and is not flat");
  // A malformed obstacle file is named too.
  loom::test::write_text(dir + "/frames", "obstacle_0_00001.obj", "v 0 0 0\nf 1 2 3\n");
  expect_error("render " + dir + " --frames 1", "obstacle_0_00001.obj:2");
  loom::test::write_text(dir, "config.json", "{not json");
  expect_error("render " + dir + " --frames 3", "config.json");
}

TEST(RenderRunDir, SpreadFramesKeepsEndsAndOrder) {
  EXPECT_EQ(spread_frames({0, 1, 2}, 6), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(spread_frames({0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100}, 3), (std::vector<int>{0, 50, 100}));
  EXPECT_EQ(spread_frames({3, 4, 5}, 1), (std::vector<int>{5}));
  EXPECT_TRUE(spread_frames({}, 3).empty());
}

TEST(RenderRun, TelemetryPlotsAreWrittenAndBadTelemetryIsAnError) {
  const std::string dir = make_run(3);
  std::string tel;
  for (int f = 0; f < 3; ++f)
    tel += "{\"frame\": " + std::to_string(f) + ", \"time\": " + std::to_string(0.04 * f) + ", \"vertices\": 81, \"faces\": " +
           std::to_string(128 + 10 * f) + ", \"wall_s\": 0.1, \"phases\": {\"physics\": 0.08}}\n";
  loom::test::write_text(dir, "telemetry.jsonl", tel);
  const auto r = run_loom("render " + dir + " --frames 0 --no-montage");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read_png(dir + "/render/faces.png").width(), 800);
  EXPECT_EQ(read_png(dir + "/render/time_per_frame.png").height(), 500);
  loom::test::write_text(dir, "telemetry.jsonl", tel + "{oops\n");
  const auto bad = run_loom("render " + dir + " --frames 0 --no-montage");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("telemetry.jsonl:4"), std::string::npos) << bad.out;
}

TEST(RenderRunDir, IndexOrdersObstaclesByNumberAndIgnoresOtherFiles) {
  const std::string dir = loom::test::temp_dir() + "/run";
  fs::create_directories(dir + "/frames");
  const std::string box = box_obj(0, 0, 0, 1, 2, 3);
  for (const char* name : {"00003.obj", "00001.obj", "obstacle_10_00001.obj", "obstacle_2_00001.obj",
                           "obstacle_0_00003.obj", "obstacle_x_00001.obj", "notes.obj", "00002.obj.tmp"})
    loom::test::write_text(dir + "/frames", name, box);
  const RunIndex index = index_run(dir);
  EXPECT_EQ(index.frames, (std::vector<int>{1, 3}));
  const auto obs = obstacle_frame_paths(index, 1);
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_NE(obs[0].find("obstacle_2_00001"), std::string::npos);
  EXPECT_NE(obs[1].find("obstacle_10_00001"), std::string::npos);
  EXPECT_TRUE(obstacle_frame_paths(index, 2).empty());
  const Bounds b = run_bounds(index);
  EXPECT_EQ(b.lo, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(b.hi, Eigen::Vector3d(1, 2, 3));
  loom::test::write_text(dir + "/frames", "00003.obj", "# c\nv 1 2\n");
  try {
    scan_obj_bounds(dir + "/frames/00003.obj");
    FAIL();
  } catch (const loom::ParseError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

// A frame of a scene with several cloths: every cloth file (NNNNN.obj, NNNNN_cloth1.obj, ...)
// is drawn, in cloth order, and frames the run; a gap in the numbering ends the list.
TEST(RenderRunDir, EveryClothOfAFrameIsLoaded) {
  const std::string dir = loom::test::temp_dir() + "/run";
  fs::create_directories(dir + "/frames");
  loom::test::write_text(dir + "/frames", "00000.obj", sheet_obj(2, 0.0, 0.0));
  loom::test::write_text(dir + "/frames", "00000_cloth1.obj", sheet_obj(3, 1.0, 0.0));
  loom::test::write_text(dir + "/frames", "00000_cloth3.obj", sheet_obj(4, 5.0, 0.0));  // no cloth2: not read
  const RunIndex index = index_run(dir);
  EXPECT_EQ(index.frames, (std::vector<int>{0})) << "further cloths are not frames";
  ASSERT_EQ(cloth_frame_paths(dir, 0).size(), 2u);
  const FrameGeometry g = load_frame(index, 0);
  ASSERT_EQ(g.cloth.x.size(), 9u + 16u);
  ASSERT_EQ(g.cloth.tris.size(), 8u + 18u);
  EXPECT_EQ(g.cloth.tris[8][0], 9) << "the second cloth's indices follow the first's vertices";
  EXPECT_EQ(g.cloth.x[9].x(), 1.0);
  EXPECT_EQ(g.cloth.u.size(), g.cloth.x.size());
  EXPECT_NEAR(run_bounds(index, true).hi.x(), 1.4, 1e-12) << "the second cloth frames the run";
}
