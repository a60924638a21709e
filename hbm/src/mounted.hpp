#pragma once
// Internal: harmonic balance of a linear part on many isolator axes, one code for the rigid body
// (body_solver.cpp: 6 coordinates relative to the base, fixed-size Eigen) and the linear carrier
// (carrier_solver.cpp: n absolute coordinates, dynamic size). With q the coordinates' Fourier
// coefficients (coordinate-major, 2H + 1 each), B_e the row of axis e and s_e(t) = S_e cos wt
// the base's motion along it (S_e = Y(w) b_e; 0 for the body, whose base enters as the inertial
// load), the balance of harmonic h is
//
//   (K (1 + j eta) - (h w)^2 M + j h w C) Q_h + sum_e B_e^T (F_e,h + j k''_e D_e,h)
//       - (R + j w sum_e c_e S_e B_e^T) [h = 1] = 0,   K Q_0 + sum_e B_e^T (F_e,0 - f_s,e) = 0,
//
// D_e = B_e q - s_e the axis's deflection, F_e its AFT force, f_s,e its static force at zero
// deflection, k''_e its structural loss, C the dashpots (the carrier's own and sum c_e B_e^T B_e),
// R the rest of the load on harmonic 1 (body: w^2 M Y_b + F; carrier: F). wri/hbm/body.hpp and
// wri/hbm/carrier.hpp document the scaling, Newton, Hill and the Floquet map; the body's results
// do not depend on the carrier's terms (K = 0, s_e = 0 skip them: the same arithmetic).

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "aft.hpp"
#include "aft_projection.hpp"
#include "arclength.hpp"
#include "solver_impl.hpp"  // Parameter
#include "wri/core/body_excitation.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/hbm/fourier.hpp"
#include "wri/hbm/solver.hpp"

namespace wri::hbm::detail {

inline constexpr double kMountedPi = 3.14159265358979323846;
/// Hill's exponents count as stable up to this fraction of w (as the single-axis solver).
inline constexpr double kHillStableTol = 1e-6;
/// solve()'s fallback starts the level continuation at this fraction of the level (linear regime).
inline constexpr double kLevelStart = 1e-4;

/// Balances a square matrix in place by a diagonal similarity of powers of 2 (Parlett and
/// Reinsch): the states of the Floquet map mix metres, metres per second and newtons, and the
/// eigenvalues of the balanced matrix are as accurate as its now comparable entries allow.
inline void balance(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool done = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = a.col(i).cwiseAbs().sum() - std::abs(a(i, i)), r = a.row(i).cwiseAbs().sum() - std::abs(a(i, i));
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0;
      const double s = c + r;
      double cc = c;
      while (cc < r / 2.0) cc *= 2.0, f *= 2.0;
      while (cc >= r * 2.0) cc /= 2.0, f /= 2.0;
      if ((cc + r / f) < 0.95 * s) {
        done = false;
        a.row(i) /= f;
        a.col(i) *= f;
      }
    }
    if (done) break;
  }
}

/// The core. The owner (a body or carrier solver) builds it with the option and sizes, fills the
/// axes, the matrices, the scaling (t, k0, w0) and calls prepare(); per call it sets the problem
/// (base_input, base_amplitude, y_b, load, share, length). P is the point type (BodyPoint,
/// CarrierPoint: frequency_hz, harmonics, coefficients, residual, iterations, status, stability,
/// max_exponent_real).
template <int N, class P>
struct MountedBalance {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  struct Axis {
    VecN b;                               // B_e
    std::unique_ptr<detail::AftLaw> law;  // the axis's AFT evaluator
    double f_s = 0.0;                     // static force at zero deflection
    double loss = 0.0;                    // k''_e
    double dashpot = 0.0;                 // c_e (only its base share is used here: C holds c_e B_e^T B_e)
    double stuck = 0.0;                   // the stuck stiffness (the carrier's residual reference)
  };

  Options options;
  int nc = 6, h = 1, n = 64, nf = 3, n_q = 18;
  std::vector<int> active, harmonic_of;  // of one coordinate's coefficient vector (all of them)
  RealFourier fft;
  detail::AftProjection proj;
  std::vector<Axis> axes;
  MatN mass, mass_inv, damping, loss;  // M, M^-1, C, sum k''_e B_e^T B_e
  MatN stiffness;                      // K (has_stiffness)
  MatN loss_all;                       // loss + eta K: the structural losses as dashpots times w
  MatN k_stuck;                        // K + sum k_stuck,e B_e^T B_e
  double eta = 0.0;
  bool has_stiffness = false;  // the carrier's own K (1 + j eta)
  bool offsets = false;        // axes deflect by the base (s_e): absolute coordinates
  VecN t;                      // scale of each coordinate
  double k0 = 0.0, w0 = 0.0;
  bool memory = false;                            // some axis's law has hysteresis memory (Floquet rather than Hill)
  std::vector<std::complex<double>> multipliers;  // of the last floquet()

  // Work arrays (sized once).
  std::vector<double> d_full, u, f, f_hat;
  Eigen::MatrixXd jac_e, jac;
  Eigen::VectorXd r_act, drdw, drdl, q_work;
  Eigen::VectorXd nw_r, nw_r_try, nw_dx, nw_x_try;
  Eigen::MatrixXd nw_j;
  Eigen::PartialPivLU<Eigen::MatrixXd> nw_lu;
  std::vector<std::vector<double>> axis_u;  // floquet(): each axis's sampled deflection

