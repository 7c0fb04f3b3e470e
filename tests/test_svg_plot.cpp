// The bench's plotting code (viewer/svg_plot.h): log ticks, and an SVG whose ticks, series, line
// and legend a reader finds.
#include <doctest/doctest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "svg_plot.h"

using namespace procsdf::cli;

namespace {

std::size_t occurrences(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  return std::size_t(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

}  // namespace

TEST_CASE("plots: log ticks are the decades - or 1-2-5 steps over a short range") {
  CHECK(log_ticks(1e-3, 20) == std::vector<double>{1e-3, 1e-2, 1e-1, 1, 10});
  CHECK(log_ticks(0.3, 4) == std::vector<double>{0.5, 1, 2});
  CHECK(log_ticks(1.1, 1.3) == std::vector<double>{1.1, 1.3});  // nothing inside: the ends
}

TEST_CASE("plots: the SVG has its ticks - series solid and dashed - the threshold and a legend") {
  LogLogPlot plot;
  plot.x_label = "device seconds";
  plot.y_label = "relMSE";
  plot.threshold = 0.002;
  plot.threshold_label = "threshold 0.002";
  plot.style_notes = {{"switches on", false}, {"switches off", true}};
  PlotSeries on{"lights", {{0.01, 0.5}, {0.02, 0.25}, {0.04, 0.12}, {NAN, 0.1}, {0.08, 0.0}}, plot_colour(0), false};
  PlotSeries off{"lights", {{0.05, 0.5}, {0.1, 0.25}, {0.2, 0.12}}, plot_colour(0), true};
  PlotSeries other{"taj17 <&>", {{0.3, 0.9}, {0.6, 0.4}}, plot_colour(1), false};
  plot.series = {on, off, other};
  const std::string svg = render_svg(plot);
  CAPTURE(svg);
  CHECK(occurrences(svg, "<polyline class='series' data-label='lights'") == 2);
  CHECK(occurrences(svg, "data-label='lights'[^>]*stroke-dasharray='6 4'") == 1);
  CHECK(occurrences(svg, "data-label='taj17 &lt;&amp;&gt;'") == 1);
  // The points drawn: three of the first series (NaN and zero skipped), three and two.
  const std::regex points("class='series'[^>]*points='([^']*)'");
  std::vector<std::size_t> counts;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), points); it != std::sregex_iterator(); ++it)
    counts.push_back(std::size_t(occurrences((*it)[1].str(), "[0-9.e+-]+,[0-9.e+-]+")));
  CHECK(counts == std::vector<std::size_t>{3, 3, 2});
  // x spans 0.01 / 1.5 to 0.6 * 1.5: the decades 0.01 and 0.1; y 0.002 / 1.5 to 0.9 * 1.5: 0.01, 0.1, 1.
  CHECK(occurrences(svg, "<text class='tick-x'[^>]*>0.01<") == 1);
  CHECK(occurrences(svg, "<text class='tick-x'[^>]*>0.1<") == 1);
  CHECK(occurrences(svg, "<text class='tick-y'[^>]*>0.01<") == 1);
  CHECK(occurrences(svg, "<text class='tick-y'[^>]*>1<") == 1);
  CHECK(occurrences(svg, "<line class='threshold'") == 1);
  CHECK(occurrences(svg, ">threshold 0.002<") == 1);
  // The legend: each label once, and what solid and dashed mean.
  CHECK(occurrences(svg, "<text class='legend'[^>]*>lights<") == 1);
  CHECK(occurrences(svg, "<text class='legend'[^>]*>switches off<") == 1);
  CHECK(occurrences(svg, ">device seconds<") == 1);
}

TEST_CASE("plots: a plot with nothing to draw is no SVG") {
  LogLogPlot plot;
  plot.series = {PlotSeries{"empty", {{0.0, 1.0}, {1.0, NAN}}, plot_colour(0), false}};
  CHECK(render_svg(plot).empty());
}
