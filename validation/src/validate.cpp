// run_validation(): every section of the validation report. See report.hpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <fmt/core.h>

#include "wri/calibration/identification.hpp"
#include "wri/core/bouc_wen.hpp"
#include "wri/core/masing.hpp"
#include "wri/core/steady_loop.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/iterative/sweep.hpp"
#include "wri/ruzicka/dimensionless.hpp"
#include "wri/ruzicka/solver.hpp"
#include "wri/validation/canister_validation.hpp"
#include "wri/validation/random_validation.hpp"
#include "wri/validation/report.hpp"

namespace wri::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;

// Gates.
constexpr double kGateIterativeHbm1 = 1e-8;  // iterative = HBM(H = 1), relative |T|
constexpr double kGateHbmShooting = 2e-3;    // HBM converged = shooting, peak |T|, 0.2 %
constexpr double kGateRuzickaForm = 1e-12;   // Ruzicka = its own closed form
constexpr double kClosedForm = 1e-12;        // library value = closed-form formula
constexpr double kHalfDigit5 = 0.5e-5;       // docs/design.md quotes 5 decimals: half a unit of the last
// HBM H = 1 on smooth laws (Bouc-Wen): the AFT's loop quadrature converges as 1/N^2; at the default
// 256 samples it differs from the exact describing function by ~7e-5 in |T| near resonance.
constexpr int kH1SmoothSamples = 1 << 14;
// Reported (not gated) thresholds, from the thesis's own uncertainty (see level_section()).
constexpr double kStickSlipReading = 0.05;                        // eq. 6.6: k_slip ~ 5 N/mm read to one digit
constexpr double kModalSpread = (49.06 - 48.38 + 0.125) / 48.38;  // Table 6.2 spread + one bin

// Settings of one run (quick or full).
struct Settings {
  bool quick = false;
  int grid_points = 0;       // geometric part of each cross-check grid
  int peak_points = 0;       // linear points added around the resonance
  int hbm_harmonics = 0;     // "HBM converged"
  int h1_samples = 1 << 17;  // HBM H = 1 against the iterative solver (Jenkins corners: 1/N^2)
  ShootingOptions shooting;
  int bw_shooting_points = 0;  // bouc-wen-benchmark: shooting only around the peak (0.4-0.6 s a point)
  std::vector<double> map_N, map_psi;
  int map_beta_points = 0, map_harmonics = 0;
  int family_points = 0;
  int level_count = 0, level_freq_points = 0;
  std::vector<double> secant_levels_m;
  int kz_points = 0;
};

Settings make_settings(bool quick) {
  Settings s;
  s.quick = quick;
  if (quick) {
    s.grid_points = 14;
    s.peak_points = 5;
    s.hbm_harmonics = 15;
    s.shooting.step_tolerance = 1e-9;
    s.shooting.periodicity_tolerance = 1e-7;
    s.bw_shooting_points = 3;
    s.map_N = {2, 11, 30};
    s.map_psi = {1.2, 2, 4};
    s.map_beta_points = 16;
    s.map_harmonics = 7;
    s.family_points = 200;
    s.level_count = 10;
    s.level_freq_points = 200;
    s.secant_levels_m = {0.05e-3, 0.2e-3};
    s.kz_points = 40;
  } else {
    s.grid_points = 90;
    s.peak_points = 25;
    s.hbm_harmonics = 15;
    s.bw_shooting_points = 9;
    s.map_N = {1, 2, 5, 11, 20, 50};
    s.map_psi = {0.9, 1.2, 1.6, 2, 3, 4, 6, 8};
    s.map_beta_points = 50;
    s.map_harmonics = 15;
    s.family_points = 600;
    s.level_count = 30;
    s.level_freq_points = 600;
    s.secant_levels_m = {0.02e-3, 0.05e-3, 0.1e-3, 0.2e-3, 0.5e-3};
    s.kz_points = 80;
  }
  return s;
}

std::string g4(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("–"); }
std::string g6(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string("–"); }
std::string e2(double v) { return std::isfinite(v) ? fmt::format("{:.2e}", v) : std::string("–"); }
std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:+.2f} %", 100 * v) : std::string("–"); }

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

std::vector<double> merged_grid(std::vector<double> a, const std::vector<double>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  std::vector<double> out;
  for (double f : a)
    if (out.empty() || f > out.back() * (1 + 1e-9)) out.push_back(f);
  return out;
}

FigureSeries series_of(const MethodCurve& c, std::string title, bool dashed = false, bool points = false) {
  FigureSeries s;
  s.title = std::move(title);
  s.x = c.frequency_hz;
  s.y = c.value;
  s.dashed = dashed;
  s.points = points;
  return s;
}

// The resonance of a robust iterative sweep (refined by summarize()).
struct IterPeak {
  bool found = false;
  double f = kNaN, value = kNaN;
  bool unbounded = false;
};
IterPeak iterative_peak(const iterative::IterativeSolver& solver, const Excitation& e, const std::vector<double>& f) {
  const iterative::LevelSweep sw = iterative::sweep(solver, e, f);
  const iterative::LevelSummary s = iterative::summarize(solver, sw);
  IterPeak p;
  p.found = s.has_peak;
  p.f = s.peak_frequency_hz;
  p.value = s.peak_response;
  p.unbounded = s.peak_unbounded;
  return p;
}

// Peak of a function already evaluated on a grid (v[i] at grid[i], NaN where it failed): the
// best grid point, then golden-section search between its neighbours with further evaluations.
template <class Eval>
PeakEstimate golden_peak_from(Eval&& eval, const std::vector<double>& grid, const std::vector<double>& v,
                              int iterations = 30) {
  std::size_t best = grid.size();
  for (std::size_t i = 0; i < grid.size() && i < v.size(); ++i)
    if (std::isfinite(v[i]) && (best == grid.size() || v[i] > v[best])) best = i;
  PeakEstimate p;
  if (best == grid.size()) return p;
  p = {true, grid[best], v[best]};
  double a = grid[best > 0 ? best - 1 : 0], b = grid[std::min(best + 1, grid.size() - 1)];
  const auto val = [&](double x) {
    const double y = eval(x);
    return std::isfinite(y) ? y : -std::numeric_limits<double>::infinity();
  };
  const double gr = (std::sqrt(5.0) - 1) / 2;
  double c = b - gr * (b - a), d = a + gr * (b - a);
  double fc = val(c), fd = val(d);
  for (int k = 0; k < iterations; ++k) {
    if (fc > fd)
      b = d, d = c, fd = fc, c = b - gr * (b - a), fc = val(c);
    else
      a = c, c = d, fc = fd, d = a + gr * (b - a), fd = val(d);
  }
  const double x = fc > fd ? c : d, y = std::max(fc, fd);
  if (y > p.value) p = {true, x, y};
  return p;
}

// Peak of a function of frequency: the grid's best point, then golden-section search between its
// neighbours (evaluations that fail return NaN and are treated as -infinity).
template <class Eval>
PeakEstimate golden_peak(Eval&& eval, const std::vector<double>& grid, int iterations = 24) {
  std::vector<double> v(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) v[i] = eval(grid[i]);
  return golden_peak_from(eval, grid, v, iterations);
}

std::string check_table(const std::vector<Check>& checks) {
  std::string t = "| check | value | threshold | gated | pass | what |\n|---|---|---|---|---|---|\n";
  for (const Check& c : checks)
    t += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", c.name, e2(c.value), e2(c.threshold),
                     c.gated ? "yes" : "no (reported)", c.pass ? "yes" : "**NO**", c.description);
  return t;
}

// ---------------------------------------------------------------------------------------------

// The curves of a cross-check case, for the pairs of the matrix.
enum CurveId : int { kCurveIterative, kCurveHbm1, kCurveHbm, kCurveHbmOnShooting, kCurveShooting, kCurveRuzicka };

class Run {
 public:
  Run(const Cases& cases, const ValidationOptions& options) : m_cases(cases), m_options(options) {
    m_s = make_settings(options.quick);
  }

  ValidationReport run() {
    const auto t0 = std::chrono::steady_clock::now();
    m_report.quick = m_s.quick;
    settings();
    progress("analytic oracles");
    oracles();
    progress("Fig. 3.14 (iterative family)");
    family();
    progress("cross-check: thesis-bilinear");
    cross_case(m_cases.thesis_bilinear, "thesis-bilinear", Excitation::base_displacement(0.075e-3), 5.0, 100.0, true);
    progress("cross-check: typeB-masing23");
    cross_case(m_cases.typeB_masing23, "typeB-masing23", Excitation::base_displacement(0.1e-3), 5.0, 100.0, false);
    progress("cross-check: bouc-wen-benchmark");
    cross_case(m_cases.bouc_wen_benchmark, "bouc-wen-benchmark", Excitation::force(2.0), 10.0, 100.0, false);
    fig315();
    matrix_section();
    progress("Ruzicka error map");
    ruzicka_map();
    progress("k(Z), eta(Z) and steady loops");
    stiffness_section();
    progress("typeB-masing23 resonance versus level");
    level_section();
    progress("peak acceleration (what first-harmonic methods miss)");
    acceleration_section();
    progress("secant versus first-harmonic in Table 3.3");
    secant_section();
    progress("random vibration: equivalent linearisation against Monte Carlo");
    m_sections_back.push_back(random_vibration_section(m_cases, m_s.quick, m_report.checks));
    if (!m_cases.canister.mounts.empty()) {
      progress("rigid body: the canister (modes, sweeps against the time domain, shock)");
      m_sections_back.push_back(canister_section(m_cases.canister, m_s.quick, m_report.checks));
    }
    // Order: oracles first, then the figures, then the matrix (sections were built in run order).
    m_report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(m_report);
  }

