// wri sweep: steady-state response of a system over a frequency grid at one or more excitation
// levels (thesis §3.4, Fig. 3.14). The solver is chosen with --solver (iterative, ruzicka, hbm, or
// all of those that apply); the parsing, the CSV, the picture, the report and the thread pool of
// --threads are shared by all solvers (sweep_common.hpp); harmonic balance is in cmd_sweep_hbm.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "command.hpp"
#include "sweep_common.hpp"
#include "sweep_hbm.hpp"
#include "wri/core/io.hpp"
#include "wri/core/table_model.hpp"
#include "wri/iterative/iterative.hpp"
#include "wri/ruzicka/solver.hpp"

namespace wri::app {
/// Output paths exist, are writable and are not inputs (apps/main.cpp); throws InputError.
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::string>& inputs);
namespace {

using namespace wri::app::sweep;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct SweepCli {
  std::string system_path;
  std::string solver = "iterative";
  std::string method = "robust";
  std::string base_amplitude, base_accel, force;
  std::string freq;
  std::string definition = "auto";
  std::string out = "-";
  std::string plot;
  bool summary = false;
  // iterative solver
  std::string start = "previous";
  double relaxation = 1.0;
  double step_tolerance = iterative::Options{}.step_tolerance;
  int max_iterations = iterative::Options{}.max_iterations;
  double residual_tolerance = iterative::Options{}.residual_tolerance;
  double z_min = 0.0, z_max = 0.0;
  int nodes_per_decade = iterative::Options{}.nodes_per_decade;
  // harmonic balance
  int harmonics = HbmSettings{}.harmonics;
  int samples = 0;
  bool odd_only = false;
  std::string direction;  // empty: up (and "not given", for the other solvers)
  // all solvers
  int threads = 1;
  bool quiet = false;
};

ExcitationSpec excitation_of(const SweepCli& o) {
  const int given = !o.base_amplitude.empty() + !o.base_accel.empty() + !o.force.empty();
  if (given != 1)
    throw CLI::ValidationError("excitation", "give exactly one of --base-amplitude, --base-accel, --force");
  if (!o.base_amplitude.empty())
    return {ExcitationKind::BaseDisplacement, parse_positive_list(o.base_amplitude, "--base-amplitude")};
  if (!o.base_accel.empty())
    return {ExcitationKind::BaseAcceleration, parse_acceleration_list(o.base_accel, "--base-accel")};
  return {ExcitationKind::Force, parse_positive_list(o.force, "--force")};
}


// ------------------------------------------------------------------------------------------
// --solver iterative

std::string band_list(const std::vector<iterative::FrequencyBand>& bands) {
  std::string s;
  for (const auto& b : bands)
    s += fmt::format("{}{}", s.empty() ? "" : ", ",
                     b.from_hz == b.to_hz ? fmt::format("{:.5g} Hz", b.from_hz)
                                          : fmt::format("{:.5g}–{:.5g} Hz", b.from_hz, b.to_hz));
  return s;
}

/// Frequencies per task when a robust sweep is split across threads. Robust solves are independent
/// per frequency, so the block size changes nothing in the results.
constexpr std::size_t kIterativeBlock = 256;

SolverOutput run_iterative(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                           const SweepCli& o, CsvStream& sink) {
  Definition definition = Definition::FirstHarmonic;
  if (o.definition == "auto") {
    if (auto native = system.isolator->native_definition()) definition = *native;
  } else if (!parse_definition(o.definition, definition)) {
    throw CLI::ValidationError("--definition", fmt::format("'{}' is not auto, first-harmonic or secant", o.definition));
  }
  iterative::SweepOptions so;
  if (o.method == "robust") so.method = iterative::Method::Robust;
  else if (o.method == "fixed-point" || o.method == "fixed_point") so.method = iterative::Method::FixedPoint;
  else throw CLI::ValidationError("--method", fmt::format("'{}' is not robust or fixed-point", o.method));
  if (o.start == "previous") so.start = iterative::FixedPointStart::Previous;
  else if (o.start == "linear") so.start = iterative::FixedPointStart::SmallAmplitude;
  else throw CLI::ValidationError("--start", fmt::format("'{}' is not previous or linear", o.start));

  iterative::Options opt;
  opt.relaxation = o.relaxation;
  opt.step_tolerance = o.step_tolerance;
  opt.max_iterations = o.max_iterations;
  opt.residual_tolerance = o.residual_tolerance;
  opt.z_min_m = o.z_min;
  opt.z_max_m = o.z_max;
  opt.nodes_per_decade = o.nodes_per_decade;
  opt = iterative_options(system, spec, grid, opt);  // z_max extended for large base motions (sweep_common.hpp)
  std::string why;
  if (!opt.is_valid(&why)) throw CLI::ValidationError("options", why);
  const iterative::IterativeSolver solver(system, definition, opt);

  SolverOutput out;
  out.subtitle = fmt::format("iterative, {}, {} k(Z)", iterative::to_string(so.method), to_string(definition));
  // The grid is solved in blocks of frequencies, level after level; a window of blocks is solved on
  // the threads (robust solves are independent per frequency), then its points are labelled,
  // summarised and written in grid order, so only the window is ever held. The fixed point starts
  // each frequency from the previous one's Z: it runs one point after the other.
  const bool robust = so.method == iterative::Method::Robust;
  const std::size_t levels = spec.levels.size(), blocks = (grid.size() + kIterativeBlock - 1) / kIterativeBlock;
  const std::size_t tasks = levels * blocks;
  const std::size_t window = robust ? 4 * static_cast<std::size_t>(std::max(1, o.threads)) : 1;
  std::vector<std::vector<iterative::PointResult>> chunk(window);
  std::optional<iterative::SummaryBuilder> builder;
  BranchLabeller labeller;
  std::vector<BranchKey> keys;
  std::vector<int> labels;
  std::vector<SweepRow> rows;
  double previous_z = 0.0;  // fixed point: the last converged Z of this level
  Progress progress(levels * grid.size());
  std::size_t done = 0;
  for (std::size_t t0 = 0; t0 < tasks; t0 += window) {
    const std::size_t t1 = std::min(tasks, t0 + window);
    if (robust)
      parallel_for(t1 - t0, o.threads, [&](std::size_t k) {
        const std::size_t task = t0 + k, l = task / blocks;
        const std::size_t begin = (task % blocks) * kIterativeBlock;
        const std::size_t end = std::min(grid.size(), begin + kIterativeBlock);
        const iterative::Excitation e = to_iterative(spec.kind, spec.levels[l]);
        chunk[k].resize(end - begin);
        for (std::size_t i = begin; i < end; ++i) chunk[k][i - begin] = solver.solve(e, grid[i]);
      });
    for (std::size_t task = t0; task < t1; ++task) {
      const std::size_t l = task / blocks;
      const std::size_t begin = (task % blocks) * kIterativeBlock;
      const std::size_t end = std::min(grid.size(), begin + kIterativeBlock);
      const double level = spec.levels[l];
      const iterative::Excitation e = to_iterative(spec.kind, level);
      if (begin == 0) {
        builder.emplace(e, so.method);
        labeller = BranchLabeller();
        previous_z = 0.0;
      }
      std::vector<iterative::PointResult>& pts = chunk[task - t0];
      if (!robust) pts.resize(end - begin);
      for (std::size_t i = begin; i < end; ++i) {
        iterative::PointResult& p = pts[i - begin];
        if (robust) {
          // Branches as iterative::sweep() labels them (label_branches, sweep_common.hpp).
          keys.clear();
          for (const iterative::Solution& x : p) keys.push_back({x.z_m, x.stable});
          labeller.label(keys, labels);
          int j = 0;
          for (iterative::Solution& x : p) x.branch = labels[static_cast<std::size_t>(j++)];
        } else {
          p = solver.solve_fixed_point(e, grid[i], so.start == iterative::FixedPointStart::Previous ? previous_z : 0.0);
          if (p.count > 0 && p.solutions[0].converged()) previous_z = p.solutions[0].z_m;
          for (iterative::Solution& x : p) x.branch = 0;  // one solution per frequency: branch 0
        }
        builder->add(p);
        rows.clear();
        out.converged += append_iterative_point_rows(p, spec.kind, level, rows);
        for (SweepRow& r : rows) sink.add(std::move(r), i);
      }
      progress.update(done += end - begin);
      if (end < grid.size()) continue;
      // --- the level is complete: its report ---
      const int branches = robust ? labeller.count() : (grid.empty() ? 0 : 1);
      const iterative::LevelSummary sum = builder->finish(solver, branches);
      out.points += grid.size();
        LevelReport rep = level_report(sum, spec.kind, level);
        // robust: refined to |T| = 1; fixed point: interpolated in ln |T|, ln f between grid points,
        // which a coarse grid can get wrong (a resonance between them), so it is said to be so
        rep.onset_refined = robust;
        if (!sum.multiple_solution_bands.empty())
          rep.notes.push_back("several solutions (a fold; its middle branch is unstable) at " +
                              band_list(sum.multiple_solution_bands));
        if (!sum.unconverged_bands.empty())
          rep.notes.push_back("NOT converged at " + band_list(sum.unconverged_bands) +
                              (so.method == iterative::Method::FixedPoint
                                   ? " (the plain iteration oscillates or diverges there; try --method robust)"
                                   : ""));
        if (!sum.above_range_bands.empty())
          rep.notes.push_back(fmt::format("response above the amplitude grid (z_max = {:.4g} m{}) at {}",
                                          solver.z_max(),
                                          solver.z_max() >= system.isolator->validity_limit()
                                              ? ", the model's validity limit: no meaningful solution above it"
                                              : "",
                                          band_list(sum.above_range_bands)));
        if (!sum.outside_table_bands.empty())
          rep.notes.push_back("amplitudes outside the table's data (end values held) at " +
                              band_list(sum.outside_table_bands));
        if (!sum.slip.empty()) {
          std::string line;
          int branch = -1;
          for (const iterative::SlipRun& run : sum.slip) {
            if (run.branch != branch) {
              if (!line.empty()) rep.notes.push_back(line);
              line = branches > 1 ? fmt::format("branch {}: ", run.branch) : std::string();
              branch = run.branch;
            } else {
              line += ", ";
            }
            std::string state(iterative::to_string(run.state));
            std::replace(state.begin(), state.end(), '_', ' ');
            line += fmt::format("{} {:.5g}–{:.5g} Hz", state, run.from_hz, run.to_hz);
          }
          if (!line.empty()) rep.notes.push_back(line);
        }
        out.reports.push_back(std::move(rep));
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// --solver ruzicka: the closed form of thesis §3.3 on a bilinear system (ruzicka/solver.hpp).
// Every point is computed in closed form (converged, 0 iterations) except where the resonance is
// unbounded: that row carries no numbers and converged = false.

SolverOutput run_ruzicka(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                         int threads, CsvStream& sink) {
  if (spec.kind == ExcitationKind::Force)
    throw CLI::ValidationError("--force", "Ruzicka's form is a base-excitation transmissibility; use --base-amplitude "
                                          "or --base-accel");
  const ruzicka::Solver solver(system);  // says why when the isolator is not bilinear
  // Blocks of frequencies, level after level, a window of blocks on the threads (solve() is const
  // and thread-safe); the rows are written and the report is kept up in grid order.
  SolverOutput out;
  out.subtitle = "Ruzicka's closed form (equivalent viscous damper)";
  const std::size_t levels = spec.levels.size(), blocks = (grid.size() + kIterativeBlock - 1) / kIterativeBlock;
  const std::size_t tasks = levels * blocks, window = 4 * static_cast<std::size_t>(std::max(1, threads));
  std::vector<std::vector<ruzicka::Response>> chunk(window);
  const auto excitation = [&](std::size_t l) {
    return spec.kind == ExcitationKind::BaseDisplacement ? ruzicka::Excitation::displacement(spec.levels[l])
                                                         : ruzicka::Excitation::acceleration(spec.levels[l]);
  };
  LevelReport rep;
  // the peak's grid point, and the first grid point from the peak on with |T| < 1 (kNone: none yet)
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t i_peak = kNone, i_onset = kNone;
  Progress progress(levels * grid.size());
  std::size_t done = 0;
  for (std::size_t t0 = 0; t0 < tasks; t0 += window) {
    const std::size_t t1 = std::min(tasks, t0 + window);
    parallel_for(t1 - t0, threads, [&](std::size_t k) {
      const std::size_t task = t0 + k, begin = (task % blocks) * kIterativeBlock;
      const std::size_t end = std::min(grid.size(), begin + kIterativeBlock);
      const ruzicka::Excitation e = excitation(task / blocks);
      chunk[k].resize(end - begin);
      for (std::size_t i = begin; i < end; ++i) chunk[k][i - begin] = solver.solve(e, grid[i]);
    });
    for (std::size_t task = t0; task < t1; ++task) {
      const std::size_t l = task / blocks, begin = (task % blocks) * kIterativeBlock;
      const std::size_t end = std::min(grid.size(), begin + kIterativeBlock);
      const double level = spec.levels[l];
      if (begin == 0) {
        rep = LevelReport();
        rep.kind = spec.kind;
        rep.level = level;
        rep.frequencies = grid.size();
        i_peak = i_onset = kNone;
      }
      for (std::size_t i = begin; i < end; ++i) {
        const ruzicka::Response& r = chunk[task - t0][i - begin];
        SweepRow row;
        row.solver = "ruzicka";
        row.excitation = spec.kind;
        row.level = level;
        row.frequency_hz = grid[i];
        row.status = std::string(ruzicka::to_string(r.regime));
        ++out.points;
        if (r.regime == ruzicka::Regime::Unbounded) {
          row.branch = -1;
          row.z_amplitude_m = row.transmissibility = row.phase_deg = row.storage_N_per_m = row.loss_factor = kNaN;
          row.converged = false;
        } else {
          row.branch = 0;
          row.z_amplitude_m = r.relative_amplitude_m;
          row.transmissibility = r.transmissibility;
          row.phase_deg = r.phase_deg;
          row.storage_N_per_m = r.storage_N_per_m;
          row.loss_factor = r.loss_factor;
          row.converged = true;
          row.stable = true;  // a damped linear equivalent system
          ++out.converged;
          ++rep.solved;
          const double t = r.transmissibility;
          if (i_peak == kNone || t > *rep.peak_value) {
            i_peak = i;
            rep.peak_hz = grid[i], rep.peak_value = t, rep.peak_z_m = r.relative_amplitude_m;
            i_onset = kNone;
          }
          if (i_onset == kNone && std::isfinite(t) && t < 1.0) i_onset = i;
        }
        sink.add(std::move(row), i);
      }
      progress.update(done += end - begin);
      if (end < grid.size()) continue;
      if (i_onset != kNone) {
        rep.isolation_onset_hz = grid[i_onset];
        rep.isolation_at_start = i_onset == 0;
      }
      rep.onset_refined = false;  // grid values of the closed form (peak_refined stays false)
      if (rep.peak_hz) rep.peak_at_grid_end = *rep.peak_hz == grid.front() || *rep.peak_hz == grid.back();
      const ruzicka::Excitation e = excitation(l);
      const ruzicka::FrequencyBand band = solver.band(e);
      if (band.unbounded) rep.peak_unbounded = true, rep.unbounded_near_hz = solver.natural_frequency_hz();
      if (band.unbounded)
        rep.notes.push_back(fmt::format("unbounded resonance at f0 = {:.5g} Hz (r = 4 Psi / pi <= 1): no finite "
                                        "steady state there, so the peak on this grid is a lower bound",
                                        solver.natural_frequency_hz()));
      rep.notes.push_back(fmt::format(
          "damper slips {} to {} (Ruzicka's break-loose and lock-in, eq. 3.35)",
          band.break_loose_hz ? fmt::format("from {:.5g} Hz", *band.break_loose_hz) : "from 0 Hz",
          band.lock_in_hz ? fmt::format("{:.5g} Hz", *band.lock_in_hz) : "every higher frequency"));
      out.reports.push_back(rep);
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------

/// HBM settings from the command line (validated: exit 2 naming the option).
HbmSettings hbm_settings(const SweepCli& o) {
  HbmSettings h;
  h.harmonics = o.harmonics;
  h.samples = o.samples;
  h.odd_only = o.odd_only;
  if (!o.direction.empty()) parse_direction(o.direction, h);
  check_hbm_settings(h);
  return h;
}

/// --solver all: every solver that applies to this system and excitation, one after the other;
/// a solver that does not apply is named in a warning with its reason.
SolverOutput run_all(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                     const SweepCli& o, const HbmSettings& h, CsvStream& sink) {
  SolverOutput all = run_iterative(system, spec, grid, o, sink);
  for (LevelReport& r : all.reports) r.solver = "iterative";
  std::vector<std::string> names{"iterative"};
  const auto join = [&](SolverOutput part, const char* name) {
    for (LevelReport& r : part.reports) r.solver = name;
    all.reports.insert(all.reports.end(), part.reports.begin(), part.reports.end());
    all.converged += part.converged;
    all.points += part.points;
    names.push_back(name);
  };
  try {
    join(run_ruzicka(system, spec, grid, o.threads, sink), "ruzicka");
  } catch (const std::exception& e) {  // not a bilinear system, or force excitation (before any row)
    all.warnings.push_back(fmt::format("--solver all: ruzicka left out: {}", e.what()));
  }
  try {
    join(run_hbm(system, spec, grid, h, o.threads, &sink), "hbm");
  } catch (const CLI::ValidationError&) {
    throw;  // a bad hbm option is a usage error also here
  } catch (const std::invalid_argument& e) {  // no time-domain law (a measured table), before any row
    all.warnings.push_back(fmt::format("--solver all: hbm left out: {}", e.what()));
  }
  all.subtitle = "every solver: ";
  for (std::size_t i = 0; i < names.size(); ++i) all.subtitle += (i ? ", " : "") + names[i];
  return all;
}

int run(const SweepCli& o) {
  const bool hbm = o.solver == "hbm", all = o.solver == "all";
  if (o.solver != "iterative" && o.solver != "ruzicka" && !hbm && !all)
    throw CLI::ValidationError("--solver", fmt::format("'{}' is not available in wri sweep; use --solver iterative, "
                                                       "ruzicka, hbm or all",
                                                       o.solver));
  if (o.threads < 1 || o.threads > 256)
    throw CLI::ValidationError("--threads", fmt::format("must be 1 .. 256 (got {})", o.threads));
  HbmSettings h;
  if (hbm || all) {
    h = hbm_settings(o);
  } else {
    // Blame the option actually given: each of these steers harmonic balance only.
    const char* given = !o.direction.empty()                      ? "--direction"
                        : o.harmonics != HbmSettings{}.harmonics ? "--harmonics"
                        : o.samples != 0                         ? "--samples"
                        : o.odd_only                             ? "--odd-only"
                                                                 : nullptr;
    if (given)
      throw CLI::ValidationError(given, fmt::format("applies to --solver hbm or all (harmonic balance), not to --solver "
                                                    "{}; add --solver hbm or drop {}",
                                                    o.solver, given));
  }
  if (o.definition != "auto" && (hbm || o.solver == "ruzicka"))
    throw CLI::ValidationError(
        "--definition", fmt::format("'{}' chooses the k(Z) description of the iterative solver; --solver {} does not use "
                                    "one ({}), so it would be ignored; drop --definition or use --solver iterative",
                                    o.definition, o.solver,
                                    hbm ? "harmonic balance integrates the isolator's force law over the period"
                                        : "the closed form is exact for the bilinear system"));
  const ExcitationSpec spec = excitation_of(o);
  const std::vector<double> grid = parse_frequency_grid(o.freq, "--freq");
  const System system = io::read_solver_system(o.system_path);
  {
    std::vector<std::string> inputs{o.system_path};
    if (const auto* t = dynamic_cast<const TableModel*>(system.isolator.get())) inputs.push_back(t->source());
    check_outputs({{"--out", o.out}, {"--plot", o.plot}}, inputs);
  }

  Progress::set_quiet(o.quiet);
  if (!o.quiet) {
    const std::string note = cost_note(grid.size(), spec.levels.size(), all ? 3 : 1, hbm || all);
    if (!note.empty()) fmt::print(stderr, "wri sweep: {}\n", note);
  }
  // Rows are written as they are solved (CsvStream): a run of any grid size holds a few blocks.
  CsvStream csv(o.out, hbm || all, o.threads, !o.plot.empty(), grid.size());
  const SolverOutput res = all                     ? run_all(system, spec, grid, o, h, csv)
                           : hbm                   ? run_hbm(system, spec, grid, h, o.threads, &csv)
                           : o.solver == "ruzicka" ? run_ruzicka(system, spec, grid, o.threads, csv)
                                                   : run_iterative(system, spec, grid, o, csv);
  csv.commit();
  if (!o.plot.empty())
    write_plot(o.plot, fmt::format("{}: {}", system.name.empty() ? o.system_path : system.name, res.subtitle),
               spec.kind, csv.plot_rows());
  for (const std::string& w : res.warnings) fmt::print(stderr, "wri sweep: warning: {}\n", w);
  if (o.summary) {
    const std::string text = format_reports(res.reports);
    std::FILE* to = (o.out.empty() || o.out == "-") ? stderr : stdout;  // never mixed into the CSV
    std::fputs(text.c_str(), to);
  }
  const std::size_t missing = csv.unconverged_rows();
  if (res.converged == 0) {
    fmt::print(stderr, "wri sweep: error: no point converged ({} points); see the status column\n", res.points);
    return kNotConverged;
  }
  // A level where most of the grid has no solution (e.g. harmonic balance stopped at an unbounded
  // resonance) is a run that did not do its job: exit 4, naming the levels (the CSV is written).
  std::string short_levels;
  for (const LevelReport& r : res.reports)
    if (2 * r.solved < r.frequencies)
      short_levels += fmt::format("{}{}{}: {} of {}", short_levels.empty() ? "" : "; ",
                                  r.solver.empty() ? "" : r.solver + " ", describe_level(r.kind, r.level), r.solved,
                                  r.frequencies);
  if (!short_levels.empty()) {
    fmt::print(stderr, "wri sweep: error: fewer than half of the frequencies solved at {} (see the status column{})\n",
               short_levels, hbm || all ? "; with --solver hbm, --direction both also traces from the high end" : "");
    return kNotConverged;
  }
  if (missing > 0)
    fmt::print(stderr, "wri sweep: warning: {} of {} rows have converged=false; see the status column\n", missing,
               csv.rows());
  return kOk;
}

const Registration registration{Command{
    "sweep", "steady-state response over frequency at several excitation levels (thesis Fig. 3.14)",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SweepCli>();
      sub.add_option("system", o->system_path, "system JSON file (mass, isolators, isolator model)")->required();
      sub.add_option("--solver", o->solver, "iterative (thesis Table 3.3), ruzicka (closed form, bilinear systems only), hbm (multi-harmonic "
                                      "balance) or all")->capture_default_str();
      sub.add_option("--method", o->method, "robust (every solution, default) or fixed-point (thesis Table 3.3)")
          ->capture_default_str();
      auto* ya = sub.add_option("--base-amplitude", o->base_amplitude, "base displacement amplitudes Y [m], e.g. 0.01e-3,0.075e-3");
      auto* aa = sub.add_option("--base-accel", o->base_accel, "base acceleration levels [m/s^2] or with g: 0.5g,1g");
      auto* fa = sub.add_option("--force", o->force, "force amplitudes on the mass [N], e.g. 1,5");
      ya->excludes(aa)->excludes(fa);
      aa->excludes(fa);
      sub.add_option("--freq", o->freq, "frequency grid START:STOP:COUNT[:log] in Hz, e.g. 2:120:1000:log")->required();
      sub.add_option("--definition", o->definition, "k(Z) definition: auto (a table's own, else first-harmonic), "
                                                    "first-harmonic or secant")->capture_default_str();
      sub.add_option("--out", o->out, "CSV output file; - for stdout")->capture_default_str();
      sub.add_option("--plot", o->plot, "SVG picture of the family of curves (log-log)");
      sub.add_flag("--summary", o->summary, "print per level: resonance, isolation onset, folds, slip state");
      sub.add_option("--start", o->start, "fixed point: initial estimate previous (the last converged Z) or linear")
          ->capture_default_str();
      sub.add_option("--relaxation", o->relaxation, "fixed point: under-relaxation 0 < lambda <= 1")->capture_default_str();
      sub.add_option("--tolerance", o->step_tolerance, "fixed point: relative step tolerance")->capture_default_str();
      sub.add_option("--max-iterations", o->max_iterations, "fixed point: iteration cap")->capture_default_str();
      sub.add_option("--residual-tolerance", o->residual_tolerance, "robust: |Z |D| / R - 1| at every solution")
          ->capture_default_str();
      sub.add_option("--z-min", o->z_min, "amplitude grid start [m] (0: 1e-2 x the model's characteristic displacement)");
      sub.add_option("--z-max", o->z_max, "amplitude grid end [m] (0: 1e4 x the characteristic displacement)");
      sub.add_option("--nodes-per-decade", o->nodes_per_decade, "amplitude grid density")->capture_default_str();
      sub.add_option("--harmonics", o->harmonics, "hbm: highest harmonic H, 1 .. 127")->capture_default_str();
      sub.add_option("--samples", o->samples, "hbm: time samples per period N, a power of two > 2H (0: the solver's "
                                              "default for H and the model)")->capture_default_str();
      sub.add_flag("--odd-only", o->odd_only, "hbm: odd harmonics only (odd-symmetric law, no preload)");
      sub.add_option("--direction", o->direction, "hbm: continuation up, down or both (default up)");
      sub.add_option("--threads", o->threads, "threads: levels and frequency blocks in parallel, same output as 1")
          ->capture_default_str();
      sub.add_flag("--quiet", o->quiet, "no progress bar on a terminal and no note on the size of a huge run");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
