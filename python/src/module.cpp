// The Python module `wri` (package python/wri, extension wri._wri): systems from files or JSON
// text, the describing function at amplitudes, the sweeps of wri/study/sweep.hpp and the
// single-frequency iterative solve, and the design problem of wri/study/design.hpp, with NumPy arrays
// out. Bad input raises ValueError with the message the command line prints; the GIL is released
// inside every solve; long calls report to a Python progress callback, which can stop them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "bindings.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/core/table_model.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/study/design.hpp"
#include "wri/study/sweep.hpp"

namespace py = pybind11;
using namespace wri;
using wri::python::array_of;
using wri::python::PyProgress;
using wri::python::PySystem;
using wri::python::run_with_progress;
using wri::python::to_vector;

void register_calibrate(py::module_& m);  // calibrate.cpp

// Shared with the other binding files (bindings.hpp).
namespace wri::python {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class T, class F>
py::array_t<T> column(const std::vector<study::SweepRow>& rows, F get) {
  py::array_t<T> a(static_cast<py::ssize_t>(rows.size()));
  T* p = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = get(rows[i]);
  return a;
}

study::ExcitationKind parse_kind(const std::string& kind) {
  if (kind == "base_displacement") return study::ExcitationKind::BaseDisplacement;
  if (kind == "base_acceleration") return study::ExcitationKind::BaseAcceleration;
  if (kind == "force") return study::ExcitationKind::Force;
  throw std::invalid_argument(fmt::format("kind: '{}' is not base_displacement, base_acceleration or force", kind));
}

std::optional<Definition> parse_definition_arg(const std::string& text) {
  if (text == "auto") return std::nullopt;
  Definition d = Definition::FirstHarmonic;
  if (!parse_definition(text, d))
    throw std::invalid_argument(fmt::format("definition: '{}' is not auto, first-harmonic or secant", text));
  return d;
}

/// The definition a solver uses: the given one, else a table's own, else first-harmonic.
Definition definition_for(const System& s, const std::optional<Definition>& d) {
  if (d) return *d;
  if (s.isolator && s.isolator->native_definition()) return *s.isolator->native_definition();
  return Definition::FirstHarmonic;
}

void check_levels(const std::vector<double>& levels) {
  if (levels.empty()) throw std::invalid_argument("levels: give at least one excitation level");
  for (double v : levels)
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument(fmt::format("levels: every level must be a finite number > 0 (got {})", v));
}

void check_grid(const std::vector<double>& f) {
  if (f.empty()) throw std::invalid_argument("freq: give at least one frequency");
  constexpr double kLowest_hz = 1e-6, kHighest_hz = 1e9;  // as wri sweep --freq
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!(f[i] >= kLowest_hz && f[i] <= kHighest_hz))
      throw std::invalid_argument(fmt::format("freq: frequencies must lie in {:g} .. {:g} Hz (got {} at index {})",
                                              kLowest_hz, kHighest_hz, f[i], i));
    if (i > 0 && !(f[i] > f[i - 1]))
      throw std::invalid_argument(
          fmt::format("freq: frequencies must be ascending (index {}: {} after {})", i, f[i], f[i - 1]));
  }
}

/// START..STOP in COUNT points exactly as `wri sweep --freq START:STOP:COUNT[:log]` builds them.
std::vector<double> frequency_grid(double a, double b, long n, bool log) {
  if (!(a > 0.0 && b > 0.0 && std::isfinite(a) && std::isfinite(b)))
    throw std::invalid_argument("grid: frequencies must be > 0 Hz");
  if (n < 1 || n > 10'000'000)
    throw std::invalid_argument(fmt::format("grid: count must be 1 .. 10000000 (got {})", n));
  if (n == 1 && a != b) throw std::invalid_argument("grid: count 1 needs start = stop");
  std::vector<double> f(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : double(i) / double(n - 1);
    double v = log ? a * std::pow(b / a, t) : a + (b - a) * t;
    if (!std::isfinite(v)) v = std::exp(std::log(a) + t * (std::log(b) - std::log(a)));
    f[static_cast<std::size_t>(i)] = v;
  }
  f.front() = a, f.back() = b;
  return f;
}

