#pragma once
/// \file srs.hpp
/// The shock response spectrum (docs/shock.md §Shock response spectrum): for each natural frequency
/// f_n, the peak absolute acceleration of a single-degree-of-freedom oscillator (damping ratio zeta)
/// whose base follows the given acceleration record, x'' + 2 zeta w (x' - y') + w^2 (x - y) = 0,
/// w = 2 pi f_n. Maximax: the largest |x''| over the whole record, during and after the pulse.
///
/// Algorithm: Smallwood's ramp-invariant digital filter (D. O. Smallwood, "An improved recursive
/// formula for calculating shock response spectra", Shock and Vibration Bulletin 51, 1981; the
/// method of ISO 18431-4:2007): exact for a base acceleration linear between the samples. With
/// T the sample interval, w_d = w sqrt(1 - zeta^2), E = exp(-zeta w T), K = w_d T, C = E cos K,
/// S = E sin K, S' = S / K:
///   x''_i = b0 y''_i + b1 y''_{i-1} + b2 y''_{i-2} + 2 C x''_{i-1} - E^2 x''_{i-2},
///   b0 = 1 - S',  b1 = 2 (S' - C),  b2 = E^2 - S'.
/// The peak is taken over the samples, so it is low by at most 1 - cos(w T / 2) (about 1.2 % at
/// ten samples per period; srs_sample_rate_ok() checks that). The oscillator starts at rest.

#include <vector>

namespace wri::transient {

/// Default damping ratio of the standard shock response spectrum (5 %, Q = 10).
inline constexpr double kSrsDefaultDamping = 0.05;
/// Samples per period of the highest frequency below which the sampled peak is refused as an SRS
/// (the peak can be low by 1 - cos(pi / 10) = 4.9 % at 10 samples per period).
inline constexpr double kSrsMinSamplesPerPeriod = 10.0;

struct SrsPoint {
  double frequency_hz = 0.0;
  double maximax = 0.0;   ///< max |x''| [m/s^2]
  double positive = 0.0;  ///< max x'' (>= 0)
  double negative = 0.0;  ///< min x'' (<= 0)
};

/// The SRS of an acceleration record sampled uniformly at `dt` [s] (accel[i] at i dt), at each of
/// `frequencies_hz`, damping ratio `zeta` in [0, 1). Throws std::invalid_argument for dt <= 0, an
/// empty record, a frequency <= 0 or zeta outside [0, 1).
std::vector<SrsPoint> shock_response_spectrum(const std::vector<double>& accel, double dt,
                                              const std::vector<double>& frequencies_hz,
                                              double zeta = kSrsDefaultDamping);

/// Logarithmically spaced frequencies, `per_octave` per octave from f_lo to f_hi inclusive (the
/// last point is f_hi). Throws std::invalid_argument unless 0 < f_lo < f_hi and per_octave >= 1.
std::vector<double> octave_frequencies(double f_lo, double f_hi, int per_octave);

/// The closed-form undamped maximax SRS of a half-sine base acceleration A sin(pi t / tau) at f_hz
/// (an analytic oracle for shock_response_spectrum): the larger of the primary response during the
/// pulse, x'' = A w^2 / (w^2 - W^2) (sin W t - (W / w) sin w t), W = pi / tau (its largest |x''|
/// on 0 <= t <= tau, found on a grid of 4000 intervals refined by golden section), and the residual
/// amplitude 2 A W w |cos(w tau / 2)| / |w^2 - W^2| after it; at w = W the limits of both.
/// Throws std::invalid_argument unless A, tau and f_hz are finite and > 0.
double half_sine_srs_undamped(double peak_m_per_s2, double duration_s, double f_hz);

/// True when dt gives at least kSrsMinSamplesPerPeriod samples per period of f_max.
bool srs_sample_rate_ok(double dt, double f_max_hz) noexcept;

}  // namespace wri::transient
