// Harmonic balance on a linear carrier (wri/hbm/carrier.hpp): a rigid body written as a
// 6-coordinate carrier in absolute coordinates equals BodyHarmonicBalance in its relative ones
// (solutions and Floquet verdicts), the residual's Jacobian against central differences on a small
// carrier with every term (K (1 + j eta), C, dashpots, structural loss, base acceleration), linear
// axes against the closed-form complex solve, Hill's exponents of linear axes against the linear
// system's eigenvalues, a continuation curve that balances at every point (Floquet verdicts at
// every point), and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/carrier.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/hbm/body.hpp"
#include "wri/hbm/carrier.hpp"
#include "wri/hbm/continuation.hpp"

namespace {

using namespace wri;
using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
/// Body against carrier: the same balance in coordinates shifted by the base motion, each solved
/// to a residual of 1e-13 of the forcing; they agree to that over the conditioning (~1 / (2 zeta)).
constexpr double kBodyTol = 1e-10;
/// Floquet multipliers of the two: the same perturbation equation (dq = dz: the base is
/// prescribed), the same march; rounding of two eigenproblems of the balanced monodromy.
constexpr double kFloquetTol = 1e-7;
/// Analytic against central-difference Jacobian, relative to the largest entry (as
/// test_hbm_body.cpp: piecewise-quadratic maps, the step small against the kinks).
constexpr double kJacobianTol = 1e-6;
constexpr double kFdStep = 1e-9;
/// Linear axes: H = 1 against one complex LU solve of the same equations.
constexpr double kLinearTol = 1e-9;

std::string source(const std::string& rel) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + rel;
}

/// The body as a carrier: M, K = 0, the axes' rows B_e and b_e = e . d (the translation part of B_e).
CarrierSystem as_carrier(const BodySystem& b) {
  CarrierSystem c;
  c.size = 6;
  const Mat6 m = b.mass_matrix();
  c.mass.resize(36);
  c.stiffness.assign(36, 0.0);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) c.mass[static_cast<std::size_t>(6 * i + j)] = m[i][j];
  for (std::size_t a = 0; a < b.mounts.size(); ++a)
    for (int ax = 0; ax < 3; ++ax) {
      CarrierAxis e;
      e.name = b.mounts[a].name + "." + std::to_string(ax);
      const Vec6 row = b.axis_row(a, ax);
      for (std::size_t k = 0; k < 6; ++k)
        if (row[k] != 0.0) e.row.emplace_back(k, row[k]);
      e.model = b.mounts[a].models[static_cast<std::size_t>(ax)];
      e.viscous_Ns_per_m = b.mounts[a].viscous_Ns_per_m[static_cast<std::size_t>(ax)];
      e.structural_loss_N_per_m = b.mounts[a].structural_loss_N_per_m[static_cast<std::size_t>(ax)];
      c.axes.push_back(std::move(e));
    }
  return c;
}

CarrierExcitation carrier_base(const BodySystem& b, const Vec3& d, BaseInput input, double level) {
  CarrierExcitation x;
  x.base_input = input;
  x.base_amplitude = level;
  for (std::size_t a = 0; a < b.mounts.size(); ++a)
    for (int ax = 0; ax < 3; ++ax) {
      const Vec6 row = b.axis_row(a, ax);
      x.axis_base.push_back(row[0] * d[0] + row[1] * d[1] + row[2] * d[2]);
    }
  return x;
}

