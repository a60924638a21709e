// The time-domain carrier on a flexible structure (wri::transient on wri::study's carriers):
// linear isolators on the Craig-Bampton model give the exact solution of the reduced linear system
// (matrix exponential), and the reduced and full (dense) models' shock peaks agree.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "structure_frame_file.hpp"
#include "wri/core/masing.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/shock_structure.hpp"
#include "wri/transient/carrier_transient.hpp"

namespace {

using namespace wri;
using Matrix = std::vector<double>;  // row-major, n x n

Matrix multiply(const Matrix& a, const Matrix& b, std::size_t n) {
  Matrix c(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k) {
      const double v = a[i * n + k];
      if (v == 0.0) continue;
      for (std::size_t j = 0; j < n; ++j) c[i * n + j] += v * b[k * n + j];
    }
  return c;
}

std::vector<double> matvec(const Matrix& a, const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<double> y(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) y[i] += a[i * n + j] * x[j];
  return y;
}

// e^{A t} by scaling and squaring of a 24-term Taylor series (||A t / 2^s||_1 < 1/2).
Matrix expm(const Matrix& A, double t, std::size_t n) {
  double norm = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    double col = 0.0;
    for (std::size_t i = 0; i < n; ++i) col += std::abs(A[i * n + j]) * t;
    norm = std::max(norm, col);
  }
  int s = 0;
  while (norm / std::pow(2.0, s) > 0.5) ++s;
  Matrix X(n * n);
  for (std::size_t i = 0; i < n * n; ++i) X[i] = A[i] * t / std::pow(2.0, s);
  Matrix E(n * n, 0.0), term(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) E[i * n + i] = term[i * n + i] = 1.0;
  for (int k = 1; k <= 24; ++k) {
    term = multiply(term, X, n);
    for (double& v : term) v /= k;
    for (std::size_t i = 0; i < n * n; ++i) E[i] += term[i];
  }
  for (int i = 0; i < s; ++i) E = multiply(E, E, n);
  return E;
}

std::vector<double> solve(Matrix A, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[p * n + c])) p = r;
    for (std::size_t j = 0; j < n; ++j) std::swap(A[c * n + j], A[p * n + j]);
    std::swap(b[c], b[p]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      for (std::size_t j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
      b[r] -= f * b[c];
    }
  }
  for (std::size_t c = n; c-- > 0;) {
    for (std::size_t j = c + 1; j < n; ++j) b[c] -= A[c * n + j] * b[j];
    b[c] /= A[c * n + c];
  }
  return b;
}

}  // namespace

