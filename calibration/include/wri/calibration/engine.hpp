#pragma once
/// \file engine.hpp
/// The effect-selection engine both calibration front ends share (docs/calibration.md,
/// docs/frf_fit.md). A candidate physical effect is a model extension with its own parameters; it
/// is added only while it lowers the error on data HELD OUT of the fit by more than the noise the
/// data show explains, one effect per round, the best first. This header is the vocabulary of that
/// loop: the effect catalogue (which front end can test which effect), an accepted Effect and a
/// Rejected one with their evidence numbers, the selection rules, the paired test on per-point
/// held-out errors, a fit the optimiser could not complete, the progress callback and the
/// summary.json pieces.
///
/// The two front ends:
///  - material.hpp: material tests, characterisation tables and raw sine-test loops
///    (held out: leave-one-condition/amplitude-group-out; noise measured from the data);
///  - frf_fit.hpp: system frequency responses of a mass on isolators (held out: whole excitation
///    levels; noise from the curves' roughness), fitted through the iterative solver.
/// The library never prints; progress goes to an optional callback.

#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wri/core/numerics/nlopt_run.hpp"

namespace wri::calibration {

/// The data a calibration learns from.
enum class FrontEnd {
  Material,  ///< characterisation tables and raw sine-test loops of one isolator
  System,    ///< frequency responses of a mass on isolators
};

/// One candidate effect and where it can be tested.
struct EffectInfo {
  const char* name;
  bool material;      ///< testable on material tests
  bool system;        ///< testable on system frequency responses
  const char* model;  ///< the model term it adds
};

/// Every candidate effect, in one order: the material front end tests its effects in this order,
/// the system front end its own.
const std::vector<EffectInfo>& effect_catalogue();

/// The effects `front_end` tests, in the catalogue's order: Material "viscous", "preload",
/// "asymmetry", "hardening", "loss_floor", "backlash", "cyclic_hardening"; System "added_mass",
/// "viscous", "loss_floor".
const std::vector<std::string>& effect_names(FrontEnd front_end);

/// An effect the held-out evidence supports.
struct Effect {
  std::string name;
  std::string evidence;                      ///< which residual revealed it, and the held-out numbers
  std::map<std::string, double> parameters;  ///< fitted values, named as in the model file
  double error_after = 0.0;                  ///< held-out error with it
  double statistic = 0.0;                    ///< paired t of the held-out improvement (paired_t)
};

/// Why an effect was not added.
enum class RejectionKind {
  NotTestable,     ///< the data cannot show it (e.g. one frequency for a dashpot)
  WithinNoise,     ///< the error without it is already at the noise level
  NotSignificant,  ///< the held-out improvement is not more than noise explains
  Superseded,      ///< significant, but a better candidate took its part (or max_effects was reached)
  Implausible,     ///< the fit improves, but the data contradict the physics (free play without a plateau)
  FitFailed,       ///< the optimiser could not complete its fit (FitFailure): no evidence either way
};

/// A candidate effect that was not added.
struct Rejected {
  std::string name;
  std::string reason;  ///< the numbers the decision used, in words
  RejectionKind kind = RejectionKind::NotSignificant;
  double error_after = std::numeric_limits<double>::quiet_NaN();  ///< held-out error with it (NaN: not fitted)
  double statistic = std::numeric_limits<double>::quiet_NaN();    ///< paired t (NaN: not tested)
};

/// The rules both front ends apply to a candidate (each front end adds its own tests, and holds its
/// own defaults: MaterialOptions, SystemOptions). A candidate is added only while the current
/// held-out error exceeds noise_margin times the noise, its held-out error is at most
/// (1 - min_relative_gain) times the current one, and the paired t of the per-point improvement
/// reaches t_threshold; at most max_effects are added.
struct SelectionRules {
  int max_effects = 5;
  double t_threshold = 1.0;
  double min_relative_gain = 0.10;
  double noise_margin = 1.15;
};

/// The paired t statistic of an improvement from per-point differences d_i = error before - error
/// after (each front end defines the per-point held-out error): mean(d) over its standard error.
/// 0 with fewer than two points; when the differences do not scatter, +infinity if their mean is
/// positive, else 0.
double paired_t(const std::vector<double>& differences);

/// (before - after) / before, 0 when before <= 0.
double relative_gain(double before, double after) noexcept;

/// A fit the optimiser (NLopt) could not complete: the calibration goes on from the best point it
/// reached, and the result says so (summary.json "fit_failures", report.md). NLopt stopping on
/// round-off is not a failure (the best point is kept, as always).
struct FitFailure {
  std::string stage;  ///< which fit: "baseline", "candidate viscous", "noise", ...
  std::string what;   ///< NLopt's text
  int count = 1;      ///< how many fits of that stage failed (held-out folds refit too)
};

/// Adds a failure of `stage` to `log` (counted into the entry of the same stage if there is one).
void record_failure(std::vector<FitFailure>& log, const std::string& stage, const std::string& what);

/// The outcome of one optimiser run (numerics::run_nlopt): true when a stopping criterion was met
/// or round-off stopped it (the best point is kept); otherwise the failure is recorded in `log`
/// under `stage` with NLopt's text and false returned. The caller goes on from the point the
/// optimiser left in its x (the best one so far): no failure is lost silently.
bool record_outcome(const numerics::NloptOutcome& outcome, std::vector<FitFailure>& log, const std::string& stage);

/// summary.json pieces shared by both front ends:
/// [{"name", "evidence", "parameters", "error_after"}], [{"name", "reason", "error_after" (null when
/// not fitted)}] and [{"stage", "what", "count"}].
nlohmann::json effects_json(const std::vector<Effect>& effects);
nlohmann::json rejected_json(const std::vector<Rejected>& rejected);
nlohmann::json fit_failures_json(const std::vector<FitFailure>& failures);

/// Progress of a calibration, one line of text at a time.
using Progress = std::function<void(const std::string&)>;

}  // namespace wri::calibration
