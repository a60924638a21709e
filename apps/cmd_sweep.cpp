// wri sweep: steady-state response of a system over a frequency grid at one or more excitation
// levels (thesis §3.4, Fig. 3.14). The solver is chosen with --solver (iterative, ruzicka, hbm, or
// all of those that apply); the parsing, the CSV, the picture, the report and the thread pool of
// --threads are shared by all solvers; the sweeps themselves are the library's (wri/study/sweep.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "command.hpp"
#include "sweep_common.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/core/table_model.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/iterative.hpp"
#include "wri/ruzicka/solver.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/sweep_body.hpp"
#include "wri/study/sweep_structure.hpp"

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
  // rigid body
  std::string base_direction;        // empty: 0,0,1
  std::vector<std::string> outputs;  // empty: default_body_outputs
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

/// The iterative settings from the command line (validated: exit 2 naming the option).
IterativeSettings iterative_settings(const SweepCli& o) {
  IterativeSettings s;
  if (o.definition != "auto") {
    Definition d = Definition::FirstHarmonic;
    if (!parse_definition(o.definition, d))
      throw CLI::ValidationError("--definition",
                                 fmt::format("'{}' is not auto, first-harmonic or secant", o.definition));
    s.definition = d;
  }
  if (o.method == "robust")
    s.method = iterative::Method::Robust;
  else if (o.method == "fixed-point" || o.method == "fixed_point")
    s.method = iterative::Method::FixedPoint;
  else
    throw CLI::ValidationError("--method", fmt::format("'{}' is not robust or fixed-point", o.method));
  if (o.start == "previous")
    s.start = iterative::FixedPointStart::Previous;
  else if (o.start == "linear")
    s.start = iterative::FixedPointStart::SmallAmplitude;
  else
    throw CLI::ValidationError("--start", fmt::format("'{}' is not previous or linear", o.start));
  s.options.relaxation = o.relaxation;
  s.options.step_tolerance = o.step_tolerance;
  s.options.max_iterations = o.max_iterations;
  s.options.residual_tolerance = o.residual_tolerance;
  s.options.z_min_m = o.z_min;
  s.options.z_max_m = o.z_max;
  s.options.nodes_per_decade = o.nodes_per_decade;
  s.threads = o.threads;
  return s;
}

HbmSettings hbm_settings(const SweepCli& o) {
  HbmSettings h;
  h.harmonics = o.harmonics;
  h.samples = o.samples;
  h.odd_only = o.odd_only;
  if (!o.direction.empty()) parse_direction(o.direction, h);
  check_hbm_settings(h);
  return h;
}

/// --base-direction x,y,z (default 0,0,1): wri::app::parse_base_direction, as random and shock.
Vec3 base_direction_of(const SweepCli& o) {
  return o.base_direction.empty() ? Vec3{0.0, 0.0, 1.0} : parse_base_direction(o.base_direction);
}

/// The single-axis iterative solver's options that the Newton method on many mount axes (a rigid
/// body, a structure) has no use for, and harmonic balance's unless `hbm`: the first one given.
const char* single_axis_option(const SweepCli& o, bool hbm) {
  const iterative::Options d;
  return o.method != "robust"                       ? "--method"
         : o.start != "previous"                    ? "--start"
         : o.relaxation != 1.0                      ? "--relaxation"
         : o.step_tolerance != d.step_tolerance     ? "--tolerance"
         : o.z_min != 0.0                           ? "--z-min"
         : o.z_max != 0.0                           ? "--z-max"
         : o.nodes_per_decade != d.nodes_per_decade ? "--nodes-per-decade"
         : hbm                                      ? nullptr
         : !o.direction.empty()                     ? "--direction"
         : o.harmonics != HbmSettings{}.harmonics   ? "--harmonics"
         : o.samples != 0                           ? "--samples"
         : o.odd_only                               ? "--odd-only"
                                                    : nullptr;
}

