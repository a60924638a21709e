#pragma once
// The command-line side of the sweeps (wri sweep, predict, batch): parsing excitations and
// frequency grids, the picture, the size note of a huge run, the progress bar. The sweeps
// themselves, their rows, CSV and reports are the library's (wri/study/sweep.hpp); this file
// brings them into wri::app::sweep (cmd_sweep_common.cpp).

#include <cstddef>
#include <string>
#include <vector>

#include "wri/core/system.hpp"
#include "wri/study/sweep.hpp"

namespace wri::app::sweep {

using namespace wri::study;

/// "START:STOP:COUNT[:log|:lin]" -> COUNT frequencies [Hz], all > 0, ascending, end points exact.
/// Throws CLI::ValidationError naming `option`.
std::vector<double> parse_frequency_grid(const std::string& text, const std::string& option);

/// "0.5g,1g,3.2" -> accelerations [m/s^2] (a trailing g multiplies by 9.80665); all > 0.
std::vector<double> parse_acceleration_list(const std::string& text, const std::string& option);

/// Positive finite numbers; throws CLI::ValidationError naming `option`.
std::vector<double> parse_positive_list(const std::string& text, const std::string& option);

/// A system file for a command that needs a mass on isolators (`option` names it, e.g. --system):
/// io::read_system, and InputError naming the file when it is a bare isolator file.
System read_payload_system(const std::string& path, const std::string& option);

/// Writes the CSV to stdout ("-" or empty) or atomically to a file.
void write_csv(const std::string& path, const std::vector<SweepRow>& rows, bool harmonic_columns = false);
/// What a run will produce, said before it starts when the grid is huge: points, rows at least,
/// and the approximate size of the CSV. Empty for an ordinary grid.
std::string cost_note(std::size_t frequencies, std::size_t levels, std::size_t solvers, bool harmonic_columns);

/// Draws |T| (or |X/F|) against frequency on log-log axes, one curve per level (one colour per
/// level); unstable branches dashed, unconverged points left out (a gap). With rows of several
/// solvers, each solver has its own mark: iterative lines, hbm filled circles (open when
/// unstable), ruzicka triangles. When rows carry peak_accel_ratio (hbm), a second panel below
/// draws it over frequency. Atomic (write_svg).
void write_plot(const std::string& path, const std::string& title, ExcitationKind kind,
                const std::vector<SweepRow>& rows);

/// Parses --direction up|down|both into settings; throws CLI::ValidationError naming --direction.
void parse_direction(const std::string& text, HbmSettings& settings);

/// The command-line option of a study setting: "odd_only" -> "--odd-only" ("options" stays).
std::string option_of(const std::string& setting);

/// stdout for "-" or an empty --out (the CsvStream's stream), else nullptr (a file).
std::FILE* output_stream(const std::string& out);

/// A progress bar on stderr while a long run is going and stderr is a terminal (never with
/// set_quiet(true), --quiet).
class ProgressBar {
 public:
  ProgressBar();
  /// Switches every progress bar of this process off (--quiet).
  static void set_quiet(bool quiet);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  /// `done` of `total` steps; draws at most every ~0.1 s, starting after ~0.5 s.
  void update(std::size_t done, std::size_t total);
  /// The study's progress callback drawing this bar.
  ProgressFn callback() {
    return [this](std::size_t done, std::size_t total) { update(done, total); };
  }

 private:
  bool m_enabled, m_drawn = false;
  double m_start, m_last = 0.0;
};

}  // namespace wri::app::sweep
