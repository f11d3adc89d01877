// SvgPlot: a small x–y plot written as a standalone SVG file, to be looked at in a browser.
//
// One plot has a title, an x axis, a y axis and optionally a second y axis on the right (the
// report's Fig. 6: force and broken-bond ratio against strain), each linear or logarithmic with
// "nice" ticks (1, 2, 5 × 10^k steps; on log axes decades, 1–2–5 or 1…9 mantissas, or the linear
// ticks within one decade), grid lines
// and a label that carries the unit. Series are polylines or scatter markers with a legend, and a
// colour-scatter "map" whose marker colour encodes a third value on a colour bar (the report's
// Fig. 11, crushing strength over the orientation angles α, β). Values are plotted as given: the
// caller converts to display units (MPa, mm, %).
//
// Non-finite values are rejected (std::invalid_argument naming the series and index), as are
// non-positive values on a log axis. write() renders into a temporary file next to the target
// and renames it, so a half-written plot never appears.
#pragma once
#include <limits>
#include <string>
#include <vector>

namespace crushlab {

struct PlotAxis {
  std::string label;  // text under/beside the axis, with the unit: "compressive strain ε [%]"
  bool log = false;   // logarithmic (base 10) axis; all values on it must be > 0
  double min = std::numeric_limits<double>::quiet_NaN();  // fixed range; NaN = from the data,
  double max = std::numeric_limits<double>::quiet_NaN();  // widened to the enclosing ticks
  double step = 0.0;  // linear axis: fixed tick spacing (e.g. 90 for angles in degrees); 0 = automatic
  double headroom = 0.0;  // automatic upper end: data range widened by this fraction (room for a legend)
};

// Tick positions for the range [lo, hi] (lo ≤ hi, both > 0 for a log axis). With extend, the
// first tick is ≤ lo and the last ≥ hi (the axis is then drawn from first to last tick);
// without, only ticks inside [lo, hi] are returned. About `target` ticks on a linear axis.
std::vector<double> nice_ticks(double lo, double hi, bool log, bool extend, int target = 6);

enum class LegendPosition { kTopRight, kTopLeft, kBottomRight, kBottomLeft };

class SvgPlot {
 public:
  SvgPlot(std::string title, PlotAxis x, PlotAxis y);

  SvgPlot& second_y_axis(PlotAxis y2);
  SvgPlot& legend_position(LegendPosition p);
  SvgPlot& size(int width_px, int height_px);

  // colour: any SVG colour ("#d62728", "black"); empty = next of the default palette.
  // name: legend entry; empty = not in the legend.
  SvgPlot& line(const std::vector<double>& x, const std::vector<double>& y, const std::string& name,
                const std::string& colour = "", bool dashed = false, bool on_second_y = false);
  SvgPlot& scatter(const std::vector<double>& x, const std::vector<double>& y, const std::string& name,
                   const std::string& colour = "", bool on_second_y = false);
  // Markers at (x, y) coloured by value on a colour bar labelled value_label (one per plot).
  SvgPlot& colour_scatter(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& value,
                          const std::string& name, const std::string& value_label);

  std::string render() const;
  void write(const std::string& path) const;  // throws std::runtime_error if it cannot

 private:
  enum class Kind { kLine, kScatter, kColour };
  struct Series {
    Kind kind;
    std::vector<double> x, y, value;
    std::string name, colour;
    bool dashed = false, y2 = false;
  };
  void check(const Series& s) const;
  SvgPlot& add(Series s);

  std::string title_;
  PlotAxis x_, y_, y2_;
  bool has_y2_ = false;
  std::string value_label_;
  LegendPosition legend_ = LegendPosition::kTopRight;
  int width_ = 820, height_ = 540;
  std::vector<Series> series_;
  int palette_next_ = 0;
};

}  // namespace crushlab
