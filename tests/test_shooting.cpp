// The time-domain shooting reference (validation/shooting.hpp): the linear closed form, the
// periodicity of the returned orbit, and agreement with converged harmonic balance (H = 31) on the
// two canonical cases.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "cli_support.hpp"
#include "wri/core/io.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/validation/shooting.hpp"

namespace {

using wri::validation::Excitation;
using wri::validation::shoot;
using wri::validation::ShootingOptions;
using wri::validation::ShootingResult;

wri::System load(const char* name) {
  return wri::io::read_system(wri::test::source_path(std::string("validation/cases/") + name + ".json"));
}

// A linear system: thesis-bilinear with viscous damping, driven so gently that its Jenkins element
// never slips (stiffness k_inf + k_1 per isolator).
wri::System linear_system() {
  wri::System s = load("thesis-bilinear");
  s.viscous_Ns_per_m = 20.0;
  return s;
}

TEST(Shooting, LinearClosedForm) {
  const wri::System sys = linear_system();
  const double Y = 1e-7, f = 30.0, w = 2 * M_PI * f;
  const double K = 4 * (5000.0 + 55000.0), m = sys.mass_kg, c = sys.viscous_Ns_per_m;
  const std::complex<double> kc(K, c * w);
  const std::complex<double> T_exact = kc / (kc - m * w * w);
  const ShootingResult r = shoot(sys, Excitation::base_displacement(Y), f);
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_LT(std::abs(r.response - T_exact) / std::abs(T_exact), 1e-8);
  // Sampled x(t) against the closed form X cos(wt) + ... (convention X = a - j b).
  for (std::size_t k = 0; k < r.time_s.size(); k += 17) {
    const double x = std::real(T_exact * Y * std::exp(std::complex<double>(0.0, w * r.time_s[k])));
    EXPECT_NEAR(r.x_m[k], x, 1e-8 * std::abs(T_exact) * Y);
  }
}

TEST(Shooting, ReturnedOrbitIsPeriodic) {
  const wri::System sys = load("thesis-bilinear");
  const ShootingResult r = shoot(sys, Excitation::base_displacement(7.5e-5), 20.0);
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_LE(r.residual, ShootingOptions{}.periodicity_tolerance);
  EXPECT_GE(r.reversals_per_period, 2);
  ASSERT_EQ(r.time_s.size(), 256u);
  EXPECT_EQ(r.time_s.front(), 0.0);
  // The sampled period joins up: the last sample continued by one sample interval with its
  // velocity and acceleration lands on the first (to second order in the interval).
  const double dt = r.time_s[1] - r.time_s[0], w = 2 * M_PI * 20.0, Y = 7.5e-5;
  double x_max = 0.0;
  for (double x : r.x_m) x_max = std::max(x_max, std::abs(x));
  const double v_last = (r.x_m.back() - r.x_m[r.x_m.size() - 2]) / dt;
  EXPECT_NEAR(r.x_m.back() + v_last * dt, r.x_m.front(), 2.0 * (w * dt) * (w * dt) * x_max);
  // Relative displacement z = x - y with y = Y cos(wt).
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    EXPECT_NEAR(r.z_m[k], r.x_m[k] - Y * std::cos(w * r.time_s[k]), 1e-15);
}

TEST(Shooting, InvalidArgumentsAreAStatusOrThrow) {
  const wri::System sys = load("thesis-bilinear");
  EXPECT_EQ(shoot(sys, Excitation::base_displacement(-1.0), 20.0).status,
            wri::validation::ShootingStatus::InvalidArgument);
  ShootingOptions o;
  o.samples = 1;
  EXPECT_THROW(shoot(sys, Excitation::base_displacement(1e-4), 20.0, o), std::invalid_argument);
}

// Peak of a parabola through three equally spaced samples (f_i, v_i), the middle one the largest.
double parabola_peak(const double v[3]) {
  const double d = v[0] - 2.0 * v[1] + v[2];
  const double x = 0.5 * (v[0] - v[2]) / d;  // offset of the vertex in grid steps
  return v[1] - 0.25 * (v[0] - v[2]) * x;
}

struct Agreement {
  double worst = 0.0;                 ///< largest relative difference of |X1/Y| (or |X1/F|)
  double peak_shoot = 0.0, peak_hbm = 0.0;  ///< parabolic peak through the three peak points
};

// Shooting against HBM H = 31 (cold start) on the first harmonic at `freqs`; the three entries from
// `peak_at` on bracket the peak.
Agreement compare(const wri::System& sys, const Excitation& ex, const std::vector<double>& freqs,
                  std::size_t peak_at) {
  wri::hbm::Options ho;
  ho.harmonics = 31;
  ho.samples = 8192;
  wri::hbm::HarmonicBalance hb(sys, ho);
  Agreement a;
  double vs[3], vh[3];
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    const double f = freqs[i];
    const ShootingResult r = shoot(sys, ex, f);
    EXPECT_TRUE(r.converged()) << f << " Hz: " << r.message;
    const wri::hbm::Point p = hb.solve(ex, f);
    EXPECT_TRUE(p.converged()) << f << " Hz";
    const double e = std::abs(r.transmissibility() - p.transmissibility()) / p.transmissibility();
    std::printf("  %s %.3f Hz: shooting %.9g  HBM31 %.9g  rel %.2e  (steps %ld, reversals %ld, it %d)\n",
                sys.name.c_str(), f, r.transmissibility(), p.transmissibility(), e, r.steps_per_period,
                r.reversals_per_period, r.iterations);
    a.worst = std::max(a.worst, e);
    if (i >= peak_at && i < peak_at + 3) {
      vs[i - peak_at] = r.transmissibility();
      vh[i - peak_at] = p.transmissibility();
    }
  }
  a.peak_shoot = parabola_peak(vs);
  a.peak_hbm = parabola_peak(vh);
  std::printf("  %s: worst first-harmonic difference %.2e; peak shooting %.9g, HBM31 %.9g, rel %.2e\n",
              sys.name.c_str(), a.worst, a.peak_shoot, a.peak_hbm,
              std::abs(a.peak_shoot - a.peak_hbm) / a.peak_hbm);
  return a;
}

