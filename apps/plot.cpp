#include "plot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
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

}  // namespace

void write_svg(const std::string& path, const std::vector<Plot>& plots) {
  if (!have_gnuplot())
    throw InputError(fmt::format("cannot draw {}: gnuplot was not found (apt-get install gnuplot-nox)", path));
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string stem = fmt::format(".{}.{}", target.filename().string(), ::getpid());
  const fs::path tmp_svg = dir / (stem + ".svg");
  const fs::path script = dir / (stem + ".gp");

  std::ostringstream gp;
  const int height = 0;
  int total_h = height;
  for (const auto& p : plots) total_h += p.height;
  const int width = plots.empty() ? 900 : plots.front().width;
  gp << fmt::format("set terminal svg size {},{} dynamic enhanced font 'sans,12' background rgb 'white'\n",
                    width, total_h);
  gp << "set output " << quoted(tmp_svg.string()) << "\n";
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
                        s.points ? "points pt 7 ps 0.6" : "lines", s.dashed ? "dt 2" : "dt 1", kPalette[c],
                        quoted(s.title));
    }
    if (p.series.empty()) gp << "NaN notitle";
    gp << "\n";
  }
  if (plots.size() > 1) gp << "unset multiplot\n";
  gp << "set output\n";
  {
    std::ofstream f(script);
    if (!f) throw InputError(fmt::format("cannot write {}: folder {} is not writable", path, dir.string()));
    f << gp.str();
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

}  // namespace wri::app
