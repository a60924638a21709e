#pragma once
/// \file shock.hpp
/// A shock run as `wri shock` and wri.shock make it (docs/shock.md): the transient of a body (or a
/// single-axis system, or a linear carrier such as a flexible structure: carrier_transient.hpp)
/// under a base acceleration pulse, sampled uniformly, the shock response
/// spectrum of the input and of every translational acceleration output, and the three texts the
/// command writes (time.csv, srs.csv, summary.json). One function per step, so the command line and
/// Python give the same numbers by construction.
///
/// Thread safety: pure functions on plain values.

#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/system.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/carrier_transient.hpp"
#include "wri/transient/pulse.hpp"
#include "wri/transient/srs.hpp"

namespace wri::transient {

struct ShockSettings {
  double duration_s = 0.0;         ///< end time; 0: pulse end + TransientOptions::kDefaultFreeTime_s
  double sample_interval_s = 0.0;  ///< output samples; 0: shock_sample_interval's rule
  double rtol = 1e-9;              ///< integrator step tolerance
  double srs_damping = kSrsDefaultDamping;
  double srs_min_hz = 10.0, srs_max_hz = 2000.0;
  int srs_per_octave = 12;
  std::vector<BodyOutput> outputs;  ///< empty: every CG DOF, point and mount axis (default_body_outputs)
};

/// The sample interval a run uses: the given one, else the finer of 1 / (kSrsMinSamplesPerPeriod
/// srs_max) (the SRS's need) and min(pulse end / 200, end time / 4096) (the pulse's shape). Check it
/// with srs_sample_rate_ok(dt, srs_max_hz) before running.
double shock_sample_interval(const Pulse& pulse, const ShockSettings& settings) noexcept;

/// Result: TransientResult for a body, CarrierTransientResult for a carrier.
template <class Result>
struct BasicShockRun {
  Result transient;
  double sample_interval_s = 0.0;  ///< of transient's samples (the settings' when fewer than two)
  std::vector<double> srs_frequency_hz;
  /// "input", then the label of each translational acceleration output, in output order; with
  /// `spectra` in the same order (both empty when the integration did not end Ok).
  std::vector<std::string> srs_names;
  std::vector<std::vector<SrsPoint>> spectra;
};
using ShockRun = BasicShockRun<TransientResult>;
using CarrierShockRun = BasicShockRun<CarrierTransientResult>;

/// Integrates and takes the spectra. Throws std::invalid_argument for bad settings (damping outside
/// [0, 1), an SRS band or per-octave count octave_frequencies refuses, a sample interval coarser than
/// srs_sample_rate_ok allows) and as simulate_shock does; an integration that stops is a status.
ShockRun run_shock(const BodySystem& system, const Pulse& pulse, const Vec3& base_direction,
                   const ShockSettings& settings);
/// The same for a single-axis system (vertical base motion, outputs cg.z and mount:isolators.tc).
ShockRun run_shock(const System& system, const Pulse& pulse, const ShockSettings& settings);

/// The same for a carrier (carrier_transient.hpp's simulate_shock; `outputs` empty: every axis's
/// deflection); settings.outputs must be empty (the outputs are `outputs`).
CarrierShockRun run_shock(const CarrierSystem& system, const std::vector<double>& axis_base, const Pulse& pulse,
                          const std::vector<CarrierOutput>& outputs, const std::vector<std::string>& axis_labels,
                          const ShockSettings& settings);

/// Is `o` a translational absolute acceleration (an SRS is taken of those)?
bool is_translational_acceleration(const BodyOutput& o) noexcept;
bool is_translational_acceleration(const CarrierOutput& o) noexcept;
/// The unit of what an output records: "m_per_s2", "rad_per_s2" or "m" (a mount axis's deflection).
const char* shock_output_unit(const BodyOutput& o) noexcept;
const char* shock_output_unit(const CarrierOutput& o) noexcept;

/// time.csv: time_s, base_accel_m_per_s2, then LABEL_UNIT per output; 9 significant digits.
std::string shock_time_csv(const ShockRun& run);
std::string shock_time_csv(const CarrierShockRun& run);
/// srs.csv: frequency_hz, input_m_per_s2, then a column per translational acceleration output.
std::string shock_srs_csv(const ShockRun& run);
std::string shock_srs_csv(const CarrierShockRun& run);
/// summary.json (2-space indent, final newline): the run's peaks, largest deflections, energy
/// balance, SRS and integrator settings; `system_label` names the system (the file as given). A
/// carrier's energy also has elastic_J (its own stiffness's energy, EnergyBalance::elastic_J).
std::string shock_summary_json(const ShockRun& run, const std::string& system_label, const Pulse& pulse,
                               const Vec3& base_direction, const ShockSettings& settings);
std::string shock_summary_json(const CarrierShockRun& run, const std::string& system_label, const Pulse& pulse,
                               const Vec3& base_direction, const ShockSettings& settings);

}  // namespace wri::transient
