// The time-domain carrier (wri/transient/carrier_transient.hpp): a rigid body written as six
// coordinates gives the body integrator's transient; a linear chain on linear isolators is the exact
// solution of its linear system (matrix exponential); the energy balance of a nonlinear chain; what
// the carrier refuses.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wri/core/carrier.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/carrier_transient.hpp"
#include "wri/transient/shock.hpp"

using namespace wri;
using transient::CarrierOutput;

namespace {

std::string source_path(const std::string& relative) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + relative;
}

struct BodyAsCarrier {
  CarrierSystem system;
  std::vector<double> axis_base;
  std::map<std::pair<std::size_t, int>, std::size_t> axis_of;  // (mount, axis) -> carrier axis
};

// The body's six CG coordinates as a carrier: M the body's mass matrix, K = 0, an axis per mount
// axis with a model (its row B_e = BodySystem::axis_row), b_e = B_e (d, 0).
BodyAsCarrier as_carrier(const BodySystem& b, const Vec3& d) {
  BodyAsCarrier c;
  c.system.size = 6;
  c.system.stiffness.assign(36, 0.0);
  const Mat6 M = b.mass_matrix();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) c.system.mass.push_back(M[i][j]);
  for (std::size_t m = 0; m < b.mounts.size(); ++m)
    for (int a = 0; a < 3; ++a) {
      if (!b.mounts[m].models[a]) continue;
      CarrierAxis ax;
      ax.name = "mount " + b.mounts[m].name + " axis " + mount_axis_name(a);
      const Vec6 row = b.axis_row(m, a);
      double be = 0.0;
      for (int i = 0; i < 6; ++i)
        if (row[i] != 0.0) ax.row.emplace_back(static_cast<std::size_t>(i), row[i]);
      for (int i = 0; i < 3; ++i) be += row[i] * d[i];
      ax.model = b.mounts[m].models[a];
      ax.viscous_Ns_per_m = b.mounts[m].viscous_Ns_per_m[a];
      c.axis_of[{m, a}] = c.system.axes.size();
      c.system.axes.push_back(ax);
      c.axis_base.push_back(be);
    }
  return c;
}

// A free chain of three masses along z (springs k between neighbours, so K r = 0 for r = (1, 1, 1)),
// on isolators at the end masses, the carrier's damping beta K.
CarrierSystem chain(IsolatorModelPtr iso, double dashpot, double beta) {
  CarrierSystem c;
  c.size = 3;
  const double m[3] = {2.0, 1.5, 3.0}, k = 4e5;
  c.mass.assign(9, 0.0);
  c.stiffness.assign(9, 0.0);
  for (int i = 0; i < 3; ++i) c.mass[static_cast<std::size_t>(4 * i)] = m[i];
  for (int e = 0; e < 2; ++e) {
    const auto i = static_cast<std::size_t>(e), j = i + 1;
    c.stiffness[i * 3 + i] += k, c.stiffness[j * 3 + j] += k;
    c.stiffness[i * 3 + j] -= k, c.stiffness[j * 3 + i] -= k;
  }
  if (beta > 0.0)
    for (double v : c.stiffness) c.damping.push_back(beta * v);
  for (std::size_t at : {std::size_t{0}, std::size_t{2}}) {
    CarrierAxis ax;
    ax.name = "isolator at " + std::to_string(at);
    ax.row = {{at, 1.0}};
    ax.model = iso;
    ax.viscous_Ns_per_m = dashpot;
    c.axes.push_back(ax);
  }
  return c;
}

using Matrix = std::vector<double>;  // row-major, n x n

Matrix multiply(const Matrix& a, const Matrix& b, std::size_t n) {
  Matrix c(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t j = 0; j < n; ++j) c[i * n + j] += a[i * n + k] * b[k * n + j];
  return c;
}

std::vector<double> matvec(const Matrix& a, const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<double> y(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) y[i] += a[i * n + j] * x[j];
  return y;
}

