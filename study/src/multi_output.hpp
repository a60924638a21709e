#pragma once
// Rows and per-output summaries shared by the sweeps with named outputs (a rigid body,
// sweep_body.cpp; a flexible structure, sweep_structure.cpp). Internal to wri::study.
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

}  // namespace wri::study::multi_output
