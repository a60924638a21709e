#include "wri/validation/canister_validation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <fmt/core.h>

#include "wri/core/body_excitation.hpp"
#include "wri/hbm/body.hpp"
#include "wri/iterative/body.hpp"
#include "wri/modal/modes.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/pulse.hpp"
#include "wri/transient/srs.hpp"

namespace wri::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
std::string g4(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("–"); }
std::string e2(double v) { return std::isfinite(v) ? fmt::format("{:.2e}", v) : std::string("–"); }

/// Worst-so-far accumulator of a check value (NaN stays NaN: a missing comparison fails the check).
struct Worst {
  double value = 0.0;
  int count = 0;
  void add(double v) {
    ++count;
    if (!std::isfinite(v) || !std::isfinite(value))
      value = kNaN;
    else
      value = std::max(value, v);
  }
  double get() const { return count > 0 ? value : kNaN; }
};

constexpr const char* kDirName[3] = {"x", "y", "z"};

// ---------------------------------------------------------------------------------------------
// Modes

void modes_part(const BodySystem& sys, Section& s, std::vector<Check>& checks) {
  const auto t0 = Clock::now();
  const modal::ModeSet stuck = modal::modes(sys, StiffnessState::Stuck);
  const modal::ModeSet slip = modal::modes(sys, StiffnessState::Slipping);
  const auto macs = modal::mac(stuck, slip);
  const Mat6 M = sys.mass_matrix();
  double residual = 0.0, fraction = 0.0;
  for (const modal::ModeSet* set : {&stuck, &slip}) {
    const Mat6 K = sys.stiffness_matrix(set->axis_stiffness);
    for (const modal::Mode& m : set->modes) {
      double num = 0.0, kp = 0.0, mp = 0.0;
      for (int i = 0; i < 6; ++i) {
        double a = 0.0, b = 0.0;
        for (int j = 0; j < 6; ++j) {
          a += K[i][j] * m.shape[j];
          b += M[i][j] * m.shape[j];
        }
        num = std::max(num, std::abs(a - m.omega2 * b));
        kp = std::max(kp, std::abs(a));
        mp = std::max(mp, m.omega2 * std::abs(b));
      }
      residual = std::max(residual, num / std::max(kp, mp));
    }
    for (int j = 0; j < 6; ++j) {
      double sum = 0.0;
      for (const modal::Mode& m : set->modes) sum += m.mass_fraction[j];
      fraction = std::max(fraction, std::abs(sum - 1.0));
    }
  }
  // Thesis Table 7.1 (the modal test): each lies between the slipping and the stuck mode.
  const double table71[6] = {14.66, 22.68, 23.62, 27.89, 30.80, 42.05};
  double outside = 0.0;
  s.body +=
      "**Modes** at the two stiffness limits of every isolator axis (`wri modes --state stuck / slipping`), "
      "effective-mass fractions per direction (x, y, z, rx, ry, rz) and the MAC of mode i stuck with mode i "
      "slipping; the thesis's measured modes (Table 7.1) beside them.\n\n"
      "| mode | stuck [Hz] | dominant | fractions stuck | slipping [Hz] | fractions slipping | MAC | Table 7.1 "
      "[Hz] |\n|---|---|---|---|---|---|---|---|\n";
  auto fr = [](const Vec6& f) {
    std::string r;
    for (int j = 0; j < 6; ++j) r += (j ? " " : "") + fmt::format("{:.2f}", f[j]);
    return r;
  };
  for (std::size_t i = 0; i < stuck.modes.size() && i < slip.modes.size(); ++i) {
    const auto& a = stuck.modes[i];
    const auto& b = slip.modes[i];
    const double lo = b.frequency_hz, hi = a.frequency_hz;
    if (i < 6) outside = std::max(outside, std::max(lo - table71[i], table71[i] - hi) / table71[i]);
    s.body += fmt::format("| {} | {:.2f} | {} | {} | {:.2f} | {} | {:.3f} | {:.2f} |\n", i + 1, a.frequency_hz,
                          kBodyDofNames[static_cast<std::size_t>(a.dominant)], fr(a.mass_fraction), b.frequency_hz,
                          fr(b.mass_fraction), macs[i][i], i < 6 ? table71[i] : kNaN);
  }
  s.body += fmt::format(
      "\nModal solve: max |K phi - w^2 M phi| / max(|K phi|, w^2 |M phi|) = {} over the 12 modes; "
      "effective-mass fractions sum to 1 per direction within {} ({:.2f} s).\n\n",
      e2(residual), e2(fraction), since(t0));
  checks.push_back(make_check("gate.canister.modes_eigen_residual", residual, kGateModalResidual, true,
                              "the stuck and slipping modes satisfy K phi = w^2 M phi (max residual relative to "
                              "max(|K phi|, w^2 |M phi|))"));
  checks.push_back(make_check("gate.canister.modes_mass_fraction_sum", fraction, kGateMassFractionSum, true,
                              "the six modes' effective-mass fractions sum to 1 in each of the six directions"));
  checks.push_back(make_check("report.canister.table71_between_limits", std::max(outside, 0.0), 0.0, false,
                              "each measured mode of thesis Table 7.1 lies between the slipping and the stuck "
                              "mode of the same order (value: the largest distance outside, relative)"));
}

