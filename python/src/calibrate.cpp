// wri.calibrate: the material calibration of `wri calibrate` (wri/calibration/material.hpp,
// docs/calibration.md) on data files, as the command line reads them, or on NumPy arrays: a
// characterisation table (amplitude, k_dyn, loss factor per row) or the samples of one sine test
// (time, displacement, force). Arrays go through the library's DataBuilder and
// loops::series_from_samples, the rules (and messages) of the file reader; where a message names
// FILE:LINE it names the array's name and the 1-based row. With a system, the FRF calibration of
// `wri calibrate --system` (wri/calibration/frf_fit.hpp) and its summary (wri/validation/frf_check.hpp)
// on frequency-response files. The calibrations release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "bindings.hpp"
#include "wri/calibration/frf_fit.hpp"
#include "wri/calibration/material.hpp"
#include "wri/core/input_error.hpp"
#include "wri/validation/frf_check.hpp"

namespace py = pybind11;
using namespace wri;
using namespace wri::calibration;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// One sine test from Python.
struct TestArrays {
  std::string name, test_id;
  std::vector<double> time, displacement, force;
};

/// The calibration and what it was run on (the amplitude range and the model's description come
/// from the data, as `wri calibrate` writes them).
struct PyCalibration {
  std::shared_ptr<const MaterialResult> r;
  std::vector<std::string> sources;
  AmplitudeRange fitted;  ///< the amplitudes of the data
};

/// An array of numbers from `h` (a NumPy array, a list, a number).
Array numbers(const py::handle& h, const std::string& what) {
  Array a = Array::ensure(h);
  if (!a) {
    PyErr_Clear();
    throw std::invalid_argument(fmt::format("{}: expected numbers", what));
  }
  return a;
}

std::vector<double> to_vector(const py::handle& h, const std::string& what) {
  const Array a = numbers(h, what);
  if (a.ndim() > 1) throw std::invalid_argument(fmt::format("{}: expected a 1-D array of numbers", what));
  return std::vector<double>(a.data(), a.data() + a.size());
}

/// The DataSet of arrays, by the rules load_data applies to files (DataBuilder).
DataSet data_of(const std::vector<TableRows>& tables, const std::vector<TestArrays>& tests,
                const std::vector<int>& order, const loops::AnalysisOptions& options) {
  DataBuilder b(options);
  std::size_t ti = 0, si = 0;
  for (int kind : order) {
    if (kind == 0) {
      b.add_table(tables[ti++]);
    } else {
      const TestArrays& t = tests[si++];
      b.add_tests(t.name, {loops::series_from_samples(t.name, t.test_id, t.time, t.displacement, t.force)});
    }
  }
  return std::move(b).finish();
}

/// A table from Python (one entry per row; the lengths are checked by DataBuilder::add_table).
TableRows table_of(const py::dict& t, const std::string& name) {
  TableRows a;
  a.source = name;
  for (const char* key : {"amplitude", "k_dyn", "loss_factor"})
    if (!t.contains(key))
      throw std::invalid_argument(
          fmt::format("{}: a table needs the arrays amplitude, k_dyn and loss_factor "
                      "(frequency, preload and definition optional); '{}' is missing",
                      name, key));
  a.amplitude_m = to_vector(t["amplitude"], name + ": amplitude");
  a.k_dyn = to_vector(t["k_dyn"], name + ": k_dyn");
  a.loss_factor = to_vector(t["loss_factor"], name + ": loss_factor");
  const std::size_t n = a.amplitude_m.size();
  auto optional = [&](const char* key, std::vector<double>& out) {
    if (!t.contains(key) || t[key].is_none()) return;
    const Array arr = numbers(t[key], name + ": " + key);
    if (arr.ndim() == 0) {
      out.assign(n, *arr.data());  // one value for every row
      return;
    }
    out = to_vector(t[key], name + ": " + key);
  };
  optional("frequency", a.frequency_hz);
  optional("preload", a.preload_m);
  if (t.contains("definition") && !t["definition"].is_none()) {
    if (py::isinstance<py::str>(t["definition"]))
      a.definition.assign(n, t["definition"].cast<std::string>());
    else
      a.definition = t["definition"].cast<std::vector<std::string>>();
  }
  return a;
}

TestArrays test_of(const py::dict& t, const std::string& name) {
  TestArrays a;
  a.name = name;
  for (const char* key : {"time", "displacement", "force"})
    if (!t.contains(key))
      throw std::invalid_argument(
          fmt::format("{}: a sine test needs the arrays time, displacement and force "
                      "(test optional); '{}' is missing",
                      name, key));
  a.time = to_vector(t["time"], name + ": time");
  a.displacement = to_vector(t["displacement"], name + ": displacement");
  a.force = to_vector(t["force"], name + ": force");
  if (t.contains("test") && !t["test"].is_none()) a.test_id = t["test"].cast<std::string>();
  return a;
}