 private:
  struct CaseResult {
    std::string name;
    Excitation excitation;
    bool base = true;
    std::vector<double> grid;
    MethodCurve iterative, hbm1, hbm, shooting, ruzicka;
    MethodCurve hbm_on_shooting;  // HBM on the shooting grid (bouc-wen: a subset)
    bool has_ruzicka = false;
    double peak_hbm = kNaN, peak_shoot = kNaN, peak_f = kNaN;
    double peak_acc = kNaN, peak_acc_f = kNaN;
    double peak_fh = kNaN, peak_fh_f = kNaN;  // HBM peak of |T1| (base) or w^2 |X1/F| (force), refined
    IterPeak iter_peak;
    std::vector<std::pair<std::string, CurveComparison>> pairs;
    // The two curves of each pair (kCurve* ids), for their refined peaks in the matrix.
    std::vector<std::pair<int, int>> pair_curves;
    double peak_f_shoot = kNaN;                 // shooting's own vertex at the HBM peak
    double ruz_peak_f = kNaN, ruz_peak = kNaN;  // Ruzicka's closed-form maximum
  };

  void progress(std::string_view what) {
    if (m_options.progress) m_options.progress(what);
  }

  void add(Check c) { m_report.checks.push_back(std::move(c)); }

  void settings() {
    auto& st = m_report.settings;
    st.emplace_back("mode", m_s.quick ? "--quick (coarser grids, fewer levels, looser shooting tolerances)" : "full");
    st.emplace_back("cross-check grids", fmt::format("{} geometric frequencies per case plus {} linear ones "
                                                     "within ±8 % of the first-harmonic resonance (±3 % for "
                                                     "bouc-wen-benchmark)",
                                                     m_s.grid_points, m_s.peak_points));
    st.emplace_back("HBM converged", fmt::format("H = {} harmonics, default samples (1024 with Jenkins elements, "
                                                 "256 otherwise), residual 1e-10, every point from the linear start",
                                                 m_s.hbm_harmonics));
    st.emplace_back("HBM H = 1 against iterative",
                    fmt::format("N = {} samples (Jenkins corners converge as 1/N^2)", m_s.h1_samples));
    st.emplace_back("shooting", fmt::format("step tolerance {:g}, periodicity tolerance {:g}; thesis-bilinear on the "
                                            "whole grid, typeB-masing23 and bouc-wen-benchmark at {} frequencies "
                                            "around the HBM peak (plus the 3 of the peak check)",
                                            m_s.shooting.step_tolerance, m_s.shooting.periodicity_tolerance,
                                            m_s.bw_shooting_points));
    std::string ns, ps;
    for (double n : m_s.map_N) ns += (ns.empty() ? "" : ", ") + g4(n);
    for (double p : m_s.map_psi) ps += (ps.empty() ? "" : ", ") + g4(p);
    st.emplace_back("Ruzicka map", fmt::format("N = {}; Psi = {}; exact peak by HBM H = {} on {} frequencies + "
                                               "golden-section refinement",
                                               ns, ps, m_s.map_harmonics, m_s.map_beta_points));
    st.emplace_back("Fig. 3.14", fmt::format("{} geometric frequencies 2-120 Hz per level", m_s.family_points));
    st.emplace_back("resonance vs level", fmt::format("{} base-acceleration levels 0.001-3 g, {} frequencies "
                                                      "5-80 Hz each",
                                                      m_s.level_count, m_s.level_freq_points));
    std::string ls;
    for (double y : m_s.secant_levels_m) ls += (ls.empty() ? "" : ", ") + g4(y * 1e3);
    st.emplace_back("secant vs first-harmonic", "typeB at Y = " + ls + " mm");
  }

