// The iterative method on a flexible structure (wri/iterative/carrier.hpp, the structure's carrier
// from wri/study/sweep_structure.hpp) against wri::structure: with linear isolator models it is the linear response of
// wri::structure; with bilinear (Masing) mounts the Craig-Bampton model's solution is the full
// model's (the same solver on the dense full matrices) below half the cutoff and satisfies the full
// model's defining equation; a very stiff structure is the rigid body of the same mass, CG and
// inertia (wri/iterative/body.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include <fmt/core.h>

#include "structure_fe.hpp"
#include "wri/core/masing.hpp"
#include "wri/iterative/body.hpp"
#include "wri/iterative/carrier.hpp"
#include "wri/study/sweep_structure.hpp"
#include "wri/structure/linear.hpp"

namespace {

using namespace wri;
using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

/// Linear axis models: the iteration's fixed point is the linear solve of the same reduced
/// matrices (two LU factorisations of one complex system, condition ~1e4 near the resonances; the
/// Newton tolerance 1e-11 in ln a moves nothing for constant k).
constexpr double kLinearTol = 1e-10;
/// Reduced against full, bilinear mounts, below half the cutoff: the reduction's own FRF error on
/// this frame (4.9e-4 linear, docs/structure.md) carried through the nonlinear solve, plus the
/// Newton tolerance; measured at most 8.8e-4 (outputs and axis amplitudes, near half the cutoff).
constexpr double kReducedTol = 1e-3;
/// The full model's defining equation at the reduced solution recovered to every DOF (x = T q),
/// relative to the size of the equation's terms: the inertia of the interior motion the kept modes
/// and residual vectors do not carry, growing as f^2; measured 6.4e-3 at half the cutoff, 1.7e-3 at
/// a quarter.
constexpr double kFullEquationTol = 1e-2;
/// The full-model solve's own defining equation: the amplitude mismatch 1e-11 in ln a times the
/// stiffness terms, over the equation's size, with rounding of a 180-DOF complex solve.
constexpr double kEquationTol = 1e-9;

IsolatorModelPtr bilinear(double k_inf, double k, double slip) {
  return std::make_shared<MasingModel>(k_inf, std::vector<JenkinsElement>{{k, slip}});
}
IsolatorModelPtr linear(double k) { return std::make_shared<MasingModel>(k, std::vector<JenkinsElement>{}); }

/// A frame on four isolators at the corner nodes, outputs at a few nodes (as tests/test_structure.cpp).
structure::StructureSystem frame(int nx, int ny, double cutoff_hz, bool linear_mounts) {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(nx, ny, 0.6, 0.4, 1, 0.0, 0.1), {});
  structure::StructureSystem s;
  s.stiffness = m.K;
  s.mass = m.M;
  s.cutoff_hz = cutoff_hz;
  s.loss_factor = 0.02;
  int i = 0;
  for (int node : {0, nx - 1, nx * (ny - 1), nx * ny - 1}) {
    structure::StructureMount mt;
    mt.name = "A" + std::to_string(++i);
    const auto d = static_cast<std::size_t>(6 * node);
    mt.dofs = {d, d + 1, d + 2};
    mt.axes = {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
    if (linear_mounts) {
      mt.models = {linear(3e4 + 2e3 * i), linear(1.5e4), linear(1.2e4 + 1e3 * i)};
      mt.structural_loss_N_per_m = {0.08 * 3e4, 0.05 * 1.5e4, 0.06 * 1.2e4};
    } else {
      mt.models = {bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 1.0), bilinear(1.5e4, 1e4, 1.0)};
    }
    mt.viscous_Ns_per_m = {2.0, 1.0, 1.0};
    s.mounts.push_back(mt);
  }
  const int mid = (ny / 2) * nx + nx / 2;
  s.outputs = {{"mid_z", static_cast<std::size_t>(6 * mid + 2)},
               {"mid_x", static_cast<std::size_t>(6 * mid)},
               {"edge_z", static_cast<std::size_t>(6 * (nx / 2) + 2)}};
  return s;
}

cd output_of(const study::StructureCarrier& c, std::size_t o, const std::vector<cd>& x) {
  cd v = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) v += c.output_rows[o][k] * x[k];
  return v;
}

