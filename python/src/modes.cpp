// wri.modes and wri.mac: the linear modes of `wri modes` (wri/modal/modes.hpp, docs/multibody.md
// §Modes) of a rigid body on many isolators, from its file or a dict, or of a single-axis system;
// frequencies, shapes, mass fractions and energy shares as NumPy arrays, and the MAC of two mode
// sets. Bad input raises ValueError with the message `wri modes` prints.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "bindings.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/modal/modes.hpp"

namespace py = pybind11;
using namespace wri;

namespace {

/// A mode set and what it was computed from.
struct PyModes {
  modal::ModeSet set;
  std::string source, state;
  std::vector<std::string> warnings;  ///< what the rigid-body reader noticed but accepted
};

StiffnessState parse_state(const std::string& state) {
  if (state == "stuck") return StiffnessState::Stuck;
  if (state == "slipping") return StiffnessState::Slipping;
  throw std::invalid_argument(fmt::format("state: '{}' is not stuck or slipping", state));
}

/// The modes of a rigid body, with the message of `wri modes` when K leaves the body free.
PyModes body_modes(const io::BodySystemFile& f, const std::string& source, const std::string& state) {
  PyModes out{{}, source, state, f.warnings};
  try {
    out.set = modal::modes(f.system, parse_state(state));
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: in the {} state: {}", source, state, e.what()));
  }
  return out;
}

PyModes axis_modes(const System& s, const std::string& source, const std::string& state) {
  PyModes out{{}, source, state, {}};
  try {
    out.set = modal::modes(s, parse_state(state));
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: {}", source, e.what()));
  }
  return out;
}

/// Rows of one Vec6 field of every mode as an (n, 6) array.
template <class Get>
py::array_t<double> matrix(const modal::ModeSet& s, Get get) {
  py::array_t<double> a({static_cast<py::ssize_t>(s.modes.size()), py::ssize_t{6}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < s.modes.size(); ++i) {
    const Vec6& v = get(s.modes[i]);
    for (std::size_t j = 0; j < 6; ++j) m(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = v[j];
  }
  return a;
}

/// Shapes from an (n, 6) array.
std::vector<Vec6> shapes_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 6)
    throw std::invalid_argument(
        fmt::format("{}: expected mode shapes as an (n, 6) array (x, y, z, rx, ry, rz per row) or a Modes", what));
  std::vector<Vec6> v(static_cast<std::size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < 6; ++j) v[i][j] = r(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j));
  return v;
}

std::vector<Vec6> shapes_of(const py::handle& h, const char* what) {
  if (py::isinstance<PyModes>(h)) {
    std::vector<Vec6> v;
    for (const modal::Mode& m : h.cast<const PyModes&>().set.modes) v.push_back(m.shape);
    return v;
  }
  return shapes_of(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h), what);
}

}  // namespace

namespace wri::python {

void register_modes(py::module_& m) {
  py::class_<PyModes>(m, "Modes",
                      "Linear modes of `wri modes` (ascending frequency): arrays with one row per mode; the "
                      "columns of shapes, mass_fraction and energy_share are x, y, z, rx, ry, rz (DOFS)")
      .def_property_readonly("frequency",
                             [](const PyModes& p) {
                               std::vector<double> f;
                               for (const auto& x : p.set.modes) f.push_back(x.frequency_hz);
                               return array_of(f);
                             })
      .def_property_readonly("omega2",
                             [](const PyModes& p) {
                               std::vector<double> f;
                               for (const auto& x : p.set.modes) f.push_back(x.omega2);
                               return array_of(f);
                             })
      .def_property_readonly(
          "shapes",
          [](const PyModes& p) { return matrix(p.set, [](const modal::Mode& x) -> const Vec6& { return x.shape; }); })
      .def_property_readonly("mass_fraction",
                             [](const PyModes& p) {
                               return matrix(p.set,
                                             [](const modal::Mode& x) -> const Vec6& { return x.mass_fraction; });
                             })
      .def_property_readonly("energy_share",
                             [](const PyModes& p) {
                               return matrix(p.set, [](const modal::Mode& x) -> const Vec6& { return x.energy_share; });
                             })
      .def_property_readonly("dominant",
                             [](const PyModes& p) {
                               std::vector<std::string> d;
                               for (const auto& x : p.set.modes)
                                 d.push_back(kBodyDofNames[static_cast<std::size_t>(x.dominant)]);
                               return d;
                             })
      .def_property_readonly("axis_stiffness", [](const PyModes& p) { return array_of(p.set.axis_stiffness); })
      .def_readonly("source", &PyModes::source)
      .def_readonly("state", &PyModes::state)
      .def_readonly("warnings", &PyModes::warnings)
      .def("__len__", [](const PyModes& p) { return p.set.modes.size(); })
      .def("__repr__", [](const PyModes& p) {
        std::string f;
        for (const auto& x : p.set.modes) f += (f.empty() ? "" : ", ") + fmt::format("{:.4g}", x.frequency_hz);
        return fmt::format("wri.Modes({}, {}: {} Hz)", p.source, p.state, f);
      });

  m.def(
      "_modes_file",
      [](const std::string& path, const std::string& state) {
        parse_state(state);
        py::gil_scoped_release release;
        if (io::system_file_kind(path) == io::SystemFileKind::RigidBody)
          return body_modes(io::read_body_system(path), path, state);
        return axis_modes(io::read_solver_system(path), path, state);
      },
      py::arg("path"), py::arg("state"));
  m.def(
      "_modes_body_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir, const std::string& state) {
        parse_state(state);
        py::gil_scoped_release release;
        return body_modes(io::body_system_from_json(nlohmann::json::parse(text), name, base_dir), name, state);
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("state"));
  m.def(
      "_modes_body",
      [](const PyBody& b, const std::string& state) {
        const StiffnessState st = parse_state(state);
        py::gil_scoped_release release;
        PyModes out{{}, b.source, state, b.warnings};
        try {
          out.set = modal::modes(b.system, st);
        } catch (const std::invalid_argument& e) {
          throw InputError(fmt::format("{}: in the {} state: {}", b.source, state, e.what()));
        }
        return out;
      },
      py::arg("body"), py::arg("state"));
  m.def(
      "_modes_system",
      [](const PySystem& ps, const std::string& state) { return axis_modes(ps.system, ps.source, state); },
      py::arg("system"), py::arg("state"));
  m.def(
      "mac",
      [](const py::object& a, const py::object& b) {
        const std::vector<Vec6> sa = shapes_of(a, "a"), sb = shapes_of(b, "b");
        const auto v = modal::mac(sa, sb);
        py::array_t<double> out({static_cast<py::ssize_t>(sa.size()), static_cast<py::ssize_t>(sb.size())});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < v.size(); ++i)
          for (std::size_t j = 0; j < v[i].size(); ++j)
            o(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = v[i][j];
        return out;
      },
      py::arg("a"), py::arg("b"),
      "MAC (thesis eq. 7.3) of two mode sets (Modes, or (n, 6) arrays of shapes): rows for a, columns for b");
}

}  // namespace wri::python