// ---------------------------------------------------------------------------------------------
// Sine sweeps

struct SweepCurve {
  std::vector<double> f, t;  // |X1 / Y| along the base, NaN where not converged
  std::vector<bool> ok;
};

/// The local maxima of a sampled curve (valid points only, interior), largest first.
std::vector<std::size_t> local_maxima(const SweepCurve& c) {
  std::vector<std::size_t> r;
  for (std::size_t i = 1; i + 1 < c.f.size(); ++i)
    if (c.ok[i] && c.ok[i - 1] && c.ok[i + 1] && c.t[i] >= c.t[i - 1] && c.t[i] > c.t[i + 1]) r.push_back(i);
  std::sort(r.begin(), r.end(), [&](std::size_t a, std::size_t b) { return c.t[a] > c.t[b]; });
  return r;
}

struct HbmAt {
  bool ok = false;
  double t = kNaN;  // |X1 / Y|
  hbm::BodyPoint point;
};

double transmissibility(const hbm::BodyPoint& p, const Vec6& row, const Vec6& Yb) {
  double yb = 0.0;
  for (int i = 0; i < 6; ++i) yb += row[i] * Yb[i];
  return std::abs(p.harmonic(row, 1) + yb) / std::abs(yb);
}

/// The absolute displacement along `row` of an HBM point at t_k = k T / N.
std::vector<double> hbm_samples(const hbm::BodyPoint& p, const Vec6& row, const Vec6& Yb, int N) {
  const std::vector<double> c = p.series(row);
  double yb = 0.0;
  for (int i = 0; i < 6; ++i) yb += row[i] * Yb[i];
  std::vector<double> v(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const double ph = 2.0 * M_PI * k / N;
    double x = c[0] + yb * std::cos(ph);
    for (int h = 1; h <= p.harmonics; ++h)
      x += c[static_cast<std::size_t>(2 * h - 1)] * std::cos(h * ph) +
           c[static_cast<std::size_t>(2 * h)] * std::sin(h * ph);
    v[static_cast<std::size_t>(k)] = x;
  }
  return v;
}

/// (z(0), z'(0)) of an HBM point: the time-domain start.
std::vector<double> hbm_state(const hbm::BodyPoint& p, double w) {
  std::vector<double> y(12, 0.0);
  for (int k = 0; k < 6; ++k) {
    y[static_cast<std::size_t>(k)] = p.coefficient(k, 0);
    for (int h = 1; h <= p.harmonics; ++h) {
      y[static_cast<std::size_t>(k)] += p.coefficient(k, 2 * h - 1);
      y[static_cast<std::size_t>(6 + k)] += h * w * p.coefficient(k, 2 * h);
    }
  }
  return y;
}

