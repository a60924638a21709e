// Floquet stability of harmonic balance on the rigid body (wri/hbm/body.hpp): four identical
// mounts whose vertical motion is the single-axis system against the single-axis solver's
// multipliers and verdicts (Jenkins elements that slip, a hardening spring: a curve with two folds),
// stability changing exactly at the located folds, the verdict against an independent time
// integration started from the harmonic-balance orbit slightly perturbed, the multipliers not
// depending on the sample the map starts from (clamp states that hang from before the start, on the
// canister), and Floquet against Hill where the law has no memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/dahl.hpp"
#include "wri/core/hysteresis_law.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/hbm/body.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/hbm/solver.hpp"

namespace {

using namespace wri;
constexpr double kPi = 3.14159265358979323846;
/// Body against single-axis multiplier: the same discrete map (the body's vertical block is the
/// single-axis map, the other DOFs decouple by symmetry), built from orbits that agree to the
/// Newton tolerance (1e-10 of the forcing) and by eigenvalue problems of different size.
constexpr double kMultiplierTol = 1e-7;
/// Start-sample invariance: the same product of step maps in another cyclic order, to rounding.
constexpr double kCyclicTol = 1e-9;
/// Hill (H harmonics) against Floquet (Newmark on N samples) for a memory-free law: two
/// discretisations of the same exponent. At H = 5 the largest unstable exponents differ by
/// 4e-4 w at N = 256, 1.8e-5 w at N = 1024 (the map's O(dt^2)) and 4e-5 w at N = 4096 (Hill's
/// truncation); at N = 1024:
constexpr double kHillFloquetTol = 1e-4;

std::string source(const std::string& rel) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + rel;
}

/// Four identical mounts at (+-a, +-b, 0) under a CG at (0, 0, zc) (as test_hbm_body.cpp), tc
/// vertical with `model`, shear and roll `lateral`, a dashpot c / 4 on every axis.
BodySystem four_vertical(const IsolatorModelPtr& model, double m, double c, double spread,
                         const IsolatorModelPtr& lateral) {
  BodySystem s;
  s.name = "four";
  s.body.mass_kg = m;
  s.body.inertia_kg_m2 = {Vec3{0.05, 0.0, 0.0}, Vec3{0.0, 0.08, 0.0}, Vec3{0.0, 0.0, 0.1}};
  s.body.cg_m = {0.0, 0.0, 0.1};
  int i = 0;
  for (double x : {-0.2 * spread, 0.2 * spread})
    for (double y : {-0.15 * spread, 0.15 * spread}) {
      Mount mt;
      mt.name = "M" + std::to_string(++i);
      mt.at_m = {x, y, 0.0};
      mt.axes = {Vec3{0.0, 0.0, 1.0}, Vec3{1.0, 0.0, 0.0}, Vec3{0.0, 1.0, 0.0}};
      mt.models = {model, lateral, lateral};
      mt.viscous_Ns_per_m = {c / 4, c / 4, c / 4};
      s.mounts.push_back(mt);
    }
  return s;
}

/// m z'' + c z' + k z + g3 z^3 + (Jenkins element) = F cos(w t) on four mounts: 60 % of k and
/// the cubic term as the spring, 40 % as one Jenkins element that slips on the resonant branch
/// (slip force 0.05 N in all, slip at 1.25e-5 m; the resonance reaches 7e-4 m at F = 0.2 N),
/// so the law has memory and the curve still folds (the hardening spring). The mounts sit close
/// under the CG so the vertical motion barely pumps the rocking modes (test_hbm_body.cpp's
/// Duffing case); shear and roll are linear springs.
struct Hardening {
  static constexpr double m = 1.0, k = 1e4, g3 = 1e10, c = 2.0, slip = 0.05, force = 0.2;
  IsolatorModelPtr law = std::make_shared<MasingModel>(std::array<double, 3>{0.6 * k / 4, 0.0, g3 / 4},
                                                       std::vector<JenkinsElement>{{0.4 * k / 4, slip / 4}});
  IsolatorModelPtr lateral = std::make_shared<MasingModel>(k / 4, std::vector<JenkinsElement>{});
  BodySystem body = four_vertical(law, m, c, 0.01, lateral);
  System single() const {
    System s;
    s.name = "hardening";
    s.mass_kg = m;
    s.isolators = 4;
    s.viscous_Ns_per_m = c;
    s.isolator = law;
    return s;
  }
  Excitation excitation() const {
    Excitation ex;
    ex.kind = ExcitationKind::Force;
    ex.level = force;
    return ex;
  }
  BodyExcitation body_excitation() const {
    return BodyExcitation::along(excitation(), {0.0, 0.0, 1.0}, body.body.cg_m);
  }
};

