#pragma once
/// \file report.hpp
/// The validation harness: the canonical cases run through every applicable solver
/// (iterative Table 3.3, harmonic balance, Ruzicka's closed form) and the exact time-domain
/// reference (shooting), cross-checked, with the analytic oracles of docs/design.md §Checked values.
///
/// The library computes everything a report needs: the numbers, the checks and the DATA of every
/// figure. It writes no file and prints nothing; `wri validate` (apps/cmd_validate.cpp) renders
/// report.md, the SVG figures and summary.json from a ValidationReport.
///
/// Checks come in two kinds. A *gated* check is a statement the code must satisfy (iterative =
/// HBM(H = 1) to 1e-8, HBM converged = shooting to 0.2 % on the peak, Ruzicka = its own closed
/// form to 1e-12, the analytic oracles); `wri validate` exits non-zero when one fails. A
/// *reported* check (gated = false) is a finding, e.g. Ruzicka's error against the exact answer:
/// its `pass` says whether the value is under the threshold quoted beside it, nothing more.
///
/// Thread safety: free functions, no shared state. Invalid arguments throw std::invalid_argument.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "wri/core/body_system.hpp"
#include "wri/core/masing.hpp"
#include "wri/core/system.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/excitation.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/validation/accuracy.hpp"
#include "wri/validation/shooting.hpp"

