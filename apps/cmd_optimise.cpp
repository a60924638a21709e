// wri optimise: a worked design problem (README "wri optimise"). A payload of mass m sits on n
// identical isolators taken from a catalogue model whose backbone is scaled in force by s (every
// stiffness and slip force times s: the same isolator family in a bigger or smaller size), with an
// extra static preload P [N] on the set on top of the weight. Choose n (from a list: a loop),
// s and P (NLopt, COBYLA) to
//
//   minimise   max over the levels of the peak absolute transmissibility |X/Y| over the band
//              (for harmonic base motion |X/Y| is also the peak acceleration ratio |a_mass / a_base|),
//              from the iterative solver in robust mode (first-harmonic k(Z), stable solutions,
//              peak refined between grid points: iterative::summarize)
//   subject to static deflection u_s <= sag_max, where n F_b,s(u_s) = m g + P, and
//              isolation onset (|T| < 1 from there to the band's end) <= isolation_onset_max_hz
//              at every level.
//
// The operating point u_s enters the dynamics as the system's preload (it matters for isolators with
// a polynomial spring, modified Masing; Masing's rule makes the Jenkins elements independent of it).
// For each n a coarse scan of (s, P) picks the start of COBYLA, so a second basin found by the scan is
// not lost. Identical isolators in parallel act as one of scale n s, so the count matters through
// the scale range (a catalogue family spans a few sizes); ties go to the fewest isolators. Every evaluation goes to the history CSV; the best feasible design is written as a system
// file that `wri sweep` reads.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <tuple>
#include <limits>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "command.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/iterative/iterative.hpp"

namespace wri::app {
/// Output paths exist, are writable and are not inputs (apps/main.cpp); throws InputError.
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::string>& inputs);
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// The objective of a design whose peak is unbounded (the response reaches the top of the
/// amplitude grid: an undamped stuck or slipping resonance) or that converged nowhere.
constexpr double kUnboundedPeak = 1e3;
/// Counts whose best peaks differ by less than this fraction are a tie, won by the fewer isolators.
constexpr double kCountTieTolerance = 1e-3;
constexpr double kStandardGravity = 9.80665;  // m/s^2 per g: base_accel_g levels
/// Constraint value standing for "never isolates inside the band".
constexpr double kNoIsolation = 1e3;

struct Spec {
  std::string name;
  std::shared_ptr<const MasingModel> catalogue;
  std::string catalogue_path;
  double mass_kg = 0.0, viscous = 0.0, gravity = 9.80665;
  std::vector<int> counts;
  double scale_min = 0.0, scale_max = 0.0, preload_min = 0.0, preload_max = 0.0;
  double f_from = 0.0, f_to = 0.0;
  int frequencies = 200;
  std::vector<double> levels_m_per_s2;
  double sag_max = 0.0, onset_max_hz = 0.0;
  int max_evaluations = 120;  ///< COBYLA evaluations per isolator count
  int scan_scales = 7, scan_preloads = 3;
  int nodes_per_decade = iterative::Options{}.nodes_per_decade;
};