/// Prints the notes and the summary, and gives the exit code from the rows (a body or a structure).
int finish_many_outputs(const SweepCli& o, const SweepResult& res, const CsvStream& csv, const char* note_word) {
  for (const std::string& w : res.warnings) fmt::print(stderr, "wri sweep: {}: {}\n", note_word, w);
  if (o.summary) {
    const std::string text = format_reports(res.reports);
    std::FILE* to = (o.out.empty() || o.out == "-") ? stderr : stdout;
    std::fputs(text.c_str(), to);
  }
  if (res.converged == 0) {
    fmt::print(stderr, "wri sweep: error: no point converged ({} points); see the status column\n", res.points);
    return kNotConverged;
  }
  if (csv.unconverged_rows() > 0)
    fmt::print(stderr, "wri sweep: warning: {} of {} rows have converged=false; see the status column\n",
               csv.unconverged_rows(), csv.rows());
  return kOk;
}

/// wri sweep on a flexible-structure system file (docs/structure.md §Nonlinear response): the
/// Craig-Bampton reduction swept by the iterative method or by harmonic balance.
int run_structure(const SweepCli& o) {
  const Vec3 direction = base_direction_of(o);
  if (o.solver == "ruzicka" || o.solver == "all")
    throw CLI::ValidationError(
        "--solver",
        fmt::format("'{}' on a flexible structure: {}; use --solver iterative (the default) or hbm", o.solver,
                    o.solver == "ruzicka" ? "Ruzicka's closed form is for one mass on one isolator axis"
                                          : "the solvers run one at a time on a structure"));
  if (o.solver != "iterative" && o.solver != "hbm")
    throw CLI::ValidationError("--solver",
                               fmt::format("'{}' on a flexible structure: use --solver iterative or hbm", o.solver));
  const bool hbm = o.solver == "hbm";
  if (const char* single = single_axis_option(o, hbm))
    throw CLI::ValidationError(single, fmt::format("does not apply to a flexible structure (the iterative method there "
                                                   "is Newton's on every mount axis's amplitude, continued both ways; "
                                                   "docs/structure.md); drop {}",
                                                   single));
  if (hbm) {
    if (o.odd_only)
      throw CLI::ValidationError("--odd-only",
                                 "a structure's steady state need not be odd-symmetric (its mount axes couple through "
                                 "the structure): drop --odd-only");
    const iterative::Options d;
    const char* iterative_only = o.definition != "auto"                         ? "--definition"
                                 : o.residual_tolerance != d.residual_tolerance ? "--residual-tolerance"
                                 : o.max_iterations != d.max_iterations         ? "--max-iterations"
                                                                                : nullptr;
    if (iterative_only)
      throw CLI::ValidationError(iterative_only,
                                 fmt::format("steers the iterative method on a structure; harmonic balance integrates "
                                             "the isolators' force laws over the period with its own Newton "
                                             "settings: drop {} or use --solver iterative",
                                             iterative_only));
  }
  if (!o.force.empty())
    throw CLI::ValidationError("--force",
                               "a force on a flexible structure needs the DOF it acts at, which --force does not name; "
                               "use --base-amplitude or --base-accel");
  if (o.threads != 1)
    throw CLI::ValidationError("--threads",
                               "a structure sweep runs on one thread (its continuation is sequential); "
                               "drop --threads");
  const structure::StructureSystemFile file = structure::read_structure_system(o.system_path);
  for (const std::string& w : file.warnings) fmt::print(stderr, "wri sweep: warning: {}\n", w);
  const structure::StructureSystem& system = file.system;
  StructureSweepSettings s;
  s.base_direction = direction;
  if (hbm) {
    s.solver = StructureSolverKind::Hbm;
    s.hbm = hbm_settings(o);
  }
  for (const std::string& label : o.outputs) {
    try {
      (void)parse_structure_output(label, system);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("--output: {}", e.what()));
    }
    s.outputs.push_back(label);
  }
  if (o.definition != "auto") {
    Definition def = Definition::FirstHarmonic;
    if (!parse_definition(o.definition, def))
      throw CLI::ValidationError("--definition",
                                 fmt::format("'{}' is not auto, first-harmonic or secant", o.definition));
    s.definition = def;
  }
  const iterative::Options d;
  if (o.residual_tolerance != d.residual_tolerance) s.options.tolerance = o.residual_tolerance;
  if (o.max_iterations != d.max_iterations) s.options.max_iterations = o.max_iterations;
  const ExcitationSpec spec = excitation_of(o);
  const std::vector<double> grid = parse_frequency_grid(o.freq, "--freq");
  {
    std::vector<std::string> inputs{o.system_path, system.stiffness_file, system.mass_file};
    check_outputs({{"--out", o.out}, {"--plot", o.plot}}, inputs);
  }
  const StructureCarrier carrier = reduced_carrier(system, structure::reduce(system));
  ProgressBar::set_quiet(o.quiet);
  CsvStream csv(o.out, hbm, 1, !o.plot.empty(), grid.size(), output_stream(o.out));
  ProgressBar bar;
  const SweepResult res = sweep_structure(system, carrier, spec, grid, s, csv, bar.callback());
  csv.commit();
  if (!o.plot.empty())
    write_plot(o.plot, fmt::format("{}: {}", system.name.empty() ? o.system_path : system.name, res.subtitle),
               spec.kind, csv.plot_rows());
  return finish_many_outputs(o, res, csv, "note");
}

