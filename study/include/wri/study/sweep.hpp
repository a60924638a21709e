#pragma once
/// \file sweep.hpp
/// Frequency sweeps of a system as a study: every solver (iterative, harmonic balance, Ruzicka's
/// closed form) on a grid of frequencies at several excitation levels, written as the rows of one
/// CSV format and summarised per level in one report type. This is what `wri sweep`, `wri
/// predict` and `wri batch` call; a design loop or a script gets the same rows and reports by
/// calling it directly.
///
/// - Rows stream into a RowSink as they are solved (a window of the grid at a time): a CsvStream
///   writes them (the memory of a sweep then does not grow with the grid), a RowCollector keeps them.
/// - `threads` > 1 splits the work into tasks whose results do not depend on the schedule: the
///   output is byte for byte that of one thread.
/// - Nothing here prints. Progress is reported through a callback; bad settings throw
///   SettingError naming the setting; a model a solver cannot use throws std::invalid_argument.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <limits>
#include <atomic>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wri/core/excitation.hpp"
#include "wri/core/system.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/iterative/sweep.hpp"

namespace wri::study {

/// A setting of a sweep that cannot be used (H out of range, an odd-only law that is not odd,
/// tolerances that are not valid). setting() names it as the settings structs spell it
/// ("harmonics", "samples", "odd_only", "options", "force").
class SettingError : public std::invalid_argument {
 public:
  SettingError(std::string setting, const std::string& message)
      : std::invalid_argument(message), m_setting(std::move(setting)) {}
  const std::string& setting() const noexcept { return m_setting; }

