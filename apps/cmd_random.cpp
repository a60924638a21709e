// wri random: response of isolated equipment to a base-acceleration PSD by equivalent
// linearisation, with an optional Monte Carlo reference (random/, docs/random.md).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include "command.hpp"
#include "staged_output.hpp"
#include "plot.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/random/body.hpp"
#include "wri/random/linearisation.hpp"
#include "wri/random/monte_carlo.hpp"
#include "wri/random/study.hpp"
#include "wri/structure/system.hpp"

namespace wri::app {
namespace {

namespace fs = std::filesystem;
using namespace wri::random;

struct Options {
  std::string system;
  std::string psd;
  int monte_carlo = 0;
  long long seed = 1;
  double record_seconds = 16.0;
  double transient_seconds = -1.0;  ///< < 0: automatic from the linearised decay time
  std::string out;
  std::string base_direction;  ///< empty: along z (the only direction of a single-axis system)
  std::vector<std::string> outputs;
  bool plot = false;
};

/// "F:L,..." on the command line (bad values are a bad command line), or a CSV file (bad data is bad input).
Psd load_psd(const std::string& text) {
  std::error_code ec;
  if (text.find(':') == std::string::npos || fs::is_regular_file(text, ec)) return read_psd_csv(text);
  try {
    return parse_psd(text);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--psd", e.what());
  }
}

/// A rigid body: every mount axis linearised at its own RMS (random/body.hpp); no Monte Carlo yet.
int run_body(const Options& o, const Psd& psd, const fs::path& dir, const fs::path& parent) {
  if (o.monte_carlo > 0)
    throw InputError(
        fmt::format("--monte-carlo: {} is a rigid-body system; the Monte Carlo reference is single-axis "
                    "only (docs/random.md §Rigid body)",
                    o.system));
  const io::BodySystemFile file = io::read_body_system(o.system);
  for (const std::string& w : file.warnings) fmt::print(stderr, "wri random: warning: {}\n", w);
  BodyLinearisationOptions opt;
  opt.base_direction = o.base_direction.empty() ? Vec3{0.0, 0.0, 1.0} : parse_base_direction(o.base_direction);
  for (const std::string& label : o.outputs) {
    try {
      opt.outputs.push_back(parse_body_output(label, file.system));
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("--output {}", e.what()));
    }
  }
  if (::isatty(2))
    opt.progress = [](int it, int) {
      fmt::print(stderr, "\rwri random: iteration {}", it);
      return true;
    };
  const BodyLinearisationResult r = solve_linearised_body(file.system, psd, opt);
  if (::isatty(2)) fmt::print(stderr, "\n");
  if (!r.ok()) {
    fmt::print(stderr, "wri random: error: {}: no solution ({}): {}; nothing written\n", o.system, to_string(r.status),
               r.message);
    return kNotConverged;
  }
  if (r.status == LinearisationStatus::MultipleSolutions)
    fmt::print(stderr, "wri random: warning: {} self-consistent states; summary.json lists every one\n",
               r.solutions.size());
  StagedFolder stage(parent / fmt::format(".{}.random-staging.{}", dir.filename().string(), ::getpid()));
  stage.write("psd.csv", body_psd_csv(r));
  stage.write("summary.json", body_random_summary_json(o.system, psd, opt.base_direction, r));
  if (o.plot) {
    Plot p, d;
    p.title = fmt::format("acceleration: input {:.3g} Grms, CG along the base {:.3g} Grms (equivalent linearisation)",
                          r.input_grms, r.solution.response_grms);
    p.xlabel = d.xlabel = "frequency [Hz]";
    p.ylabel = "acceleration PSD [g^2/Hz]";
    d.title = "mount axis deflection (equivalent linearisation)";
    d.ylabel = "deflection PSD [m^2/Hz]";
    p.logx = p.logy = d.logx = d.logy = true;
    p.series.push_back(make_series("input", r.frequency_hz, r.input_g2_per_Hz, false, false, 1, 0));
    int colour_p = 1, colour_d = 1;
    for (std::size_t q = 0; q < r.solution.outputs.size(); ++q) {
      if (r.output_psd_units[q] == "g2_per_Hz" && colour_p < 9)
        p.series.push_back(
            make_series(r.solution.outputs[q].label, r.frequency_hz, r.output_psd[q], false, false, 1, colour_p++));
      else if (r.output_psd_units[q] == "m2_per_Hz" && colour_d < 9)
        d.series.push_back(
            make_series(r.solution.outputs[q].label, r.frequency_hz, r.output_psd[q], false, false, 1, colour_d++));
    }
    std::size_t n_mount = 0, n_trans = 0;
    for (const std::string& u : r.output_psd_units) (u == "m2_per_Hz" ? n_mount : n_trans) += u != "rad2_per_s4_per_Hz";
    if (d.series.size() < n_mount)
      d.title += fmt::format(": the first {} of {} mount axes (--output chooses; psd.csv has every one)",
                             d.series.size(), n_mount);
    if (p.series.size() - 1 < n_trans)
      p.title += fmt::format("; the first {} of {} translations", p.series.size() - 1, n_trans);
    std::vector<Plot> plots{p};
    if (d.series.size() > 0) plots.push_back(d);
    write_svg((stage / "psd.svg").string(), plots);
    stage.add("psd.svg");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--out {}: cannot create the folder", o.out));
  stage.move_files_into(dir);
  const BodySolution& s = r.solution;
  const BodyAxisState* worst = &s.axes.front();
  for (const BodyAxisState& a : s.axes)
    if (a.rms_deflection_m > worst->rms_deflection_m) worst = &a;
  fmt::print(
      "input {:.4g} Grms along ({:.3g}, {:.3g}, {:.3g}); linearised ({}): CG along the base {:.4g} Grms, largest RMS "
      "deflection {:.4g} mm at {} (3 sigma {:.4g} mm, k_eq {:.4g} N/m); linearised modes",
      r.input_grms, opt.base_direction[0], opt.base_direction[1], opt.base_direction[2], to_string(r.status),
      s.response_grms, 1e3 * worst->rms_deflection_m, worst->label, 3e3 * worst->rms_deflection_m, worst->k_eq);
  for (double f : s.modes_hz) fmt::print(" {:.4g}", f);
  fmt::print(" Hz\nwrote {}/psd.csv, summary.json{}\n", o.out, o.plot ? ", psd.svg" : "");
  return kOk;
}

int run(const Options& o) {
  if (o.monte_carlo != 0 && o.monte_carlo < 2)
    throw CLI::ValidationError("--monte-carlo", fmt::format("needs at least 2 realisations (got {})", o.monte_carlo));
  if (structure::is_structure_file(io::read_json_file(o.system)))
    throw InputError(fmt::format(
        "{}: a flexible-structure system file; wri random runs on a single-axis system or a rigid body on mounts "
        "(docs/random.md), not on a structure yet (a structure runs in wri sweep and wri shock, docs/structure.md)",
        o.system));
  const Psd psd = load_psd(o.psd);
  const fs::path dir(o.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(fmt::format("--out {}: is a file; give a folder", o.out));
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(fmt::format("--out {}: folder {} does not exist", o.out, parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(fmt::format("--out {}: folder {} is not writable", o.out, parent.string()));
  if (io::system_file_kind(o.system) == io::SystemFileKind::RigidBody) return run_body(o, psd, dir, parent);
  if (!o.base_direction.empty()) {
    const Vec3 d = parse_base_direction(o.base_direction);
    if (std::abs(d[2]) < 1.0 - 1e-12)
      throw InputError(
          fmt::format("--base-direction {}: {} is a single-axis system, which moves along z only; give "
                      "0,0,1 or a rigid-body system file (docs/multibody.md)",
                      o.base_direction, o.system));
  }
  if (!o.outputs.empty())
    throw InputError(
        fmt::format("--output: {} is a single-axis system; outputs are named on rigid-body systems only", o.system));
  System sys = io::read_system(o.system);
  sys.validate();
  RandomRequest request;
  request.monte_carlo = o.monte_carlo;
  request.seed = static_cast<std::uint64_t>(o.seed);
  request.record_seconds = o.record_seconds;
  request.transient_seconds = o.transient_seconds;
  if (::isatty(2))  // a counter for people, nothing in logs
    request.progress = [](int done, int total) {
      fmt::print(stderr, "\rwri random: Monte Carlo realisation {}/{}", done, total);
      if (done == total) fmt::print(stderr, "\n");
      return true;
    };
  RandomStudy run;
  try {
    run = run_random(sys, o.system, psd, request);
  } catch (const std::invalid_argument& e) {  // out-of-range Monte Carlo settings (bad input: InputError)
    throw CLI::ValidationError("--monte-carlo", e.what());
  }
  const LinearisationResult& lin = run.linearised;
  const MonteCarloResult& mc = run.monte_carlo;
  if (!lin.ok()) {
    fmt::print(stderr, "wri random: error: {}: no solution ({}): {}; nothing written\n", o.system,
               to_string(lin.status), lin.message);
    return kNotConverged;
  }
  const EquivalentState& s = lin.solution;
  if (lin.status == LinearisationStatus::MultipleSolutions)
    fmt::print(stderr, "wri random: warning: {}; summary.json lists every one\n", lin.message);
  if (o.monte_carlo > 0 && !mc.ok()) {
    fmt::print(stderr, "wri random: error: Monte Carlo {}: {}; nothing written\n", to_string(mc.status), mc.message);
    return kNotConverged;
  }

  // Staged beside DIR, then moved in file by file: DIR never holds a part of this run's output.
  StagedFolder stage(parent / fmt::format(".{}.random-staging.{}", dir.filename().string(), ::getpid()));
  stage.write("psd.csv", linearised_psd_csv(lin));
  if (mc.ok()) stage.write("psd_monte_carlo.csv", monte_carlo_psd_csv(mc));
  stage.write("summary.json", random_summary_json(o.system, sys, psd, run));
  if (o.plot) {
    Plot p;
    p.title = fmt::format("acceleration: input {:.3g} Grms, response {:.3g} Grms linearised{}", lin.input_grms,
                          s.response_grms, mc.ok() ? fmt::format(", {:.3g} Monte Carlo", mc.response_grms.value) : "");
    p.xlabel = "frequency [Hz]";
    p.ylabel = "acceleration PSD [g^2/Hz]";
    p.logx = p.logy = true;
    p.series.push_back(make_series("input", lin.frequency_hz, lin.input_g2_per_Hz, false, false, 1, 0));
    p.series.push_back(make_series("response, equivalent linearisation", lin.frequency_hz, lin.response_g2_per_Hz,
                                   false, false, 1, 1));
    Plot d;
    d.title = fmt::format(
        "deflection: RMS {:.4g} mm linearised{}", 1e3 * s.rms_deflection_m,
        mc.ok() ? fmt::format(", {:.4g} mm Monte Carlo (kurtosis {:.2f})", 1e3 * mc.rms_deflection_m.value, mc.kurtosis)
                : "");
    d.xlabel = "frequency [Hz]";
    d.ylabel = "deflection PSD [m^2/Hz]";
    d.logx = d.logy = true;
    d.series.push_back(
        make_series("equivalent linearisation", lin.frequency_hz, lin.deflection_m2_per_Hz, false, false, 1, 1));
    if (mc.ok()) {
      p.series.push_back(make_series(fmt::format("response, Monte Carlo ({} realisations, Welch)", mc.realisations),
                                     mc.frequency_hz, mc.response_g2_per_Hz, true, false, 1, 2));
      d.series.push_back(make_series("Monte Carlo", mc.frequency_hz, mc.deflection_m2_per_Hz, true, false, 1, 2));
    }
    write_svg((stage / "psd.svg").string(), {p, d});
    stage.add("psd.svg");
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--out {}: cannot create the folder", o.out));
  stage.move_files_into(dir);

  fmt::print(
      "input {:.4g} Grms; linearised ({}): response {:.4g} Grms, RMS deflection {:.4g} mm (3 sigma {:.4g} mm), "
      "k_eq {:.4g} N/m per isolator, eta_eq {:.4g}, resonance {:.4g} Hz\n",
      lin.input_grms, to_string(lin.status), s.response_grms, 1e3 * s.rms_deflection_m, 3e3 * s.rms_deflection_m,
      s.k_eq, s.eta_eq, s.resonance_hz);
  if (mc.ok())
    fmt::print(
        "Monte Carlo ({} realisations, {:.1f} s): response {:.4g} Grms [{:.4g}, {:.4g}], RMS deflection {:.4g} "
        "mm [{:.4g}, {:.4g}], kurtosis {:.3f}; linearised - MC: {:+.1f} % acceleration, {:+.1f} % deflection\n",
        mc.realisations, mc.seconds, mc.response_grms.value, mc.response_grms.ci95_low, mc.response_grms.ci95_high,
        1e3 * mc.rms_deflection_m.value, 1e3 * mc.rms_deflection_m.ci95_low, 1e3 * mc.rms_deflection_m.ci95_high,
        mc.kurtosis, 100.0 * (s.response_grms / mc.response_grms.value - 1.0),
        100.0 * (s.rms_deflection_m / mc.rms_deflection_m.value - 1.0));
  if (mc.ok() && mc.deflection_band_shares[0] > kDriftShare)
    fmt::print(
        "Monte Carlo: {:.0f} % of the deflection's mean square lies below the input band (drift of the "
        "isolators' offset; no linear system driven by this input has it); in the band: RMS deflection {:.4g} "
        "mm, linearised - MC {:+.1f} %\n",
        100.0 * mc.deflection_band_shares[0], 1e3 * mc.rms_deflection_in_band_m.value,
        100.0 * (s.rms_deflection_m / mc.rms_deflection_in_band_m.value - 1.0));
  fmt::print("wrote {}/{}\n", o.out, fmt::join(stage.files(), ", "));
  return kOk;
}

Registration reg{Command{
    "random", "Response to a base-acceleration PSD by equivalent linearisation, with an optional Monte Carlo reference",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<Options>();
      sub.add_option("system", o->system, "system file (mass on n identical isolators)")->required();
      sub.add_option("--psd", o->psd,
                     "base acceleration PSD: breakpoints \"F:LEVEL,...\" (Hz:g^2/Hz, log-log between them; a level "
                     "may be a slope such as -6dB) or a CSV file frequency,level")
          ->required();
      sub.add_option("--monte-carlo", o->monte_carlo, "also run N time-domain realisations (N >= 2) as a reference");
      sub.add_option("--seed", o->seed, "Monte Carlo seed (realisation r uses seed + r)")->capture_default_str();
      sub.add_option("--record", o->record_seconds, "Monte Carlo record length per realisation [s]")
          ->check(CLI::Range(0.5, 1e4))
          ->capture_default_str();
      sub.add_option("--transient", o->transient_seconds,
                     "Monte Carlo transient discarded per realisation [s] (default: 4 decay times of the linearised "
                     "system, 0.5 .. 20 s)")
          ->check(CLI::Range(0.0, 1e4));
      sub.add_option("--out", o->out, "output folder: psd.csv, summary.json (psd_monte_carlo.csv, psd.svg)")
          ->required();
      sub.add_flag("--plot", o->plot, "draw DIR/psd.svg (needs gnuplot)");
      sub.add_option("--base-direction", o->base_direction,
                     "direction x,y,z of the base acceleration (any length; rigid-body systems; default 0,0,1)");
      sub.add_option("--output", o->outputs,
                     "an output of a rigid-body system (repeatable): cg.x .. cg.rz, point:NAME.x, mount:NAME.tc; "
                     "default: every CG DOF, point and mount axis");
      sub.footer(
          "A single-axis system, or a rigid body on many isolators (every mount axis linearised at its own RMS; "
          "Monte Carlo single-axis only). Exit 3 on a bad PSD file, system or a PSD that drives the model beyond "
          "its validity, 4 when there is no self-consistent response (unbounded); nothing is written then.");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
