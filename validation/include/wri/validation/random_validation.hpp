#pragma once
/// \file random_validation.hpp
/// The random-vibration section of the validation report: equivalent linearisation against Monte
/// Carlo on thesis-bilinear, typeB-masing23 and bouc-wen-benchmark (base-excited here) at three
/// levels of one PSD shape (low: nearly stuck, middle, high: mostly slipping). run_validation
/// appends it as the report's last section.

#include <vector>

#include "wri/validation/report.hpp"

namespace wri::validation {

/// Builds the section and appends one check per case, level and quantity
/// ("random.<case>.<level>.acceleration" / ".deflection": |linearised / Monte Carlo - 1| against
/// 5 % + the half-width of the Monte Carlo 95 % interval). The checks are not gated: they are
/// measurements, and where the kurtosis leaves 3 +- 0.5 the description says the response is not
/// Gaussian; where more than 10 % of the Monte Carlo deflection's mean square lies below the input
/// band (drift, which no linear system driven by the input has) it gives that share and the error
/// against the in-band deflection. A case or level whose linearisation or Monte Carlo fails has a
/// row saying so and a failed check. `quick`: 4 realisations of 4 s instead of 16 of 16 s.
Section random_vibration_section(const Cases& cases, bool quick, std::vector<Check>& checks);

}  // namespace wri::validation
