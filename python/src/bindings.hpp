#pragma once
// What the binding files of the module share: a system as Python holds it, the progress callback,
// running work with the GIL released, and arrays in and out.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "wri/core/body_system.hpp"
#include "wri/core/system.hpp"
#include "wri/structure/reduction.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/sweep.hpp"

namespace wri::python {

namespace py = pybind11;

/// A Python progress callback fn(done, total) behind the library's ProgressFn: called with the GIL
/// held, from one thread at a time, at most every `interval` seconds (the first after `interval`),
/// and by finish() once with done == total. What the callback raises stops the run: the library
/// sees a Stopped exception from every later step, and rethrow() raises the callback's exception.
class PyProgress {
 public:
  struct Stopped : std::exception {
    const char* what() const noexcept override { return "stopped by the progress callback"; }
  };
  PyProgress(py::object fn, double interval) : m_fn(std::move(fn)), m_interval(interval) {
    if (!m_fn.is_none() && !PyCallable_Check(m_fn.ptr()))
      throw std::invalid_argument("progress: expected a callable progress(done, total) or None");
    if (!(interval >= 0.0 && std::isfinite(interval)))
      throw std::invalid_argument(fmt::format("progress_interval: must be a finite number >= 0 [s], got {}", interval));
  }
  /// The library's callback (empty without a Python callable).
  study::ProgressFn callback() {
    if (m_fn.is_none()) return {};
    return [this](std::size_t done, std::size_t total) { step(done, total); };
  }
  /// After the run, GIL held: the callback's exception, if it raised one.
  void rethrow() const {
    if (m_error) std::rethrow_exception(m_error);
  }
  /// After a complete run, GIL held: the last call, (total, total), unless it was the last one made.
  void finish(std::size_t total) {
    if (m_fn.is_none() || (m_calls > 0 && m_last_done == total && m_last_total == total)) return;
    m_fn(total, total);
  }

 private:
  using Clock = std::chrono::steady_clock;
  void step(std::size_t done, std::size_t total) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_error) throw Stopped();
    const Clock::time_point now = Clock::now();
    if (std::chrono::duration<double>(now - m_last).count() < m_interval) return;
    m_last = now;
    m_last_done = done, m_last_total = total;
    ++m_calls;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C, when this is the main thread
      m_fn(done, total);
    } catch (py::error_already_set&) {
      m_error = std::current_exception();
      throw Stopped();
    }
  }
  py::object m_fn;
  double m_interval;
  std::mutex m_mutex;
  Clock::time_point m_last = Clock::now();
  std::size_t m_last_done = 0, m_last_total = 0, m_calls = 0;
  std::exception_ptr m_error;
};

/// Runs `work` with the GIL released and `progress` reporting; raises what the callback raised.
template <class Work>
void run_with_progress(PyProgress& progress, const Work& work) {
  try {
    py::gil_scoped_release release;
    work(progress.callback());
  } catch (...) {
    progress.rethrow();  // the callback's exception first: it stopped the run
    throw;
  }
  progress.rethrow();
}

/// A system as Python holds it: the library's System and where it came from (a path or "<dict>"),
/// which messages name as the command line names the file.
struct PySystem {
  System system;
  std::string source;
};

/// A rigid body as Python holds it: the library's BodySystem, where it came from (a path or the
/// name given with a dict) and what the reader noticed but accepted.
struct PyBody {
  BodySystem system;
  std::string source;
  std::vector<std::string> warnings;
};

/// A structure system as Python holds it: the file, its Craig-Bampton reduction (computed once)
/// and where it came from (a path or the name given with a dict).
struct PyStructure {
  structure::StructureSystemFile file;
  structure::CraigBampton reduced;
  std::string source;
};

/// A base direction from Python (three finite numbers, not all zero), as given (not normalised);
/// ValueError naming base_direction otherwise.
Vec3 direction_arg(const std::vector<double>& v);
/// "isolator", "single_axis", "rigid_body" or "structure": what a system file holds.
std::string system_file_kind_name(const std::string& path);

inline py::array_t<double> array_of(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

inline std::vector<double> to_vector(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                                     const char* what) {
  if (a.ndim() > 1) throw std::invalid_argument(fmt::format("{}: expected a 1-D array of numbers", what));
  return std::vector<double>(a.data(), a.data() + a.size());
}

/// The sweep dict of a system with many outputs (a rigid body, a structure): sweep_result_dict's,
/// with each row's output label, peak_accel_m_per_s2 and, when `keep_csv`, the CSV's bytes.
py::dict many_output_sweep_dict(const std::vector<study::SweepRow>& rows, const study::SweepResult& res,
                                bool harmonic_columns, bool keep_csv);
/// Harmonic balance's settings from Python (harmonics, samples, direction = up, down or both), or
/// ValueError naming the first of them given when `solver` is not "hbm".
study::HbmSettings hbm_settings_arg(const std::string& solver, std::optional<int> harmonics, std::optional<int> samples,
                                    const std::optional<std::string>& direction);

/// The excitation kind of a Python name (base_displacement, base_acceleration, force).
study::ExcitationKind parse_kind(const std::string& kind);
/// "auto" (none), or first-harmonic / secant.
std::optional<Definition> parse_definition_arg(const std::string& text);
/// ValueError naming `levels` / `freq` as the command line names --base-amplitude / --freq.
void check_levels(const std::vector<double>& levels);
void check_grid(const std::vector<double>& f);
/// A sweep's rows and reports as the Python side unpacks them (wri/__init__.py: SweepResult).
py::dict sweep_result_dict(const std::vector<study::SweepRow>& rows, const study::SweepResult& res,
                           bool harmonic_columns);

/// Registration of the random-vibration bindings (random.cpp).
void register_random(py::module_& m);
/// Registration of the modal bindings (modes.cpp).
void register_modes(py::module_& m);
/// Registration of the rigid-body bindings: systems, sweeps, random vibration (body.cpp).
void register_body(py::module_& m);
/// Registration of the shock bindings: pulses, the transient, shock response spectra (shock.cpp).
void register_shock(py::module_& m);
/// Registration of the flexible-structure bindings (structure.cpp).
void register_structure(py::module_& m);

}  // namespace wri::python
