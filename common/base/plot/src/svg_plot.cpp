#include "hvt/plot/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace hvt::plot {
namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};
constexpr double kCharWidth = 7.0;  // px per character at font-size 12 (sans-serif, rough)

std::string Esc(const std::string& s) { return EscapeMarkup(s); }

/// 1, 2 or 5 × 10^k nearest (in the log sense) to `raw` > 0.
double NiceStep(double raw) {
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  if (f < 1.5) return p;
  if (f < 3.5) return 2 * p;
  if (f < 7.5) return 5 * p;
  return 10 * p;
}

bool Finite(const Series& s, std::size_t i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
}

/// The data rectangle the axes show: the extent of every finite point and reference line; bars
/// get half a slot on either side of their x and a y axis from 0; lines a little air above and
/// below so that they do not run on the frame.
struct Extent {
  double x0, x1, y0, y1;
  bool bars = false;
  bool empty = true;  ///< no finite point at all
};

Extent FitData(const Plot& plot) {
  const double inf = std::numeric_limits<double>::infinity();
  Extent e{inf, -inf, inf, -inf};
  for (const Series& s : plot.series) {
    e.bars |= s.bars;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!Finite(s, i)) continue;
      e.empty = false;
      e.x0 = std::min(e.x0, s.x[i]);
      e.x1 = std::max(e.x1, s.x[i]);
      e.y0 = std::min(e.y0, s.y[i]);
      e.y1 = std::max(e.y1, s.y[i]);
    }
  }
  for (const auto& [y, label] : plot.h_lines) {
    if (!std::isfinite(y)) continue;
    e.y0 = std::min(e.y0, y);
    e.y1 = std::max(e.y1, y);
  }
  if (!std::isfinite(e.x0)) e.x0 = 0, e.x1 = 1;
  if (!std::isfinite(e.y0)) e.y0 = 0, e.y1 = 1;
  if (e.bars) {
    e.y0 = std::min(e.y0, 0.0);
    e.y1 = std::max(e.y1, 0.0);
    e.x0 -= 0.5;
    e.x1 += 0.5;
  }
  if (e.x1 <= e.x0) e.x0 -= 0.5, e.x1 += 0.5;
  if (e.y1 <= e.y0) {
    const double h = e.y0 == 0.0 ? 0.5 : 0.05 * std::abs(e.y0);
    e.y0 -= h;
    e.y1 += h;
  }
  const double pad = 0.04 * (e.y1 - e.y0);
  if (!e.bars || e.y1 > 0.0) e.y1 += pad;
  if (!e.bars || e.y0 < 0.0) e.y0 -= pad;
  return e;
}

/// Pixel geometry: margins sized to the tick labels, the plot area, the data-to-pixel maps.
struct Frame {
  Extent e;
  Ticks xt, yt;
  double ml, mt, pw, ph;
  double X(double x) const { return ml + (x - e.x0) / (e.x1 - e.x0) * pw; }
  double Y(double y) const { return mt + (1.0 - (y - e.y0) / (e.y1 - e.y0)) * ph; }
};

Frame MakeFrame(const Plot& plot, int width, int height) {
  Frame f;
  f.e = FitData(plot);
  f.xt = NiceTicks(f.e.x0, f.e.x1, 6, f.e.bars ? 1.0 : 0.0);
  f.yt = NiceTicks(f.e.y0, f.e.y1, 5);
  // A y bound within a quarter step of the next tick moves onto it, so that the axis ends on
  // a labelled value (L up to 98.6 % ends at 100) without more than a sliver of dead canvas.
  const double top = std::ceil(f.e.y1 / f.yt.step - 1e-9) * f.yt.step;
  const double bottom = std::floor(f.e.y0 / f.yt.step + 1e-9) * f.yt.step;
  const bool up = top - f.e.y1 <= 0.25 * f.yt.step, down = f.e.y0 - bottom <= 0.25 * f.yt.step;
  if (up || down) {
    if (up) f.e.y1 = top;
    if (down) f.e.y0 = bottom;
    f.yt = NiceTicks(f.e.y0, f.e.y1, 5);
  }
  std::size_t widest = 1;
  for (const std::string& l : f.yt.labels) widest = std::max(widest, l.size());
  f.ml = 30 + kCharWidth * widest;
  f.mt = 36;
  const double mr = 16, mb = 46;
  f.pw = std::max(10.0, width - f.ml - mr);
  f.ph = std::max(10.0, height - f.mt - mb);
  return f;
}

void WriteAxes(std::ostringstream& o, const Plot& plot, const Frame& f, int width, int height) {
  o << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << Esc(plot.title) << "</text>\n";
  for (std::size_t i = 0; i < f.xt.values.size(); ++i) {
    const double x = f.X(f.xt.values[i]);
    o << "<line x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << f.mt << "\" y2=\"" << f.mt + f.ph
      << "\" stroke=\"#eee\"/>\n<text x=\"" << x << "\" y=\"" << f.mt + f.ph + 16
      << "\" text-anchor=\"middle\">" << f.xt.labels[i] << "</text>\n";
  }
  for (std::size_t i = 0; i < f.yt.values.size(); ++i) {
    const double y = f.Y(f.yt.values[i]);
    o << "<line x1=\"" << f.ml << "\" x2=\"" << f.ml + f.pw << "\" y1=\"" << y << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << f.ml - 6 << "\" y=\"" << y + 4
      << "\" text-anchor=\"end\">" << f.yt.labels[i] << "</text>\n";
  }
  o << "<rect x=\"" << f.ml << "\" y=\"" << f.mt << "\" width=\"" << f.pw << "\" height=\"" << f.ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  o << "<text x=\"" << f.ml + f.pw / 2 << "\" y=\"" << height - 10 << "\" text-anchor=\"middle\">"
    << Esc(plot.x_label) << "</text>\n";
  o << "<text transform=\"translate(16," << f.mt + f.ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">" << Esc(plot.y_label) << "</text>\n";
  for (const auto& [y, label] : plot.h_lines) {
    if (!std::isfinite(y)) continue;
    o << "<line x1=\"" << f.ml << "\" x2=\"" << f.ml + f.pw << "\" y1=\"" << f.Y(y) << "\" y2=\""
      << f.Y(y) << "\" stroke=\"#555\" stroke-dasharray=\"6,4\"/>\n<text x=\"" << f.ml + 4
      << "\" y=\"" << f.Y(y) - 4 << "\" fill=\"#333\">" << Esc(label) << "</text>\n";
  }
}

