// The progress reporter: bar on terminals, plain periodic lines otherwise, throttled.
#include <gtest/gtest.h>

#include <sstream>

#include "loom/experiments/progress.hpp"

using namespace loom::experiments;

namespace {
struct FakeClock {
  double t = 100.0;
  ProgressReporter::Clock fn() {
    return [this] { return t; };
  }
};
int count(const std::string& s, const std::string& needle) {
  int n = 0;
  for (std::size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(ProgressReporter, TerminalModeDrawsABarInPlaceWithCountRateAndEta) {
  FakeClock clock;
  std::ostringstream os;
  ProgressParams p;
  p.bar_width = 10;
  ProgressReporter r(os, 100, "sphere", ProgressMode::Terminal, p, clock.fn());
  EXPECT_TRUE(r.terminal());
  clock.t += 10.0;
  r.update(25);  // 25 frames in 10 s: 2.5 frames/s, 75 left -> 30 s
  const std::string first = os.str();
  EXPECT_EQ(first, "\rsphere [##--------] 25/100 frames  2.5 frames/s  ETA 0:30");
  // Within the redraw interval nothing is written.
  clock.t += 0.01;
  r.update(26);
  EXPECT_EQ(os.str(), first);
  clock.t += 0.2;
  r.update(50);
  EXPECT_EQ(count(os.str(), "\r"), 2);
  EXPECT_EQ(os.str().find('\n'), std::string::npos);  // never a newline before the end
  EXPECT_NE(os.str().find("[#####-----] 50/100"), std::string::npos) << os.str();
  clock.t += 5;
  r.update(100);
  r.finish();
  r.finish();  // idempotent
  const std::string all = os.str();
  EXPECT_EQ(all.back(), '\n');
  EXPECT_EQ(count(all, "\n"), 1);
  EXPECT_NE(all.find("[##########] 100/100 frames"), std::string::npos) << all;
  EXPECT_NE(all.find("ETA 0:00"), std::string::npos) << all;
}

TEST(ProgressReporter, TerminalRedrawPadsOverALongerPreviousLine) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter r(os, 0, "", ProgressMode::Terminal, {}, clock.fn());  // unknown total: no bar
  clock.t += 1;
  r.update(123456);
  const std::size_t first_len = os.str().size() - 1;  // without '\r'
  EXPECT_EQ(os.str().find('['), std::string::npos);
  EXPECT_EQ(os.str().find("ETA"), std::string::npos);
  clock.t += 1e5;  // rate drops to "0.x": shorter text
  r.update(1);
  const std::string last = os.str().substr(os.str().rfind('\r') + 1);
  EXPECT_EQ(last.size(), first_len);
  EXPECT_EQ(last.back(), ' ');
}

TEST(ProgressReporter, PlainModeWritesWholeLinesAtMostOncePerInterval) {
  FakeClock clock;
  std::ostringstream os;
  ProgressParams p;
  p.plain_interval_s = 10.0;
  ProgressReporter r(os, 200, "study", ProgressMode::Plain, p, clock.fn());
  EXPECT_FALSE(r.terminal());
  for (int i = 1; i <= 200; ++i) {
    clock.t += 0.25;  // 4 frames/s, 50 s total
    r.update(i);
  }
  r.finish();
  const std::string s = os.str();
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_EQ(s.find('['), std::string::npos);
  // Lines at 10, 20, 30, 40, 50 s and the final one.
  EXPECT_EQ(count(s, "\n"), 6) << s;
  EXPECT_NE(s.find("study: 40/200 frames (20%), 4 frames/s, ETA 0:40, elapsed 0:10\n"), std::string::npos) << s;
  EXPECT_NE(s.find("study: 200/200 frames (100%), 4 frames/s, ETA 0:00, elapsed 0:50\n"), std::string::npos) << s;
}

TEST(ProgressReporter, AutoModeOnAStringStreamIsPlainAndRateUnknownAtStart) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter r(os, 10, "x", ProgressMode::Auto, {}, clock.fn());
  EXPECT_FALSE(r.terminal());
  EXPECT_FALSE(is_terminal(os));
  EXPECT_EQ(r.status(0, 0.0), "x: 0/10 frames (0%), -- frames/s, ETA --, elapsed 0:00");
  r.update(3);  // no time passed: throttled, nothing written
  EXPECT_EQ(os.str(), "");
}

TEST(ProgressReporter, NoRateOrEtaBeforeEnoughTimePassed) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter r(os, 8, "render", ProgressMode::Terminal, {}, clock.fn());
  clock.t += 1e-6;
  r.update(1);  // the first redraw on a terminal is immediate
  EXPECT_NE(os.str().find("1/8 frames  -- frames/s  ETA --"), std::string::npos) << os.str();
  EXPECT_EQ(r.status(4, 2.0), "render [###############---------------] 4/8 frames  2 frames/s  ETA 0:02");
}

TEST(ProgressReporter, DurationsFormat) {
  EXPECT_EQ(format_duration(0), "0:00");
  EXPECT_EQ(format_duration(7.4), "0:07");
  EXPECT_EQ(format_duration(750), "12:30");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-1), "--");
}