// e^{A t} by scaling and squaring of a 24-term Taylor series (||A t / 2^s|| < 1/2).
Matrix expm(const Matrix& A, double t, std::size_t n) {
  double norm = 0.0;
  for (double v : A) norm = std::max(norm, std::abs(v) * t * static_cast<double>(n));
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

// Gaussian elimination with partial pivoting (small dense systems).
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

// The canister (bilinear axes, reversals everywhere) as a six-coordinate carrier: every output of
// the carrier's transient equals the body integrator's to 1e-7 of its peak (both at rtol 1e-12; the
// two take different steps, as the carrier's error norm does not scale rotations by the radius of
// gyration, so they agree to their integration error, not bit for bit: measured 2.4e-8, on cg.rz,
// and 7e-9 on the translations and deflections).
TEST(TransientCarrier, RigidBodyAsSixCoordinatesIsTheBodyTransient) {
  const BodySystem b = io::read_body_system(source_path("validation/cases/canister.json")).system;
  const Vec3 d = unit_direction({0.3, 0.2, 1.0});
  const BodyAsCarrier c = as_carrier(b, d);
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, 30 * 9.80665, 0.011);
  transient::TransientOptions o;
  o.rtol = 1e-12;
  o.duration_s = 0.06;
  const transient::TransientResult body = transient::simulate_shock(b, pulse, d, o);
  ASSERT_TRUE(body.ok()) << body.message;
  std::vector<CarrierOutput> outs;
  for (const BodyOutput& bo : body.outputs) {
    CarrierOutput co;
    co.name = bo.label();
    if (bo.is_relative()) {
      co.kind = CarrierOutput::Kind::Deflection;
      co.axis = c.axis_of.at({bo.index, bo.component});
    } else {
      const Vec6 row = bo.row(b);
      co.row.assign(row.begin(), row.end());
    }
    outs.push_back(co);
  }
  const transient::CarrierTransientResult car = transient::simulate_shock(c.system, c.axis_base, pulse, outs, o);
  ASSERT_TRUE(car.ok()) << car.message;
  ASSERT_EQ(car.time_s.size(), body.time_s.size());
  double worst = 0.0, worst_translation = 0.0;
  std::vector<bool> bo_translation;
  for (const BodyOutput& bo : body.outputs)
    bo_translation.push_back(!(bo.kind == BodyOutput::Kind::Cg && bo.component >= 3));
  for (std::size_t k = 0; k < outs.size(); ++k) {
    ASSERT_GT(body.peak[k], 0.0) << outs[k].name;
    EXPECT_NEAR(car.peak[k], body.peak[k], 1e-7 * body.peak[k]) << outs[k].name;
    for (std::size_t i = 0; i < body.time_s.size(); ++i) {
      const double e = std::abs(car.values[k][i] - body.values[k][i]) / body.peak[k];
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-7) << outs[k].name << " t = " << body.time_s[i];
      if (bo_translation[k]) worst_translation = std::max(worst_translation, e);
    }
  }
  EXPECT_LT(worst_translation, 1e-8);
  RecordProperty("worst_translation_difference", fmt::format("{:.3g}", worst_translation));
  RecordProperty("worst_relative_difference", fmt::format("{:.3g}", worst));
  EXPECT_NEAR(car.energy.input_J, body.energy.input_J, 1e-8 * body.energy.input_J);
  EXPECT_EQ(car.energy.elastic_J, 0.0);
}

