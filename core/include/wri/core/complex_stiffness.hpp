#pragma once
/// \file complex_stiffness.hpp
/// The value every solver exchanges: the complex stiffness k'(1 + j eta) of one isolator at one
/// displacement amplitude, and which of the two definitions it was computed in.

#include <complex>
#include <string_view>

namespace wri {

/// Which meaning a complex stiffness has (docs/design.md §Shared model interface).
enum class Definition {
  /// Describing function: in-phase and quadrature parts of the first Fourier harmonic of the
  /// restoring force under u = u_s + Z cos(wt), divided by Z. HBM with one harmonic uses these.
  FirstHarmonic,
  /// Test-machine values (eq. 2.2-2.3, 6.4): k_dyn = (F(u_s+Z) - F(u_s-Z)) / 2Z at the loop tips,
  /// eta = E_diss / (pi k_dyn Z^2).
  Secant,
};

std::string_view to_string(Definition d) noexcept;
/// Parses "first-harmonic"/"first_harmonic" or "secant"; returns false on anything else.
bool parse_definition(std::string_view text, Definition& out) noexcept;

/// k* = storage + j loss [N/m]; loss factor eta = loss / storage.
struct ComplexStiffness {
  double storage = 0.0;  ///< k'  [N/m]
  double loss = 0.0;     ///< k'' [N/m]; the dissipated energy per cycle is pi k'' Z^2

  double loss_factor() const noexcept { return loss / storage; }
  std::complex<double> value() const noexcept { return {storage, loss}; }
};

/// Where an amplitude lies relative to the range a model is known on (tabulated data).
enum class RangeStatus {
  Inside,      ///< within the data, or a model valid for every amplitude
  BelowRange,  ///< below the smallest tabulated amplitude: value held at the first point
  AboveRange,  ///< above the largest tabulated amplitude: value held at the last point
};

std::string_view to_string(RangeStatus r) noexcept;

/// One evaluation of an AmplitudeModel.
struct AmplitudePoint {
  ComplexStiffness k;
  RangeStatus range = RangeStatus::Inside;
};

}  // namespace wri