/// wri sweep on a rigid-body system file (docs/multibody.md §Sweep CSV of a rigid body).
int run_body(const SweepCli& o) {
  const Vec3 direction = base_direction_of(o);
  const io::BodySystemFile file = io::read_body_system(o.system_path);
  for (const std::string& w : file.warnings) fmt::print(stderr, "wri sweep: warning: {}\n", w);
  const BodySystem& system = file.system;
  BodySweepSettings s;
  s.base_direction = direction;
  for (const std::string& label : o.outputs) {
    try {
      (void)parse_body_output(label, system);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("--output: {}", e.what()));
    }
    s.outputs.push_back(label);
  }
  if (o.solver == "iterative")
    s.solver = BodySolverKind::Iterative;
  else if (o.solver == "hbm")
    s.solver = BodySolverKind::Hbm;
  else if (o.solver == "ruzicka")
    s.solver = BodySolverKind::Ruzicka;
  else
    throw CLI::ValidationError("--solver", fmt::format("'{}' on a rigid body: use --solver iterative or hbm (ruzicka "
                                                       "where the body reduces to one axis)",
                                                       o.solver));
  const iterative::Options d;
  const char* single = single_axis_option(o, s.solver == BodySolverKind::Hbm);
  if (single)
    throw CLI::ValidationError(single, fmt::format("does not apply to a rigid body (the iterative method there is "
                                                   "Newton's on every mount axis's amplitude, continued both ways; "
                                                   "docs/multibody.md); drop {}",
                                                   single));
  if (s.solver == BodySolverKind::Hbm) {
    if (o.odd_only)
      throw CLI::ValidationError("--odd-only",
                                 "a rigid body's steady state need not be odd-symmetric (its mount axes couple through "
                                 "the body): drop --odd-only");
    s.hbm = hbm_settings(o);
  }
  if (o.definition != "auto") {
    Definition def = Definition::FirstHarmonic;
    if (!parse_definition(o.definition, def))
      throw CLI::ValidationError("--definition",
                                 fmt::format("'{}' is not auto, first-harmonic or secant", o.definition));
    s.definition = def;
  }
  if (o.residual_tolerance != d.residual_tolerance) s.options.tolerance = o.residual_tolerance;
  if (o.max_iterations != d.max_iterations) s.options.max_iterations = o.max_iterations;
  const ExcitationSpec spec = excitation_of(o);
  const std::vector<double> grid = parse_frequency_grid(o.freq, "--freq");
  check_outputs({{"--out", o.out}, {"--plot", o.plot}}, {o.system_path});
  ProgressBar::set_quiet(o.quiet);
  CsvStream csv(o.out, s.solver == BodySolverKind::Hbm, o.threads, !o.plot.empty(), grid.size(), output_stream(o.out));
  ProgressBar bar;
  const SweepResult res = sweep_body(system, spec, grid, s, csv, bar.callback());
  csv.commit();
  if (!o.plot.empty())
    write_plot(o.plot, fmt::format("{}: {}", system.name.empty() ? o.system_path : system.name, res.subtitle),
               spec.kind, csv.plot_rows());
  return finish_many_outputs(o, res, csv, "note");
}

