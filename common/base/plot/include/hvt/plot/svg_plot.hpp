#pragma once
/// A small SVG plot writer for reports and studies: line and grouped-bar series on linear axes,
// horizontal reference lines (the force band, the skillful level). No dependencies.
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
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<std::pair<double, std::string>> h_lines;  ///< y value, label
};

/// The plot as a standalone SVG document (lines decimated to ≤ 2000 points per series).
std::string RenderSvg(const Plot& plot, int width = 800, int height = 450);

}  // namespace hvt::plot
