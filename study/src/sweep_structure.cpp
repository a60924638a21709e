// Sweeps of a flexible structure on isolators (wri/study/sweep_structure.hpp): the Craig-Bampton
// reduction as a mounted carrier of the iterative method, continued in both directions, one row
// per (level, frequency, solution, output).
#include "wri/study/sweep_structure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "multi_output.hpp"

namespace wri::study {
namespace {

constexpr double kPi = 3.14159265358979323846;
using multi_output::band_list;
using multi_output::bands;
using multi_output::body_row;
using multi_output::cd;
using multi_output::kNaN;
using multi_output::output_report;
using multi_output::OutputTrack;
using multi_output::reference;

/// Mount axis e's row on the coordinates: axis vector u at the coordinates of its x, y, z DOFs.
void add_axes(const structure::StructureSystem& s, const std::vector<std::array<std::size_t, 3>>& slots,
              CarrierSystem& c) {
  for (std::size_t m = 0; m < s.mounts.size(); ++m) {
    const structure::StructureMount& mount = s.mounts[m];
    for (int a = 0; a < 3; ++a) {
      const auto au = static_cast<std::size_t>(a);
      CarrierAxis axis;
      axis.name = fmt::format("mount {} axis {}", mount.name, mount_axis_name(a));
      for (int p = 0; p < 3; ++p)
        if (mount.axes[au][static_cast<std::size_t>(p)] != 0.0)
          axis.row.emplace_back(slots[m][static_cast<std::size_t>(p)], mount.axes[au][static_cast<std::size_t>(p)]);
      axis.model = mount.models[au];
      axis.viscous_Ns_per_m = mount.viscous_Ns_per_m[au];
      axis.structural_loss_N_per_m = mount.structural_loss_N_per_m[au];
      c.axes.push_back(std::move(axis));
    }
  }
}

}  // namespace

std::vector<StructureOutput> structure_outputs_of(const structure::StructureSystem& system,
                                                  const StructureSweepSettings& s) {
  if (s.outputs.empty()) return default_structure_outputs(system);
  std::vector<StructureOutput> out;
  for (const std::string& label : s.outputs) {
    try {
      out.push_back(parse_structure_output(label, system));
    } catch (const std::invalid_argument& e) {
      throw SettingError("output", e.what());
    }
  }
  return out;
}

std::string StructureOutput::label() const {
  return kind == Kind::Dof ? "dof:" + name : fmt::format("mount:{}.{}", name, mount_axis_name(component));
}

StructureOutput parse_structure_output(std::string_view label, const structure::StructureSystem& system) {
  const std::string text(label);
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument(fmt::format(
        "output '{}': {} (expected dof:NAME of the file's outputs or mount:NAME.tc|shear|roll)", text, why));
  };
  StructureOutput o;
  if (text.rfind("dof:", 0) == 0) {
    o.kind = StructureOutput::Kind::Dof;
    o.name = text.substr(4);
    for (std::size_t i = 0; i < system.outputs.size(); ++i)
      if (system.outputs[i].name == o.name) {
        o.index = i;
        return o;
      }
    std::string names;
    for (const structure::NamedDof& d : system.outputs) names += (names.empty() ? "" : ", ") + d.name;
    throw bad(
        fmt::format("the system has no output named '{}' (its outputs: {})", o.name, names.empty() ? "none" : names));
  }
  if (text.rfind("mount:", 0) == 0) {
    o.kind = StructureOutput::Kind::Mount;
    const std::size_t dot = text.rfind('.');
    if (dot == std::string::npos || dot < 6 || dot + 1 == text.size()) throw bad("no axis after a '.'");
    o.name = text.substr(6, dot - 6);
    const std::string comp = text.substr(dot + 1);
    bool found = false;
    for (std::size_t i = 0; i < system.mounts.size() && !found; ++i)
      if (system.mounts[i].name == o.name) o.index = i, found = true;
    if (!found) throw bad(fmt::format("the system has no mount named '{}'", o.name));
    o.component = -1;
    for (int i = 0; i < 3; ++i)
      if (comp == mount_axis_name(i)) o.component = i;
    if (o.component < 0) throw bad("unknown axis '" + comp + "' of a mount");
    return o;
  }
  throw bad("unknown kind");
}