void check_options(int max_effects, int min_cycles) {
  // The command line's checks of --max-effects and --min-cycles, named by the keyword.
  if (max_effects < 0 || max_effects > 7) throw std::invalid_argument("max_effects: must be from 0 to 7");
  if (min_cycles < 1) throw std::invalid_argument("min_cycles: must be >= 1");
}

/// A Python progress(text) behind the library's Progress: called with the GIL held, on the calling
/// thread, with each line `wri calibrate` prints after "calibrate: ". What it raises stops the
/// calibration (the library sees Stopped) and is raised by rethrow().
class TextProgress {
 public:
  struct Stopped : std::exception {
    const char* what() const noexcept override { return "stopped by the progress callback"; }
  };
  explicit TextProgress(py::object fn) : m_fn(std::move(fn)) {
    if (!m_fn.is_none() && !PyCallable_Check(m_fn.ptr()))
      throw std::invalid_argument("progress: expected a callable progress(text) or None");
  }
  Progress callback() {
    if (m_fn.is_none()) return {};
    return [this](const std::string& text) {
      py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C on the main thread
        m_fn(text);
      } catch (py::error_already_set&) {
        m_error = std::current_exception();
        throw Stopped();
      }
    };
  }
  void rethrow() const {
    if (m_error) std::rethrow_exception(m_error);
  }

 private:
  py::object m_fn;
  std::exception_ptr m_error;
};

/// Runs `load` (which returns the DataSet) and the calibration with the GIL released.
template <class Load>
PyCalibration run(const Load& load, const std::vector<std::string>& sources, int max_effects, py::object fn) {
  TextProgress progress(std::move(fn));
  CalibrationOptions co;
  co.material.rules.max_effects = max_effects;
  PyCalibration out;
  DataSet d;
  try {
    py::gil_scoped_release release;
    d = load();
    out.r = std::make_shared<const MaterialResult>(calibrate(d, co, progress.callback()));
  } catch (...) {
    progress.rethrow();  // the callback's exception first: it stopped the run
    throw;
  }
  out.sources = sources;
  out.fitted = amplitude_range(d);
  return out;
}

/// The files wri calibrate writes (material.hpp).
std::string summary_text(const PyCalibration& c) { return summary_file_json(*c.r, c.fitted).dump(2) + "\n"; }
std::string model_text(const PyCalibration& c) { return model_file_json(*c.r, c.sources).dump(2) + "\n"; }
std::string baseline_text(const PyCalibration& c) { return baseline_file_json(*c.r).dump(2) + "\n"; }

/// The FRF calibration (frf_fit.hpp) and its summary (validation/frf_check.hpp), as wri calibrate
/// --system writes them.
struct PyFrfCalibration {
  std::shared_ptr<const SystemResult> r;
  frf::FrfKind kind = frf::FrfKind::Transmissibility;
  std::vector<std::string> sources;
  std::string summary, model, baseline;  ///< the texts of summary.json, model.json, baseline.json
  double in_sample_error = 0.0;
  validation::FrfHbmCheck check;
};

/// `make_data` reads the files or checks the arrays (frf::make_frf, the one path of both).
template <class MakeData>
PyFrfCalibration run_frf(const MakeData& make_data, const std::vector<std::string>& files, const System& declared,
                         py::object fn) {
  TextProgress progress(std::move(fn));
  PyFrfCalibration out;
  try {
    py::gil_scoped_release release;
    const frf::FrfData data = make_data();
    const SystemResult r = calibrate(data, declared, {}, progress.callback());
    const validation::FrfSummary s = validation::frf_summary(data, declared, r);
    out.kind = data.kind;
    out.summary = s.json.dump(2) + "\n";
    out.model = frf::model_json(r.final_model, declared).dump(2) + "\n";
    out.baseline = frf::model_json(r.baseline.model, declared).dump(2) + "\n";
    out.in_sample_error = s.final_model_in_sample_error;
    out.check = s.check;
    out.r = std::make_shared<const SystemResult>(r);
  } catch (...) {
    progress.rethrow();
    throw;
  }
  out.sources = files;
  return out;
}

