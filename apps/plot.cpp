#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <fmt/core.h>

#include "wri/core/input_error.hpp"

namespace wri::app {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// The files of one picture: the target as the user gave it (`path`, for messages), its folder, and
/// beside it the hidden script and picture gnuplot writes before the rename. Refuses when gnuplot is
/// not installed.
struct GnuplotFiles {
  std::string path;
  std::filesystem::path target, dir, tmp_svg, script;
};

GnuplotFiles gnuplot_files(const std::string& path) {
  require_gnuplot(path);
  namespace fs = std::filesystem;
  GnuplotFiles g;
  g.path = path;
  g.target = fs::path(path);
  g.dir = g.target.has_parent_path() ? g.target.parent_path() : fs::path(".");
  const std::string stem = fmt::format(".{}.{}", g.target.filename().string(), ::getpid());
  g.tmp_svg = g.dir / (stem + ".svg");
  g.script = g.dir / (stem + ".gp");
  return g;
}

/// Writes the gnuplot `script_text` to the script file, runs it (it draws into tmp_svg), and
/// renames the picture onto the target only when gnuplot succeeded; the script and its stderr are
/// removed.
void run_gnuplot(const std::string& script_text, const GnuplotFiles& g) {
  const auto& [path, target, dir, tmp_svg, script] = g;
  namespace fs = std::filesystem;
  {
    std::ofstream f(script);
    if (!f) throw InputError(fmt::format("cannot write {}: folder {} is not writable", path, dir.string()));
    f << script_text;
  }
  const std::string cmd = "gnuplot " + quoted(script.string()) + " 2>" + quoted(script.string() + ".err");
  const int rc = std::system(cmd.c_str());
  std::string err;
  {
    std::ifstream e(script.string() + ".err");
    std::stringstream ss;
    ss << e.rdbuf();
    err = ss.str();
  }
  std::error_code ec;
  fs::remove(script, ec);
  fs::remove(script.string() + ".err", ec);
  if (rc != 0 || !fs::exists(tmp_svg)) {
    fs::remove(tmp_svg, ec);
    throw InputError(fmt::format("gnuplot failed drawing {}: {}", path, err));
  }
  fs::rename(tmp_svg, target, ec);
  if (ec) {
    fs::remove(tmp_svg, ec);
    throw InputError(fmt::format("cannot write {}: {}", path, ec.message()));
  }
}

}  // namespace

void require_gnuplot(const std::string& path) {
  if (!have_gnuplot())
    throw InputError(fmt::format("cannot draw {}: gnuplot was not found (apt-get install gnuplot-nox)", path));
}

void write_svg(const std::string& path, const std::vector<Plot>& plots) {
  const GnuplotFiles files = gnuplot_files(path);

  std::ostringstream gp;
  const int height = 0;
  int total_h = height;
  for (const auto& p : plots) total_h += p.height;
  const int width = plots.empty() ? 900 : plots.front().width;
  gp << fmt::format("set terminal svg size {},{} dynamic enhanced font 'sans,12' background rgb 'white'\n",
                    width, total_h);
  gp << "set output " << quoted(files.tmp_svg.string()) << "\n";
  gp << "set encoding utf8\nset grid xtics ytics mxtics mytics lc rgb '#dddddd'\nset key outside right top\n";
  for (std::size_t pi = 0; pi < plots.size(); ++pi)
    for (std::size_t si = 0; si < plots[pi].series.size(); ++si) {
      const Series& s = plots[pi].series[si];
      gp << fmt::format("$D{}_{} << EOD\n", pi, si);
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          gp << "\n";  // a gap, never a made-up value
          continue;
        }
        gp << fmt::format("{:.10g} {:.10g}\n", s.x[i], s.y[i]);
      }
      gp << "EOD\n";
    }
  if (plots.size() > 1) gp << fmt::format("set multiplot layout {},1\n", plots.size());
  for (std::size_t pi = 0; pi < plots.size(); ++pi) {
    const Plot& p = plots[pi];
    gp << "unset logscale\nset format x \"% h\"\nset format y \"% h\"\nunset y2tics\nunset y2label\nset ytics mirror\n";
    gp << "set title " << quoted(p.title) << "\n";
    gp << "set xlabel " << quoted(p.xlabel) << "\nset ylabel " << quoted(p.ylabel) << "\n";
    if (p.logx) gp << "set logscale x\nset format x \"10^{%L}\"\n";
    if (p.logy) gp << "set logscale y\nset format y \"10^{%L}\"\n";
    bool has_y2 = false;
    for (const auto& s : p.series) has_y2 |= s.axis == 2;
    if (has_y2) {
      gp << "set ytics nomirror\nset y2tics\nset y2label " << quoted(p.y2label) << "\n";
      if (p.logy2) gp << "set logscale y2\n";
    }
    gp << "plot ";
    for (std::size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      if (si) gp << ", \\\n     ";
      // A fixed palette of 12 distinguishable colours (gnuplot's default repeats after 8).
      static const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                                       "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#000000", "#aec7e8"};
      const int c = (s.color >= 0 ? s.color : static_cast<int>(si)) % 12;
      gp << fmt::format("$D{}_{} using 1:2 axes x1y{} with {} lw 2 {} lc rgb '{}' title {}", pi, si, s.axis,
                        s.points ? fmt::format("points pt {} ps 0.6", s.point_type) : std::string("lines"), s.dashed ? "dt 2" : "dt 1", kPalette[c],
                        quoted(s.title));
    }
    if (p.series.empty()) gp << "NaN notitle";
    gp << "\n";
  }
  if (plots.size() > 1) gp << "unset multiplot\n";
  gp << "set output\n";
  run_gnuplot(gp.str(), files);
}