void sweep_part(const BodySystem& sys, bool quick, Section& s, std::vector<Check>& checks) {
  const auto t_all = Clock::now();
  const iterative::BodySolver it(sys, Definition::FirstHarmonic);
  hbm::Options o1;
  o1.harmonics = 1;
  o1.samples = 2048;
  hbm::BodyHarmonicBalance hb1(sys, o1);
  const int H = 7;
  hbm::Options o7;
  o7.harmonics = H;
  o7.samples = 1024;
  hbm::BodyHarmonicBalance hb7(sys, o7);
  const std::vector<double> levels = quick ? std::vector<double>{5.0} : std::vector<double>{2.0, 5.0};
  const int n_grid = quick ? 16 : 40;
  std::vector<double> grid;
  for (int i = 0; i < n_grid; ++i) grid.push_back(6.0 * std::pow(45.0 / 6.0, static_cast<double>(i) / (n_grid - 1)));
  const int N = 256;
  transient::PeriodicOptions po;
  po.rtol = quick ? 1e-9 : 1e-10;
  po.periodicity_tolerance = quick ? 1e-6 : 1e-7;  // above the map's noise floor at each rtol
  po.samples_per_period = N;
  po.max_periods = 400;

  Worst gate_h1, gate_td, first_td, mean_td, plain_td;
  std::string plain_note;
  std::string table =
      "| direction | base [m/s^2] | method | converged | resonance [Hz] | peak \\|T\\| | time-domain at the peak | "
      "\\|T1\\| difference | largest difference / peak | mean difference / peak | periods (Newton iterations) | time "
      "[s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  Figure fig;
  fig.file = "canister-sweep";
  fig.caption = "Canister: CG transmissibility along the base direction, iterative, HBM H = 7 and time domain";
  double t_it = 0.0, t_h1 = 0.0, t_h7 = 0.0, t_td = 0.0;
  int td_points = 0;
  for (int d = 0; d < 3; ++d) {
    FigurePanel panel;
    panel.title = fmt::format("base acceleration along {}", kDirName[d]);
    panel.xlabel = "frequency [Hz]";
    panel.ylabel = fmt::format("|X1/Y| of cg.{}", kDirName[d]);
    panel.logy = true;
    Vec3 dir{0.0, 0.0, 0.0};
    dir[static_cast<std::size_t>(d)] = 1.0;
    Vec6 row{};
    row[static_cast<std::size_t>(d)] = 1.0;
    for (double A : levels) {
      const BodyExcitation x = BodyExcitation::along(Excitation::base_acceleration(A), dir, sys.body.cg_m);
      // Iterative by continuation over the grid (as wri sweep runs it).
      auto t0 = Clock::now();
      const iterative::BodySweep sw = iterative::sweep_body(it, x, grid);
      t_it += since(t0);
      SweepCurve ci, c1, c7;
      int multiple = 0;
      for (std::size_t g = 0; g < grid.size(); ++g) {
        const auto& p = sw.points[g];
        const bool ok = !p.solutions.empty() && p.solutions.front().converged() && !p.multiple;
        multiple += p.multiple ? 1 : 0;
        const double Y = std::abs(x.base_motion(2.0 * M_PI * grid[g])[static_cast<std::size_t>(d)]);
        ci.f.push_back(grid[g]);
        ci.ok.push_back(ok);
        ci.t.push_back(ok ? std::abs(p.solutions.front().absolute[static_cast<std::size_t>(d)]) / Y : kNaN);
      }
      // HBM H = 1 and H = 7 along the grid, each point from the previous converged one.
      std::vector<double> prev1, prev7;
      Worst level_h1;
      std::vector<hbm::BodyPoint> p7(grid.size());
      for (std::size_t g = 0; g < grid.size(); ++g) {
        const double w = 2.0 * M_PI * grid[g];
        const Vec6 Yb = x.base_motion(w);
        t0 = Clock::now();
        const hbm::BodyPoint a = hb1.solve(x, grid[g], prev1);
        t_h1 += since(t0);
        t0 = Clock::now();
        p7[g] = hb7.solve(x, grid[g], prev7);
        t_h7 += since(t0);
        c1.f.push_back(grid[g]);
        c1.ok.push_back(a.converged());
        c1.t.push_back(a.converged() ? transmissibility(a, row, Yb) : kNaN);
        c7.f.push_back(grid[g]);
        c7.ok.push_back(p7[g].converged());
        c7.t.push_back(p7[g].converged() ? transmissibility(p7[g], row, Yb) : kNaN);
        if (a.converged()) prev1 = a.coefficients;
        if (p7[g].converged()) prev7 = p7[g].coefficients;
        // Gate: iterative = HBM(H = 1), the complex first harmonic, where both converged.
        if (ci.ok[g] && a.converged()) {
          const auto& sol = sw.points[g].solutions.front();
          const std::complex<double> Xh = a.harmonic(row, 1) + Yb[static_cast<std::size_t>(d)];
          level_h1.add(std::abs(Xh - sol.absolute[static_cast<std::size_t>(d)]) /
                       std::abs(Yb[static_cast<std::size_t>(d)]));
        }
      }
      double peak_it = 0.0;
      for (std::size_t g = 0; g < grid.size(); ++g)
        if (ci.ok[g]) peak_it = std::max(peak_it, ci.t[g]);
      gate_h1.add(level_h1.get() / peak_it);
      auto count = [](const SweepCurve& c) { return static_cast<int>(std::count(c.ok.begin(), c.ok.end(), true)); };
      auto peak_of = [](const SweepCurve& c) {
        const auto m = local_maxima(c);
        PeakEstimate e;
        if (m.empty()) return e;
        const std::size_t i = m.front();
        return parabola_vertex(c.f[i - 1], c.t[i - 1], c.f[i], c.t[i], c.f[i + 1], c.t[i + 1]);
      };
      const PeakEstimate pi_ = peak_of(ci), p1_ = peak_of(c1);
      table += fmt::format(
          "| {} | {:g} | iterative (first harmonic) | {}/{}{} | {} | {} | | | | | | |\n", kDirName[d], A, count(ci),
          grid.size(), multiple ? fmt::format(" ({} with several solutions)", multiple) : "", g4(pi_.x), g4(pi_.value));
      table += fmt::format("| {} | {:g} | HBM H = 1 | {}/{} | {} | {} | | | | | | |\n", kDirName[d], A, count(c1),
                           grid.size(), g4(p1_.x), g4(p1_.value));
      // HBM H = 7 peaks refined by golden section, then the time-domain reference there.
      const auto maxima = local_maxima(c7);
      const std::size_t n_peaks = std::min<std::size_t>(maxima.size(), 1);
      // quick: the time domain along z only (the direction of the tension/compression asymmetry)
      const bool with_time_domain = !quick || d == 2;
      if (maxima.empty())
        table += fmt::format("| {} | {:g} | HBM H = {} | {}/{} | no peak inside the grid | | | | | | | |\n",
                             kDirName[d], A, H, count(c7), grid.size());
      FigureSeries td_series;
      td_series.title = "time domain (shooting)";
      td_series.points = true;
      for (std::size_t k = 0; k < n_peaks; ++k) {
        const std::size_t i = maxima[k];
        t0 = Clock::now();
        std::vector<double> start = p7[i].coefficients;
        auto eval = [&](double f) {
          HbmAt r;
          r.point = hb7.solve(x, f, start);
          r.ok = r.point.converged();
          if (r.ok) r.t = transmissibility(r.point, row, x.base_motion(2.0 * M_PI * f));
          return r;
        };
        // golden section on [f_{i-1}, f_{i+1}]
        double a = grid[i - 1], b = grid[i + 1];
        const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
        double c = b - gr * (b - a), e = a + gr * (b - a);
        HbmAt fc = eval(c), fe = eval(e);
        bool ok = fc.ok && fe.ok;
        for (int itg = 0; itg < (quick ? 14 : 22) && ok; ++itg) {
          if (fc.t > fe.t) {
            b = e, e = c, fe = fc;
            c = b - gr * (b - a);
            fc = eval(c);
            ok = fc.ok;
          } else {
            a = c, c = e, fc = fe;
            e = a + gr * (b - a);
            fe = eval(e);
            ok = fe.ok;
          }
        }
        t_h7 += since(t0);
        if (!ok) {
          table += fmt::format(
              "| {} | {:g} | HBM H = {} | {}/{} | peak not refined (a point did not converge) | | | | "
              "| | | |\n",
              kDirName[d], A, H, count(c7), grid.size());
          gate_td.add(kNaN);
          continue;
        }
        const HbmAt& best = fc.t > fe.t ? fc : fe;
        const double f_peak = fc.t > fe.t ? c : e;
        if (!with_time_domain) {
          table += fmt::format(
              "| {} | {:g} | HBM H = {} (peak) | {}/{} | {:.4g} | {:.4g} | not run (--quick) | | | | "
              "| |\n",
              kDirName[d], A, H, count(c7), grid.size(), f_peak, best.t);
          continue;
        }
        // Time domain at the peak (and, in the full run, 3 % either side of it).
        const std::vector<double> fs =
            quick ? std::vector<double>{f_peak} : std::vector<double>{0.97 * f_peak, f_peak, 1.03 * f_peak};
        for (double f : fs) {
          const HbmAt h = f == f_peak ? best : eval(f);
          const double w = 2.0 * M_PI * f;
          const Vec6 Yb = x.base_motion(w);
          if (!h.ok) {
            gate_td.add(kNaN);
            table += fmt::format("| {} | {:g} | HBM H = {} | at {:.4g} Hz: {} | | | | | | | | |\n", kDirName[d], A, H,
                                 f, hbm::to_string(h.point.status));
            continue;
          }
          transient::PeriodicOptions pt = po;
          pt.outputs = {parse_body_output(fmt::format("cg.{}", kDirName[d]), sys)};
          pt.initial_state = hbm_state(h.point, w);
          t0 = Clock::now();
          const transient::PeriodicResult tr = transient::periodic_response(sys, x, f, pt);
          const double dt = since(t0);
          t_td += dt;
          ++td_points;
          if (!tr.ok()) {
            gate_td.add(kNaN);
            table += fmt::format("| {} | {:g} | time domain | at {:.4g} Hz: {} ({}) | | | | | | {} | {:.2f} |\n",
                                 kDirName[d], A, f, to_string(tr.status), tr.message, tr.periods, dt);
            continue;
          }
          // The oscillating parts (each signal less its own mean over the period) and the means.
          const std::vector<double> hs = hbm_samples(h.point, row, Yb, N);
          const auto& ts = tr.outputs[0].samples;
          double mh = 0.0, mt = 0.0;
          for (int q = 0; q < N; ++q) {
            mh += hs[static_cast<std::size_t>(q)] / N;
            mt += ts[static_cast<std::size_t>(q)] / N;
          }
          double diff = 0.0, pk = 0.0;
          for (int q = 0; q < N; ++q) {
            diff = std::max(diff,
                            std::abs((hs[static_cast<std::size_t>(q)] - mh) - (ts[static_cast<std::size_t>(q)] - mt)));
            pk = std::max(pk, std::abs(ts[static_cast<std::size_t>(q)] - mt));
          }
          mean_td.add(std::abs(mh - mt) / pk);
          const double rel = diff / pk;
          const double Y = std::abs(Yb[static_cast<std::size_t>(d)]);
          const double t1 = std::abs(tr.outputs[0].first_harmonic) / Y;
          const std::complex<double> X7 = h.point.harmonic(row, 1) + Yb[static_cast<std::size_t>(d)];
          const double d1 = std::abs(X7 - tr.outputs[0].first_harmonic) / std::abs(tr.outputs[0].first_harmonic);
          gate_td.add(rel);
          first_td.add(d1);
          td_series.x.push_back(f);
          td_series.y.push_back(t1);
          table += fmt::format(
              "| {} | {:g} | HBM H = {} {} | {}/{} | {:.4g} | {:.4g} | \\|T1\\| = {:.5g} | {} | {} | {} | {} ({}) | "
              "{:.2f} |\n",
              kDirName[d], A, H, f == f_peak ? "(peak)" : "(near the peak)", count(c7), grid.size(), f, h.t, t1, e2(d1),
              e2(rel), e2(std::abs(mh - mt) / pk), tr.periods, tr.iterations, dt);
          // Full run, at the peak of the higher level: a plain run from the same start, the reference's
          // other method, to the same orbit (the whole signal, mean included).
          if (!quick && f == f_peak && A == levels.back()) {
            transient::PeriodicOptions pp = pt;
            pp.method = transient::PeriodicMethod::Plain;
            t0 = Clock::now();
            const transient::PeriodicResult pl = transient::periodic_response(sys, x, f, pp);
            t_td += since(t0);
            if (!pl.ok()) {
              plain_td.add(kNaN);
              plain_note += fmt::format(" {}: {};", kDirName[d], pl.message);
              continue;
            }
            double dp = 0.0;
            for (int q = 0; q < N; ++q)
              dp = std::max(
                  dp, std::abs(pl.outputs[0].samples[static_cast<std::size_t>(q)] - ts[static_cast<std::size_t>(q)]));
            plain_td.add(dp / pk);
            plain_note += fmt::format(" {} {:.2e} ({} periods);", kDirName[d], dp / pk, pl.periods);
          }
        }
      }
      if (A == levels.back()) {
        panel.series.push_back({fmt::format("iterative, {:g} m/s^2", A), ci.f, ci.t, false, false, 1});
        panel.series.push_back({fmt::format("HBM H = {}, {:g} m/s^2", H, A), c7.f, c7.t, true, false, 1});
        if (!td_series.x.empty()) panel.series.push_back(td_series);
      }
    }
    fig.panels.push_back(std::move(panel));
  }
  s.figures.push_back(std::move(fig));
  s.body += fmt::format(
      "**Sine sweeps** of base acceleration along x, y and z ({} m/s^2; {} frequencies 6-45 Hz, geometric): the "
      "iterative first-harmonic method by continuation over the grid, harmonic balance with H = 1 (AFT N = 2048) and "
      "H = {} (N = 1024) from point to point. Resonance = the parabola through the largest grid value and its "
      "neighbours (HBM H = {}: golden section on its own solves). The time-domain reference "
      "(`transient::periodic_response`, shooting: plain periods while they contract fast enough, then Newton on "
      "(z, z')(0) with the laws settled on their turning points; docs/shock.md; "
      "step tolerance {:g}, periodic to {:g}) starts from the HBM state and is compared over one period ({} samples) "
      "with the HBM time signal of the CG's absolute displacement along the base (each less its mean; the means "
      "apart){}; rows with several iterative "
      "solutions or an unconverged point are counted and left out.\n\n",
      levels.size() == 1 ? fmt::format("{:g}", levels[0]) : fmt::format("{:g} and {:g}", levels[0], levels[1]),
      grid.size(), H, H, po.rtol, po.periodicity_tolerance, N,
      quick ? ", along z only in --quick" : ", at the peak and 3 % either side");
  s.body += table;
  s.body += fmt::format(
      "\nIterative vs HBM H = 1: largest |X1_HBM - X1_iterative| / |Y| relative to the sweep's peak |T| = {} over the "
      "converged points. HBM H = {} vs "
      "time domain: first harmonic {}, time signal {} of its peak. Times: iterative {:.2f} s, HBM H = 1 {:.2f} s, "
      "HBM H = {} {:.2f} s, time domain {:.2f} s ({} points); sweeps {:.1f} s in all.\n\n",
      e2(gate_h1.get()), H, e2(first_td.get()), e2(gate_td.get()), t_it, t_h1, H, t_h7, t_td, td_points, since(t_all));
  if (!quick) {
    s.body += fmt::format(
        "Shooting against a plain run from the same start at the peaks of {:g} m/s^2 (largest difference over the "
        "period, mean included, relative to the peak):{}\n\n",
        levels.back(), plain_note);
    // 100 x the periodicity tolerance: the mean offset is nearly neutral (stuck sliders hold it),
    // so two runs each periodic to the tolerance may sit apart by many times it along it.
    checks.push_back(make_check("report.canister.shooting_vs_plain_run", plain_td.get(),
                                100.0 * po.periodicity_tolerance, false,
                                "the time-domain reference by shooting against a plain run from the same start (the "
                                "whole CG signal along the base, relative to its peak), at the peaks of the higher "
                                "level"));
  }
  checks.push_back(make_check("gate.canister.iterative_vs_hbm_h1", gate_h1.get(), kGateBodyIterativeHbm1, true,
                              "the iterative first-harmonic method = HBM with H = 1 on the canister (|X1 difference| "
                              "/ |Y| of the CG along the base relative to the sweep's peak |T|, x, y, z sweeps, "
                              "converged points)"));
  checks.push_back(make_check("gate.canister.hbm_vs_time_domain", gate_td.get(), kGateBodyHbmTransient, true,
                              fmt::format("HBM H = {} = the time-domain periodic state at the resonance peaks (largest "
                                          "difference of the CG displacement along the base over a period / its "
                                          "peak)",
                                          H)));
  checks.push_back(make_check("report.canister.hbm_vs_time_domain_first_harmonic", first_td.get(),
                              kGateBodyHbmTransient, false,
                              fmt::format("HBM H = {} first harmonic of the CG along the base against the time "
                                          "domain's, relative",
                                          H)));
}