py::dict estimates_dict(const SystemResult& r) {
  std::vector<double> level, f, peak, k, eta, z;
  for (const frf::ResonanceEstimate& e : r.estimates) {
    level.push_back(e.level), f.push_back(e.frequency_hz), peak.push_back(e.peak);
    k.push_back(e.k_storage_N_per_m), eta.push_back(e.loss_factor), z.push_back(e.z_m);
  }
  py::dict d;
  d["level"] = wri::python::array_of(level);
  d["resonance_hz"] = wri::python::array_of(f);
  d["peak"] = wri::python::array_of(peak);
  d["k_storage_N_per_m"] = wri::python::array_of(k);
  d["loss_factor"] = wri::python::array_of(eta);
  d["z_m"] = wri::python::array_of(z);
  return d;
}

std::vector<double> levels_of(const SystemResult& r, const std::vector<std::size_t>& index) {
  std::vector<double> v;
  for (std::size_t l : index) v.push_back(r.estimates[l].level);
  return v;
}

py::object optional_number(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

py::dict errors_dict(const ModelReport& m) {
  py::dict d;
  d["error"] = m.error;
  d["k"] = m.error_k;
  d["eta"] = m.error_eta;
  d["force"] = m.error_force;
  d["in_sample"] = m.in_sample_error;
  return d;
}

}  // namespace

