// A shock run and its texts (wri/transient/shock.hpp).
#include "wri/transient/shock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace wri::transient {
namespace {

TransientOptions options_of(const Pulse& pulse, const ShockSettings& s) {
  if (!(s.srs_damping >= 0.0 && s.srs_damping < 1.0))
    throw std::invalid_argument(fmt::format("SRS damping ratio {}: must be in [0, 1)", s.srs_damping));
  TransientOptions to;
  to.rtol = s.rtol;
  to.duration_s = s.duration_s;
  to.sample_interval_s = shock_sample_interval(pulse, s);
  to.outputs = s.outputs;
  if (!srs_sample_rate_ok(to.sample_interval_s, s.srs_max_hz))
    throw std::invalid_argument(
        fmt::format("sample interval {:g} s: fewer than {:g} samples per period of the highest SRS frequency {:g} Hz",
                    to.sample_interval_s, kSrsMinSamplesPerPeriod, s.srs_max_hz));
  return to;
}

template <class Run>
void finish(Run& run, const ShockSettings& s, double dt_asked) {
  const auto& r = run.transient;
  run.sample_interval_s = r.time_s.size() > 1 ? r.time_s[1] - r.time_s[0] : dt_asked;
  if (!r.ok()) return;
  const double dt = run.sample_interval_s;
  run.srs_names.push_back("input");
  run.spectra.push_back(shock_response_spectrum(r.base_accel_m_per_s2, dt, run.srs_frequency_hz, s.srs_damping));
  for (std::size_t k = 0; k < r.outputs.size(); ++k)
    if (is_translational_acceleration(r.outputs[k])) {
      run.srs_names.push_back(r.outputs[k].label());
      run.spectra.push_back(shock_response_spectrum(r.values[k], dt, run.srs_frequency_hz, s.srs_damping));
    }
}

template <class Output>
std::string column_name(const Output& o) {
  return o.label() + "_" + shock_output_unit(o);
}

template <class Run>
std::string time_csv(const Run& run) {
  const auto& r = run.transient;
  std::string csv = "time_s,base_accel_m_per_s2";
  for (const auto& b : r.outputs) csv += "," + column_name(b);
  csv += "\n";
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    csv += fmt::format("{:.9g},{:.9g}", r.time_s[i], r.base_accel_m_per_s2[i]);
    for (std::size_t k = 0; k < r.outputs.size(); ++k) csv += fmt::format(",{:.9g}", r.values[k][i]);
    csv += "\n";
  }
  return csv;
}

template <class Run>
std::string srs_csv(const Run& run) {
  const auto& r = run.transient;
  std::string csv = "frequency_hz,input_m_per_s2";
  for (const auto& b : r.outputs)
    if (is_translational_acceleration(b)) csv += "," + column_name(b);
  csv += "\n";
  for (std::size_t i = 0; i < run.srs_frequency_hz.size(); ++i) {
    csv += fmt::format("{:.9g}", run.srs_frequency_hz[i]);
    for (const auto& sp : run.spectra) csv += fmt::format(",{:.9g}", sp[i].maximax);
    csv += "\n";
  }
  return csv;
}

template <class Run>
std::string summary_json(const Run& run, const std::string& system_label, const Pulse& pulse, const Vec3& dir,
                         const ShockSettings& settings, bool carrier) {
  const auto& r = run.transient;
  nlohmann::ordered_json j;
  j["system"] = system_label;
  j["pulse"] = pulse.describe();
  j["pulse_peak_m_per_s2"] = pulse.peak_m_per_s2;
  j["pulse_duration_s"] = pulse.duration_s;
  j["base_direction"] = {dir[0], dir[1], dir[2]};
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["duration_s"] = r.end_time_s;
  j["sample_interval_s"] = run.sample_interval_s;
  nlohmann::ordered_json peaks = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    if (r.outputs[k].is_relative()) continue;
    nlohmann::ordered_json p;
    if (is_translational_acceleration(r.outputs[k])) {
      p["peak_abs_accel_m_per_s2"] = r.peak[k];
      p["peak_abs_accel_g"] = r.peak[k] / kStandardGravity;
    } else {
      p["peak_abs_accel_rad_per_s2"] = r.peak[k];
    }
    peaks[r.outputs[k].label()] = p;
  }
  j["peak_accelerations"] = peaks;
  nlohmann::ordered_json mounts = nlohmann::ordered_json::object();
  for (const AxisExtremes& a : r.axes) mounts[a.label()] = {{"max_m", a.max_m}, {"min_m", a.min_m}};
  j["largest_deflections"] = mounts;
  auto number_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
  };
  nlohmann::ordered_json energy;
  energy["frame"] = carrier ? "relative to the base's rigid translation" : "relative to the base";
  energy["input_J"] = r.energy.input_J;
  energy["kinetic_J"] = r.energy.kinetic_J;
  if (carrier) energy["elastic_J"] = r.energy.elastic_J;
  energy["viscous_J"] = r.energy.viscous_J;
  energy["mount_work_J"] = r.energy.mount_work_J;
  energy["stored_J"] = number_or_null(r.energy.stored_J);
  energy["hysteretic_J"] = number_or_null(r.energy.hysteretic_J);
  energy["balance_relative_error"] = r.energy.relative_error;
  j["energy"] = energy;
  j["srs"] = {{"algorithm", "Smallwood ramp-invariant digital filter (ISO 18431-4), absolute acceleration, maximax"},
              {"damping_ratio", settings.srs_damping},
              {"frequency_min_hz", run.srs_frequency_hz.front()},
              {"frequency_max_hz", run.srs_frequency_hz.back()},
              {"per_octave", settings.srs_per_octave}};
  j["integrator"] = {{"method", "Dormand-Prince 5(4), steps ended at every mount axis reversal"},
                     {"rtol", settings.rtol},
                     {"accepted_steps", r.stats.accepted},
                     {"rejected_steps", r.stats.rejected},
                     {"evaluations", r.stats.evaluations},
                     {"reversals", r.stats.reversals}};
  return j.dump(2) + "\n";
}

}  // namespace