py::object opt(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::dict report_dict(const study::LevelReport& r) {
  py::dict d;
  d["solver"] = r.solver;
  d["kind"] = std::string(wri::to_string(r.kind));
  d["level"] = r.level;
  d["level_text"] = study::describe_level(r.kind, r.level);
  d["frequencies"] = r.frequencies;
  d["solved"] = r.solved;
  d["peak_hz"] = opt(r.peak_hz);
  d["peak_value"] = opt(r.peak_value);
  d["peak_z_m"] = opt(r.peak_z_m);
  d["peak_refined"] = r.peak_refined;
  d["peak_at_grid_end"] = r.peak_at_grid_end;
  d["peak_unbounded"] = r.peak_unbounded;
  d["unbounded_near_hz"] = opt(r.unbounded_near_hz);
  d["isolation_onset_hz"] = opt(r.isolation_onset_hz);
  d["isolation_at_start"] = r.isolation_at_start;
  d["onset_refined"] = r.onset_refined;
  d["isolation_unknown_above_hz"] = opt(r.isolation_unknown_above_hz);
  d["peak_accel_m_per_s2"] = opt(r.peak_accel_m_per_s2);
  d["peak_accel_hz"] = opt(r.peak_accel_hz);
  d["notes"] = r.notes;
  return d;
}

/// The sweep's rows and reports as the Python side unpacks them (wri/__init__.py: SweepResult).
py::dict sweep_result_dict(const std::vector<study::SweepRow>& rows, const study::SweepResult& res,
                           bool harmonic_columns) {
  using study::SweepRow;
  py::dict d;
  d["solver"] = [&] {
    py::list l;
    for (const SweepRow& r : rows) l.append(r.solver);
    return l;
  }();
  d["status"] = [&] {
    py::list l;
    for (const SweepRow& r : rows) l.append(r.status);
    return l;
  }();
  d["excitation"] = rows.empty() ? std::string() : std::string(wri::to_string(rows.front().excitation));
  d["level"] = column<double>(rows, [](const SweepRow& r) { return r.level; });
  d["frequency"] = column<double>(rows, [](const SweepRow& r) { return r.frequency_hz; });
  d["branch"] = column<int>(rows, [](const SweepRow& r) { return r.branch; });
  d["z"] = column<double>(rows, [](const SweepRow& r) { return r.z_amplitude_m; });
  d["transmissibility"] = column<double>(rows, [](const SweepRow& r) { return r.transmissibility; });
  d["phase"] = column<double>(rows, [](const SweepRow& r) { return r.phase_deg; });
  d["storage"] = column<double>(rows, [](const SweepRow& r) { return r.storage_N_per_m; });
  d["loss_factor"] = column<double>(rows, [](const SweepRow& r) { return r.loss_factor; });
  d["converged"] = column<bool>(rows, [](const SweepRow& r) { return r.converged; });
  d["stable"] = column<bool>(rows, [](const SweepRow& r) { return r.stable; });
  d["iterations"] = column<int>(rows, [](const SweepRow& r) { return r.iterations; });
  d["peak_accel_ratio"] = column<double>(rows, [](const SweepRow& r) { return r.peak_accel_ratio; });
  d["harmonics"] = column<int>(rows, [](const SweepRow& r) { return r.harmonics; });
  py::list reports;
  for (const auto& r : res.reports) reports.append(report_dict(r));
  d["reports"] = reports;
  d["summary"] = study::format_reports(res.reports);
  d["warnings"] = res.warnings;
  d["subtitle"] = res.subtitle;
  d["converged_count"] = res.converged;
  d["points"] = res.points;
  d["harmonic_columns"] = harmonic_columns;
  return d;
}

}  // namespace wri::python

