#pragma once
/// \file accuracy.hpp
/// How two transmissibility curves on the same frequency grid are compared (docs/design.md
/// §Measuring accuracy): relative error max and RMS, separately in the resonance band
/// (|T_ref| > 0.7 of its peak) and elsewhere, plus peak value and peak frequency errors.

#include <vector>

namespace wri::validation {

struct CurveComparison {
  int points_band = 0, points_outside = 0;  ///< points compared in each region
  double max_rel_band = 0.0, rms_rel_band = 0.0;
  double max_rel_outside = 0.0, rms_rel_outside = 0.0;
  /// (peak - peak_ref) / peak_ref and (f_peak - f_peak_ref) / f_peak_ref, each peak the vertex of
  /// the parabola in ln f through the largest valid sample and its neighbours (between grid points).
  double peak_value_rel = 0.0;
  double peak_frequency_rel = 0.0;
};

/// `valid` marks points both curves computed (converged); the others are skipped and counted
/// out. `reference` defines the band. Throws std::invalid_argument on mismatched sizes or no
/// valid point.
CurveComparison compare_curves(const std::vector<double>& frequency, const std::vector<double>& value,
                               const std::vector<double>& reference, const std::vector<bool>& valid,
                               double band_fraction = 0.7);

}  // namespace wri::validation
