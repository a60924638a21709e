#pragma once
// What every solver behind `wri sweep` shares: the command-line parsing of excitations and
// frequency grids, the row record of the CSV, the CSV writer, the picture and the per-level
// report. A solver (iterative now; hbm, ruzicka later) turns its results into SweepRow and
// LevelReport and leaves the rest to this file (cmd_sweep_common.cpp).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace wri::app::sweep {

/// Standard gravity for "0.5g" levels [m/s^2].
constexpr double kStandardGravity = 9.80665;

enum class ExcitationKind {
  BaseDisplacement,  ///< level Y [m]; response X/Y
  BaseAcceleration,  ///< level A [m/s^2], Y = A / w^2; response X/Y
  Force,             ///< level F [N] on the mass; response X/F [m/N]
};

/// "base_displacement", "base_acceleration", "force" (the CSV `excitation` column).
const char* to_string(ExcitationKind kind);

/// The excitation levels of one run, in SI.
struct ExcitationSpec {
  ExcitationKind kind = ExcitationKind::BaseDisplacement;
  std::vector<double> levels;
};

/// "START:STOP:COUNT[:log|:lin]" -> COUNT frequencies [Hz], all > 0, ascending, end points exact.
/// Throws CLI::ValidationError naming `option`.
std::vector<double> parse_frequency_grid(const std::string& text, const std::string& option);

/// "0.5g,1g,3.2" -> accelerations [m/s^2] (a trailing g multiplies by 9.80665); all > 0.
std::vector<double> parse_acceleration_list(const std::string& text, const std::string& option);

/// Positive finite numbers; throws CLI::ValidationError naming `option`.
std::vector<double> parse_positive_list(const std::string& text, const std::string& option);

/// A level as a person reads it: "Y = 0.075 mm", "A = 0.5 g (4.903 m/s^2)", "F = 2 N".
std::string describe_level(ExcitationKind kind, double level);

/// One CSV row: one frequency, level and branch. A frequency with no solution has one row with
/// branch -1, no values (empty cells) and converged = false.
struct SweepRow {
  std::string solver;           ///< "iterative", "hbm", "ruzicka"
  ExcitationKind excitation = ExcitationKind::BaseDisplacement;
  double level = 0.0;           ///< SI: m, m/s^2 or N
  double frequency_hz = 0.0;
  int branch = 0;               ///< continuous piece of the curve at this level; -1: none
  double z_amplitude_m = 0.0;   ///< isolator deflection amplitude Z
  double transmissibility = 0.0;  ///< |X/Y| (base) or |X/F| [m/N] (force)
  double phase_deg = 0.0;       ///< of X/Y or X/F
  double storage_N_per_m = 0.0;   ///< n k'(Z), the isolator set
  double loss_factor = 0.0;       ///< k''(Z) / k'(Z)
  bool converged = false;
  int iterations = 0;
  bool stable = false;
  std::string status;           ///< solver's word for the point: "converged", "oscillating", ...
};

/// The header row, without newline.
std::string csv_header();
/// Header and rows; NaN or infinite numbers become empty cells.
std::string to_csv(const std::vector<SweepRow>& rows);
/// Writes the CSV to stdout ("-" or empty) or atomically to a file.
void write_csv(const std::string& path, const std::vector<SweepRow>& rows);

/// Draws |T| (or |X/F|) against frequency on log-log axes, one curve per level; unstable
/// branches dashed, unconverged points left out (a gap). Atomic (write_svg).
void write_plot(const std::string& path, const std::string& title, ExcitationKind kind,
                const std::vector<SweepRow>& rows);

/// A solver's summary of one level, in words and numbers.
struct LevelReport {
  ExcitationKind kind = ExcitationKind::BaseDisplacement;
  double level = 0.0;
  std::size_t frequencies = 0, solved = 0;  ///< grid points; of which with a converged solution
  std::optional<double> peak_hz, peak_value, peak_z_m;
  bool peak_unbounded = false;
  std::optional<double> isolation_onset_hz;
  bool isolation_at_start = false;
  std::vector<std::string> notes;  ///< one line each: folds, slip state, unconverged bands
};

/// The reports as text, one block per level.
std::string format_reports(const std::vector<LevelReport>& reports);

/// A progress bar on stderr while a long run is going and stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::size_t total);
  ~Progress();
  /// `done` of `total` steps; draws at most every ~0.1 s, starting after ~0.5 s.
  void update(std::size_t done);

 private:
  std::size_t m_total;
  bool m_enabled, m_drawn = false;
  double m_start, m_last = 0.0;
};

}  // namespace wri::app::sweep
