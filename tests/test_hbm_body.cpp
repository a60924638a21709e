// Harmonic balance on the rigid body (wri/hbm/body.hpp): the residual's exact Jacobian against
// central differences on the canister case, four identical vertical isolators under the CG against
// the single-axis solver with n = 4 (and no rotation), a rotated installation giving the same
// mount-axis harmonics, and a continuation curve whose every point balances.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/hbm/body.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/hbm/solver.hpp"

namespace {

using namespace wri;
constexpr double kPi = 3.14159265358979323846;
/// Analytic against central-difference Jacobian, relative to the largest entry. The canister's AFT
/// map is piecewise quadratic in the samples (Jenkins elements and a quadratic spring), so central
/// differences are exact away from the kinks (a slip onset crossing a sample), up to the rounding of
/// the differences, eps |r| / delta. With 690 Jenkins elements some slip onset lies within a step
/// of 1e-7 of the amplitude of a sample (measured 5e-6 at 60 Hz, falling with the step: a kink, not
/// a wrong derivative), so the step is 1e-9 of the amplitude (rounding ~2e-7 of the largest entry).
constexpr double kJacobianTol = 1e-6;
constexpr double kFdStep = 1e-9;
/// Body (n = 4 axes along z) against the single-axis solver: both converged to a residual of 1e-13
/// of the forcing; the solutions differ by that over the conditioning of the balance (at most
/// ~1 / (2 zeta) near resonance), well within 1e-9 of the amplitude.
constexpr double kSingleAxisTol = 1e-9;
/// Motion in the five other DOFs of the symmetric body, relative to the vertical amplitude: zero by
/// symmetry; rounding of the sums over four mounts.
constexpr double kNoRotationTol = 1e-12;
/// Rotated installation: the same equations in rotated coordinates, each solved to 1e-12 of the
/// forcing; the axis harmonics agree to the solution's accuracy.
constexpr double kRotationTol = 1e-8;

std::string source(const std::string& rel) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + rel;
}

BodySystem canister() { return io::read_body_system(source("validation/cases/canister.json")).system; }

BodyExcitation base_along(const Vec3& d, double y) {
  BodyExcitation e;
  e.base_input = BaseInput::Displacement;
  e.base_amplitude = y;
  e.base_direction = d;
  return e;
}