// A free chain on linear isolators with dashpots and stiffness-proportional damping, under a
// half-sine: the state x = (z, z') obeys x' = A x + g a(t) exactly, so x(t) = e^{A t} (x0 - Q) +
// P sin(W t) + Q cos(W t) during the pulse ((A^2 + W^2) Q = -W g A_peak, P = A Q / W) and
// e^{A (t - tau)} x(tau) after it. Every sample of every output (deflections, the middle mass's
// absolute acceleration) matches to 1e-7 of its peak at rtol 1e-11 (measured 5e-9).
TEST(TransientCarrier, LinearChainIsTheMatrixExponentialSolution) {
  const double kiso = 2e4, c_iso = 15.0, beta = 2e-5;
  const CarrierSystem s = chain(std::make_shared<MasingModel>(kiso, std::vector<JenkinsElement>{}), c_iso, beta);
  const double Ap = 15 * 9.80665, tau = 0.008, W = M_PI / tau;
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, Ap, tau);
  std::vector<CarrierOutput> outs(3);
  outs[0].name = "mid";
  outs[0].row = {0.0, 1.0, 0.0};
  outs[1].name = "d0";
  outs[1].kind = CarrierOutput::Kind::Deflection;
  outs[1].axis = 0;
  outs[2].name = "d2";
  outs[2].kind = CarrierOutput::Kind::Deflection;
  outs[2].axis = 1;
  transient::TransientOptions o;
  o.rtol = 1e-11;
  o.duration_s = 0.12;
  const transient::CarrierTransientResult r = transient::simulate_shock(s, {1.0, 1.0}, pulse, outs, o);
  ASSERT_TRUE(r.ok()) << r.message;

  // A = [0 I; -M^-1 Kt, -M^-1 Ct], Kt = K + k B^T B, Ct = beta K + c B^T B; g = (0, -r), r = 1.
  const std::size_t n = 3, N = 6;
  Matrix A(N * N, 0.0);
  std::vector<double> g(N, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    A[i * N + n + i] = 1.0;
    const double mi = s.mass[i * n + i];
    for (std::size_t j = 0; j < n; ++j) {
      double kt = s.stiffness[i * n + j], ct = beta * s.stiffness[i * n + j];
      if (i == j && (i == 0 || i == 2)) kt += kiso, ct += c_iso;
      A[(n + i) * N + j] = -kt / mi;
      A[(n + i) * N + n + j] = -ct / mi;
    }
    g[n + i] = -1.0;
  }
  const Matrix A2 = multiply(A, A, N);
  Matrix S = A2;
  for (std::size_t i = 0; i < N; ++i) S[i * N + i] += W * W;
  std::vector<double> rhs(N);
  for (std::size_t i = 0; i < N; ++i) rhs[i] = -W * g[i] * Ap;
  const std::vector<double> Q = solve(S, rhs), AQ = matvec(A, Q);
  std::vector<double> P(N);
  for (std::size_t i = 0; i < N; ++i) P[i] = AQ[i] / W;
  std::vector<double> mQ(N);
  for (std::size_t i = 0; i < N; ++i) mQ[i] = -Q[i];
  auto exact = [&](double t) {  // state and its derivative at t
    std::vector<double> x(N), dx;
    if (t <= tau) {
      const std::vector<double> h = matvec(expm(A, t, N), mQ);
      for (std::size_t i = 0; i < N; ++i) x[i] = h[i] + P[i] * std::sin(W * t) + Q[i] * std::cos(W * t);
    } else {
      const std::vector<double> h = matvec(expm(A, tau, N), mQ);
      std::vector<double> xt(N);
      for (std::size_t i = 0; i < N; ++i) xt[i] = h[i] + P[i] * std::sin(W * tau) + Q[i] * std::cos(W * tau);
      x = matvec(expm(A, t - tau, N), xt);
    }
    dx = matvec(A, x);
    const double a = t < tau ? Ap * std::sin(W * t) : 0.0;
    for (std::size_t i = 0; i < N; ++i) dx[i] += g[i] * a;
    return std::make_pair(x, dx);
  };
  double worst = 0.0;
  for (std::size_t i = 0; i < r.time_s.size(); i += 7) {
    const auto [x, dx] = exact(r.time_s[i]);
    const double ref[3] = {dx[n + 1] + r.base_accel_m_per_s2[i], x[0], x[2]};
    for (std::size_t k = 0; k < 3; ++k) {
      const double e = std::abs(r.values[k][i] - ref[k]) / r.peak[k];
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-7) << outs[k].name << " t = " << r.time_s[i];
    }
  }
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
  EXPECT_LT(r.energy.relative_error, 1e-8);
}

