#pragma once
// Pictures through gnuplot (Debian package gnuplot-nox). A plot is a list of series drawn into an
// SVG file; the file appears only when gnuplot succeeded (written beside, then renamed).

#include <string>
#include <vector>

namespace wri::app {

struct Series {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
  bool points = false;   ///< markers instead of a line
  int axis = 1;          ///< 1: left y axis, 2: right y axis
  int color = -1;        ///< index into a 12-colour palette; -1: the next colour in turn
};

struct Plot {
  std::string title;
  std::string xlabel, ylabel, y2label;
  bool logx = false, logy = false, logy2 = false;
  std::vector<Series> series;
  int width = 900, height = 600;
};

/// Draws `plots` stacked vertically in one SVG at `path`. Throws wri::InputError when gnuplot is
/// missing or fails.
void write_svg(const std::string& path, const std::vector<Plot>& plots);

}  // namespace wri::app
