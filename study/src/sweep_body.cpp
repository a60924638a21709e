// Sweeps of a rigid body on many isolators (wri/study/sweep_body.hpp): the iterative method by
// continuation in both directions, one row per (level, frequency, solution, output).
#include "wri/study/sweep_body.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "wri/hbm/body.hpp"
#include "wri/iterative/body.hpp"
#include "multi_output.hpp"

namespace wri::study {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Directions and models compared for the single-axis reduction: equal to rounding.
constexpr double kSame = 1e-12;

using cd = std::complex<double>;

bool translation(const BodyOutput& o) {
  return o.kind == BodyOutput::Kind::Point || (o.kind == BodyOutput::Kind::Cg && o.component < 3);
}

std::vector<BodyOutput> outputs_of(const BodySystem& system, const BodySweepSettings& s) {
  if (s.outputs.empty()) return default_body_outputs(system);
  std::vector<BodyOutput> out;
  for (const std::string& label : s.outputs) {
    try {
      out.push_back(parse_body_output(label, system));
    } catch (const std::invalid_argument& e) {
      throw SettingError("output", e.what());
    }
  }
  return out;
}

using multi_output::band_list;
using multi_output::bands;
using multi_output::body_row;
using multi_output::output_report;
using multi_output::OutputTrack;
using multi_output::reference;

}  // namespace

std::optional<System> single_axis_equivalent(const BodySystem& system, const Vec3& direction, std::string* why) {
  auto fail = [why](const std::string& m) -> std::optional<System> {
    if (why) *why = m;
    return std::nullopt;
  };
  const Vec3 d = unit_direction(direction, "the base direction");
  if (system.mounts.empty()) return fail("the body has no mounts");
  const Mount& first = system.mounts.front();
  int first_axis = -1;
  Vec3 centroid{};
  for (std::size_t m = 0; m < system.mounts.size(); ++m) {
    const Mount& mount = system.mounts[m];
    int along = -1;
    for (int a = 0; a < 3; ++a) {
      const Vec3& e = mount.axes[static_cast<std::size_t>(a)];
      const double c = e[0] * d[0] + e[1] * d[1] + e[2] * d[2];
      if (std::abs(std::abs(c) - 1.0) <= kSame)
        along = a;
      else if (std::abs(c) > kSame)
        return fail(fmt::format("mount {} has no axis along ({:.4g}, {:.4g}, {:.4g}) (its {} axis is inclined to it)",
                                mount.name, d[0], d[1], d[2], mount_axis_name(a)));
    }
    if (along < 0) return fail(fmt::format("mount {} has no axis along the excitation", mount.name));
    const std::size_t au = static_cast<std::size_t>(along);
    if (m == 0) {
      first_axis = along;
    } else {
      const IsolatorModel &x = *mount.models[au], &y = *first.models[static_cast<std::size_t>(first_axis)];
      bool same = x.kind() == y.kind();
      const double zc = y.characteristic_displacement();
      for (double f : {0.1, 1.0, 10.0, 100.0}) {
        if (!same) break;
        const AmplitudePoint p = x.complex_stiffness(f * zc, Definition::FirstHarmonic);
        const AmplitudePoint q = y.complex_stiffness(f * zc, Definition::FirstHarmonic);
        same = std::abs(p.k.storage - q.k.storage) <= kSame * std::abs(q.k.storage) &&
               std::abs(p.k.loss - q.k.loss) <= kSame * std::abs(q.k.storage);
      }
      if (!same)
        return fail(
            fmt::format("mount {} along the excitation is not the same isolator as mount {}", mount.name, first.name));
      if (mount.viscous_Ns_per_m[au] != first.viscous_Ns_per_m[static_cast<std::size_t>(first_axis)] ||
          mount.structural_loss_N_per_m[au] != first.structural_loss_N_per_m[static_cast<std::size_t>(first_axis)])
        return fail(
            fmt::format("mount {} has other damping along the excitation than mount {}", mount.name, first.name));
    }
    for (int i = 0; i < 3; ++i) centroid[static_cast<std::size_t>(i)] += mount.at_m[static_cast<std::size_t>(i)];
  }
  const double n = static_cast<double>(system.mounts.size());
  Vec3 r{};
  for (int i = 0; i < 3; ++i) r[i] = centroid[i] / n - system.body.cg_m[i];
  const Vec3 rxd{r[1] * d[2] - r[2] * d[1], r[2] * d[0] - r[0] * d[2], r[0] * d[1] - r[1] * d[0]};
  const double off = std::sqrt(rxd[0] * rxd[0] + rxd[1] * rxd[1] + rxd[2] * rxd[2]);
  if (off > kSame * std::max(1.0, system.radius_of_gyration()))
    return fail(
        fmt::format("the mounts' centroid is {:.4g} m off the line through the CG along the excitation, so "
                    "translation couples with rotation",
                    off));
  System s;
  s.name = system.name;
  s.mass_kg = system.body.mass_kg;
  s.isolators = static_cast<int>(system.mounts.size());
  s.isolator = first.models[static_cast<std::size_t>(first_axis)];
  s.viscous_Ns_per_m = n * first.viscous_Ns_per_m[static_cast<std::size_t>(first_axis)];
  s.structural_loss_N_per_m = n * first.structural_loss_N_per_m[static_cast<std::size_t>(first_axis)];
  return s;
}

