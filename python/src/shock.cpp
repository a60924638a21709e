// Shock from Python (docs/shock.md): base acceleration pulses (the classical shapes, a measured
// record), the transient of a rigid body or a single-axis system (transient/body_transient.hpp) or
// of a flexible structure (study/shock_structure.hpp, its Craig-Bampton reduction or full model) and
// the shock response spectra of the input and of every translational acceleration output
// (transient/srs.hpp), as `wri shock` computes them: the same sample interval, the same numbers
// (time.csv, srs.csv) and the same summary.json. The GIL is released during the integration and
// the spectra.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "wri/core/body_excitation.hpp"
#include "wri/core/input_error.hpp"
#include "wri/study/shock_structure.hpp"
#include "wri/study/sweep_structure.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/pulse.hpp"
#include "wri/transient/shock.hpp"
#include "wri/transient/srs.hpp"

namespace wri::python {
namespace {

using namespace wri::transient;

/// The pulse of `wri shock --pulse`: SHAPE:PEAK:DURATION, or a CSV file of the measured record
/// (a name ending in .csv, or an existing file). A bad spec raises ValueError("pulse: ...").
Pulse pulse_of(const std::string& spec) {
  try {
    return pulse_from_spec(spec);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("pulse: {}", e.what()));
  }
}

PulseShape shape_of(const std::string& s) {
  if (s == "half-sine") return PulseShape::HalfSine;
  if (s == "haversine") return PulseShape::Haversine;
  if (s == "sawtooth" || s == "terminal-peak-sawtooth") return PulseShape::TerminalPeakSawtooth;
  throw std::invalid_argument(
      fmt::format("pulse: shape '{}' is not half-sine, haversine or sawtooth (terminal-peak-sawtooth)", s));
}

/// A shock run (transient/shock.hpp: a body's ShockRun, a structure's CarrierShockRun) with what
/// it was asked for.
template <class Run>
struct PyShockOf {
  Run run;
  ShockSettings settings;
  Pulse pulse;
  Vec3 direction{};
  std::string source;
};
using PyShock = PyShockOf<ShockRun>;
using PyStructureShock = PyShockOf<CarrierShockRun>;

template <class Run, class Get>
py::dict by_output(const PyShockOf<Run>& s, Get get) {
  py::dict d;
  for (std::size_t k = 0; k < s.run.transient.outputs.size(); ++k)
    d[py::str(s.run.transient.outputs[k].label())] = get(k);
  return d;
}

/// The settings of `wri shock` from Python, checked as it checks them (ValueError naming the
/// argument).
ShockSettings shock_settings_arg(const Pulse& pulse, double duration, double sample_interval, double rtol,
                                 double srs_damping, double srs_min, double srs_max, int srs_per_octave) {
  if (!(srs_damping >= 0.0 && srs_damping < 1.0))
    throw std::invalid_argument(fmt::format("srs_damping {}: must be in [0, 1)", srs_damping));
  try {
    (void)octave_frequencies(srs_min, srs_max, srs_per_octave);  // its message names the arguments
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("srs_min/srs_max/srs_per_octave: {}", e.what()));
  }
  if (!(std::isfinite(rtol) && rtol >= 1e-14 && rtol <= 1e-2))
    throw std::invalid_argument(fmt::format("rtol: must be in [1e-14, 1e-2], got {}", rtol));
  if (!(std::isfinite(duration) && duration >= 0.0))
    throw std::invalid_argument(fmt::format("duration: must be a finite number >= 0 [s], got {}", duration));
  if (!(std::isfinite(sample_interval) && sample_interval >= 0.0))
    throw std::invalid_argument(
        fmt::format("sample_interval: must be a finite number >= 0 [s], got {}", sample_interval));
  ShockSettings to;
  to.rtol = rtol;
  to.duration_s = duration;
  to.sample_interval_s = sample_interval;
  to.srs_damping = srs_damping;
  to.srs_min_hz = srs_min;
  to.srs_max_hz = srs_max;
  to.srs_per_octave = srs_per_octave;
  const double dt_asked = shock_sample_interval(pulse, to);
  if (!srs_sample_rate_ok(dt_asked, srs_max))
    throw std::invalid_argument(
        fmt::format("sample_interval {:g} s: fewer than {:g} samples per period of srs_max {:g} Hz", dt_asked,
                    kSrsMinSamplesPerPeriod, srs_max));
  return to;
}