  // --- analytic oracles ------------------------------------------------------------------------
  void oracles() {
    std::vector<Check> local;
    const auto push = [&](Check c) {
      local.push_back(c);
      add(std::move(c));
    };
    // Jenkins element k = 1, Y = 0.3 (docs/design.md §Jenkins element).
    struct JV {
      double a, kp, kpp;
      const char* label;
    };
    const JV jv[] = {{0.45, 0.70821, 0.28294, "0.45"},
                     {0.6, 0.5, 1 / kPi, "0.6"},
                     {1.0, 0.25232, 0.26738, "1.0"},
                     {3.0, 0.05204, 0.11459, "3.0"}};
    for (const JV& v : jv) {
      const ComplexStiffness k = jenkins_first_harmonic(JenkinsElement{1.0, 0.3}, v.a);
      const bool exact = v.a == 0.6;  // (0.5, 1/pi) are exact values
      const double err = std::max(std::abs(k.storage - v.kp), std::abs(k.loss - v.kpp));
      push(make_check(fmt::format("oracle.jenkins.a={}", v.label), err, exact ? kClosedForm : kHalfDigit5, true,
                      fmt::format("Jenkins k = 1, Y = 0.3 at a = {}: max |(k', k'') - ({}, {})| (docs/design.md; "
                                  "threshold half a unit of the quoted digits{})",
                                  v.label, g6(v.kp), g6(v.kpp), exact ? ", exact values: 1e-12" : "")));
    }
    // Caughey: bilinear with post/pre-yield ratio 0.5, x_y = 1.
    {
      const MasingModel caughey(0.5, {JenkinsElement{0.5, 0.5}});
      struct CV {
        double A, kp, kpp;
      };
      for (const CV& v : {CV{2, 0.75, 0.15915}, CV{4, 0.59775, 0.11937}}) {
        const ComplexStiffness k = caughey.complex_stiffness(v.A, Definition::FirstHarmonic).k;
        const double err = std::max(std::abs(k.storage - v.kp), std::abs(k.loss - v.kpp));
        push(make_check(fmt::format("oracle.caughey.A={}", g4(v.A)), err, kHalfDigit5, true,
                        fmt::format("Caughey bilinear, alpha = 0.5, A = {}: max |(k'/k, k''/k) - ({}, {})|", g4(v.A),
                                    g6(v.kp), g6(v.kpp))));
      }
    }
    // Masing first-harmonic and secant closed forms on the 23-element typeB model.
    {
      const auto* masing = dynamic_cast<const MasingModel*>(m_cases.typeB_masing23.isolator.get());
      if (!masing) throw std::invalid_argument("typeB-masing23: the isolator is not a masing model");
      double err_fh = 0.0, err_sec = 0.0, err_bb = 0.0;
      for (double a : geometric_grid(1e-6, 5e-3, 60)) {
        double kp = masing->k_inf(), kpp = 0.0, fb = masing->k_inf() * a, e = 0.0;
        for (const JenkinsElement& el : masing->elements()) {
          const ComplexStiffness j = jenkins_first_harmonic(el, a);
          kp += j.storage, kpp += j.loss;
          fb += std::min(el.k * a, el.slip_force);
          e += jenkins_energy_per_cycle(el, a);
        }
        const ComplexStiffness fh = masing->complex_stiffness(a, Definition::FirstHarmonic).k;
        const ComplexStiffness sec = masing->complex_stiffness(a, Definition::Secant).k;
        err_fh = std::max({err_fh, rel(fh.storage, kp), std::abs(fh.loss - kpp) / kp});
        const double kdyn = fb / a, eta = e / (kPi * fb * a);
        err_sec = std::max({err_sec, rel(sec.storage, kdyn), std::abs(sec.loss_factor() - eta)});
        err_bb = std::max(err_bb, rel(masing->backbone_force(a), fb));
      }
      push(make_check(
          "oracle.masing.first_harmonic", err_fh, kClosedForm, true,
          "Masing k' = k_inf + sum k'_i, k'' = sum k''_i (eq. 3.22-3.27) against the library, typeB-masing23, "
          "60 amplitudes 1e-3-5 mm (relative)"));
      push(make_check("oracle.masing.secant", err_sec, kClosedForm, true,
                      "Masing secant k_dyn = F_b(a)/a, eta = sum E_i / (pi F_b a) against the library's secant "
                      "definition, typeB-masing23, 60 amplitudes"));
      push(make_check("oracle.masing.backbone", err_bb, kClosedForm, true,
                      "backbone F_b(a) = k_inf a + sum min(k_i a, Y_i) against MasingModel::backbone_force"));
      // Identification (eq. 5.1-5.3, 7.2): the secant of the identified model reproduces F_i/u_i.
      const IdentificationResult id = masing_from_backbone(m_cases.typeB_backbone);
      double err_id = kNaN;
      if (id.status == IdentificationStatus::Ok) {
        const MasingModel identified(id.parameters.k_inf, id.parameters.elements);
        err_id = 0.0;
        for (const BreakPoint& b : m_cases.typeB_backbone)
          err_id = std::max(err_id, rel(identified.complex_stiffness(b.displacement_m, Definition::Secant).k.storage,
                                        b.force_N / b.displacement_m));
      }
      push(make_check("oracle.identification.break_points", err_id, 1e-9, true,
                      "Masing identification of typeB-backbone.csv: the identified model's secant stiffness equals "
                      "F_i/u_i at all 24 break points (relative)"));
    }
    // Modified Masing first-harmonic storage about a preload.
    {
      const double g1 = 4000, g2 = -2e6, g3 = 3e9;
      const MasingModel poly({g1, g2, g3}, {});
      double err = 0.0;
      for (double us : {0.0, -1e-3, 0.5e-3})
        for (double a : {1e-4, 1e-3, 3e-3}) {
          const double ref = g1 + 2 * g2 * us + 3 * g3 * (us * us + a * a / 4);
          err = std::max(err, rel(poly.complex_stiffness(a, Definition::FirstHarmonic, us).k.storage, ref));
        }
      push(make_check("oracle.modified_masing.storage", err, kClosedForm, true,
                      "modified Masing polynomial spring: first-harmonic storage g1 + 2 g2 u_s + 3 g3 (u_s^2 + a^2/4) "
                      "(eq. 3.28) at 3 preloads x 3 amplitudes"));
    }
    // Linear isolator: iterative and HBM against the closed-form |T|.
    {
      System lin;
      lin.name = "linear";
      lin.mass_kg = 2.0;
      lin.isolators = 2;
      lin.viscous_Ns_per_m = 15.0;
      lin.isolator = std::make_shared<MasingModel>(30000.0, std::vector<JenkinsElement>{});
      const auto f = geometric_grid(2, 200, 41);
      const Excitation e = Excitation::base_displacement(1e-4);
      MethodCurve exact;
      exact.method = "closed form";
      exact.frequency_hz = f;
      for (double fi : f) {
        const double w = 2 * kPi * fi;
        const std::complex<double> k(2 * 30000.0, 15.0 * w);
        exact.value.push_back(std::abs(k / (k - 2.0 * w * w)));
        exact.valid.push_back(true);
      }
      const MethodCurve it = iterative_curve(lin, Definition::FirstHarmonic, e, f);
      hbm::Options ho;
      ho.harmonics = 3;
      const MethodCurve hb = hbm_curve(lin, ho, e, f);
      push(make_check("oracle.linear.iterative", worst_relative_error(compare_methods(it, exact)), kClosedForm, true,
                      "linear isolator (c = 15 N s/m): iterative |T| against |k*/(k* - m w^2)|, 41 frequencies"));
      push(make_check("oracle.linear.hbm", worst_relative_error(compare_methods(hb, exact)), 1e-10, true,
                      "linear isolator: HBM H = 3 |X1/Y| against the closed form (Newton residual 1e-10)"));
    }
    // Case constants quoted in docs/design.md §Canonical cases, evaluated through the library.
    {
      const ruzicka::Solver rs(m_cases.thesis_bilinear);
      push(make_check("oracle.thesis_bilinear.f0", std::abs(rs.natural_frequency_hz() - 13.99), 0.005, true,
                      fmt::format("thesis-bilinear all-slipping resonance f0 = {} Hz vs 13.99 Hz (docs/design.md), "
                                  "|difference| in Hz",
                                  g6(rs.natural_frequency_hz()))));
      push(make_check("oracle.thesis_bilinear.f_inf", std::abs(rs.locked_frequency_hz() - 48.45), 0.005, true,
                      fmt::format("thesis-bilinear all-stuck resonance f_inf = {} Hz vs 48.45 Hz, |difference| in Hz",
                                  g6(rs.locked_frequency_hz()))));
      const auto& p = rs.parameters();
      push(make_check("oracle.thesis_bilinear.psi", std::abs(p.F_N / (p.K_N_per_m * 0.075e-3) - 2.0), kClosedForm, true,
                      "thesis-bilinear Psi = F/(K Y) at Y = 0.075 mm vs 2 (Fig. 3.15)"));
      push(make_check("oracle.thesis_bilinear.N", std::abs(p.N() - 11.0), kClosedForm, true, "thesis-bilinear N = 11"));
      const System& bw = m_cases.bouc_wen_benchmark;
      const double k0 = bw.isolators * bw.isolator->hysteresis_law()->small_amplitude_stiffness(0.0);
      const double f_lin = std::sqrt(k0 / bw.mass_kg) / (2 * kPi);
      const double zeta = bw.viscous_Ns_per_m / (2 * std::sqrt(k0 * bw.mass_kg));
      push(make_check(
          "oracle.bouc_wen.linear_frequency", std::abs(f_lin - 35.59), 0.005, true,
          fmt::format("bouc-wen-benchmark linear limit sqrt((k_inf + alpha)/m)/2 pi = {} Hz vs 35.59 Hz", g6(f_lin))));
      push(make_check("oracle.bouc_wen.damping_ratio", std::abs(100 * zeta - 1.12), 0.005, true,
                      fmt::format("bouc-wen-benchmark damping c / (2 sqrt(k m)) = {} % vs 1.12 %, |difference| in %",
                                  g4(100 * zeta))));
      // Ruzicka optimum = fixed point (N + 2)/N (docs/ruzicka.md, tests/test_ruzicka.cpp).
      const ruzicka::PsiOptimum opt = ruzicka::optimal_psi(11.0);
      push(make_check("oracle.ruzicka.fixed_point", rel(opt.peak.transmissibility, 13.0 / 11.0), kGateRuzickaForm, true,
                      "Ruzicka, N = 11: minimum resonant T over Psi equals the fixed point (N + 2)/N"));
      push(make_check(
          "oracle.ruzicka.optimal_psi", rel(opt.psi, kPi / 2 * std::sqrt(12.0 / 13.0)), 1e-6, true,
          "Ruzicka, N = 11: optimal Psi = (pi/2) sqrt((N + 1)/(N + 2)) (numerical search to 1e-10 in log Psi)"));
    }
    Section s;
    s.heading = "Analytic oracles";
    s.intro =
        "Closed-form values quoted in docs/design.md \"Checked values\", recomputed through the "
        "library. Each value is the absolute (or, where marked, relative) difference from the formula or the "
        "quoted number; all of them are gated.";
    s.body = check_table(local);
    m_sections_front.push_back(std::move(s));
  }

  // --- Fig. 3.14 ---------------------------------------------------------------------------------
  void family() {
    const System& sys = m_cases.thesis_bilinear;
    const std::vector<double> levels_mm = {0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.2, 0.5, 1.0};
    const auto f = geometric_grid(2, 120, m_s.family_points);
    const iterative::IterativeSolver solver(sys, Definition::FirstHarmonic);
    Figure fig;
    fig.file = "fig3_14_family";
    fig.caption = "Fig. 3.14 reproduced: iterative transmissibility of thesis-bilinear at nine base amplitudes";
    FigurePanel p;
    p.title = "thesis-bilinear, iterative (first-harmonic k, eta), Table 3.3";
    p.xlabel = "frequency [Hz]";
    p.ylabel = "transmissibility |X/Y| [-]";
    p.logx = p.logy = true;
    std::string body = "| Y [mm] | resonance [Hz] | peak \\|T\\| | isolation above [Hz] |\n|---|---|---|---|\n";
    for (double y : levels_mm) {
      const Excitation e = Excitation::base_displacement(y * 1e-3);
      const MethodCurve c = iterative_curve(solver, e, f);
      p.series.push_back(series_of(c, fmt::format("Y = {} mm", g4(y))));
      const iterative::LevelSweep sw = iterative::sweep(solver, e, f);
      const iterative::LevelSummary sm = iterative::summarize(solver, sw);
      body +=
          fmt::format("| {} | {} | {}{} | {} |\n", g4(y), sm.has_peak ? g6(sm.peak_frequency_hz) : "–",
                      sm.has_peak ? g6(sm.peak_response) : "–", sm.peak_unbounded ? " (unbounded: lower bound)" : "",
                      sm.has_isolation_onset ? g6(sm.isolation_onset_hz) : "–");
    }
    fig.panels.push_back(std::move(p));
    Section s;
    s.heading = "Fig. 3.14: the iterative family of thesis-bilinear";
    s.intro =
        "The first-harmonic (Table 3.3) transmissibility of thesis-bilinear at the nine base amplitudes of Fig. 3.14. "
        "Small amplitudes stay stuck and resonate near f_inf = 48.45 Hz; large ones slip and move toward f0 = 13.99 "
        "Hz; "
        "in between the friction damps the resonance.";
    s.figures.push_back(std::move(fig));
    s.body = body;
    m_sections_front.push_back(std::move(s));
  }

