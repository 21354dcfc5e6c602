#include "hvt/plot/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace hvt::plot {
namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') {
      o += "&lt;";
    } else if (c == '>') {
      o += "&gt;";
    } else if (c == '&') {
      o += "&amp;";
    } else {
      o += c;
    }
  }
  return o;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

std::string RenderSvg(const Plot& plot, int width, int height) {
  const double ml = 70, mr = 150, mt = 40, mb = 50;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  bool any_bars = false;
  for (const Series& s : plot.series) {
    any_bars |= s.bars;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  for (const auto& [y, label] : plot.h_lines) {
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (any_bars) {
    y0 = std::min(y0, 0.0);
    x0 -= 0.5;
    x1 += 0.5;
  }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  const double pad = 0.05 * (y1 - y0);
  y1 += pad;
  if (!any_bars) y0 -= pad;
  const double pw = width - ml - mr, ph = height - mt - mb;
  auto X = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return mt + (1.0 - (y - y0) / (y1 - y0)) * ph; };

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << Esc(plot.title) << "</text>\n";
  o << "<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    const double xv = x0 + (x1 - x0) * i / 5.0, yv = y0 + (y1 - y0) * i / 5.0;
    o << "<text x=\"" << X(xv) << "\" y=\"" << mt + ph + 16 << "\" text-anchor=\"middle\">"
      << Num(xv) << "</text>\n";
    o << "<text x=\"" << ml - 6 << "\" y=\"" << Y(yv) + 4 << "\" text-anchor=\"end\">" << Num(yv)
      << "</text>\n";
    o << "<line x1=\"" << ml << "\" x2=\"" << ml + pw << "\" y1=\"" << Y(yv) << "\" y2=\"" << Y(yv)
      << "\" stroke=\"#ddd\"/>\n";
  }
  o << "<text x=\"" << ml + pw / 2 << "\" y=\"" << height - 12 << "\" text-anchor=\"middle\">"
    << Esc(plot.x_label) << "</text>\n";
  o << "<text transform=\"translate(16," << mt + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << Esc(plot.y_label) << "</text>\n";
  for (const auto& [y, label] : plot.h_lines) {
    o << "<line x1=\"" << ml << "\" x2=\"" << ml + pw << "\" y1=\"" << Y(y) << "\" y2=\"" << Y(y)
      << "\" stroke=\"#555\" stroke-dasharray=\"6,4\"/>\n<text x=\"" << ml + pw + 4 << "\" y=\""
      << Y(y) + 4 << "\">" << Esc(label) << "</text>\n";
  }
  int bar_series = 0;
  for (const Series& s : plot.series) bar_series += s.bars ? 1 : 0;
  int bar_index = 0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    const char* colour = kColours[k % 6];
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.bars) {
      const double bw = 0.8 / std::max(1, bar_series);
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        const double xl = s.x[i] - 0.4 + bw * bar_index;
        o << "<rect x=\"" << X(xl) << "\" y=\"" << std::min(Y(s.y[i]), Y(0)) << "\" width=\""
          << X(xl + bw) - X(xl) << "\" height=\"" << std::abs(Y(0) - Y(s.y[i])) << "\" fill=\""
          << colour << "\"/>\n";
      }
      ++bar_index;
    } else {
      const std::size_t step = std::max<std::size_t>(1, n / 2000);
      o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"";
      for (std::size_t i = 0; i < n; i += step) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        o << X(s.x[i]) << "," << Y(s.y[i]) << " ";
      }
      o << "\"/>\n";
      if (n <= 100) {
        for (std::size_t i = 0; i < n; ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          o << "<circle cx=\"" << X(s.x[i]) << "\" cy=\"" << Y(s.y[i]) << "\" r=\"3\" fill=\""
            << colour << "\"/>\n";
        }
      }
    }
    o << "<rect x=\"" << ml + pw + 8 << "\" y=\"" << mt + 8 + 18 * k
      << "\" width=\"12\" height=\"12\" fill=\"" << colour << "\"/><text x=\"" << ml + pw + 24
      << "\" y=\"" << mt + 18 + 18 * k << "\">" << Esc(s.name) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace hvt::plot
