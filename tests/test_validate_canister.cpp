// The rigid body's exact periodic reference (transient::periodic_response by shooting) against
// independent answers: a linear body's complex solve, the single-axis shooting reference on four
// identical vertical mounts, and a plain run to the same orbit; and the closed-form half-sine SRS
// that the canister section of `wri validate` checks the spectrum against.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>

#include "cli_support.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/modal/forced_response.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/srs.hpp"
#include "wri/validation/shooting.hpp"

using namespace wri;

namespace {

// The canister with every axis a linear spring at its stuck stiffness and a dashpot c on every axis.
BodySystem linear_canister(double c) {
  BodySystem b = io::read_body_system(test::source_path("validation/cases/canister.json")).system;
  for (auto& m : b.mounts)
    for (int a = 0; a < 3; ++a) {
      m.models[a] = std::make_shared<MasingModel>(stuck_stiffness(*m.models[a]), std::vector<JenkinsElement>{});
      m.viscous_Ns_per_m[a] = c;
    }
  return b;
}

}  // namespace

// A lightly damped linear body (c = 2 N s/m per axis: the slowest mode decays by about 1 % a
// period, so a plain run would need thousands of periods): shooting's first harmonic of every
// output = modal::linear_response's complex amplitude; and a plain run on a more damped one. Tolerance 1e-8 of the
// largest: the integration at rtol 1e-12 and periodicity 1e-11 leave ~1e-10; the map is linear, so Newton is exact
// after one step up to the forward-difference Jacobian's error.
TEST(PeriodicShooting, LinearBodyIsTheComplexSolve) {
  BodyExcitation ex;
  ex.base_input = BaseInput::Acceleration;
  ex.base_amplitude = 3.0;
  ex.base_direction = {0.2, 1.0, -0.5};
  struct Run {
    double c, f;
    transient::PeriodicMethod method;
  };
  // c = 25 N s/m: damped enough for a plain run (the method's other branch).
  for (const Run run :
       {Run{2.0, 24.0, transient::PeriodicMethod::Shooting}, Run{2.0, 41.0, transient::PeriodicMethod::Shooting},
        Run{25.0, 30.0, transient::PeriodicMethod::Plain}}) {
    const BodySystem b = linear_canister(run.c);
    const double f = run.f;
    transient::PeriodicOptions o;
    o.method = run.method;
    o.rtol = 1e-12;
    o.periodicity_tolerance = 1e-11;
    const transient::PeriodicResult p = transient::periodic_response(b, ex, f, o);
    ASSERT_TRUE(p.ok()) << p.message;
    if (run.method == transient::PeriodicMethod::Shooting) {
      EXPECT_LT(p.periods, 200) << "shooting, not a plain run";
    }
    const modal::LinearResponse lin =
        modal::linear_response(b, modal::axis_complex_stiffness(b, StiffnessState::Stuck), 2.0 * M_PI * f, ex);
    double largest = 0.0;
    std::vector<std::complex<double>> ref;
    for (const auto& out : p.outputs) {
      const Vec6 row = out.output.row(b);
      std::complex<double> v = 0.0;
      for (int j = 0; j < 6; ++j) v += row[j] * (out.output.is_relative() ? lin.relative[j] : lin.absolute[j]);
      ref.push_back(v);
      if (out.output.kind != BodyOutput::Kind::Cg || out.output.component < 3) largest = std::max(largest, std::abs(v));
    }
    for (std::size_t k = 0; k < p.outputs.size(); ++k) {
      const double scale = p.outputs[k].output.kind == BodyOutput::Kind::Cg && p.outputs[k].output.component >= 3
                               ? largest / b.radius_of_gyration()
                               : largest;
      EXPECT_NEAR(p.outputs[k].first_harmonic.real(), ref[k].real(), 1e-8 * scale) << p.outputs[k].output.label();
      EXPECT_NEAR(p.outputs[k].first_harmonic.imag(), ref[k].imag(), 1e-8 * scale) << p.outputs[k].output.label();
    }
  }
}