constexpr double kAgreement = 2e-3;  // 0.2 % (issue 5)

// Measured: worst 3.1e-6 on |X1/Y|, peak 3.0e-6 (the AFT error of the Jenkins kinks at N = 8192).
TEST(ShootingVsHbm, ThesisBilinear) {
  const wri::System sys = load("thesis-bilinear");
  const Agreement a = compare(sys, Excitation::base_displacement(7.5e-5), {15.0, 20.0, 20.7, 20.8, 20.9, 22.0, 30.0}, 2);
  EXPECT_LT(a.worst, kAgreement);
  EXPECT_LT(std::abs(a.peak_shoot - a.peak_hbm), kAgreement * a.peak_hbm);
}

// Measured: worst 3.3e-8 on |X1/F|, peak 2.4e-9.
TEST(ShootingVsHbm, BoucWenBenchmark) {
  const wri::System sys = load("bouc-wen-benchmark");
  const Agreement a = compare(sys, Excitation::force(2.0), {30.0, 36.5, 36.75, 37.0, 40.0}, 1);
  EXPECT_LT(a.worst, kAgreement);
  EXPECT_LT(std::abs(a.peak_shoot - a.peak_hbm), kAgreement * a.peak_hbm);
}

}  // namespace

namespace {

// Regression: at 20.2 Hz the transient of thesis-bilinear decays slowly and Newton alone stalled
// (fixed by the doubling relaxation periods).
TEST(Shooting, SlowTransientConverges) {
  const wri::System sys = load("thesis-bilinear");
  const Excitation ex = Excitation::base_displacement(7.5e-5);
  const ShootingResult r = shoot(sys, ex, 20.2);
  ASSERT_TRUE(r.converged()) << r.message;
  wri::hbm::Options ho;
  ho.harmonics = 31;
  ho.samples = 8192;
  wri::hbm::HarmonicBalance hb(sys, ho);
  const wri::hbm::Point p = hb.solve(ex, 20.2);
  ASSERT_TRUE(p.converged());
  EXPECT_LT(std::abs(r.transmissibility() - p.transmissibility()), kAgreement * p.transmissibility());
}

}  // namespace