 private:
  std::string m_setting;
};

/// Called with (done, total) steps of a run as it goes, from one thread at a time.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Standard gravity for "0.5g" levels [m/s^2].
constexpr double kStandardGravity = 9.80665;

/// The kind of excitation (wri/core/excitation.hpp, every solver's): base displacement Y [m] or
/// base acceleration A [m/s^2] (response X/Y), or a force F [N] on the mass (response X/F [m/N]);
/// wri::to_string gives the CSV `excitation` column.
using wri::ExcitationKind;

/// The excitation levels of one run, in SI.
struct ExcitationSpec {
  ExcitationKind kind = ExcitationKind::BaseDisplacement;
  std::vector<double> levels;
};

/// A level as a person reads it: "Y = 0.075 mm", "A = 0.5 g (4.903 m/s^2)", "F = 2 N".
std::string describe_level(ExcitationKind kind, double level);

/// The library's excitation of one level.
iterative::Excitation to_iterative(ExcitationKind kind, double level);

/// The iterative solver's options for `system` swept over `grid` at the levels of `spec`, as every
/// command running the iterative solver sets them (wri sweep, predict, batch): `given`
/// (tolerances, grid density, z_min, z_max from the command line or the case) with, when z_max is
/// not given (0) and the excitation moves the base, the amplitude grid extended to 10 x the largest
/// base amplitude the run asks for (Y = A / w_min^2 for accelerations), at most 1e3 m and the
/// model's validity limit, so large base motions are solved instead of flagged. Not validated
/// (Options::is_valid is the caller's, for its own message).
iterative::Options iterative_options(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                                     iterative::Options given);

/// One CSV row: one frequency, level and branch. A frequency with no solution has one row with
/// branch -1, no values (empty cells) and converged = false.
struct SweepRow {
  std::string solver;  ///< "iterative", "hbm", "ruzicka"
  ExcitationKind excitation = ExcitationKind::BaseDisplacement;
  double level = 0.0;  ///< SI: m, m/s^2 or N
  double frequency_hz = 0.0;
  int branch = 0;                 ///< continuous piece of the curve at this level; -1: none
  double z_amplitude_m = 0.0;     ///< isolator deflection amplitude Z
  double transmissibility = 0.0;  ///< |X/Y| (base) or |X/F| [m/N] (force)
  double phase_deg = 0.0;         ///< of X/Y or X/F
  double storage_N_per_m = 0.0;   ///< n k'(Z), the isolator set
  double loss_factor = 0.0;       ///< k''(Z) / k'(Z)
  bool converged = false;
  int iterations = 0;
  bool stable = false;
  std::string status;  ///< solver's word for the point: "converged", "oscillating", ...
  // Harmonic balance only (the CSV of --solver hbm and all has these two columns before status):
  /// max|x''(t)| / max|y''(t)| (base) or max|x''(t)| / F [m/s^2 per N] (force); NaN: none.
  double peak_accel_ratio = std::numeric_limits<double>::quiet_NaN();
  int harmonics = 0;  ///< H of the harmonic balance; 0: not a harmonic-balance row (empty cell)
  /// Rigid body (sweep_body.hpp): the output's label (wri::BodyOutput::label: cg.z,
  /// point:NAME.x, mount:A1.tc); the CSV then has an `output` column before frequency_hz. Empty for
  /// a single-axis system (no column); every row of one run has one or none.
  std::string output{};
  /// Rigid body: false for an output with no translational acceleration (a rotation, a mount
  /// axis's deflection): peak_accel_m_per_s2 is then empty.
  bool translation_output = true;
};

/// Appends the rows of one level's iterative sweep as `wri sweep --solver iterative` writes them
/// (a frequency without a solution: one converged=false row, status no_solution_below_z_max or
/// the point's status; each solution's status with ;range, ;more_above_z_max,
/// ;too_many_solutions). Returns the number of converged solutions.
std::size_t append_iterative_rows(const iterative::LevelSweep& sweep, ExcitationKind kind, double level,
                                  std::vector<SweepRow>& rows);

/// Appends the rows of one grid point's solutions (a PointResult of a level's sweep, its branches
/// labelled), as append_iterative_rows does for each point of a LevelSweep.
std::size_t append_iterative_point_rows(const iterative::PointResult& point, ExcitationKind kind, double level,
                                        std::vector<SweepRow>& rows);

/// The header row, without newline. `harmonic_columns` inserts `peak_accel_ratio,harmonics`
/// before `status` (--solver hbm and all), `accel_column` then `peak_accel_m_per_s2` (base
/// acceleration runs), so `status` is always the last column.
/// `output_column` inserts `output` before `frequency_hz` (a rigid body's rows, SweepRow::output).
std::string csv_header(bool harmonic_columns = false, bool accel_column = false, bool output_column = false);
/// The mass's peak acceleration of a converged base-acceleration row [m/s^2]: max|x''| =
/// peak_accel_ratio A (harmonic balance) or the first harmonic's w^2 |X| = |T| A; NaN otherwise.
double peak_accel_m_per_s2(const SweepRow& r);
/// Header and rows (with peak_accel_m_per_s2 when the rows are of base acceleration); NaN or
/// infinite numbers become empty cells.
std::string to_csv(const std::vector<SweepRow>& rows, bool harmonic_columns = false);
/// Appends the rows of [begin, end) as to_csv writes them, without the header.
void append_csv_rows(std::string& out, const SweepRow* begin, const SweepRow* end, bool harmonic_columns);

/// Where a sweep puts its rows, in order: per level, per grid index, every solution.
class RowSink {
 public:
  virtual ~RowSink() = default;
  /// One row of grid point `grid_index` (of its level).
  virtual void add(SweepRow row, std::size_t grid_index) = 0;
};

/// Keeps every row (a library caller that wants them in memory).
class RowCollector final : public RowSink {
 public:
  void add(SweepRow row, std::size_t) override { rows.push_back(std::move(row)); }
  std::vector<SweepRow> rows;
};

/// The CSV of a sweep written while it is computed, so a run of any grid size holds only the
/// rows of the last few blocks: rows go to a hidden file beside `path` that commit() renames onto
/// it (a run that fails leaves no file), into `path` itself when it is a device or descriptor
/// (/dev/null), or into `stream` when one is given (`path` then only names it in messages; the
/// caller's stdout, say). The bytes are those of to_csv for the same rows in the same order. With threads > 1 the rows
/// of a flush are formatted on the threads in contiguous parts joined in order.
///
/// For the picture, the rows of every `plot_stride`-th grid point are kept (plot_rows()): all of
/// them on an ordinary grid, a thinned subset (at most about kPlotFrequencies) on a huge one.
class CsvStream final : public RowSink {
 public:
  /// Most grid frequencies per level kept for the picture.
  static constexpr std::size_t kPlotFrequencies = 20000;

  CsvStream(const std::string& path, bool harmonic_columns, int threads, bool keep_for_plot, std::size_t grid_size,
            std::FILE* stream = nullptr);
  ~CsvStream();
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  void add(SweepRow row, std::size_t grid_index) override;
  /// Writes what is buffered and moves the file onto its name. Throws wri::InputError on failure.
  void commit();

  std::size_t rows() const { return m_rows; }
  std::size_t unconverged_rows() const { return m_unconverged; }
  const std::vector<SweepRow>& plot_rows() const { return m_plot; }