/// The Python class of a shock run: its samples, peaks, deflections, energy, spectra and the files
/// `wri shock` writes (summary_json, time_csv, srs_csv; None when the integration stopped).
template <class Run>
void bind_shock_result(py::module_& m, const char* name, const char* doc) {
  using PyShock = PyShockOf<Run>;
  py::class_<PyShock, std::shared_ptr<PyShock>>(m, name, doc)
      .def_property_readonly("ok", [](const PyShock& s) { return s.run.transient.ok(); })
      .def_property_readonly("status", [](const PyShock& s) { return s.run.transient.status; })
      .def_property_readonly("message", [](const PyShock& s) { return s.run.transient.message; })
      .def_readonly("source", &PyShock::source)
      .def_readonly("pulse", &PyShock::pulse)
      .def_property_readonly(
          "base_direction",
          [](const PyShock& s) { return std::vector<double>(s.direction.begin(), s.direction.end()); })
      .def_property_readonly("sample_interval_s", [](const PyShock& s) { return s.run.sample_interval_s; })
      .def_property_readonly("duration_s", [](const PyShock& s) { return s.run.transient.end_time_s; })
      .def_property_readonly("outputs",
                             [](const PyShock& s) {
                               std::vector<std::string> v;
                               for (const auto& o : s.run.transient.outputs) v.push_back(o.label());
                               return v;
                             })
      .def_property_readonly("units",
                             [](const PyShock& s) {
                               return by_output(s, [&](std::size_t k) {
                                 return std::string(shock_output_unit(s.run.transient.outputs[k]));
                               });
                             })
      .def_property_readonly("time_s", [](const PyShock& s) { return array_of(s.run.transient.time_s); })
      .def_property_readonly("base_accel_m_per_s2",
                             [](const PyShock& s) { return array_of(s.run.transient.base_accel_m_per_s2); })
      .def_property_readonly("values",
                             [](const PyShock& s) {
                               return by_output(s, [&](std::size_t k) { return array_of(s.run.transient.values[k]); });
                             })
      .def_property_readonly(
          "peak", [](const PyShock& s) { return by_output(s, [&](std::size_t k) { return s.run.transient.peak[k]; }); })
      .def_property_readonly("largest_deflections",
                             [](const PyShock& s) {
                               py::dict d;
                               for (const AxisExtremes& a : s.run.transient.axes)
                                 d[py::str(a.label())] = py::make_tuple(a.max_m, a.min_m);
                               return d;
                             })
      .def_property_readonly("energy",
                             [](const PyShock& s) {
                               const EnergyBalance& e = s.run.transient.energy;
                               py::dict d;
                               d["input_J"] = e.input_J, d["kinetic_J"] = e.kinetic_J, d["elastic_J"] = e.elastic_J;
                               d["viscous_J"] = e.viscous_J;
                               d["mount_work_J"] = e.mount_work_J, d["stored_J"] = e.stored_J;
                               d["hysteretic_J"] = e.hysteretic_J, d["balance_relative_error"] = e.relative_error;
                               return d;
                             })
      .def_property_readonly(
          "integrator",
          [](const PyShock& s) {
            py::dict d;
            d["accepted_steps"] = s.run.transient.stats.accepted, d["rejected_steps"] = s.run.transient.stats.rejected;
            d["evaluations"] = s.run.transient.stats.evaluations, d["reversals"] = s.run.transient.stats.reversals;
            return d;
          })
      .def_property_readonly("srs_frequency_hz", [](const PyShock& s) { return array_of(s.run.srs_frequency_hz); })
      .def_property_readonly("srs_damping", [](const PyShock& s) { return s.settings.srs_damping; })
      .def_property_readonly("srs",
                             [](const PyShock& s) -> py::object {
                               if (s.run.spectra.empty()) return py::none();
                               py::dict d;
                               for (std::size_t k = 0; k < s.run.spectra.size(); ++k) {
                                 std::vector<double> v;
                                 for (const SrsPoint& p : s.run.spectra[k]) v.push_back(p.maximax);
                                 d[py::str(s.run.srs_names[k])] = array_of(v);
                               }
                               return d;
                             })
      .def_property_readonly("srs_positive_negative",
                             [](const PyShock& s) -> py::object {
                               if (s.run.spectra.empty()) return py::none();
                               py::dict d;
                               for (std::size_t k = 0; k < s.run.spectra.size(); ++k) {
                                 std::vector<double> pos, neg;
                                 for (const SrsPoint& p : s.run.spectra[k])
                                   pos.push_back(p.positive), neg.push_back(p.negative);
                                 d[py::str(s.run.srs_names[k])] = py::make_tuple(array_of(pos), array_of(neg));
                               }
                               return d;
                             })
      .def("summary_json",
           [](const PyShock& s) -> py::object {
             if (!s.run.transient.ok()) return py::none();
             return py::str(shock_summary_json(s.run, s.source, s.pulse, s.direction, s.settings));
           })
      .def("time_csv",
           [](const PyShock& s) -> py::object {
             if (!s.run.transient.ok()) return py::none();
             return py::str(shock_time_csv(s.run));
           })
      .def("srs_csv",
           [](const PyShock& s) -> py::object {
             if (!s.run.transient.ok()) return py::none();
             return py::str(shock_srs_csv(s.run));
           })
      .def("__repr__", [name](const PyShock& s) {
        return fmt::format("wri.{}({}, {}: {} samples, {} steps)", name, s.pulse.describe(),
                           to_string(s.run.transient.status), s.run.transient.time_s.size(),
                           s.run.transient.stats.accepted);
      });
}

}  // namespace