// ---------------------------------------------------------------------------------------------
// Shock

void shock_part(const BodySystem& sys, bool quick, Section& s, std::vector<Check>& checks) {
  const auto t_all = Clock::now();
  const double A = 15.0 * transient::kStandardGravity, tau = 0.011;
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, A, tau);
  transient::TransientOptions o;
  o.rtol = 1e-9;
  o.duration_s = quick ? 0.15 : 0.3;
  o.sample_interval_s = tau / 1000.0;
  Worst energy, srs_err;
  std::string table =
      "| direction | peak \\|a\\| cg.x / cg.y / cg.z [g] | largest \\|deflection\\| tc / shear / roll [mm] (mount) | "
      "energy balance error | hysteretic / input energy | steps (reversals) | time [s] |\n"
      "|---|---|---|---|---|---|---|\n";
  const std::vector<double> srs_f = transient::octave_frequencies(5.0, 500.0, quick ? 3 : 6);
  for (int d = 0; d < 3; ++d) {
    Vec3 dir{0.0, 0.0, 0.0};
    dir[static_cast<std::size_t>(d)] = 1.0;
    const auto t0 = Clock::now();
    const transient::TransientResult r = transient::simulate_shock(sys, pulse, dir, o);
    const double dt = since(t0);
    if (!r.ok()) {
      energy.add(kNaN);
      table += fmt::format("| {} | {} ({}) | | | | | {:.2f} |\n", kDirName[d], transient::to_string(r.status),
                           r.message, dt);
      continue;
    }
    std::array<double, 3> peak{kNaN, kNaN, kNaN};
    double largest = 0.0;
    for (int c = 0; c < 3; ++c) {
      for (std::size_t k = 0; k < r.outputs.size(); ++k)
        if (r.outputs[k].kind == BodyOutput::Kind::Cg && r.outputs[k].component == c)
          peak[static_cast<std::size_t>(c)] = r.peak[k];
      largest = std::max(largest, peak[static_cast<std::size_t>(c)]);
    }
    std::string acc;
    for (int c = 0; c < 3; ++c) {
      // A direction the pulse does not drive (by symmetry) moves by round-off: it reads 0.
      const double pk = peak[static_cast<std::size_t>(c)];
      acc += (c ? " / " : "") +
             (pk < 1e-12 * largest ? std::string("0") : fmt::format("{:.3g}", pk / transient::kStandardGravity));
    }
    std::string defl;
    for (int ax = 0; ax < 3; ++ax) {
      double best = -1.0;
      std::string who;
      for (const auto& e : r.axes)
        if (e.axis == ax) {
          const double v = std::max(std::abs(e.max_m), std::abs(e.min_m));
          if (v > best) best = v, who = e.mount;
        }
      defl += (ax ? " / " : "") + (best >= 0.0 ? fmt::format("{:.3g} ({})", 1e3 * best, who) : std::string("–"));
    }
    energy.add(r.energy.relative_error);
    table += fmt::format("| {} | {} | {} | {} | {:.3f} | {} ({}) | {:.2f} |\n", kDirName[d], acc, defl,
                         e2(r.energy.relative_error), r.energy.hysteretic_J / r.energy.input_J, r.stats.accepted,
                         r.stats.reversals, dt);
    if (d == 0) {  // the input is the same pulse along every direction: its SRS once
      const auto srs = transient::shock_response_spectrum(r.base_accel_m_per_s2, o.sample_interval_s, srs_f, 0.0);
      for (const auto& p : srs) {
        const double ref = transient::half_sine_srs_undamped(A, tau, p.frequency_hz);
        srs_err.add(std::abs(p.maximax - ref) / ref);
      }
    }
  }
  s.body += fmt::format(
      "**Half-sine shock** 15 g 11 ms along x, y and z (`wri shock`, docs/shock.md: Dormand-Prince with every "
      "isolator axis's reversals located, step tolerance 1e-9, {:g} s record): peak absolute accelerations of the CG, "
      "the largest deflection of any mount per axis kind, and the integration's energy balance "
      "(|W_in - KE - W_visc - W_mount| / the largest term). The SRS of the recorded input (undamped, {} frequencies "
      "5-500 Hz) against the closed-form half-sine spectrum: largest error {} ({:.2f} s in all).\n\n",
      o.duration_s, srs_f.size(), e2(srs_err.get()), since(t_all));
  s.body += table;
  checks.push_back(make_check("gate.canister.shock_energy_balance", energy.get(), kGateShockEnergy, true,
                              "energy balance of the canister's half-sine transients (x, y, z): largest "
                              "|W_in - KE - W_visc - W_mount| relative to the largest term"));
  checks.push_back(make_check("gate.canister.srs_half_sine_closed_form", srs_err.get(), kGateSrsClosedForm, true,
                              "SRS (undamped, maximax) of the sampled half-sine input against the closed-form "
                              "spectrum, 5-500 Hz"));
}

}  // namespace

Section canister_section(const BodySystem& canister, bool quick, std::vector<Check>& checks) {
  Section s;
  s.heading = "Rigid body: the canister on ten isolators";
  s.intro =
      "validation/cases/canister.json (docs/multibody.md): a 12 kg box on six isolators at 45 deg under the base and "
      "four at the ceiling, each axis from the typeB model with tension/compression asymmetry. Its modes at the two "
      "stiffness limits, sine sweeps along x, y and z by three methods with the exact time-domain periodic state at "
      "the resonances, and a half-sine shock.";
  modes_part(canister, s, checks);
  sweep_part(canister, quick, s, checks);
  shock_part(canister, quick, s, checks);
  return s;
}

}  // namespace wri::validation