  // --- one case through every method -------------------------------------------------------------
  void cross_case(const System& sys, const std::string& name, const Excitation& e, double f_lo, double f_hi,
                  bool with_ruzicka) {
    const bool full_shooting = with_ruzicka;  // thesis-bilinear: shooting costs ~4 ms a point
    CaseResult r;
    r.name = name;
    r.excitation = e;
    r.base = e.is_base();
    const iterative::IterativeSolver fh(sys, Definition::FirstHarmonic);
    const auto coarse = geometric_grid(f_lo, f_hi, 200);
    r.iter_peak = iterative_peak(fh, e, coarse);
    const double fp = r.iter_peak.found ? r.iter_peak.f : std::sqrt(f_lo * f_hi);
    const double band = r.base ? 0.08 : 0.03;
    r.grid = merged_grid(geometric_grid(f_lo, f_hi, m_s.grid_points),
                         linear_grid(fp * (1 - band), fp * (1 + band), m_s.peak_points));
    hbm::Options h1;
    h1.harmonics = 1;
    // N = 2^17 only for the Jenkins cases the gate is about; smooth laws keep the default.
    if (sys.isolator->kind() == "masing")
      h1.samples = m_s.h1_samples;
    else
      h1.samples = kH1SmoothSamples;
    r.hbm1 = hbm_curve(sys, h1, e, r.grid);
    r.iterative = iterative_curve(fh, e, r.grid, &r.hbm1);
    hbm::Options hc;
    hc.harmonics = m_s.hbm_harmonics;
    r.hbm = hbm_curve(sys, hc, e, r.grid);
    if (full_shooting) {
      r.shooting = shooting_curve(sys, m_s.shooting, e, r.grid);
      r.hbm_on_shooting = r.hbm;
    } else {
      // Shooting Bouc-Wen costs 0.4-0.6 s a point, the 23-element model about 0.1 s: only around
      // the HBM peak.
      const PeakEstimate hp = parabolic_peak(r.hbm.frequency_hz, r.hbm.value, r.hbm.valid);
      const double c = hp.found ? hp.x : fp;
      const double w = r.base ? 0.05 : 0.015;
      const auto sub = linear_grid(c * (1 - w), c * (1 + w), std::max(3, m_s.bw_shooting_points));
      r.shooting = shooting_curve(sys, m_s.shooting, e, sub);
      r.hbm_on_shooting = hbm_curve(sys, hc, e, sub);
    }
    if (with_ruzicka) {
      r.ruzicka = ruzicka_curve(sys, e, r.grid);
      r.has_ruzicka = true;
    }
    // Pairs (value vs reference).
    const auto curve = [&](int id) -> const MethodCurve& {
      switch (id) {
        case kCurveIterative: return r.iterative;
        case kCurveHbm1: return r.hbm1;
        case kCurveHbm: return r.hbm;
        case kCurveHbmOnShooting: return r.hbm_on_shooting;
        case kCurveShooting: return r.shooting;
        default: return r.ruzicka;
      }
    };
    const auto pair = [&](const std::string& label, int a, int b) {
      try {
        r.pairs.emplace_back(label, compare_methods(curve(a), curve(b)));
        r.pair_curves.emplace_back(a, b);
      } catch (const std::invalid_argument&) {
        // no common valid point: left out of the matrix (the curve table says why)
      }
    };
    pair("iterative vs HBM H=1", kCurveIterative, kCurveHbm1);
    pair(fmt::format("HBM H=1 vs HBM H={}", m_s.hbm_harmonics), kCurveHbm1, kCurveHbm);
    pair(fmt::format("iterative vs HBM H={}", m_s.hbm_harmonics), kCurveIterative, kCurveHbm);
    pair(fmt::format("HBM H={} vs shooting", m_s.hbm_harmonics), kCurveHbmOnShooting, kCurveShooting);
    if (full_shooting) pair("iterative vs shooting", kCurveIterative, kCurveShooting);
    if (r.has_ruzicka) {
      pair("Ruzicka vs iterative", kCurveRuzicka, kCurveIterative);
      pair(fmt::format("Ruzicka vs HBM H={}", m_s.hbm_harmonics), kCurveRuzicka, kCurveHbm);
      pair("Ruzicka vs shooting", kCurveRuzicka, kCurveShooting);
    }
    // Gate: iterative = HBM(H = 1) (Masing cases: the iterative Bouc-Wen DF is a table to 1e-7).
    if (!r.pairs.empty()) {
      const CurveComparison& c = r.pairs.front().second;
      const bool gated = sys.isolator->kind() == "masing";
      const int missing = static_cast<int>(r.grid.size()) - c.points_band - c.points_outside;
      add(make_check(
          fmt::format("{}.iterative_vs_hbm_h1.{}", gated ? "gate" : "report", name),
          missing == 0 ? worst_relative_error(c) : kNaN, gated ? kGateIterativeHbm1 : 1e-6, gated,
          fmt::format("{}: worst relative |T| difference, iterative robust vs HBM H = 1 (N = {}), {} frequencies{}{}",
                      name, h1.samples, r.grid.size(),
                      missing ? fmt::format(", {} not converged in one of them", missing) : "",
                      gated ? ""
                            : " (not gated: the iterative Bouc-Wen describing function is a Chebyshev table "
                              "accurate to ~1e-7)")));
    }
    // Gate: HBM converged = shooting on the peak. The HBM peak is located by golden-section search
    // between the grid neighbours of the largest grid value (a parabola through the coarse grid
    // misses it by ~2 % on the steep, asymmetric bilinear peak); then both methods are solved at the
    // same three frequencies 0.1 % apart around it, each refined by the same parabola.
    {
      hbm::HarmonicBalance hb_peak(sys, hc);
      const PeakEstimate hp = golden_peak(
          [&](double fr) {
            const hbm::Point p = hb_peak.solve(e, fr);
            return p.converged() ? p.transmissibility() : kNaN;
          },
          r.grid, 30);
      if (hp.found) {
        const double d = 0.001 * hp.x;
        const std::vector<double> f3 = {hp.x - d, hp.x, hp.x + d};
        const MethodCurve h3 = hbm_curve(sys, hc, e, f3);
        const MethodCurve s3 = shooting_curve(sys, m_s.shooting, e, f3);
        const bool ok = std::all_of(h3.valid.begin(), h3.valid.end(), [](bool v) { return v; }) &&
                        std::all_of(s3.valid.begin(), s3.valid.end(), [](bool v) { return v; });
        if (ok) {
          const PeakEstimate ph = parabola_vertex(f3[0], h3.value[0], f3[1], h3.value[1], f3[2], h3.value[2]);
          const PeakEstimate ps = parabola_vertex(f3[0], s3.value[0], f3[1], s3.value[1], f3[2], s3.value[2]);
          r.peak_hbm = ph.value;
          r.peak_shoot = ps.value;
          r.peak_f = ph.x;
          r.peak_f_shoot = ps.x;
        }
        const bool gated = name != "typeB-masing23";
        add(make_check(
            fmt::format("{}.hbm_vs_shooting_peak.{}", gated ? "gate" : "report", name),
            ok ? rel(r.peak_hbm, r.peak_shoot) : kNaN, kGateHbmShooting, gated,
            fmt::format("{}: peak |T| of HBM H = {} ({}) vs shooting ({}) at {} Hz, relative{}", name,
                        m_s.hbm_harmonics, g6(r.peak_hbm), g6(r.peak_shoot), g6(r.peak_f),
                        gated ? "" : " (reported; the issue gates thesis-bilinear and bouc-wen-benchmark)")));
      }
      // The peaks of the acceleration table, refined like the gate's |T| peak (a parabola through
      // the coarse grid overstates the steep bilinear peak by ~2 %): the first-harmonic measure
      // (|T1|, or w^2 |X1/F| for force) and the peak acceleration ratio, each by golden section.
      std::vector<double> fh(r.hbm.value.size());
      for (std::size_t i = 0; i < fh.size(); ++i) {
        const double w = 2 * kPi * r.hbm.frequency_hz[i];
        fh[i] = r.base ? r.hbm.value[i] : w * w * r.hbm.value[i];
      }
      const PeakEstimate p1 = golden_peak_from(
          [&](double fr) {
            const hbm::Point p = hb_peak.solve(e, fr);
            const double w = 2 * kPi * fr;
            return p.converged() ? (r.base ? 1.0 : w * w) * p.transmissibility() : kNaN;
          },
          r.hbm.frequency_hz, fh);
      r.peak_fh = p1.found ? p1.value : kNaN;
      r.peak_fh_f = p1.found ? p1.x : kNaN;
      const PeakEstimate pa = golden_peak_from(
          [&](double fr) {
            const hbm::Point p = hb_peak.solve(e, fr);
            return p.converged() ? p.peak_acceleration_ratio : kNaN;
          },
          r.hbm.frequency_hz, r.hbm.peak_acceleration_ratio);
      r.peak_acc = pa.found ? pa.value : kNaN;
      r.peak_acc_f = pa.found ? pa.x : kNaN;
    }
    // Gate: Ruzicka = its own closed form (eq. 3.33 locked, corrected eq. 3.34 slipping).
    if (r.has_ruzicka) {
      const ruzicka::Solver rs(sys);
      const auto& p = rs.parameters();
      const double N = p.N(), psi = p.F_N / (p.K_N_per_m * e.level), rr = 4 * psi / kPi;
      double err_locked = 0.0, err_slip = 0.0;
      int n_locked = 0, n_slip = 0;
      const auto dense = geometric_grid(2, 120, 400);
      for (double fi : dense) {
        const ruzicka::Response resp = rs.solve(Excitation::base_displacement(e.level), fi);
        const double b = fi / rs.natural_frequency_hz(), s2 = b * b;
        if (resp.regime == ruzicka::Regime::Locked) {
          err_locked = std::max(err_locked, rel(resp.transmissibility, (N + 1) / std::abs(N + 1 - s2)));
          ++n_locked;
        } else if (resp.regime == ruzicka::Regime::Slipping) {
          const double T = std::sqrt((1 + rr * rr * ((N + 2) / N - 2 * (N + 1) / (N * s2))) / ((1 - s2) * (1 - s2)));
          err_slip = std::max(err_slip, rel(resp.transmissibility, T));
          ++n_slip;
        }
      }
      add(make_check("gate.ruzicka_locked_formula." + name, n_locked ? err_locked : kNaN, kGateRuzickaForm, true,
                     fmt::format("{}, Y = {} mm: Ruzicka solver vs eq. 3.33 T = (N+1)/|N+1-beta^2| at its {} locked "
                                 "points of 400 (2-120 Hz)",
                                 name, g4(e.level * 1e3), n_locked)));
      add(make_check("gate.ruzicka_slipping_formula." + name, n_slip ? err_slip : kNaN, kGateRuzickaForm, true,
                     fmt::format("{}: Ruzicka solver vs corrected eq. 3.34 at its {} slipping points", name, n_slip)));
      // Threshold: the first-harmonic (Table 3.3) method's own peak error on the same system. Ruzicka's
      // closed form simplifies that method; where it errs more, the simplification costs accuracy of
      // its own (a fixed 5 % would be a number without a source).
      const ruzicka::Peak rz = ruzicka::resonant_peak(N, psi);
      const double ruz_peak = rz.transmissibility;
      r.ruz_peak = rz.transmissibility;
      r.ruz_peak_f = rz.beta * rs.natural_frequency_hz();
      const double fh_err = rel(r.iter_peak.value, r.peak_shoot);
      add(make_check(
          "report.ruzicka_vs_exact_peak." + name, rel(ruz_peak, r.peak_shoot), fh_err, false,
          fmt::format("{}, Y = {} mm: Ruzicka resonant peak {} vs the exact (shooting) peak {}; threshold: the "
                      "first-harmonic (iterative) peak's own error ({}) - the finding, not gated",
                      name, g4(e.level * 1e3), g6(ruz_peak), g6(r.peak_shoot), g6(r.iter_peak.value))));
    }
    m_cases_done.push_back(std::move(r));
  }

