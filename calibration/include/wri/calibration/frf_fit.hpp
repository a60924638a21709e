#pragma once
/// \file frf_fit.hpp
/// The system front end of the calibration engine (engine.hpp): learning an isolator model from
/// system-level frequency responses (docs/frf_fit.md):
/// transmissibility |X/Y| at several base displacement levels Y, or driving-point accelerance
/// |A/F| at several force levels F, of a mass on n identical isolators.
///
/// 1. Identification (thesis eq. 6.5): at each level the resonance frequency f_r gives the
///    first-harmonic storage stiffness of one isolator, k'(Z_r) = m (2 pi f_r)^2 / n, at the
///    relative amplitude reached there, and the peak height gives the loss: at k' n = m w^2
///    |T| = sqrt(1 + eta^2) / eta, so eta = 1 / sqrt(|T|^2 - 1) and Z_r = Y sqrt(|T|^2 - 1)
///    (base), or eta = 1 / (m |A/F|), Z_r = |A/F| F / w^2 (force).
/// 2. Seed: the §7.3 Masing identification (masing_from_kdyn) from that k(Z) curve.
/// 3. Fit: NLopt (BOBYQA, then SLSQP restarts with central-difference gradients) on the Masing
///    model - k_inf, every element stiffness k_j and slip displacement d_j (within a factor 5 of
///    the seed's) and the active effects' parameters - minimising the RMS relative error of |T|
///    (or |A/F|) over the resonance band of each fitted level, every model value coming from the
///    iterative solver (solver.hpp).
/// 4. Effects of system tests (each a term of the system file that every solver uses):
///    `added_mass` (fixture or shaker coupling, §6.2.6: "added_mass_kg", the isolators carry
///    m + dm), `viscous` (a dashpot c between base and mass: "viscous_Ns_per_m") and `loss_floor`
///    (a loss stiffness k''_0 per isolator that does not vanish at small amplitude and does not
///    grow with frequency: the structural loss "structural_loss_N_per_m" of the isolator, which
///    the iterative and HBM solvers add as j k''_0 per isolator). One is added only when it lowers the
///    error on levels HELD OUT of the fit by a margin noise cannot explain (SystemOptions).
///
/// The library never prints; progress goes to an optional callback. Bad files throw InputError
/// naming FILE:LINE:COLUMN.

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wri/calibration/engine.hpp"
#include "wri/calibration/options.hpp"
#include "wri/core/masing.hpp"
#include "wri/core/system.hpp"
#include "wri/iterative/excitation.hpp"

namespace wri::calibration::frf {

enum class FrfKind {
  Transmissibility,  ///< |X/Y| at base displacement amplitudes Y [m]
  Accelerance,       ///< |A/F| [m/s^2 per N] at force amplitudes F [N] on the mass
};

/// "transmissibility", "accelerance".
const char* to_string(FrfKind kind) noexcept;

/// One excitation level of a measured response, frequencies ascending.
struct FrfLevel {
  double level = 0.0;                ///< Y [m], A [m/s^2] (base_acceleration) or F [N]
  bool base_acceleration = false;    ///< transmissibility measured at a constant base acceleration A
  std::vector<double> frequency_hz;  ///< strictly increasing
  std::vector<double> value;         ///< |T| or |A/F|, > 0
  std::vector<int> lines;            ///< 1-based file line of each point
  std::string file;
};

struct FrfData {
  FrfKind kind = FrfKind::Transmissibility;
  std::vector<FrfLevel> levels;  ///< sorted by level
  std::vector<std::string> files;
};

/// Reads system frequency response files (docs/design.md §System frequency response):
/// `frequency_hz,level,transmissibility[,phase_deg]` or `frequency_hz,force_N,accelerance`, units
/// in the header understood (`level[mm]`, `frequency[kHz]`); a level in an acceleration unit
/// (`level[g]`, `level[m/s^2]`) or a `base_accel` column instead of `level` is a base acceleration
/// amplitude A held constant over the sweep. Rows are grouped by level; within a
/// level frequencies must increase strictly down the file; values must be finite and > 0; every
/// level needs at least `min_points` points and its peak inside the measured band. All files must
/// be of one kind. Throws InputError naming FILE:LINE:COLUMN (or FILE:LINE for a level).
FrfData read_frf(const std::vector<std::string>& files, int min_points = 5);

/// The checks every frequency response passes, from files (read_frf) or from arrays: `levels`
/// (each with `file` naming its source and `lines` one 1-based line or row per point; empty
/// `lines` are numbered 1..n) are checked - level > 0 (a base displacement <= 1 m), frequencies > 0
/// and strictly increasing, values finite and > 0, each level at least `min_points` points with
/// its peak inside the band, no level given twice - and sorted by level. `files` lists the sources.
/// Throws InputError naming FILE:LINE (a level's file and the point's line).
FrfData make_frf(FrfKind kind, std::vector<FrfLevel> levels, std::vector<std::string> files, int min_points = 5);

/// Excitation of one level: base displacement Y or force F by the kind; `excitation_of(kind,
/// level)` also gives a base acceleration when the level was measured at one.
iterative::Excitation excitation_of(FrfKind kind, double level) noexcept;
iterative::Excitation excitation_of(FrfKind kind, const FrfLevel& level) noexcept;

/// The eq. 6.5 estimate at one level (see the file comment).
struct ResonanceEstimate {
  double level = 0.0;
  double frequency_hz = 0.0;       ///< f_r, the measured peak refined by a parabola in ln
  double peak = 0.0;               ///< |T| or |A/F| there
  double k_storage_N_per_m = 0.0;  ///< k'(Z_r) of ONE isolator, eq. 6.5
  double loss_factor = 0.0;        ///< from the peak height
  double z_m = 0.0;                ///< Z_r, relative amplitude at resonance
};
ResonanceEstimate estimate_resonance(const FrfLevel& level, FrfKind kind, const System& system);

/// The fitted model: a Masing isolator plus the system-test effects.
struct FrfModel {
  double k_inf = 0.0;                       ///< k_inf [N/m], one isolator
  std::vector<double> slip_displacement_m;  ///< d_j
  std::vector<double> element_k;            ///< k_j [N/m]; Y_j = k_j d_j
  double added_mass_kg = 0.0;               ///< effect `added_mass`
  double viscous_Ns_per_m = 0.0;            ///< effect `viscous`: total dashpot c
  double loss_floor_N_per_m = 0.0;          ///< effect `loss_floor`: structural loss k''_0 of one isolator