TEST(CrossStructureIterative, LinearIsolatorsGiveTheReducedLinearResponse) {
  const structure::StructureSystem s = frame(6, 5, 400.0, true);
  const structure::CraigBampton cb = structure::reduce(s);
  const study::StructureCarrier carrier = study::reduced_carrier(s, cb);
  const iterative::CarrierSolver solver(carrier.system, Definition::FirstHarmonic);
  std::vector<ComplexStiffness> k;
  for (const structure::StructureMount& m : s.mounts)
    for (int a = 0; a < 3; ++a)
      k.push_back({stuck_stiffness(*m.models[a]), m.structural_loss_N_per_m[static_cast<std::size_t>(a)]});
  double worst = 0.0;
  for (const BaseInput input : {BaseInput::Displacement, BaseInput::Acceleration}) {
    structure::StructureExcitation e;
    e.base_input = input;
    e.base_amplitude = input == BaseInput::Displacement ? 2e-4 : 3.0;
    e.base_direction = {0.3, 0.2, 0.9};
    e.loads = {{2, 0.5}, {6 * 7 + 2, 0.2}};  // at an attachment DOF and at an interior DOF
    const CarrierExcitation x = study::carrier_excitation(s, carrier, e);
    for (double f = 2.0; f < 200.0; f *= 1.09) {
      const structure::StructureResponse ref = structure::reduced_response(s, cb, k, 2 * kPi * f, e);
      const iterative::CarrierPoint p = solver.solve(x, f);
      ASSERT_TRUE(p.any_converged()) << f;
      ASSERT_EQ(p.solutions.size(), 1u) << f;  // a linear system has one steady state
      const iterative::CarrierSolution& sol = p.solutions.front();
      double size = 0.0;
      for (const cd& v : ref.outputs) size = std::max(size, std::abs(v));
      for (std::size_t o = 0; o < ref.outputs.size(); ++o) {
        const double err = std::abs(output_of(carrier, o, sol.motion) - ref.outputs[o]) / size;
        worst = std::max(worst, err);
        EXPECT_LE(err, kLinearTol) << f << " Hz output " << o;
      }
      // the attachments are the boundary coordinates themselves
      for (std::size_t b = 0; b < ref.attachments.size(); ++b)
        EXPECT_LE(std::abs(sol.motion[b] - ref.attachments[b]), kLinearTol * size) << f << " Hz attachment " << b;
      EXPECT_LE(solver.equation_residual(x, f, sol.motion), kEquationTol) << f;
    }
  }
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
}

TEST(CrossStructureIterative, TheReducedModelIsTheFullModelBelowHalfTheCutoff) {
  // 180 DOFs (a 6 x 5 frame), 12 attachment DOFs; bilinear mounts slipping at these levels.
  const double cutoff = 400.0;
  const structure::StructureSystem s = frame(6, 5, cutoff, false);
  const study::StructureCarrier red = study::reduced_carrier(s, structure::reduce(s));
  const study::StructureCarrier full = study::full_carrier(s);
  const iterative::CarrierSolver rs(red.system, Definition::FirstHarmonic), fs(full.system, Definition::FirstHarmonic);
  ASSERT_LT(red.system.size, 60u);
  ASSERT_EQ(full.system.size, 180u);
  structure::StructureExcitation e;
  e.base_amplitude = 1e-4;  // the slip displacements are 3.3e-5 .. 1e-4 m
  e.base_direction = {0.3, 0.2, 0.9};
  const CarrierExcitation xr = study::carrier_excitation(s, red, e);
  const CarrierExcitation xf = study::carrier_excitation(s, full, e);
  std::vector<double> grid;
  for (int i = 0; i < 24; ++i) grid.push_back(5.0 * std::pow(0.5 * cutoff / 5.0, i / 23.0));
  const iterative::CarrierSweep sw = iterative::sweep_carrier(rs, xr, grid);
  double worst = 0.0, worst_eq = 0.0, slipping = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const iterative::CarrierPoint& p = sw.points[i];
    ASSERT_TRUE(p.any_converged()) << grid[i];
    for (const iterative::CarrierSolution& r : p.solutions) {
      if (!r.converged()) continue;
      // the same solver on the full dense model, started from the reduced solution's amplitudes
      const iterative::CarrierSolution f = fs.solve_from(xf, grid[i], r.axis_amplitude_m);
      ASSERT_TRUE(f.converged()) << grid[i];
      EXPECT_LE(fs.equation_residual(xf, grid[i], f.motion), kEquationTol) << grid[i];
      double size = 0.0;
      for (std::size_t o = 0; o < s.outputs.size(); ++o) size = std::max(size, std::abs(f.motion[s.outputs[o].dof]));
      for (std::size_t o = 0; o < s.outputs.size(); ++o) {
        const double err = std::abs(output_of(red, o, r.motion) - f.motion[s.outputs[o].dof]) / size;
        worst = std::max(worst, err);
        EXPECT_LE(err, kReducedTol) << grid[i] << " Hz " << s.outputs[o].name;
      }
      double amax = 0.0;
      for (double a : f.axis_amplitude_m) amax = std::max(amax, a);
      for (std::size_t a = 0; a < f.axis_amplitude_m.size(); ++a) {
        const double err = std::abs(r.axis_amplitude_m[a] - f.axis_amplitude_m[a]) / amax;
        worst = std::max(worst, err);
        EXPECT_LE(err, kReducedTol) << grid[i] << " Hz axis " << a;
      }
      slipping = std::max(slipping, amax);
      // the reduced solution recovered to every DOF satisfies the full model's equation
      std::vector<cd> x(s.dof_count(), 0.0);
      for (std::size_t d = 0; d < x.size(); ++d)
        for (std::size_t c = 0; c < red.system.size; ++c) x[d] += red.reduction->transformation(d, c) * r.motion[c];
      const double eq = fs.equation_residual(xf, grid[i], x);
      worst_eq = std::max(worst_eq, eq);
      EXPECT_LE(eq, kFullEquationTol) << grid[i];
    }
  }
  EXPECT_GT(slipping, 1e-4);  // the mounts do slip somewhere: a nonlinear test
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
  RecordProperty("worst_full_equation_residual", fmt::format("{:.3g}", worst_eq));
}