  const CaseResult& case_named(const std::string& name) const {
    for (const CaseResult& c : m_cases_done)
      if (c.name == name) return c;
    throw std::logic_error("validation: case " + name + " was not run");
  }

  // --- Fig. 3.15 ---------------------------------------------------------------------------------
  void fig315() {
    const CaseResult& r = case_named("thesis-bilinear");
    Figure fig;
    fig.file = "fig3_15_methods";
    fig.caption = "Fig. 3.15 reproduced and extended: thesis-bilinear at Y = 0.075 mm, four methods";
    FigurePanel p;
    p.title = "thesis-bilinear, Y = 0.075 mm (Psi = 2, N = 11)";
    p.xlabel = "frequency [Hz]";
    p.ylabel = "transmissibility |X/Y| (first harmonic) [-]";
    p.logx = p.logy = true;
    p.series.push_back(series_of(r.iterative, "iterative (first-harmonic)"));
    p.series.push_back(series_of(r.ruzicka, "Ruzicka (closed form)", true));
    p.series.push_back(series_of(r.hbm, fmt::format("HBM H = {}", m_s.hbm_harmonics)));
    p.series.push_back(series_of(r.shooting, "shooting (exact)", false, true));
    // A linear close-up of the resonance, where the methods part (invisible on the log-log panel).
    FigurePanel zoom;
    zoom.title = "close-up of the resonance (linear axes)";
    zoom.xlabel = p.xlabel;
    zoom.ylabel = p.ylabel;
    const double f_c = std::isfinite(r.peak_f) ? r.peak_f : r.iter_peak.f;
    for (const FigureSeries& full : p.series) {
      FigureSeries z = full;
      z.x.clear(), z.y.clear();
      for (std::size_t i = 0; i < full.x.size(); ++i)
        if (full.x[i] >= 0.8 * f_c && full.x[i] <= 1.3 * f_c) z.x.push_back(full.x[i]), z.y.push_back(full.y[i]);
      zoom.series.push_back(std::move(z));
    }
    fig.panels.push_back(std::move(p));
    fig.panels.push_back(std::move(zoom));
    // Peaks refined per method (not a parabola through the coarse grid, which misses this steep,
    // asymmetric peak by percents): iterative from its sweep summary (200 frequencies, refined),
    // Ruzicka's closed-form maximum, HBM by golden-section search, shooting at HBM's peak.
    const ruzicka::Solver rs(m_cases.thesis_bilinear);
    const auto& rp = rs.parameters();
    const ruzicka::Peak ruz = ruzicka::resonant_peak(rp.N(), rp.F_N / (rp.K_N_per_m * r.excitation.level));
    const auto row = [&](const std::string& method, double f, double v, const std::string& how, double seconds) {
      return fmt::format("| {} | {} | {} | {} | {} s |\n", method, g6(f), g6(v), how, g4(seconds));
    };
    std::string body =
        "| method | peak frequency [Hz] | peak \\|T\\| | how the peak was found | time of the curve |\n"
        "|---|---|---|---|---|\n";
    body += row("iterative (first harmonic)", r.iter_peak.f, r.iter_peak.value,
                "robust sweep, 200 frequencies, refined", r.iterative.seconds);
    body += row("Ruzicka", ruz.beta * rs.natural_frequency_hz(), ruz.transmissibility, "closed-form maximum over beta",
                r.ruzicka.seconds);
    body += row(fmt::format("HBM H = {}", m_s.hbm_harmonics), r.peak_f, r.peak_hbm,
                "golden-section search, then a parabola through 3 points 0.1 % apart", r.hbm.seconds);
    body += row("shooting (exact)", r.peak_f, r.peak_shoot, "the same 3 points, same parabola", r.shooting.seconds);
    body += fmt::format(
        "\nAgainst the exact (shooting) peak, Ruzicka's peak is {} off and the first-harmonic "
        "(iterative) peak {}.\n",
        pct(ruz.transmissibility / r.peak_shoot - 1), pct(r.iter_peak.value / r.peak_shoot - 1));
    Section s;
    s.heading = "Fig. 3.15: iterative, Ruzicka, HBM and shooting at 0.075 mm";
    s.intro =
        "Thesis Fig. 3.15 compares the iterative first-harmonic solution with Ruzicka's closed form at Y = 0.075 mm; "
        "here the multi-harmonic balance and the exact time-domain (shooting) answer are drawn on the same axes. "
        "Where the curves part, Ruzicka's equivalent-viscous idealisation and the first-harmonic truncation are "
        "the errors being measured.";
    s.figures.push_back(std::move(fig));
    s.body = body;
    m_sections_mid.push_back(std::move(s));
  }

  // --- cross-check matrix ------------------------------------------------------------------------
  void matrix_section() {
    std::string body;
    for (const CaseResult& r : m_cases_done) {
      body += fmt::format(
          "\n**{}**, {} {} {}: {} frequencies {}-{} Hz.\n\n", r.name, to_string(r.excitation.kind),
          r.base ? "Y =" : "F =", r.base ? g4(r.excitation.level * 1e3) + " mm" : g4(r.excitation.level) + " N",
          r.grid.size(), g4(r.grid.front()), g4(r.grid.back()));
      body +=
          "| value vs reference | points band / outside | max rel band | RMS rel band | max rel outside | "
          "RMS rel outside | peak value | peak frequency |\n|---|---|---|---|---|---|---|---|\n";
      // Peaks refined per method where the report refines them (the iterative sweep summary, HBM's
      // golden section, shooting's parabola at the HBM peak, Ruzicka's closed-form maximum); HBM H = 1
      // has no refinement of its own: the parabola through the grid's largest value (marked *).
      const auto refined = [&](int id) -> std::pair<double, double> {
        switch (id) {
          case kCurveIterative:
            return r.iter_peak.found && !r.iter_peak.unbounded ? std::make_pair(r.iter_peak.f, r.iter_peak.value)
                                                               : std::make_pair(kNaN, kNaN);
          case kCurveHbm:
          case kCurveHbmOnShooting: return {r.peak_f, r.peak_hbm};
          case kCurveShooting: return {r.peak_f_shoot, r.peak_shoot};
          case kCurveRuzicka: return {r.ruz_peak_f, r.ruz_peak};
          default: return {kNaN, kNaN};
        }
      };
      for (std::size_t k = 0; k < r.pairs.size(); ++k) {
        const auto& [label, c] = r.pairs[k];
        const auto [fa, va] = refined(r.pair_curves[k].first);
        const auto [fb, vb] = refined(r.pair_curves[k].second);
        const bool both = std::isfinite(fa) && std::isfinite(fb) && std::isfinite(va) && std::isfinite(vb);
        body += fmt::format("| {} | {} / {} | {} | {} | {} | {} | {} | {} |\n", label, c.points_band, c.points_outside,
                            e2(c.max_rel_band), e2(c.rms_rel_band), e2(c.max_rel_outside), e2(c.rms_rel_outside),
                            both ? pct(va / vb - 1) : pct(c.peak_value_rel) + " *",
                            both ? pct(fa / fb - 1) : pct(c.peak_frequency_rel) + " *");
      }
      body += "\n| method | converged points | time |\n|---|---|---|\n";
      for (const MethodCurve* c : {&r.iterative, &r.hbm1, &r.hbm, &r.shooting, &r.ruzicka}) {
        if (c->method.empty()) continue;
        // wall time of the method's curve; milliseconds below a second (the iterative solver's
        // whole curve takes well under one)
        const std::string time =
            c->seconds < 1.0 ? fmt::format("{:.2f} ms", 1e3 * c->seconds) : fmt::format("{:.2f} s", c->seconds);
        body += fmt::format("| {} | {} of {} | {} |\n", c->method, std::count(c->valid.begin(), c->valid.end(), true),
                            c->valid.size(), time);
      }
    }
    std::vector<Check> gates;
    for (const Check& c : m_report.checks)
      if (c.name.rfind("oracle.", 0) != 0) gates.push_back(c);
    body += "\n**Checks from this section:**\n\n" + check_table(gates);
    Section s;
    s.heading = "Cross-check matrix";
    s.intro = fmt::format(
        "For each case and each pair of methods on the same frequency grid: max and RMS relative error "
        "of |T| (|X/F| for force) in the resonance band (reference |T| > 0.7 of its peak) and elsewhere, "
        "and the errors of the peak value and peak frequency (docs/design.md, Measuring accuracy), "
        "of the peaks refined between grid points per method (iterative: its sweep summary; HBM: "
        "golden section; shooting: a parabola through 3 points 0.1 % apart at the HBM peak; "
        "Ruzicka: its closed-form maximum), or, marked *, of the parabola through the grid's "
        "largest value and its neighbours. "
        "The reference is the second method named. HBM converged is H = {} with the default samples; "
        "HBM H = 1 uses N = {} samples; iterative residual 1e-10; HBM residual 1e-10 of R(w); shooting "
        "step tolerance {:g} and periodicity {:g}.",
        m_s.hbm_harmonics, m_s.h1_samples, m_s.shooting.step_tolerance, m_s.shooting.periodicity_tolerance);
    s.body = body;
    m_sections_mid.push_back(std::move(s));
  }