  MasingModel masing() const;
  /// `declared` (mass, count, preload, damping) with this isolator, added mass, dashpot c and
  /// structural loss n k''_0 added to the declared ones.
  System system(const System& declared) const;
};

/// The model file: a system file {"mass_kg": m, "added_mass_kg": dm, "isolators": n,
/// "viscous_Ns_per_m": c_total, "preload_m": u_s, "isolator": {"model": "masing", ...,
/// "structural_loss_N_per_m": k''_0 (when the loss floor was fitted)}} (a declared structural loss
/// stays at the top level), readable
/// by io::read_system (every solver) and by `wri predict`.
nlohmann::json model_json(const FrfModel& model, const System& declared);

/// Response of a system at the frequencies of one level: the solution of the iterative solver
/// (robust mode) nearest the measured value in ln where there are several (folds), NaN where none
/// converged.
std::vector<double> predict_level(const System& system, FrfKind kind, const FrfLevel& level);

/// Points of a level inside its resonance band: measured value >= band_fraction * peak.
std::vector<std::size_t> band_points(const FrfLevel& level, double band_fraction);

/// The points every error and fit is taken over: the resonance band (band_points) and, for force
/// tests (accelerance), also every point above the resonance peak - the mass line |A/F| -> 1/m,
/// where an added mass shows and the resonance band alone hardly tells it from a stiffer isolator.
std::vector<std::size_t> error_band(const FrfLevel& level, FrfKind kind, double band_fraction);
/// One sentence naming error_band's points for `kind` (reports, summary.json).
std::string error_band_text(FrfKind kind, double band_fraction);

// FitOptions: options.hpp.

/// Which effects a fit may use; parameters are fitted only for these.
struct EffectSet {
  bool added_mass = false, viscous = false, loss_floor = false;
};

struct FitResult {
  FrfModel model;
  double error = 0.0;  ///< RMS relative error over the band points of the fitted levels
  int evaluations = 0;
  std::string status;  ///< NLopt's stopping reason
};

/// The §7.3 seed from eq. 6.5 estimates (one per fitted level), with `elements` elements whose
/// break points extend from Z_min / 4 to 4 Z_max. `note` says how it was made.
FrfModel seed_model(const std::vector<ResonanceEstimate>& estimates, int elements, std::string* note = nullptr);

/// NLopt fit of the Masing model (and of the effects in `effects`) to the levels `fit_levels`
/// of `data`, starting from `start`.
FitResult fit(const FrfData& data, const System& declared, const std::vector<std::size_t>& fit_levels,
              const FrfModel& start, const EffectSet& effects, const FitOptions& options = {});

/// Relative errors (model - measured) / measured at the band points of one level (NaN where the
/// solver found no converged solution).
struct LevelError {
  double level = 0.0;
  bool held_out = false;
  std::vector<double> frequency_hz, measured, predicted, relative_error;  ///< band points
  double rms = 0.0;
};

/// RMS relative error of |T| (or |A/F|) over the band points of `levels`, pooled; an unconverged
/// point counts as a relative error of 1.
double rms_error(const std::vector<LevelError>& levels);
std::vector<LevelError> level_errors(const FrfData& data, const System& system, double band_fraction,
                                     const std::vector<std::size_t>& held_out);

/// Relative noise of the measured curves, model-free: at each point with two neighbours on each
/// side, ln value minus the cubic (in ln f, non-uniform grids allowed) through those four, over
/// sqrt(1 + sum of the cubic's squared weights) (its scatter for white noise); the median of its
/// magnitude over the points of every level, over 0.6745 (Gaussian). A smooth curve's own shape
/// enters only through its fourth derivative, and the few points of a sharp peak where that is
/// large do not move the median (a second difference would count the resonance's curvature).
double estimate_noise(const FrfData& data);

}  // namespace wri::calibration::frf