/// Four identical mounts at (+-a, +-b, 0) under a CG at (0, 0, zc), tc vertical, every axis `model`,
/// a dashpot c / 4 on every axis (a total c vertically, as a single-axis file with n = 4).
BodySystem four_vertical(const IsolatorModelPtr& model, double m, double c, double spread = 1.0,
                         IsolatorModelPtr lateral = nullptr) {
  BodySystem s;
  s.name = "four";
  s.body.mass_kg = m;
  s.body.inertia_kg_m2 = {Vec3{0.05, 0.0, 0.0}, Vec3{0.0, 0.08, 0.0}, Vec3{0.0, 0.0, 0.1}};
  s.body.cg_m = {0.0, 0.0, 0.1};
  int i = 0;
  if (!lateral) lateral = model;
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

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(HbmBody, JacobianMatchesCentralDifferencesOnTheCanister) {
  const BodySystem sys = canister();
  hbm::Options o;
  o.harmonics = 3;
  hbm::BodyHarmonicBalance hb(sys, o);
  const BodyExcitation e = base_along({0.3, -0.5, 1.0}, 5e-4);
  for (double f : {8.0, 14.0, 25.0, 60.0}) {
    const hbm::BodyPoint pt = hb.solve(e, f);
    ASSERT_TRUE(pt.converged()) << f << " Hz: " << hbm::to_string(pt.status);
    // At the solution and off it (the solution scaled by 0.7: other slip states).
    for (double scale : {1.0, 0.7}) {
      std::vector<double> q = pt.coefficients;
      for (double& v : q) v *= scale;
      const double w = 2 * kPi * f;
      std::vector<double> r, jac, rp, rm;
      ASSERT_TRUE(hb.residual(e, w, q, r, &jac));
      const int nq = hb.unknowns();
      const double delta = kFdStep * max_abs(q);
      double worst = 0.0;
      const double jmax = max_abs(jac);
      for (int l = 0; l < nq; ++l) {
        std::vector<double> qp = q, qm = q;
        qp[static_cast<std::size_t>(l)] += delta;
        qm[static_cast<std::size_t>(l)] -= delta;
        ASSERT_TRUE(hb.residual(e, w, qp, rp));
        ASSERT_TRUE(hb.residual(e, w, qm, rm));
        for (int k = 0; k < nq; ++k) {
          const double fd = (rp[static_cast<std::size_t>(k)] - rm[static_cast<std::size_t>(k)]) / (2 * delta);
          worst = std::max(worst, std::abs(fd - jac[static_cast<std::size_t>(l * nq + k)]));
        }
      }
      EXPECT_LT(worst / jmax, kJacobianTol) << f << " Hz, scale " << scale;
    }
  }
}

TEST(HbmBody, FourVerticalIsolatorsReproduceTheSingleAxisSolver) {
  const System one = io::read_system(source("validation/cases/thesis-bilinear.json"));
  const double c = 1.5;
  const BodySystem body = four_vertical(one.isolator, one.mass_kg, c);
  System single = one;
  single.viscous_Ns_per_m = c;
  ASSERT_EQ(single.isolators, 4);
  for (int h : {1, 5}) {
    hbm::Options o;
    o.harmonics = h;
    o.residual_tolerance = 1e-13;
    hbm::HarmonicBalance hs(single, o);
    hbm::BodyHarmonicBalance hb(body, o);
    ASSERT_EQ(hs.samples(), hb.samples());
    Excitation ex;
    ex.kind = ExcitationKind::BaseDisplacement;
    ex.level = 7.5e-5;
    const BodyExcitation be = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, body.body.cg_m);
    for (double f : {10.0, 18.0, 22.0, 30.0, 60.0}) {
      const hbm::Point ps = hs.solve(ex, f);
      const hbm::BodyPoint pb = hb.solve(be, f);
      ASSERT_TRUE(ps.converged()) << f;
      ASSERT_TRUE(pb.converged()) << f << " " << hbm::to_string(pb.status);
      const double amp = max_abs(ps.coefficients);
      const int nf = 2 * h + 1;
      for (int i = 0; i < nf; ++i)
        EXPECT_NEAR(pb.coefficient(2, i), ps.coefficients[static_cast<std::size_t>(i)], kSingleAxisTol * amp)
            << "H " << h << ", " << f << " Hz, coefficient " << i;
      for (int k : {0, 1, 3, 4, 5})
        for (int i = 0; i < nf; ++i) {
          const double scale = k >= 3 ? body.radius_of_gyration() : 1.0;
          EXPECT_LE(std::abs(pb.coefficient(k, i)) * scale, kNoRotationTol * amp) << "dof " << k << ", " << f;
        }
    }
  }
}

/// R = Rz(c) Ry(b) Rx(a).
Mat3 rotation(double a, double b, double c) {
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c),
               sc = std::sin(c);
  const Mat3 rx = {Vec3{1, 0, 0}, Vec3{0, ca, -sa}, Vec3{0, sa, ca}};
  const Mat3 ry = {Vec3{cb, 0, sb}, Vec3{0, 1, 0}, Vec3{-sb, 0, cb}};
  const Mat3 rz = {Vec3{cc, -sc, 0}, Vec3{sc, cc, 0}, Vec3{0, 0, 1}};
  auto mul = [](const Mat3& x, const Mat3& y) {
    Mat3 z{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) z[i][j] += x[i][k] * y[k][j];
    return z;
  };
  return mul(rz, mul(ry, rx));
}

Vec3 turn(const Mat3& r, const Vec3& v) {
  Vec3 o{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) o[i] += r[i][k] * v[k];
  return o;
}