void register_calibrate(py::module_& m) {
  py::enum_<RejectionKind>(m, "RejectionKind", "Why a candidate effect was not added (wri/calibration/engine.hpp)")
      .value("NOT_TESTABLE", RejectionKind::NotTestable)
      .value("WITHIN_NOISE", RejectionKind::WithinNoise)
      .value("NOT_SIGNIFICANT", RejectionKind::NotSignificant)
      .value("SUPERSEDED", RejectionKind::Superseded)
      .value("IMPLAUSIBLE", RejectionKind::Implausible)
      .value("FIT_FAILED", RejectionKind::FitFailed);

  py::class_<Effect>(m, "Effect", "An effect the held-out evidence supports")
      .def_readonly("name", &Effect::name)
      .def_readonly("evidence", &Effect::evidence)
      .def_readonly("parameters", &Effect::parameters)
      .def_readonly("error_after", &Effect::error_after)
      .def_readonly("statistic", &Effect::statistic)
      .def("__repr__", [](const Effect& e) {
        return fmt::format("wri.Effect('{}': held-out error after {:.4f})", e.name, e.error_after);
      });
  py::class_<Rejected>(m, "Rejected", "A candidate effect that was not added, and why")
      .def_readonly("name", &Rejected::name)
      .def_readonly("reason", &Rejected::reason)
      .def_readonly("kind", &Rejected::kind)
      .def_readonly("error_after", &Rejected::error_after)
      .def_readonly("statistic", &Rejected::statistic)
      .def("__repr__", [](const Rejected& x) { return fmt::format("wri.Rejected('{}': {})", x.name, x.reason); });
  py::class_<FitFailure>(m, "FitFailure", "Fits of one stage that NLopt could not complete")
      .def_readonly("stage", &FitFailure::stage)
      .def_readonly("what", &FitFailure::what)
      .def_readonly("count", &FitFailure::count)
      .def("__repr__",
           [](const FitFailure& f) { return fmt::format("wri.FitFailure('{}': {} x {})", f.stage, f.count, f.what); });

  py::class_<PyCalibration>(m, "CalibrationResult", "The outcome of calibrate(), as wri calibrate reports it")
      .def_property_readonly("effects", [](const PyCalibration& c) { return c.r->effects; })
      .def_property_readonly("rejected", [](const PyCalibration& c) { return c.r->rejected; })
      .def_property_readonly("fit_failures", [](const PyCalibration& c) { return c.r->fit_failures; })
      .def_property_readonly("baseline_error", [](const PyCalibration& c) { return c.r->baseline.error; })
      .def_property_readonly("final_error", [](const PyCalibration& c) { return c.r->final.error; })
      .def_property_readonly("baseline_errors", [](const PyCalibration& c) { return errors_dict(c.r->baseline); })
      .def_property_readonly("final_errors", [](const PyCalibration& c) { return errors_dict(c.r->final); })
      .def_property_readonly("noise", [](const PyCalibration& c) { return c.r->noise; })
      .def_property_readonly("noise_method", [](const PyCalibration& c) { return c.r->noise_method; })
      .def_property_readonly("noise_upper_bound", [](const PyCalibration& c) { return c.r->noise_upper_bound; })
      .def_property_readonly("repeatability", [](const PyCalibration& c) { return c.r->repeatability; })
      .def_property_readonly("explained", [](const PyCalibration& c) { return c.r->explained(); })
      .def_property_readonly("largest_misfit", [](const PyCalibration& c) { return c.r->largest_misfit; })
      .def_property_readonly("fold_kind", [](const PyCalibration& c) { return c.r->fold_kind; })
      .def_property_readonly("reference", [](const PyCalibration& c) { return c.r->reference; })
      .def_property_readonly("identification_note", [](const PyCalibration& c) { return c.r->identification_note; })
      .def_property_readonly("diagnostics", [](const PyCalibration& c) { return c.r->diagnostics; })
      .def_property_readonly("sources", [](const PyCalibration& c) { return c.sources; })
      .def_property_readonly("amplitude_range_m",
                             [](const PyCalibration& c) { return py::make_tuple(c.fitted.lo, c.fitted.hi); })
      .def("summary_json", &summary_text, "The text of summary.json that wri calibrate writes")
      .def("model_json", &model_text, "The text of model.json that wri calibrate writes (the final model)")
      .def("baseline_json", &baseline_text, "The text of baseline.json that wri calibrate writes")
      .def("__repr__", [](const PyCalibration& c) {
        std::string effects;
        for (const auto& e : c.r->effects) effects += (effects.empty() ? "" : ", ") + e.name;
        return fmt::format("wri.CalibrationResult(baseline error {:.4f}, final {:.4f}, noise {}; {}; effects: {})",
                           c.r->baseline.error, c.r->final.error,
                           std::isfinite(c.r->noise) ? fmt::format("{:.4f}", c.r->noise) : "not measurable",
                           c.r->explained() ? "explained" : "not explained", effects.empty() ? "none" : effects);
      });

  m.def(
      "_calibrate_files",
      [](const std::vector<std::string>& files, int max_effects, int min_cycles, py::object progress) {
        check_options(max_effects, min_cycles);
        loops::AnalysisOptions ao;
        ao.min_cycles = min_cycles;
        return run([&] { return load_data(files, ao); }, files, max_effects, std::move(progress));
      },
      py::arg("files"), py::arg("max_effects"), py::arg("min_cycles"), py::arg("progress"));

  m.def(
      "_calibrate_arrays",
      [](const py::list& items, const std::vector<std::string>& names, int max_effects, int min_cycles,
         py::object progress) {
        check_options(max_effects, min_cycles);
        if (items.empty()) throw std::invalid_argument("data: give at least one table or sine test");
        std::vector<TableRows> tables;
        std::vector<TestArrays> tests;
        std::vector<int> order;
        for (std::size_t i = 0; i < items.size(); ++i) {
          const py::dict d = py::cast<py::dict>(items[i]);
          if (d.contains("time")) {
            tests.push_back(test_of(d, names[i]));
            order.push_back(1);
          } else {
            tables.push_back(table_of(d, names[i]));
            order.push_back(0);
          }
        }
        loops::AnalysisOptions ao;
        ao.min_cycles = min_cycles;
        return run([&] { return data_of(tables, tests, order, ao); }, names, max_effects, std::move(progress));
      },
      py::arg("items"), py::arg("names"), py::arg("max_effects"), py::arg("min_cycles"), py::arg("progress"));
  py::class_<PyFrfCalibration>(m, "FrfCalibrationResult",
                               "The outcome of calibrate(..., system=S) on frequency responses, as wri calibrate "
                               "--system reports it")
      .def_property_readonly("kind", [](const PyFrfCalibration& c) { return std::string(frf::to_string(c.kind)); })
      .def_property_readonly("effects", [](const PyFrfCalibration& c) { return c.r->effects; })
      .def_property_readonly("rejected", [](const PyFrfCalibration& c) { return c.r->rejected; })
      .def_property_readonly("baseline_error", [](const PyFrfCalibration& c) { return c.r->baseline_error; })
      .def_property_readonly("final_error", [](const PyFrfCalibration& c) { return c.r->final_error; })
      .def_property_readonly("decision_baseline_error",
                             [](const PyFrfCalibration& c) { return c.r->decision_baseline_error; })
      .def_property_readonly("decision_final_error",
                             [](const PyFrfCalibration& c) { return c.r->decision_final_error; })
      .def_property_readonly("explained", [](const PyFrfCalibration& c) { return c.r->explained; })
      .def_property_readonly("fold_scheme", [](const PyFrfCalibration& c) { return c.r->fold_scheme; })
      .def_property_readonly("folds",
                             [](const PyFrfCalibration& c) {
                               py::list out;
                               for (const FrfFold& f : c.r->folds) {
                                 py::dict d;
                                 d["fitted"] = python::array_of(levels_of(*c.r, f.fitted));
                                 d["held_out"] = python::array_of(levels_of(*c.r, f.held_out));
                                 d["baseline_error"] = f.baseline_error;
                                 d["final_error"] = f.final_error;
                                 d["extrapolated"] = f.extrapolated;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("final_model_in_sample_error", [](const PyFrfCalibration& c) { return c.in_sample_error; })
      .def_property_readonly("noise", [](const PyFrfCalibration& c) { return c.r->noise; })
      .def_property_readonly("band_fraction", [](const PyFrfCalibration& c) { return c.r->band_fraction; })
      .def_property_readonly(
          "fit_levels", [](const PyFrfCalibration& c) { return python::array_of(levels_of(*c.r, c.r->fit_levels)); })
      .def_property_readonly("held_out_levels",
                             [](const PyFrfCalibration& c) { return python::array_of(levels_of(*c.r, c.r->held_out)); })
      .def_property_readonly("estimates", [](const PyFrfCalibration& c) { return estimates_dict(*c.r); })
      .def_property_readonly("seed", [](const PyFrfCalibration& c) { return c.r->seed_note; })
      .def_property_readonly("baseline_status", [](const PyFrfCalibration& c) { return c.r->baseline.status; })
      .def_property_readonly("hbm_check",
                             [](const PyFrfCalibration& c) {
                               py::dict d;
                               d["harmonics"] = c.check.harmonics;
                               d["rms_relative_difference"] = optional_number(c.check.rms);
                               d["unconverged_points"] = c.check.unconverged;
                               d["level_rms"] = python::array_of(c.check.level_rms);
                               d["note"] = c.check.note;
                               return d;
                             })
      .def_property_readonly("sources", [](const PyFrfCalibration& c) { return c.sources; })
      .def(
          "summary_json", [](const PyFrfCalibration& c) { return c.summary; },
          "The text of summary.json that wri calibrate --system writes")
      .def(
          "model_json", [](const PyFrfCalibration& c) { return c.model; },
          "The text of model.json that wri calibrate --system writes (a system file of the final model)")
      .def(
          "baseline_json", [](const PyFrfCalibration& c) { return c.baseline; },
          "The text of baseline.json that wri calibrate --system writes")
      .def("__repr__", [](const PyFrfCalibration& c) {
        std::string effects;
        for (const auto& e : c.r->effects) effects += (effects.empty() ? "" : ", ") + e.name;
        return fmt::format("wri.FrfCalibrationResult({}: held-out error baseline {:.4f}, final {:.4f}; effects: {})",
                           frf::to_string(c.kind), c.r->baseline_error, c.r->final_error,
                           effects.empty() ? "none" : effects);
      });

  m.def(
      "_calibrate_frf_files",
      [](const std::vector<std::string>& files, const python::PySystem& declared, py::object progress) {
        return run_frf([&] { return frf::read_frf(files); }, files, declared.system, std::move(progress));
      },
      py::arg("files"), py::arg("system"), py::arg("progress"));
  m.def(
      "_calibrate_frf_arrays",
      [](const std::string& kind, const std::vector<double>& levels, const std::vector<std::vector<double>>& frequency,
         const std::vector<std::vector<double>>& magnitude, bool base_acceleration, const std::string& name,
         const python::PySystem& declared, py::object progress) {
        if (kind != "transmissibility" && kind != "accelerance")
          throw std::invalid_argument(
              fmt::format("{}: kind must be 'transmissibility' or 'accelerance', got '{}'", name, kind));
        if (frequency.size() != levels.size() || magnitude.size() != levels.size())
          throw std::invalid_argument(fmt::format("{}: {} levels, {} frequency arrays and {} responses", name,
                                                  levels.size(), frequency.size(), magnitude.size()));
        std::vector<frf::FrfLevel> lv(levels.size());
        for (std::size_t i = 0; i < levels.size(); ++i) {
          lv[i].level = levels[i];
          lv[i].base_acceleration = base_acceleration;
          lv[i].frequency_hz = frequency[i];
          lv[i].value = magnitude[i];
          lv[i].file = fmt::format("{}[level {}]", name, i);
        }
        const frf::FrfKind k = kind == "accelerance" ? frf::FrfKind::Accelerance : frf::FrfKind::Transmissibility;
        const std::vector<std::string> sources{name};
        return run_frf([&] { return frf::make_frf(k, lv, sources); }, sources, declared.system, std::move(progress));
      },
      py::arg("kind"), py::arg("levels"), py::arg("frequency"), py::arg("magnitude"), py::arg("base_acceleration"),
      py::arg("name"), py::arg("system"), py::arg("progress"));
}