  // The problem of one call.
  BaseInput base_input = BaseInput::Displacement;
  double base_amplitude = 0.0;
  VecN y_b, load;             // body: the base direction (Y_b at w = 1) and the loads; carrier: y_b = 0
  std::vector<double> share;  // carrier: b_e per axis (empty: the base does not move)
  Parameter param = Parameter::Frequency;
  double omega = 0.0;   // fixed omega in level mode
  double length = 1.0;  // L

  MountedBalance(const Options& o, int coordinates, int samples)
      : options(o),
        nc(coordinates),
        h(o.harmonics),
        n(samples),
        nf(2 * o.harmonics + 1),
        n_q(coordinates * (2 * o.harmonics + 1)),
        fft(o.harmonics, samples) {
    for (int i = 0; i < nf; ++i) {
      active.push_back(i);
      harmonic_of.push_back((i + 1) / 2);
    }
    proj.setup(h, n, active, harmonic_of);
    for (MatN* m : {&mass, &mass_inv, &damping, &loss, &stiffness, &loss_all, &k_stuck}) m->setZero(nc, nc);
    t.setOnes(nc);
    y_b.setZero(nc);
    load.setZero(nc);
  }

  /// After the owner filled axes and matrices: M^-1, the summed losses, the work arrays.
  void prepare() {
    mass_inv = mass.inverse();
    loss.setZero(nc, nc);
    for (const Axis& e : axes) {
      loss += e.loss * e.b * e.b.transpose();
      memory = memory || e.law->has_memory();
    }
    loss_all = loss;
    if (has_stiffness && eta != 0.0) loss_all += eta * stiffness;
    d_full.assign(static_cast<std::size_t>(nf), 0.0);
    f_hat.assign(static_cast<std::size_t>(nf), 0.0);
    u.assign(static_cast<std::size_t>(n), 0.0);
    f.assign(static_cast<std::size_t>(n), 0.0);
    jac_e.resize(nf, nf);
    jac.resize(n_q, n_q);
    for (Eigen::VectorXd* v : {&r_act, &drdw, &drdl, &q_work, &nw_r, &nw_r_try, &nw_dx, &nw_x_try}) v->resize(n_q);
    nw_j.resize(n_q, n_q);
    nw_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n_q);
  }

  /// Y(w) and dY/dw of the base displacement (carrier offsets).
  double base_y(double w) const noexcept {
    if (share.empty() || base_amplitude == 0.0) return 0.0;
    return base_input == BaseInput::Acceleration ? -base_amplitude / (w * w) : base_amplitude;
  }
  double base_dy(double w) const noexcept {
    if (share.empty() || base_amplitude == 0.0) return 0.0;
    return base_input == BaseInput::Acceleration ? 2.0 * base_amplitude / (w * w * w) : 0.0;
  }
  /// The level at which a stored point's deflections are rebuilt (Hill, Floquet): the body's
  /// Jacobian does not depend on the forcing (level 0, as it always did); the carrier's axes
  /// deflect by the base (level 1, the stored points' level).
  double point_level() const noexcept { return offsets ? 1.0 : 0.0; }

  /// R(w) = w^2 M Y_b + F (times the level factor) and dR/dw.
  void forcing(double w, double level, VecN& r, VecN& dr) const {
    // Displacement: R = w^2 M Y d + F, dR/dw = 2 w M Y d; acceleration: Y = -A / w^2, so
    // R = -M A d + F, constant.
    if (base_input == BaseInput::Displacement) {
      r = (w * w * base_amplitude) * (mass * y_b) + load;
      dr = (2.0 * w * base_amplitude) * (mass * y_b);
    } else {
      r = -base_amplitude * (mass * y_b) + load;
      dr.setZero(nc);
    }
    r *= level;
    dr *= level;
  }

  /// max |T R|: the size of the forcing the residual is measured against. With offsets R is the
  /// linear equivalent F + sum_e (k_stuck,e + j k''_e + j w c_e) S_e B_e^T.
  double forcing_norm(double w, double level) const {
    VecN big_r(nc), d_big_r(nc);
    forcing(w, level, big_r, d_big_r);
    if (!offsets) return t.cwiseProduct(big_r).template lpNorm<Eigen::Infinity>();
    const Eigen::Matrix<std::complex<double>, N, 1> rc = linear_forcing(w, level);
    return t.cwiseProduct(rc.cwiseAbs()).template lpNorm<Eigen::Infinity>();
  }

  Eigen::Matrix<std::complex<double>, N, 1> linear_forcing(double w, double level) const {
    VecN big_r(nc), d_big_r(nc);
    forcing(w, level, big_r, d_big_r);
    Eigen::Matrix<std::complex<double>, N, 1> rc = big_r.template cast<std::complex<double>>();
    if (offsets) {
      const double y = level * base_y(w);
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const Axis& e = axes[a];
        const double s = y * share[a];
        if (s == 0.0) continue;
        const std::complex<double> k(e.stuck, e.loss + w * e.dashpot);
        rc += (k * s) * e.b.template cast<std::complex<double>>();
      }
    }
    return rc;
  }

  double length_scale(bool base_moves) const {
    if (base_moves)
      return base_input == BaseInput::Displacement ? std::abs(base_amplitude) : std::abs(base_amplitude) / (w0 * w0);
    VecN tf = t.cwiseProduct(load);
    const double l = tf.template lpNorm<Eigen::Infinity>() / k0;
    return l > 0.0 ? l : 1.0;
  }

  bool eval(double w, double level, const double* q, bool with_jacobian) {
    r_act.setZero();
    if (with_jacobian) jac.setZero();
    const double yw = offsets ? level * base_y(w) : 0.0, dyw = offsets ? level * base_dy(w) : 0.0;
    if (offsets) drdl.setZero();
    Eigen::VectorXd drdw_base;
    if (offsets && with_jacobian) drdw_base.setZero(n_q);
    // Mount axes: d_e = B_e q - s_e, force harmonics by AFT, B_e^T F_e into the rows.
    for (std::size_t a = 0; a < axes.size(); ++a) {
      Axis& e = axes[a];
      std::fill(d_full.begin(), d_full.end(), 0.0);
      bool moves = false;
      for (int k = 0; k < nc; ++k) {
        const double bk = e.b[k];
        if (bk == 0.0) continue;
        for (int i = 0; i < nf; ++i) d_full[static_cast<std::size_t>(i)] += bk * q[k * nf + i];
        moves = true;
      }
      if (!moves) continue;  // an axis that no coordinate deflects (B_e = 0) carries no force
      const double s_e = offsets ? yw * share[a] : 0.0;
      if (s_e != 0.0) d_full[1] -= s_e;
      fft.to_time(d_full.data(), u.data());
      if (!e.law->evaluate(u.data(), f.data(), with_jacobian ? &proj.q_mat : nullptr,
                           with_jacobian ? &proj.g_mat : nullptr))
        return false;
      fft.to_coefficients(f.data(), f_hat.data());
      f_hat[0] -= e.f_s;
      // Structural loss j k''_e D_h: k'' b_h on the cos row, -k'' a_h on the sin row (h >= 1).
      if (e.loss != 0.0) {
        for (int hh = 1; hh <= h; ++hh) {
          const auto ia = static_cast<std::size_t>(2 * hh - 1), ib = ia + 1;
          f_hat[ia] += e.loss * d_full[ib];
          f_hat[ib] -= e.loss * d_full[ia];
        }
      }
      // The dashpot's base share: c_e B_e^T (-s_e') on the b_1 row, s_e' = -w S_e sin wt.
      if (s_e != 0.0 && e.dashpot != 0.0) f_hat[2] += w * e.dashpot * s_e;
      for (int k = 0; k < nc; ++k) {
        const double bk = e.b[k];
        if (bk == 0.0) continue;
        for (int i = 0; i < nf; ++i) r_act[k * nf + i] += bk * f_hat[static_cast<std::size_t>(i)];
      }
      if (offsets && share[a] != 0.0) {
        // d/dlevel and d/dw through s_e: the deflection's a_1 moves by -dS_e, the dashpot term
        // w c_e S_e by its derivative.
        const double sl = share[a] * (offsets ? base_y(w) : 0.0), sw = share[a] * dyw;
        for (int k = 0; k < nc; ++k) {
          const double bk = e.b[k];
          if (bk == 0.0) continue;
          drdl[k * nf + 2] += bk * w * e.dashpot * sl;
          if (with_jacobian) drdw_base[k * nf + 2] += bk * e.dashpot * (s_e + w * sw);
        }
      }
      if (!with_jacobian) continue;
      proj.jacobian(*e.law, 1.0, jac_e);
      for (int k = 0; k < nc; ++k) {
        const double bk = e.b[k];
        if (bk == 0.0) continue;
        for (int l = 0; l < nc; ++l) {
          const double bl = e.b[l];
          if (bl == 0.0) continue;
          jac.block(k * nf, l * nf, nf, nf) += (bk * bl) * jac_e;
        }
      }
      if (offsets && share[a] != 0.0) {
        const double sl = share[a] * base_y(w), sw = share[a] * dyw;
        for (int k = 0; k < nc; ++k) {
          const double bk = e.b[k];
          if (bk == 0.0) continue;
          for (int i = 0; i < nf; ++i) {
            // column a_1 of dF_e/dd_e, the structural loss's -k'' on the b_1 row included
            const double col = jac_e(i, 1) - (i == 2 ? e.loss : 0.0);
            drdl[k * nf + i] -= bk * col * sl;
            drdw_base[k * nf + i] -= bk * col * sw;
          }
        }
      }
    }
    if (with_jacobian) {
      // The structural loss's part of dF_e/dd_e (linear, so summed over the axes as one matrix).
      for (int k = 0; k < nc; ++k)
        for (int l = 0; l < nc; ++l) {
          const double v = loss(k, l);
          if (v == 0.0) continue;
          for (int hh = 1; hh <= h; ++hh) {
            jac(k * nf + 2 * hh - 1, l * nf + 2 * hh) += v;
            jac(k * nf + 2 * hh, l * nf + 2 * hh - 1) -= v;
          }
        }
    }
    // Linear part: -(h w)^2 M on each harmonic, h w C between a_h and b_h; the forcing on a_1.
    VecN big_r(nc), d_big_r(nc);
    forcing(w, level, big_r, d_big_r);
    for (int k = 0; k < nc; ++k) {
      r_act[k * nf] += 0.0;
      drdw[k * nf] = 0.0;
      for (int hh = 1; hh <= h; ++hh) {
        const int ia = k * nf + 2 * hh - 1, ib = ia + 1;
        const double hw = hh * w;
        double ra = 0.0, rb = 0.0, da = 0.0, db = 0.0;
        for (int l = 0; l < nc; ++l) {
          const double a = q[l * nf + 2 * hh - 1], b = q[l * nf + 2 * hh];
          const double mk = mass(k, l), ck = damping(k, l);
          ra += -hw * hw * mk * a + hw * ck * b;
          rb += -hw * hw * mk * b - hw * ck * a;
          da += -2.0 * hh * hh * w * mk * a + hh * ck * b;
          db += -2.0 * hh * hh * w * mk * b - hh * ck * a;
          if (with_jacobian) {
            const int la = l * nf + 2 * hh - 1, lb = la + 1;
            jac(ia, la) += -hw * hw * mk;
            jac(ib, lb) += -hw * hw * mk;
            jac(ia, lb) += hw * ck;
            jac(ib, la) -= hw * ck;
          }
        }
        if (hh == 1) {
          ra -= big_r[k];
          da -= d_big_r[k];
        }
        r_act[ia] += ra;
        r_act[ib] += rb;
        drdw[ia] = da;
        drdw[ib] = db;
      }
    }
    if (has_stiffness) {
      // K Q_0 and K (1 + j eta) Q_h: K a + eta K b on the cos row, K b - eta K a on the sin row.
      for (int k = 0; k < nc; ++k)
        for (int l = 0; l < nc; ++l) {
          const double kk = stiffness(k, l);
          if (kk == 0.0) continue;
          const double ek = eta * kk;
          r_act[k * nf] += kk * q[l * nf];
          if (with_jacobian) jac(k * nf, l * nf) += kk;
          for (int hh = 1; hh <= h; ++hh) {
            const int ia = k * nf + 2 * hh - 1, ib = ia + 1, la = l * nf + 2 * hh - 1, lb = la + 1;
            r_act[ia] += kk * q[la] + ek * q[lb];
            r_act[ib] += kk * q[lb] - ek * q[la];
            if (with_jacobian) {
              jac(ia, la) += kk;
              jac(ib, lb) += kk;
              jac(ia, lb) += ek;
              jac(ib, la) -= ek;
            }
          }
        }
    }
    if (offsets) {
      // -F on the a_1 rows per unit level (the loads of the level mode).
      for (int k = 0; k < nc; ++k) drdl[k * nf + 1] -= load[k];
      if (with_jacobian) drdw += drdw_base;
    }
    return r_act.allFinite() && (!with_jacobian || jac.allFinite());
  }

  double omega_at(double p) const noexcept { return param == Parameter::Frequency ? p * w0 : omega; }
  double level_at(double p) const noexcept { return param == Parameter::Level ? p : 1.0; }

  // The Problem interface of arclength.hpp.
  bool eval_scaled(const Eigen::Ref<const Eigen::VectorXd>& x, double p, Eigen::VectorXd& r, Eigen::MatrixXd* j,
                   Eigen::VectorXd* rp) {
    const double w = omega_at(p), level = level_at(p);
    for (int k = 0; k < nc; ++k) q_work.segment(k * nf, nf) = x.segment(k * nf, nf) * (t[k] * length);
    if (!eval(w, level, q_work.data(), j != nullptr || rp != nullptr)) return false;
    const double sc = 1.0 / (k0 * length);
    r.resize(n_q);
    for (int k = 0; k < nc; ++k) r.segment(k * nf, nf) = r_act.segment(k * nf, nf) * (t[k] * sc);
    if (j) {
      j->resize(n_q, n_q);
      for (int k = 0; k < nc; ++k)
        for (int l = 0; l < nc; ++l)
          j->block(k * nf, l * nf, nf, nf) = jac.block(k * nf, l * nf, nf, nf) * (t[k] * t[l] / k0);
    }
    if (rp) {
      rp->resize(n_q);
      if (param == Parameter::Frequency) {
        for (int k = 0; k < nc; ++k) rp->segment(k * nf, nf) = drdw.segment(k * nf, nf) * (t[k] * w0 * sc);
      } else if (offsets) {
        for (int k = 0; k < nc; ++k) rp->segment(k * nf, nf) = drdl.segment(k * nf, nf) * (t[k] * sc);
      } else {
        // r holds -level R(w) on the a_1 rows.
        VecN big_r(nc), d_big_r(nc);
        forcing(w, 1.0, big_r, d_big_r);
        rp->setZero();
        for (int k = 0; k < nc; ++k) (*rp)[k * nf + 1] = -big_r[k] * t[k] * sc;
      }
    }
    return true;
  }

  double relative_residual(const Eigen::VectorXd& r, double p) const {
    const double rn = forcing_norm(omega_at(p), level_at(p));
    return r.template lpNorm<Eigen::Infinity>() * k0 * length / rn;
  }

  PointStatus newton(Eigen::VectorXd& x, double p, double& res, int& it) {
    // The single-axis solver's damped Newton (solver.cpp): backtracking on the 2-norm of the scaled
    // residual, convergence on its max-norm relative to the forcing.
    Eigen::VectorXd &r = nw_r, &r_try = nw_r_try, &dx = nw_dx, &x_try = nw_x_try;
    Eigen::MatrixXd& j = nw_j;
    it = 0;
    res = std::numeric_limits<double>::infinity();
    if (!eval_scaled(x, p, r, &j, nullptr)) return PointStatus::PeriodicStateFailed;
    res = relative_residual(r, p);
    double norm2 = r.squaredNorm();
    while (true) {
      if (res <= options.residual_tolerance) return PointStatus::Converged;
      if (it >= options.max_iterations) return PointStatus::NotConverged;
      ++it;
      nw_lu.compute(j);
      if (!detail::factor_is_regular(nw_lu)) return PointStatus::SingularJacobian;
      dx = nw_lu.solve(r);
      dx = -dx;
      double lambda = 1.0;
      bool accepted = false;
      for (int ls = 0; ls < 12; ++ls, lambda *= 0.5) {
        x_try = x + lambda * dx;
        if (!eval_scaled(x_try, p, r_try, &j, nullptr)) continue;
        const double n2 = r_try.squaredNorm();
        if (n2 < norm2) {
          x = x_try;
          r = r_try;
          norm2 = n2;
          res = relative_residual(r_try, p);
          accepted = true;
          break;
        }
      }
      if (!accepted) return PointStatus::NotConverged;
    }
  }

  P make_point(const Eigen::Ref<const Eigen::VectorXd>& x, double p, double residual, int iterations,
               PointStatus status) const {
    P pt;
    pt.frequency_hz = omega_at(p) / (2.0 * kMountedPi);
    pt.harmonics = h;
    pt.coefficients.resize(static_cast<std::size_t>(n_q));
    for (int k = 0; k < nc; ++k)
      for (int i = 0; i < nf; ++i)
        pt.coefficients[static_cast<std::size_t>(k * nf + i)] = x[k * nf + i] * t[k] * length;
    pt.residual = residual;
    pt.iterations = iterations;
    pt.status = status;
    return pt;
  }

  /// The scaled unknowns of dimensional coefficients.
  Eigen::VectorXd scaled(const std::vector<double>& c) const {
    Eigen::VectorXd x(n_q);
    for (int k = 0; k < nc; ++k)
      for (int i = 0; i < nf; ++i) x[k * nf + i] = c[static_cast<std::size_t>(k * nf + i)] / (t[k] * length);
    return x;
  }

  /// The Floquet verdict; false when some axis's law has no tangent march or the eigenvalues
  /// failed (the point is then left Unknown).
  bool floquet(P& pt, int start_sample = -1) {
    const double w = 2.0 * kMountedPi * pt.frequency_hz;
    const double lv = point_level();
    // The laws' periodic states at the point (the smooth laws keep their march for the tangent; the
    // Masing family rebuilds its own from the samples).
    bool needs = false;
    for (const Axis& e : axes) needs = needs || e.law->tangent_needs_evaluate();
    if (needs && !eval(w, lv, pt.coefficients.data(), false)) return false;
    // Each axis's deflection samples; the march starts at the maximum of the axis that moves most
    // (its slipping elements are all clamped there: no memory states for it).
    axis_u.resize(axes.size());
    std::vector<char> moves(axes.size(), 0);
    int start = 0;
    double widest = -1.0;
    const double yw = offsets ? lv * base_y(w) : 0.0;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const Axis& e = axes[a];
      std::fill(d_full.begin(), d_full.end(), 0.0);
      for (int k = 0; k < nc; ++k) {
        if (e.b[k] == 0.0) continue;
        moves[a] = 1;
        for (int i = 0; i < nf; ++i)
          d_full[static_cast<std::size_t>(i)] += e.b[k] * pt.coefficients[static_cast<std::size_t>(k * nf + i)];
      }
      if (!moves[a]) continue;
      if (offsets) d_full[1] -= yw * share[a];
      axis_u[a].resize(static_cast<std::size_t>(n));
      fft.to_time(d_full.data(), axis_u[a].data());
      const auto [lo, hi] = std::minmax_element(axis_u[a].begin(), axis_u[a].end());
      if (*hi - *lo > widest) {
        widest = *hi - *lo;
        start = static_cast<int>(hi - axis_u[a].begin());
      }
    }
    if (start_sample >= 0) start = start_sample % n;
    // State: (dq, dq', the axes' internal perturbation states); one column per state.
    std::vector<Eigen::Index> offset(axes.size(), 0);
    Eigen::Index d = 2 * nc;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      if (!moves[a]) continue;
      const int m = axes[a].law->tangent_states(axis_u[a].data(), start);
      if (m < 0) return false;
      offset[a] = d;
      d += m;
    }
    for (std::size_t a = 0; a < axes.size(); ++a)
      if (moves[a]) axes[a].law->tangent_begin(d, offset[a]);
    // Newmark (average acceleration) on the sample grid, as the single-axis map: with kt_e and rho_e
    // of each axis over a step, (c1 M + c3 C + K + sum kt_e B_e B_e^T) dq_new = M (c1 dq + c2 dq' +
    // dq'') + C (c3 dq + dq') - sum B_e rho_e; C with the structural losses as the dashpot k''_e / w
    // (and eta K / w).
    const double dt = 2.0 * kMountedPi / (w * n);
    const double c1 = 4.0 / (dt * dt), c2 = 4.0 / dt, c3 = 2.0 / dt;
    const MatN c_eff = damping + loss_all / w;
    // The moving axes as the columns of B (n x n_e) and their nonzeros (B_e is sparse on a carrier).
    std::vector<std::size_t> live;
    for (std::size_t a = 0; a < axes.size(); ++a)
      if (moves[a]) live.push_back(a);
    const auto ne = static_cast<Eigen::Index>(live.size());
    Eigen::Matrix<double, N, Eigen::Dynamic> bm(nc, ne);
    std::vector<std::vector<std::pair<int, double>>> nz(live.size());
    std::vector<char> sparse(live.size(), 0);
    for (Eigen::Index e = 0; e < ne; ++e) {
      const Axis& ax = axes[live[static_cast<std::size_t>(e)]];
      bm.col(e) = ax.b;
      for (int k = 0; k < nc; ++k)
        if (ax.b[k] != 0.0) nz[static_cast<std::size_t>(e)].emplace_back(k, ax.b[k]);
      sparse[static_cast<std::size_t>(e)] = ax.law->tangent_sparse() ? 1 : 0;
    }
    using Block = Eigen::Matrix<double, N, Eigen::Dynamic>;
    Block dq = Block::Zero(nc, d), dv = Block::Zero(nc, d), acc(nc, d), acc_new(nc, d), rhs(nc, d), dq_new(nc, d),
          x(nc, d), y(nc, d), force = Block::Zero(nc, d);
    detail::RowMat dd(ne, d), rho(ne, d);
    Eigen::RowVectorXd row_dd(d), row_rho(d), delta(d);
    Eigen::VectorXd kt(ne);
    dq.leftCols(nc).setIdentity();
    dv.middleCols(nc, nc).setIdentity();
    dd.noalias() = bm.transpose() * dq;
    for (Eigen::Index e = 0; e < ne; ++e) {
      kt[e] = axes[live[static_cast<std::size_t>(e)]].law->tangent_start(dd.row(e), rho.row(e));
      rho.row(e) += kt[e] * dd.row(e);  // the whole df_e at the start
    }
    rhs.noalias() = -c_eff * dv;
    rhs.noalias() -= bm * rho;
    if (has_stiffness) rhs.noalias() -= stiffness * dq;
    acc.noalias() = mass_inv * rhs;
    // The march keeps force = B rho and updates it by the axes whose rho changed (a Jenkins axis's
    // only where an element sticks or slips); the sparse laws get dd only where they ask for it, and
    // the step matrix is factorised again only when some kt changed.
    rho.setZero();
    const auto axis_dd = [&](std::size_t e, const Block& q, Eigen::RowVectorXd& out) {
      out.setZero();
      for (const auto& [k, bk] : nz[e]) out.noalias() += bk * q.row(k);
    };
    const auto add_force = [&](std::size_t e) {
      delta = row_rho - rho.row(static_cast<Eigen::Index>(e));
      for (const auto& [k, bk] : nz[e]) force.row(k).noalias() += bk * delta;
      rho.row(static_cast<Eigen::Index>(e)) = row_rho;
    };
    MatN k_base(nc, nc), k_t(nc, nc), k_inv(nc, nc);
    k_base.noalias() = c1 * mass + c3 * c_eff;
    if (has_stiffness) k_base += stiffness;
    Block bk(nc, ne);  // B diag(kt)
    for (int s = 0; s < n; ++s) {
      bool k_changed = s == 0;
      for (Eigen::Index e = 0; e < ne; ++e) {
        const auto se = static_cast<std::size_t>(e);
        detail::AftLaw& law = *axes[live[se]].law;
        double kte = 0.0;
        if (sparse[se]) {
          const int flags = law.tangent_events(s);
          if (flags & kTangentNeedsDd) {
            axis_dd(se, dq, row_dd);
            law.tangent_anchor(s, row_dd);
          }
          if (flags & kTangentRhoChanged) {
            law.tangent_rho(row_rho);
            add_force(se);
          }
          kte = law.tangent_kt(s);
        } else {
          kte = law.tangent_predict(s, dd.row(e), row_rho);
          add_force(se);
        }
        if (kte != kt[e]) {
          kt[e] = kte;
          k_changed = true;
        }
      }
      if (k_changed) {
        // The step matrix's inverse: 6 x 6 products with the 65 columns are cheaper than the
        // triangular solves.
        for (Eigen::Index e = 0; e < ne; ++e) bk.col(e) = kt[e] * bm.col(e);
        k_t = k_base;
        k_t.noalias() += bk.lazyProduct(bm.transpose());
        k_inv = k_t.partialPivLu().inverse();
      }
      x.noalias() = c1 * dq + c2 * dv + acc;
      y.noalias() = c3 * dq + dv;
      rhs.noalias() = mass.lazyProduct(x);
      rhs.noalias() += c_eff.lazyProduct(y);
      rhs -= force;
      dq_new.noalias() = k_inv.lazyProduct(rhs);
      acc_new.noalias() = c1 * (dq_new - dq) - c2 * dv - acc;  // the new acceleration
      dv.noalias() += (0.5 * dt) * (acc + acc_new);
      acc.swap(acc_new);
      dq.swap(dq_new);
      for (Eigen::Index e = 0; e < ne; ++e) {
        const auto se = static_cast<std::size_t>(e);
        if (sparse[se]) continue;
        axis_dd(se, dq, row_dd);
        axes[live[se]].law->tangent_advance(s, dd.row(e), row_dd);
        dd.row(e) = row_dd;
      }
    }
    for (Eigen::Index e = 0; e < ne; ++e) {
      const auto se = static_cast<std::size_t>(e);
      if (!sparse[se]) continue;
      axis_dd(se, dq, row_dd);
      axes[live[se]].law->tangent_close(row_dd);
    }
    Eigen::MatrixXd mono(d, d);
    mono.topRows(nc) = dq;
    mono.middleRows(nc, nc) = dv;
    for (std::size_t a = 0; a < axes.size(); ++a)
      if (moves[a]) axes[a].law->tangent_end(mono, offset[a]);
    if (!mono.allFinite()) return false;
    balance(mono);
    multipliers.clear();
    Eigen::EigenSolver<Eigen::MatrixXd> es(mono, false);
    if (es.info() == Eigen::Success) {
      multipliers.assign(es.eigenvalues().data(), es.eigenvalues().data() + d);
    } else {
      // As the single-axis solver: the complex Schur form when the real QR iteration stalls on
      // clusters of neutral multipliers.
      Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(mono.cast<std::complex<double>>(), false);
      if (ces.info() != Eigen::Success) return false;
      multipliers.assign(ces.eigenvalues().data(), ces.eigenvalues().data() + d);
    }
    double mu = 0.0;
    for (const std::complex<double>& z : multipliers) mu = std::max(mu, std::abs(z));
    pt.max_exponent_real = std::log(std::max(mu, 1e-300)) * w / (2.0 * kMountedPi);
    pt.stability = mu <= 1.0 + detail::kFloquetTol ? Stability::Stable : Stability::Unstable;
    return true;
  }

  void hill(P& pt) {
    pt.stability = Stability::Unknown;
    pt.max_exponent_real = 0.0;
    if (!pt.converged()) return;
    // Hill's ansatz e^{lambda t} gets the reversal-dependent force of a law with memory wrong (the
    // single-axis solver's finding, solver.hpp; here: +36 to +73 1/s on slipping points of four
    // thesis-bilinear mounts that the single-axis Floquet map finds stable): the Floquet map there.
    if (memory) {
      if (!floquet(pt)) {
        pt.stability = Stability::Unknown;
        pt.max_exponent_real = 0.0;
      }
      return;
    }
    const double w = 2.0 * kMountedPi * pt.frequency_hz;
    if (!eval(w, point_level(), pt.coefficients.data(), true)) return;
    // First-order form of lambda^2 M_H p + lambda (2 M_H D + C_H) p + J p = 0 in (p, lambda p):
    // [0 I; -M_H^-1 J, -(2 D + M_H^-1 C_H)], M_H, C_H the matrices acting on every harmonic (C_H with
    // the structural losses as the dashpot k''_e / (h w) of harmonic h, as the single-axis solver,
    // and eta K / (h w)), D the harmonic derivative: (a cos + b sin)' = h w b cos - h w a sin.
    const int nn = n_q;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * nn, 2 * nn);
    a.topRightCorner(nn, nn).setIdentity();
    for (int k = 0; k < nc; ++k)
      for (int l = 0; l < nc; ++l) {
        const double mi = mass_inv(k, l);
        if (mi == 0.0) continue;
        a.block(nn + k * nf, 0, nf, nn) -= mi * jac.block(l * nf, 0, nf, nn);
      }
    const MatN mc = mass_inv * damping, ml = mass_inv * loss_all;
    for (int k = 0; k < nc; ++k) {
      for (int hh = 1; hh <= h; ++hh) {
        const int ia = k * nf + 2 * hh - 1, ib = ia + 1;
        a(nn + ia, nn + ib) -= 2.0 * hh * w;
        a(nn + ib, nn + ia) += 2.0 * hh * w;
      }
      for (int l = 0; l < nc; ++l) {
        const double c = mc(k, l), s = ml(k, l);
        if (c == 0.0 && s == 0.0) continue;
        for (int i = 0; i < nf; ++i) {
          const int hh = harmonic_of[static_cast<std::size_t>(i)];
          a(nn + k * nf + i, nn + l * nf + i) -= c + (hh > 0 ? s / (hh * w) : 0.0);
        }
      }
    }
    Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
    if (es.info() != Eigen::Success) return;
    std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + 2 * nn);
    std::sort(ev.begin(), ev.end(), [](auto x, auto y) { return std::abs(x.imag()) < std::abs(y.imag()); });
    double mx = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < nn; ++k) mx = std::max(mx, ev[static_cast<std::size_t>(k)].real());
    pt.max_exponent_real = mx;
    pt.stability = mx <= kHillStableTol * w ? Stability::Stable : Stability::Unstable;
  }

  /// Scaled linear solution (stuck stiffness) at w, times `level`.
  Eigen::VectorXd linear_start(double w, double level) const {
    const Eigen::Matrix<std::complex<double>, N, 1> rc = linear_forcing(w, level);
    const Eigen::Matrix<std::complex<double>, N, N> dyn =
        (k_stuck - w * w * mass).template cast<std::complex<double>>() +
        std::complex<double>(0.0, 1.0) * (w * damping + loss_all).template cast<std::complex<double>>();
    const Eigen::Matrix<std::complex<double>, N, 1> z = dyn.partialPivLu().solve(rc);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n_q);
    for (int k = 0; k < nc; ++k) {
      x[k * nf + 1] = z[k].real() / (t[k] * length);
      x[k * nf + 2] = -z[k].imag() / (t[k] * length);
    }
    return x;
  }

  bool solve_by_level_continuation(double frequency_hz, P& out) {
    ContinuationOptions o;
    o.stability = false;
    o.locate_folds = false;
    o.max_points = 2000;
    param = Parameter::Level;
    omega = 2.0 * kMountedPi * frequency_hz;
    for (Axis& e : axes) e.law->reset();
    Eigen::VectorXd x = linear_start(omega, kLevelStart);
    double res = 0.0;
    int it = 0;
    const PointStatus st = newton(x, kLevelStart, res, it);
    bool ok = false;
    if (st == PointStatus::Converged) {
      struct LevelCurve {
        std::vector<P> points;
        struct FoldT {
          double frequency_hz = 0.0;
          std::size_t after_point = 0;
          bool located = false;
          P point;
        };
        std::vector<FoldT> folds;
        CurveStatus status = CurveStatus::InvalidArgument;
        int failed_correctors = 0;
      } c;
      detail::Tracer<MountedBalance> tr(*this, o);
      detail::trace_from(*this, tr, x, kLevelStart, 1.0, 1.0, o, make_point(x, kLevelStart, res, it, st), c,
                         [](auto&) {});
      if (c.status == CurveStatus::Completed && !c.points.empty()) {
        out = c.points.back();
        out.frequency_hz = frequency_hz;
        ok = true;
      }
    }
    param = Parameter::Frequency;
    return ok;
  }

  /// Newton at one frequency from `initial` (dimensional), else from the linear solution, else by
  /// continuation in the level (the owners' solve(); the problem is set).
  P solve(double frequency_hz, const std::vector<double>& initial, const std::function<P()>& cold) {
    P bad;
    bad.frequency_hz = frequency_hz;
    bad.harmonics = h;
    if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0)) return bad;
    param = Parameter::Frequency;
    const double w = 2.0 * kMountedPi * frequency_hz, p = w / w0;
    Eigen::VectorXd x;
    const bool warm = initial.size() == static_cast<std::size_t>(n_q);
    if (warm)
      x = scaled(initial);
    else
      x = linear_start(w, 1.0);
    double res = 0.0;
    int it = 0;
    PointStatus status = newton(x, p, res, it);
    if (status != PointStatus::Converged && warm && options.cold_fallback) {
      P c = cold();
      c.iterations += it;
      if (c.converged()) return c;
      param = Parameter::Frequency;
    }
    if (status != PointStatus::Converged && !warm) {
      P pt;
      if (solve_by_level_continuation(frequency_hz, pt)) return pt;
    }
    return make_point(x, p, res, it, status);
  }

  /// The curve from `first` (solved at f_from, the problem set) to f_to.
  template <class Curve>
  void continue_from(const P& first, double f_from_hz, double f_to_hz, const ContinuationOptions& options_c,
                     Curve& curve) {
    param = Parameter::Frequency;
    if (!first.converged()) {
      curve.points.push_back(first);
      curve.status = CurveStatus::StartFailed;
      return;
    }
    const double p_from = 2.0 * kMountedPi * f_from_hz / w0, p_to = 2.0 * kMountedPi * f_to_hz / w0;
    Eigen::VectorXd x = scaled(first.coefficients);
    double res = 0.0;
    int it = 0;
    const PointStatus st = newton(x, p_from, res, it);
    P start = make_point(x, p_from, res, it, st);
    if (st != PointStatus::Converged) {
      curve.points.push_back(start);
      curve.status = CurveStatus::StartFailed;
      return;
    }
    detail::Tracer<MountedBalance> tr(*this, options_c);
    detail::trace_from(*this, tr, x, p_from, p_to, p_to > p_from ? 1.0 : -1.0, options_c, std::move(start), curve,
                       [](auto& fold) { fold.frequency_hz = fold.point.frequency_hz; });
    if (options_c.stability)
      for (std::size_t i = 0; i + 1 < curve.points.size(); ++i)
        if (curve.points[i].stability != Stability::Unknown && curve.points[i + 1].stability != Stability::Unknown &&
            curve.points[i].stability != curve.points[i + 1].stability)
          curve.stability_changes.push_back(i);
  }
};

}  // namespace wri::hbm::detail