std::size_t append_body_point_rows(const BodySystem& system, const iterative::BodyPoint& point,
                                   const BodyExcitation& excitation, ExcitationKind kind, double level,
                                   const std::vector<BodyOutput>& outputs, std::vector<SweepRow>& rows) {
  const double omega = 2.0 * kPi * point.frequency_hz;
  const cd ref = reference(kind, level, omega);
  (void)excitation;
  std::size_t converged = 0;
  if (point.solutions.empty()) {
    for (const BodyOutput& o : outputs) {
      SweepRow r =
          body_row(kind, level, point.frequency_hz, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false, "no_solution");
      r.output = o.label();
      r.translation_output = translation(o);
      rows.push_back(std::move(r));
    }
    return 0;
  }
  for (const iterative::BodySolution& s : point.solutions) {
    if (s.converged()) ++converged;
    std::string status(iterative::to_string(s.status));
    if (point.multiple) status += ";multiple_solutions";
    for (const RangeStatus rs : s.axis_range)
      if (rs != RangeStatus::Inside) {
        status += ";outside_table";
        break;
      }
    for (const BodyOutput& o : outputs) {
      const Vec6 row = o.row(system);
      const iterative::CVec6& q = o.is_relative() ? s.relative : s.absolute;
      cd v = 0.0;
      for (int i = 0; i < 6; ++i) v += row[static_cast<std::size_t>(i)] * q[static_cast<std::size_t>(i)];
      const cd ratio = v / ref;
      double storage = kNaN, eta = kNaN;
      if (o.kind == BodyOutput::Kind::Mount) {
        const ComplexStiffness& k = s.axis_stiffness[3 * o.index + static_cast<std::size_t>(o.component)];
        storage = k.storage;
        eta = k.loss / k.storage;
      }
      const bool ok = s.converged();
      SweepRow r = body_row(kind, level, point.frequency_hz, s.branch, ok ? std::abs(v) : kNaN,
                            ok ? std::abs(ratio) : kNaN, ok ? std::arg(ratio) * 180.0 / kPi : kNaN, ok ? storage : kNaN,
                            ok ? eta : kNaN, ok, s.iterations, ok && s.stable, status);
      r.output = o.label();
      r.translation_output = translation(o);
      rows.push_back(std::move(r));
    }
  }
  return converged;
}