int run(const SweepCli& o) {
  if (structure::is_structure_file(io::read_json_file(o.system_path))) return run_structure(o);
  if (io::system_file_kind(o.system_path) == io::SystemFileKind::RigidBody) return run_body(o);
  if (!o.outputs.empty())
    throw CLI::ValidationError("--output",
                               "names an output of a rigid body or a structure (docs/multibody.md, docs/structure.md); "
                               "a single-axis system has one, the mass's motion: drop --output");
  if (!o.base_direction.empty()) {
    const Vec3 d = base_direction_of(o);
    if (d[0] != 0.0 || d[1] != 0.0 || d[2] <= 0.0)
      throw CLI::ValidationError("--base-direction",
                                 fmt::format("'{}': a single-axis system moves along z only; give 0,0,1 (or a rigid "
                                             "body file for another direction)",
                                             o.base_direction));
  }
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
    const char* given = !o.direction.empty()                     ? "--direction"
                        : o.harmonics != HbmSettings{}.harmonics ? "--harmonics"
                        : o.samples != 0                         ? "--samples"
                        : o.odd_only                             ? "--odd-only"
                                                                 : nullptr;
    if (given)
      throw CLI::ValidationError(given,
                                 fmt::format("applies to --solver hbm or all (harmonic balance), not to --solver "
                                             "{}; add --solver hbm or drop {}",
                                             o.solver, given));
  }
  if (o.definition != "auto" && (hbm || o.solver == "ruzicka"))
    throw CLI::ValidationError(
        "--definition",
        fmt::format("'{}' chooses the k(Z) description of the iterative solver; --solver {} does not use "
                    "one ({}), so it would be ignored; drop --definition or use --solver iterative",
                    o.definition, o.solver,
                    hbm ? "harmonic balance integrates the isolator's force law over the period"
                        : "the closed form is exact for the bilinear system"));
  const ExcitationSpec spec = excitation_of(o);
  const std::vector<double> grid = parse_frequency_grid(o.freq, "--freq");
  if (o.definition != "auto" && all)
    fmt::print(stderr,
               "wri sweep: note: --definition {} applies to the iterative rows only (harmonic balance integrates "
               "the force law over the period; the closed form is exact for the bilinear system)\n",
               o.definition);
  const System system = io::read_solver_system(o.system_path);
  {
    std::vector<std::string> inputs{o.system_path};
    if (const auto* t = dynamic_cast<const TableModel*>(system.isolator.get())) inputs.push_back(t->source());
    check_outputs({{"--out", o.out}, {"--plot", o.plot}}, inputs);
  }

  ProgressBar::set_quiet(o.quiet);
  if (!o.quiet) {
    const std::string note = cost_note(grid.size(), spec.levels.size(), all ? 3 : 1, hbm || all);
    if (!note.empty()) fmt::print(stderr, "wri sweep: {}\n", note);
  }
  // Rows are written as they are solved (CsvStream): a run of any grid size holds a few blocks.
  CsvStream csv(o.out, hbm || all, o.threads, !o.plot.empty(), grid.size(), output_stream(o.out));
  ProgressBar bar;
  // A bad setting (SettingError) is a usage error naming its option (main.cpp).
  const SweepResult res = all ? sweep_all(system, spec, grid, iterative_settings(o), h, o.threads, csv, bar.callback())
                          : hbm ? sweep_hbm(system, spec, grid, h, o.threads, &csv, bar.callback())
                          : o.solver == "ruzicka"
                              ? sweep_ruzicka(system, spec, grid, o.threads, csv, bar.callback())
                              : sweep_iterative(system, spec, grid, iterative_settings(o), csv, bar.callback());
  csv.commit();
  if (!o.plot.empty())
    write_plot(o.plot, fmt::format("{}: {}", system.name.empty() ? o.system_path : system.name, res.subtitle),
               spec.kind, csv.plot_rows());
  for (const std::string& w : res.warnings) fmt::print(stderr, "wri sweep: warning: --solver all: {}\n", w);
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
      short_levels +=
          fmt::format("{}{}{}: {} of {}", short_levels.empty() ? "" : "; ", r.solver.empty() ? "" : r.solver + " ",
                      describe_level(r.kind, r.level), r.solved, r.frequencies);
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
      sub.add_option("system", o->system_path, "system JSON file (a single-axis system, a rigid body or a structure)")
          ->required();
      sub.add_option("--solver", o->solver,
                     "iterative (thesis Table 3.3), ruzicka (closed form, bilinear systems only), hbm (multi-harmonic "
                     "balance) or all")
          ->capture_default_str();
      sub.add_option("--method", o->method, "robust (every solution, default) or fixed-point (thesis Table 3.3)")
          ->capture_default_str();
      auto* ya = sub.add_option("--base-amplitude", o->base_amplitude,
                                "base displacement amplitudes Y [m], e.g. 0.01e-3,0.075e-3");
      auto* aa = sub.add_option("--base-accel", o->base_accel, "base acceleration levels [m/s^2] or with g: 0.5g,1g");
      auto* fa = sub.add_option("--force", o->force, "force amplitudes on the mass [N], e.g. 1,5");
      ya->excludes(aa)->excludes(fa);
      aa->excludes(fa);
      sub.add_option("--freq", o->freq, "frequency grid START:STOP:COUNT[:log] in Hz, e.g. 2:120:1000:log")->required();
      sub.add_option("--definition", o->definition,
                     "k(Z) definition: auto (a table's own, else first-harmonic), "
                     "first-harmonic or secant")
          ->capture_default_str();
      sub.add_option("--out", o->out, "CSV output file; - for stdout")->capture_default_str();
      sub.add_option("--plot", o->plot, "SVG picture of the family of curves (log-log)");
      sub.add_flag("--summary", o->summary, "print per level: resonance, isolation onset, folds, slip state");
      sub.add_option("--start", o->start, "fixed point: initial estimate previous (the last converged Z) or linear")
          ->capture_default_str();
      sub.add_option("--relaxation", o->relaxation, "fixed point: under-relaxation 0 < lambda <= 1")
          ->capture_default_str();
      sub.add_option("--tolerance", o->step_tolerance, "fixed point: relative step tolerance")->capture_default_str();
      sub.add_option("--max-iterations", o->max_iterations, "fixed point: iteration cap")->capture_default_str();
      sub.add_option("--residual-tolerance", o->residual_tolerance, "robust: |Z |D| / R - 1| at every solution")
          ->capture_default_str();
      sub.add_option("--z-min", o->z_min,
                     "amplitude grid start [m] (0: 1e-2 x the model's characteristic displacement)");
      sub.add_option("--z-max", o->z_max, "amplitude grid end [m] (0: 1e4 x the characteristic displacement)");
      sub.add_option("--nodes-per-decade", o->nodes_per_decade, "amplitude grid density")->capture_default_str();
      sub.add_option("--harmonics", o->harmonics,
                     fmt::format("hbm: highest harmonic H, 1 .. {}", hbm::Options::kMaxHarmonics))
          ->capture_default_str();
      sub.add_option("--samples", o->samples,
                     "hbm: time samples per period N, a power of two > 2H (0: the solver's "
                     "default for H and the model)")
          ->capture_default_str();
      sub.add_flag("--odd-only", o->odd_only, "hbm: odd harmonics only (odd-symmetric law, no preload)");
      sub.add_option("--direction", o->direction, "hbm: continuation up, down or both (default up)");
      sub.add_option("--threads", o->threads, "threads: levels and frequency blocks in parallel, same output as 1")
          ->capture_default_str();
      sub.add_option("--base-direction", o->base_direction,
                     "rigid body or structure: direction x,y,z of the base motion (or of the force at the CG), "
                     "default 0,0,1; a single-axis system accepts only 0,0,1");
      sub.add_option("--output", o->outputs,
                     "rigid body: an output label (cg.z, point:NAME.x, mount:A1.tc), structure: dof:NAME or "
                     "mount:A1.tc; repeatable; default: every motion, point and mount axis");
      sub.add_flag("--quiet", o->quiet, "no progress bar on a terminal and no note on the size of a huge run");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
