// A rigid body on many isolators from Python (docs/multibody.md): the system from its file or a
// dict, the sweeps `wri sweep BODY.json` runs (study/sweep_body.hpp: the iterative method and
// harmonic balance, rows per output), and the random response `wri random BODY.json` computes
// (random/body.hpp: every mount axis linearised at its own RMS), with the same rows, numbers,
// psd.csv and summary.json. Bad input raises ValueError with the command line's message; the GIL is
// released in every solve.
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "wri/core/body_excitation.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/iterative/body.hpp"
#include "wri/random/body.hpp"
#include "wri/study/sweep_body.hpp"
#include "wri/structure/system.hpp"

namespace wri::python {
namespace {

/// The body's outputs from their labels (empty: none asked for), ValueError("outputs: ...") for an
/// unknown one, as --output names the option.
std::vector<BodyOutput> outputs_of(const std::optional<std::vector<std::string>>& labels, const BodySystem& system) {
  std::vector<BodyOutput> out;
  if (!labels) return out;
  for (const std::string& label : *labels) {
    try {
      out.push_back(parse_body_output(label, system));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("outputs: {}", e.what()));
    }
  }
  return out;
}

py::dict axis_dict(const random::BodyAxisState& a) {
  py::dict d;
  d["label"] = a.label;
  d["rms_deflection_m"] = a.rms_deflection_m;
  d["three_sigma_deflection_m"] = 3.0 * a.rms_deflection_m;
  d["k_eq_N_per_m"] = a.k_eq;
  d["loss_eq_N_per_m"] = a.loss_eq;
  d["outside_validity_probability"] = a.outside_probability;
  return d;
}

py::dict body_solution_dict(const random::BodySolution& s) {
  py::dict d;
  d["response_grms"] = s.response_grms;
  py::list axes;
  for (const auto& a : s.axes) axes.append(axis_dict(a));
  d["axes"] = axes;
  py::dict outputs;
  for (const auto& o : s.outputs) {
    py::dict x;
    x["rms_acceleration"] = o.rms_acceleration;
    x["rms_relative"] = o.rms_relative;
    outputs[py::str(o.label)] = x;
  }
  d["outputs"] = outputs;
  d["modes_hz"] = array_of(s.modes_hz);
  d["iterations"] = s.iterations;
  return d;
}

py::array_t<std::complex<double>> complex6(const iterative::CVec6& v) {
  py::array_t<std::complex<double>> a(6);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// The body's iterative solver (built once: every mount axis's amplitude model) and its body.
struct PyBodySolver {
  std::shared_ptr<PyBody> body;
  std::shared_ptr<const iterative::BodySolver> solver;
};

/// The random response of a body with what its outputs need.
struct PyBodyRandom {
  random::BodyLinearisationResult r;
  std::shared_ptr<PyBody> body;
  random::Psd psd;
  Vec3 direction{};
};

}  // namespace

Vec3 direction_arg(const std::vector<double>& v) {
  if (v.size() != 3)
    throw std::invalid_argument(fmt::format("base_direction: {} numbers given; give three, x, y, z", v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument(fmt::format("base_direction: {} is not a finite number", x));
  if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0)
    throw std::invalid_argument("base_direction: a direction of zero length");
  return {v[0], v[1], v[2]};
}

study::HbmSettings hbm_settings_arg(const std::string& solver, std::optional<int> harmonics, std::optional<int> samples,
                                    const std::optional<std::string>& direction) {
  study::HbmSettings h;
  if (solver != "hbm") {
    const char* given = direction ? "direction" : harmonics ? "harmonics" : samples ? "samples" : nullptr;
    if (given)
      throw std::invalid_argument(
          fmt::format("{}: applies to solver='hbm' (harmonic balance), not to solver='{}'", given, solver));
    return h;
  }
  if (harmonics) h.harmonics = *harmonics;
  if (samples) h.samples = *samples;
  if (direction) {
    const std::string& t = *direction;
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
  return h;
}

py::dict many_output_sweep_dict(const std::vector<study::SweepRow>& rows, const study::SweepResult& res,
                                bool harmonic_columns, bool keep_csv) {
  py::dict d = sweep_result_dict(rows, res, harmonic_columns);
  py::list labels;
  for (const study::SweepRow& r : rows) labels.append(r.output);
  d["output"] = labels;
  py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = study::peak_accel_m_per_s2(rows[i]);
  d["peak_accel_m_per_s2"] = a;
  if (keep_csv) {
    std::string csv;
    {
      py::gil_scoped_release release;
      csv = study::to_csv(rows, harmonic_columns);
    }
    d["csv"] = csv;
  }
  return d;
}

std::string system_file_kind_name(const std::string& path) {
  if (structure::is_structure_file(io::read_json_file(path))) return "structure";
  switch (io::system_file_kind(path)) {
    case io::SystemFileKind::Isolator: return "isolator";
    case io::SystemFileKind::SingleAxis: return "single_axis";
    case io::SystemFileKind::RigidBody: return "rigid_body";
  }
  return "single_axis";
}

void register_body(py::module_& m) {
  py::class_<PyBody, std::shared_ptr<PyBody>>(m, "BodySystem",
                                              "A rigid body on many isolators (docs/multibody.md), from its file or a "
                                              "dict")
      .def_property_readonly("name", [](const PyBody& b) { return b.system.name; })
      .def_readonly("source", &PyBody::source)
      .def_readonly("warnings", &PyBody::warnings)
      .def_property_readonly("mass_kg", [](const PyBody& b) { return b.system.body.mass_kg; })
      .def_property_readonly("mounts",
                             [](const PyBody& b) {
                               std::vector<std::string> v;
                               for (const auto& x : b.system.mounts) v.push_back(x.name);
                               return v;
                             })
      .def_property_readonly("points",
                             [](const PyBody& b) {
                               std::vector<std::string> v;
                               for (const auto& x : b.system.points) v.push_back(x.name);
                               return v;
                             })
      .def_property_readonly("axis_count", [](const PyBody& b) { return b.system.axis_count(); })
      .def_property_readonly("outputs",
                             [](const PyBody& b) {
                               std::vector<std::string> v;
                               for (const BodyOutput& o : default_body_outputs(b.system)) v.push_back(o.label());
                               return v;
                             })
      .def("__repr__", [](const PyBody& b) {
        return fmt::format("wri.BodySystem('{}': {} kg on {} mounts, from {})", b.system.name, b.system.body.mass_kg,
                           b.system.mounts.size(), b.source);
      });

  m.def("_system_file_kind", &system_file_kind_name, py::arg("path"));
  m.def(
      "_body_load",
      [](const std::string& path) {
        py::gil_scoped_release release;
        io::BodySystemFile f = io::read_body_system(path);
        return std::make_shared<PyBody>(PyBody{std::move(f.system), path, std::move(f.warnings)});
      },
      py::arg("path"));
  m.def(
      "_body_from_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir) {
        py::gil_scoped_release release;
        io::BodySystemFile f = io::body_system_from_json(nlohmann::json::parse(text), name, base_dir);
        return std::make_shared<PyBody>(PyBody{std::move(f.system), name, std::move(f.warnings)});
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"));

  m.def(
      "_sweep_body",
      [](const PyBody& b, const py::array_t<double, py::array::c_style | py::array::forcecast>& levels_in,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& freq_in, const std::string& kind,
         const std::string& solver, const std::optional<std::vector<std::string>>& outputs,
         const std::vector<double>& base_direction, const std::string& definition, std::optional<int> harmonics,
         std::optional<int> samples, std::optional<std::string> direction, std::optional<double> residual_tolerance,
         std::optional<int> max_iterations, bool keep_csv, py::object progress_fn, double progress_interval) {
        PyProgress progress(std::move(progress_fn), progress_interval);
        study::BodySweepSettings s;
        s.base_direction = direction_arg(base_direction);
        for (const BodyOutput& o : outputs_of(outputs, b.system)) s.outputs.push_back(o.label());
        if (solver == "iterative")
          s.solver = study::BodySolverKind::Iterative;
        else if (solver == "hbm")
          s.solver = study::BodySolverKind::Hbm;
        else if (solver == "ruzicka")
          s.solver = study::BodySolverKind::Ruzicka;
        else
          throw std::invalid_argument(
              fmt::format("solver: '{}' on a rigid body: use solver='iterative' or 'hbm' "
                          "(ruzicka where the body reduces to one axis)",
                          solver));
        const bool hbm = s.solver == study::BodySolverKind::Hbm;
        s.hbm = hbm_settings_arg(solver, harmonics, samples, direction);
        s.definition = parse_definition_arg(definition);
        if (residual_tolerance) s.options.tolerance = *residual_tolerance;
        if (max_iterations) s.options.max_iterations = *max_iterations;
        const std::vector<double> levels = to_vector(levels_in, "levels"), grid = to_vector(freq_in, "freq");
        check_levels(levels);
        check_grid(grid);
        const study::ExcitationSpec spec{parse_kind(kind), levels};
        study::RowCollector sink;
        study::SweepResult res;
        std::atomic<std::size_t> total{levels.size() * grid.size()};
        run_with_progress(progress, [&](const study::ProgressFn& p) {
          study::ProgressFn counted;
          if (p)
            counted = [&](std::size_t done, std::size_t of) {
              total = of;
              p(done, of);
            };
          res = hbm ? study::sweep_body_hbm(b.system, spec, grid, s, sink, counted)
                    : study::sweep_body(b.system, spec, grid, s, sink, counted);
        });
        progress.finish(total);
        return many_output_sweep_dict(sink.rows, res, hbm, keep_csv);
      },
      py::arg("body"), py::arg("levels"), py::arg("freq"), py::arg("kind"), py::arg("solver"), py::arg("outputs"),
      py::arg("base_direction"), py::arg("definition"), py::arg("harmonics"), py::arg("samples"), py::arg("direction"),
      py::arg("residual_tolerance"), py::arg("max_iterations"), py::arg("csv"), py::arg("progress"),
      py::arg("progress_interval"));

  py::class_<PyBodySolver>(m, "_BodySolver", "The iterative solver of a rigid body (built once; solve() per frequency)")
      .def(py::init([](const std::shared_ptr<PyBody>& b, const std::string& definition,
                       std::optional<double> residual_tolerance, std::optional<int> max_iterations) {
             iterative::BodyOptions o;
             if (residual_tolerance) o.tolerance = *residual_tolerance;
             if (max_iterations) o.max_iterations = *max_iterations;
             std::string why;
             if (!o.is_valid(&why)) throw study::SettingError("options", why);
             const Definition d = parse_definition_arg(definition).value_or(Definition::FirstHarmonic);
             py::gil_scoped_release release;
             try {
               return PyBodySolver{b, std::make_shared<const iterative::BodySolver>(b->system, d, o)};
             } catch (const std::invalid_argument& e) {
               throw InputError(fmt::format("{}: {}", b->source, e.what()));
             }
           }),
           py::arg("body"), py::arg("definition"), py::arg("residual_tolerance"), py::arg("max_iterations"))
      .def(
          "solve",
          [](const PyBodySolver& p, double frequency_hz, double level, const std::string& kind,
             const std::vector<double>& base_direction, const std::optional<std::vector<std::string>>& labels) {
            if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0))
              throw std::invalid_argument(
                  fmt::format("frequency: must be a finite number > 0 [Hz], got {}", frequency_hz));
            check_levels({level});
            const BodySystem& sys = p.body->system;
            const BodyExcitation x = BodyExcitation::along(study::to_iterative(parse_kind(kind), level),
                                                           direction_arg(base_direction), sys.body.cg_m);
            const std::vector<BodyOutput> outputs = labels ? outputs_of(labels, sys) : default_body_outputs(sys);
            iterative::BodyPoint point;
            std::vector<double> residuals;
            {
              py::gil_scoped_release release;
              point = p.solver->solve(x, frequency_hz);
              for (const iterative::BodySolution& s : point.solutions)
                residuals.push_back(p.solver->equation_residual(x, frequency_hz, s.relative));
            }
            py::list sols;
            for (std::size_t i = 0; i < point.solutions.size(); ++i) {
              const iterative::BodySolution& s = point.solutions[i];
              py::dict d;
              d["status"] = s.status;
              d["converged"] = s.converged();
              d["stable"] = s.stable;
              d["residual"] = s.residual;
              d["equation_residual"] = residuals[i];
              d["iterations"] = s.iterations;
              d["relative"] = complex6(s.relative);
              d["absolute"] = complex6(s.absolute);
              d["axis_amplitude_m"] = array_of(s.axis_amplitude_m);
              std::vector<double> k1, k2;
              for (const ComplexStiffness& k : s.axis_stiffness) k1.push_back(k.storage), k2.push_back(k.loss);
              d["axis_storage_N_per_m"] = array_of(k1);
              d["axis_loss_N_per_m"] = array_of(k2);
              py::dict values;
              for (const BodyOutput& o : outputs) {
                const Vec6 row = o.row(sys);
                const iterative::CVec6& q = o.is_relative() ? s.relative : s.absolute;
                std::complex<double> v = 0.0;
                for (std::size_t j = 0; j < 6; ++j) v += row[j] * q[j];
                values[py::str(o.label())] = v;
              }
              d["outputs"] = values;
              sols.append(d);
            }
            py::dict d;
            d["frequency"] = point.frequency_hz;
            d["level"] = level;
            d["kind"] = kind;
            d["multiple"] = point.multiple;
            d["solutions"] = sols;
            return d;
          },
          py::arg("frequency"), py::arg("level"), py::arg("kind"), py::arg("base_direction"), py::arg("outputs"));

  py::class_<PyBodyRandom, std::shared_ptr<PyBodyRandom>>(
      m, "BodyRandomResult", "The random response of a rigid body to a base-acceleration PSD (as wri random BODY.json)")
      .def_property_readonly("ok", [](const PyBodyRandom& r) { return r.r.ok(); })
      .def_property_readonly("status", [](const PyBodyRandom& r) { return r.r.status; })
      .def_property_readonly("message", [](const PyBodyRandom& r) { return r.r.message; })
      .def_property_readonly("input_grms", [](const PyBodyRandom& r) { return r.r.input_grms; })
      .def_property_readonly("psd", [](const PyBodyRandom& r) { return r.psd; })
      .def_property_readonly(
          "base_direction",
          [](const PyBodyRandom& r) { return std::vector<double>(r.direction.begin(), r.direction.end()); })
      .def_property_readonly("solution",
                             [](const PyBodyRandom& r) -> py::object {
                               if (!r.r.ok()) return py::none();
                               return body_solution_dict(r.r.solution);
                             })
      .def_property_readonly("solutions",
                             [](const PyBodyRandom& r) {
                               py::list l;
                               for (const auto& s : r.r.solutions) l.append(body_solution_dict(s));
                               return l;
                             })
      .def_property_readonly("frequency_hz", [](const PyBodyRandom& r) { return array_of(r.r.frequency_hz); })
      .def_property_readonly("input_g2_per_Hz", [](const PyBodyRandom& r) { return array_of(r.r.input_g2_per_Hz); })
      .def_property_readonly("outputs",
                             [](const PyBodyRandom& r) {
                               std::vector<std::string> v;
                               for (const auto& o : r.r.solution.outputs) v.push_back(o.label);
                               return v;
                             })
      .def_property_readonly("output_psd",
                             [](const PyBodyRandom& r) {
                               py::dict d;
                               for (std::size_t q = 0; q < r.r.output_psd.size() && q < r.r.solution.outputs.size();
                                    ++q)
                                 d[py::str(r.r.solution.outputs[q].label)] = array_of(r.r.output_psd[q]);
                               return d;
                             })
      .def_property_readonly("output_psd_units",
                             [](const PyBodyRandom& r) {
                               py::dict d;
                               for (std::size_t q = 0;
                                    q < r.r.output_psd_units.size() && q < r.r.solution.outputs.size(); ++q)
                                 d[py::str(r.r.solution.outputs[q].label)] = r.r.output_psd_units[q];
                               return d;
                             })
      .def_property_readonly("evaluations", [](const PyBodyRandom& r) { return r.r.evaluations; })
      .def(
          "summary_json",
          [](const PyBodyRandom& r, std::optional<std::string> source) -> py::object {
            if (!r.r.ok()) return py::none();
            return py::str(
                random::body_random_summary_json(source ? *source : r.body->source, r.psd, r.direction, r.r));
          },
          py::arg("source") = py::none(),
          "summary.json of wri random (None without a solution); `source` is what it names as the system "
          "(default: the file or name the body came from)")
      .def("psd_csv",
           [](const PyBodyRandom& r) -> py::object {
             if (!r.r.ok()) return py::none();
             return py::str(random::body_psd_csv(r.r));
           })
      .def("__repr__", [](const PyBodyRandom& r) {
        return r.r.ok() ? fmt::format("wri.BodyRandomResult({}: input {:.4g} Grms, CG along the base {:.4g} Grms)",
                                      random::to_string(r.r.status), r.r.input_grms, r.r.solution.response_grms)
                        : fmt::format("wri.BodyRandomResult({}: {})", random::to_string(r.r.status), r.r.message);
      });

  m.def(
      "_random_body",
      [](const std::shared_ptr<PyBody>& b, const random::Psd& psd, const std::vector<double>& base_direction,
         const std::optional<std::vector<std::string>>& outputs, py::object progress_fn, double progress_interval) {
        PyProgress progress(std::move(progress_fn), progress_interval);
        random::BodyLinearisationOptions opt;
        opt.base_direction = unit_direction(direction_arg(base_direction), "base_direction");
        opt.outputs = outputs_of(outputs, b->system);
        auto out = std::make_shared<PyBodyRandom>();
        out->body = b, out->psd = psd, out->direction = opt.base_direction;
        int of = opt.max_iterations;
        run_with_progress(progress, [&](const study::ProgressFn& p) {
          if (p)
            opt.progress = [&](int it, int max) {
              of = max;
              try {
                p(static_cast<std::size_t>(it), static_cast<std::size_t>(max));
              } catch (const PyProgress::Stopped&) {
                return false;
              }
              return true;
            };
          out->r = random::solve_linearised_body(b->system, psd, opt);
        });
        if (out->r.status != random::LinearisationStatus::Stopped) progress.finish(static_cast<std::size_t>(of));
        return out;
      },
      py::arg("body"), py::arg("psd"), py::arg("base_direction"), py::arg("outputs"), py::arg("progress"),
      py::arg("progress_interval"));
}

}  // namespace wri::python