void WriteBars(std::ostringstream& o, const Series& s, const Frame& f, const char* colour,
               int bar_index, int bar_series) {
  const double bw = 0.8 / std::max(1, bar_series);
  const double base = f.Y(std::clamp(0.0, f.e.y0, f.e.y1));
  for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
    if (!Finite(s, i)) continue;
    const double xl = s.x[i] - 0.4 + bw * bar_index;
    o << "<rect x=\"" << f.X(xl) << "\" y=\"" << std::min(f.Y(s.y[i]), base) << "\" width=\""
      << f.X(xl + bw) - f.X(xl) << "\" height=\"" << std::abs(base - f.Y(s.y[i])) << "\" fill=\""
      << colour << "\"/>\n";
  }
}

void WriteLine(std::ostringstream& o, const Series& s, const Frame& f, const char* colour) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const std::size_t step = std::max<std::size_t>(1, n / 2000);
  o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"";
  for (std::size_t i = 0; i < n; i += step) {
    if (Finite(s, i)) o << f.X(s.x[i]) << "," << f.Y(s.y[i]) << " ";
  }
  o << "\"/>\n";
  if (n > 100) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (!Finite(s, i)) continue;
    o << "<circle cx=\"" << f.X(s.x[i]) << "\" cy=\"" << f.Y(s.y[i]) << "\" r=\"3\" fill=\""
      << colour << "\"/>\n";
  }
}

/// The legend: a framed box in the top-right corner of the plot area.
void WriteLegend(std::ostringstream& o, const Plot& plot, const Frame& f) {
  if (plot.series.empty()) return;
  std::size_t widest = 1;
  for (const Series& s : plot.series) widest = std::max(widest, s.name.size());
  const double w = 30 + kCharWidth * widest, h = 8 + 18.0 * plot.series.size();
  const double x = f.ml + f.pw - w - 8, y = f.mt + 8;
  o << "<g class=\"legend\"><rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << w
    << "\" height=\"" << h << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n";
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    o << "<rect x=\"" << x + 6 << "\" y=\"" << y + 6 + 18 * k
      << "\" width=\"12\" height=\"12\" fill=\"" << kColours[k % 6] << "\"/><text x=\"" << x + 24
      << "\" y=\"" << y + 16 + 18 * k << "\">" << Esc(plot.series[k].name) << "</text>\n";
  }
  o << "</g>\n";
}

}  // namespace

std::string FormatTick(double v, int decimals) {
  decimals = std::clamp(decimals, 0, 15);
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  std::string s = b;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

Ticks NiceTicks(double lo, double hi, int target, double min_step) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = hi = std::isfinite(lo) ? lo : 0.0;
  if (lo > hi) std::swap(lo, hi);
  const double span = hi - lo;
  if (!(span > 0.0)) {
    const double a = std::abs(lo);
    t.step = a > 0 ? std::pow(10.0, std::floor(std::log10(a))) : 1.0;
  } else {
    t.step = NiceStep(span / std::max(1, target));
  }
  if (min_step > 0.0 && t.step < min_step) t.step = NiceStep(min_step);
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  const double eps = 1e-9 * t.step;
  const double first = std::ceil((lo - eps) / t.step), last = std::floor((hi + eps) / t.step);
  for (double k = first; k <= last; ++k) {
    const double v = k == 0.0 ? 0.0 : k * t.step;
    t.values.push_back(v);
    t.labels.push_back(FormatTick(v, t.decimals));
  }
  if (t.values.empty()) {  // lo == hi off the grid of its own decade
    t.values.push_back(lo);
    t.labels.push_back(FormatTick(lo, t.decimals + 1));
  }
  return t;
}

std::string RenderSvg(const Plot& plot, int width, int height) {
  const Frame f = MakeFrame(plot, width, height);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  WriteAxes(o, plot, f, width, height);
  int bar_series = 0;
  for (const Series& s : plot.series) bar_series += s.bars ? 1 : 0;
  int bar_index = 0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    if (s.bars) {
      WriteBars(o, s, f, kColours[k % 6], bar_index++, bar_series);
    } else {
      WriteLine(o, s, f, kColours[k % 6]);
    }
  }
  if (f.e.empty) {
    o << "<text x=\"" << f.ml + f.pw / 2 << "\" y=\"" << f.mt + f.ph / 2
      << "\" text-anchor=\"middle\" fill=\"#777\">no finite data</text>\n";
  }
  WriteLegend(o, plot, f);
  o << "</svg>\n";
  return o.str();
}

std::string EscapeMarkup(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') {
      o += "&lt;";
    } else if (c == '>') {
      o += "&gt;";
    } else if (c == '&') {
      o += "&amp;";
    } else if (c == '"') {
      o += "&quot;";
    } else {
      o += c;
    }
  }
  return o;
}

}  // namespace hvt::plot