namespace wri::validation {

/// One statement checked by the harness: pass = value <= threshold (both >= 0).
struct Check {
  std::string name;         ///< dotted identifier, e.g. "gate.iterative_vs_hbm_h1.thesis-bilinear"
  double value = 0.0;       ///< the measured error (relative unless the description says otherwise)
  double threshold = 0.0;   ///< the limit it is held to
  bool pass = false;        ///< value <= threshold (and value finite)
  bool gated = false;       ///< a failure makes `wri validate` exit non-zero
  std::string description;  ///< one sentence: what is compared with what
};

/// Builds a Check with pass = isfinite(value) && value <= threshold.
Check make_check(std::string name, double value, double threshold, bool gated, std::string description);

// ---------------------------------------------------------------------------------------------
// Figure data (drawn by apps/, which owns gnuplot).

struct FigureSeries {
  std::string title;
  std::vector<double> x, y;  ///< NaN in y: a gap (an unconverged point), never a made-up value
  bool dashed = false;
  bool points = false;  ///< markers instead of a line
  int axis = 1;         ///< 1: left y axis, 2: right y axis
};

struct FigurePanel {
  std::string title, xlabel, ylabel, y2label;  ///< axis labels carry their units
  bool logx = false, logy = false;
  std::vector<FigureSeries> series;
};

/// A map of one value over a rectangular grid: z[iy * x.size() + ix]; NaN where not computed.
struct HeatMapData {
  std::string title, xlabel, ylabel, zlabel;
  bool logx = false, logy = false;
  std::vector<double> x, y, z;
};

struct Figure {
  std::string file;                 ///< file name without ".svg", unique in the report
  std::string caption;              ///< the Markdown alt text / caption
  std::vector<FigurePanel> panels;  ///< stacked vertically; empty when heat_map is used
  bool is_heat_map = false;
  HeatMapData heat_map;
};

struct Section {
  std::string heading;          ///< "## " heading text
  std::string intro;            ///< one or two sentences: what is compared, what the numbers mean
  std::vector<Figure> figures;  ///< shown after the intro
  std::string body;             ///< Markdown tables and notes, after the figures
};

// ---------------------------------------------------------------------------------------------
// Building blocks (public so that they can be tested on cases with a known answer).

/// One method's response on a frequency grid: |X/Y| (base) or |X/F| [m/N] (force).
struct MethodCurve {
  std::string method;
  std::vector<double> frequency_hz, value;
  std::vector<bool> valid;  ///< converged points; the others carry NaN
  /// HBM and shooting: max|x''| / max|y''| (base) or max|x''| / F (force); NaN otherwise.
  std::vector<double> peak_acceleration_ratio;
  double seconds = 0.0;  ///< wall time spent
};

/// Iterative robust solver (first-harmonic or secant definition). Where several solutions exist
/// the one closest in |T| to `follow` (same grid) is taken, else the stable one with the largest
/// |T|.
MethodCurve iterative_curve(const System& system, Definition definition, const Excitation& excitation,
                            const std::vector<double>& frequency_hz, const MethodCurve* follow = nullptr);
/// The same on an existing solver (its table is built once; a Bouc-Wen table costs ~0.1 s).
MethodCurve iterative_curve(const iterative::IterativeSolver& solver, const Excitation& excitation,
                            const std::vector<double>& frequency_hz, const MethodCurve* follow = nullptr);
/// Harmonic balance, every point solved from the linear start (HarmonicBalance::solve without an
/// initial guess), so a point never inherits the branch of its neighbour.
MethodCurve hbm_curve(const System& system, const hbm::Options& options, const Excitation& excitation,
                      const std::vector<double>& frequency_hz);
/// The exact time-domain reference at every frequency.
MethodCurve shooting_curve(const System& system, const ShootingOptions& options, const Excitation& excitation,
                           const std::vector<double>& frequency_hz);
/// Ruzicka's closed form (bilinear systems, base displacement only); unbounded points are invalid.
MethodCurve ruzicka_curve(const System& system, const Excitation& excitation, const std::vector<double>& frequency_hz);

/// `value` against `reference` on the points valid in both (compare_curves). Throws
/// std::invalid_argument when the grids differ or no point is valid in both.
CurveComparison compare_methods(const MethodCurve& value, const MethodCurve& reference);
/// max(max_rel_band, max_rel_outside): the worst relative error anywhere on the grid.
double worst_relative_error(const CurveComparison& c) noexcept;

/// The maximum of sampled values refined by the parabola through the largest valid sample and its
/// two neighbours (in the abscissa given). found = false when no valid sample exists; at an end of
/// the grid the sample itself is returned.
struct PeakEstimate {
  bool found = false;
  double x = 0.0, value = 0.0;
};
PeakEstimate parabolic_peak(const std::vector<double>& x, const std::vector<double>& y, const std::vector<bool>& valid);
/// The vertex of the parabola through three points (x0 < x1 < x2); returns {x1, y1} when they are
/// collinear or the vertex falls outside [x0, x2].
PeakEstimate parabola_vertex(double x0, double y0, double x1, double y1, double x2, double y2) noexcept;

/// `count` points geometrically spaced from `from` to `to` (count >= 2).
std::vector<double> geometric_grid(double from, double to, int count);
/// `count` points linearly spaced from `from` to `to` (count >= 2).
std::vector<double> linear_grid(double from, double to, int count);

// ---------------------------------------------------------------------------------------------
// The whole run.

/// The canonical cases (docs/design.md §Canonical cases), read by the caller from validation/cases/.
struct Cases {
  System thesis_bilinear;                  ///< thesis-bilinear.json
  System typeB_masing23;                   ///< typeB-masing23.json
  System bouc_wen_benchmark;               ///< bouc-wen-benchmark.json
  System typeB_table;                      ///< typeB-table.json (secant k_dyn, eta as a test machine reports)
  std::vector<BreakPoint> typeB_backbone;  ///< typeB-backbone.csv
  /// canister.json (a rigid body on ten isolators); no mounts: its section is left out.
  BodySystem canister;
};

struct ValidationOptions {
  /// Coarser grids, fewer levels, lower H where the check still means something (the settings
  /// used are listed in ValidationReport::settings).
  bool quick = false;
  /// Called at the start of each section with its name (for progress on stderr).
  std::function<void(std::string_view)> progress;
};

struct ValidationReport {
  bool quick = false;
  std::vector<std::pair<std::string, std::string>> settings;  ///< (setting, value) in words
  std::vector<Section> sections;
  std::vector<Check> checks;
  double seconds = 0.0;  ///< wall time of the whole run

  /// Names of the gated checks that failed (empty: all passed).
  std::vector<std::string> failed_gated() const;
};

/// Runs every section. Throws std::invalid_argument when a case is not the kind expected (e.g.
/// thesis-bilinear not bilinear); solver non-convergence is reported in the sections, never thrown.
ValidationReport run_validation(const Cases& cases, const ValidationOptions& options = {});

}  // namespace wri::validation
