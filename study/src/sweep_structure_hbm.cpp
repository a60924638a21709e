// The harmonic-balance sweep of a flexible structure on isolators (wri/study/sweep_structure.hpp
// sweep_structure_hbm): hbm::CarrierHarmonicBalance on the structure's carrier, curves crossed at
// the grid as the rigid body's (sweep_body.cpp), one row per (level, frequency, solution, output).
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "multi_output.hpp"
#include "wri/hbm/carrier.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/study/sweep_structure.hpp"

namespace wri::study {

/// The outputs of the settings, SettingError("output") for an unknown label (sweep_structure.cpp).
std::vector<StructureOutput> structure_outputs_of(const structure::StructureSystem& system,
                                                  const StructureSweepSettings& s);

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

}  // namespace

SweepResult sweep_structure_hbm(const structure::StructureSystem& system, const StructureCarrier& carrier,
                                const ExcitationSpec& spec, const std::vector<double>& grid,
                                const StructureSweepSettings& settings, RowSink& sink, const ProgressFn& progress_fn) {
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
  const HbmSettings& hs = settings.hbm;
  check_hbm_settings(hs);
  if (hs.odd_only)
    throw SettingError("odd_only",
                       "a structure's steady state need not be odd-symmetric (its mount axes couple through the "
                       "structure); harmonic balance keeps every harmonic");
  if (!hs.up && !hs.down) throw SettingError("direction", "give at least one continuation direction");
  if (grid.empty()) throw SettingError("freq", "the frequency grid is empty");
  if (carrier.output_rows.size() != system.outputs.size())
    throw std::invalid_argument("the carrier was not built from this structure (its outputs differ)");
  hbm::Options ho;
  ho.harmonics = hs.harmonics;
  ho.samples = hs.samples;
  hbm::CarrierHarmonicBalance solver(carrier.system, ho);
  const int H = solver.harmonics();
  const double f_lo = std::min(grid.front(), grid.back()), f_hi = std::max(grid.front(), grid.back());

  SweepResult out;
  out.subtitle = fmt::format(
      "harmonic balance on the structure ({} coordinates{}), H = {}, N = {}, continuation {}", carrier.system.size,
      carrier.reduction ? fmt::format(": Craig-Bampton below {:g} Hz", carrier.reduction->cutoff_hz) : "", H,
      solver.samples(),
      hs.up && hs.down ? "both ways"
      : hs.up          ? "up"
                       : "down");
  const std::size_t levels = spec.levels.size();
  const std::size_t passes = (hs.up ? 1 : 0) + (hs.down ? 1 : 0);
  std::size_t done = 0;
  for (std::size_t l = 0; l < levels; ++l) {
    const double level = spec.levels[l];
    structure::StructureExcitation se;
    se.base_input = spec.kind == ExcitationKind::BaseAcceleration ? BaseInput::Acceleration : BaseInput::Displacement;
    se.base_amplitude = level;
    se.base_direction = d;
    const CarrierExcitation x = carrier_excitation(system, carrier, se);
    std::vector<hbm::CarrierCurve> curves;
    for (int pass = 0; pass < 2; ++pass) {
      if ((pass == 0 && !hs.up) || (pass == 1 && !hs.down)) continue;
      // the rows' verdicts are the grid solutions' own (below); the curve's points need none (a
      // Floquet march per curve point would double the sweep's cost)
      hbm::ContinuationOptions co;
      co.stability = false;
      curves.push_back(pass == 0 ? hbm::continue_in_frequency(solver, x, f_lo, f_hi, co)
                                 : hbm::continue_in_frequency(solver, x, f_hi, f_lo, co));
      ++done;
      if (progress_fn) progress_fn(done, levels * passes);
    }
    std::vector<OutputTrack> track(outputs.size());
    std::vector<char> unreached(grid.size(), 0), unconverged(grid.size(), 0), unknown(grid.size(), 0);
    std::size_t solved = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const double f = grid[i];
      const double omega = 2.0 * kPi * f;
      bool any_crossing = false;
      const std::vector<hbm::CarrierPoint> found =
          multi_output::crossings<hbm::CarrierPoint>(curves, f, any_crossing, [&](const std::vector<double>& guess) {
            hbm::CarrierPoint p = solver.solve(x, f, guess);
            if (p.converged()) solver.stability(p);
            return p;
          });
      std::vector<SweepRow> rows;
      const cd ref = reference(spec.kind, level, omega);
      if (!any_crossing) {
        unreached[i] = 1;
        for (const StructureOutput& o : outputs) {
          SweepRow r = body_row(spec.kind, level, f, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false, "not_reached");
          r.solver = "hbm";
          r.harmonics = H;
          r.output = o.label();
          r.translation_output = o.kind == StructureOutput::Kind::Dof;
          rows.push_back(std::move(r));
        }
      }
      bool any = false;
      for (std::size_t b = 0; b < found.size(); ++b) {
        const hbm::CarrierPoint& p = found[b];
        const bool ok = p.converged();
        any = any || ok;
        std::string status(hbm::to_string(p.status));
        if (ok && p.stability == hbm::Stability::Unknown) {
          status += ";stability_unknown";
          unknown[i] = 1;
        }
        if (ok && p.stability == hbm::Stability::Unstable) status += ";unstable";
        for (const StructureOutput& o : outputs) {
          const bool dof = o.kind == StructureOutput::Kind::Dof;
          std::vector<double> series;
          if (ok)
            series = dof ? p.series(carrier.output_rows[o.index])
                         : solver.axis_deflection(p, 3 * o.index + static_cast<std::size_t>(o.component));
          const cd v = ok ? cd(series[1], -series[2]) : cd(kNaN, kNaN);
          const cd ratio = v / ref;
          SweepRow r = body_row(spec.kind, level, f, static_cast<int>(b), ok ? std::abs(v) : kNaN,
                                ok ? std::abs(ratio) : kNaN, ok ? std::arg(ratio) * 180.0 / kPi : kNaN, kNaN, kNaN, ok,
                                p.iterations, ok && p.stability == hbm::Stability::Stable, status);
          r.solver = "hbm";
          r.harmonics = H;
          r.output = o.label();
          r.translation_output = dof;
          if (ok && dof) {
            // the absolute motion's own acceleration: no base term
            const double peak = multi_output::peak_acceleration(series, H, omega, 0.0);
            r.peak_accel_ratio = peak / (omega * omega * std::abs(ref));
          }
          rows.push_back(std::move(r));
        }
      }
      if (!found.empty() && !any) unconverged[i] = 1;
      if (any) ++solved;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const SweepRow& r = rows[k];
        OutputTrack& t = track[k % outputs.size()];
        // converged rows not known to be unstable
        const bool usable = r.converged && r.status.find(";unstable") == std::string::npos;
        if (usable && (!t.peak_value || r.transmissibility > *t.peak_value)) {
          t.peak_value = r.transmissibility;
          t.peak_hz = r.frequency_hz;
          t.peak_amplitude = r.z_amplitude_m;
          t.peak_i = i;
        }
        if (r.converged && r.transmissibility >= 1.0) t.last_hit = static_cast<long>(i);
        if (r.converged) ++out.converged;
      }
      for (SweepRow& r : rows) sink.add(std::move(r), i);
    }
    out.points += grid.size();
    std::vector<char> solved_at(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) solved_at[i] = !unreached[i] && !unconverged[i];
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (outputs[k].kind != StructureOutput::Kind::Dof) continue;  // the summary speaks of the motion
      LevelReport rep = output_report("hbm structure, output " + outputs[k].label(), spec.kind, level, grid, solved,
                                      track[k], solved_at);
      if (std::any_of(unreached.begin(), unreached.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("no curve reached " + band_list(bands(grid, unreached)));
      if (std::any_of(unconverged.begin(), unconverged.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("NOT converged at " + band_list(bands(grid, unconverged)));
      if (std::any_of(unknown.begin(), unknown.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("stability not known (a law on the generic AFT path has no Floquet map) at " +
                            band_list(bands(grid, unknown)));
      out.reports.push_back(std::move(rep));
    }
  }
  return out;
}

}  // namespace wri::study