struct SpecReader {
  const std::string& file;
  [[noreturn]] void fail(const std::string& where, const std::string& msg) const {
    if (where.empty()) throw InputError(fmt::format("{}: {}", file, msg));
    throw InputError(fmt::format("{}: at {}: {}", file, where, msg));
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, fmt::format("expected a number, got {}", v.dump()));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(where, "expected a finite number");
    return x;
  }
  double positive(const json& j, const std::string& key) const {
    if (!j.contains(key)) fail("", fmt::format("missing key '{}'", key));
    const double x = number(j.at(key), key);
    if (!(x > 0.0)) fail(key, fmt::format("must be > 0, got {}", x));
    return x;
  }
  /// [lo, hi] with lo <= hi; lo > 0 when `positive`, >= 0 otherwise.
  std::pair<double, double> range(const json& j, const std::string& key, bool positive) const {
    if (!j.contains(key)) fail("", fmt::format("missing key '{}' ([min, max])", key));
    const json& v = j.at(key);
    if (!v.is_array() || v.size() != 2) fail(key, fmt::format("expected [min, max], got {}", v.dump()));
    const double lo = number(v[0], key + "[0]"), hi = number(v[1], key + "[1]");
    if (positive ? !(lo > 0.0) : !(lo >= 0.0)) fail(key + "[0]", fmt::format("must be {} 0, got {}", positive ? ">" : ">=", lo));
    if (!(hi >= lo)) fail(key + "[1]", fmt::format("must be >= {}[0] = {}, got {}", key, lo, hi));
    return {lo, hi};
  }
  int whole(const json& j, const std::string& key, int fallback, int lo, int hi) const {
    if (!j.contains(key)) return fallback;
    const double x = number(j.at(key), key);
    if (x != std::floor(x) || x < lo || x > hi) fail(key, fmt::format("must be a whole number in [{}, {}], got {}", lo, hi, x));
    return static_cast<int>(x);
  }
};

Spec read_spec(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the spec file", path));
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  const SpecReader r{path};
  if (!j.is_object()) r.fail("", "expected a JSON object");
  static const char* keys[] = {"name", "description", "comment", "isolator", "mass_kg", "viscous_Ns_per_m",
                               "gravity_m_per_s2", "isolator_counts", "scale", "preload_N", "band_hz", "frequencies",
                               "base_accel_g", "sag_max_m", "isolation_onset_max_hz", "max_evaluations",
                               "scan", "nodes_per_decade"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find_if(std::begin(keys), std::end(keys), [&](const char* k) { return it.key() == k; }) == std::end(keys))
      r.fail(it.key(), fmt::format("unknown key '{}'", it.key()));
  Spec s;
  s.name = j.contains("name") && j.at("name").is_string() ? j.at("name").get<std::string>() : fs::path(path).stem().string();
  const std::string base_dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path().string() : ".";

  if (!j.contains("isolator")) r.fail("", "missing key 'isolator' (the catalogue isolator: a model or system file, or a model object)");
  IsolatorModelPtr iso;
  const json& ij = j.at("isolator");
  if (ij.is_string()) {
    fs::path p = ij.get<std::string>();
    if (p.is_relative()) p = fs::path(base_dir) / p;
    s.catalogue_path = p.string();
    iso = io::read_isolator(p.string());
  } else if (ij.is_object()) {
    iso = io::isolator_from_json(ij, path, "isolator", base_dir);
  } else {
    r.fail("isolator", "expected a file path or a model object");
  }
  s.catalogue = std::dynamic_pointer_cast<const MasingModel>(iso);
  if (!s.catalogue)
    r.fail("isolator", fmt::format("is a {} model; the backbone scaling needs a Masing-family model (masing, bilinear, "
                                   "jenkins, modified_masing)",
                                   iso->kind()));

  s.mass_kg = r.positive(j, "mass_kg");
  if (j.contains("viscous_Ns_per_m")) {
    s.viscous = r.number(j.at("viscous_Ns_per_m"), "viscous_Ns_per_m");
    if (!(s.viscous >= 0.0)) r.fail("viscous_Ns_per_m", fmt::format("must be >= 0, got {}", s.viscous));
  }
  if (j.contains("gravity_m_per_s2")) s.gravity = r.positive(j, "gravity_m_per_s2");

  if (!j.contains("isolator_counts")) r.fail("", "missing key 'isolator_counts' (the allowed numbers of isolators)");
  const json& c = j.at("isolator_counts");
  if (!c.is_array() || c.empty()) r.fail("isolator_counts", "expected a non-empty array of whole numbers >= 1");
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::string where = fmt::format("isolator_counts[{}]", i);
    const double n = r.number(c[i], where);
    if (n != std::floor(n) || n < 1 || n > 1000) r.fail(where, fmt::format("must be a whole number in [1, 1000], got {}", n));
    s.counts.push_back(static_cast<int>(n));
  }
  std::tie(s.scale_min, s.scale_max) = r.range(j, "scale", true);
  std::tie(s.preload_min, s.preload_max) = r.range(j, "preload_N", false);
  std::tie(s.f_from, s.f_to) = r.range(j, "band_hz", true);
  if (!(s.f_to > s.f_from)) r.fail("band_hz[1]", "must be > band_hz[0]");
  s.frequencies = r.whole(j, "frequencies", s.frequencies, 3, 100000);
  if (!j.contains("base_accel_g")) r.fail("", "missing key 'base_accel_g' (the vibration levels, in g)");
  const json& l = j.at("base_accel_g");
  if (!l.is_array() || l.empty()) r.fail("base_accel_g", "expected a non-empty array of accelerations in g");
  for (std::size_t i = 0; i < l.size(); ++i) {
    const std::string where = fmt::format("base_accel_g[{}]", i);
    const double g = r.number(l[i], where);
    if (!(g > 0.0)) r.fail(where, fmt::format("must be > 0, got {}", g));
    s.levels_m_per_s2.push_back(g * kStandardGravity);
  }
  s.sag_max = r.positive(j, "sag_max_m");
  s.onset_max_hz = r.positive(j, "isolation_onset_max_hz");
  s.max_evaluations = r.whole(j, "max_evaluations", s.max_evaluations, 1, 100000);
  s.nodes_per_decade = r.whole(j, "nodes_per_decade", s.nodes_per_decade, 5, 1000);
  if (j.contains("scan")) {
    const json& sc = j.at("scan");
    if (!sc.is_array() || sc.size() != 2) r.fail("scan", "expected [scales, preloads]: the coarse scan's points per variable");
    for (int k = 0; k < 2; ++k) {
      const std::string where = fmt::format("scan[{}]", k);
      const double v = r.number(sc[std::size_t(k)], where);
      if (v != std::floor(v) || v < 1 || v > 1000) r.fail(where, fmt::format("must be a whole number in [1, 1000], got {}", v));
      (k == 0 ? s.scan_scales : s.scan_preloads) = static_cast<int>(v);
    }
  }
  return s;
}