// Four identical vertical Masing mounts under the CG, no dashpots (hysteresis is the only
// damping): the body's shooting = the single-axis shooting reference of four isolators, and the
// orbit does not depend on the start (from rest, or from a state near the orbit). (A plain run
// from rest is not periodic to 0.1 after 5000 periods here: the stuck-state free vibration the
// start excites is not damped.) Tolerance 1e-7
// of |T|: both periodic to 1e-10 at step tolerance 1e-11; the floor is the integrators' own
// non-smoothness at the stick-slip kinks (about 1e-9, docs/shooting.md).
TEST(PeriodicShooting, FourVerticalMountsAreTheSingleAxisShootingWithoutDashpots) {
  const auto law =
      std::make_shared<MasingModel>(2000.0, std::vector<JenkinsElement>{{3000.0, 1.5}, {3000.0, 4.5}, {2000.0, 8.0}});
  const auto lin = std::make_shared<MasingModel>(20000.0, std::vector<JenkinsElement>{});
  System s;
  s.name = "single";
  s.mass_kg = 3.0;
  s.isolators = 4;
  s.isolator = law;
  BodySystem b;
  b.body.mass_kg = 3.0;
  b.body.inertia_kg_m2 = {Vec3{0.05, 0.0, 0.0}, Vec3{0.0, 0.07, 0.0}, Vec3{0.0, 0.0, 0.1}};
  int i = 0;
  for (double x : {-0.2, 0.2})
    for (double y : {-0.15, 0.15}) {
      Mount m;
      m.name = "M" + std::to_string(++i);
      m.at_m = {x, y, -0.1};
      m.axes = {Vec3{0.0, 0.0, 1.0}, Vec3{1.0, 0.0, 0.0}, Vec3{0.0, 1.0, 0.0}};
      m.models = {law, lin, lin};
      b.mounts.push_back(m);
    }
  const double A = 3.0, f = 12.0, w = 2.0 * M_PI * f, Y = -A / (w * w);
  validation::ShootingOptions so;
  so.periodicity_tolerance = 1e-10;
  const validation::ShootingResult sh = validation::shoot(s, Excitation::base_acceleration(A), f, so);
  ASSERT_EQ(sh.status, validation::ShootingStatus::Converged) << sh.message;
  BodyExcitation ex;
  ex.base_input = BaseInput::Acceleration;
  ex.base_amplitude = A;
  transient::PeriodicOptions po;
  po.rtol = 1e-11;
  po.periodicity_tolerance = 1e-10;
  po.outputs = {parse_body_output("cg.z", b), parse_body_output("cg.rx", b)};
  struct Run {
    const char* what;
    bool from_rest;
    transient::PeriodicMethod method;
  };
  for (const Run run : {Run{"shooting from rest", true, transient::PeriodicMethod::Shooting},
                        Run{"shooting from near the orbit", false, transient::PeriodicMethod::Shooting}}) {
    po.method = run.method;
    po.initial_state.clear();
    if (!run.from_rest) {  // near the orbit: the single-axis state at t = 0, 1 % off
      po.initial_state.assign(12, 0.0);
      po.initial_state[2] = 1.01 * sh.z_m.front();
    }
    const transient::PeriodicResult p = transient::periodic_response(b, ex, f, po);
    ASSERT_TRUE(p.ok()) << run.what << ": " << p.message;
    const std::complex<double> T = p.outputs[0].first_harmonic / Y;
    EXPECT_NEAR(T.real(), sh.response.real(), 1e-7 * std::abs(sh.response)) << run.what;
    EXPECT_NEAR(T.imag(), sh.response.imag(), 1e-7 * std::abs(sh.response)) << run.what;
    EXPECT_LT(p.outputs[1].peak, 1e-12);
  }
}

TEST(PeriodicShooting, InvalidOptionsAreRefused) {
  const BodySystem b = linear_canister(2.0);
  BodyExcitation ex;
  ex.base_input = BaseInput::Acceleration;
  ex.base_amplitude = 3.0;
  transient::PeriodicOptions o;
  o.initial_state = {0.0, 1.0};
  EXPECT_THROW(transient::periodic_response(b, ex, 20.0, o), std::invalid_argument);
  o.initial_state.clear();
  o.periodicity_tolerance = 0.0;
  EXPECT_THROW(transient::periodic_response(b, ex, 20.0, o), std::invalid_argument);
}

// The closed-form undamped half-sine SRS against a brute-force maximum of the primary response on a
// fine grid (200000 points over the pulse) and the residual amplitude; and at w = pi / tau (where the
// formula's limit is taken) against the resonant limit A (sin W t - W t cos W t) / 2, whose largest
// value on the pulse is A pi / 2 at t = tau.
TEST(HalfSineSrs, ClosedFormMatchesBruteForce) {
  const double A = 15.0 * transient::kStandardGravity, tau = 0.011;
  for (double f : {3.0, 20.0, 45.45, 80.0, 300.0, 1000.0}) {
    const double w = 2.0 * M_PI * f, W = M_PI / tau;
    const double residual = 2.0 * A * W * w * std::abs(std::cos(w * tau / 2.0)) / std::abs(w * w - W * W);
    double primary = 0.0;
    for (int i = 0; i <= 200000; ++i) {
      const double t = tau * i / 200000;
      primary =
          std::max(primary, std::abs(A * w * w / (w * w - W * W) * (std::sin(W * t) - (W / w) * std::sin(w * t))));
    }
    const double ref = std::max(primary, residual);
    EXPECT_NEAR(transient::half_sine_srs_undamped(A, tau, f), ref, 1e-8 * ref) << f << " Hz";
  }
  EXPECT_NEAR(transient::half_sine_srs_undamped(A, tau, 1.0 / (2.0 * tau)), A * M_PI / 2.0, 1e-6 * A);
  EXPECT_THROW(transient::half_sine_srs_undamped(A, 0.0, 10.0), std::invalid_argument);
}
