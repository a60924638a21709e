#pragma once
// What every solver behind `wri sweep` shares: the command-line parsing of excitations and
// frequency grids, the row record of the CSV, the CSV writer, the picture, the per-level
// report, the progress bar and the thread pool of --threads. A solver (iterative, ruzicka, hbm)
// turns its results into SweepRow and LevelReport and leaves the rest to this file
// (cmd_sweep_common.cpp).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "wri/core/system.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/iterative/sweep.hpp"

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

/// A system file for a command that needs a mass on isolators (`option` names it, e.g. --system):
/// io::read_system, and InputError naming the file when it is a bare isolator file.
System read_payload_system(const std::string& path, const std::string& option);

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
  // Harmonic balance only (the CSV of --solver hbm and all has these two columns before status):
  /// max|x''(t)| / max|y''(t)| (base) or max|x''(t)| / F [m/s^2 per N] (force); NaN: none.
  double peak_accel_ratio = std::numeric_limits<double>::quiet_NaN();
  int harmonics = 0;            ///< H of the harmonic balance; 0: not a harmonic-balance row (empty cell)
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
std::string csv_header(bool harmonic_columns = false, bool accel_column = false);
/// The mass's peak acceleration of a converged base-acceleration row [m/s^2]: max|x''| =
/// peak_accel_ratio A (harmonic balance) or the first harmonic's w^2 |X| = |T| A; NaN otherwise.
double peak_accel_m_per_s2(const SweepRow& r);
/// Header and rows (with peak_accel_m_per_s2 when the rows are of base acceleration); NaN or
/// infinite numbers become empty cells.
std::string to_csv(const std::vector<SweepRow>& rows, bool harmonic_columns = false);
/// Writes the CSV to stdout ("-" or empty) or atomically to a file.
void write_csv(const std::string& path, const std::vector<SweepRow>& rows, bool harmonic_columns = false);
/// Appends the rows of [begin, end) as to_csv writes them, without the header.
void append_csv_rows(std::string& out, const SweepRow* begin, const SweepRow* end, bool harmonic_columns);

/// The CSV of a sweep written while it is computed, so a run of any grid size holds only the
/// rows of the last few blocks: rows go to stdout ("-" or empty) as they come, or to a hidden
/// file beside `path` that commit() renames onto it (a run that fails leaves no file). The bytes
/// are those of write_csv for the same rows in the same order. With threads > 1 the rows of a
/// flush are formatted on the threads in contiguous parts joined in order.
///
/// For the picture, the rows of every `plot_stride`-th grid point are kept (plot_rows()): all of
/// them on an ordinary grid, a thinned subset (at most about kPlotFrequencies) on a huge one.
class CsvStream {
 public:
  /// Most grid frequencies per level kept for the picture.
  static constexpr std::size_t kPlotFrequencies = 20000;

  CsvStream(const std::string& path, bool harmonic_columns, int threads, bool keep_for_plot, std::size_t grid_size);
  ~CsvStream();
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  /// One row of grid point `grid_index` (of its level).
  void add(SweepRow row, std::size_t grid_index);
  /// Writes what is buffered and moves the file onto its name. Throws wri::InputError on failure.
  void commit();

  std::size_t rows() const { return m_rows; }
  std::size_t unconverged_rows() const { return m_unconverged; }
  const std::vector<SweepRow>& plot_rows() const { return m_plot; }

 private:
  void flush();
  std::string m_path, m_tmp, m_target;  // m_target: the regular file m_tmp replaces (a link followed)
  bool m_harmonic, m_keep, m_to_stdout, m_header_written = false;
  int m_threads;
  std::size_t m_stride, m_rows = 0, m_unconverged = 0;
  std::FILE* m_file = nullptr;
  std::vector<SweepRow> m_buffer, m_plot;
  std::vector<std::string> m_parts;
};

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

/// A solver's summary of one level, in words and numbers.
struct LevelReport {
  ExcitationKind kind = ExcitationKind::BaseDisplacement;
  double level = 0.0;
  std::size_t frequencies = 0, solved = 0;  ///< grid points; of which with a converged solution
  std::optional<double> peak_hz, peak_value, peak_z_m;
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
  std::string solver;  ///< set by --solver all: format_reports then heads each solver's block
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

/// What a solver hands back to the command: rows (unless they were streamed into a CsvStream),
/// one report per level, a subtitle.
struct SolverOutput {
  std::vector<SweepRow> rows;
  std::vector<LevelReport> reports;
  std::size_t converged = 0;  ///< converged solutions over all levels
  std::size_t points = 0;     ///< (frequency, level) points
  std::string subtitle;
  std::vector<std::string> warnings;  ///< printed on stderr by the command (e.g. a solver skipped)
};

/// The iterative solver's settings as wri sweep takes them from its options.
struct IterativeSettings {
  std::optional<Definition> definition;  ///< none: the model's own (a table's), else first-harmonic
  iterative::Method method = iterative::Method::Robust;
  iterative::FixedPointStart start = iterative::FixedPointStart::Previous;
  iterative::Options options;  ///< tolerances and the amplitude grid (0: from the model and the run)
  int threads = 1;             ///< frequency blocks in parallel (robust; same output as 1)
};

/// The sweep by the iterative solver, rows streamed into `sink`, one report per level (the
/// reports of wri sweep). Throws CLI::ValidationError when the options are not valid.
SolverOutput run_iterative(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                           const IterativeSettings& settings, CsvStream& sink);

/// A progress bar on stderr while a long run is going and stderr is a terminal (never with
/// set_quiet(true), --quiet).
class Progress {
 public:
  explicit Progress(std::size_t total);
  /// Switches every progress bar of this process off (--quiet).
  static void set_quiet(bool quiet);
  ~Progress();
  /// `done` of `total` steps; draws at most every ~0.1 s, starting after ~0.5 s.
  void update(std::size_t done);

 private:
  std::size_t m_total;
  bool m_enabled, m_drawn = false;
  double m_start, m_last = 0.0;
};

/// Progress shared by worker threads: add() counts finished steps from any thread; whichever
/// thread gets the lock draws (Progress itself is single-threaded).
class SharedProgress {
 public:
  explicit SharedProgress(std::size_t total) : m_progress(total) {}
  void add(std::size_t steps) {
    const std::size_t done = m_done.fetch_add(steps) + steps;
    std::unique_lock<std::mutex> lock(m_mutex, std::try_to_lock);
    if (lock.owns_lock()) m_progress.update(done);
  }

 private:
  Progress m_progress;
  std::atomic<std::size_t> m_done{0};
  std::mutex m_mutex;
};

/// Runs task(i) for i = 0 .. count-1 on `threads` std::threads (the calling thread is one of
/// them), handing out indices in order as threads become free. Every task writes only its own
/// result slot, so the results do not depend on the number of threads or on the schedule. An
/// exception is rethrown after all threads have stopped: the one of the lowest task index, as the
/// serial loop (threads <= 1) would have thrown first.
template <class Task>
void parallel_for(std::size_t count, int threads, const Task& task) {
  if (threads <= 1 || count <= 1) {
    for (std::size_t i = 0; i < count; ++i) task(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(count);
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const std::size_t extra = std::min<std::size_t>(static_cast<std::size_t>(threads), count) - 1;
  for (std::size_t t = 0; t < extra; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace wri::app::sweep
