#include "wri/transient/pulse.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"

namespace wri::transient {

const char* to_string(PulseShape s) noexcept {
  switch (s) {
    case PulseShape::HalfSine: return "half-sine";
    case PulseShape::Haversine: return "haversine";
    case PulseShape::TerminalPeakSawtooth: return "sawtooth";
    case PulseShape::Measured: return "measured";
  }
  return "unknown";
}

Pulse Pulse::classical(PulseShape shape, double peak_m_per_s2, double duration_s) {
  if (shape == PulseShape::Measured) throw std::invalid_argument("Pulse::classical: a measured pulse needs samples");
  Pulse p;
  p.shape = shape;
  p.peak_m_per_s2 = peak_m_per_s2;
  p.duration_s = duration_s;
  p.validate();
  return p;
}

Pulse Pulse::measured(std::vector<double> time_s, std::vector<double> accel_m_per_s2) {
  if (time_s.size() != accel_m_per_s2.size())
    throw std::invalid_argument("measured pulse: times and accelerations differ in number");
  if (time_s.size() < 2) throw std::invalid_argument("measured pulse: at least 2 samples are needed");
  double peak = 0.0;
  for (std::size_t i = 0; i < time_s.size(); ++i) {
    if (!std::isfinite(time_s[i]) || !std::isfinite(accel_m_per_s2[i]))
      throw std::invalid_argument(fmt::format("measured pulse: sample {} is not finite", i + 1));
    if (i == 0 && time_s[0] < 0.0)
      throw std::invalid_argument(fmt::format("measured pulse: sample 1 at t = {} s: times start at >= 0", time_s[0]));
    if (i > 0 && !(time_s[i] > time_s[i - 1]))
      throw std::invalid_argument(
          fmt::format("measured pulse: sample {} at t = {} s does not follow {} s (times must increase)", i + 1,
                      time_s[i], time_s[i - 1]));
    peak = std::max(peak, std::abs(accel_m_per_s2[i]));
  }
  Pulse p;
  p.shape = PulseShape::Measured;
  p.peak_m_per_s2 = peak;
  p.duration_s = time_s.back();
  p.time_s = std::move(time_s);
  p.accel_m_per_s2 = std::move(accel_m_per_s2);
  return p;
}

void Pulse::validate() const {
  if (shape == PulseShape::Measured) return;  // checked by measured()
  if (!(std::isfinite(peak_m_per_s2) && peak_m_per_s2 > 0.0))
    throw std::invalid_argument(fmt::format("pulse peak must be finite and > 0, got {} m/s^2", peak_m_per_s2));
  if (!(std::isfinite(duration_s) && duration_s > 0.0))
    throw std::invalid_argument(fmt::format("pulse duration must be finite and > 0, got {} s", duration_s));
}

double Pulse::acceleration(double t) const noexcept {
  if (shape == PulseShape::Measured) {
    if (time_s.empty() || t < time_s.front() || t > time_s.back()) return 0.0;
    const auto it = std::upper_bound(time_s.begin(), time_s.end(), t);
    if (it == time_s.end()) return accel_m_per_s2.back();
    const std::size_t i = static_cast<std::size_t>(it - time_s.begin());
    const double w = (t - time_s[i - 1]) / (time_s[i] - time_s[i - 1]);
    return accel_m_per_s2[i - 1] + w * (accel_m_per_s2[i] - accel_m_per_s2[i - 1]);
  }
  // Closed interval [0, tau): the sawtooth's drop belongs to the time after the pulse.
  if (!(t >= 0.0 && t < duration_s)) return 0.0;
  const double x = t / duration_s;
  switch (shape) {
    case PulseShape::HalfSine: return peak_m_per_s2 * std::sin(M_PI * x);
    case PulseShape::Haversine: {
      const double s = std::sin(M_PI * x);
      return peak_m_per_s2 * s * s;
    }
    case PulseShape::TerminalPeakSawtooth: return peak_m_per_s2 * x;
    case PulseShape::Measured: break;
  }
  return 0.0;
}

std::vector<double> Pulse::breakpoints() const {
  if (shape == PulseShape::Measured) return time_s;
  return {0.0, duration_s};
}

double Pulse::velocity_change() const noexcept {
  switch (shape) {
    case PulseShape::HalfSine: return 2.0 * peak_m_per_s2 * duration_s / M_PI;
    case PulseShape::Haversine: return 0.5 * peak_m_per_s2 * duration_s;
    case PulseShape::TerminalPeakSawtooth: return 0.5 * peak_m_per_s2 * duration_s;
    case PulseShape::Measured: {
      double v = 0.0;
      for (std::size_t i = 1; i < time_s.size(); ++i)
        v += 0.5 * (accel_m_per_s2[i] + accel_m_per_s2[i - 1]) * (time_s[i] - time_s[i - 1]);
      return v;
    }
  }
  return 0.0;
}

std::string Pulse::describe() const {
  if (shape == PulseShape::Measured) return fmt::format("measured:{} samples", time_s.size());
  return fmt::format("{}:{:g}g:{:g}ms", to_string(shape), peak_m_per_s2 / kStandardGravity, duration_s * 1e3);
}

namespace {

// A number with an optional unit suffix from `units` (name, factor); no unit: factor 1.
double number_with_unit(std::string_view text, const std::vector<std::pair<std::string, double>>& units,
                        const char* what, std::string_view spec) {
  const std::string s(text);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument(fmt::format("pulse '{}': {} '{}' is not a number", spec, what, s));
  }
  std::string unit = s.substr(used);
  unit.erase(0, unit.find_first_not_of(' '));
  double factor = 1.0;
  if (!unit.empty()) {
    bool found = false;
    std::string list;
    for (const auto& [name, f] : units) {
      list += (list.empty() ? "" : ", ") + name;
      if (unit == name) factor = f, found = true;
    }
    if (!found)
      throw std::invalid_argument(
          fmt::format("pulse '{}': {} '{}': unknown unit '{}' (write one of {})", spec, what, s, unit, list));
  }
  if (!(std::isfinite(v) && v > 0.0))
    throw std::invalid_argument(fmt::format("pulse '{}': {} must be finite and > 0, got '{}'", spec, what, s));
  return v * factor;
}

}  // namespace