/// The single-axis point with the body point's vertical coefficients, its stability by the
/// single-axis solver.
hbm::Point single_axis_verdict(hbm::HarmonicBalance& hs, const hbm::BodyPoint& pb, const Excitation& ex) {
  hbm::Point ps;
  ps.frequency_hz = pb.frequency_hz;
  ps.excitation = ex;
  ps.status = hbm::PointStatus::Converged;
  for (int i = 0; i < 2 * pb.harmonics + 1; ++i) ps.coefficients.push_back(pb.coefficient(2, i));
  hs.stability(ps);
  return ps;
}

double largest_modulus(const std::vector<std::complex<double>>& mu) {
  double m = 0.0;
  for (const auto& z : mu) m = std::max(m, std::abs(z));
  return m;
}

TEST(HbmBodyStability, FourMountsHaveTheSingleAxisMultipliersAndVerdicts) {
  const Hardening hd;
  hbm::Options o;
  o.harmonics = 3;
  hbm::HarmonicBalance hs(hd.single(), o);
  hbm::BodyHarmonicBalance hb(hd.body, o);
  const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, hd.body_excitation(), 10.0, 40.0);
  ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
  ASSERT_EQ(cb.folds.size(), 2u);
  int stable = 0, unstable = 0;
  for (const hbm::BodyPoint& pb : cb.points) {
    ASSERT_NE(pb.stability, hbm::Stability::Unknown) << pb.frequency_hz;
    const hbm::Point ps = single_axis_verdict(hs, pb, hd.excitation());
    EXPECT_EQ(pb.stability, ps.stability) << pb.frequency_hz;
    (pb.stability == hbm::Stability::Stable ? stable : unstable)++;
    // The single axis's largest multiplier is one of the body's.
    const double t = 1.0 / pb.frequency_hz, mu_s = std::exp(ps.max_exponent_real * t);
    const std::vector<std::complex<double>> mu = hb.floquet_multipliers(pb);
    ASSERT_FALSE(mu.empty());
    double nearest = 1e300;
    for (const auto& z : mu) nearest = std::min(nearest, std::abs(std::abs(z) - mu_s));
    EXPECT_LE(nearest, kMultiplierTol * std::max(1.0, mu_s)) << pb.frequency_hz;
    // Where unstable the vertical mode is the largest (the other DOFs are linear and damped).
    if (pb.stability == hbm::Stability::Unstable) {
      EXPECT_NEAR(largest_modulus(mu), mu_s, kMultiplierTol * mu_s) << pb.frequency_hz;
      EXPECT_NEAR(pb.max_exponent_real, ps.max_exponent_real, kMultiplierTol * mu_s / t) << pb.frequency_hz;
    }
  }
  EXPECT_GT(stable, 0);
  EXPECT_GT(unstable, 0);
}