void write_heatmap_svg(const std::string& path, const HeatMap& map) {
  if (map.z.size() != map.x.size() * map.y.size() || map.x.empty())
    throw std::invalid_argument(fmt::format("heat map {}: {} values for a {} x {} grid", path, map.z.size(),
                                            map.x.size(), map.y.size()));
  const GnuplotFiles files = gnuplot_files(path);
  double zmax = 0.0;
  for (double v : map.z)
    if (std::isfinite(v)) zmax = std::max(zmax, std::abs(v));
  if (zmax == 0.0) zmax = 1.0;
  const auto range = [](const std::vector<double>& v, bool log) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    if (log) return fmt::format("[{:.10g}:{:.10g}]", *lo / 1.4, *hi * 1.4);
    const double pad = (*hi - *lo) > 0 ? 0.1 * (*hi - *lo) : 1.0;
    return fmt::format("[{:.10g}:{:.10g}]", *lo - pad, *hi + pad);
  };
  std::ostringstream gp;
  gp << fmt::format("set terminal svg size {},{} dynamic enhanced font 'sans,12' background rgb 'white'\n", map.width,
                    map.height);
  gp << "set output " << quoted(files.tmp_svg.string()) << "\n";
  gp << "set encoding utf8\nset grid lc rgb '#dddddd'\n";
  gp << "set title " << quoted(map.title) << "\nset xlabel " << quoted(map.xlabel) << "\nset ylabel "
     << quoted(map.ylabel) << "\nset cblabel " << quoted(map.zlabel) << "\n";
  if (map.logx) gp << "set logscale x\n";
  if (map.logy) gp << "set logscale y\n";
  gp << "set xrange " << range(map.x, map.logx) << "\nset yrange " << range(map.y, map.logy) << "\n";
  gp << "set xtics (";
  for (std::size_t i = 0; i < map.x.size(); ++i) gp << (i ? ", " : "") << fmt::format("'{:g}' {:.10g}", map.x[i], map.x[i]);
  gp << ")\nset ytics (";
  for (std::size_t i = 0; i < map.y.size(); ++i) gp << (i ? ", " : "") << fmt::format("'{:g}' {:.10g}", map.y[i], map.y[i]);
  gp << ")\n";
  gp << "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\n";
  gp << fmt::format("set cbrange [{:.10g}:{:.10g}]\n", -zmax, zmax);
  gp << "$D << EOD\n";
  for (std::size_t iy = 0; iy < map.y.size(); ++iy)
    for (std::size_t ix = 0; ix < map.x.size(); ++ix) {
      const double v = map.z[iy * map.x.size() + ix];
      if (std::isfinite(v)) gp << fmt::format("{:.10g} {:.10g} {:.10g}\n", map.x[ix], map.y[iy], v);
    }
  gp << "EOD\n";
  gp << "plot $D using 1:2:3 with points pt 5 ps 7 lc palette notitle, \\\n     $D using 1:2:(sprintf("
     << quoted(map.value_format) << ", $3)) with labels font 'sans,10' notitle\n";
  gp << "set output\n";
  run_gnuplot(gp.str(), files);
}

}  // namespace wri::app
