#pragma once
/// \file psd.hpp
/// A one-sided base-acceleration power spectral density S(f) [g^2/Hz] given by breakpoints, with
/// log-log (power-law) interpolation between them: on [f_i, f_i+1]
///   S(f) = S_i (f / f_i)^b_i,   b_i = ln(S_i+1 / S_i) / ln(f_i+1 / f_i),
/// and S = 0 outside [f_0, f_last]. A slope in dB/octave s between two breakpoints is the same
/// power law with b = s / (10 log10 2).

#include <string>
#include <vector>

namespace wri::random {

/// Standard gravity, the g of g^2/Hz and Grms [m/s^2].
constexpr double kStandardGravity = 9.80665;

struct PsdBreakpoint {
  double frequency_hz = 0.0;  ///< f_i [Hz]
  double level = 0.0;         ///< S_i [g^2/Hz]
};

class Psd {
 public:
  Psd() = default;
  /// Throws std::invalid_argument when there are fewer than two breakpoints, a frequency is not
  /// finite and > 0, frequencies do not increase strictly, or a level is not finite and > 0 (each
  /// message names the breakpoint, 1-based).
  explicit Psd(std::vector<PsdBreakpoint> breakpoints);

  const std::vector<PsdBreakpoint>& breakpoints() const noexcept { return m_points; }
  double f_min() const noexcept { return m_points.front().frequency_hz; }
  double f_max() const noexcept { return m_points.back().frequency_hz; }

  /// S(f) [g^2/Hz]; 0 outside the band.
  double level(double frequency_hz) const noexcept;
  /// b_i of segment i (between breakpoints i and i + 1).
  double exponent(std::size_t segment) const noexcept;

  /// Mean square, the closed-form integral of every power-law segment:
  ///   int S df = S_i f_i / (b_i + 1) ((f_i+1/f_i)^(b_i+1) - 1)   (b_i != -1),
  ///            = S_i f_i ln(f_i+1 / f_i)                          (b_i = -1)  [g^2].
  double mean_square() const noexcept;
  double grms() const noexcept;  ///< sqrt(mean_square()) [g]

  /// The same shape scaled by `factor` in level (Grms scales by sqrt(factor)).
  Psd scaled(double factor) const;

 private:
  std::vector<PsdBreakpoint> m_points;
};

/// Parses "F:LEVEL,F:LEVEL,..." (Hz, g^2/Hz); an item "F:SdB" (e.g. "2000:-6dB") sets the level at
/// F from the previous breakpoint by a slope of S dB/octave. Throws std::invalid_argument naming
/// the item.
Psd parse_psd(const std::string& text);

/// Reads a CSV with a header and two columns, frequency [Hz] and level [g^2/Hz] (lines starting
/// with '#' are comments). Throws wri::InputError naming FILE:LINE.
Psd read_psd_csv(const std::string& path);

}  // namespace wri::random