TEST(HbmBodyStability, BoucWenAndDahlMountsHaveTheSingleAxisMultipliers) {
  // The one-state laws (the internal state's perturbation is a state of the map): the Bouc-Wen
  // benchmark's isolator (n = 1, exact flow) and a Dahl isolator, four of them, force along z.
  const System bw = io::read_system(source("validation/cases/bouc-wen-benchmark.json"));
  const auto dahl = std::make_shared<DahlModel>(2.0e4, 5.0, 2e-4);
  for (const IsolatorModelPtr& law : {bw.isolator, IsolatorModelPtr(dahl)}) {
    const auto lateral = std::make_shared<MasingModel>(5e4, std::vector<JenkinsElement>{});
    const BodySystem body = four_vertical(law, bw.mass_kg, bw.viscous_Ns_per_m, 0.01, lateral);
    System single = bw;
    single.isolators = 4;
    single.isolator = law;
    hbm::Options o;
    o.harmonics = 5;
    hbm::HarmonicBalance hs(single, o);
    hbm::BodyHarmonicBalance hb(body, o);
    Excitation ex;
    ex.kind = ExcitationKind::Force;
    ex.level = 5.0;
    const BodyExcitation be = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, body.body.cg_m);
    const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, be, 10.0, 120.0);
    ASSERT_EQ(cb.status, hbm::CurveStatus::Completed) << law->kind() << " " << hbm::to_string(cb.status).data();
    for (const hbm::BodyPoint& pb : cb.points) {
      ASSERT_NE(pb.stability, hbm::Stability::Unknown) << law->kind() << " " << pb.frequency_hz;
      const hbm::Point ps = single_axis_verdict(hs, pb, ex);
      EXPECT_EQ(pb.stability, ps.stability) << law->kind() << " " << pb.frequency_hz;
      const double mu_s = std::exp(ps.max_exponent_real / pb.frequency_hz);
      double nearest = 1e300;
      for (const auto& z : hb.floquet_multipliers(pb)) nearest = std::min(nearest, std::abs(std::abs(z) - mu_s));
      EXPECT_LE(nearest, kMultiplierTol * std::max(1.0, mu_s)) << law->kind() << " " << pb.frequency_hz;
    }
  }
}

TEST(HbmBodyStability, StabilityChangesExactlyAtTheFolds) {
  const Hardening hd;
  hbm::Options o;
  o.harmonics = 3;
  hbm::BodyHarmonicBalance hb(hd.body, o);
  for (const bool upward : {true, false}) {
    const hbm::BodyCurve cb = upward ? hbm::continue_in_frequency(hb, hd.body_excitation(), 10.0, 40.0)
                                     : hbm::continue_in_frequency(hb, hd.body_excitation(), 40.0, 10.0);
    ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
    ASSERT_EQ(cb.folds.size(), 2u);
    ASSERT_EQ(cb.stability_changes.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      const hbm::BodyFold& f = cb.folds[k];
      EXPECT_TRUE(f.located);
      // The change is between the two points that enclose the turning point.
      EXPECT_EQ(cb.stability_changes[k], f.after_point) << (upward ? "up" : "down") << " fold at " << f.frequency_hz;
    }
    // Unstable between the folds, stable outside.
    const std::size_t f0 = cb.folds[0].after_point, f1 = cb.folds[1].after_point;
    for (std::size_t i = 0; i < cb.points.size(); ++i)
      EXPECT_EQ(cb.points[i].stability, i > f0 && i <= f1 ? hbm::Stability::Unstable : hbm::Stability::Stable)
          << i << " at " << cb.points[i].frequency_hz;
  }
}

// ---------------------------------------------------------------------------------------------
// An independent time integration of the body (classical RK4 with a fixed step, each axis's
// hysteresis law stepped from its state at the step start to each stage's deflection), started
// from the harmonic-balance orbit at t = 0 with a perturbation of the vertical displacement.
struct Integration {
  std::vector<double> deviation;  ///< per period: max over its steps of |z(t) - z_hbm(t)| (vertical)
};

