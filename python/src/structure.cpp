// A flexible structure on isolators from Python (docs/structure.md): the system file (or a dict),
// its Craig-Bampton reduction at the attachment DOFs, the modes of the reduced system on its
// isolators at the stuck or slipping stiffness, as `wri modes STRUCTURE.json` computes them, and
// the linear steady-state response (structure/linear.hpp) in the reduced coordinates or on the full
// model, and the nonlinear sweeps `wri sweep STRUCTURE.json` runs (study/sweep_structure.hpp: the
// iterative method or harmonic balance on the reduction, the same rows, CSV and summary). Bad input
// raises ValueError with the message of the command line; the GIL is released in the reduction and
// the solves.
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
#include "wri/core/input_error.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/sweep_structure.hpp"

namespace wri::python {
namespace {

std::shared_ptr<PyStructure> structure_of(structure::StructureSystemFile f, const std::string& source) {
  auto out = std::make_shared<PyStructure>();
  out->reduced = structure::reduce(f.system);
  out->file = std::move(f);
  out->source = source;
  return out;
}

/// The modes of a structure system and the reduction they were computed on.
struct PyStructureModes {
  structure::SystemModes set;
  std::vector<std::string> output_names;
  std::string source, state;
  std::vector<std::string> warnings;
  std::size_t dofs = 0, boundary = 0, residual_vectors = 0;
  std::vector<double> fixed_interface_omega2;
  double cutoff_hz = 0.0;
};

StiffnessState state_of(const std::string& state) {
  if (state == "stuck") return StiffnessState::Stuck;
  if (state == "slipping") return StiffnessState::Slipping;
  throw std::invalid_argument(fmt::format("state: '{}' is not stuck or slipping", state));
}

/// What `wri modes` does with a structure file: reduce, then the system's modes in `state`.
PyStructureModes structure_modes(const PyStructure& p, const std::string& state) {
  const structure::StructureSystemFile& f = p.file;
  const structure::CraigBampton& cb = p.reduced;
  PyStructureModes out;
  out.source = p.source, out.state = state, out.warnings = f.warnings;
  try {
    out.set = structure::system_modes(f.system, cb, state_of(state));
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: in the {} state: {}", p.source, state, e.what()));
  }
  for (const structure::NamedDof& d : f.system.outputs) out.output_names.push_back(d.name);
  out.dofs = f.system.dof_count();
  out.boundary = cb.boundary_count();
  out.residual_vectors = cb.residual_omega2.size();
  out.fixed_interface_omega2 = cb.modal_omega2;
  out.cutoff_hz = cb.cutoff_hz;
  return out;
}

py::array_t<std::complex<double>> complex_matrix(const std::vector<std::vector<std::complex<double>>>& rows,
                                                 std::size_t cols) {
  py::array_t<std::complex<double>> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(cols)});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < cols; ++j) v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = rows[i][j];
  return a;
}

}  // namespace

