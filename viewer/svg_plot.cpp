// See svg_plot.h.
#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace procsdf::cli {
namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// Text as SVG content or an attribute's value.
std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '\'': out += "&apos;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

bool drawable(const std::pair<double, double>& p) {
  return p.first > 0 && p.second > 0 && std::isfinite(p.first) && std::isfinite(p.second);
}

}  // namespace

const char* plot_colour(std::size_t index) {
  static const char* const colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                        "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  return colours[index % 8];
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> decades, all;
  for (int e = int(std::floor(std::log10(lo))); e <= int(std::ceil(std::log10(hi))); ++e) {
    const double d = std::pow(10.0, e);
    if (d >= lo * (1 - 1e-9) && d <= hi * (1 + 1e-9)) decades.push_back(d);
    for (double m : {1.0, 2.0, 5.0})
      if (m * d >= lo * (1 - 1e-9) && m * d <= hi * (1 + 1e-9)) all.push_back(m * d);
  }
  if (decades.size() >= 3) return decades;
  if (all.size() >= 2) return all;
  return {lo, hi};
}

std::string render_svg(const LogLogPlot& plot) {
  double x0 = INFINITY, x1 = 0, y0 = INFINITY, y1 = 0;
  for (const PlotSeries& s : plot.series)
    for (const auto& p : s.points)
      if (drawable(p)) {
        x0 = std::min(x0, p.first);
        x1 = std::max(x1, p.first);
        y0 = std::min(y0, p.second);
        y1 = std::max(y1, p.second);
      }
  if (!(x1 > 0)) return "";
  if (plot.threshold && *plot.threshold > 0) {
    y0 = std::min(y0, *plot.threshold);
    y1 = std::max(y1, *plot.threshold);
  }
  // Room beyond the data on each side, so no point sits on a frame line.
  x0 /= 1.5, x1 *= 1.5, y0 /= 1.5, y1 *= 1.5;
  const double w = 760, h = 500, left = 80, right = 230, top = 20, bottom = 60;
  auto x = [&](double t) { return left + (std::log10(t) - std::log10(x0)) / (std::log10(x1) - std::log10(x0)) * (w - left - right); };
  auto y = [&](double e) { return top + (std::log10(y1) - std::log10(e)) / (std::log10(y1) - std::log10(y0)) * (h - top - bottom); };

  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  for (double t : log_ticks(x0, x1))
    svg << "<line x1='" << x(t) << "' y1='" << top << "' x2='" << x(t) << "' y2='" << h - bottom
        << "' stroke='#e5e5e5'/>\n<text class='tick-x' x='" << x(t) << "' y='" << h - bottom + 16
        << "' text-anchor='middle'>" << number(t) << "</text>\n";
  for (double e : log_ticks(y0, y1))
    svg << "<line x1='" << left << "' y1='" << y(e) << "' x2='" << w - right << "' y2='" << y(e)
        << "' stroke='#e5e5e5'/>\n<text class='tick-y' x='" << left - 6 << "' y='" << y(e) + 4
        << "' text-anchor='end'>" << number(e) << "</text>\n";
  svg << "<rect x='" << left << "' y='" << top << "' width='" << w - left - right << "' height='" << h - top - bottom
      << "' fill='none' stroke='black'/>\n"
      << "<text class='axis' x='" << (left + w - right) / 2 << "' y='" << h - 16 << "' text-anchor='middle'>"
      << escaped(plot.x_label) << "</text>\n"
      << "<text class='axis' x='16' y='" << (top + h - bottom) / 2 << "' text-anchor='middle' transform='rotate(-90 16 "
      << (top + h - bottom) / 2 << ")'>" << escaped(plot.y_label) << "</text>\n";
  if (plot.threshold && *plot.threshold > 0) {
    const double ty = y(*plot.threshold);
    svg << "<line class='threshold' x1='" << left << "' y1='" << ty << "' x2='" << w - right << "' y2='" << ty
        << "' stroke='#666' stroke-dasharray='2 3'/>\n<text class='threshold-label' x='" << left + 6 << "' y='"
        << ty - 5 << "' fill='#666'>" << escaped(plot.threshold_label) << "</text>\n";
  }
  double legend_y = top + 14;
  std::vector<std::string> listed;  // a label once, however many series carry it
  for (const PlotSeries& s : plot.series) {
    svg << "<polyline class='series' data-label='" << escaped(s.label) << "' fill='none' stroke='" << s.colour
        << "' stroke-width='2'" << (s.dashed ? " stroke-dasharray='6 4'" : "") << " points='";
    for (const auto& p : s.points)
      if (drawable(p)) svg << x(p.first) << "," << y(p.second) << " ";
    svg << "'/>\n";
    if (std::find(listed.begin(), listed.end(), s.label) != listed.end()) continue;
    listed.push_back(s.label);
    svg << "<line x1='" << w - right + 10 << "' y1='" << legend_y - 4 << "' x2='" << w - right + 34 << "' y2='"
        << legend_y - 4 << "' stroke='" << s.colour << "' stroke-width='2'/>\n<text class='legend' x='" << w - right + 40
        << "' y='" << legend_y << "'>" << escaped(s.label) << "</text>\n";
    legend_y += 16;
  }
  legend_y += 8;
  for (const auto& [text, dashed] : plot.style_notes) {
    svg << "<line x1='" << w - right + 10 << "' y1='" << legend_y - 4 << "' x2='" << w - right + 34 << "' y2='"
        << legend_y - 4 << "' stroke='black' stroke-width='2'" << (dashed ? " stroke-dasharray='6 4'" : "")
        << "/>\n<text class='legend' x='" << w - right + 40 << "' y='" << legend_y << "'>" << escaped(text)
        << "</text>\n";
    legend_y += 16;
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace procsdf::cli