namespace {

/// Ruzicka's closed form on the single-axis equivalent, its rows turned into the body's outputs:
/// the absolute motion X d T-scaled (T = X/Y, or X/F), the relative (T - 1) Y d (base) or X d.
SweepResult ruzicka_on_equivalent(const BodySystem& system, const System& single, const ExcitationSpec& spec,
                                  const std::vector<double>& grid, const Vec3& d,
                                  const std::vector<BodyOutput>& outputs, RowSink& sink, const ProgressFn& progress) {
  RowCollector collected;
  SweepResult res = sweep_ruzicka(single, spec, grid, 1, collected, progress);
  const bool force = spec.kind == ExcitationKind::Force;
  std::vector<std::size_t> index(grid.size());
  for (const SweepRow& r : collected.rows) {
    const std::size_t i =
        static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), r.frequency_hz) - grid.begin());
    const cd t = r.converged ? std::polar(r.transmissibility, r.phase_deg * kPi / 180.0) : cd(kNaN, kNaN);
    for (const BodyOutput& o : outputs) {
      const Vec6 row = o.row(system);
      // the CG translates by (ratio) d per unit of the reference: absolute T, relative T - 1 (base)
      const cd ratio = o.is_relative() && !force ? t - 1.0 : t;
      cd v = 0.0;
      for (int k = 0; k < 3; ++k) v += row[static_cast<std::size_t>(k)] * d[static_cast<std::size_t>(k)];
      const cd out = v * ratio;
      SweepRow b = r;
      const double omega = 2.0 * kPi * r.frequency_hz;
      b.z_amplitude_m = r.converged ? std::abs(out * reference(spec.kind, r.level, omega)) : kNaN;
      b.transmissibility = r.converged ? std::abs(out) : kNaN;
      b.phase_deg = r.converged ? std::arg(out) * 180.0 / kPi : kNaN;
      const bool along = o.kind == BodyOutput::Kind::Mount && std::abs(std::abs(v) - 1.0) <= kSame;
      b.storage_N_per_m = along ? r.storage_N_per_m / single.isolators : kNaN;
      b.loss_factor = along ? r.loss_factor : kNaN;
      b.output = o.label();
      b.translation_output = translation(o);
      sink.add(std::move(b), std::min(i, grid.size() - 1));
    }
  }
  res.warnings.push_back(
      "the body reduces exactly to one axis along the excitation (identical mounts along it, symmetric about the "
      "CG: nothing couples): Ruzicka's closed form ran on that single-axis system");
  res.subtitle += ", on the single-axis equivalent of the body";
  return res;
}

}  // namespace