MasingModel scaled(const MasingModel& m, double s) {
  std::vector<JenkinsElement> el = m.elements();
  for (JenkinsElement& e : el) {
    e.k *= s;
    e.slip_force *= s;
  }
  const auto p = m.poly();
  return MasingModel(std::array<double, 3>{p[0] * s, p[1] * s, p[2] * s}, std::move(el));
}

/// u >= 0 with n F_b(u) = load (bisection on the monotone backbone); infinity when the backbone
/// never carries the load.
double static_deflection(const MasingModel& m, int n, double load) {
  const auto f = [&](double u) { return n * m.backbone_force(u) - load; };
  double hi = m.characteristic_displacement();
  for (int i = 0; f(hi) < 0.0; ++i) {
    if (i > 200 || !std::isfinite(hi)) return kInf;
    hi *= 2.0;
  }
  double lo = 0.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Evaluation {
  int isolators = 0;
  double scale = 0.0, preload_N = 0.0;
  double sag_m = kInf;
  double onset_hz = kInf;  ///< largest isolation onset over the levels; inf: no isolation in the band
  double peak = kInf;      ///< largest peak |T| over the levels; inf: unbounded or nothing converged
  double peak_hz = 0.0;
  double peak_level = 0.0;  ///< the base acceleration [m/s^2] of the level whose peak is `peak`
  std::string phase;
  bool feasible(const Spec& s) const { return sag_m <= s.sag_max && onset_hz <= s.onset_max_hz && std::isfinite(peak); }
  double objective() const { return std::isfinite(peak) ? peak : kUnboundedPeak; }
};

System design_system(const Spec& s, int n, double scale, double preload_N, double& sag) {
  auto model = std::make_shared<const MasingModel>(scaled(*s.catalogue, scale));
  sag = static_deflection(*model, n, s.mass_kg * s.gravity + preload_N);
  System sys;
  sys.name = s.name + "-optimum";
  sys.mass_kg = s.mass_kg;
  sys.isolators = n;
  sys.viscous_Ns_per_m = s.viscous;
  sys.preload_m = std::isfinite(sag) ? -sag : 0.0;  // compression is negative
  sys.isolator = model;
  return sys;
}

Evaluation evaluate(const Spec& s, int n, double scale, double preload_N) {
  Evaluation e;
  e.isolators = n;
  e.scale = scale;
  e.preload_N = preload_N;
  const System sys = design_system(s, n, scale, preload_N, e.sag_m);
  if (!std::isfinite(e.sag_m)) return e;
  iterative::Options opt;
  opt.nodes_per_decade = s.nodes_per_decade;
  const iterative::IterativeSolver solver(sys, Definition::FirstHarmonic, opt);
  std::vector<double> f(static_cast<std::size_t>(s.frequencies));
  for (int i = 0; i < s.frequencies; ++i) f[std::size_t(i)] = s.f_from * std::pow(s.f_to / s.f_from, i / double(s.frequencies - 1));
  double peak = 0.0, onset = 0.0;
  for (double a : s.levels_m_per_s2) {
    const iterative::LevelSweep sw = iterative::sweep(solver, iterative::Excitation::base_acceleration(a), f);
    const iterative::LevelSummary sum = iterative::summarize(solver, sw);
    if (!sum.has_peak || sum.peak_unbounded) {
      peak = kInf;
    } else if (sum.peak_response > peak) {
      peak = sum.peak_response;
      e.peak_hz = sum.peak_frequency_hz;
      e.peak_level = a;
    }
    onset = std::max(onset, sum.has_isolation_onset ? (sum.isolation_at_start ? s.f_from : sum.isolation_onset_hz) : kInf);
  }
  e.peak = peak;
  e.onset_hz = onset;
  return e;
}

struct Run {
  const Spec& spec;
  int n = 0;
  std::vector<Evaluation>& history;
  Evaluation& best;  ///< best feasible so far (isolators == 0: none)
  Evaluation add(double scale, double preload, const char* phase) {
    Evaluation e = evaluate(spec, n, scale, preload);
    e.phase = phase;
    history.push_back(e);
    if (e.feasible(spec) && (best.isolators == 0 || e.peak < best.peak)) best = e;
    return e;
  }
};

/// The two constraints as c <= 0, scaled to order one.
double sag_constraint(const Evaluation& e, const Spec& s) {
  return std::isfinite(e.sag_m) ? e.sag_m / s.sag_max - 1.0 : kNoIsolation;
}
double onset_constraint(const Evaluation& e, const Spec& s) {
  return std::isfinite(e.onset_hz) ? e.onset_hz / s.onset_max_hz - 1.0 : kNoIsolation;
}

struct CobylaState {
  Run* run;
  double x_last[2] = {kInf, kInf};
  Evaluation last;
  const Evaluation& at(const double* x) {
    if (x[0] != x_last[0] || x[1] != x_last[1]) {  // NLopt asks objective and constraints at the same x
      last = run->add(std::exp(x[0]), x[1], "cobyla");
      x_last[0] = x[0];
      x_last[1] = x[1];
    }
    return last;
  }
};

double cobyla_objective(unsigned, const double* x, double*, void* data) {
  return static_cast<CobylaState*>(data)->at(x).objective();
}
double cobyla_sag(unsigned, const double* x, double*, void* data) {
  auto* st = static_cast<CobylaState*>(data);
  return sag_constraint(st->at(x), st->run->spec);
}
double cobyla_onset(unsigned, const double* x, double*, void* data) {
  auto* st = static_cast<CobylaState*>(data);
  return onset_constraint(st->at(x), st->run->spec);
}

/// NLopt's result in words (the C++ API throws for the failures; those are caught by the caller).
std::string nlopt_result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "max_evaluations reached";
    case nlopt::MAXTIME_REACHED: return "maxtime reached";
    default: return fmt::format("nlopt code {}", static_cast<int>(r));
  }
}