std::vector<StructureOutput> default_structure_outputs(const structure::StructureSystem& system) {
  std::vector<StructureOutput> out;
  for (std::size_t i = 0; i < system.outputs.size(); ++i) {
    StructureOutput o;
    o.kind = StructureOutput::Kind::Dof;
    o.name = system.outputs[i].name;
    o.index = i;
    out.push_back(o);
  }
  for (std::size_t m = 0; m < system.mounts.size(); ++m)
    for (int a = 0; a < 3; ++a) {
      StructureOutput o;
      o.kind = StructureOutput::Kind::Mount;
      o.name = system.mounts[m].name;
      o.index = m;
      o.component = a;
      out.push_back(o);
    }
  return out;
}

StructureCarrier reduced_carrier(const structure::StructureSystem& s, structure::CraigBampton cb) {
  StructureCarrier out;
  const std::size_t r = cb.size();
  CarrierSystem& c = out.system;
  c.size = r;
  c.stiffness.resize(r * r);
  c.mass.resize(r * r);
  for (std::size_t i = 0; i < r; ++i)
    for (std::size_t j = 0; j < r; ++j) {
      c.stiffness[i * r + j] = cb.stiffness(i, j);
      c.mass[i * r + j] = cb.mass(i, j);
    }
  c.loss_factor = s.loss_factor;
  std::vector<std::array<std::size_t, 3>> slots;
  for (const structure::StructureMount& m : s.mounts) {
    std::array<std::size_t, 3> b{};
    for (int p = 0; p < 3; ++p) {
      b[static_cast<std::size_t>(p)] = cb.boundary_index(m.dofs[static_cast<std::size_t>(p)]);
      if (b[static_cast<std::size_t>(p)] >= cb.boundary_count())
        throw std::invalid_argument(
            fmt::format("mount {}: DOF {} is not a boundary DOF of the reduction (reduce with the system's "
                        "attachment DOFs)",
                        m.name, m.dofs[static_cast<std::size_t>(p)]));
    }
    slots.push_back(b);
  }
  add_axes(s, slots, c);
  for (const structure::NamedDof& o : s.outputs) out.output_rows.push_back(cb.recovery_row(o.dof));
  out.reduction = std::make_shared<const structure::CraigBampton>(std::move(cb));
  return out;
}

StructureCarrier full_carrier(const structure::StructureSystem& s) {
  StructureCarrier out;
  const std::size_t n = s.dof_count();
  CarrierSystem& c = out.system;
  c.size = n;
  c.stiffness.assign(n * n, 0.0);
  c.mass.assign(n * n, 0.0);
  for (const auto& [A, dense] : {std::pair{&s.stiffness, &c.stiffness}, std::pair{&s.mass, &c.mass}})
    for (std::size_t j = 0; j < n; ++j)
      for (int q = A->col_start[j]; q < A->col_start[j + 1]; ++q)
        (*dense)[static_cast<std::size_t>(A->row[static_cast<std::size_t>(q)]) * n + j] =
            A->value[static_cast<std::size_t>(q)];
  c.loss_factor = s.loss_factor;
  std::vector<std::array<std::size_t, 3>> slots;
  for (const structure::StructureMount& m : s.mounts) slots.push_back(m.dofs);
  add_axes(s, slots, c);
  for (const structure::NamedDof& o : s.outputs) {
    std::vector<double> row(n, 0.0);
    row[o.dof] = 1.0;
    out.output_rows.push_back(std::move(row));
  }
  return out;
}