TEST(HbmCarrier, RigidBodyAsSixCoordinateCarrierEqualsTheBody) {
  BodySystem body = io::read_body_system(source("validation/cases/canister.json")).system;
  hbm::Options o;
  o.harmonics = 3;
  o.residual_tolerance = 1e-13;
  hbm::BodyHarmonicBalance bs(body, o);
  hbm::CarrierHarmonicBalance cs(as_carrier(body), o);
  ASSERT_EQ(bs.samples(), cs.samples());
  const double nd = std::sqrt(0.3 * 0.3 + 0.2 * 0.2 + 0.9 * 0.9);
  const Vec3 d{0.3 / nd, 0.2 / nd, 0.9 / nd};
  double worst = 0.0, worst_exponent = 0.0;
  for (const BaseInput input : {BaseInput::Displacement, BaseInput::Acceleration}) {
    const double level = input == BaseInput::Displacement ? 1e-4 : 2.0;
    BodyExcitation be;
    be.base_input = input;
    be.base_amplitude = level;
    be.base_direction = d;
    const CarrierExcitation ce = carrier_base(body, d, input, level);
    for (double f : {9.0, 14.0, 25.0, 60.0}) {
      const hbm::BodyPoint pb = bs.solve(be, f);
      const hbm::CarrierPoint pc = cs.solve(ce, f);
      ASSERT_TRUE(pb.converged() && pc.converged()) << f;
      const double w = 2 * kPi * f;
      const double y = input == BaseInput::Displacement ? level : -level / (w * w);
      const int nf = 2 * o.harmonics + 1;
      double size = 0.0, diff = 0.0;
      for (int k = 0; k < 6; ++k)
        for (int i = 0; i < nf; ++i) {
          const double z = pb.coefficient(k, i) + (k < 3 && i == 1 ? y * d[static_cast<std::size_t>(k)] : 0.0);
          const double x = pc.coefficients[static_cast<std::size_t>(k * nf + i)];
          size = std::max(size, std::abs(z));
          diff = std::max(diff, std::abs(z - x));
        }
      EXPECT_LE(diff, kBodyTol * size) << f << " Hz";
      worst = std::max(worst, diff / size);
      // Floquet (Jenkins elements): the same verdict and multipliers
      hbm::BodyPoint sb = pb;
      hbm::CarrierPoint sc = pc;
      bs.stability(sb);
      cs.stability(sc);
      EXPECT_EQ(sb.stability, sc.stability) << f;
      EXPECT_NE(sc.stability, hbm::Stability::Unknown) << f;
      EXPECT_NEAR(sb.max_exponent_real, sc.max_exponent_real, kFloquetTol * w) << f;
      worst_exponent = std::max(worst_exponent, std::abs(sb.max_exponent_real - sc.max_exponent_real) / w);
      // the deflection of an axis: B_e x - s_e = B_e z
      const Vec6 row = body.axis_row(3, 0);
      const std::vector<double> dz = pb.series(row), dx = cs.axis_deflection(pc, 9);
      for (int i = 0; i < nf; ++i)
        EXPECT_NEAR(dz[static_cast<std::size_t>(i)], dx[static_cast<std::size_t>(i)], kBodyTol * size);
    }
  }
  RecordProperty("worst_relative_difference", fmt::format("{:.3g}", worst));
  RecordProperty("worst_exponent_difference_per_omega", fmt::format("{:.3g}", worst_exponent));
}

IsolatorModelPtr linear(double k) { return std::make_shared<MasingModel>(k, std::vector<JenkinsElement>{}); }

/// Three coordinates (a spring chain with a coupled mass) on three axes: a hardening spring with a
/// Jenkins element on coordinate 0, a cubic spring on the inclined row (0.6, 0.8) of coordinates 1
/// and 2, and a linear axis with a dashpot and structural loss on coordinate 2; eta = 0.03 and a
/// carrier dashpot.
CarrierSystem small_carrier(bool linear_axes) {
  CarrierSystem c;
  c.size = 3;
  const double k1 = 4e4, k2 = 6e4;
  c.stiffness = {k1, -k1, 0.0, -k1, k1 + k2, -k2, 0.0, -k2, k2};
  c.mass = {1.0, 0.1, 0.0, 0.1, 0.8, 0.0, 0.0, 0.0, 0.6};
  c.damping = {2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5};
  c.loss_factor = 0.03;
  CarrierAxis a0, a1, a2;
  a0.name = "a0";
  a0.row = {{0, 1.0}};
  a0.model = linear_axes ? linear(1e4)
                         : std::make_shared<MasingModel>(std::array<double, 3>{6e3, 0.0, 1e9},
                                                         std::vector<JenkinsElement>{{4e3, 0.4}});
  a0.viscous_Ns_per_m = 1.0;
  a1.name = "a1";
  a1.row = {{1, 0.6}, {2, 0.8}};
  a1.model = linear_axes
                 ? linear(8e3)
                 : std::make_shared<MasingModel>(std::array<double, 3>{8e3, 0.0, 5e9}, std::vector<JenkinsElement>{});
  a2.name = "a2";
  a2.row = {{2, 1.0}};
  a2.model = linear(5e3);
  a2.viscous_Ns_per_m = 3.0;
  a2.structural_loss_N_per_m = 400.0;
  c.axes = {a0, a1, a2};
  return c;
}

CarrierExcitation small_excitation(BaseInput input, double level) {
  CarrierExcitation x;
  x.base_input = input;
  x.base_amplitude = level;
  x.axis_base = {1.0, 0.7, 0.9};
  x.force = {0.2, 0.0, -0.1};
  return x;
}