  // --- Ruzicka error map -------------------------------------------------------------------------
  void ruzicka_map() {
    const double m = 2.59, K = 20000.0, Y = 0.075e-3;
    const double f0 = std::sqrt(K / m) / (2 * kPi);
    HeatMapData map;
    map.title = fmt::format("Ruzicka peak |T| error vs exact (HBM H = {}) [%]", m_s.map_harmonics);
    map.xlabel = "Psi = F/(K Y) [-]";
    map.ylabel = "N = coupling / primary stiffness [-]";
    map.zlabel = "peak error [%]";
    map.logx = map.logy = true;
    map.x = m_s.map_psi;
    map.y = m_s.map_N;
    std::string body =
        "| N | Psi | exact peak \\|T\\| | at beta | Ruzicka peak | Ruzicka error | first-harmonic peak | "
        "first-harmonic error |\n|---|---|---|---|---|---|---|---|\n";
    double worst = 0.0, worst_fh = 0.0;
    for (double N : m_s.map_N)
      for (double psi : m_s.map_psi) {
        System sys;
        sys.name = "bilinear";
        sys.mass_kg = m;
        sys.isolators = 1;
        sys.isolator = std::make_shared<MasingModel>(K, std::vector<JenkinsElement>{{N * K, psi * K * Y}});
        const Excitation e = Excitation::base_displacement(Y);
        hbm::Options ho;
        ho.harmonics = m_s.map_harmonics;
        hbm::HarmonicBalance hb(sys, ho);
        const auto grid = geometric_grid(0.8 * f0, 1.25 * std::sqrt(N + 1) * f0, m_s.map_beta_points);
        const PeakEstimate exact = golden_peak(
            [&](double f) {
              const hbm::Point p = hb.solve(e, f);
              return p.converged() ? p.transmissibility() : kNaN;
            },
            grid, m_s.quick ? 10 : 24);
        const iterative::IterativeSolver it(sys, Definition::FirstHarmonic);
        const IterPeak ip = iterative_peak(it, e, geometric_grid(0.8 * f0, 1.25 * std::sqrt(N + 1) * f0, 400));
        const ruzicka::Peak rp = ruzicka::resonant_peak(N, psi);
        const double err = exact.found && std::isfinite(rp.transmissibility)
                               ? (rp.transmissibility - exact.value) / exact.value
                               : kNaN;
        const double err_fh = exact.found && ip.found ? (ip.value - exact.value) / exact.value : kNaN;
        map.z.push_back(100 * err);
        if (std::isfinite(err)) worst = std::max(worst, std::abs(err));
        if (std::isfinite(err_fh)) worst_fh = std::max(worst_fh, std::abs(err_fh));
        body += fmt::format("| {} | {} | {} | {} | {} | {} | {}{} | {} |\n", g4(N), g4(psi),
                            exact.found ? g6(exact.value) : "not converged", exact.found ? g4(exact.x / f0) : "–",
                            g6(rp.transmissibility), pct(err), g6(ip.value), ip.unbounded ? " (unbounded)" : "",
                            pct(err_fh));
      }
    add(make_check("report.ruzicka_map.worst_peak_error", worst, worst_fh, false,
                   "largest |Ruzicka peak - exact peak| / exact over the (N, Psi) map; threshold: the largest error of "
                   "the first-harmonic (iterative) peak over the same map - the finding, not gated"));
    Figure fig;
    fig.file = "ruzicka_error_map";
    fig.caption = "Ruzicka's peak-transmissibility error against the exact answer over N and Psi";
    fig.is_heat_map = true;
    fig.heat_map = std::move(map);
    Section s;
    s.heading = "Where Ruzicka's approximation holds";
    s.intro = fmt::format(
        "Ruzicka's closed-form resonant peak against the exact peak of the same bilinear isolator "
        "(harmonic balance, H = {}, converged in H to about 1e-4), over a grid of the stiffness ratio N "
        "and the friction parameter Psi; positive errors mean Ruzicka over-predicts. The first-harmonic "
        "(iterative) peak is listed beside it: Ruzicka's form simplifies that method, so its reported check is held "
        "to the first-harmonic method's own worst error on the map. Psi <= pi/4 is left out: Ruzicka's "
        "resonance is unbounded there.",
        m_s.map_harmonics);
    s.figures.push_back(std::move(fig));
    s.body = body + fmt::format(
                        "\nSystem: m = 2.59 kg, K = 20 000 N/m, Y = 0.075 mm, N K and F = Psi K Y varied; "
                        "beta = f / f0, f0 = {} Hz.\n",
                        g6(f0));
    m_sections_back.push_back(std::move(s));
  }

  // --- k(Z), eta(Z) -------------------------------------------------------------------------------
  void stiffness_section() {
    Section s;
    s.heading = "k(Z) and eta(Z) in both definitions, and steady loops";
    s.intro =
        "The storage stiffness k'(Z) and loss factor eta(Z) of one isolator of each case, in the first-harmonic "
        "(describing-function) definition the solvers use and in the secant definition test machines report "
        "(k_dyn = F0/u0 at the loop tip, eta = E / (pi k_dyn u0^2)), and the steady force-displacement loops at "
        "three amplitudes. The two definitions agree while the isolator is stuck and part as it slips.";
    std::string body =
        "| case | Z [mm] | k' first-harmonic [N/m] | k_dyn secant [N/m] | eta first-harmonic | eta secant |\n"
        "|---|---|---|---|---|---|\n";
    const std::pair<const System*, std::string> cases[] = {{&m_cases.thesis_bilinear, "thesis-bilinear"},
                                                           {&m_cases.typeB_masing23, "typeB-masing23"},
                                                           {&m_cases.bouc_wen_benchmark, "bouc-wen-benchmark"}};
    for (const auto& [sys, name] : cases) {
      const IsolatorModel& model = *sys->isolator;
      const double d = model.characteristic_displacement();
      // Up to 1000 d, or the model's validity limit (bouc-wen-benchmark never saturates: 46 d).
      const double lim = model.validity_limit();
      const auto z = geometric_grid(0.1 * d, std::min(1000 * d, lim), m_s.kz_points);
      const std::vector<double> shown = {d, 10 * d, std::min(100 * d, 0.5 * lim)};
      const bool capped = 100 * d > 0.5 * lim;
      const auto fh = model.amplitude_model(Definition::FirstHarmonic);
      const auto sec = model.amplitude_model(Definition::Secant);
      FigureSeries kf{"k' first-harmonic", {}, {}}, ks{"k_dyn secant", {}, {}, true};
      FigureSeries ef{"eta first-harmonic", {}, {}}, es{"eta secant", {}, {}, true};
      for (double zi : z) {
        const ComplexStiffness a = fh->at(zi).k, b = sec->at(zi).k;
        kf.x.push_back(zi * 1e3), kf.y.push_back(a.storage);
        ks.x.push_back(zi * 1e3), ks.y.push_back(b.storage);
        ef.x.push_back(zi * 1e3), ef.y.push_back(a.loss_factor());
        es.x.push_back(zi * 1e3), es.y.push_back(b.loss_factor());
      }
      for (double zi : shown) {
        const ComplexStiffness a = fh->at(zi).k, b = sec->at(zi).k;
        body += fmt::format("| {} | {} | {} | {} | {} | {} |\n", name, g4(zi * 1e3), g6(a.storage), g6(b.storage),
                            g4(a.loss_factor()), g4(b.loss_factor()));
      }
      Figure fig;
      fig.file = "kz_" + name;
      fig.caption = name + ": k(Z) and eta(Z), first-harmonic and secant";
      FigurePanel pk, pe;
      pk.title = name + ": storage stiffness of one isolator";
      pk.xlabel = pe.xlabel = "displacement amplitude Z [mm]";
      pk.ylabel = "k'(Z), k_dyn(Z) [N/m]";
      pk.logx = pk.logy = pe.logx = true;
      pe.title = name + ": loss factor";
      pe.ylabel = "eta(Z) [-]";
      pk.series = {kf, ks};
      pe.series = {ef, es};
      if (name == "typeB-masing23") {
        // The shipped "measured" table (secant, computed from this model): its points must sit on the secant curve.
        const auto table = m_cases.typeB_table.isolator->amplitude_model(Definition::Secant);
        FigureSeries tk{"measured table (secant)", {}, {}, false, true},
            te{"measured table (secant)", {}, {}, false, true};
        for (double zi : geometric_grid(0.005e-3, 2e-3, 12)) {
          const ComplexStiffness t = table->at(zi).k;
          tk.x.push_back(zi * 1e3), tk.y.push_back(t.storage);
          te.x.push_back(zi * 1e3), te.y.push_back(t.loss_factor());
        }
        pk.series.push_back(std::move(tk));
        pe.series.push_back(std::move(te));
      }
      fig.panels = {pk, pe};
      s.figures.push_back(std::move(fig));
      // Steady loops.
      const HysteresisLaw* law = model.hysteresis_law();
      if (law) {
        Figure lf;
        lf.file = "loops_" + name;
        lf.caption = name + ": steady force-displacement loops at Z = d, 10 d, " +
                     (capped ? fmt::format("{:.3g} d (half the validity limit)", shown[2] / d) : std::string("100 d"));
        for (double zi : shown) {
          const SteadyLoop loop = steady_loop(*law, zi, 0.0, 400);
          FigurePanel pl;
          pl.title = fmt::format("{}: steady loop at Z = {} mm{}", name, g4(zi * 1e3),
                                 loop.periodic ? "" : " (not periodic!)");
          pl.xlabel = "displacement u [mm]";
          pl.ylabel = "force of one isolator F [N]";
          FigureSeries ls{"F(u)", {}, {}};
          for (std::size_t i = 0; i < loop.displacement.size(); ++i)
            ls.x.push_back(loop.displacement[i] * 1e3), ls.y.push_back(loop.force[i]);
          if (!ls.x.empty()) ls.x.push_back(ls.x.front()), ls.y.push_back(ls.y.front());
          pl.series.push_back(std::move(ls));
          lf.panels.push_back(std::move(pl));
        }
        s.figures.push_back(std::move(lf));
      }
    }
    // typeB-table against the model's secant definition.
    {
      const auto model_sec = m_cases.typeB_masing23.isolator->amplitude_model(Definition::Secant);
      const auto table = m_cases.typeB_table.isolator->amplitude_model(Definition::Secant);
      double worst_k = 0.0, worst_eta = 0.0;
      for (double zi : geometric_grid(0.005e-3, 2e-3, 12)) {
        const ComplexStiffness a = model_sec->at(zi).k, b = table->at(zi).k;
        worst_k = std::max(worst_k, rel(b.storage, a.storage));
        worst_eta = std::max(worst_eta, rel(b.loss_factor(), a.loss_factor()));
      }
      body += fmt::format(
          "\nThe shipped characterisation table (typeB-table, secant, 12 amplitudes 0.005-2 mm) against "
          "the typeB-masing23 model's own secant values at its amplitudes: k_dyn within {}, eta within {} "
          "(the table was written with 6 digits).\n",
          e2(worst_k), e2(worst_eta));
    }
    body += "\nd is the model's characteristic (first-slip) displacement.";
    const double bw_lim = m_cases.bouc_wen_benchmark.isolator->validity_limit();
    if (std::isfinite(bw_lim))
      body += fmt::format(
          " bouc-wen-benchmark never saturates (gamma + beta < 0): its loading branch stiffens "
          "exponentially, and the model is taken to mean nothing above its validity limit Z = {} mm "
          "(where a steady loop has stiffened {:g}-fold; BoucWenModel::validity_limit), so its curves "
          "end there and every solver refuses amplitudes above it.",
          g4(bw_lim * 1e3), BoucWenModel::kHardeningLimit);
    body += "\n";
    s.body = body;
    m_sections_back.push_back(std::move(s));
  }