namespace {

using namespace wri::python;

struct SweepArgs {
  std::string kind = "base_displacement", solver = "iterative", definition = "auto", method = "robust",
              start = "previous";
  std::optional<int> harmonics, samples;
  std::optional<bool> odd_only;
  std::optional<std::string> direction;
  int threads = 1;
  iterative::Options options;
};

py::dict run_sweep(const PySystem& ps, const std::vector<double>& levels, const std::vector<double>& grid,
                   const SweepArgs& a, bool keep_csv, PyProgress& progress) {
  const bool hbm = a.solver == "hbm", all = a.solver == "all";
  if (a.solver != "iterative" && a.solver != "ruzicka" && !hbm && !all)
    throw std::invalid_argument(
        fmt::format("solver: '{}' is not available in sweep; use 'iterative', 'ruzicka', 'hbm' or 'all'", a.solver));
  if (a.threads < 1 || a.threads > 256)
    throw std::invalid_argument(fmt::format("threads: must be 1 .. 256 (got {})", a.threads));
  study::HbmSettings h;
  if (hbm || all) {
    if (a.harmonics) h.harmonics = *a.harmonics;
    if (a.samples) h.samples = *a.samples;
    if (a.odd_only) h.odd_only = *a.odd_only;
    if (a.direction) {
      const std::string& t = *a.direction;
      if (t == "up")
        h.up = true, h.down = false;
      else if (t == "down")
        h.up = false, h.down = true;
      else if (t == "both")
        h.up = h.down = true;
      else
        throw std::invalid_argument(fmt::format("direction: '{}' is not up, down or both", t));
    }
    study::check_hbm_settings(h);
  } else {
    const char* given = a.direction   ? "direction"
                        : a.harmonics ? "harmonics"
                        : a.samples   ? "samples"
                        : a.odd_only  ? "odd_only"
                                      : nullptr;
    if (given)
      throw std::invalid_argument(
          fmt::format("{}: applies to solver='hbm' or 'all' (harmonic balance), not to "
                      "solver='{}'",
                      given, a.solver));
  }
  if (a.definition != "auto" && (hbm || a.solver == "ruzicka"))
    throw std::invalid_argument(fmt::format(
        "definition: '{}' chooses the k(Z) description of the iterative solver; solver='{}' does not use one",
        a.definition, a.solver));
  check_levels(levels);
  check_grid(grid);
  const study::ExcitationSpec spec{parse_kind(a.kind), levels};
  study::IterativeSettings s;
  s.definition = parse_definition_arg(a.definition);
  if (a.method == "robust")
    s.method = iterative::Method::Robust;
  else if (a.method == "fixed-point" || a.method == "fixed_point")
    s.method = iterative::Method::FixedPoint;
  else
    throw std::invalid_argument(fmt::format("method: '{}' is not robust or fixed-point", a.method));
  if (a.start == "previous")
    s.start = iterative::FixedPointStart::Previous;
  else if (a.start == "linear")
    s.start = iterative::FixedPointStart::SmallAmplitude;
  else
    throw std::invalid_argument(fmt::format("start: '{}' is not previous or linear", a.start));
  s.options = a.options;
  s.threads = a.threads;
  study::RowCollector sink;
  study::SweepResult res;
  run_with_progress(progress, [&](const study::ProgressFn& p) {
    const System& sys = ps.system;
    res = all                     ? study::sweep_all(sys, spec, grid, s, h, a.threads, sink, p)
          : hbm                   ? study::sweep_hbm(sys, spec, grid, h, a.threads, &sink, p)
          : a.solver == "ruzicka" ? study::sweep_ruzicka(sys, spec, grid, a.threads, sink, p)
                                  : study::sweep_iterative(sys, spec, grid, s, sink, p);
  });
  progress.finish(levels.size() * grid.size());
  py::dict d = sweep_result_dict(sink.rows, res, hbm || all);
  if (keep_csv) {
    std::string csv;
    {
      py::gil_scoped_release release;
      csv = study::to_csv(sink.rows, hbm || all);
    }
    d["csv"] = csv;
  }
  return d;
}

/// The system of a solver: refuses a bare isolator with the file reader's message.
void check_solver_system(const PySystem& ps) {
  const System& s = ps.system;
  if (s.mass_kg == 0.0 && s.isolator)
    throw InputError(
        fmt::format("{}: is an isolator (\"model\": \"{}\"), but a system is needed: the mass it carries "
                    "and how many isolators, such as {{\"mass_kg\": 12, \"isolators\": 4, \"isolator\": "
                    "{{...}}}}",
                    ps.source, s.isolator->kind()));
}

py::dict solution_dict(const iterative::Solution& x) {
  py::dict d;
  d["z"] = x.z_m;
  d["transmissibility"] = x.transmissibility();
  d["phase"] = x.phase_deg();
  d["response_real"] = x.response.real();
  d["response_imag"] = x.response.imag();
  d["storage"] = x.k_total.storage;
  d["loss_factor"] = x.k_total.loss / x.k_total.storage;
  d["status"] = x.status;
  d["converged"] = x.converged();
  d["stable"] = x.stable;
  d["residual"] = x.residual;
  d["iterations"] = x.iterations;
  d["range"] = std::string(to_string(x.range));
  d["slip"] = std::string(iterative::to_string(x.slip));
  return d;
}

/// A design spec as Python holds it (shared by the results that refer to it).
struct PyDesignSpec {
  std::shared_ptr<const study::DesignSpec> spec;
  std::string source;
};

/// One evaluated design and whether it meets the spec's constraints.
struct PyDesignEvaluation {
  study::DesignEvaluation e;
  bool feasible = false;
};

PyDesignEvaluation evaluation_of(const study::DesignEvaluation& e, const study::DesignSpec& s) {
  return PyDesignEvaluation{e, e.feasible(s)};
}

struct PyCountOutcome {
  study::CountOutcome c;
  bool feasible = false;  ///< of c.best against the spec
};

struct PyDesignResult {
  study::DesignResult r;
  std::shared_ptr<const study::DesignSpec> spec;
  std::string source;
};

/// The arguments of one design, checked as the spec's box would check them.
void check_design(int n, double scale, double preload_N) {
  if (n < 1 || n > 1000)
    throw std::invalid_argument(fmt::format("isolators: must be a whole number in [1, 1000], got {}", n));
  if (!(std::isfinite(scale) && scale > 0.0))
    throw std::invalid_argument(fmt::format("scale: must be a finite number > 0, got {}", scale));
  if (!(std::isfinite(preload_N) && preload_N >= 0.0))
    throw std::invalid_argument(fmt::format("preload_N: must be a finite number >= 0 [N], got {}", preload_N));
}

}  // namespace

