#pragma once
// Rows and per-output summaries shared by the sweeps with named outputs (a rigid body,
// sweep_body.cpp; a flexible structure, sweep_structure.cpp), and the grid crossings of their
// harmonic-balance curves. Internal to wri::study.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "wri/study/sweep.hpp"

namespace wri::study::multi_output {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using cd = std::complex<double>;

/// The base (or force) amplitude the outputs are divided by: the complex Y of the base along d
/// (Y = -A / w^2 for an acceleration), or the force level.
inline cd reference(const ExcitationKind kind, double level, double omega) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return level;
    case ExcitationKind::BaseAcceleration: return -level / (omega * omega);
    case ExcitationKind::Force: return level;
  }
  return kNaN;
}

inline std::string band_list(const std::vector<std::pair<double, double>>& bands) {
  std::string s;
  for (const auto& [a, b] : bands)
    s += fmt::format("{}{}", s.empty() ? "" : ", ",
                     a == b ? fmt::format("{:.5g} Hz", a) : fmt::format("{:.5g}–{:.5g} Hz", a, b));
  return s;
}

/// Runs of grid indices where flag[i] holds, as frequency bands.
inline std::vector<std::pair<double, double>> bands(const std::vector<double>& grid, const std::vector<char>& flag) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!flag[i]) continue;
    if (i > 0 && flag[i - 1])
      out.back().second = grid[i];
    else
      out.emplace_back(grid[i], grid[i]);
  }
  return out;
}

/// Per (level, output): the largest ratio over converged stable rows, and the grid frequency above
/// which every converged row has a ratio < 1 (grid values, not refined).
struct OutputTrack {
  std::optional<double> peak_hz, peak_value, peak_amplitude;
  std::size_t peak_i = 0;
  long last_hit = -1;  // last grid index with a converged ratio >= 1
};

/// The summary of one (level, output) from its track: the peak over the rows the track took, and
/// the grid frequency above which every converged row is below 1 when the next grid point was
/// solved (`solved_at[i]`), else "not known above". Notes are the caller's.
inline LevelReport output_report(const std::string& solver, ExcitationKind kind, double level,
                                 const std::vector<double>& grid, std::size_t solved, const OutputTrack& t,
                                 const std::vector<char>& solved_at) {
  LevelReport rep;
  rep.solver = solver;
  rep.kind = kind;
  rep.level = level;
  rep.frequencies = grid.size();
  rep.solved = solved;
  rep.peak_hz = t.peak_hz;
  rep.peak_value = t.peak_value;
  rep.peak_z_m = t.peak_amplitude;
  rep.amplitude_name = "|X|";  // an output's absolute motion, not a relative displacement
  rep.peak_refined = false;
  rep.peak_at_grid_end = t.peak_hz && (t.peak_i == 0 || t.peak_i + 1 == grid.size());
  rep.onset_refined = false;
  const bool ascending = grid.size() < 2 || grid.front() < grid.back();
  if (kind != ExcitationKind::Force && ascending && solved > 0) {
    const std::size_t next = static_cast<std::size_t>(t.last_hit + 1);
    if (next < grid.size()) {
      if (solved_at[next]) {
        rep.isolation_onset_hz = grid[next];
        rep.isolation_at_start = t.last_hit < 0;
      } else {
        rep.isolation_unknown_above_hz = t.last_hit >= 0 ? grid[static_cast<std::size_t>(t.last_hit)] : grid[0];
      }
    }
  }
  return rep;
}

inline SweepRow body_row(ExcitationKind kind, double level, double f_hz, int branch, double amplitude, double ratio,
                         double phase_deg, double storage, double eta, bool converged, int iterations, bool stable,
                         std::string status) {
  SweepRow r;
  r.solver = "iterative";
  r.excitation = kind;
  r.level = level;
  r.frequency_hz = f_hz;
  r.branch = branch;
  r.z_amplitude_m = amplitude;
  r.transmissibility = ratio;
  r.phase_deg = phase_deg;
  r.storage_N_per_m = storage;
  r.loss_factor = eta;
  r.converged = converged;
  r.iterations = iterations;
  r.stable = stable;
  r.status = std::move(status);
  return r;
}

