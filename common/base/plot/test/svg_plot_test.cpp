#include "hvt/plot/svg_plot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

namespace hvt::plot {
namespace {

TEST(NiceTicks, DrillDepthOfHalfAMillimetre) {
  const Ticks t = NiceTicks(0.0, 0.0005036);
  EXPECT_DOUBLE_EQ(t.step, 0.0001);
  EXPECT_EQ(t.decimals, 4);
  EXPECT_EQ(t.labels,
            (std::vector<std::string>{"0.0000", "0.0001", "0.0002", "0.0003", "0.0004", "0.0005"}));
}

TEST(NiceTicks, SpanOfFiveCentimetres) {
  const Ticks t = NiceTicks(0.0, 0.04914);
  EXPECT_DOUBLE_EQ(t.step, 0.01);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0.00", "0.01", "0.02", "0.03", "0.04"}));
  // The same span away from zero: ticks start at the first multiple inside.
  const Ticks u = NiceTicks(0.10086, 0.15);
  EXPECT_DOUBLE_EQ(u.step, 0.01);
  EXPECT_EQ(u.labels.front(), "0.11");
  EXPECT_EQ(u.labels.back(), "0.15");
}

TEST(NiceTicks, StepsAreOneTwoOrFiveAndAFewPerAxis) {
  for (double lo : {-3.7, 0.0, 12.0, 1e5}) {
    for (double span : {1e-6, 0.0037, 0.9, 7.0, 33.0, 250.0, 4.4e6}) {
      const Ticks t = NiceTicks(lo, lo + span);
      const double m = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
      EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9)
          << lo << " + " << span << ": step " << t.step;
      EXPECT_GE(t.values.size(), 3u) << lo << " + " << span;
      EXPECT_LE(t.values.size(), 9u) << lo << " + " << span;
      const double tol = 1e-9 * std::max(span, std::abs(lo));
      for (double v : t.values) {
        EXPECT_GE(v, lo - tol);
        EXPECT_LE(v, lo + span + tol);
      }
    }
  }
}

TEST(NiceTicks, NegativeRangeHasNoMinusZeroAndSwappedBoundsAreFine) {
  const Ticks t = NiceTicks(0.5, -0.5);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"-0.4", "-0.2", "0.0", "0.2", "0.4"}));
  EXPECT_EQ(FormatTick(-0.00001, 2), "0.00");
  EXPECT_EQ(FormatTick(-1.25, 1), "-1.2");
}

TEST(NiceTicks, TrialAxisStepsByWholeTrials) {
  const Ticks t = NiceTicks(0.5, 2.5, 6, 1.0);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"1", "2"}));
}

TEST(NiceTicks, DegenerateRangesGiveOneTick) {
  EXPECT_EQ(NiceTicks(40.0, 40.0).values.size(), 1u);
  EXPECT_EQ(NiceTicks(0.0, 0.0).labels, (std::vector<std::string>{"0"}));
  EXPECT_EQ(NiceTicks(std::nan(""), 1.0).values.size(), 1u);
}

/// The y tick labels of an SVG (text-anchor end, left of the plot area).
std::vector<std::string> YLabels(const std::string& svg) {
  std::vector<std::string> out;
  const std::regex re("text-anchor=\"end\">([^<]*)</text>");
  for (std::sregex_iterator i(svg.begin(), svg.end(), re), e; i != e; ++i) out.push_back((*i)[1]);
  return out;
}

TEST(RenderSvg, DepthPlotHasRoundTicksAndTheLegendInside) {
  Plot p{"Drill depth", "trial time [s]", "depth [m]", {}, {}};
  Series s{"trial 1", {}, {}, false};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(0.01 * i);
    s.y.push_back(0.0005036 * i / 100.0);
  }
  p.series.push_back(s);
  const std::string svg = RenderSvg(p, 800, 450);
  EXPECT_NE(svg.find("depth [m]"), std::string::npos);
  EXPECT_NE(svg.find("trial time [s]"), std::string::npos);
  EXPECT_EQ(YLabels(svg),
            (std::vector<std::string>{"0.0000", "0.0001", "0.0002", "0.0003", "0.0004", "0.0005"}));
  EXPECT_EQ(svg.find("0.0005036"), std::string::npos);
  // Legend box and every element inside the 800 px canvas.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("<g class=\"legend\"><rect x=\"([0-9.]+)\"")));
  EXPECT_LT(std::stod(m[1]), 800.0);
  EXPECT_NE(svg.find(">trial 1</text>"), std::string::npos);
}

TEST(RenderSvg, TheDataFillTheArea) {
  // A line from (10, 37) to (20, 44): the first point sits on the left edge of the area, the
  // last on the right edge, and the y extent covers most of the area's height.
  Plot p{"t", "x", "y", {{"s", {10.0, 20.0}, {37.0, 44.0}, false}}, {}};
  const std::string svg = RenderSvg(p, 800, 450);
  std::smatch area, line;
  ASSERT_TRUE(std::regex_search(
      svg, area,
      std::regex("<rect x=\"([0-9.]+)\" y=\"([0-9.]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\" "
                 "fill=\"none\" stroke=\"black\"")));
  ASSERT_TRUE(std::regex_search(svg, line,
                                std::regex("points=\"([0-9.]+),([0-9.]+) ([0-9.]+),([0-9.]+) \"")));
  const double ax = std::stod(area[1]), ay = std::stod(area[2]), aw = std::stod(area[3]),
               ah = std::stod(area[4]);
  EXPECT_NEAR(std::stod(line[1]), ax, 1e-6);
  EXPECT_NEAR(std::stod(line[3]), ax + aw, 1e-6);
  EXPECT_GT(std::stod(line[2]) - std::stod(line[4]), 0.9 * ah);
  EXPECT_GT(aw, 0.8 * 800);
  EXPECT_GT(ah, 0.75 * 450);
  EXPECT_GE(ay, 0.0);
}

TEST(RenderSvg, BarsStartAtZeroAndReferenceLinesAreLabelled) {
  Plot p{"L", "trial", "L [%]", {{"stud", {1, 2, 3}, {95.0, 40.0, 91.0}, true}}, {}};
  p.h_lines.push_back({90.0, "skillful"});
  const std::string svg = RenderSvg(p);
  const auto labels = YLabels(svg);
  ASSERT_FALSE(labels.empty());
  EXPECT_EQ(labels.front(), "0");
  EXPECT_EQ(labels.back(), "100");  // 95 % plus air ends on the tick just above
  EXPECT_NE(svg.find(">skillful</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">1.5</text>"), std::string::npos);  // whole trials only
}

TEST(RenderSvg, EmptyAndNonFinitePlotsStillRender) {
  Plot p{"nothing", "x", "y", {{"nan", {std::nan("")}, {1.0}, false}}, {}};
  const std::string svg = RenderSvg(p);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find(">no finite data</text>"), std::string::npos);
  ASSERT_NE(svg.find(">nan</text>"), std::string::npos);  // only the legend names it
  EXPECT_EQ(svg.find("nan"), svg.find(">nan</text>") + 1);
  EXPECT_EQ(svg.rfind("nan"), svg.find("nan"));
}

}  // namespace
}  // namespace hvt::plot