 private:
  void flush();
  std::string m_path, m_tmp, m_target;  // m_target: the regular file m_tmp replaces (a link followed)
  bool m_harmonic, m_keep, m_to_stream, m_header_written = false;
  int m_threads;
  std::size_t m_stride, m_rows = 0, m_unconverged = 0;
  std::FILE* m_file = nullptr;
  std::vector<SweepRow> m_buffer, m_plot;
  std::vector<std::string> m_parts;
};

/// A solver's summary of one level, in words and numbers.
struct LevelReport {
  ExcitationKind kind = ExcitationKind::BaseDisplacement;
  double level = 0.0;
  std::size_t frequencies = 0, solved = 0;  ///< grid points; of which with a converged solution
  std::optional<double> peak_hz, peak_value, peak_z_m;
  /// What peak_z_m is, as the summary names it: "Z" (a single-axis system's relative displacement),
  /// "|X|" (an output's absolute motion amplitude: a body's or a structure's); printed in mm, or
  /// as a number in the output DOF's own unit when `amplitude_in_dof_unit` (a structure's DOF may be
  /// a rotation, which its file does not mark).
  std::string amplitude_name = "Z";
  bool amplitude_in_dof_unit = false;
  /// The peak was located between grid points (further solves); false: the largest grid value,
  /// which a grid coarser than the resonance misses (the summary says so).
  bool peak_refined = false;
  /// The peak lies at the first or last grid frequency: the response may rise beyond the grid.
  bool peak_at_grid_end = false;
  bool peak_unbounded = false;
  std::optional<double> unbounded_near_hz;  ///< where the response reaches the amplitude limit
  std::optional<double> isolation_onset_hz;
  bool isolation_at_start = false;
  bool onset_refined = true;  ///< false: the onset is the first grid frequency with |T| < 1
  /// No onset is stated because |T| >= 1 at this frequency and rows above it were not solved, so
  /// whether (and where) |T| falls below 1 is not known.
  std::optional<double> isolation_unknown_above_hz;
  /// Base acceleration: the largest max|x''| of the mass [m/s^2] over the stable solved rows and
  /// its frequency (the summary prints it in g and m/s^2).
  std::optional<double> peak_accel_m_per_s2, peak_accel_hz;
  std::vector<std::string> notes;  ///< one line each: folds, slip state, unconverged bands
  std::string solver;              ///< set by sweep_all: format_reports then heads each solver's block
};

/// The numbers of an iterative level summary as a report (peak, unboundedness, isolation onset or
/// why it is not known); the caller adds onset_refined and its own notes.
LevelReport level_report(const iterative::LevelSummary& sum, ExcitationKind kind, double level);

/// The reports as text, one block per level.
std::string format_reports(const std::vector<LevelReport>& reports);

/// One solution at one grid frequency, as the branch labelling sees it.
struct BranchKey {
  double z_m = 0.0;  ///< amplitude (> 0)
  bool stable = false;
};

/// Labels the solutions of one level over its frequency grid with branches, exactly as
/// wri::iterative::sweep() does in robust mode (iterative/src/sweep.cpp, "Branches" in
/// iterative/sweep.hpp): neighbouring grid points are joined by an order-preserving matching in
/// ln Z (cost |ln Z_a / Z_b|, plus 10 for a stable-unstable pair, 1000 for leaving a solution
/// unmatched); an unmatched solution starts the next label. points[i] holds grid point i's
/// solutions sorted by Z; labels[i][j] is set. Returns the number of labels used. Used where the
/// library's sweep() is not (frequency blocks solved on several threads, harmonic balance), so
/// every solver numbers branches the same way; tests compare it with the library's labels.
int label_branches(const std::vector<std::vector<BranchKey>>& points, std::vector<std::vector<int>>& labels);

/// label_branches one grid point at a time (a sweep streamed in pieces): label() each point's
/// solutions in grid order; count() is the number of labels used so far.
class BranchLabeller {
 public:
  void label(const std::vector<BranchKey>& point, std::vector<int>& labels);
  int count() const { return m_next; }

