#pragma once
/// \file pulse.hpp
/// Base acceleration pulses for shock (docs/shock.md §Pulses): the classical shapes of a shock
/// machine, each a peak acceleration A [m/s^2] and a duration tau [s], starting at t = 0 and zero
/// after tau, and a measured record (linear between its samples, zero outside them).
///
///   half-sine             a(t) = A sin(pi t / tau)
///   haversine             a(t) = A (1 - cos(2 pi t / tau)) / 2 = A sin^2(pi t / tau)
///   terminal-peak sawtooth a(t) = A t / tau   (drops to 0 at tau)
///
/// The spec string of the command line is SHAPE:PEAK:DURATION, for example `half-sine:50g:11ms`:
/// SHAPE one of half-sine, haversine, sawtooth (terminal-peak; also `terminal-peak-sawtooth`),
/// PEAK a number with the unit g or m/s^2 (no unit: m/s^2), DURATION a number with s or ms
/// (no unit: s). A measured record comes from a CSV file (read_pulse_csv).

#include <string>
#include <string_view>
#include <vector>

namespace wri::transient {

enum class PulseShape { HalfSine, Haversine, TerminalPeakSawtooth, Measured };
const char* to_string(PulseShape s) noexcept;  ///< "half-sine", "haversine", "sawtooth", "measured"

/// Standard gravity [m/s^2], the unit g of the spec strings (as wri's CSV readers take it).
inline constexpr double kStandardGravity = 9.80665;

struct Pulse {
  PulseShape shape = PulseShape::HalfSine;
  double peak_m_per_s2 = 0.0;  ///< A (for a measured record: its largest |a|)
  double duration_s = 0.0;     ///< tau (for a measured record: its last sample time)
  std::vector<double> time_s;  ///< measured samples, strictly increasing, from >= 0
  std::vector<double> accel_m_per_s2;

  static Pulse classical(PulseShape shape, double peak_m_per_s2, double duration_s);
  /// A measured record; throws std::invalid_argument (naming the sample) for fewer than 2 samples,
  /// times not strictly increasing or negative, or non-finite values.
  static Pulse measured(std::vector<double> time_s, std::vector<double> accel_m_per_s2);

  /// a(t) [m/s^2] (0 before 0 and after the end).
  double acceleration(double t) const noexcept;
  /// The time after which the base no longer accelerates [s].
  double end_time() const noexcept { return duration_s; }
  /// Times where a(t) or its slope jumps (0, tau; every sample of a measured record): the time
  /// integrator ends a step at each, so that no step straddles a kink of the forcing.
  std::vector<double> breakpoints() const;
  /// The base velocity change int a dt over the pulse [m/s] (closed form for the classical shapes).
  double velocity_change() const noexcept;
  /// "half-sine:50g:11ms" style text (measured: "measured:N samples").
  std::string describe() const;
  /// Throws std::invalid_argument when the peak or duration is not finite and > 0.
  void validate() const;
};

/// Parses SHAPE:PEAK:DURATION (see the file comment); throws std::invalid_argument naming the part
/// that is wrong and what is expected.
Pulse parse_pulse(std::string_view spec);

/// A measured base acceleration from a CSV file with columns `time` (unit s or ms in the header:
/// `time_s`, `time[ms]`) and `accel` or `base_accel` (`accel[g]`, `accel_m_per_s2`, `accel[m/s^2]`;
/// no unit: m/s^2), read with wri::io::read_csv. Throws wri::InputError naming the file, the line
/// and the reason.
Pulse read_pulse_csv(const std::string& path);

/// The pulse of `wri shock --pulse` and wri.shock: a measured record when `spec` names a CSV file
/// (it ends in .csv or is an existing file: read_pulse_csv, wri::InputError), else the spec string
/// (parse_pulse, std::invalid_argument).
Pulse pulse_from_spec(const std::string& spec);

}  // namespace wri::transient