/// A frame kStiffer times stiffer than steel: its own modes lie about sqrt(kStiffer) x 3 above the
/// isolation modes, so its flexibility moves the isolation response by about
/// (f_isolation / f_frame)^2: the test computes this ratio from the system's modes (3.6e-6) and
/// takes 20 times it as the tolerance on the axis deflections (measured 2.8e-5, 7.8 times).
constexpr double kStiffer = 1e4;
/// The Newton tolerance of the very stiff frame's solve: D's condition number (the frame's
/// stiffness over the isolators', ~1e8) puts the rounding of X, and so of the deflections, near
/// 1e-9 relative, above the default 1e-11 in ln a (the rigid body itself solves to 1e-15).
constexpr double kStiffNewtonTol = 1e-8;

TEST(CrossStructureIterative, AVeryStiffStructureIsTheRigidBody) {
  const int nx = 5, ny = 4;
  const test_fe::Mesh mesh = test_fe::grillage(nx, ny, 0.5, 0.3, 2, 0.2, 0.15);
  test_fe::Section sec;
  sec.E *= kStiffer;
  sec.G *= kStiffer;
  const test_fe::Matrices fe = test_fe::assemble(mesh, sec);
  // Rigid-body mass properties: M6 = R^T M R, R the six rigid motions about the origin.
  const std::size_t n = fe.K.n;
  std::vector<std::array<double, 6>> R(n);
  for (std::size_t node = 0; node < mesh.nodes.size(); ++node) {
    const auto& p = mesh.nodes[node];
    for (std::size_t a = 0; a < 3; ++a) {
      R[6 * node + a][a] = 1.0;
      R[6 * node + 3 + a][3 + a] = 1.0;
    }
    R[6 * node + 1][3] = -p[2], R[6 * node + 2][3] = p[1];
    R[6 * node + 0][4] = p[2], R[6 * node + 2][4] = -p[0];
    R[6 * node + 0][5] = -p[1], R[6 * node + 1][5] = p[0];
  }
  double M6[6][6] = {};
  for (std::size_t j = 0; j < n; ++j)
    for (int q = fe.M.col_start[j]; q < fe.M.col_start[j + 1]; ++q) {
      const auto i = static_cast<std::size_t>(fe.M.row[static_cast<std::size_t>(q)]);
      const double v = fe.M.value[static_cast<std::size_t>(q)];
      for (std::size_t a = 0; a < 6; ++a)
        for (std::size_t b = 0; b < 6; ++b) M6[a][b] += R[i][a] * v * R[j][b];
    }
  const double m = M6[0][0];
  const Vec3 c{M6[1][5] / m, -M6[0][5] / m, M6[0][4] / m};
  BodySystem body;
  body.body.mass_kg = m;
  body.body.cg_m = c;
  const double c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      body.body.inertia_kg_m2[a][b] = M6[3 + a][3 + b] - m * ((a == b ? c2 : 0.0) - c[a] * c[b]);
  structure::StructureSystem s;
  s.stiffness = fe.K;
  s.mass = fe.M;
  s.cutoff_hz = 200.0;
  int k = 0;
  for (int node : {0, nx - 1, nx * (ny - 1), nx * ny - 1, nx * ny + 2}) {  // four below, one on top
    const std::string name = "A" + std::to_string(++k);
    const Vec3 tc = node >= nx * ny ? Vec3{0, 0, -1} : Vec3{0, 0.6, 0.8};
    const Vec3 sh{1, 0, 0};
    const Vec3 roll{tc[1] * sh[2] - tc[2] * sh[1], tc[2] * sh[0] - tc[0] * sh[2], tc[0] * sh[1] - tc[1] * sh[0]};
    const std::array<IsolatorModelPtr, 3> models{bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 1.0),
                                                 bilinear(1.5e4, 1e4, 1.0)};
    structure::StructureMount sm;
    sm.name = name;
    const auto d = static_cast<std::size_t>(6 * node);
    sm.dofs = {d, d + 1, d + 2};
    sm.axes = {tc, sh, roll};
    sm.models = models;
    sm.viscous_Ns_per_m = {1.0, 1.0, 1.0};
    s.mounts.push_back(sm);
    Mount bm;
    bm.name = name;
    const auto& p = mesh.nodes[static_cast<std::size_t>(node)];
    bm.at_m = {p[0], p[1], p[2]};
    bm.axes = sm.axes;
    bm.models = models;
    bm.viscous_Ns_per_m = sm.viscous_Ns_per_m;
    body.mounts.push_back(bm);
  }
  body.validate();
  const iterative::BodySolver rigid(body, Definition::FirstHarmonic);
  const structure::CraigBampton cb = structure::reduce(s);
  const study::StructureCarrier carrier = study::reduced_carrier(s, cb);
  const structure::SystemModes sm = structure::system_modes(s, cb, StiffnessState::Stuck);
  const double ratio = sm.modes[5].frequency_hz / sm.modes[6].frequency_hz;
  const double rigid_tol = 20.0 * ratio * ratio;
  ASSERT_LT(rigid_tol, 1e-3);
  // The frame's stiffness is ~1e6 times the isolators': D's condition number puts the rounding of
  // the deflections B_e X - s_e (differences of the frame's nearly rigid motion) near 1e-10, above
  // the default Newton tolerance 1e-11, so this solve asks for 1e-9 in ln a.
  iterative::CarrierOptions stiff;
  stiff.tolerance = kStiffNewtonTol;
  const iterative::CarrierSolver flexible(carrier.system, Definition::FirstHarmonic, stiff);
  const Vec3 dir{0.2, 0.3, 0.9};
  const double Y = 1.5e-4;
  BodyExcitation bx;
  bx.base_amplitude = Y;
  bx.base_direction = dir;
  structure::StructureExcitation se;
  se.base_amplitude = Y;
  se.base_direction = dir;
  const CarrierExcitation cx = study::carrier_excitation(s, carrier, se);
  std::vector<double> grid;
  for (int i = 0; i < 30; ++i) grid.push_back(4.0 * std::pow(25.0, i / 29.0));  // 4 .. 100 Hz
  const iterative::BodySweep bs = iterative::sweep_body(rigid, bx, grid);
  const iterative::CarrierSweep fs = iterative::sweep_carrier(flexible, cx, grid);
  double worst = 0.0, slipping = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const iterative::BodyPoint& b = bs.points[i];
    const iterative::CarrierPoint& f = fs.points[i];
    ASSERT_EQ(b.solutions.size(), f.solutions.size()) << grid[i];
    for (std::size_t j = 0; j < b.solutions.size(); ++j) {
      ASSERT_TRUE(b.solutions[j].converged() && f.solutions[j].converged())
          << grid[i] << " body " << iterative::to_string(b.solutions[j].status) << " " << b.solutions[j].residual
          << " structure " << iterative::to_string(f.solutions[j].status) << " " << f.solutions[j].residual << " "
          << b.solutions.size();
      double amax = 0.0;
      for (double a : b.solutions[j].axis_amplitude_m) amax = std::max(amax, a);
      slipping = std::max(slipping, amax);
      for (std::size_t e = 0; e < rigid.axis_count(); ++e) {
        cd d = 0.0;
        for (std::size_t q = 0; q < 6; ++q) d += rigid.axis_row(e)[q] * b.solutions[j].relative[q];
        const double err = std::abs(d - f.solutions[j].deflection[e]) / amax;
        worst = std::max(worst, err);
        EXPECT_LE(err, rigid_tol) << grid[i] << " Hz axis " << e;
      }
    }
  }
  EXPECT_GT(slipping, 1.0 / 3e4);  // beyond the tc axes' slip displacement
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
  RecordProperty("rigid_tolerance", fmt::format("{:.3g}", rigid_tol));
}

}  // namespace