double shock_sample_interval(const Pulse& pulse, const ShockSettings& s) noexcept {
  if (s.sample_interval_s > 0.0) return s.sample_interval_s;
  const double srs_need = 1.0 / (kSrsMinSamplesPerPeriod * s.srs_max_hz);
  const double end = s.duration_s > 0.0 ? s.duration_s : pulse.end_time() + TransientOptions::kDefaultFreeTime_s;
  return std::min(srs_need, std::min(pulse.end_time() / 200.0, end / 4096.0));
}

bool is_translational_acceleration(const BodyOutput& o) noexcept {
  return !o.is_relative() && !(o.kind == BodyOutput::Kind::Cg && o.component >= 3);
}

bool is_translational_acceleration(const CarrierOutput& o) noexcept { return !o.is_relative(); }

const char* shock_output_unit(const CarrierOutput& o) noexcept { return o.is_relative() ? "m" : "m_per_s2"; }

const char* shock_output_unit(const BodyOutput& o) noexcept {
  if (o.is_relative()) return "m";
  if (o.kind == BodyOutput::Kind::Cg && o.component >= 3) return "rad_per_s2";
  return "m_per_s2";
}

ShockRun run_shock(const BodySystem& system, const Pulse& pulse, const Vec3& base_direction,
                   const ShockSettings& settings) {
  ShockRun run;
  run.srs_frequency_hz = octave_frequencies(settings.srs_min_hz, settings.srs_max_hz, settings.srs_per_octave);
  const TransientOptions to = options_of(pulse, settings);
  run.transient = simulate_shock(system, pulse, base_direction, to);
  finish(run, settings, to.sample_interval_s);
  return run;
}

CarrierShockRun run_shock(const CarrierSystem& system, const std::vector<double>& axis_base, const Pulse& pulse,
                          const std::vector<CarrierOutput>& outputs, const std::vector<std::string>& axis_labels,
                          const ShockSettings& settings) {
  if (!settings.outputs.empty())
    throw std::invalid_argument(
        "a carrier's outputs are given as CarrierOutput values; settings.outputs must be empty");
  CarrierShockRun run;
  run.srs_frequency_hz = octave_frequencies(settings.srs_min_hz, settings.srs_max_hz, settings.srs_per_octave);
  const TransientOptions to = options_of(pulse, settings);
  run.transient = simulate_shock(system, axis_base, pulse, outputs, to, axis_labels);
  finish(run, settings, to.sample_interval_s);
  return run;
}

ShockRun run_shock(const System& system, const Pulse& pulse, const ShockSettings& settings) {
  if (!settings.outputs.empty())
    throw std::invalid_argument("a single-axis system's outputs are cg.z and mount:isolators.tc; give none");
  ShockRun run;
  run.srs_frequency_hz = octave_frequencies(settings.srs_min_hz, settings.srs_max_hz, settings.srs_per_octave);
  const TransientOptions to = options_of(pulse, settings);
  run.transient = simulate_shock(system, pulse, to);
  finish(run, settings, to.sample_interval_s);
  return run;
}

std::string shock_time_csv(const ShockRun& run) { return time_csv(run); }
std::string shock_time_csv(const CarrierShockRun& run) { return time_csv(run); }
std::string shock_srs_csv(const ShockRun& run) { return srs_csv(run); }
std::string shock_srs_csv(const CarrierShockRun& run) { return srs_csv(run); }

std::string shock_summary_json(const ShockRun& run, const std::string& system_label, const Pulse& pulse,
                               const Vec3& dir, const ShockSettings& settings) {
  return summary_json(run, system_label, pulse, dir, settings, false);
}
std::string shock_summary_json(const CarrierShockRun& run, const std::string& system_label, const Pulse& pulse,
                               const Vec3& dir, const ShockSettings& settings) {
  return summary_json(run, system_label, pulse, dir, settings, true);
}

}  // namespace wri::transient