// The frame's Craig-Bampton carrier with every axis a linear spring (its stuck stiffness) and the
// file's dashpots, a half-sine along (0.2, 0.1, 1): x = (z, z') obeys x' = A x + g a(t) with
// A = [0 I; -M^-1 Kt, -M^-1 Ct] (Kt = K + sum k_e B_e^T B_e, Ct = sum c_e B_e^T B_e), g = (0, -r),
// r the rigid translation (checked: K r = 0, B_e r = b_e); exactly x(t) = e^{A t} (-Q) +
// P sin(W t) + Q cos(W t) in the pulse ((A^2 + W^2) Q = -W A_p g, P = A Q / W) and
// e^{A (t - tau)} x(tau) after it. Every sample of the two DOFs' absolute accelerations and of the
// tc deflections matches to 1e-6 of its peak (integrator at rtol 1e-10; measured 2e-8).
TEST(CrossTransientStructure, LinearIsolatorsOnTheReducedModelAreTheMatrixExponential) {
  test::ScratchDir dir("linear");
  const structure::StructureSystem s =
      structure::read_structure_system(test::write_frame(dir.dir, 0.0).string()).system;
  study::StructureCarrier c = study::reduced_carrier(s, structure::reduce(s));
  std::vector<double> k_axis;
  for (CarrierAxis& ax : c.system.axes) {
    k_axis.push_back(stuck_stiffness(*ax.model));
    ax.model = std::make_shared<MasingModel>(k_axis.back(), std::vector<JenkinsElement>{});
  }
  const Vec3 d = unit_direction({0.2, 0.1, 1.0});
  structure::StructureExcitation unit;
  unit.base_amplitude = 1.0;
  unit.base_direction = d;
  const CarrierExcitation x = study::carrier_excitation(s, c, unit);
  const std::vector<transient::CarrierOutput> outs =
      study::structure_shock_outputs(s, c, {"dof:mid_z", "dof:edge_z", "mount:A1.tc", "mount:A3.tc"});
  const double Ap = 20 * 9.80665, tau = 0.011, W = M_PI / tau;
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, Ap, tau);
  transient::TransientOptions o;
  o.rtol = 1e-10;
  o.duration_s = 0.06;
  const transient::CarrierTransientResult r = transient::simulate_shock(c.system, x.axis_base, pulse, outs, o);
  ASSERT_TRUE(r.ok()) << r.message;

  const std::size_t n = c.system.size, N = 2 * n;
  const std::vector<double> rt = transient::carrier_base_translation(c.system, x.axis_base);
  double kmax = 0.0, kr = 0.0;
  for (double v : c.system.stiffness) kmax = std::max(kmax, std::abs(v));
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.0;
    for (std::size_t j = 0; j < n; ++j) v += c.system.stiffness[i * n + j] * rt[j];
    kr = std::max(kr, std::abs(v));
  }
  EXPECT_LT(kr, 1e-9 * kmax);
  for (std::size_t e = 0; e < c.system.axes.size(); ++e) {
    double v = 0.0;
    for (const auto& [i, b] : c.system.axes[e].row) v += b * rt[i];
    EXPECT_NEAR(v, x.axis_base[e], 1e-12);
  }
  Matrix Kt = c.system.stiffness, Ct(n * n, 0.0);
  for (std::size_t e = 0; e < c.system.axes.size(); ++e)
    for (const auto& [i, bi] : c.system.axes[e].row)
      for (const auto& [j, bj] : c.system.axes[e].row) {
        Kt[i * n + j] += k_axis[e] * bi * bj;
        Ct[i * n + j] += c.system.axes[e].viscous_Ns_per_m * bi * bj;
      }
  // M^-1 Kt and M^-1 Ct column by column.
  Matrix A(N * N, 0.0);
  for (std::size_t i = 0; i < n; ++i) A[i * N + n + i] = 1.0;
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<double> kc(n), cc(n);
    for (std::size_t i = 0; i < n; ++i) kc[i] = Kt[i * n + j], cc[i] = Ct[i * n + j];
    const std::vector<double> mk = solve(c.system.mass, kc), mc = solve(c.system.mass, cc);
    for (std::size_t i = 0; i < n; ++i) {
      A[(n + i) * N + j] = -mk[i];
      A[(n + i) * N + n + j] = -mc[i];
    }
  }
  std::vector<double> g(N, 0.0);
  for (std::size_t i = 0; i < n; ++i) g[n + i] = -rt[i];
  Matrix S = multiply(A, A, N);
  for (std::size_t i = 0; i < N; ++i) S[i * N + i] += W * W;
  std::vector<double> rhs(N);
  for (std::size_t i = 0; i < N; ++i) rhs[i] = -W * Ap * g[i];
  const std::vector<double> Q = solve(S, rhs), AQ = matvec(A, Q);
  std::vector<double> P(N), h0(N);
  for (std::size_t i = 0; i < N; ++i) P[i] = AQ[i] / W, h0[i] = -Q[i];
  const double dt = r.time_s[1] - r.time_s[0];
  const Matrix E = expm(A, dt, N);
  std::vector<double> xtau = matvec(expm(A, tau, N), h0);
  for (std::size_t i = 0; i < N; ++i) xtau[i] += P[i] * std::sin(W * tau) + Q[i] * std::cos(W * tau);
  std::vector<double> h = h0, xf;
  double worst = 0.0;
  for (std::size_t k = 0; k < r.time_s.size(); ++k) {
    const double t = r.time_s[k];
    std::vector<double> xs(N);
    if (t <= tau) {
      if (k > 0) h = matvec(E, h);
      for (std::size_t i = 0; i < N; ++i) xs[i] = h[i] + P[i] * std::sin(W * t) + Q[i] * std::cos(W * t);
    } else {
      xf = xf.empty() ? matvec(expm(A, t - tau, N), xtau) : matvec(E, xf);
      xs = xf;
    }
    std::vector<double> dx = matvec(A, xs);
    const double a = t < tau ? Ap * std::sin(W * t) : 0.0;
    for (std::size_t i = 0; i < N; ++i) dx[i] += g[i] * a;
    for (std::size_t j = 0; j < outs.size(); ++j) {
      double ref = 0.0;
      if (outs[j].is_relative()) {
        for (const auto& [i, b] : c.system.axes[outs[j].axis].row) ref += b * xs[i];
      } else {
        for (std::size_t i = 0; i < n; ++i) ref += outs[j].row[i] * (dx[n + i] + rt[i] * a);
      }
      const double e = std::abs(r.values[j][k] - ref) / r.peak[j];
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-6) << outs[j].name << " t = " << t;
    }
  }
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
}

// The nonlinear frame (bilinear axes) under a 20 g, 11 ms half-sine, reduced at the file's
// 400 Hz cutoff against the dense full model (180 DOFs), over 30 ms: every tc deflection peak
// agrees to 1e-3 (measured 2e-5 at most) and the DOFs' peak absolute accelerations to 2e-2
// (measured: edge 3.5e-3, mid 5.6e-3; the acceleration carries the modes above the cutoff that the
// reduction leaves out, the deflections hardly any); both energy balances close to 1e-6.
TEST(CrossTransientStructure, ReducedAndFullModelShockPeaksAgree) {
  test::ScratchDir dir("full");
  const structure::StructureSystem s =
      structure::read_structure_system(test::write_frame(dir.dir, 0.0).string()).system;
  const study::StructureCarrier red = study::reduced_carrier(s, structure::reduce(s));
  const study::StructureCarrier full = study::full_carrier(s);
  const transient::Pulse pulse = transient::parse_pulse("half-sine:20g:11ms");
  transient::ShockSettings settings;
  settings.duration_s = 0.03;
  const auto a = study::structure_shock(s, red, pulse, {0, 0, 1}, {}, settings);
  const auto b = study::structure_shock(s, full, pulse, {0, 0, 1}, {}, settings);
  ASSERT_TRUE(a.transient.ok() && b.transient.ok());
  EXPECT_LT(a.transient.energy.relative_error, 1e-6);
  EXPECT_LT(b.transient.energy.relative_error, 1e-6);
  for (std::size_t k = 0; k < a.transient.outputs.size(); ++k) {
    const std::string& name = a.transient.outputs[k].name;
    const double pa = a.transient.peak[k], pb = b.transient.peak[k];
    RecordProperty(name, fmt::format("{:.6g} {:.6g} {:.3g}", pa, pb, std::abs(pa - pb) / pb));
    if (a.transient.outputs[k].is_relative()) {
      if (name.find(".tc") != std::string::npos) {
        EXPECT_NEAR(pa, pb, 1e-3 * pb) << name;
      }
    } else {
      EXPECT_NEAR(pa, pb, 2e-2 * pb) << name;
    }
  }
}