SweepResult sweep_body(const BodySystem& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                       const BodySweepSettings& settings, RowSink& sink, const ProgressFn& progress_fn) {
  Vec3 d;
  try {
    d = unit_direction(settings.base_direction, "the base direction");
  } catch (const std::invalid_argument& e) {
    throw SettingError("base_direction", e.what());
  }
  const std::vector<BodyOutput> outputs = outputs_of(system, settings);
  switch (settings.solver) {
    case BodySolverKind::Iterative: break;
    case BodySolverKind::Hbm: return sweep_body_hbm(system, spec, grid, settings, sink, progress_fn);
    case BodySolverKind::Ruzicka: {
      std::string why;
      const std::optional<System> single = single_axis_equivalent(system, d, &why);
      if (!single)
        throw SettingError("solver",
                           "Ruzicka's closed form applies to a single-axis system; this body couples its mount axes "
                           "(" +
                               why + "); use --solver iterative");
      return ruzicka_on_equivalent(system, *single, spec, grid, d, outputs, sink, progress_fn);
    }
  }
  std::string why;
  if (!settings.options.is_valid(&why)) throw SettingError("options", why);
  if (!settings.up && !settings.down) throw SettingError("direction", "give at least one continuation direction");
  const Definition definition = settings.definition.value_or(Definition::FirstHarmonic);
  const iterative::BodySolver solver(system, definition, settings.options);

  SweepResult out;
  out.subtitle = fmt::format("iterative on the rigid body, {} k(Z), continuation {}", to_string(definition),
                             settings.up && settings.down ? "both ways"
                             : settings.up                ? "up"
                                                          : "down");
  const std::size_t levels = spec.levels.size();
  std::vector<SweepRow> rows;
  for (std::size_t l = 0; l < levels; ++l) {
    const double level = spec.levels[l];
    const BodyExcitation x = BodyExcitation::along(to_iterative(spec.kind, level), d, system.body.cg_m);
    iterative::BodySweepOptions so;
    so.up = settings.up;
    so.down = settings.down;
    if (progress_fn) {
      const std::size_t passes = (so.up ? 1 : 0) + (so.down ? 1 : 0);
      so.progress = [&, l, passes](std::size_t done, std::size_t total) {
        progress_fn(l * grid.size() + done / passes, levels * grid.size());
        (void)total;
        return true;
      };
    }
    const iterative::BodySweep sw = iterative::sweep_body(solver, x, grid, so);
    std::vector<OutputTrack> track(outputs.size());
    std::vector<char> multi(grid.size(), 0), unconverged(grid.size(), 0);
    std::size_t solved = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const iterative::BodyPoint& p = sw.points[i];
      rows.clear();
      out.converged += append_body_point_rows(system, p, x, spec.kind, level, outputs, rows);
      multi[i] = p.multiple;
      unconverged[i] = !p.any_converged();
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
    std::vector<char> solved_at(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) solved_at[i] = sw.points[i].any_converged();
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (!translation(outputs[k])) continue;  // the summary speaks of translations (docs/multibody.md)
      LevelReport rep = output_report("iterative body, output " + outputs[k].label(), spec.kind, level, grid, solved,
                                      track[k], solved_at);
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

SweepResult sweep_body_hbm(const BodySystem& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                           const BodySweepSettings& settings, RowSink& sink, const ProgressFn& progress_fn) {
  Vec3 d;
  try {
    d = unit_direction(settings.base_direction, "the base direction");
  } catch (const std::invalid_argument& e) {
    throw SettingError("base_direction", e.what());
  }
  const std::vector<BodyOutput> outputs = outputs_of(system, settings);
  const HbmSettings& hs = settings.hbm;
  check_hbm_settings(hs);
  if (hs.odd_only)
    throw SettingError("odd_only",
                       "a rigid body's steady state need not be odd-symmetric (mount axes couple "
                       "through the body); harmonic balance keeps every harmonic");
  if (!hs.up && !hs.down) throw SettingError("direction", "give at least one continuation direction");
  if (grid.empty()) throw SettingError("freq", "the frequency grid is empty");
  hbm::Options ho;
  ho.harmonics = hs.harmonics;
  ho.samples = hs.samples;
  hbm::BodyHarmonicBalance solver(system, ho);
  const int H = solver.harmonics();
  const double f_lo = std::min(grid.front(), grid.back()), f_hi = std::max(grid.front(), grid.back());

  SweepResult out;
  out.subtitle = fmt::format("harmonic balance on the rigid body, H = {}, N = {}, continuation {}", H, solver.samples(),
                             hs.up && hs.down ? "both ways"
                             : hs.up          ? "up"
                                              : "down");
  const std::size_t levels = spec.levels.size();
  const std::size_t passes = (hs.up ? 1 : 0) + (hs.down ? 1 : 0);
  std::size_t done = 0;
  for (std::size_t l = 0; l < levels; ++l) {
    const double level = spec.levels[l];
    const BodyExcitation x = BodyExcitation::along(to_iterative(spec.kind, level), d, system.body.cg_m);
    std::vector<hbm::BodyCurve> curves;
    for (int pass = 0; pass < 2; ++pass) {
      if ((pass == 0 && !hs.up) || (pass == 1 && !hs.down)) continue;
      hbm::ContinuationOptions co;
      co.stability = true;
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
      // every crossing of f by every curve, solved at f from the interpolated coefficients
      bool any_crossing = false;
      const std::vector<hbm::BodyPoint> found =
          multi_output::crossings<hbm::BodyPoint>(curves, f, any_crossing, [&](const std::vector<double>& guess) {
            hbm::BodyPoint p = solver.solve(x, f, guess);
            if (p.converged()) solver.stability(p);
            return p;
          });
      std::vector<SweepRow> rows;
      const cd ref = reference(spec.kind, level, omega);
      const Vec6 yb = x.base_motion(omega);
      if (!any_crossing) {
        unreached[i] = 1;
        for (const BodyOutput& o : outputs) {
          SweepRow r = body_row(spec.kind, level, f, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false, "not_reached");
          r.solver = "hbm";
          r.harmonics = H;
          r.output = o.label();
          r.translation_output = translation(o);
          rows.push_back(std::move(r));
        }
      }
      bool any = false;
      for (std::size_t b = 0; b < found.size(); ++b) {
        const hbm::BodyPoint& p = found[b];
        const bool ok = p.converged();
        any = any || ok;
        std::string status(hbm::to_string(p.status));
        if (ok && p.stability == hbm::Stability::Unknown) {
          status += ";stability_unknown";
          unknown[i] = 1;
        }
        if (ok && p.stability == hbm::Stability::Unstable) status += ";unstable";
        for (const BodyOutput& o : outputs) {
          const Vec6 row = o.row(system);
          cd v = p.converged() ? p.harmonic(row, 1) : cd(kNaN, kNaN);
          double base_along = 0.0;  // the row applied to the base translation (real: Y d)
          for (int q = 0; q < 6; ++q) base_along += row[static_cast<std::size_t>(q)] * yb[static_cast<std::size_t>(q)];
          if (!o.is_relative()) v += base_along;  // absolute motion = relative + base
          const cd ratio = v / ref;
          SweepRow r = body_row(spec.kind, level, f, static_cast<int>(b), ok ? std::abs(v) : kNaN,
                                ok ? std::abs(ratio) : kNaN, ok ? std::arg(ratio) * 180.0 / kPi : kNaN, kNaN, kNaN, ok,
                                p.iterations, ok && p.stability == hbm::Stability::Stable, status);
          r.solver = "hbm";
          r.harmonics = H;
          r.output = o.label();
          r.translation_output = translation(o);
          if (ok && translation(o)) {
            const double peak = multi_output::peak_acceleration(p.series(row), H, omega, -omega * omega * base_along);
            const double denom = spec.kind == ExcitationKind::Force ? level : omega * omega * std::abs(ref);
            r.peak_accel_ratio = peak / denom;
          }
          rows.push_back(std::move(r));
        }
      }
      if (!found.empty() && !any) unconverged[i] = 1;
      if (any) ++solved;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const SweepRow& r = rows[k];
        OutputTrack& t = track[k % outputs.size()];
        // converged rows not known to be unstable (Hill gives no verdict for laws with memory)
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
      if (!translation(outputs[k])) continue;
      LevelReport rep =
          output_report("hbm body, output " + outputs[k].label(), spec.kind, level, grid, solved, track[k], solved_at);
      if (std::any_of(unreached.begin(), unreached.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("no curve reached " + band_list(bands(grid, unreached)));
      if (std::any_of(unconverged.begin(), unconverged.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("NOT converged at " + band_list(bands(grid, unconverged)));
      if (std::any_of(unknown.begin(), unknown.end(), [](char c) { return c != 0; }))
        rep.notes.push_back("stability not known (Hill's method gives no verdict for laws with memory) at " +
                            band_list(bands(grid, unknown)));
      out.reports.push_back(std::move(rep));
    }
  }
  return out;
}

}  // namespace wri::study