CarrierExcitation carrier_excitation(const structure::StructureSystem& s, const StructureCarrier& carrier,
                                     const structure::StructureExcitation& e) {
  CarrierExcitation x;
  x.base_input = e.base_input;
  x.base_amplitude = e.base_amplitude;
  if (e.base_amplitude != 0.0) {
    const Vec3 d = unit_direction(e.base_direction, "the base direction");
    for (const structure::StructureMount& m : s.mounts)
      for (const Vec3& u : m.axes) x.axis_base.push_back(u[0] * d[0] + u[1] * d[1] + u[2] * d[2]);
  }
  if (!e.loads.empty()) {
    x.force.assign(carrier.system.size, 0.0);
    for (const structure::DofLoad& l : e.loads) {
      if (l.dof >= s.dof_count())
        throw std::invalid_argument(fmt::format("a load at DOF {} outside the model's {} DOFs", l.dof, s.dof_count()));
      if (carrier.reduction)
        for (std::size_t c = 0; c < carrier.system.size; ++c)
          x.force[c] += carrier.reduction->transformation(l.dof, c) * l.force;
      else
        x.force[l.dof] += l.force;
    }
  }
  return x;
}

std::size_t append_structure_point_rows(const StructureCarrier& carrier, const iterative::CarrierPoint& point,
                                        ExcitationKind kind, double level, const std::vector<StructureOutput>& outputs,
                                        std::vector<SweepRow>& rows) {
  const double omega = 2.0 * kPi * point.frequency_hz;
  const cd ref = reference(kind, level, omega);
  std::size_t converged = 0;
  if (point.solutions.empty()) {
    for (const StructureOutput& o : outputs) {
      SweepRow r =
          body_row(kind, level, point.frequency_hz, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false, "no_solution");
      r.output = o.label();
      r.translation_output = o.kind == StructureOutput::Kind::Dof;
      rows.push_back(std::move(r));
    }
    return 0;
  }
  for (const iterative::CarrierSolution& s : point.solutions) {
    if (s.converged()) ++converged;
    std::string status(iterative::to_string(s.status));
    if (point.multiple) status += ";multiple_solutions";
    for (const RangeStatus rs : s.axis_range)
      if (rs != RangeStatus::Inside) {
        status += ";outside_table";
        break;
      }
    for (const StructureOutput& o : outputs) {
      const bool ok = s.converged();
      cd v = 0.0;
      double storage = kNaN, eta = kNaN;
      if (o.kind == StructureOutput::Kind::Dof) {
        const std::vector<double>& row = carrier.output_rows[o.index];
        for (std::size_t c = 0; c < row.size() && c < s.motion.size(); ++c) v += row[c] * s.motion[c];
      } else {
        const std::size_t e = 3 * o.index + static_cast<std::size_t>(o.component);
        v = e < s.deflection.size() ? s.deflection[e] : cd(kNaN, kNaN);
        if (e < s.axis_stiffness.size()) {
          storage = s.axis_stiffness[e].storage;
          eta = s.axis_stiffness[e].loss / s.axis_stiffness[e].storage;
        }
      }
      const cd ratio = v / ref;
      SweepRow r = body_row(kind, level, point.frequency_hz, s.branch, ok ? std::abs(v) : kNaN,
                            ok ? std::abs(ratio) : kNaN, ok ? std::arg(ratio) * 180.0 / kPi : kNaN, ok ? storage : kNaN,
                            ok ? eta : kNaN, ok, s.iterations, ok && s.stable, status);
      r.output = o.label();
      r.translation_output = o.kind == StructureOutput::Kind::Dof;
      rows.push_back(std::move(r));
    }
  }
  return converged;
}