TEST(HbmBody, RotatingTheInstallationLeavesEveryAxisUnchanged) {
  const BodySystem sys = canister();
  const Mat3 r = rotation(0.4, -0.7, 1.1);
  BodySystem rot = sys;
  rot.body.cg_m = turn(r, sys.body.cg_m);
  Mat3 ir{};  // R I R^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) ir[i][j] += r[i][k] * sys.body.inertia_kg_m2[k][l] * r[j][l];
  rot.body.inertia_kg_m2 = ir;
  for (Mount& m : rot.mounts) {
    m.at_m = turn(r, m.at_m);
    for (Vec3& a : m.axes) a = turn(r, a);
  }
  hbm::Options o;
  o.harmonics = 3;
  o.residual_tolerance = 1e-12;
  hbm::BodyHarmonicBalance h0(sys, o), h1(rot, o);
  const Vec3 d = {0.2, 0.6, 1.0};
  const BodyExcitation e0 = base_along(d, 4e-4), e1 = base_along(turn(r, d), 4e-4);
  for (double f : {12.0, 30.0}) {
    const hbm::BodyPoint p0 = h0.solve(e0, f), p1 = h1.solve(e1, f);
    ASSERT_TRUE(p0.converged() && p1.converged()) << f;
    double big = 0.0;
    for (std::size_t a = 0; a < sys.mounts.size(); ++a)
      for (int ax = 0; ax < 3; ++ax) big = std::max(big, std::abs(p0.harmonic(sys.axis_row(a, ax), 1)));
    for (std::size_t a = 0; a < sys.mounts.size(); ++a)
      for (int ax = 0; ax < 3; ++ax)
        for (int hh = 0; hh <= 3; ++hh)
          EXPECT_NEAR(std::abs(p0.harmonic(sys.axis_row(a, ax), hh)), std::abs(p1.harmonic(rot.axis_row(a, ax), hh)),
                      kRotationTol * big)
              << sys.mounts[a].name << "." << mount_axis_name(ax) << " h " << hh << " at " << f << " Hz";
  }
}

TEST(HbmBody, ContinuationPointsBalanceAndMatchTheSingleAxisCurve) {
  const System one = io::read_system(source("validation/cases/thesis-bilinear.json"));
  const BodySystem body = four_vertical(one.isolator, one.mass_kg, 0.0);
  hbm::Options o;
  o.harmonics = 3;
  hbm::HarmonicBalance hs(one, o);
  hbm::BodyHarmonicBalance hb(body, o);
  Excitation ex;
  ex.kind = ExcitationKind::BaseDisplacement;
  ex.level = 7.5e-5;
  const BodyExcitation be = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, body.body.cg_m);
  const hbm::Curve cs = hbm::continue_in_frequency(hs, ex, 10.0, 40.0);
  const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, be, 10.0, 40.0);
  ASSERT_EQ(cs.status, hbm::CurveStatus::Completed);
  ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
  // Peak of |z_1| on both curves (the body's largest point and the single-axis's).
  const Vec6 zrow = {0, 0, 1, 0, 0, 0};
  double peak_s = 0.0, peak_b = 0.0;
  for (const auto& p : cs.points) peak_s = std::max(peak_s, p.first_harmonic_amplitude());
  for (const auto& p : cb.points) {
    EXPECT_TRUE(p.converged());
    EXPECT_NE(p.stability, hbm::Stability::Unknown);  // Jenkins elements: the Floquet verdict
    peak_b = std::max(peak_b, std::abs(p.harmonic(zrow, 1)));
    std::vector<double> r;
    ASSERT_TRUE(hb.residual(be, 2 * kPi * p.frequency_hz, p.coefficients, r));
    // Forcing m w^2 Y on the z row; the points are converged to 1e-10 of it (plus rounding).
    const double force = one.mass_kg * std::pow(2 * kPi * p.frequency_hz, 2) * ex.level;
    EXPECT_LT(max_abs(r), 1e-9 * force) << p.frequency_hz;
  }
  // Both curves sample the same resonance with their own steps: the peaks agree to the
  // sampling of the top (1e-3 relative at these steps).
  EXPECT_NEAR(peak_b, peak_s, 1e-3 * peak_s);
}

/// Hill's exponents of the body and of the single axis at the same state differ by the rounding of
/// two eigenvalue problems of different size (relative to the largest exponent, w scale).
constexpr double kHillTol = 1e-6;