Integration integrate_from_orbit(const BodySystem& sys, const BodyExcitation& ex, const hbm::BodyPoint& pt,
                                 double perturbation_m, int periods, int steps_per_period) {
  const int h = pt.harmonics, nf = 2 * h + 1;
  const double w = 2 * kPi * pt.frequency_hz, dt = 2 * kPi / w / steps_per_period;
  const Mat6 mm = sys.mass_matrix(), cm = sys.damping_matrix();
  const Vec6 load = ex.load_vector(sys.body.cg_m);
  // M^-1 by Gauss-Jordan (6 x 6).
  std::array<std::array<double, 12>, 6> aug{};
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) aug[i][j] = mm[i][j];
    aug[i][6 + i] = 1.0;
  }
  for (int c = 0; c < 6; ++c) {
    int p = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::abs(aug[r][c]) > std::abs(aug[p][c])) p = r;
    std::swap(aug[c], aug[p]);
    const double d = aug[c][c];
    for (double& v : aug[c]) v /= d;
    for (int r = 0; r < 6; ++r) {
      if (r == c) continue;
      const double f = aug[r][c];
      for (int j = 0; j < 12; ++j) aug[r][j] -= f * aug[c][j];
    }
  }
  auto orbit = [&](int dof, double t, double& z, double& v) {
    z = pt.coefficient(dof, 0);
    v = 0.0;
    for (int k = 1; k <= h; ++k) {
      const double a = pt.coefficient(dof, 2 * k - 1), b = pt.coefficient(dof, 2 * k);
      z += a * std::cos(k * w * t) + b * std::sin(k * w * t);
      v += k * w * (-a * std::sin(k * w * t) + b * std::cos(k * w * t));
    }
  };
  (void)nf;
  struct AxisState {
    Vec6 b;
    const HysteresisLaw* law;
    double f_s;
    std::vector<double> state, trial;
  };
  std::vector<AxisState> axes;
  for (std::size_t a = 0; a < sys.mounts.size(); ++a)
    for (int ax = 0; ax < 3; ++ax) {
      const IsolatorModel& model = *sys.mounts[a].models[static_cast<std::size_t>(ax)];
      AxisState s{sys.axis_row(a, ax), model.hysteresis_law(), model.static_force(0.0), {}, {}};
      s.state.resize(s.law->state_size());
      s.trial.resize(s.law->state_size());
      s.law->virgin_state(s.state.data());
      axes.push_back(std::move(s));
    }
  auto deflection = [](const Vec6& b, const std::array<double, 6>& z) {
    double d = 0.0;
    for (int k = 0; k < 6; ++k) d += b[k] * z[k];
    return d;
  };
  // The laws' states on the orbit at t = 0: three periods of the orbit's deflections from virgin.
  std::array<double, 6> z{}, v{};
  double dz_dummy = 0.0;
  for (AxisState& s : axes) {
    double prev = 0.0;
    for (int step = -3 * steps_per_period; step <= 0; ++step) {
      std::array<double, 6> zo{};
      for (int k = 0; k < 6; ++k) orbit(k, step * dt, zo[k], dz_dummy);
      const double d = deflection(s.b, zo);
      s.law->step(s.state.data(), prev, d);
      prev = d;
    }
  }
  for (int k = 0; k < 6; ++k) orbit(k, 0.0, z[k], v[k]);
  std::vector<double> committed(axes.size());
  for (std::size_t e = 0; e < axes.size(); ++e) committed[e] = deflection(axes[e].b, z);
  z[2] += perturbation_m;
  // The perturbation moves each axis from its orbit deflection to the perturbed one.
  for (std::size_t e = 0; e < axes.size(); ++e) {
    const double d = deflection(axes[e].b, z);
    axes[e].law->step(axes[e].state.data(), committed[e], d);
    committed[e] = d;
  }
  auto accel = [&](const std::array<double, 6>& zz, const std::array<double, 6>& vv, double t, bool commit) {
    std::array<double, 6> r{};
    for (int k = 0; k < 6; ++k) {
      r[k] = load[k] * std::cos(w * t);
      for (int l = 0; l < 6; ++l) r[k] -= cm[k][l] * vv[l];
    }
    for (std::size_t e = 0; e < axes.size(); ++e) {
      AxisState& s = axes[e];
      const double d = deflection(s.b, zz);
      double* st = commit ? s.state.data() : s.trial.data();
      if (!commit) std::copy(s.state.begin(), s.state.end(), s.trial.begin());
      const double f = s.law->step(st, committed[e], d).force - s.f_s;
      if (commit) committed[e] = d;
      for (int k = 0; k < 6; ++k) r[k] -= s.b[k] * f;
    }
    std::array<double, 6> a{};
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l) a[k] += aug[k][6 + l] * r[l];
    return a;
  };
  Integration out;
  double t = 0.0;
  for (int per = 0; per < periods; ++per) {
    double dev = 0.0;
    for (int step = 0; step < steps_per_period; ++step) {
      std::array<double, 6> z2, v2, z3, v3, z4, v4;
      const auto a1 = accel(z, v, t, false);
      for (int k = 0; k < 6; ++k) z2[k] = z[k] + 0.5 * dt * v[k], v2[k] = v[k] + 0.5 * dt * a1[k];
      const auto a2 = accel(z2, v2, t + 0.5 * dt, false);
      for (int k = 0; k < 6; ++k) z3[k] = z[k] + 0.5 * dt * v2[k], v3[k] = v[k] + 0.5 * dt * a2[k];
      const auto a3 = accel(z3, v3, t + 0.5 * dt, false);
      for (int k = 0; k < 6; ++k) z4[k] = z[k] + dt * v3[k], v4[k] = v[k] + dt * a3[k];
      const auto a4 = accel(z4, v4, t + dt, false);
      for (int k = 0; k < 6; ++k) {
        z[k] += dt / 6 * (v[k] + 2 * v2[k] + 2 * v3[k] + v4[k]);
        v[k] += dt / 6 * (a1[k] + 2 * a2[k] + 2 * a3[k] + a4[k]);
      }
      t += dt;
      accel(z, v, t, true);  // commit the laws at the step's end
      double zo = 0.0, vo = 0.0;
      orbit(2, t, zo, vo);
      dev = std::max(dev, std::abs(z[2] - zo));
    }
    out.deviation.push_back(dev);
  }
  return out;
}

