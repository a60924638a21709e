// A flexible structure on isolators from Python (docs/structure.md): the system file (or a dict),
// its Craig-Bampton reduction at the attachment DOFs and the modes of the reduced system on its
// isolators at the stuck or slipping stiffness, as `wri modes STRUCTURE.json` computes them. Bad
// input raises ValueError with the message of `wri modes`; the GIL is released in the reduction.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "wri/core/input_error.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"

namespace wri::python {
namespace {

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
PyStructureModes structure_modes(const structure::StructureSystemFile& f, const std::string& source,
                                 const std::string& state) {
  PyStructureModes out;
  out.source = source, out.state = state, out.warnings = f.warnings;
  const structure::CraigBampton cb = structure::reduce(f.system);
  try {
    out.set = structure::system_modes(f.system, cb, state_of(state));
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: in the {} state: {}", source, state, e.what()));
  }
  for (const structure::NamedDof& d : f.system.outputs) out.output_names.push_back(d.name);
  out.dofs = f.system.dof_count();
  out.boundary = cb.boundary_count();
  out.residual_vectors = cb.residual_omega2.size();
  out.fixed_interface_omega2 = cb.modal_omega2;
  out.cutoff_hz = cb.cutoff_hz;
  return out;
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

  m.def(
      "_structure_modes_file",
      [](const std::string& path, const std::string& state) {
        state_of(state);
        py::gil_scoped_release release;
        return structure_modes(structure::read_structure_system(path), path, state);
      },
      py::arg("path"), py::arg("state"));
  m.def(
      "_structure_modes_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir, const std::string& state) {
        state_of(state);
        py::gil_scoped_release release;
        return structure_modes(structure::structure_system_from_json(nlohmann::json::parse(text), name, base_dir), name,
                               state);
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("state"));
}

}  // namespace wri::python
