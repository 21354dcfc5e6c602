#pragma once
/// A small SVG plot writer for reports and studies: line and grouped-bar series on linear axes,
/// horizontal reference lines (the force band, the skillful level). Axes are fitted to the data
/// and carry "nice" ticks (steps of 1, 2 or 5 × 10^k, printed to the step's precision); the
/// legend sits inside the plot area. No dependencies. See common/base/plot/README.md.
#include <string>
#include <utility>
#include <vector>

namespace hvt::plot {

struct Series {
  std::string name;
  std::vector<double> x, y;  ///< non-finite points are skipped
  bool bars = false;         ///< grouped bars at each x instead of a line
};

struct Plot {
  std::string title, x_label, y_label;  ///< labels carry the unit, e.g. "depth [m]"
  std::vector<Series> series;
  std::vector<std::pair<double, std::string>> h_lines;  ///< y value, label
};

/// Tick marks of one axis: every multiple of `step` inside [lo, hi], printed with `decimals`
/// digits after the point.
struct Ticks {
  double step = 1.0;
  int decimals = 0;
  std::vector<double> values;
  std::vector<std::string> labels;
};

/// The 1-2-5 step closest to (hi - lo) / target (thesis figures use a handful of ticks per
/// axis), at least `min_step` (1 for an axis of trial numbers), and the multiples of it inside
/// [lo, hi]. lo > hi is swapped; lo == hi (or a non-finite bound) gives one tick at lo.
[[nodiscard]] Ticks NiceTicks(double lo, double hi, int target = 5, double min_step = 0.0);

/// v printed with `decimals` digits after the point ("-0" never appears).
[[nodiscard]] std::string FormatTick(double v, int decimals);

/// The plot as a standalone SVG document (lines decimated to ≤ 2000 points per series).
[[nodiscard]] std::string RenderSvg(const Plot& plot, int width = 800, int height = 450);

/// `s` with < > & " written as entities, for SVG and HTML text and attribute values.
[[nodiscard]] std::string EscapeMarkup(const std::string& s);

}  // namespace hvt::plot