TEST(HbmBodyStability, VerdictAgreesWithTimeIntegrationFromThePerturbedOrbit) {
  // At 14 Hz the hardening curve has three branches: the upper and lower are stable, the middle
  // unstable (exponent ~ +3.6 1/s). From each orbit with z perturbed by 1 % of its amplitude the
  // integration's distance to the orbit decays on the stable branches (to the orbit's own
  // truncation error) and grows on the unstable one (it leaves for another branch).
  const Hardening hd;
  hbm::Options o;
  o.harmonics = 7;
  hbm::BodyHarmonicBalance hb(hd.body, o);
  const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, hd.body_excitation(), 10.0, 40.0);
  ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
  ASSERT_EQ(cb.folds.size(), 2u);
  const double f_hz = 14.0;
  const Vec6 zrow = {0, 0, 1, 0, 0, 0};
  int seen_stable = 0, seen_unstable = 0;
  for (std::size_t i = 0; i + 1 < cb.points.size(); ++i) {
    const double fa = cb.points[i].frequency_hz, fb = cb.points[i + 1].frequency_hz;
    if ((fa - f_hz) * (fb - f_hz) > 0.0) continue;
    // The branch's point at 14 Hz, from the nearer curve point.
    const hbm::BodyPoint& near = std::abs(fa - f_hz) < std::abs(fb - f_hz) ? cb.points[i] : cb.points[i + 1];
    hbm::BodyPoint p = hb.solve(hd.body_excitation(), f_hz, near.coefficients);
    ASSERT_TRUE(p.converged());
    hb.stability(p);
    ASSERT_NE(p.stability, hbm::Stability::Unknown);
    const double amp = std::abs(p.harmonic(zrow, 1));
    const Integration run = integrate_from_orbit(hd.body, hd.body_excitation(), p, 1e-2 * amp, 60, 1024);
    const double first = run.deviation.front(), last = run.deviation.back();
    std::printf("%.1f Hz, |Z1| = %.4e m: %s (exponent %+.3f 1/s), deviation %.3e -> %.3e m\n", f_hz, amp,
                hbm::to_string(p.stability).data(), p.max_exponent_real, first, last);
    if (p.stability == hbm::Stability::Stable) {
      ++seen_stable;
      EXPECT_LT(last, 0.1 * first) << amp;
    } else {
      ++seen_unstable;
      EXPECT_GT(last, 10.0 * first) << amp;
    }
  }
  EXPECT_EQ(seen_stable, 2);
  EXPECT_EQ(seen_unstable, 1);
}