TEST(HbmCarrier, JacobianMatchesCentralDifferences) {
  hbm::Options o;
  o.harmonics = 3;
  hbm::CarrierHarmonicBalance s(small_carrier(false), o);
  double worst_jacobian = 0.0;
  for (const BaseInput input : {BaseInput::Displacement, BaseInput::Acceleration}) {
    const CarrierExcitation x = small_excitation(input, input == BaseInput::Displacement ? 2e-4 : 3.0);
    for (double f : {12.0, 30.0}) {
      const double w = 2 * kPi * f;
      const hbm::CarrierPoint p = s.solve(x, f);
      ASSERT_TRUE(p.converged()) << f;
      // at the solution and off it (every coefficient perturbed)
      for (const double off : {0.0, 0.3}) {
        std::vector<double> q = p.coefficients;
        double amp = 0.0;
        for (double v : q) amp = std::max(amp, std::abs(v));
        for (std::size_t i = 0; i < q.size(); ++i) q[i] += off * amp * std::sin(1.7 * static_cast<double>(i) + 0.3);
        std::vector<double> r, j, rp, rm;
        ASSERT_TRUE(s.residual(x, w, q, r, &j));
        const std::size_t n = q.size();
        double big = 0.0, worst = 0.0;
        for (double v : j) big = std::max(big, std::abs(v));
        for (std::size_t c = 0; c < n; ++c) {
          std::vector<double> qp = q, qm = q;
          const double h = kFdStep * amp;
          qp[c] += h;
          qm[c] -= h;
          ASSERT_TRUE(s.residual(x, w, qp, rp));
          ASSERT_TRUE(s.residual(x, w, qm, rm));
          for (std::size_t i = 0; i < n; ++i)
            worst = std::max(worst, std::abs((rp[i] - rm[i]) / (2 * h) - j[c * n + i]));
        }
        EXPECT_LE(worst, kJacobianTol * big) << f << " Hz, offset " << off;
        worst_jacobian = std::max(worst_jacobian, worst / big);
      }
    }
  }
  RecordProperty("worst_jacobian_error", fmt::format("{:.3g}", worst_jacobian));
}

TEST(HbmCarrier, LinearAxesAtOneHarmonicAreTheComplexSolve) {
  const CarrierSystem c = small_carrier(true);
  for (int H : {1, 3}) {
    hbm::Options o;
    o.harmonics = H;
    o.residual_tolerance = 1e-13;
    hbm::CarrierHarmonicBalance s(c, o);
    for (const BaseInput input : {BaseInput::Displacement, BaseInput::Acceleration}) {
      const CarrierExcitation x = small_excitation(input, input == BaseInput::Displacement ? 2e-4 : 3.0);
      for (double f : {3.0, 15.0, 27.0, 80.0}) {
        const double w = 2 * kPi * f;
        const double y = input == BaseInput::Displacement ? x.base_amplitude : -x.base_amplitude / (w * w);
        Eigen::Matrix3cd d;
        Eigen::Vector3cd rhs;
        for (int i = 0; i < 3; ++i) {
          rhs[i] = x.force[static_cast<std::size_t>(i)];
          for (int k = 0; k < 3; ++k) {
            const std::size_t ik = static_cast<std::size_t>(3 * i + k);
            d(i, k) =
                cd(c.stiffness[ik], c.loss_factor * c.stiffness[ik]) - w * w * c.mass[ik] + cd(0, w * c.damping[ik]);
          }
        }
        for (std::size_t e = 0; e < c.axes.size(); ++e) {
          const CarrierAxis& a = c.axes[e];
          const cd ke(stuck_stiffness(*a.model), a.structural_loss_N_per_m + w * a.viscous_Ns_per_m);
          for (const auto& [p, bp] : a.row) {
            rhs[static_cast<Eigen::Index>(p)] += ke * y * x.axis_base[e] * bp;
            for (const auto& [q, bq] : a.row)
              d(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(q)) += ke * bp * bq;
          }
        }
        const Eigen::Vector3cd ref = d.partialPivLu().solve(rhs);
        const hbm::CarrierPoint p = s.solve(x, f);
        ASSERT_TRUE(p.converged()) << f;
        const int nf = 2 * H + 1;
        const double size = ref.cwiseAbs().maxCoeff();
        for (int k = 0; k < 3; ++k) {
          const cd xk(p.coefficients[static_cast<std::size_t>(k * nf + 1)],
                      -p.coefficients[static_cast<std::size_t>(k * nf + 2)]);
          EXPECT_LE(std::abs(xk - ref[k]), kLinearTol * size) << "H " << H << ", " << f << " Hz, coordinate " << k;
          for (int i = 0; i < nf; ++i)
            if (i != 1 && i != 2)
              EXPECT_LE(std::abs(p.coefficients[static_cast<std::size_t>(k * nf + i)]), kLinearTol * size);
        }
      }
    }
  }
}

