#pragma once
/// \file options.hpp
/// The options of a calibration: one struct, with the part each front end reads (engine.hpp).
/// Each part holds the selection rules with that front end's defaults, because the evidence differs:
/// material tests give many points and a noise measured from the data (a chi-square test on the
/// held-out sum of squares decides, the paired t only has to agree); system tests give a few
/// held-out levels and a noise from the curves' roughness (the paired t and a 20 % gain decide).

#include <cstddef>
#include <vector>

#include "wri/calibration/engine.hpp"

namespace wri::calibration {

namespace frf {
/// The NLopt fit of a Masing model (and the active effects) to system frequency responses.
struct FitOptions {
  int elements = 5;  ///< Jenkins elements of the fitted Masing model (more over-fits two levels)
  /// Resonance band: the points whose measured value is at least this fraction of the level's
  /// peak (docs/design.md §Measuring accuracy: 0.7).
  double band_fraction = 0.7;
  int max_evaluations = 6000;        ///< NLopt objective evaluations per fit
  double relative_tolerance = 1e-6;  ///< NLopt ftol_rel
};
}  // namespace frf

/// Material tests (material.hpp).
struct MaterialOptions {
  /// An effect is added only if, besides `rules`, the held-out sum of squared errors falls by at
  /// least `chi2_threshold` times the noise variance (16.3: the 99.9 % point of chi-square with 3
  /// degrees of freedom) and by half that without its single best point (no one-point effects).
  SelectionRules rules = {5, 1.0, 0.10, 1.15};
  double chi2_threshold = 16.3;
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
  int max_evaluations = 6000;  ///< NLopt evaluations per fit
};

/// System frequency responses (frf_fit.hpp).
struct SystemOptions {
  /// `rules` apply while the error before exceeds max(noise_margin * noise, error_floor).
  /// error_floor is the accuracy of the first-harmonic description itself (its difference from HBM
  /// on such curves is of order 1 %): residuals below it are not evidence of a missing effect.
  SelectionRules rules = {5, 3.0, 0.2, 1.5};
  double error_floor = 0.01;
  /// With leave-one-level-out (three or more levels) the paired t over the points of a few folds
  /// has the wrong power (a few correlated curves, not independent points); an effect is added when,
  /// besides rules.min_relative_gain and rules.noise_margin, its held-out error falls in EVERY fold
  /// and the pooled held-out error falls by at least fold_margin x max(noise, error_floor)
  /// (docs/calibration.md §FRF effects: the study that set it). rules.t_threshold decides with one split.
  double fold_margin = 1.0;
  frf::FitOptions fit;
  /// Levels held out of the fit (indices into FrfData::levels): one split. Empty: with three or
  /// more levels leave-one-level-out (each level predicted once from a fit on the others); with two
  /// the higher is predicted from the lower (one direction); one level is scored in-sample.
  std::vector<std::size_t> held_out;
};

struct CalibrationOptions {
  MaterialOptions material;
  SystemOptions system;
};

}  // namespace wri::calibration