namespace wri::calibration {

/// One split of the levels: a fit on `fitted`, errors on `held_out`.
struct FrfFold {
  std::vector<std::size_t> fitted, held_out;
  double baseline_error = 0.0, final_error = 0.0;  ///< RMS relative error over this fold's held-out points
  /// Leave-one-level-out only: the held-out level reaches a larger resonance amplitude (eq. 6.5
  /// Z_r) than every fitted one, so its prediction extrapolates the isolator above the amplitudes
  /// the fit saw (elements that slip only there are not identified). Predicted and reported, but
  /// not evidence for or against an effect (SystemResult::decision_*).
  bool extrapolated = false;
};

/// The result of the system front end (frf_fit.hpp).
struct SystemResult {
  std::vector<frf::ResonanceEstimate> estimates;  ///< eq. 6.5, every level
  frf::FrfModel seed;
  std::string seed_note;
  /// Masing only: fitted on the fit levels of the one split, or on every level with
  /// leave-one-level-out (then baseline.json's model; the held-out errors come from the folds).
  frf::FitResult baseline;
  frf::FitResult final_split;  ///< with the accepted effects, fitted like `baseline`
  frf::FrfModel final_model;   ///< the accepted effects refitted on every level
  /// Levels fitted and held out: of the one split; with leave-one-level-out every level is both
  /// (fitted in the other folds, held out in its own).
  std::vector<std::size_t> fit_levels, held_out;
  /// "leave-one-level-out" (three or more levels, no split given), "one direction" (two levels: fit
  /// on the lower, predict the higher), "given split" (SystemOptions::held_out), "in-sample" (one level).
  std::string fold_scheme;
  std::vector<FrfFold> folds;
  double baseline_error = 0.0;  ///< held-out RMS relative error pooled over the folds (in-sample if none held out)
  double final_error = 0.0;
  /// The same over the folds that decide (every fold but an extrapolated one): the effect rules
  /// and `explained` use these.
  double decision_baseline_error = 0.0, decision_final_error = 0.0;
  /// Every level, held_out marked: a held-out level's errors are those of the fold that held it out.
  std::vector<frf::LevelError> baseline_levels, final_levels;
  std::vector<Effect> effects;
  std::vector<Rejected> rejected;  ///< every effect of effect_names(FrontEnd::System) not added
  double noise = 0.0;              ///< relative noise estimated from the curves' roughness
  double band_fraction = 0.7;
  frf::FrfKind kind = frf::FrfKind::Transmissibility;
  /// decision_final_error <= explained_factor x noise (the measured noise; 1.5).
  bool explained = false;
  double explained_factor = 1.5;

  /// {"baseline_error","final_error","effects": effects_json, "rejected": rejected_json (engine.hpp),
  ///  plus noise, explained, the fold scheme and folds, the error band, per-level held-out errors
  ///  before and after, levels held out and fitted}.
  nlohmann::json summary_json() const;
};

/// The whole loop (engine.hpp) on system frequency responses, with options.system: estimates,
/// seed, baseline fit, effects added while they earn their place on the held-out levels, final
/// refit on every level.
SystemResult calibrate(const frf::FrfData& data, const System& declared, const CalibrationOptions& options = {},
                       const Progress& progress = {});

}  // namespace wri::calibration
