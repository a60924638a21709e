// wri random: response of isolated equipment to a base-acceleration PSD by equivalent
// linearisation, with an optional Monte Carlo reference (random/, docs/random.md).
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "plot.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/random/linearisation.hpp"
#include "wri/random/monte_carlo.hpp"

namespace wri::app {
namespace {

namespace fs = std::filesystem;
using namespace wri::random;

constexpr double kPi = 3.14159265358979323846;
/// Above this share of the Monte Carlo deflection's mean square below the input band, the drift is
/// reported beside the comparison.
constexpr double kDriftShare = 0.1;

nlohmann::json band_shares(const std::array<double, 3>& s) {
  return {{"below_band", s[0]}, {"in_band", s[1]}, {"above_band", s[2]}};
}

struct Options {
  std::string system;
  std::string psd;
  int monte_carlo = 0;
  long long seed = 1;
  double record_seconds = 16.0;
  double transient_seconds = -1.0;  ///< < 0: automatic from the linearised decay time
  std::string out;
  bool plot = false;
};

std::string number(double v) { return fmt::format("{:.10g}", v); }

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

nlohmann::json state_json(const EquivalentState& s, int n) {
  return {{"rms_deflection_m", s.rms_deflection_m},
          {"three_sigma_deflection_m", 3.0 * s.rms_deflection_m},
          {"response_grms", s.response_grms},
          {"rms_velocity_m_per_s", s.rms_velocity_m_per_s},
          {"k_eq_N_per_m", s.k_eq},
          {"loss_eq_N_per_m", s.loss_eq},
          {"k_eq_total_N_per_m", n * s.k_eq},
          {"eta_eq", s.eta_eq},
          {"resonance_hz", s.resonance_hz},
          {"outside_validity_probability", s.outside_probability},
          {"slope", s.slope}};
}

int run(const Options& o) {
  if (o.monte_carlo != 0 && o.monte_carlo < 2)
    throw CLI::ValidationError("--monte-carlo", fmt::format("needs at least 2 realisations (got {})", o.monte_carlo));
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
  System sys = io::read_system(o.system);
  sys.validate();
  if (o.monte_carlo > 0) {
    if (!sys.isolator->hysteresis_law())
      throw InputError(fmt::format("{}: --monte-carlo: the '{}' model has no time-domain hysteresis law (a measured "
                                   "table holds only k(Z), eta(Z)); run without --monte-carlo",
                                   o.system, sys.isolator->kind()));
    if (sys.structural_loss_N_per_m > 0.0)
      throw InputError(fmt::format("{}: --monte-carlo: the structural loss (structural_loss_N_per_m) has no "
                                   "time-domain law; run without --monte-carlo", o.system));
  }

  LinearisationResult lin;
  try {
    lin = solve_linearised(sys, psd);
  } catch (const std::invalid_argument& e) {  // e.g. a table without first-harmonic values
    throw InputError(fmt::format("{}: {}", o.system, e.what()));
  }
  if (lin.status == LinearisationStatus::OutsideValidity)
    throw InputError(fmt::format("{}: the PSD ({:.4g} Grms) drives the isolators beyond the model's validity: {}",
                                 o.system, psd.grms(), lin.message));
  if (!lin.ok()) {
    fmt::print(stderr, "wri random: error: {}: no solution ({}): {}; nothing written\n", o.system,
               to_string(lin.status), lin.message);
    return kNotConverged;
  }
  const EquivalentState& s = lin.solution;
  if (lin.status == LinearisationStatus::MultipleSolutions)
    fmt::print(stderr, "wri random: warning: {}; summary.json lists every one\n", lin.message);

  MonteCarloResult mc;
  if (o.monte_carlo > 0) {
    MonteCarloOptions mo;
    mo.realisations = o.monte_carlo;
    mo.seed = static_cast<std::uint64_t>(o.seed);
    mo.record_seconds = o.record_seconds;
    // Transient: four decay times 1 / (zeta w) of the linearised system, zeta = eta / 2.
    const double decay = 2.0 / (std::max(s.eta_eq, 1e-6) * 2.0 * kPi * s.resonance_hz);
    mo.transient_seconds = o.transient_seconds >= 0.0 ? o.transient_seconds : std::clamp(4.0 * decay, 0.5, 20.0);
    mo.welch_segment_seconds = std::min(4.0, mo.record_seconds);
    std::string why;
    if (!mo.is_valid(&why)) throw CLI::ValidationError("--monte-carlo", why);
    if (::isatty(2))  // a counter for people, nothing in logs
      mo.progress = [](int done, int total) {
        fmt::print(stderr, "\rwri random: Monte Carlo realisation {}/{}", done, total);
        if (done == total) fmt::print(stderr, "\n");
        return true;
      };
    mc = run_monte_carlo(sys, psd, mo);
    if (mc.status == MonteCarloStatus::OutsideValidity)
      throw InputError(fmt::format("{}: Monte Carlo: {}", o.system, mc.message));
    if (!mc.ok()) {
      fmt::print(stderr, "wri random: error: Monte Carlo {}: {}; nothing written\n", to_string(mc.status), mc.message);
      return kNotConverged;
    }
  }

  // psd.csv: the linearised spectra on their grid.
  std::string csv = "frequency_hz,input_g2_per_Hz,response_g2_per_Hz,transmissibility,deflection_m2_per_Hz\n";
  for (std::size_t i = 0; i < lin.frequency_hz.size(); ++i)
    csv += fmt::format("{},{},{},{},{}\n", number(lin.frequency_hz[i]), number(lin.input_g2_per_Hz[i]),
                       number(lin.response_g2_per_Hz[i]), number(lin.response_g2_per_Hz[i] / lin.input_g2_per_Hz[i]),
                       number(lin.deflection_m2_per_Hz[i]));
  nlohmann::json j;
  j["system"] = o.system;
  j["axis"] = "single (mass on n identical isolators, base motion along their axis)";
  j["isolators"] = sys.isolators;
  j["input_grms"] = lin.input_grms;
  j["psd_breakpoints"] = nlohmann::json::array();
  for (const PsdBreakpoint& b : psd.breakpoints())
    j["psd_breakpoints"].push_back({{"frequency_hz", b.frequency_hz}, {"g2_per_Hz", b.level}});
  j["method"] = "equivalent-linearisation: Caughey average of the first-harmonic k(Z) over a Rayleigh amplitude";
  j["converged"] = true;
  j["status"] = to_string(lin.status);
  if (!lin.message.empty()) j["message"] = lin.message;
  const nlohmann::json primary = state_json(s, sys.isolators);
  for (auto it = primary.begin(); it != primary.end(); ++it) j[it.key()] = it.value();
  j["solutions"] = nlohmann::json::array();
  for (const EquivalentState& e : lin.solutions) j["solutions"].push_back(state_json(e, sys.isolators));
  j["sigma_evaluations"] = lin.sigma_evaluations;
  std::string mc_csv;
  if (mc.ok()) {
    const double tol = 0.05;
    const bool gaussian = std::abs(mc.kurtosis - 3.0) <= 0.5;
    const double e_acc = s.response_grms / mc.response_grms.value - 1.0;
    const double e_def = s.rms_deflection_m / mc.rms_deflection_m.value - 1.0;
    j["monte_carlo"] = {{"response_grms", mc.response_grms.value},
                        {"response_grms_ci95", {mc.response_grms.ci95_low, mc.response_grms.ci95_high}},
                        {"rms_deflection_m", mc.rms_deflection_m.value},
                        {"rms_deflection_m_ci95", {mc.rms_deflection_m.ci95_low, mc.rms_deflection_m.ci95_high}},
                        {"input_grms", mc.input_grms.value},
                        {"input_grms_ci95", {mc.input_grms.ci95_low, mc.input_grms.ci95_high}},
                        {"response_grms_in_band", mc.response_grms_in_band.value},
                        {"rms_deflection_in_band_m", mc.rms_deflection_in_band_m.value},
                        {"rms_deflection_in_band_m_ci95",
                         {mc.rms_deflection_in_band_m.ci95_low, mc.rms_deflection_in_band_m.ci95_high}},
                        {"deflection_mean_square_shares", band_shares(mc.deflection_band_shares)},
                        {"acceleration_mean_square_shares", band_shares(mc.acceleration_band_shares)},
                        {"kurtosis", mc.kurtosis},
                        {"peak_deflection_m", mc.peak_deflection_m},
                        {"realisations", mc.realisations},
                        {"seed", o.seed},
                        {"sample_rate_hz", mc.sample_rate_hz},
                        {"record_seconds", mc.record_seconds},
                        {"transient_seconds", mc.transient_seconds},
                        {"seconds", mc.seconds}};
    const double below = mc.deflection_band_shares[0];
    j["comparison"] = {{"response_grms_error", e_acc},
                       {"rms_deflection_error", e_def},
                       {"response_grms_in_band_error", s.response_grms / mc.response_grms_in_band.value - 1.0},
                       {"rms_deflection_in_band_error", s.rms_deflection_m / mc.rms_deflection_in_band_m.value - 1.0},
                       {"drift_note", below > kDriftShare
                                          ? fmt::format("{:.0f} % of the Monte Carlo deflection's mean square lies "
                                                        "below the input band (the slow drift of the isolators' "
                                                        "offset), which no linear system driven by this input can "
                                                        "produce",
                                                        100.0 * below)
                                          : std::string()},
                       {"near_gaussian", gaussian},
                       {"within_5_percent", std::abs(e_acc) <= tol && std::abs(e_def) <= tol},
                       {"note", gaussian ? "kurtosis within 3 +- 0.5: the linearisation is expected within 5 %"
                                         : "kurtosis outside 3 +- 0.5: the response is not Gaussian, the "
                                           "linearisation's Rayleigh assumption does not hold"}};
    mc_csv = "frequency_hz,input_g2_per_Hz,response_g2_per_Hz,deflection_m2_per_Hz\n";
    for (std::size_t i = 0; i < mc.frequency_hz.size(); ++i)
      mc_csv += fmt::format("{},{},{},{}\n", number(mc.frequency_hz[i]), number(mc.input_g2_per_Hz[i]),
                            number(mc.response_g2_per_Hz[i]), number(mc.deflection_m2_per_Hz[i]));
  }

  // Staged beside DIR, then moved in file by file: DIR never holds a part of this run's output.
  const fs::path stage = parent / fmt::format(".{}.random-staging.{}", dir.filename().string(), ::getpid());
  fs::remove_all(stage, ec);
  fs::create_directories(stage, ec);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{stage};
  std::vector<std::string> files;
  auto stage_text = [&](const std::string& name, const std::string& text) {
    io::write_file_atomically((stage / name).string(), text);
    files.push_back(name);
  };
  stage_text("psd.csv", csv);
  if (mc.ok()) stage_text("psd_monte_carlo.csv", mc_csv);
  stage_text("summary.json", j.dump(2) + "\n");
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
    d.title = fmt::format("deflection: RMS {:.4g} mm linearised{}", 1e3 * s.rms_deflection_m,
                          mc.ok() ? fmt::format(", {:.4g} mm Monte Carlo (kurtosis {:.2f})",
                                                1e3 * mc.rms_deflection_m.value, mc.kurtosis) : "");
    d.xlabel = "frequency [Hz]";
    d.ylabel = "deflection PSD [m^2/Hz]";
    d.logx = d.logy = true;
    d.series.push_back(make_series("equivalent linearisation", lin.frequency_hz, lin.deflection_m2_per_Hz, false,
                                   false, 1, 1));
    if (mc.ok()) {
      p.series.push_back(make_series(fmt::format("response, Monte Carlo ({} realisations, Welch)", mc.realisations),
                                     mc.frequency_hz, mc.response_g2_per_Hz, true, false, 1, 2));
      d.series.push_back(make_series("Monte Carlo", mc.frequency_hz, mc.deflection_m2_per_Hz, true, false, 1, 2));
    }
    write_svg((stage / "psd.svg").string(), {p, d});
    files.push_back("psd.svg");
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--out {}: cannot create the folder", o.out));
  for (const auto& f : files) {
    fs::rename(stage / f, dir / f, ec);
    if (ec) throw InputError(fmt::format("cannot write {}: {}", (dir / f).string(), ec.message()));
  }

  fmt::print("input {:.4g} Grms; linearised ({}): response {:.4g} Grms, RMS deflection {:.4g} mm (3 sigma {:.4g} mm), "
             "k_eq {:.4g} N/m per isolator, eta_eq {:.4g}, resonance {:.4g} Hz\n",
             lin.input_grms, to_string(lin.status), s.response_grms, 1e3 * s.rms_deflection_m,
             3e3 * s.rms_deflection_m, s.k_eq, s.eta_eq, s.resonance_hz);
  if (mc.ok())
    fmt::print("Monte Carlo ({} realisations, {:.1f} s): response {:.4g} Grms [{:.4g}, {:.4g}], RMS deflection {:.4g} "
               "mm [{:.4g}, {:.4g}], kurtosis {:.3f}; linearised - MC: {:+.1f} % acceleration, {:+.1f} % deflection\n",
               mc.realisations, mc.seconds, mc.response_grms.value, mc.response_grms.ci95_low,
               mc.response_grms.ci95_high, 1e3 * mc.rms_deflection_m.value, 1e3 * mc.rms_deflection_m.ci95_low,
               1e3 * mc.rms_deflection_m.ci95_high, mc.kurtosis,
               100.0 * (s.response_grms / mc.response_grms.value - 1.0),
               100.0 * (s.rms_deflection_m / mc.rms_deflection_m.value - 1.0));
  if (mc.ok() && mc.deflection_band_shares[0] > kDriftShare)
    fmt::print("Monte Carlo: {:.0f} % of the deflection's mean square lies below the input band (drift of the "
               "isolators' offset; no linear system driven by this input has it); in the band: RMS deflection {:.4g} "
               "mm, linearised - MC {:+.1f} %\n",
               100.0 * mc.deflection_band_shares[0], 1e3 * mc.rms_deflection_in_band_m.value,
               100.0 * (s.rms_deflection_m / mc.rms_deflection_in_band_m.value - 1.0));
  fmt::print("wrote {}/{}\n", o.out, fmt::join(files, ", "));
  return kOk;
}

Registration reg{Command{
    "random",
    "Response to a base-acceleration PSD by equivalent linearisation, with an optional Monte Carlo reference",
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
      sub.footer("Single-axis systems only. Exit 3 on a bad PSD file, system or a PSD that drives the model beyond "
                 "its validity, 4 when there is no self-consistent response (unbounded); nothing is written then.");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