void register_structure(py::module_& m) {
  py::class_<PyStructureModes>(m, "StructureModes",
                               "Modes of a flexible structure on isolators (`wri modes STRUCTURE.json`): one row per "
                               "mode of the reduced system, ascending")
      .def_property_readonly("frequency",
                             [](const PyStructureModes& p) {
                               std::vector<double> f;
                               for (const auto& x : p.set.modes) f.push_back(x.frequency_hz);
                               return array_of(f);
                             })
      .def_property_readonly("omega2",
                             [](const PyStructureModes& p) {
                               std::vector<double> f;
                               for (const auto& x : p.set.modes) f.push_back(x.omega2);
                               return array_of(f);
                             })
      .def_property_readonly("mass_fraction",
                             [](const PyStructureModes& p) {
                               py::array_t<double> a({static_cast<py::ssize_t>(p.set.modes.size()), py::ssize_t{3}});
                               auto v = a.mutable_unchecked<2>();
                               for (std::size_t i = 0; i < p.set.modes.size(); ++i)
                                 for (std::size_t j = 0; j < 3; ++j)
                                   v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) =
                                       p.set.modes[i].mass_fraction[j];
                               return a;
                             })
      .def_property_readonly(
          "output_shapes",
          [](const PyStructureModes& p) {
            const std::size_t n = p.output_names.size();
            py::array_t<double> a({static_cast<py::ssize_t>(p.set.modes.size()), static_cast<py::ssize_t>(n)});
            auto v = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < p.set.modes.size(); ++i)
              for (std::size_t j = 0; j < n; ++j)
                v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = p.set.modes[i].output_shape[j];
            return a;
          })
      .def_readonly("outputs", &PyStructureModes::output_names)
      .def_property_readonly("axis_stiffness", [](const PyStructureModes& p) { return array_of(p.set.axis_stiffness); })
      .def_property_readonly("reduction",
                             [](const PyStructureModes& p) {
                               py::dict d;
                               d["dofs"] = p.dofs;
                               d["reduced_size"] = p.set.reduced_size;
                               d["boundary_dofs"] = p.boundary;
                               d["fixed_interface_modes"] = p.set.fixed_interface_modes;
                               std::vector<double> hz;
                               for (double w2 : p.fixed_interface_omega2)
                                 hz.push_back(std::sqrt(std::max(w2, 0.0)) / (2.0 * M_PI));
                               d["fixed_interface_hz"] = array_of(hz);
                               d["residual_vectors"] = p.residual_vectors;
                               d["cutoff_hz"] = p.cutoff_hz;
                               return d;
                             })
      .def_readonly("source", &PyStructureModes::source)
      .def_readonly("state", &PyStructureModes::state)
      .def_readonly("warnings", &PyStructureModes::warnings)
      .def("__len__", [](const PyStructureModes& p) { return p.set.modes.size(); })
      .def("__repr__", [](const PyStructureModes& p) {
        std::string f;
        for (std::size_t i = 0; i < p.set.modes.size() && i < 8; ++i)
          f += (f.empty() ? "" : ", ") + fmt::format("{:.4g}", p.set.modes[i].frequency_hz);
        if (p.set.modes.size() > 8) f += ", ...";
        return fmt::format("wri.StructureModes({}, {}: {} modes of {} reduced coordinates: {} Hz)", p.source, p.state,
                           p.set.modes.size(), p.set.reduced_size, f);
      });

  py::class_<PyStructure, std::shared_ptr<PyStructure>>(
      m, "Structure", "A flexible structure on isolators (docs/structure.md) and its Craig-Bampton reduction")
      .def_property_readonly("name", [](const PyStructure& p) { return p.file.system.name; })
      .def_readonly("source", &PyStructure::source)
      .def_property_readonly("warnings", [](const PyStructure& p) { return p.file.warnings; })
      .def_property_readonly("dofs", [](const PyStructure& p) { return p.file.system.dof_count(); })
      .def_property_readonly("mounts",
                             [](const PyStructure& p) {
                               std::vector<std::string> v;
                               for (const auto& x : p.file.system.mounts) v.push_back(x.name);
                               return v;
                             })
      .def_property_readonly("outputs",
                             [](const PyStructure& p) {
                               std::vector<std::string> v;
                               for (const auto& x : p.file.system.outputs) v.push_back(x.name);
                               return v;
                             })
      .def_property_readonly("output_dofs",
                             [](const PyStructure& p) {
                               std::vector<std::size_t> v;
                               for (const auto& x : p.file.system.outputs) v.push_back(x.dof);
                               return v;
                             })
      .def_property_readonly("attachment_dofs", [](const PyStructure& p) { return p.file.system.attachment_dofs(); })
      .def_property_readonly("axis_count", [](const PyStructure& p) { return p.file.system.axis_count(); })
      .def(
          "axis_stiffness",
          [](const PyStructure& p, const std::string& state) {
            return array_of(p.file.system.axis_stiffness(state_of(state)));
          },
          py::arg("state") = "stuck", "Every mount axis's stiffness in the stuck or slipping state, mount-major [N/m]")
      .def_property_readonly("structural_loss_N_per_m",
                             [](const PyStructure& p) {
                               std::vector<double> v;
                               for (const auto& x : p.file.system.mounts)
                                 v.insert(v.end(), x.structural_loss_N_per_m.begin(), x.structural_loss_N_per_m.end());
                               return array_of(v);
                             })
      .def("__repr__", [](const PyStructure& p) {
        const std::string& name = p.file.system.name;
        return fmt::format("wri.Structure({}{} DOFs on {} mounts, reduced to {}, from {})",
                           name.empty() ? "" : "'" + name + "': ", p.file.system.dof_count(),
                           p.file.system.mounts.size(), p.reduced.size(), p.source);
      });

  m.def(
      "_structure_load",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return structure_of(structure::read_structure_system(path), path);
      },
      py::arg("path"));
  m.def(
      "_structure_from_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir) {
        py::gil_scoped_release release;
        return structure_of(structure::structure_system_from_json(nlohmann::json::parse(text), name, base_dir), name);
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"));
  m.def(
      "_structure_modes",
      [](const PyStructure& p, const std::string& state) {
        state_of(state);
        py::gil_scoped_release release;
        return structure_modes(p, state);
      },
      py::arg("structure"), py::arg("state"));
  m.def(
      "_structure_response",
      [](const PyStructure& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& freq,
         const py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>& axis_k,
         const std::string& base_input, double base_amplitude, const std::vector<double>& base_direction,
         const std::vector<std::pair<long long, double>>& loads, bool full) {
        const structure::StructureSystem& sys = p.file.system;
        const std::vector<double> f = to_vector(freq, "freq");
        for (std::size_t i = 0; i < f.size(); ++i)
          if (!(std::isfinite(f[i]) && f[i] > 0.0))
            throw std::invalid_argument(
                fmt::format("freq: frequencies must be finite and > 0 Hz (got {} at index {})", f[i], i));
        if (axis_k.ndim() != 1 || static_cast<std::size_t>(axis_k.size()) != sys.axis_count())
          throw std::invalid_argument(fmt::format("axis_stiffness: {} values given for the {} mount axes (mount-major)",
                                                  axis_k.size(), sys.axis_count()));
        std::vector<ComplexStiffness> k(sys.axis_count());
        for (std::size_t e = 0; e < k.size(); ++e) {
          const std::complex<double> v = axis_k.data()[e];
          if (!(std::isfinite(v.real()) && std::isfinite(v.imag())))
            throw std::invalid_argument(fmt::format("axis_stiffness: value {} is not finite", e));
          k[e] = {v.real(), v.imag()};
        }
        structure::StructureExcitation x;
        if (base_input == "displacement")
          x.base_input = BaseInput::Displacement;
        else if (base_input == "acceleration")
          x.base_input = BaseInput::Acceleration;
        else
          throw std::invalid_argument(fmt::format("base_input: '{}' is not displacement or acceleration", base_input));
        if (!std::isfinite(base_amplitude))
          throw std::invalid_argument(fmt::format("base_amplitude: {} is not a finite number", base_amplitude));
        x.base_amplitude = base_amplitude;
        if (base_amplitude != 0.0) x.base_direction = direction_arg(base_direction);
        for (const auto& [dof, force] : loads) {
          if (dof < 0 || static_cast<std::size_t>(dof) >= sys.dof_count())
            throw std::invalid_argument(
                fmt::format("loads: DOF {} is outside the structure's {} DOFs (0-based rows 0 "
                            ".. {})",
                            dof, sys.dof_count(), sys.dof_count() - 1));
          if (!std::isfinite(force))
            throw std::invalid_argument(fmt::format("loads: the force at DOF {} is not finite", dof));
          x.loads.push_back({static_cast<std::size_t>(dof), force});
        }
        std::vector<std::vector<std::complex<double>>> outputs, attachments;
        {
          py::gil_scoped_release release;
          for (double fi : f) {
            const double omega = 2.0 * M_PI * fi;
            structure::StructureResponse r;
            try {
              r = full ? structure::full_response(sys, k, omega, x)
                       : structure::reduced_response(sys, p.reduced, k, omega, x);
            } catch (const std::invalid_argument& e) {
              throw InputError(fmt::format("{}: at {:g} Hz: {}", p.source, fi, e.what()));
            }
            outputs.push_back(std::move(r.outputs));
            attachments.push_back(std::move(r.attachments));
          }
        }
        py::dict d;
        d["frequency"] = array_of(f);
        d["outputs"] = complex_matrix(outputs, sys.outputs.size());
        d["attachments"] = complex_matrix(attachments, sys.attachment_dofs().size());
        return d;
      },
      py::arg("structure"), py::arg("freq"), py::arg("axis_stiffness"), py::arg("base_input"),
      py::arg("base_amplitude"), py::arg("base_direction"), py::arg("loads"), py::arg("full"));

  m.def(
      "_sweep_structure",
      [](const PyStructure& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& levels_in,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& freq_in, const std::string& kind,
         const std::string& solver, const std::optional<std::vector<std::string>>& outputs,
         const std::vector<double>& base_direction, const std::string& definition, std::optional<int> harmonics,
         std::optional<int> samples, std::optional<std::string> direction, std::optional<double> residual_tolerance,
         std::optional<int> max_iterations, bool keep_csv, py::object progress_fn, double progress_interval) {
        // The checks of `wri sweep STRUCTURE.json`, in its order, naming the arguments.
        PyProgress progress(std::move(progress_fn), progress_interval);
        const Vec3 dir = direction_arg(base_direction);
        if (solver == "ruzicka" || solver == "all")
          throw std::invalid_argument(fmt::format(
              "solver: '{}' on a flexible structure: {}; use solver='iterative' (the default) or 'hbm'", solver,
              solver == "ruzicka" ? "Ruzicka's closed form is for one mass on one isolator axis"
                                  : "the solvers run one at a time on a structure"));
        if (solver != "iterative" && solver != "hbm")
          throw std::invalid_argument(
              fmt::format("solver: '{}' on a flexible structure: use solver='iterative' or 'hbm'", solver));
        const bool hbm = solver == "hbm";
        study::StructureSweepSettings s;
        s.base_direction = dir;
        s.hbm = hbm_settings_arg(solver, harmonics, samples, direction);
        if (hbm) {
          s.solver = study::StructureSolverKind::Hbm;
          const char* iterative_only = definition != "auto" ? "definition"
                                       : residual_tolerance ? "residual_tolerance"
                                       : max_iterations     ? "max_iterations"
                                                            : nullptr;
          if (iterative_only)
            throw std::invalid_argument(
                fmt::format("{0}: steers the iterative method on a structure; harmonic balance integrates the "
                            "isolators' force laws over the period with its own Newton settings: drop {0} or use "
                            "solver='iterative'",
                            iterative_only));
        }
        const study::ExcitationKind k = parse_kind(kind);
        if (k == study::ExcitationKind::Force)
          throw std::invalid_argument(
              "kind: a force on a flexible structure needs the DOF it acts at, which kind='force' does not name; use "
              "base_displacement or base_acceleration");
        const structure::StructureSystem& system = p.file.system;
        if (outputs)
          for (const std::string& label : *outputs) {
            try {
              (void)study::parse_structure_output(label, system);
            } catch (const std::invalid_argument& e) {
              throw std::invalid_argument(fmt::format("outputs: {}", e.what()));
            }
            s.outputs.push_back(label);
          }
        s.definition = parse_definition_arg(definition);
        if (residual_tolerance) s.options.tolerance = *residual_tolerance;
        if (max_iterations) s.options.max_iterations = *max_iterations;
        const std::vector<double> levels = to_vector(levels_in, "levels"), grid = to_vector(freq_in, "freq");
        check_levels(levels);
        check_grid(grid);
        const study::ExcitationSpec spec{k, levels};
        study::RowCollector sink;
        study::SweepResult res;
        std::atomic<std::size_t> total{levels.size() * grid.size()};
        run_with_progress(progress, [&](const study::ProgressFn& fn) {
          study::StructureCarrier carrier;
          try {
            carrier = study::reduced_carrier(system, p.reduced);
          } catch (const std::invalid_argument& e) {
            throw InputError(fmt::format("{}: {}", p.source, e.what()));
          }
          study::ProgressFn counted;
          if (fn)
            counted = [&](std::size_t done, std::size_t of) {
              total = of;
              fn(done, of);
            };
          res = study::sweep_structure(system, carrier, spec, grid, s, sink, counted);
        });
        progress.finish(total);
        return many_output_sweep_dict(sink.rows, res, hbm, keep_csv);
      },
      py::arg("structure"), py::arg("levels"), py::arg("freq"), py::arg("kind"), py::arg("solver"), py::arg("outputs"),
      py::arg("base_direction"), py::arg("definition"), py::arg("harmonics"), py::arg("samples"), py::arg("direction"),
      py::arg("residual_tolerance"), py::arg("max_iterations"), py::arg("csv"), py::arg("progress"),
      py::arg("progress_interval"));
}

}  // namespace wri::python
