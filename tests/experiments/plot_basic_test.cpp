// The plotting module: ticks, line plots and histograms as images, telemetry reading.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/experiments/plot/plot.hpp"
#include "loom/experiments/plot/telemetry_plots.hpp"
#include "loom/experiments/render/png.hpp"
#include "test_support.hpp"

using namespace loom::experiments::plot;

namespace {

bool near_colour(const std::uint8_t* p, const Colour& c, int tol = 40) {
  return std::abs(p[0] - c.r * 255) < tol && std::abs(p[1] - c.g * 255) < tol && std::abs(p[2] - c.b * 255) < tol;
}

// Longest run of dark pixels in any column / any row.
int longest_dark_run(const Image& img, bool vertical) {
  int best = 0;
  const int outer = vertical ? img.width() : img.height(), inner = vertical ? img.height() : img.width();
  for (int o = 0; o < outer; ++o) {
    int run = 0;
    for (int i = 0; i < inner; ++i) {
      const auto* p = vertical ? img.pixel(o, i) : img.pixel(i, o);
      run = (p[0] < 60 && p[1] < 60 && p[2] < 60) ? run + 1 : 0;
      best = std::max(best, run);
    }
  }
  return best;
}

// Mean row of the pixels of colour c in columns [x0, x1).
double mean_row_of(const Image& img, const Colour& c, int x0, int x1) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = x0; x < x1; ++x)
      if (near_colour(img.pixel(x, y), c, 30)) sum += y, ++n;
  return n ? sum / n : -1;
}

long pixels_of(const Image& img, const Colour& c, int x0 = 0, int x1 = -1) {
  long n = 0;
  if (x1 < 0) x1 = img.width();
  for (int y = 0; y < img.height(); ++y)
    for (int x = x0; x < x1; ++x) n += near_colour(img.pixel(x, y), c, 30);
  return n;
}

}  // namespace

TEST(PlotTicks, NiceTicksCoverTheRangeWithRoundSteps) {
  const auto seed = loom::test::test_seed(6062);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-3, 3);
  for (int i = 0; i < 200; ++i) {
    const double lo = U(rng) * std::pow(10, U(rng)), hi = lo + std::pow(10, U(rng));
    const auto t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.size(), 2u) << lo << " " << hi;
    EXPECT_LE(t.size(), 13u);
    const double step = t[1] - t[0];
    const double mant = step / std::pow(10, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mant - 1) < 1e-6 || std::abs(mant - 2) < 1e-6 || std::abs(mant - 2.5) < 1e-6 ||
                std::abs(mant - 5) < 1e-6 || std::abs(mant - 10) < 1e-6)
        << step;
    EXPECT_GE(t.front(), lo - 1e-9 * step);
    EXPECT_LT(t.front() - step, lo);  // no tick missing at the low end
    EXPECT_LE(t.back(), hi + 1e-9 * step);
    for (std::size_t k = 1; k < t.size(); ++k) EXPECT_NEAR(t[k] - t[k - 1], step, 1e-9 * step);
  }
  EXPECT_EQ(format_tick(0.25, 0.25), "0.25");
  EXPECT_EQ(format_tick(0.4, 0.2), "0.4");
  EXPECT_EQ(format_tick(1500, 500), "1500");
  EXPECT_EQ(format_tick(2.5e7, 5e6), "2.5e+07");
}

TEST(PlotLines, ImageHasAxesAndEachSeriesWhereItsDataIs) {
  Series up{"rising", {0, 1, 2, 3, 4}, {0, 10, 20, 30, 40}};
  Series down{"falling", {0, 1, 2, 3, 4}, {40, 30, 20, 10, 0}};
  PlotStyle st;
  st.width = 640, st.height = 400, st.title = "two lines", st.x_label = "x", st.y_label = "y";
  const Image img = line_plot({up, down}, st);
  ASSERT_EQ(img.width(), 640);
  ASSERT_EQ(img.height(), 400);
  EXPECT_GT(longest_dark_run(img, true), 250);   // the y axis (plot frame)
  EXPECT_GT(longest_dark_run(img, false), 450);  // the x axis
  const Colour c0 = series_colour(0), c1 = series_colour(1);
  ASSERT_GT(pixels_of(img, c0), 300);
  ASSERT_GT(pixels_of(img, c1), 300);
  // Rising: low on screen (large row) at the left, high at the right; falling the opposite.
  EXPECT_GT(mean_row_of(img, c0, 80, 200), mean_row_of(img, c0, 450, 560));
  EXPECT_LT(mean_row_of(img, c1, 80, 200), mean_row_of(img, c1, 450, 560));
  // It round-trips through PNG.
  const std::string path = loom::test::temp_dir() + "/lines.png";
  loom::experiments::render::write_png(img, path);
  EXPECT_EQ(loom::experiments::render::read_png(path).bytes(), img.bytes());
}