  // --- typeB-masing23 resonance versus level -----------------------------------------------------
  void level_section() {
    const System& sys = m_cases.typeB_masing23;
    const auto* masing = dynamic_cast<const MasingModel*>(sys.isolator.get());
    const double n = sys.isolators, m = sys.mass_kg;
    const double f_stick = std::sqrt(n * masing->stuck_stiffness() / m) / (2 * kPi);
    const double f_slip = std::sqrt(n * masing->k_inf() / m) / (2 * kPi);
    const iterative::IterativeSolver solver(sys, Definition::FirstHarmonic);
    const auto levels = geometric_grid(0.001, 3.0, m_s.level_count);
    const auto f = geometric_grid(5, 80, m_s.level_freq_points);
    FigureSeries fr{"first-harmonic resonance", {}, {}}, fst{"stuck limit f_stick", {}, {}, true},
        fsl{"slipping limit f_slip", {}, {}, true}, fme{"measured 48.38 Hz (Table 6.2)", {}, {}, false, true};
    std::string body = "| base level [g] | resonance [Hz] | peak \\|T\\| |\n|---|---|---|\n";
    double f_small = kNaN, prev = std::numeric_limits<double>::infinity(), rise = 0.0;
    int unbounded = 0;
    for (double g : levels) {
      const IterPeak p = iterative_peak(solver, Excitation::base_acceleration(g * kG), f);
      // An unbounded peak (the response reaches the top of the amplitude grid: all elements slip and
      // the viscous-free k_inf resonance is undamped) has no resonance frequency, only a bound: it is
      // neither drawn (a gap) nor used by the gate, and the table says so.
      const bool bounded = p.found && !p.unbounded;
      fr.x.push_back(g), fr.y.push_back(bounded ? p.f : kNaN);
      if (std::isnan(f_small) && bounded) f_small = p.f;
      if (bounded)
        rise = std::max(rise, (p.f - prev) / prev), prev = p.f;
      else if (p.unbounded)
        ++unbounded;
      body += p.unbounded ? fmt::format("| {} | unbounded (no resonance frequency) | >= {} (lower bound) |\n", g4(g),
                                        g6(p.value))
                          : fmt::format("| {} | {} | {} |\n", g4(g), g6(p.f), g6(p.value));
    }
    fst.x = fsl.x = {levels.front(), levels.back()};
    fst.y = {f_stick, f_stick};
    fsl.y = {f_slip, f_slip};
    fme.x = {levels.front()};
    fme.y = {48.38};
    const double ratio = f_stick / f_slip;
    // Eq. 6.6: sqrt(k_stick / k_slip) ~ sqrt(60 / 5) = 3.464 with k_slip ~ 5 N/mm read to one digit
    // (+-0.5 N/mm, 10 %), which alone moves the ratio by 5 %: that is the threshold.
    const double ratio_thesis = std::sqrt(60.0 / 5.0);
    add(make_check(
        "report.typeB.stick_slip_ratio", rel(ratio, ratio_thesis), kStickSlipReading, false,
        fmt::format("typeB-masing23 f_stick / f_slip = {} / {} = {} vs sqrt(60/5) = {} (eq. 6.6, 'about 3.5'); "
                    "threshold: k_slip ~ 5 N/mm is quoted to one digit (+-10 %, +-5 % in the ratio)",
                    g6(f_stick), g6(f_slip), g4(ratio), g4(ratio_thesis))));
    // Table 6.2: four modal tests gave 48.38-49.06 Hz (spread 1.4 %) at a resolution of 0.0625-0.125 Hz;
    // a model identified from sample tests cannot be held closer than that spread plus one bin.
    add(make_check("report.typeB.small_amplitude_resonance", rel(f_small, 48.38), kModalSpread, false,
                   fmt::format("typeB-masing23 resonance at {} g = {} Hz vs 48.38 Hz measured (thesis Table 6.2); "
                               "threshold: the spread of the four modal tests (48.38-49.06 Hz) plus one 0.125 Hz bin",
                               g4(levels.front()), g6(f_small))));
    add(make_check(
        "gate.typeB.resonance_falls_with_level", rise, 1e-6, true,
        fmt::format("typeB-masing23: the first-harmonic resonance frequency never rises with level (softening "
                    "Masing backbone): largest relative rise between consecutive levels with a bounded peak "
                    "({} of {} levels are unbounded and left out)",
                    unbounded, levels.size())));
    Figure fig;
    fig.file = "typeB_resonance_vs_level";
    fig.caption = "typeB-masing23: resonance frequency versus base acceleration level (Fig. 6.16 kind)";
    FigurePanel p;
    p.title = "typeB-masing23, constant-acceleration base sweeps, first-harmonic";
    p.xlabel = "base acceleration level [g]";
    p.ylabel = "resonance frequency [Hz]";
    p.logx = true;
    p.series = {fr, fst, fsl, fme};
    fig.panels.push_back(std::move(p));
    Section s;
    s.heading = "typeB-masing23: resonance frequency versus level";
    s.intro =
        "As the base acceleration grows, more Jenkins elements of the 23-element Masing model slip and the resonance "
        "moves from the stuck limit toward the slipping limit (Fig. 6.16 kind). The stuck and slipping limits are "
        "the linear resonances with all elements stuck (k_inf + sum k_i) and all slipping (k_inf). The two reported "
        "checks are held to the thesis's own uncertainty: eq. 6.6 reads k_slip ~ 5 N/mm to one digit (+-5 % in "
        "the ratio), and the four modal tests of Table 6.2 spread over 48.38-49.06 Hz (1.4 %, plus one 0.125 Hz bin).";
    s.figures.push_back(std::move(fig));
    s.body = fmt::format(
                 "f_stick = {} Hz, f_slip = {} Hz, ratio {} (eq. 6.6: about 3.5). Smallest level ({} g): "
                 "resonance {} Hz, {} from the 48.38 Hz the thesis measured on this system (Table 6.2).\n\n",
                 g6(f_stick), g6(f_slip), g4(ratio), g4(levels.front()), g6(f_small), pct(f_small / 48.38 - 1)) +
             body;
    m_sections_back.push_back(std::move(s));
  }