 private:
  int m_next = 0;
  bool m_started = false;
  std::vector<BranchKey> m_prev;
  std::vector<int> m_prev_labels, m_move, m_match;
  std::vector<double> m_cost;
};

/// What a sweep hands back: rows (sweep_hbm without a sink; the others always use a sink),
/// one report per level, a subtitle.
struct SweepResult {
  std::vector<SweepRow> rows;
  std::vector<LevelReport> reports;
  std::size_t converged = 0;  ///< converged solutions over all levels
  std::size_t points = 0;     ///< (frequency, level) points
  std::string subtitle;
  std::vector<std::string> warnings;  ///< e.g. a solver left out (for the caller to show)
};

/// Settings of the iterative sweep.
struct IterativeSettings {
  std::optional<Definition> definition;  ///< none: the model's own (a table's), else first-harmonic
  iterative::Method method = iterative::Method::Robust;
  iterative::FixedPointStart start = iterative::FixedPointStart::Previous;
  iterative::Options options;  ///< tolerances and the amplitude grid (0: from the model and the run)
  int threads = 1;             ///< frequency blocks in parallel (robust; same output as 1)
};

/// The sweep by the iterative solver (IterativeSolver::solve, or the fixed point of thesis Table
/// 3.3), rows streamed into `sink`, one report per level. Throws SettingError("options") when the
/// options are not valid.
SweepResult sweep_iterative(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                            const IterativeSettings& settings, RowSink& sink, const ProgressFn& progress = {});

/// Settings of the harmonic balance sweep.
struct HbmSettings {
  int harmonics = 7;      ///< H
  int samples = 0;        ///< N; 0: the solver's default for H and the model
  bool odd_only = false;  ///< odd harmonics only
  bool up = true;         ///< continuation from the low end of the grid
  bool down = false;      ///< continuation from the high end
};

/// Throws SettingError naming "harmonics" or "samples" when a value breaks the limits of harmonic
/// balance (hbm::Options::kMaxHarmonics, kMaxSamples, kMaxSampleMatrix: H in 1 .. 127, N at most
/// 2^20 and N (2H + 1) at most 2^23) or when N is not a power of two > 2H.
void check_hbm_settings(const HbmSettings& settings);

/// The sweep by harmonic balance (hbm/): per level and direction, pseudo-arclength continuation
/// in frequency over the grid's band; then every grid frequency that a curve crosses, once per
/// crossing (a folded curve crosses some frequencies three times), is solved by Newton's method at
/// exactly that frequency from the coefficients interpolated between the two bracketing curve
/// points, and its stability is decided. Rows are only ever converged solutions at the grid
/// frequency; a crossing whose Newton solve fails is a converged=false row without numbers. With
/// `sink`, the rows are written into it a window of grid frequencies at a time (the memory is then
/// independent of the grid size); without, they are returned in SweepResult::rows.
/// Throws std::invalid_argument when the model has no time-domain law (a measured table), and
/// SettingError("odd_only") when the steady state is not odd-symmetric.
SweepResult sweep_hbm(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                      const HbmSettings& settings, int threads, RowSink* sink = nullptr,
                      const ProgressFn& progress = {});

/// Ruzicka's closed form (thesis §3.3) on a bilinear system: every point in closed form (converged,
/// 0 iterations) except where the resonance is unbounded (converged = false, no numbers). Throws
/// std::invalid_argument when the isolator is not bilinear and SettingError("force") for a force
/// excitation (the form is a base-excitation transmissibility).
SweepResult sweep_ruzicka(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                          int threads, RowSink& sink, const ProgressFn& progress = {});

/// Every solver that applies, one after the other into one CSV (the `solver` column tells them
/// apart; the harmonic-balance columns are there): the reports carry their solver's name; a solver
/// that does not apply (Ruzicka on a non-bilinear system, harmonic balance on a measured table) is
/// left out with a line in SweepResult::warnings. A bad setting still throws SettingError.
SweepResult sweep_all(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                      const IterativeSettings& iterative, const HbmSettings& hbm, int threads, RowSink& sink,
                      const ProgressFn& progress = {});

/// Counts the steps of a run from any thread and calls a ProgressFn from one thread at a time
/// (whichever gets the lock; the others skip the call).
class ProgressCounter {
 public:
  ProgressCounter(const ProgressFn& fn, std::size_t total) : m_fn(fn), m_total(total) {}
  void add(std::size_t steps) {
    const std::size_t done = m_done.fetch_add(steps) + steps;
    if (!m_fn) return;
    std::unique_lock<std::mutex> lock(m_mutex, std::try_to_lock);
    if (lock.owns_lock()) m_fn(done, m_total);
  }

 private:
  const ProgressFn& m_fn;
  std::size_t m_total;
  std::atomic<std::size_t> m_done{0};
  std::mutex m_mutex;
};

}  // namespace wri::study