SweepResult sweep_structure(const structure::StructureSystem& system, const StructureCarrier& carrier,
                            const ExcitationSpec& spec, const std::vector<double>& grid,
                            const StructureSweepSettings& settings, RowSink& sink, const ProgressFn& progress_fn) {
  if (settings.solver == StructureSolverKind::Hbm)
    return sweep_structure_hbm(system, carrier, spec, grid, settings, sink, progress_fn);
  Vec3 d;
  try {
    d = unit_direction(settings.base_direction, "the base direction");
  } catch (const std::invalid_argument& e) {
    throw SettingError("base_direction", e.what());
  }
  if (spec.kind == ExcitationKind::Force)
    throw SettingError("excitation",
                       "a force on a structure needs the DOF it acts at, which a sweep level does not name; sweep a "
                       "base displacement or acceleration (the library takes forces at DOFs: "
                       "study::carrier_excitation with structure::StructureExcitation::loads)");
  const std::vector<StructureOutput> outputs = structure_outputs_of(system, settings);
  std::string why;
  if (!settings.options.is_valid(&why)) throw SettingError("options", why);
  if (!settings.up && !settings.down) throw SettingError("direction", "give at least one continuation direction");
  if (carrier.output_rows.size() != system.outputs.size())
    throw std::invalid_argument("the carrier was not built from this structure (its outputs differ)");
  const Definition definition = settings.definition.value_or(Definition::FirstHarmonic);
  const iterative::CarrierSolver solver(carrier.system, definition, settings.options);

  SweepResult out;
  out.subtitle =
      fmt::format("iterative on the structure ({} coordinates{}), {} k(Z), continuation {}", carrier.system.size,
                  carrier.reduction ? fmt::format(": Craig-Bampton below {:g} Hz", carrier.reduction->cutoff_hz) : "",
                  to_string(definition),
                  settings.up && settings.down ? "both ways"
                  : settings.up                ? "up"
                                               : "down");
  const std::size_t levels = spec.levels.size();
  std::vector<SweepRow> rows;
  for (std::size_t l = 0; l < levels; ++l) {
    const double level = spec.levels[l];
    structure::StructureExcitation se;
    se.base_input = spec.kind == ExcitationKind::BaseAcceleration ? BaseInput::Acceleration : BaseInput::Displacement;
    se.base_amplitude = level;
    se.base_direction = d;
    const CarrierExcitation x = carrier_excitation(system, carrier, se);
    iterative::CarrierSweepOptions so;
    so.up = settings.up;
    so.down = settings.down;
    if (progress_fn) {
      const std::size_t passes = (so.up ? 1 : 0) + (so.down ? 1 : 0);
      so.progress_every = 10;
      so.progress = [&, l, passes](std::size_t done, std::size_t) {
        progress_fn(l * grid.size() + done / passes, levels * grid.size());
        return true;
      };
    }
    const iterative::CarrierSweep sw = iterative::sweep_carrier(solver, x, grid, so);
    std::vector<OutputTrack> track(outputs.size());
    std::vector<char> multi(grid.size(), 0), unconverged(grid.size(), 0), solved_at(grid.size(), 0);
    std::size_t solved = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const iterative::CarrierPoint& p = sw.points[i];
      rows.clear();
      out.converged += append_structure_point_rows(carrier, p, spec.kind, level, outputs, rows);
      multi[i] = p.multiple;
      unconverged[i] = !p.any_converged();
      solved_at[i] = p.any_converged();
      solved += p.any_converged() ? 1 : 0;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const SweepRow& r = rows[k];
        OutputTrack& t = track[k % outputs.size()];
        // only converged rows: a peak or an onset is never read from an unsolved one
        if (r.converged && r.stable && (!t.peak_value || r.transmissibility > *t.peak_value)) {
          t.peak_value = r.transmissibility;
          t.peak_hz = r.frequency_hz;
          t.peak_amplitude = r.z_amplitude_m;
          t.peak_i = i;
        }
        if (r.converged && r.transmissibility >= 1.0) t.last_hit = static_cast<long>(i);
      }
      for (SweepRow& r : rows) sink.add(std::move(r), i);
    }
    out.points += grid.size();
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (outputs[k].kind != StructureOutput::Kind::Dof) continue;  // the summary speaks of the motion
      LevelReport rep = output_report("iterative structure, output " + outputs[k].label(), spec.kind, level, grid,
                                      solved, track[k], solved_at);
      rep.amplitude_name = "|x|";
      rep.amplitude_in_dof_unit = true;
      if (std::any_of(multi.begin(), multi.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("several solutions (continuation up and down disagree: a fold) at " +
                            band_list(bands(grid, multi)));
      if (std::any_of(unconverged.begin(), unconverged.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("NOT converged at " + band_list(bands(grid, unconverged)));
      out.reports.push_back(std::move(rep));
    }
  }
  return out;
}

}  // namespace wri::study