void register_shock(py::module_& m) {
  py::enum_<TransientStatus>(m, "TransientStatus", "How the time integration of a shock ended")
      .value("OK", TransientStatus::Ok)
      .value("INTEGRATION_FAILED", TransientStatus::IntegrationFailed)
      .value("TOO_MANY_STEPS", TransientStatus::TooManySteps);

  py::class_<Pulse>(m, "Pulse",
                    "A base acceleration pulse (docs/shock.md §Pulses): a classical shape or a measured record")
      .def_property_readonly("shape", [](const Pulse& p) { return std::string(to_string(p.shape)); })
      .def_readonly("peak_m_per_s2", &Pulse::peak_m_per_s2)
      .def_readonly("duration_s", &Pulse::duration_s)
      .def_property_readonly("time_s", [](const Pulse& p) { return array_of(p.time_s); })
      .def_property_readonly("accel_m_per_s2", [](const Pulse& p) { return array_of(p.accel_m_per_s2); })
      .def_property_readonly("velocity_change_m_per_s", &Pulse::velocity_change)
      .def(
          "acceleration",
          [](const Pulse& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
            std::vector<double> v = to_vector(t, "t");
            for (double& x : v) x = p.acceleration(x);
            return array_of(v);
          },
          py::arg("t"), "a(t) [m/s^2] at the times t [s] (0 before 0 and after the end)")
      .def("describe", &Pulse::describe)
      .def("__repr__", [](const Pulse& p) { return fmt::format("wri.Pulse({})", p.describe()); });
  m.def("_pulse_text", &pulse_of, py::arg("spec"));
  m.def(
      "_pulse_classical",
      [](const std::string& shape, double peak, double duration) {
        const PulseShape s = shape_of(shape);
        try {
          Pulse p = Pulse::classical(s, peak, duration);
          p.validate();
          return p;
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(fmt::format("pulse: {}", e.what()));
        }
      },
      py::arg("shape"), py::arg("peak_m_per_s2"), py::arg("duration_s"));
  m.def(
      "_pulse_measured",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& t,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
        std::vector<double> tv = to_vector(t, "time_s"), av = to_vector(a, "accel_m_per_s2");
        if (tv.size() != av.size())
          throw std::invalid_argument(fmt::format("pulse: {} times but {} accelerations", tv.size(), av.size()));
        try {
          return Pulse::measured(std::move(tv), std::move(av));
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(fmt::format("pulse: {}", e.what()));
        }
      },
      py::arg("time_s"), py::arg("accel_m_per_s2"));

  bind_shock_result<ShockRun>(m, "ShockResult", "The transient under a pulse and its spectra (as wri shock)");
  bind_shock_result<CarrierShockRun>(
      m, "StructureShockResult",
      "The transient of a flexible structure under a pulse and its spectra (as wri shock STRUCTURE.json)");

  m.def(
      "_shock",
      [](const py::object& system, const Pulse& pulse, const std::vector<double>& base_direction,
         const std::optional<std::vector<std::string>>& outputs, double duration, double sample_interval, double rtol,
         double srs_damping, double srs_min, double srs_max, int srs_per_octave) {
        auto out = std::make_shared<PyShock>();
        out->pulse = pulse;
        out->direction = unit_direction(direction_arg(base_direction), "base_direction");
        const Vec3& dir = out->direction;
        out->settings =
            shock_settings_arg(pulse, duration, sample_interval, rtol, srs_damping, srs_min, srs_max, srs_per_octave);
        ShockSettings& to = out->settings;
        if (py::isinstance<PyBody>(system)) {
          const auto body = system.cast<std::shared_ptr<PyBody>>();
          out->source = body->source;
          py::gil_scoped_release release;
          try {
            if (outputs)
              for (const std::string& label : *outputs) to.outputs.push_back(parse_body_output(label, body->system));
            out->run = run_shock(body->system, pulse, dir, to);
          } catch (const std::invalid_argument& e) {
            throw InputError(fmt::format("{}: {}", body->source, e.what()));
          }
        } else {
          const auto ps = system.cast<std::shared_ptr<PySystem>>();
          out->source = ps->source;
          if (std::abs(dir[2] - 1.0) > 1e-12)
            throw std::invalid_argument(
                fmt::format("base_direction {},{},{}: {} is a single-axis system, which moves along z only; give "
                            "0,0,1",
                            base_direction[0], base_direction[1], base_direction[2], ps->source));
          if (outputs)
            throw std::invalid_argument(fmt::format(
                "outputs: {} is a single-axis system; its outputs are cg.z and mount:isolators.tc", ps->source));
          py::gil_scoped_release release;
          try {
            out->run = run_shock(ps->system, pulse, to);
          } catch (const std::invalid_argument& e) {
            throw InputError(fmt::format("{}: {}", ps->source, e.what()));
          }
        }
        return out;
      },
      py::arg("system"), py::arg("pulse"), py::arg("base_direction"), py::arg("outputs"), py::arg("duration"),
      py::arg("sample_interval"), py::arg("rtol"), py::arg("srs_damping"), py::arg("srs_min"), py::arg("srs_max"),
      py::arg("srs_per_octave"));

  m.def(
      "_shock_structure",
      [](const std::shared_ptr<PyStructure>& p, const Pulse& pulse, const std::vector<double>& base_direction,
         const std::optional<std::vector<std::string>>& outputs, double duration, double sample_interval, double rtol,
         double srs_damping, double srs_min, double srs_max, int srs_per_octave, const std::string& model) {
        if (model != "reduced" && model != "full")
          throw std::invalid_argument(fmt::format("model {}: expected reduced or full", model));
        auto out = std::make_shared<PyStructureShock>();
        out->pulse = pulse;
        out->direction = unit_direction(direction_arg(base_direction), "base_direction");
        out->settings =
            shock_settings_arg(pulse, duration, sample_interval, rtol, srs_damping, srs_min, srs_max, srs_per_octave);
        out->source = p->source;
        const structure::StructureSystem& system = p->file.system;
        const std::vector<std::string> labels = outputs ? *outputs : std::vector<std::string>{};
        py::gil_scoped_release release;
        try {
          for (const std::string& label : labels) (void)study::parse_structure_output(label, system);
          const study::StructureCarrier carrier =
              model == "full" ? study::full_carrier(system) : study::reduced_carrier(system, p->reduced);
          out->run = study::structure_shock(system, carrier, pulse, out->direction, labels, out->settings);
        } catch (const std::invalid_argument& e) {
          throw InputError(fmt::format("{}: {}", p->source, e.what()));
        }
        return out;
      },
      py::arg("structure"), py::arg("pulse"), py::arg("base_direction"), py::arg("outputs"), py::arg("duration"),
      py::arg("sample_interval"), py::arg("rtol"), py::arg("srs_damping"), py::arg("srs_min"), py::arg("srs_max"),
      py::arg("srs_per_octave"), py::arg("model"));
}

}  // namespace wri::python