/// Samples per period of the peak-acceleration time series of a harmonic-balance row.
inline constexpr int kPeakSamples = 512;

/// max over t of |sum_h -(h w)^2 (a_h cos h wt + b_h sin h wt) + base''(t)| for the coefficients
/// `c` = [a_0, a_1, b_1, ...] of a motion and the base acceleration amplitude `base_acc` along the
/// output (the base moves as Re(Y e^{j wt}), y'' = -w^2 Y cos wt for real Y; 0 for an absolute motion).
inline double peak_acceleration(const std::vector<double>& c, int H, double omega, double base_acc) {
  constexpr double kPi = 3.14159265358979323846;
  double peak = 0.0;
  for (int j = 0; j < kPeakSamples; ++j) {
    const double th = 2.0 * kPi * j / kPeakSamples;
    double a = base_acc * std::cos(th);
    for (int h = 1; h <= H; ++h) {
      const double hw2 = (h * omega) * (h * omega);
      a -= hw2 * (c[static_cast<std::size_t>(2 * h - 1)] * std::cos(h * th) +
                  c[static_cast<std::size_t>(2 * h)] * std::sin(h * th));
    }
    peak = std::max(peak, std::abs(a));
  }
  return peak;
}

/// Harmonic balance rows at a grid frequency f: every crossing of f by every curve (points with
/// frequency_hz and coefficients), solved at f by `solve(guess)` from the coefficients
/// interpolated between the two bracketing curve points, once per distinct steady state (both
/// directions trace one curve). any_crossing: some curve reaches f.
template <class Point, class Curve, class Solve>
std::vector<Point> crossings(const std::vector<Curve>& curves, double f, bool& any_crossing, Solve solve) {
  std::vector<Point> found;
  any_crossing = false;
  for (const Curve& c : curves)
    for (std::size_t k = 0; k + 1 < c.points.size(); ++k) {
      double fa = c.points[k].frequency_hz, fb = c.points[k + 1].frequency_hz;
      // a curve's ends lie on the band's ends up to rounding: a grid end there is on the curve
      const double near = 1e-9 * f;
      if (std::abs(fa - f) <= near) fa = f;
      if (std::abs(fb - f) <= near) fb = f;
      // each segment holds its start point, and the curve's last segment its end too (a downward
      // curve's first point, the band's high end, is its first segment's start)
      const bool last = k + 2 == c.points.size();
      const bool crosses = (fa < fb && fa <= f && (f < fb || (last && f == fb))) ||
                           (fb < fa && f <= fa && (f > fb || (last && f == fb)));
      if (!crosses) continue;
      any_crossing = true;
      const double t = (f - fa) / (fb - fa);
      std::vector<double> guess(c.points[k].coefficients.size());
      for (std::size_t q = 0; q < guess.size(); ++q)
        guess[q] = (1.0 - t) * c.points[k].coefficients[q] + t * c.points[k + 1].coefficients[q];
      Point p = solve(guess);
      // the same steady state reached from two crossings (both directions trace one curve) is one
      bool same = false;
      for (const Point& e : found) {
        if (!e.converged() || !p.converged()) continue;
        double diff = 0.0, mag = 0.0;
        for (std::size_t q = 0; q < p.coefficients.size(); ++q) {
          diff = std::max(diff, std::abs(p.coefficients[q] - e.coefficients[q]));
          mag = std::max(mag, std::abs(e.coefficients[q]));
        }
        same = same || diff <= 1e-7 * mag;
      }
      if (!same) found.push_back(std::move(p));
    }
  return found;
}

}  // namespace wri::study::multi_output