/// Hill on linear axes without structural loss: the exponents are the eigenvalues of
/// lambda^2 M + lambda C + K_t (shifted by j h w), so the largest real part is theirs; one eigen-
/// problem of size 2 n (2H + 1) against one of size 2 n.
constexpr double kHillLinearTol = 1e-8;

TEST(HbmCarrier, HillOnLinearAxesGivesTheLinearSystemsDecayRate) {
  CarrierSystem c = small_carrier(true);
  c.loss_factor = 0.0;
  for (CarrierAxis& a : c.axes) a.structural_loss_N_per_m = 0.0;
  hbm::Options o;
  o.harmonics = 2;
  hbm::CarrierHarmonicBalance s(c, o);
  // K_t = K + sum k_e B_e^T B_e, C_t = C + sum c_e B_e^T B_e
  Eigen::Matrix3d m, k, d;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const std::size_t ij = static_cast<std::size_t>(3 * i + j);
      m(i, j) = c.mass[ij];
      k(i, j) = c.stiffness[ij];
      d(i, j) = c.damping[ij];
    }
  for (const CarrierAxis& a : c.axes)
    for (const auto& [p, bp] : a.row)
      for (const auto& [q, bq] : a.row) {
        k(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(q)) += stuck_stiffness(*a.model) * bp * bq;
        d(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(q)) += a.viscous_Ns_per_m * bp * bq;
      }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
  a.topRightCorner(3, 3).setIdentity();
  a.bottomLeftCorner(3, 3) = -m.inverse() * k;
  a.bottomRightCorner(3, 3) = -m.inverse() * d;
  const double decay = Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues().real().maxCoeff();
  ASSERT_LT(decay, 0.0);
  for (double f : {5.0, 20.0, 60.0}) {
    hbm::CarrierPoint p = s.solve(small_excitation(BaseInput::Displacement, 1e-4), f);
    ASSERT_TRUE(p.converged());
    s.stability(p);
    EXPECT_EQ(p.stability, hbm::Stability::Stable) << f;
    EXPECT_NEAR(p.max_exponent_real, decay, kHillLinearTol * 2 * kPi * f) << f;
  }
}

TEST(HbmCarrier, ContinuationCurveBalancesAtEveryPointAndGetsAVerdict) {
  hbm::Options o;
  o.harmonics = 3;
  hbm::CarrierHarmonicBalance s(small_carrier(false), o);
  const CarrierExcitation x = small_excitation(BaseInput::Displacement, 2e-4);
  hbm::ContinuationOptions co;
  const hbm::CarrierCurve c = hbm::continue_in_frequency(s, x, 5.0, 60.0, co);
  ASSERT_EQ(c.status, hbm::CurveStatus::Completed);
  ASSERT_GT(c.points.size(), 10u);
  for (const hbm::CarrierPoint& p : c.points) {
    ASSERT_TRUE(p.converged());
    EXPECT_LE(p.residual, o.residual_tolerance);
    // a law with memory (the Jenkins element): Floquet's verdict at every point
    EXPECT_NE(p.stability, hbm::Stability::Unknown) << p.frequency_hz;
  }
  EXPECT_NEAR(c.points.back().frequency_hz, 60.0, 1e-9);
  // The Floquet multipliers other than 0 do not depend on where the march starts.
  const hbm::CarrierPoint& mid = c.points[c.points.size() / 2];
  std::vector<std::complex<double>> a = s.floquet_multipliers(mid), b = s.floquet_multipliers(mid, 5);
  ASSERT_FALSE(a.empty());
  auto largest = [](const std::vector<std::complex<double>>& v) {
    double m = 0.0;
    for (const auto& z : v) m = std::max(m, std::abs(z));
    return m;
  };
  EXPECT_NEAR(largest(a), largest(b), 1e-8);
}

TEST(HbmCarrier, RefusesWhatItCannotSolve) {
  hbm::Options o;
  o.odd_only = true;
  EXPECT_THROW(hbm::CarrierHarmonicBalance(small_carrier(false), o), std::invalid_argument);
  hbm::CarrierHarmonicBalance s(small_carrier(false));
  CarrierExcitation x = small_excitation(BaseInput::Displacement, 1e-4);
  x.axis_base = {1.0};
  EXPECT_THROW(s.solve(x, 10.0), std::invalid_argument);
  x = small_excitation(BaseInput::Displacement, 1e-4);
  x.force = {1.0};
  EXPECT_THROW(s.solve(x, 10.0), std::invalid_argument);
  EXPECT_FALSE(s.solve(small_excitation(BaseInput::Displacement, 1e-4), -1.0).converged());
  CarrierSystem none = small_carrier(false);
  none.axes.clear();
  EXPECT_THROW(hbm::CarrierHarmonicBalance{none}, std::invalid_argument);
}

}  // namespace