PYBIND11_MODULE(_wri, m) {
  m.doc() = "wri: frequency-domain nonlinear response of wire rope isolators (C++ library bindings)";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const study::SettingError& e) {
      PyErr_SetString(PyExc_ValueError, fmt::format("{}: {}", e.setting(), e.what()).c_str());
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::enum_<iterative::SolutionStatus>(m, "SolutionStatus", "Outcome of one solution of the iterative solver")
      .value("CONVERGED", iterative::SolutionStatus::Converged)
      .value("NOT_CONVERGED", iterative::SolutionStatus::NotConverged)
      .value("OSCILLATING", iterative::SolutionStatus::Oscillating)
      .value("DIVERGED", iterative::SolutionStatus::Diverged)
      .value("ITERATION_LIMIT", iterative::SolutionStatus::IterationLimit)
      .value("MODEL_FAILED", iterative::SolutionStatus::ModelFailed);
  py::enum_<iterative::PointStatus>(m, "PointStatus", "Completeness of the solution set at one frequency")
      .value("OK", iterative::PointStatus::Ok)
      .value("ABOVE_AMPLITUDE_RANGE", iterative::PointStatus::AboveAmplitudeRange)
      .value("TOO_MANY_SOLUTIONS", iterative::PointStatus::TooManySolutions)
      .value("INVALID_ARGUMENT", iterative::PointStatus::InvalidArgument);
  m.def(
      "solution_status_name", [](iterative::SolutionStatus s) { return std::string(iterative::to_string(s)); },
      "The library's (and the CSV's) word for a SolutionStatus");
  m.def(
      "point_status_name", [](iterative::PointStatus s) { return std::string(iterative::to_string(s)); },
      "The library's word for a PointStatus");

  py::class_<PySystem, std::shared_ptr<PySystem>>(m, "System", "A mass on n identical isolators, or a bare isolator")
      .def_property_readonly("name", [](const PySystem& s) { return s.system.name; })
      .def_property_readonly("source", [](const PySystem& s) { return s.source; })
      .def_property_readonly("mass_kg", [](const PySystem& s) { return s.system.mass_kg; })
      .def_property_readonly("isolators", [](const PySystem& s) { return s.system.isolators; })
      .def_property_readonly("viscous_Ns_per_m", [](const PySystem& s) { return s.system.viscous_Ns_per_m; })
      .def_property_readonly("structural_loss_N_per_m",
                             [](const PySystem& s) { return s.system.structural_loss_N_per_m; })
      .def_property_readonly("preload_m", [](const PySystem& s) { return s.system.preload_m; })
      .def_property_readonly("model", [](const PySystem& s) { return s.system.isolator->kind(); })
      .def_property_readonly("is_isolator", [](const PySystem& s) { return s.system.mass_kg == 0.0; })
      .def_property_readonly("characteristic_displacement_m",
                             [](const PySystem& s) { return s.system.isolator->characteristic_displacement(); })
      .def("__repr__", [](const PySystem& s) {
        return s.system.mass_kg == 0.0
                   ? fmt::format("wri.System(isolator {} from {})", s.system.isolator->kind(), s.source)
                   : fmt::format("wri.System('{}': {} kg on {} x {}, from {})", s.system.name, s.system.mass_kg,
                                 s.system.isolators, s.system.isolator->kind(), s.source);
      });

  m.def(
      "_load",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return std::make_shared<PySystem>(PySystem{io::read_system(path), path});
      },
      py::arg("path"));
  m.def(
      "_from_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir) {
        py::gil_scoped_release release;
        return std::make_shared<PySystem>(PySystem{io::system_from_text(text, name, base_dir), name});
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"));
  m.def("_check_solver_system", &check_solver_system);

  m.def(
      "grid",
      [](double start, double stop, long count, bool log) { return array_of(frequency_grid(start, stop, count, log)); },
      py::arg("start"), py::arg("stop"), py::arg("count"), py::arg("log") = false,
      "COUNT frequencies from START to STOP [Hz], exactly as `wri sweep --freq START:STOP:COUNT[:log]`");

  m.def(
      "_describe",
      [](const PySystem& ps, const py::array_t<double, py::array::c_style | py::array::forcecast>& amplitudes,
         const std::string& definition, std::optional<double> preload) {
        Definition def = Definition::FirstHarmonic;
        if (!parse_definition(definition, def))
          throw std::invalid_argument(
              fmt::format("definition: expected first-harmonic or secant, got '{}'", definition));
        const IsolatorModel& iso = *ps.system.isolator;
        if (iso.native_definition() && *iso.native_definition() != def)
          throw InputError(
              fmt::format("{}: the isolator is a measured table in the {} definition; ask for "
                          "definition='{}'",
                          ps.source, to_string(*iso.native_definition()), to_string(*iso.native_definition())));
        const std::vector<double> z = to_vector(amplitudes, "amplitudes");
        for (double a : z)
          if (!(a > 0.0)) throw std::invalid_argument(fmt::format("amplitudes: must be > 0, got {}", a));
        const double u = preload ? *preload : ps.system.preload_m;
        std::vector<double> k1(z.size()), k2(z.size()), eta(z.size());
        std::vector<std::string> range(z.size());
        {
          py::gil_scoped_release release;
          const auto model = iso.amplitude_model(def, u);
          for (std::size_t i = 0; i < z.size(); ++i) {
            const AmplitudePoint p = model->at(z[i]);
            k1[i] = p.k.storage, k2[i] = p.k.loss, eta[i] = p.k.loss_factor();
            range[i] = std::string(to_string(p.range));
            if (!(std::isfinite(k1[i]) && std::isfinite(k2[i]) && std::isfinite(eta[i])))
              throw InputError(
                  fmt::format("{}: the {} model gives no finite k(Z) at Z = {:g} m{}: the amplitude (or "
                              "preload) is beyond what the model can represent",
                              ps.source, iso.kind(), z[i], u != 0.0 ? fmt::format(" about u_s = {:g} m", u) : ""));
          }
        }
        py::dict d;
        d["amplitude"] = array_of(z);
        d["storage"] = array_of(k1);
        d["loss"] = array_of(k2);
        d["loss_factor"] = array_of(eta);
        d["range"] = range;
        return d;
      },
      py::arg("system"), py::arg("amplitudes"), py::arg("definition"), py::arg("preload"));

  m.def(
      "_sweep",
      [](const PySystem& ps, const py::array_t<double, py::array::c_style | py::array::forcecast>& levels,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& freq, const std::string& kind,
         const std::string& solver, std::optional<int> harmonics, std::optional<int> samples,
         std::optional<bool> odd_only, std::optional<std::string> direction, int threads, const std::string& definition,
         const std::string& method, const std::string& start, double relaxation, double step_tolerance,
         int max_iterations, double residual_tolerance, double z_min, double z_max, int nodes_per_decade, bool csv,
         py::object progress_fn, double progress_interval) {
        PyProgress progress(std::move(progress_fn), progress_interval);
        check_solver_system(ps);
        SweepArgs a;
        a.kind = kind, a.solver = solver, a.definition = definition, a.method = method, a.start = start;
        a.harmonics = harmonics, a.samples = samples, a.odd_only = odd_only, a.direction = direction;
        a.threads = threads;
        a.options.relaxation = relaxation;
        a.options.step_tolerance = step_tolerance;
        a.options.max_iterations = max_iterations;
        a.options.residual_tolerance = residual_tolerance;
        a.options.z_min_m = z_min;
        a.options.z_max_m = z_max;
        a.options.nodes_per_decade = nodes_per_decade;
        return run_sweep(ps, to_vector(levels, "levels"), to_vector(freq, "freq"), a, csv, progress);
      },
      py::arg("system"), py::arg("levels"), py::arg("freq"), py::arg("kind"), py::arg("solver"), py::arg("harmonics"),
      py::arg("samples"), py::arg("odd_only"), py::arg("direction"), py::arg("threads"), py::arg("definition"),
      py::arg("method"), py::arg("start"), py::arg("relaxation"), py::arg("step_tolerance"), py::arg("max_iterations"),
      py::arg("residual_tolerance"), py::arg("z_min"), py::arg("z_max"), py::arg("nodes_per_decade"), py::arg("csv"),
      py::arg("progress"), py::arg("progress_interval"));

  py::class_<iterative::IterativeSolver, std::shared_ptr<iterative::IterativeSolver>>(
      m, "_Solver", "The iterative solver of one system (built once; solve() per frequency)")
      .def(py::init([](const PySystem& ps, const std::string& definition, double z_min, double z_max,
                       int nodes_per_decade, double residual_tolerance, int max_evaluations) {
             check_solver_system(ps);
             iterative::Options o;
             o.z_min_m = z_min, o.z_max_m = z_max, o.nodes_per_decade = nodes_per_decade;
             o.residual_tolerance = residual_tolerance, o.max_evaluations = max_evaluations;
             std::string why;
             if (!o.is_valid(&why)) throw study::SettingError("options", why);
             const Definition d = definition_for(ps.system, parse_definition_arg(definition));
             py::gil_scoped_release release;
             return std::make_shared<iterative::IterativeSolver>(ps.system, d, o);
           }),
           py::arg("system"), py::arg("definition"), py::arg("z_min"), py::arg("z_max"), py::arg("nodes_per_decade"),
           py::arg("residual_tolerance"), py::arg("max_evaluations"))
      .def_property_readonly("z_min", &iterative::IterativeSolver::z_min)
      .def_property_readonly("z_max", &iterative::IterativeSolver::z_max)
      .def(
          "solve",
          [](const iterative::IterativeSolver& s, double frequency_hz, double level, const std::string& kind) {
            const iterative::Excitation e = study::to_iterative(parse_kind(kind), level);
            iterative::PointResult p;
            {
              py::gil_scoped_release release;
              p = s.solve(e, frequency_hz);
            }
            py::list sols;
            for (const iterative::Solution& x : p) sols.append(solution_dict(x));
            py::dict d;
            d["frequency"] = p.frequency_hz;
            d["level"] = level;
            d["kind"] = kind;
            d["status"] = p.status;
            d["solutions"] = sols;
            return d;
          },
          py::arg("frequency"), py::arg("level"), py::arg("kind"))
      .def(
          "peak_transmissibility",
          [](const iterative::IterativeSolver& s,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& f, double level,
             const std::string& kind) {
            const iterative::Excitation e = study::to_iterative(parse_kind(kind), level);
            const std::vector<double> grid = to_vector(f, "freq");
            py::array_t<double> t(static_cast<py::ssize_t>(grid.size()));
            py::array_t<int> status(static_cast<py::ssize_t>(grid.size()));
            double* tp = t.mutable_data();
            int* sp = status.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t i = 0; i < grid.size(); ++i) {
                const iterative::PointResult p = s.solve(e, grid[i]);
                double best = kNaN;
                for (const iterative::Solution& x : p)
                  if (x.converged() && !(x.transmissibility() <= best)) best = x.transmissibility();
                tp[i] = best;
                sp[i] = static_cast<int>(p.status);
              }
            }
            return py::make_tuple(t, status);
          },
          py::arg("freq"), py::arg("level"), py::arg("kind"));

  // --- the design problem (wri/study/design.hpp, wri optimise) ---
  py::enum_<study::DesignStatus>(m, "DesignStatus", "How the design problem ended")
      .value("OPTIMUM", study::DesignStatus::Optimum)
      .value("NO_FEASIBLE_DESIGN", study::DesignStatus::NoFeasibleDesign);

  py::class_<PyDesignSpec>(m, "DesignSpec", "The design problem of wri optimise, from a spec file or a dict")
      .def_property_readonly("name", [](const PyDesignSpec& p) { return p.spec->name; })
      .def_property_readonly("source", [](const PyDesignSpec& p) { return p.source; })
      .def_property_readonly("catalogue_path", [](const PyDesignSpec& p) { return p.spec->catalogue_path; })
      .def_property_readonly("catalogue_model", [](const PyDesignSpec& p) { return p.spec->catalogue->kind(); })
      .def_property_readonly("mass_kg", [](const PyDesignSpec& p) { return p.spec->mass_kg; })
      .def_property_readonly("viscous_Ns_per_m", [](const PyDesignSpec& p) { return p.spec->viscous; })
      .def_property_readonly("gravity_m_per_s2", [](const PyDesignSpec& p) { return p.spec->gravity; })
      .def_property_readonly("isolator_counts", [](const PyDesignSpec& p) { return p.spec->counts; })
      .def_property_readonly("scale",
                             [](const PyDesignSpec& p) { return py::make_tuple(p.spec->scale_min, p.spec->scale_max); })
      .def_property_readonly(
          "preload_N", [](const PyDesignSpec& p) { return py::make_tuple(p.spec->preload_min, p.spec->preload_max); })
      .def_property_readonly("band_hz",
                             [](const PyDesignSpec& p) { return py::make_tuple(p.spec->f_from, p.spec->f_to); })
      .def_property_readonly("frequencies", [](const PyDesignSpec& p) { return p.spec->frequencies; })
      .def_property_readonly("base_accel_m_per_s2",
                             [](const PyDesignSpec& p) { return array_of(p.spec->levels_m_per_s2); })
      .def_property_readonly("sag_max_m", [](const PyDesignSpec& p) { return p.spec->sag_max; })
      .def_property_readonly("isolation_onset_max_hz", [](const PyDesignSpec& p) { return p.spec->onset_max_hz; })
      .def_property_readonly("max_evaluations", [](const PyDesignSpec& p) { return p.spec->max_evaluations; })
      .def_property_readonly(
          "scan", [](const PyDesignSpec& p) { return py::make_tuple(p.spec->scan_scales, p.spec->scan_preloads); })
      .def_property_readonly("nodes_per_decade", [](const PyDesignSpec& p) { return p.spec->nodes_per_decade; })
      .def_property_readonly("evaluation_budget",
                             [](const PyDesignSpec& p) { return study::design_evaluation_budget(*p.spec); })
      .def(
          "static_deflection",
          [](const PyDesignSpec& p, int n, double scale, double preload_N) {
            check_design(n, scale, preload_N);
            const MasingModel m = study::scaled_model(*p.spec->catalogue, scale);
            return study::static_deflection(m, n, p.spec->mass_kg * p.spec->gravity + preload_N);
          },
          py::arg("isolators"), py::arg("scale"), py::arg("preload_N") = 0.0,
          "u_s [m] with n F_b(u_s) = m g + P for the scaled catalogue isolator (inf: never carried)")
      .def(
          "system",
          [](const PyDesignSpec& p, int n, double scale, double preload_N) {
            check_design(n, scale, preload_N);
            double sag = 0.0;
            return std::make_shared<PySystem>(
                PySystem{study::design_system(*p.spec, n, scale, preload_N, sag), p.source});
          },
          py::arg("isolators"), py::arg("scale"), py::arg("preload_N") = 0.0,
          "The System of one design (its preload the static deflection under weight + P), for sweep() and Solver")
      .def("__repr__", [](const PyDesignSpec& p) {
        return fmt::format("wri.DesignSpec('{}': {} kg, counts {}, scale {}..{}, preload {}..{} N, from {})",
                           p.spec->name, p.spec->mass_kg, py::str(py::cast(p.spec->counts)).cast<std::string>(),
                           p.spec->scale_min, p.spec->scale_max, p.spec->preload_min, p.spec->preload_max, p.source);
      });

  m.def(
      "_design_spec_load",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return PyDesignSpec{std::make_shared<const study::DesignSpec>(study::read_design_spec(path)), path};
      },
      py::arg("path"));
  m.def(
      "_design_spec_from_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir) {
        py::gil_scoped_release release;
        return PyDesignSpec{
            std::make_shared<const study::DesignSpec>(study::design_spec_from_text(text, name, base_dir)), name};
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"));

  py::class_<PyDesignEvaluation>(m, "DesignEvaluation", "One design evaluated (sag, isolation onset, peak |T|)")
      .def_property_readonly("isolators", [](const PyDesignEvaluation& p) { return p.e.isolators; })
      .def_property_readonly("scale", [](const PyDesignEvaluation& p) { return p.e.scale; })
      .def_property_readonly("preload_N", [](const PyDesignEvaluation& p) { return p.e.preload_N; })
      .def_property_readonly("sag_m", [](const PyDesignEvaluation& p) { return p.e.sag_m; })
      .def_property_readonly("onset_hz", [](const PyDesignEvaluation& p) { return p.e.onset_hz; })
      .def_property_readonly("peak", [](const PyDesignEvaluation& p) { return p.e.peak; })
      .def_property_readonly("peak_hz",
                             [](const PyDesignEvaluation& p) { return std::isfinite(p.e.peak) ? p.e.peak_hz : kNaN; })
      .def_property_readonly(
          "peak_level_m_per_s2",
          [](const PyDesignEvaluation& p) { return std::isfinite(p.e.peak) ? p.e.peak_level : kNaN; })
      .def_property_readonly("phase", [](const PyDesignEvaluation& p) { return p.e.phase; })
      .def_property_readonly("feasible", [](const PyDesignEvaluation& p) { return p.feasible; })
      .def_property_readonly("bounded", [](const PyDesignEvaluation& p) { return std::isfinite(p.e.peak); })
      .def_property_readonly("objective", [](const PyDesignEvaluation& p) { return p.e.objective(); })
      .def("__repr__", [](const PyDesignEvaluation& p) {
        return fmt::format(
            "wri.DesignEvaluation(n={}, scale={:.6g}, preload_N={:.6g}: peak |T| {:.6g}, sag {:.4g} mm, "
            "onset {:.4g} Hz, {})",
            p.e.isolators, p.e.scale, p.e.preload_N, p.e.peak, p.e.sag_m * 1e3, p.e.onset_hz,
            p.feasible ? "feasible" : "infeasible");
      });

  py::class_<PyCountOutcome>(m, "CountOutcome", "The best design of one isolator count and how COBYLA ended")
      .def_property_readonly("isolators", [](const PyCountOutcome& p) { return p.c.isolators; })
      .def_property_readonly("feasible", [](const PyCountOutcome& p) { return p.c.feasible; })
      .def_property_readonly(
          "best",
          [](const PyCountOutcome& p) -> py::object {
            return p.c.feasible ? py::cast(PyDesignEvaluation{p.c.best, p.feasible}) : py::object(py::none());
          })
      .def_property_readonly("optimiser", [](const PyCountOutcome& p) { return p.c.optimiser; })
      .def("__repr__", [](const PyCountOutcome& p) {
        return p.c.feasible ? fmt::format("wri.CountOutcome(n={}: peak |T| {:.6g}; COBYLA: {})", p.c.isolators,
                                          p.c.best.peak, p.c.optimiser)
                            : fmt::format("wri.CountOutcome(n={}: no feasible design; COBYLA: {})", p.c.isolators,
                                          p.c.optimiser);
      });

  py::class_<PyDesignResult>(m, "DesignResult", "The outcome of optimise(): status, optimum, per count, history")
      .def_property_readonly("status", [](const PyDesignResult& p) { return p.r.status; })
      .def_property_readonly("best",
                             [](const PyDesignResult& p) -> py::object {
                               return p.r.status == study::DesignStatus::Optimum
                                          ? py::cast(evaluation_of(p.r.best, *p.spec))
                                          : py::object(py::none());
                             })
      .def_property_readonly("counts",
                             [](const PyDesignResult& p) {
                               py::list l;
                               for (const study::CountOutcome& c : p.r.counts)
                                 l.append(PyCountOutcome{c, c.best.feasible(*p.spec)});
                               return l;
                             })
      .def_property_readonly("history",
                             [](const PyDesignResult& p) {
                               py::list l;
                               for (const study::DesignEvaluation& e : p.r.history) l.append(evaluation_of(e, *p.spec));
                               return l;
                             })
      .def_property_readonly("evaluations", [](const PyDesignResult& p) { return p.r.history.size(); })
      .def_property_readonly("history_csv",
                             [](const PyDesignResult& p) { return study::design_history_csv(p.r.history, *p.spec); })
      .def(
          "optimum_json",
          [](const PyDesignResult& p, const std::string& spec_file) -> py::object {
            if (p.r.status != study::DesignStatus::Optimum) return py::none();
            return py::str(study::optimum_system_json(*p.spec, spec_file, p.r.best).dump(2) + "\n");
          },
          py::arg("spec_file"))
      .def("optimum_system", [](const PyDesignResult& p) -> py::object {
        if (p.r.status != study::DesignStatus::Optimum) return py::none();
        double sag = 0.0;
        return py::cast(std::make_shared<PySystem>(PySystem{
            study::design_system(*p.spec, p.r.best.isolators, p.r.best.scale, p.r.best.preload_N, sag), p.source}));
      });

  m.def(
      "_evaluate_design",
      [](const PyDesignSpec& p, int n, double scale, double preload_N) {
        check_design(n, scale, preload_N);
        study::DesignEvaluation e;
        {
          py::gil_scoped_release release;
          e = study::evaluate_design(*p.spec, n, scale, preload_N);
        }
        return evaluation_of(e, *p.spec);
      },
      py::arg("spec"), py::arg("isolators"), py::arg("scale"), py::arg("preload_N"));

  m.def(
      "_optimise",
      [](const PyDesignSpec& p, py::object progress_fn, double progress_interval) {
        PyProgress progress(std::move(progress_fn), progress_interval);
        PyDesignResult out{{}, p.spec, p.source};
        run_with_progress(progress,
                          [&](const study::ProgressFn& fn) { out.r = study::optimise_design(*p.spec, {}, fn); });
        progress.finish(out.r.history.size());
        return out;
      },
      py::arg("spec"), py::arg("progress"), py::arg("progress_interval"));

  wri::python::register_random(m);
  wri::python::register_modes(m);
  wri::python::register_body(m);
  wri::python::register_shock(m);
  wri::python::register_structure(m);
  register_calibrate(m);
}