Pulse parse_pulse(std::string_view spec) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = spec.find(':', start);
    parts.push_back(spec.substr(start, colon == std::string_view::npos ? std::string_view::npos : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3)
    throw std::invalid_argument(
        fmt::format("pulse '{}': expected SHAPE:PEAK:DURATION, for example half-sine:50g:11ms", spec));
  PulseShape shape;
  if (parts[0] == "half-sine")
    shape = PulseShape::HalfSine;
  else if (parts[0] == "haversine")
    shape = PulseShape::Haversine;
  else if (parts[0] == "sawtooth" || parts[0] == "terminal-peak-sawtooth")
    shape = PulseShape::TerminalPeakSawtooth;
  else
    throw std::invalid_argument(fmt::format(
        "pulse '{}': unknown shape '{}' (half-sine, haversine or sawtooth; a measured record is a CSV file)", spec,
        parts[0]));
  const double peak =
      number_with_unit(parts[1], {{"g", kStandardGravity}, {"m/s^2", 1.0}, {"m/s2", 1.0}}, "peak", spec);
  const double duration = number_with_unit(parts[2], {{"s", 1.0}, {"ms", 1e-3}}, "duration", spec);
  return Pulse::classical(shape, peak, duration);
}

Pulse read_pulse_csv(const std::string& path) {
  const io::CsvTable t = io::read_csv(path, {"time"}, {"time"});
  const char* name = t.has("accel") ? "accel" : "base_accel";
  if (!t.has(name))
    throw InputError(fmt::format("{}:1:1: a measured pulse needs the columns time and accel (or base_accel)", path));
  const io::CsvColumn& time = t.column("time");
  const io::CsvColumn& accel = t.column(name);
  if (accel.dimension != io::Dimension::Any && accel.dimension != io::Dimension::Acceleration)
    throw InputError(
        fmt::format("{}:1:{}: column '{}' must be an acceleration (m/s^2 or g)", path, accel.index + 1, accel.header));
  for (std::size_t i = 0; i < t.rows(); ++i)
    if (!std::isfinite(accel.values[i]))
      throw InputError(fmt::format("{}:{}:{}: '{}' is not a finite number", path, t.lines[i], accel.index + 1,
                                   i < accel.text.size() ? accel.text[i] : std::string("?")));
  try {
    return Pulse::measured(time.values, accel.values);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
}

Pulse pulse_from_spec(const std::string& spec) {
  std::error_code ec;
  const bool is_file =
      spec.size() > 4 && (spec.substr(spec.size() - 4) == ".csv" || std::filesystem::is_regular_file(spec, ec));
  return is_file ? read_pulse_csv(spec) : parse_pulse(spec);
}

}  // namespace wri::transient