// Bilinear isolators on the chain, a 40 g half-sine: the energy balance W_in = KE + E_K + W_visc +
// W_mount closes to 1e-6 at every step end, and the mounts' stored energy plus hysteresis is their
// work.
TEST(TransientCarrier, EnergyBalanceOfANonlinearChain) {
  const CarrierSystem s =
      chain(std::make_shared<MasingModel>(1e4, std::vector<JenkinsElement>{{3e4, 40.0}}), 5.0, 1e-5);
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, 40 * 9.80665, 0.011);
  transient::TransientOptions o;
  o.duration_s = 0.2;
  const transient::CarrierTransientResult r = transient::simulate_shock(s, {1.0, 1.0}, pulse, {}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.outputs.size(), 2u);  // every axis's deflection
  EXPECT_GT(r.stats.reversals, 4);
  EXPECT_LT(r.energy.relative_error, 1e-6);
  const auto& e = r.energy;
  EXPECT_NEAR(e.input_J, e.kinetic_J + e.elastic_J + e.viscous_J + e.mount_work_J, 1e-6 * e.input_J);
  EXPECT_GT(e.hysteretic_J, 0.0);
  EXPECT_GT(e.elastic_J, 0.0);
  EXPECT_NEAR(e.stored_J + e.hysteretic_J, e.mount_work_J, 1e-12 * e.input_J);
  EXPECT_EQ(r.axes[0].label(), "isolator at 0");
}

TEST(TransientCarrier, RefusesWhatHasNoTimeDomainLawOrIsNotFree) {
  const auto iso = std::make_shared<MasingModel>(1e4, std::vector<JenkinsElement>{});
  const transient::Pulse pulse = transient::Pulse::classical(transient::PulseShape::HalfSine, 100.0, 0.01);
  auto message = [&](const CarrierSystem& s, const std::vector<double>& b, const std::vector<CarrierOutput>& outs) {
    try {
      (void)transient::simulate_shock(s, b, pulse, outs);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CarrierSystem s = chain(iso, 0.0, 0.0);
  s.loss_factor = 0.02;
  EXPECT_NE(message(s, {1.0, 1.0}, {}).find("loss factor 0.02"), std::string::npos);
  s = chain(iso, 0.0, 0.0);
  s.axes[1].structural_loss_N_per_m = 50.0;
  EXPECT_NE(message(s, {1.0, 1.0}, {}).find("isolator at 2: a structural loss"), std::string::npos);
  s = chain(iso, 0.0, 0.0);
  s.stiffness[0] += 1e5;  // grounded otherwise than through the isolators
  EXPECT_NE(message(s, {1.0, 1.0}, {})
                .find("isolator at 0: the base translation moves the carrier's side of this axis by 0.90566"),
            std::string::npos);
  s = chain(iso, 0.0, 0.0);
  // The base moves the two ends differently: no rigid translation does that.
  EXPECT_NE(message(s, {1.0, 0.5}, {}).find("not free to translate"), std::string::npos);
  EXPECT_NE(message(s, {1.0}, {}).find("1 values for the carrier's 2 axes"), std::string::npos);
  std::vector<CarrierOutput> bad(1);
  bad[0].name = "short";
  bad[0].row = {1.0};
  EXPECT_NE(message(s, {1.0, 1.0}, bad).find("output short: a row of 1 values"), std::string::npos);
  transient::ShockSettings settings;
  settings.outputs.push_back(BodyOutput{});
  EXPECT_THROW(transient::run_shock(s, {1.0, 1.0}, pulse, {}, {}, settings), std::invalid_argument);
}
