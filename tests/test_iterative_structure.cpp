// The iterative method on a mounted linear carrier (wri/iterative/carrier.hpp) against oracles of
// wri::iterative and closed forms: one mass on one linear axis is the closed-form transmissibility,
// a rigid body written as a 6-coordinate carrier in absolute coordinates is the rigid-body solver
// (the same Newton core in its relative coordinates), and bad carriers and points are refused or
// are statuses.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "wri/core/masing.hpp"
#include "wri/iterative/body.hpp"
#include "wri/iterative/carrier.hpp"

namespace {

using namespace wri;
using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
/// Linear axis: the fixed point is one complex division; rounding only.
constexpr double kClosedFormTol = 1e-12;
/// The body as a carrier: the same equations in absolute instead of relative coordinates, each
/// solved to 1e-11 in ln a; the responses agree to the Newton tolerance times dln k/dln a (<= 1)
/// amplified by the conditioning near the resonances (~1e2).
constexpr double kBodyTol = 1e-8;
/// The defining equation at the returned X (CarrierSolver::equation_residual): the amplitude
/// mismatch of the last iterate (<= 1e-11 in ln a) times dln k/dln a (<= 1), with a factor 100.
constexpr double kEquationTol = 1e-9;

IsolatorModelPtr bilinear(double k_inf, double k, double slip) {
  return std::make_shared<MasingModel>(k_inf, std::vector<JenkinsElement>{{k, slip}});
}
IsolatorModelPtr linear(double k) { return std::make_shared<MasingModel>(k, std::vector<JenkinsElement>{}); }

TEST(IterativeStructure, OneMassOnALinearAxisIsTheClosedForm) {
  CarrierSystem c;
  c.size = 1;
  c.stiffness = {0.0};
  c.mass = {2.5};
  CarrierAxis a;
  a.name = "A.tc";
  a.row = {{0, 1.0}};
  a.model = linear(4e4);
  a.viscous_Ns_per_m = 3.0;
  a.structural_loss_N_per_m = 0.05 * 4e4;
  c.axes = {a};
  const iterative::CarrierSolver solver(c, Definition::FirstHarmonic);
  CarrierExcitation x;
  x.base_amplitude = 1e-3;
  x.axis_base = {1.0};
  for (double f = 1.0; f < 300.0; f *= 1.13) {
    const double w = 2 * kPi * f;
    const cd k(4e4, 0.05 * 4e4 + w * 3.0);
    const cd expected = k * 1e-3 / (k - w * w * 2.5);
    const iterative::CarrierPoint p = solver.solve(x, f);
    ASSERT_TRUE(p.any_converged()) << f;
    EXPECT_LE(std::abs(p.solutions[0].motion[0] - expected), kClosedFormTol * std::abs(expected)) << f;
    EXPECT_LE(std::abs(p.solutions[0].deflection[0] - (expected - 1e-3)), kClosedFormTol * std::abs(expected)) << f;
    const std::vector<cd> lin = solver.linear_response(x, f, {ComplexStiffness{4e4, 0.05 * 4e4}});
    ASSERT_EQ(lin.size(), 1u);
    EXPECT_LE(std::abs(lin[0] - expected), kClosedFormTol * std::abs(expected)) << f;
  }
}

TEST(IterativeStructure, ARigidBodyWrittenAsACarrierIsTheBodySolver) {
  BodySystem body;
  body.body.mass_kg = 7.5;
  body.body.inertia_kg_m2 = {{{0.21, 0.01, -0.02}, {0.01, 0.35, 0.015}, {-0.02, 0.015, 0.42}}};
  body.body.cg_m = {0.03, -0.02, 0.05};
  const double h = std::sqrt(0.5);
  const Vec3 at[4] = {{-0.3, 0.2, -0.1}, {0.25, 0.22, -0.12}, {-0.28, -0.18, -0.1}, {0.3, -0.2, -0.08}};
  for (int i = 0; i < 4; ++i) {
    Mount m;
    m.name = "M" + std::to_string(i);
    m.at_m = at[i];
    const Vec3 tc{0, i % 2 ? h : -h, h}, sh{1, 0, 0};
    m.axes = {tc, sh,
              Vec3{tc[1] * sh[2] - tc[2] * sh[1], tc[2] * sh[0] - tc[0] * sh[2], tc[0] * sh[1] - tc[1] * sh[0]}};
    m.models = {bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 0.8), bilinear(1.5e4, 1e4, 1.2)};
    m.viscous_Ns_per_m = {2.0, 1.0, 1.0};
    m.structural_loss_N_per_m = {300.0, 200.0, 100.0};
    body.mounts.push_back(m);
  }
  body.validate();
  const iterative::BodySolver rigid(body, Definition::FirstHarmonic);
  CarrierSystem c;
  c.size = 6;
  const Mat6 M = body.mass_matrix();
  for (int r = 0; r < 6; ++r)
    for (int q = 0; q < 6; ++q) c.mass.push_back(M[r][q]);
  c.stiffness.assign(36, 0.0);
  const Vec3 d{0.2, 0.5, 0.8};
  const double dn = std::sqrt(0.04 + 0.25 + 0.64);
  CarrierExcitation cx;
  cx.base_amplitude = 2e-4;
  for (std::size_t m = 0; m < body.mounts.size(); ++m)
    for (int a = 0; a < 3; ++a) {
      CarrierAxis ax;
      ax.name = body.mounts[m].name;
      const Vec6 row = body.axis_row(m, a);
      for (std::size_t q = 0; q < 6; ++q)
        if (row[q] != 0.0) ax.row.emplace_back(q, row[q]);
      ax.model = body.mounts[m].models[static_cast<std::size_t>(a)];
      ax.viscous_Ns_per_m = body.mounts[m].viscous_Ns_per_m[static_cast<std::size_t>(a)];
      ax.structural_loss_N_per_m = body.mounts[m].structural_loss_N_per_m[static_cast<std::size_t>(a)];
      c.axes.push_back(ax);
      // a rigid translation Y d of the base moves axis e by e . d Y
      const Vec3& e = body.mounts[m].axes[static_cast<std::size_t>(a)];
      cx.axis_base.push_back((e[0] * d[0] + e[1] * d[1] + e[2] * d[2]) / dn);
    }
  const iterative::CarrierSolver carrier(c, Definition::FirstHarmonic);
  BodyExcitation bx;
  bx.base_amplitude = 2e-4;
  bx.base_direction = d;
  std::vector<double> grid;
  for (double f = 3.0; f < 120.0; f *= 1.08) grid.push_back(f);
  const iterative::BodySweep bs = iterative::sweep_body(rigid, bx, grid);
  const iterative::CarrierSweep cs = iterative::sweep_carrier(carrier, cx, grid);
  double slipping = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    ASSERT_EQ(bs.points[i].solutions.size(), cs.points[i].solutions.size()) << grid[i];
    for (std::size_t j = 0; j < bs.points[i].solutions.size(); ++j) {
      const iterative::BodySolution& b = bs.points[i].solutions[j];
      const iterative::CarrierSolution& s = cs.points[i].solutions[j];
      ASSERT_TRUE(b.converged() && s.converged()) << grid[i];
      double size = 0.0;
      for (const cd& v : b.absolute) size = std::max(size, std::abs(v));
      for (std::size_t q = 0; q < 6; ++q) EXPECT_LE(std::abs(b.absolute[q] - s.motion[q]), kBodyTol * size) << grid[i];
      for (std::size_t e = 0; e < rigid.axis_count(); ++e) {
        slipping = std::max(slipping, b.axis_amplitude_m[e]);
        EXPECT_LE(std::abs(b.axis_amplitude_m[e] - s.axis_amplitude_m[e]), kBodyTol * b.axis_amplitude_m[e] + 1e-20)
            << grid[i] << " axis " << e;
      }
      EXPECT_EQ(b.stable, s.stable) << grid[i];
      EXPECT_LE(carrier.equation_residual(cx, grid[i], s.motion), kEquationTol) << grid[i];
    }
  }
  EXPECT_GT(slipping, 1.0 / 3e4);  // past the slip displacement: the nonlinear regime
}