TEST(HbmBodyStability, MultipliersDoNotDependOnTheStartSample) {
  // The canister (690 Jenkins elements per axis, inclined excitation: every axis reverses at its
  // own samples): from another start sample, the stuck elements hang from clamps before it (memory
  // states of the map), and the map is the same product of steps in another cyclic order.
  const BodySystem sys = io::read_body_system(source("validation/cases/canister.json")).system;
  hbm::Options o;
  o.harmonics = 3;
  hbm::BodyHarmonicBalance hb(sys, o);
  BodyExcitation e;
  e.base_input = BaseInput::Displacement;
  e.base_amplitude = 4e-4;
  e.base_direction = {0.2, 0.6, 1.0};
  for (double f : {12.0, 30.0}) {
    hbm::BodyPoint p = hb.solve(e, f);
    ASSERT_TRUE(p.converged()) << f;
    hb.stability(p);
    EXPECT_EQ(p.stability, hbm::Stability::Stable) << f;  // friction and dashpots only dissipate
    std::vector<std::complex<double>> ref = hb.floquet_multipliers(p);
    ASSERT_FALSE(ref.empty());
    auto big = [](std::vector<std::complex<double>> mu) {
      std::vector<double> m;
      for (const auto& z : mu)
        if (std::abs(z) > 1e-3) m.push_back(std::abs(z));
      std::sort(m.begin(), m.end());
      return m;
    };
    const std::vector<double> r = big(ref);
    for (int start : {1, hb.samples() / 3, hb.samples() / 2 + 7}) {
      const std::vector<double> m = big(hb.floquet_multipliers(p, start));
      ASSERT_EQ(m.size(), r.size()) << f << " Hz from sample " << start;
      for (std::size_t k = 0; k < m.size(); ++k) EXPECT_NEAR(m[k], r[k], kCyclicTol) << f << " Hz from " << start;
    }
  }
}

TEST(HbmBodyStability, FloquetAgreesWithHillWithoutMemory) {
  // The Duffing mounts of test_hbm_body.cpp (no memory: Hill's verdict): the Floquet map gives the
  // same verdict at every point not next to a fold and about the same largest exponent.
  const double m = 1.0, k = 1e4, g3 = 1e10, c = 2.0;
  const auto law =
      std::make_shared<MasingModel>(std::array<double, 3>{k / 4, 0.0, g3 / 4}, std::vector<JenkinsElement>{});
  const auto linear = std::make_shared<MasingModel>(k / 4, std::vector<JenkinsElement>{});
  const BodySystem body = four_vertical(law, m, c, 0.01, linear);
  hbm::Options o;
  o.harmonics = 5;
  o.samples = 1024;  // the Floquet map's step (the polynomial law's own default, 32, is for AFT)
  hbm::BodyHarmonicBalance hb(body, o);
  Excitation ex;
  ex.kind = ExcitationKind::Force;
  ex.level = 0.2;
  const BodyExcitation be = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, body.body.cg_m);
  const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, be, 10.0, 30.0);
  ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
  ASSERT_EQ(cb.folds.size(), 2u);
  int compared = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < cb.points.size(); ++i) {
    const hbm::BodyPoint& p = cb.points[i];
    ASSERT_NE(p.stability, hbm::Stability::Unknown);
    const std::vector<std::complex<double>> mu = hb.floquet_multipliers(p);
    ASSERT_FALSE(mu.empty());
    const double w = 2 * kPi * p.frequency_hz, floquet = std::log(largest_modulus(mu)) * p.frequency_hz;
    bool near_fold = false;
    for (const hbm::BodyFold& f : cb.folds) near_fold = near_fold || i == f.after_point || i == f.after_point + 1;
    if (near_fold) continue;
    const bool unstable = largest_modulus(mu) > 1.0 + 1e-6;
    EXPECT_EQ(unstable, p.stability == hbm::Stability::Unstable) << p.frequency_hz;
    if (p.stability == hbm::Stability::Unstable) {
      worst = std::max(worst, std::abs(floquet - p.max_exponent_real) / w);
      EXPECT_NEAR(floquet, p.max_exponent_real, kHillFloquetTol * w) << p.frequency_hz;
    }
    ++compared;
  }
  std::printf("Hill against Floquet: %d points, largest unstable exponent difference %.2e w\n", compared, worst);
  EXPECT_GT(compared, 10);
}

}  // namespace