std::string history_csv(const std::vector<Evaluation>& h, const Spec& s) {
  std::string out =
      "evaluation,phase,isolators,scale,preload_N,static_deflection_m,isolation_onset_hz,peak_transmissibility,"
      "peak_frequency_hz,feasible\n";
  const auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string(); };
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Evaluation& e = h[i];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", i + 1, e.phase, e.isolators, num(e.scale), num(e.preload_N),
                       num(e.sag_m), num(e.onset_hz), num(e.peak), std::isfinite(e.peak) ? num(e.peak_hz) : "",
                       e.feasible(s) ? "true" : "false");
  }
  return out;
}

struct OptimiseCli {
  std::string spec;
  std::string history;
  std::string out;
};

int run(const OptimiseCli& o) {
  const Spec s = read_spec(o.spec);
  const std::string stem = fs::path(o.spec).stem().string();
  const std::string history_path = o.history.empty() ? stem + ".history.csv" : o.history;
  const std::string out_path = o.out.empty() ? stem + ".optimum.json" : o.out;
  {
    std::vector<std::string> inputs{o.spec};
    if (!s.catalogue_path.empty()) inputs.push_back(s.catalogue_path);
    check_outputs({{"--history", history_path}, {"--out", out_path}}, inputs);
  }
  std::vector<Evaluation> history;
  std::vector<Evaluation> per_count;  // the best feasible design of each count that has one
  const double ls_min = std::log(s.scale_min), ls_max = std::log(s.scale_max);
  for (int n : s.counts) {
    Evaluation best_n;
    Run run{s, n, history, best_n};
    // Coarse scan: the start of COBYLA is its best point (feasible first, then lowest objective).
    Evaluation start;
    bool have_start = false;
    const auto better = [&](const Evaluation& a, const Evaluation& b) {
      if (a.feasible(s) != b.feasible(s)) return a.feasible(s);
      if (a.feasible(s)) return a.peak < b.peak;
      return std::max(sag_constraint(a, s), onset_constraint(a, s)) < std::max(sag_constraint(b, s), onset_constraint(b, s));
    };
    for (int i = 0; i < s.scan_scales; ++i)
      for (int k = 0; k < s.scan_preloads; ++k) {
        const double ls = s.scan_scales == 1 ? 0.5 * (ls_min + ls_max) : ls_min + (ls_max - ls_min) * i / (s.scan_scales - 1);
        const double p = s.scan_preloads == 1 ? s.preload_min
                                              : s.preload_min + (s.preload_max - s.preload_min) * k / (s.scan_preloads - 1);
        const Evaluation e = run.add(std::exp(ls), p, "scan");
        if (!have_start || better(e, start)) start = e;
        have_start = true;
      }
    std::string outcome = "no COBYLA run (the box is a point)";
    if (ls_max > ls_min || s.preload_max > s.preload_min) {
      nlopt::opt opt(nlopt::LN_COBYLA, 2);
      opt.set_lower_bounds({ls_min, s.preload_min});
      opt.set_upper_bounds({ls_max, s.preload_max});
      CobylaState st{&run, {kInf, kInf}, Evaluation{}};
      opt.set_min_objective(cobyla_objective, &st);
      opt.add_inequality_constraint(cobyla_sag, &st, 1e-6);
      opt.add_inequality_constraint(cobyla_onset, &st, 1e-6);
      opt.set_xtol_rel(1e-4);
      opt.set_maxeval(s.max_evaluations);
      const double span_p = s.preload_max - s.preload_min;
      opt.set_initial_step({std::max(0.1 * (ls_max - ls_min), 1e-6), std::max(0.1 * span_p, 1e-9)});
      std::vector<double> x{std::log(start.scale), start.preload_N};
      double f = 0.0;
      try {
        outcome = nlopt_result_text(opt.optimize(x, f));
      } catch (const nlopt::roundoff_limited&) {
        outcome = "stopped by roundoff (the best point so far is kept)";
      } catch (const std::exception& e) {
        outcome = fmt::format("NLopt failed: {} (the best point so far is kept)", e.what());
      }
    }
    if (best_n.isolators != 0) {
      fmt::print("n = {}: best peak |T| = {:.5g} at {:.4g} Hz (at the {:.4g} g level), scale {:.5g}, preload {:.4g} N, "
                 "sag {:.4g} mm, isolation from {:.4g} Hz; COBYLA: {}\n",
                 n, best_n.peak, best_n.peak_hz, best_n.peak_level / kStandardGravity, best_n.scale, best_n.preload_N,
                 best_n.sag_m * 1e3, best_n.onset_hz, outcome);
      per_count.push_back(best_n);
    } else {
      fmt::print("n = {}: no feasible design (sag <= {:.4g} mm and isolation from <= {:.4g} Hz with a bounded "
                 "peak); COBYLA: {}\n",
                 n, s.sag_max * 1e3, s.onset_max_hz, outcome);
    }
  }
  write_output(history_path, history_csv(history, s));
  // n identical isolators at scale s act as one of scale n s, so several counts often reach the same
  // optimum: take the fewest isolators whose peak is within kCountTieTolerance of the lowest.
  Evaluation best;
  if (!per_count.empty()) {
    const double lowest = std::min_element(per_count.begin(), per_count.end(), [](const Evaluation& a, const Evaluation& b) {
                            return a.peak < b.peak;
                          })->peak;
    for (const Evaluation& e : per_count)
      if (e.peak <= lowest * (1.0 + kCountTieTolerance) && (best.isolators == 0 || e.isolators < best.isolators)) best = e;
  }
  if (best.isolators == 0) {
    fmt::print(stderr, "wri optimise: error: no feasible design in {} evaluations; history in {}\n", history.size(),
               history_path);
    return kNotConverged;
  }
  double sag = 0.0;
  const System sys = design_system(s, best.isolators, best.scale, best.preload_N, sag);
  json j;
  j["name"] = sys.name;
  j["description"] = fmt::format(
      "wri optimise {}: {} isolators, backbone scale {:.6g}, preload {:.6g} N (static deflection {:.6g} m under "
      "weight + preload); peak |T| {:.6g} at {:.6g} Hz (at the {:.6g} g level) over {}-{} Hz, isolation from {:.6g} "
      "Hz",
      fs::path(o.spec).filename().string(), best.isolators, best.scale, best.preload_N, sag, best.peak, best.peak_hz,
      best.peak_level / kStandardGravity, s.f_from, s.f_to, best.onset_hz);
  j["mass_kg"] = sys.mass_kg;
  j["isolators"] = sys.isolators;
  j["viscous_Ns_per_m"] = sys.viscous_Ns_per_m;
  j["preload_m"] = sys.preload_m;
  j["isolator"] = io::isolator_to_json(*sys.isolator);
  write_output(out_path, j.dump(2) + "\n");
  fmt::print("optimum: {} isolators, scale {:.6g}, preload {:.6g} N: peak |T| = {:.6g} at {:.6g} Hz (at the {:.4g} g "
             "level) ({} evaluations); system file {}, history {}\n",
             best.isolators, best.scale, best.preload_N, best.peak, best.peak_hz, best.peak_level / kStandardGravity,
             history.size(), out_path, history_path);
  return kOk;
}

const Registration registration{Command{
    "optimise", "design optimisation (NLopt): isolator count, backbone scale and preload for the lowest peak |T|",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<OptimiseCli>();
      sub.add_option("spec", o->spec, "design spec JSON (README \"wri optimise\")")->required();
      sub.add_option("--history", o->history, "evaluation history CSV (default: SPEC-stem.history.csv)");
      sub.add_option("--out", o->out, "optimum as a system file for wri sweep (default: SPEC-stem.optimum.json)");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
