#pragma once
/// \file calibration.hpp
/// Closing the loop with measured data (issue 7, docs/calibration.md): characterisation tables and
/// raw hysteresis time series -> a baseline Masing model (§7.3 identification refined by NLopt least
/// squares on k_dyn and eta jointly) -> residuals against every variable the data has -> a library
/// of candidate physical effects, each a model extension with its own parameters and a test
/// statistic on the residual -> the effect the held-out (leave-one-group-out) error supports best is
/// added, and the loop repeats while the improvement is larger than noise can explain.
///
/// The fitted model (CalibratedModel) is a modified Masing model (eq. 3.28) about the operating
/// point, with a per-isolator dashpot: every solver uses it through the model file
/// (calibrated_model_json), the dashpot entering the equations of motion as c z'.
/// The library never prints; progress goes to an optional callback.

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wri/core/complex_stiffness.hpp"
#include "wri/core/loop_analysis.hpp"
#include "wri/core/masing.hpp"

namespace wri::calibration {

/// One measured condition point: a table row or one analysed sine test.
struct Observation {
  std::string file;
  std::size_t line = 0;           ///< 1-based source line (first line of a test for time series)
  double amplitude_m = 0.0;
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  ///< NaN: not given
  double preload_m = 0.0;
  double k_dyn = 0.0;             ///< [N/m], in `definition`
  double loss_factor = 0.0;
  Definition definition = Definition::Secant;
  int test = -1;                  ///< index into DataSet::tests for time series, else -1
  double asymmetry = std::numeric_limits<double>::quiet_NaN();  ///< measured (time series only)
  int group = 0;                  ///< condition group (frequency, preload) index
};

struct DataSet {
  std::vector<Observation> points;
  std::vector<loops::TestAnalysis> tests;  ///< analysed time series (stabilised cycles kept)
  std::vector<std::string> files;
  /// Distinct (frequency, preload) conditions, in the order of `group` ids.
  std::vector<std::pair<double, double>> groups;
};

/// Reads characterisation tables and hysteresis time series (told apart by their header) and
/// validates them: amplitudes increasing strictly within each (frequency, preload) group, k_dyn > 0,
/// loss factor >= 0, at least `options.min_cycles` complete cycles per sine test. Throws InputError
/// naming file:line[:column].
DataSet load_data(const std::vector<std::string>& files, const loops::AnalysisOptions& options = {});

/// The parametric model the calibration fits. Jenkins elements sit at fixed slip displacements
/// d_j (geometric over the measured amplitudes); their stiffnesses k_j >= 0 and the spring are fitted.
struct CalibratedModel {
  double g1 = 0.0, g2 = 0.0, g3 = 0.0;   ///< spring g1 u + g2 u^2 + g3 u^3 about u = 0 [N/m, N/m^2, N/m^3]
  std::vector<double> slip_displacement_m;  ///< d_j
  std::vector<double> element_k;            ///< k_j [N/m]; Y_j = k_j d_j
  double viscous_Ns_per_m = 0.0;    ///< rate-dependent dashpot c (effect "viscous")
  double loss_floor_N_per_m = 0.0;  ///< rate-independent loss stiffness k''_0 (effect "loss_floor")
  double reference_frequency_hz = 0.0;  ///< where the loss floor is converted to a dashpot
  /// Free play (effect "backlash"): half the total play, as BacklashModel::gap(); 0 = none. With it
  /// the inner Masing law sees the amplitude a - gap (the gap closes at a = gap): at() scales the
  /// inner secant k' by (a - gap)/a and k'' by ((a - gap)/a)^2 (exact for the secant definition and
  /// a centred test; the first-harmonic values use the same scaling, an approximation).
  double backlash_gap_m = 0.0;
  /// Cyclic hardening/softening (effect "cyclic_hardening"): relative k change per cycle before
  /// the loop stabilises; the model is the stabilised loop.
  double drift_per_cycle = 0.0;
  double stable_after_cycles = 0.0;