TEST(PlotLines, BadInputsAreClearErrors) {
  PlotStyle st;
  st.title = "t";
  EXPECT_THROW(line_plot({}, st), loom::Error);
  try {
    line_plot({Series{"s", {1, 2}, {1}}}, st);
    FAIL();
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 x values and 1 y values"), std::string::npos) << e.what();
  }
  EXPECT_THROW(line_plot({Series{"s", {NAN}, {1}}}, st), loom::Error);
  st.width = 30;
  EXPECT_THROW(line_plot({Series{"s", {0, 1}, {0, 1}}}, st), loom::Error);
  // A constant series and a single point still plot.
  st.width = 300;
  EXPECT_EQ(line_plot({Series{"c", {0, 1, 2}, {5, 5, 5}}, Series{"p", {1}, {3}}}, st).width(), 300);
}

TEST(PlotHistogram, SeriesSitOverTheirValues) {
  std::vector<double> low, high;
  for (int i = 0; i < 500; ++i) low.push_back(0.1 + 0.2 * (i % 50) / 50.0), high.push_back(0.7 + 0.2 * (i % 50) / 50.0);
  HistogramStyle st;
  st.width = 600, st.height = 360, st.bins = 20, st.lo = 0.0, st.hi = 1.0, st.title = "quality";
  const Image img = histogram_plot({{"adaptive", low}, {"uniform", high}}, st);
  EXPECT_EQ(img.width(), 600);
  EXPECT_GT(longest_dark_run(img, true), 200);
  const Colour c0 = series_colour(0), c1 = series_colour(1);
  // The outline of series 0 lies over the left part, series 1 over the right part.
  const int mid = 300;
  EXPECT_GT(pixels_of(img, c0, 0, mid), 10 * pixels_of(img, c0, mid + 60, 600) + 10);
  EXPECT_GT(pixels_of(img, c1, mid, 600), 10 * pixels_of(img, c1, 0, mid - 60) + 10);
  EXPECT_THROW(histogram_plot({}, st), loom::Error);
  EXPECT_THROW(histogram_plot({{"nan", {NAN}}}, st), loom::Error);
  st.bins = 0;
  EXPECT_THROW(histogram_plot({{"a", low}}, st), loom::Error);
}

TEST(PlotTelemetry, ReadsRowsSeriesAndPhasesAndNamesBadLines) {
  const std::string dir = loom::test::temp_dir();
  const std::string path = loom::test::write_text(
      dir, "telemetry.jsonl",
      "{\"frame\": 0, \"time\": 0.0, \"faces\": 10, \"wall_s\": 0.5, \"phases\": {\"physics\": 0.3, \"remeshing\": 0.1}}\n"
      "\n"
      "{\"frame\": 1, \"time\": 0.04, \"faces\": 14, \"wall_s\": 0.6, \"phases\": {\"physics\": 0.4, \"output\": 0.01}}\n");
  const auto rows = read_telemetry(path);
  ASSERT_EQ(rows.size(), 2u);
  const Series f = telemetry_series(rows, "time", "faces", "run");
  EXPECT_EQ(f.x, (std::vector<double>{0.0, 0.04}));
  EXPECT_EQ(f.y, (std::vector<double>{10, 14}));
  EXPECT_EQ(phase_names(rows), (std::vector<std::string>{"physics", "remeshing", "output"}));
  EXPECT_EQ(phase_series(rows, "frame", "remeshing", "r").x, (std::vector<double>{0}));
  EXPECT_EQ(telemetry_values(rows, "phases.physics"), (std::vector<double>{0.3, 0.4}));
  EXPECT_EQ(telemetry_values(rows, "phases.remeshing"), (std::vector<double>{0.1}));
  EXPECT_EQ(telemetry_values(rows, "faces"), (std::vector<double>{10, 14}));
  EXPECT_TRUE(telemetry_values(rows, "faces.x").empty());
  EXPECT_TRUE(telemetry_values(rows, "nothing").empty());
  EXPECT_EQ(time_per_frame_plot({{"", rows}}).width(), 800);
  EXPECT_EQ(faces_over_time_plot({{"a", rows}, {"b", rows}}).height(), 500);

  loom::test::write_text(dir, "bad.jsonl", "{\"frame\": 0}\n{\"frame\": 1}\n{\"frame\": \n");
  try {
    read_telemetry(dir + "/bad.jsonl");
    FAIL();
  } catch (const loom::ParseError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  loom::test::write_text(dir, "arr.jsonl", "[1, 2]\n");
  EXPECT_THROW(read_telemetry(dir + "/arr.jsonl"), loom::ParseError);
  EXPECT_THROW(read_telemetry(dir + "/missing.jsonl"), loom::ParseError);
}

// A study plots up to about ten variants per scene: the first twelve series colours differ
// pairwise (by at least 0.15 in some channel), then the palette repeats.
TEST(Plot, SeriesColoursAreDistinctForTwelveSeries) {
  for (int i = 0; i < 12; ++i) {
    for (int j = i + 1; j < 12; ++j) {
      const Colour a = series_colour(i), b = series_colour(j);
      const double d = std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
      EXPECT_GT(d, 0.15) << "series " << i << " and " << j;
    }
  }
  EXPECT_EQ(series_colour(12).r, series_colour(0).r);
  EXPECT_EQ(series_colour(-1).g, series_colour(11).g);
}