TEST(HbmBody, HillStabilityOfFourDuffingMountsMatchesTheSingleAxis) {
  // m z'' + c z' + k z + g3 z^3 = F cos(w t) on four mounts sharing k, g3, c (tc a cubic spring:
  // no memory, so Hill's method applies), force at the CG along z: the body's curve has the
  // single-axis folds, and between them the unstable branch. The mounts sit close together under the
  // CG (2 x 1.5 mm), so the vertical motion barely modulates the rocking stiffness (spread out, the tc springs'
  // tangent k + 3 g3 z^2 pumps the rocking modes at 2 w: the body's Hill exponents then exceed the
  // single axis's near 18-19 Hz, a parametric instability the single axis cannot have); shear and
  // roll are linear springs.
  const double m = 1.0, k = 1e4, g3 = 1e10, c = 2.0, force = 0.2;
  const auto law =
      std::make_shared<MasingModel>(std::array<double, 3>{k / 4, 0.0, g3 / 4}, std::vector<JenkinsElement>{});
  const auto linear = std::make_shared<MasingModel>(k / 4, std::vector<JenkinsElement>{});
  const BodySystem body = four_vertical(law, m, c, 0.01, linear);
  System single;
  single.name = "duffing";
  single.mass_kg = m;
  single.isolators = 4;
  single.viscous_Ns_per_m = c;
  single.isolator = law;
  hbm::Options o;
  o.harmonics = 3;
  hbm::HarmonicBalance hs(single, o);
  hbm::BodyHarmonicBalance hb(body, o);
  Excitation ex;
  ex.kind = ExcitationKind::Force;
  ex.level = force;
  const BodyExcitation be = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, body.body.cg_m);
  const hbm::BodyCurve cb = hbm::continue_in_frequency(hb, be, 10.0, 30.0);
  ASSERT_EQ(cb.status, hbm::CurveStatus::Completed);
  ASSERT_EQ(cb.folds.size(), 2u);
  int unstable = 0;
  for (const hbm::BodyPoint& pb : cb.points) {
    ASSERT_NE(pb.stability, hbm::Stability::Unknown);
    hbm::Point ps;
    ps.frequency_hz = pb.frequency_hz;
    ps.excitation = ex;
    ps.status = hbm::PointStatus::Converged;
    for (int i = 0; i < 2 * o.harmonics + 1; ++i) ps.coefficients.push_back(pb.coefficient(2, i));
    hs.stability(ps);
    EXPECT_EQ(pb.stability, ps.stability) << pb.frequency_hz;
    // Where unstable, the largest exponent is the vertical one (the other DOFs are linear, damped).
    if (pb.stability == hbm::Stability::Unstable) {
      ++unstable;
      EXPECT_NEAR(pb.max_exponent_real, ps.max_exponent_real, kHillTol * 2 * kPi * pb.frequency_hz);
    }
  }
  EXPECT_GT(unstable, 0);
  // The unstable points lie between the two folds, as stability changes at each.
  EXPECT_EQ(cb.stability_changes.size(), 2u);
}

TEST(HbmBody, LawsWithMemoryGetTheFloquetVerdict) {
  // The canister's Jenkins elements and dashpots only dissipate: stable (tests/test_hbm_body_stability.cpp
  // checks the Floquet map itself). The generic AFT path has no tangent march: no verdict.
  hbm::BodyHarmonicBalance hb(canister());
  hbm::BodyPoint p = hb.solve(base_along({0, 0, 1}, 2e-4), 20.0);
  ASSERT_TRUE(p.converged());
  hb.stability(p);
  EXPECT_EQ(p.stability, hbm::Stability::Stable);
  hbm::Options generic;
  generic.generic_aft = true;
  generic.samples = 256;
  hbm::BodyHarmonicBalance hg(canister(), generic);
  hbm::BodyPoint q = hg.solve(base_along({0, 0, 1}, 2e-4), 20.0);
  ASSERT_TRUE(q.converged());
  hg.stability(q);
  EXPECT_EQ(q.stability, hbm::Stability::Unknown);
  EXPECT_TRUE(hg.floquet_multipliers(q).empty());
}

TEST(HbmBody, StatusesAndRefusals) {
  const BodySystem sys = canister();
  hbm::Options odd;
  odd.odd_only = true;
  EXPECT_THROW(hbm::BodyHarmonicBalance(sys, odd), std::invalid_argument);
  hbm::Options bad;
  bad.harmonics = 0;
  EXPECT_THROW(hbm::BodyHarmonicBalance(sys, bad), std::invalid_argument);
  hbm::BodyHarmonicBalance hb(sys);
  const hbm::BodyPoint p = hb.solve(base_along({0, 0, 1}, 1e-4), -3.0);
  EXPECT_EQ(p.status, hbm::PointStatus::InvalidArgument);
  // An iteration cap of one cannot converge a nonlinear point: a status, not a silent result.
  hbm::Options capped;
  capped.max_iterations = 1;
  capped.cold_fallback = false;
  hbm::BodyHarmonicBalance hc(sys, capped);
  const hbm::BodyPoint q = hc.solve(base_along({0, 0, 1}, 2e-3), 12.0, std::vector<double>(hc.unknowns(), 0.0));
  EXPECT_EQ(q.status, hbm::PointStatus::NotConverged);
}

}  // namespace
