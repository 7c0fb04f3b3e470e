// Log-log plots as SVG, for the bench's figures (error against time): axes with ticks at the
// decades (and at 2 and 5 times them where a range spans little), a dashed reference line with
// its label, series drawn solid or dashed, and a legend. Plain text out, so a test reads it back:
// ticks are <text class='tick-x'> / <text class='tick-y'>, series <polyline class='series'
// data-label='...'>, the line <line class='threshold'>, legend entries <text class='legend'>.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace procsdf::cli {

struct PlotSeries {
  std::string label;                               // in the legend
  std::vector<std::pair<double, double>> points;   // (x, y); points not both positive are skipped
  std::string colour = "#1f77b4";
  bool dashed = false;
};

struct LogLogPlot {
  std::string x_label, y_label;
  std::vector<PlotSeries> series;
  std::optional<double> threshold;  // a horizontal line at this y
  std::string threshold_label;
  // Legend lines that describe no one series (what solid and dashed mean).
  std::vector<std::pair<std::string, bool>> style_notes;  // text, dashed
};

// The tick values of a log axis over [lo, hi] (both > 0): the powers of ten inside, and where
// fewer than three, their 2 and 5 multiples too; at least the two ends when nothing else falls
// inside.
std::vector<double> log_ticks(double lo, double hi);

// The SVG text; an empty string when no series has a point to draw.
std::string render_svg(const LogLogPlot& plot);

// The palette, one colour a series group (a scene), in order.
const char* plot_colour(std::size_t index);

}  // namespace procsdf::cli