  // --- peak acceleration -------------------------------------------------------------------------
  void acceleration_section() {
    std::string body =
        "| case | excitation | first-harmonic peak (iterative) | HBM peak \\|T1\\| | HBM peak acceleration "
        "ratio | at [Hz] | peak acceleration / first-harmonic peak - 1 |\n"
        "|---|---|---|---|---|---|---|\n";
    Section s;
    for (const CaseResult& r : m_cases_done) {
      // First-harmonic acceleration measure: |T1| (base) or w^2 |X1/F| (force).
      std::vector<double> fh(r.hbm.value.size());
      for (std::size_t i = 0; i < fh.size(); ++i) {
        const double w = 2 * kPi * r.hbm.frequency_hz[i];
        fh[i] = r.base ? r.hbm.value[i] : w * w * r.hbm.value[i];
      }
      const double iter = r.base ? r.iter_peak.value : std::pow(2 * kPi * r.iter_peak.f, 2) * r.iter_peak.value;
      const std::string unit = r.base ? "" : " (m/s^2)/N";
      body += fmt::format("| {} | {} | {}{} | {}{} | {}{} | {} | {} |\n", r.name,
                          r.base ? fmt::format("Y = {} mm", g4(r.excitation.level * 1e3))
                                 : fmt::format("F = {} N", g4(r.excitation.level)),
                          g6(iter), unit, g6(r.peak_fh), unit, g6(r.peak_acc), unit, g6(r.peak_acc_f),
                          pct(r.peak_acc / r.peak_fh - 1));
      Figure fig;
      fig.file = "acceleration_" + r.name;
      fig.caption = r.name + ": peak acceleration ratio against the first-harmonic response";
      FigurePanel p;
      // (Figure text is drawn as written, Unicode for Greek letters and powers; no x'' - gnuplot 5.4
      // cannot read two escaped quotes in a row.)
      p.title = r.name + (r.base ? ": max|a_mass| / max|a_base| and |X1/Y|" : ": max|a_mass| / F and ω² |X1/F|");
      p.xlabel = "frequency [Hz]";
      p.ylabel = r.base ? "acceleration ratio, transmissibility [-]" : "acceleration per force [(m/s²)/N]";
      p.logx = p.logy = true;
      FigureSeries a{fmt::format("HBM H = {} peak acceleration ratio", m_s.hbm_harmonics), r.hbm.frequency_hz,
                     r.hbm.peak_acceleration_ratio};
      FigureSeries b{fmt::format("HBM H = {} first harmonic", m_s.hbm_harmonics), r.hbm.frequency_hz, fh, true};
      p.series = {a, b};
      fig.panels.push_back(std::move(p));
      s.figures.push_back(std::move(fig));
    }
    s.heading = "What the first-harmonic methods miss: peak acceleration";
    s.intro =
        "The equipment feels the peak absolute acceleration, max|x''(t)|, which includes every harmonic the "
        "stick-slip corners make; the first-harmonic methods only give |X1/Y| (= the first harmonic of the "
        "acceleration ratio). Both HBM peaks are refined between grid points (golden section, as the HBM = "
        "shooting check), so the |T1| peak here is the one that check reports. The last column is the HBM peak "
        "acceleration ratio over the HBM first-harmonic peak, minus 1: positive where the higher harmonics raise "
        "the crest of the acceleration above its first harmonic, negative where they flatten it (a stick-slip "
        "corner clips the crest, so max|x''| can be below the first harmonic's amplitude).";
    s.body = body + fmt::format(
                        "\nHBM H = {}; the peak acceleration of Jenkins models converges more slowly in H than "
                        "|T1| (0.5-0.8 % at H = 15, docs/hbm.md).\n",
                        m_s.hbm_harmonics);
    m_sections_back.push_back(std::move(s));
  }

  // --- secant vs first-harmonic in Table 3.3 -----------------------------------------------------
  void secant_section() {
    const System& sys = m_cases.typeB_masing23;
    const iterative::IterativeSolver fh(sys, Definition::FirstHarmonic);
    const iterative::IterativeSolver sec(sys, Definition::Secant);
    const iterative::IterativeSolver tab(m_cases.typeB_table, Definition::Secant);
    hbm::Options ho;
    ho.harmonics = m_s.hbm_harmonics;
    hbm::HarmonicBalance hb(sys, ho);
    const auto f = geometric_grid(5, 80, 400);
    std::string body =
        "| Y [mm] | exact (HBM) peak [Hz] / \\|T\\| | first-harmonic: frequency, peak error | "
        "secant of the model: frequency, peak error | measured secant table: frequency, peak error |\n"
        "|---|---|---|---|---|\n";
    double worst_sec = 0.0, worst_fh = 0.0;
    Figure fig;
    for (double y : m_s.secant_levels_m) {
      const Excitation e = Excitation::base_displacement(y);
      const IterPeak pf = iterative_peak(fh, e, f), ps = iterative_peak(sec, e, f), pt = iterative_peak(tab, e, f);
      const double c = pf.found ? pf.f : 30.0;
      const PeakEstimate ex = golden_peak(
          [&](double fr) {
            const hbm::Point p = hb.solve(e, fr);
            return p.converged() ? p.transmissibility() : kNaN;
          },
          linear_grid(0.85 * c, 1.15 * c, m_s.quick ? 13 : 25), m_s.quick ? 16 : 24);
      const auto cell = [&](const IterPeak& p) {
        if (!p.found || !ex.found) return std::string("–");
        return fmt::format("{} Hz ({}), {}{}", g4(p.f), pct(p.f / ex.x - 1), pct(p.value / ex.value - 1),
                           p.unbounded ? " (unbounded)" : "");
      };
      if (ex.found && ps.found) worst_sec = std::max(worst_sec, std::abs(ps.value / ex.value - 1));
      if (ex.found && pf.found) worst_fh = std::max(worst_fh, std::abs(pf.value / ex.value - 1));
      body += fmt::format("| {} | {} / {} | {} | {} | {} |\n", g4(y * 1e3), g6(ex.x), g6(ex.value), cell(pf), cell(ps),
                          cell(pt));
      if (fig.panels.empty() && std::abs(y - 0.2e-3) < 1e-9) {
        const auto g = geometric_grid(5, 80, 200);
        FigurePanel p;
        p.title = "typeB, Y = 0.2 mm: Table 3.3 fed with first-harmonic or secant k, eta";
        p.xlabel = "frequency [Hz]";
        p.ylabel = "transmissibility |X/Y| [-]";
        p.logx = p.logy = true;
        p.series.push_back(series_of(iterative_curve(fh, e, g), "first-harmonic (model)"));
        p.series.push_back(series_of(iterative_curve(sec, e, g), "secant (model)", true));
        p.series.push_back(series_of(iterative_curve(tab, e, g), "secant (measured table)", true));
        hbm::Options h7;
        h7.harmonics = m_s.hbm_harmonics;
        p.series.push_back(series_of(hbm_curve(sys, h7, e, linear_grid(0.6 * c, 1.6 * c, m_s.quick ? 25 : 60)),
                                     fmt::format("HBM H = {} (exact)", m_s.hbm_harmonics), false, true));
        fig.file = "secant_vs_first_harmonic";
        fig.caption = "typeB at Y = 0.2 mm: Table 3.3 with first-harmonic versus secant k, eta";
        fig.panels.push_back(std::move(p));
      }
    }
    add(make_check(
        "report.secant_in_table33.worst_peak_error", worst_sec, 0.05, false,
        "typeB-masing23: largest |peak error| of Table 3.3 fed with the model's secant k, eta, against HBM"));
    add(make_check("report.first_harmonic_in_table33.worst_peak_error", worst_fh, 0.05, false,
                   "typeB-masing23: largest |peak error| of Table 3.3 with first-harmonic k, eta, against HBM"));
    Section s;
    s.heading = "Secant (test-machine) k and eta fed into Table 3.3";
    s.intro =
        "Test machines and catalogues report secant k_dyn and eta; Table 3.3 needs the first-harmonic values. This "
        "compares the resonance the iterative method predicts from each against the exact (HBM) resonance of the "
        "identified typeB model: frequency and peak errors relative to HBM.";
    if (!fig.panels.empty()) s.figures.push_back(std::move(fig));
    s.body = body + fmt::format(
                        "\nHBM H = {}, peak by golden-section search; the measured table is typeB-characterisation.csv "
                        "(secant, PCHIP in ln Z, held constant outside 0.005-2 mm).\n",
                        m_s.hbm_harmonics);
    m_sections_back.push_back(std::move(s));
  }

  const Cases& m_cases;
  const ValidationOptions& m_options;
  Settings m_s;
  ValidationReport m_report;
  std::vector<CaseResult> m_cases_done;

 public:
  std::vector<Section> m_sections_front, m_sections_mid, m_sections_back;
};

}  // namespace

ValidationReport run_validation(const Cases& cases, const ValidationOptions& options) {
  Run run(cases, options);
  ValidationReport r = run.run();
  for (auto* part : {&run.m_sections_front, &run.m_sections_mid, &run.m_sections_back})
    for (Section& s : *part) r.sections.push_back(std::move(s));
  return r;
}

}  // namespace wri::validation
