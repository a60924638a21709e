// wri shock: the transient of a rigid body (or a single-axis system, or a flexible structure) on
// hysteretic isolators under a base acceleration pulse, its peaks, mount deflections, shock response
// spectra and energy balance (wri::transient, docs/shock.md; a structure through
// wri::study::structure_shock, docs/structure.md).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "plot.hpp"
#include "staged_output.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/shock_structure.hpp"
#include "wri/study/sweep_structure.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/pulse.hpp"
#include "wri/transient/shock.hpp"
#include "wri/transient/srs.hpp"

namespace wri::app {
namespace {

namespace fs = std::filesystem;
using namespace wri::transient;

struct ShockOptions {
  std::string file, pulse, direction = "0,0,1", out, outputs, model = "reduced";
  double duration = 0.0, sample_interval = 0.0, rtol = 1e-9;
  double srs_damping = kSrsDefaultDamping, srs_min = 10.0, srs_max = 2000.0;
  int srs_per_octave = 12;
  bool plot = false;
};

Pulse load_pulse(const std::string& spec) {
  try {
    return pulse_from_spec(spec);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("--pulse: {}", e.what()));
  }
}

std::vector<std::string> split_labels(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    part.erase(0, part.find_first_not_of(' '));
    part.erase(part.find_last_not_of(' ') + 1);
    if (!part.empty()) out.push_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

template <class Run>
int write_and_report(const ShockOptions& o, const Run& run, const Pulse& pulse, const Vec3& dir,
                     const ShockSettings& settings, const fs::path& out, const fs::path& parent);

int run(const ShockOptions& o) {
  if (o.model != "reduced" && o.model != "full")
    throw InputError(fmt::format("--model {}: expected reduced or full", o.model));
  const Pulse pulse = load_pulse(o.pulse);
  const Vec3 dir = parse_base_direction(o.direction);
  if (!(o.srs_damping >= 0.0 && o.srs_damping < 1.0))
    throw InputError(fmt::format("--srs-damping {}: must be in [0, 1)", o.srs_damping));
  std::vector<double> freqs;
  try {
    freqs = octave_frequencies(o.srs_min, o.srs_max, o.srs_per_octave);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("--srs-min/--srs-max/--srs-per-octave: {}", e.what()));
  }

  const fs::path out(o.out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError(fmt::format("--out {}: is a file; give a folder", o.out));
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(fmt::format("--out {}: folder {} does not exist", o.out, parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(fmt::format("--out {}: folder {} is not writable", o.out, parent.string()));
  if (o.plot) require_gnuplot((out / "shock.svg").string());

  ShockSettings settings;
  settings.rtol = o.rtol;
  settings.duration_s = o.duration;
  settings.sample_interval_s = o.sample_interval;
  settings.srs_damping = o.srs_damping;
  settings.srs_min_hz = o.srs_min;
  settings.srs_max_hz = o.srs_max;
  settings.srs_per_octave = o.srs_per_octave;
  const double dt_asked = shock_sample_interval(pulse, settings);
  if (!srs_sample_rate_ok(dt_asked, o.srs_max))
    throw InputError(fmt::format("--sample-interval {:g} s: fewer than {:g} samples per period of --srs-max {:g} Hz",
                                 dt_asked, kSrsMinSamplesPerPeriod, o.srs_max));

  if (structure::is_structure_file(io::read_json_file(o.file))) {
    const structure::StructureSystemFile f = structure::read_structure_system(o.file);
    for (const std::string& w : f.warnings) fmt::print(stderr, "wri shock: warning: {}\n", w);
    const structure::StructureSystem& system = f.system;
    CarrierShockRun run;
    try {
      const std::vector<std::string> labels = split_labels(o.outputs);
      for (const std::string& label : labels) (void)study::parse_structure_output(label, system);
      const study::StructureCarrier carrier =
          o.model == "full" ? study::full_carrier(system) : study::reduced_carrier(system, structure::reduce(system));
      run = study::structure_shock(system, carrier, pulse, dir, labels, settings);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: {}", o.file, e.what()));
    }
    return write_and_report(o, run, pulse, dir, settings, out, parent);
  }
  if (o.model != "reduced")
    throw InputError(fmt::format("--model {}: applies to a flexible structure only; {} is not one", o.model, o.file));
  ShockRun run;
  const bool body_file = io::system_file_kind(o.file) == io::SystemFileKind::RigidBody;
  if (body_file) {
    const io::BodySystemFile f = io::read_body_system(o.file);
    for (const std::string& w : f.warnings) fmt::print(stderr, "wri shock: warning: {}\n", w);
    try {
      if (!o.outputs.empty())
        for (const std::string& label : split_labels(o.outputs))
          settings.outputs.push_back(parse_body_output(label, f.system));
      run = run_shock(f.system, pulse, dir, settings);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: {}", o.file, e.what()));
    }
  } else {
    const System sys = io::read_solver_system(o.file);
    if (std::abs(dir[2] - 1.0) > 1e-12)
      throw InputError(
          fmt::format("--base-direction {}: {} is a single-axis system, which moves along z only; give "
                      "0,0,1",
                      o.direction, o.file));
    if (!o.outputs.empty())
      throw InputError(
          fmt::format("--outputs: {} is a single-axis system; its outputs are cg.z and "
                      "mount:isolators.tc",
                      o.file));
    try {
      run = run_shock(sys, pulse, settings);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: {}", o.file, e.what()));
    }
  }
  return write_and_report(o, run, pulse, dir, settings, out, parent);
}

/// Writes the run's files (staged) and prints its one-line summary (a body's or a carrier's run).
template <class Run>
int write_and_report(const ShockOptions& o, const Run& run, const Pulse& pulse, const Vec3& dir,
                     const ShockSettings& settings, const fs::path& out, const fs::path& parent) {
  std::error_code ec;
  const auto& r = run.transient;
  if (!r.ok()) {
    fmt::print(stderr, "wri shock: error: {}: the integration stopped ({}); nothing written\n", o.file, r.message);
    return kNotConverged;
  }
  const std::vector<std::vector<SrsPoint>>& spectra = run.spectra;
  const std::vector<std::string>& srs_names = run.srs_names;

  // Staged beside DIR, then moved in file by file: DIR never holds a part of this run's output.
  StagedFolder stage(parent / fmt::format(".{}.shock-staging.{}", out.filename().string(), ::getpid()));
  stage.write("time.csv", shock_time_csv(run));
  stage.write("srs.csv", shock_srs_csv(run));
  stage.write("summary.json", shock_summary_json(run, o.file, pulse, dir, settings));
  if (o.plot) {
    Plot t;
    t.title = fmt::format("{} along ({:.3g}, {:.3g}, {:.3g})", pulse.describe(), dir[0], dir[1], dir[2]);
    t.xlabel = "time [s]";
    t.ylabel = "absolute acceleration [m/s^2]";
    t.series.push_back(make_series("base", r.time_s, r.base_accel_m_per_s2, true, false, 1, 0));
    Plot dfl;
    dfl.title = "mount axis deflections";
    dfl.xlabel = "time [s]";
    dfl.ylabel = "deflection [m]";
    for (std::size_t k = 0; k < r.outputs.size(); ++k) {
      if (is_translational_acceleration(r.outputs[k]))
        t.series.push_back(make_series(r.outputs[k].label(), r.time_s, r.values[k], false, false, 1, -1));
      else if (r.outputs[k].is_relative())
        dfl.series.push_back(make_series(r.outputs[k].label(), r.time_s, r.values[k], false, false, 1, -1));
    }
    Plot s;
    s.title = fmt::format("shock response spectrum ({:g} % damping, maximax)", 100.0 * o.srs_damping);
    s.xlabel = "natural frequency [Hz]";
    s.ylabel = "peak absolute acceleration [m/s^2]";
    s.logx = s.logy = true;
    // A spectrum below 1e-9 of the input's (an output the pulse does not drive: rounding) would
    // stretch the log axis over decades of nothing; it is left out of the picture (srs.csv has it).
    double input_peak = 0.0;
    for (const auto& p : spectra[0]) input_peak = std::max(input_peak, p.maximax);
    std::vector<std::string> left_out;
    for (std::size_t k = 0; k < spectra.size(); ++k) {
      std::vector<double> v;
      double peak = 0.0;
      for (const auto& p : spectra[k]) {
        v.push_back(std::max(p.maximax, 1e-300));
        peak = std::max(peak, p.maximax);
      }
      if (k > 0 && peak < 1e-9 * input_peak) {
        left_out.push_back(srs_names[k]);
        continue;
      }
      s.series.push_back(make_series(srs_names[k], run.srs_frequency_hz, v, k == 0, false, 1, -1));
    }
    if (!left_out.empty()) {
      std::string names;
      for (const std::string& n : left_out) names += (names.empty() ? "" : ", ") + n;
      s.title += fmt::format("; not drawn, below 1e-9 of the input: {}", names);
    }
    std::vector<Plot> plots{t};
    if (!dfl.series.empty()) plots.push_back(dfl);
    plots.push_back(s);
    write_svg((stage / "shock.svg").string(), plots);
    stage.add("shock.svg");
  }
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw InputError(fmt::format("--out {}: cannot create the folder", o.out));
  stage.move_files_into(out);

  double peak_cg = 0.0;
  std::string peak_label;
  for (std::size_t k = 0; k < r.outputs.size(); ++k)
    if (is_translational_acceleration(r.outputs[k]) && r.peak[k] > peak_cg)
      peak_cg = r.peak[k], peak_label = r.outputs[k].label();
  double dmax = 0.0;
  std::string dlabel;
  for (const AxisExtremes& a : r.axes)
    if (std::max(a.max_m, -a.min_m) > dmax) dmax = std::max(a.max_m, -a.min_m), dlabel = a.label();
  fmt::print(
      "{}: {} steps, {} reversals; largest absolute acceleration {:.4g} g ({}), largest deflection {:.4g} mm "
      "({}); energy balance error {:.2g}\n",
      pulse.describe(), r.stats.accepted, r.stats.reversals, peak_cg / kStandardGravity, peak_label, 1e3 * dmax, dlabel,
      r.energy.relative_error);
  return kOk;
}

const Registration registration{Command{
    "shock",
    "transient of a body or structure on its isolators under a base acceleration pulse: peaks, deflections, SRS",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<ShockOptions>();
      sub.add_option("file", o->file,
                     "system JSON file (a rigid body on mounts, a single-axis system, or a flexible structure)")
          ->required();
      sub.add_option("--pulse", o->pulse,
                     "SHAPE:PEAK:DURATION (half-sine, haversine or sawtooth; e.g. half-sine:50g:11ms), or a CSV file "
                     "of the measured base acceleration (time, accel)")
          ->required();
      sub.add_option("--base-direction", o->direction, "direction x,y,z of the base acceleration (any length)")
          ->capture_default_str();
      sub.add_option("--out", o->out, "output folder (time.csv, srs.csv, summary.json)")->required();
      sub.add_option("--outputs", o->outputs,
                     "comma-separated outputs (body: cg.z, point:NAME.x, mount:NAME.tc, ...; structure: dof:NAME, "
                     "mount:NAME.tc, ...); default: every CG degree of freedom, point and mount axis (structure: every "
                     "named DOF and mount axis)");
      sub.add_option("--model", o->model,
                     "flexible structure: reduced (Craig-Bampton at the file's cutoff_hz) or full (the dense full "
                     "model, the reduction's reference)")
          ->capture_default_str();
      sub.add_option("--duration", o->duration, "end time [s]; default: pulse end + 0.25 s")
          ->check(finite_number())
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--sample-interval", o->sample_interval,
                     "output sample interval [s]; default: 1 / (10 --srs-max), at most the pulse duration / 200")
          ->check(finite_number())
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--rtol", o->rtol, "integrator step tolerance")
          ->check(finite_number())
          ->check(CLI::Range(1e-14, 1e-2))
          ->capture_default_str();
      sub.add_option("--srs-damping", o->srs_damping, "damping ratio of the SRS oscillators")
          ->check(finite_number())
          ->capture_default_str();
      sub.add_option("--srs-min", o->srs_min, "lowest SRS frequency [Hz]")
          ->check(finite_number())
          ->capture_default_str();
      sub.add_option("--srs-max", o->srs_max, "highest SRS frequency [Hz]")
          ->check(finite_number())
          ->capture_default_str();
      sub.add_option("--srs-per-octave", o->srs_per_octave, "SRS frequencies per octave")->capture_default_str();
      sub.add_flag("--plot", o->plot, "also draw shock.svg (time histories and SRS; needs gnuplot)");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