TEST(IterativeStructure, BadCarriersAreRefusedAndBadPointsAreStatuses) {
  CarrierSystem c;
  c.size = 2;
  c.stiffness = {1e4, -1e4, -1e4, 1e4};
  c.mass = {1.0, 0.0, 0.0, 1.0};
  CarrierAxis a;
  a.name = "A.tc";
  a.row = {{0, 1.0}};
  a.model = bilinear(1e4, 2e4, 1.0);
  c.axes = {a};
  EXPECT_NO_THROW(iterative::CarrierSolver(c, Definition::FirstHarmonic));
  CarrierSystem bad = c;
  bad.axes[0].row = {{2, 1.0}};
  EXPECT_THROW(iterative::CarrierSolver(bad, Definition::FirstHarmonic), std::invalid_argument);
  bad = c;
  bad.mass.pop_back();
  EXPECT_THROW(iterative::CarrierSolver(bad, Definition::FirstHarmonic), std::invalid_argument);
  bad = c;
  bad.axes[0].model = nullptr;
  EXPECT_THROW(iterative::CarrierSolver(bad, Definition::FirstHarmonic), std::invalid_argument);
  // an undamped carrier hit exactly at... any frequency <= 0 or a wrong-sized excitation: no solution
  const iterative::CarrierSolver solver(c, Definition::FirstHarmonic);
  CarrierExcitation x;
  x.base_amplitude = 1e-3;
  x.axis_base = {1.0};
  EXPECT_FALSE(solver.solve_from(x, 0.0, {1e-4}).converged());
  EXPECT_FALSE(solver.solve_from(x, 10.0, {1e-4, 1e-4}).converged());
  CarrierExcitation wrong = x;
  wrong.axis_base = {1.0, 0.5};
  EXPECT_FALSE(solver.solve_from(wrong, 10.0, {1e-4}).converged());
  EXPECT_THROW(iterative::sweep_carrier(solver, wrong, {10.0}), std::invalid_argument);
  EXPECT_TRUE(solver.solve(x, 10.0).any_converged());
}

}  // namespace
