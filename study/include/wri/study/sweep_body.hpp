#pragma once
/// \file sweep_body.hpp
/// Frequency sweeps of a rigid body on many isolators (docs/multibody.md §Iterative method on the
/// rigid body, §Sweep CSV of a rigid body): one CSV row per (level, frequency, solution, output),
/// the rows of sweep.hpp with the output named (SweepRow::output). What `wri sweep` runs on a
/// rigid-body system file. Nothing here prints; bad settings throw SettingError naming the setting.

#include <optional>
#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/iterative/body.hpp"
#include "wri/study/sweep.hpp"

namespace wri::study {

/// Which method sweeps the body (one case of sweep_body's switch each).
enum class BodySolverKind {
  Iterative,  ///< iterative::BodySolver, continuation in both directions
  Hbm,        ///< hbm::BodyHarmonicBalance: arclength continuation, rows at the grid's crossings
  Ruzicka,    ///< Ruzicka's closed form: only when the body reduces exactly to one axis
};

struct BodySweepSettings {
  BodySolverKind solver = BodySolverKind::Iterative;
  std::optional<Definition> definition;  ///< none: first-harmonic (every axis model's amplitude model)
  iterative::BodyOptions options;
  Vec3 base_direction{0.0, 0.0, 1.0};  ///< the base translation's (or the force's, at the CG) direction
  std::vector<std::string> outputs;    ///< labels (BodyOutput::label); empty: default_body_outputs
  bool up = true, down = true;         ///< continuation directions (at least one)
  /// Harmonic balance (solver Hbm): H and N (odd_only is refused on a body); its own directions
  /// (up: from the grid's low end; down: from the high end).
  HbmSettings hbm;
};

/// The body with excitation along `direction` is exactly one mass on n identical isolators along
/// it: every mount has an axis along the direction (within 1e-12) with the same model (same kind,
/// the same k(Z) at amplitudes from 0.1 to 100 x its characteristic displacement, to 1e-12), the
/// same dashpot and structural loss along it, the other axes perpendicular, and the mounts'
/// centroid on the line through the CG along the direction (so nothing couples translation with
/// rotation). Returns that System, or nothing with the reason in *why.
std::optional<System> single_axis_equivalent(const BodySystem& system, const Vec3& direction, std::string* why);

/// The sweep of a rigid body at the levels of `spec` (each level a BodyExcitation::along the
/// direction), rows streamed into `sink` in grid order per level, one report per (level, output):
/// its peak over the converged solutions only. Throws SettingError("base_direction") for a zero or
/// non-finite direction, SettingError("output") for an unknown label, SettingError("options") for
/// invalid options, SettingError("solver") for a method that does not apply, with the reason.
SweepResult sweep_body(const BodySystem& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                       const BodySweepSettings& settings, RowSink& sink, const ProgressFn& progress = {});

/// The harmonic-balance sweep of the body: per level and direction one pseudo-arclength curve
/// over the grid's band (hbm::continue_in_frequency); every grid frequency the curve crosses is
/// solved by Newton's method at exactly that frequency from the coefficients interpolated between
/// the two bracketing curve points (as sweep_hbm does for one axis), once per crossing. Rows carry
/// the first harmonic of each output (amplitude, ratio to the base amplitude or force, phase), the
/// peak acceleration ratio of translations from the time series of all harmonics, and the
/// stability verdict (BodyHarmonicBalance::stability: Hill's method for memory-free laws, the
/// Floquet map for laws with memory): `stability_unknown` in the status where neither gives one (a
/// law on the generic AFT path, an unconverged point), and such rows count as not known stable. A
/// grid frequency no curve
/// reaches is a converged=false row `not_reached`.
SweepResult sweep_body_hbm(const BodySystem& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                           const BodySweepSettings& settings, RowSink& sink, const ProgressFn& progress = {});

/// The rows of one solved grid point (a BodyPoint of iterative::sweep_body) for each output, as
/// sweep_body writes them. Returns the number of converged solutions.
std::size_t append_body_point_rows(const BodySystem& system, const iterative::BodyPoint& point,
                                   const BodyExcitation& excitation, ExcitationKind kind, double level,
                                   const std::vector<BodyOutput>& outputs, std::vector<SweepRow>& rows);

}  // namespace wri::study