  /// Complex stiffness of one isolator at amplitude a, frequency f, operating point u_s.
  ComplexStiffness at(double amplitude_m, double frequency_hz, double preload_m, Definition d) const noexcept;
  /// The Masing-family law (spring and elements; no dashpot, no backlash).
  MasingModel masing() const;
  /// The isolator law the solvers get (no dashpot): masing(), behind a BacklashModel of half-gap
  /// backlash_gap_m when that is > 0.
  IsolatorModelPtr law() const;
  /// The dashpot every solver gets: c + k''_0 / (2 pi f_ref) [N s/m, per isolator].
  double total_dashpot() const noexcept;
};

/// The model file: {"model": "modified_masing"|"masing", ..., "viscous_Ns_per_m": c} (or
/// {"model": "backlash", "gap_m": g, "inner": {...}} when free play was found); readable by
/// io::read_system / read_isolator.
nlohmann::json calibrated_model_json(const CalibratedModel& m);

struct Effect {
  std::string name;
  std::string evidence;   ///< which residual revealed it, with its statistic
  std::map<std::string, double> parameters;
  double error_after = 0.0;   ///< held-out error after adding it
  double statistic = 0.0;     ///< paired t statistic of the held-out improvement
};

struct Rejected {
  std::string name;
  std::string reason;
  double error_after = std::numeric_limits<double>::quiet_NaN();
};

/// Per-point residuals of a model (for reports): relative k and eta errors, and the
/// held-out (cross-validated) values.
struct PointResidual {
  double k_model = 0.0, eta_model = 0.0;
  double k_rel = 0.0, eta_rel = 0.0;        ///< in-sample (model fitted to all data)
  double k_rel_cv = 0.0, eta_rel_cv = 0.0;  ///< held out
};

struct ModelReport {
  CalibratedModel model;
  std::vector<std::string> effects;          ///< active effects
  std::vector<PointResidual> residuals;      ///< one per DataSet::points entry
  double error = 0.0;                        ///< held-out RMS relative error (k, eta, force)
  double error_k = 0.0, error_eta = 0.0, error_force = 0.0;  ///< its parts (held out)
  double in_sample_error = 0.0;
};

struct CalibrationOptions {
  int max_effects = 5;
  /// An effect is added only if the held-out sum of squared errors falls by at least
  /// `chi2_threshold` times the noise variance (16.3: the 99.9 % point of chi-square with 3
  /// degrees of freedom) and by half that without its single best point (no one-point effects),
  /// the per-point improvement has a paired t of at least `t_threshold`, the held-out error falls
  /// by at least `min_relative_gain`, and while the held-out error exceeds the noise estimate times
  /// `noise_margin`.
  double chi2_threshold = 16.3;
  double t_threshold = 1.0;
  double min_relative_gain = 0.10;
  double noise_margin = 1.15;
  int max_elements = 40;
  /// Weight of the smoothness penalty on the element stiffnesses (second differences over ln d,
  /// in units of the largest k_dyn, scaled by (elements/10)^2 so it does not depend on the basis
  /// density).
  double smoothing = 1.0;
  /// Jenkins elements of the fitting basis (0: one per amplitude of the best-sampled condition,
  /// at most max_elements) and the smallest slip displacement as a fraction of the smallest
  /// measured amplitude (elements that have all slipped at every measured amplitude still shape
  /// the loss there through their slip displacement).
  int elements = 0;
  double basis_low = 0.125;
  int max_evaluations = 6000;   ///< NLopt evaluations per fit
};

struct CalibrationResult {
  ModelReport baseline, final;
  std::vector<Effect> effects;
  std::vector<Rejected> rejected;
  double noise = 0.0;  ///< noise level estimated from the data (relative RMS)
  std::string noise_method;
  std::string fold_kind;  ///< how the data were held out
  std::string reference;  ///< the reference condition of the baseline
  std::string identification_note;
  /// Residual statistics of the baseline, per variable: name -> description.
  std::vector<std::pair<std::string, std::string>> diagnostics;
  std::string summary_json() const;  ///< DIR/summary.json (issue 7)
};

using Progress = std::function<void(const std::string&)>;

/// The whole loop. Throws InputError when the data cannot be fitted at all.
CalibrationResult calibrate(const DataSet& data, const CalibrationOptions& options = {},
                            const Progress& progress = {});

/// The candidate effects, in the library's order.
const std::vector<std::string>& effect_names();

}  // namespace wri::calibration
