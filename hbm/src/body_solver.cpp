// Harmonic balance of a rigid body on many three-axis isolators (wri/hbm/body.hpp documents the
// equations; docs/multibody.md "Harmonic balance on the rigid body").

#include "wri/hbm/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "aft.hpp"
#include "aft_projection.hpp"
#include "arclength.hpp"
#include "solver_impl.hpp"  // Parameter
#include "wri/hbm/fourier.hpp"

namespace wri::hbm {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Hill's exponents count as stable up to this fraction of w (as the single-axis solver).
constexpr double kHillStableTol = 1e-6;
/// solve()'s fallback starts the level continuation at this fraction of the level (linear regime).
constexpr double kLevelStart = 1e-4;

using Mat6d = Eigen::Matrix<double, 6, 6>;
using Vec6d = Eigen::Matrix<double, 6, 1>;

Mat6d to_eigen(const Mat6& a) {
  Mat6d m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return m;
}

/// N: the given count, else the largest default count of the axes' laws (solver.hpp, Options::samples).
int body_samples(const BodySystem& system, const Options& o) {
  if (o.samples > 0) return o.samples;
  int n = 0;
  for (const Mount& m : system.mounts)
    for (const IsolatorModelPtr& model : m.models)
      if (model) n = std::max(n, detail::default_aft_samples(o.harmonics, *model, o.generic_aft));
  return n;
}

/// Balances a square matrix in place by a diagonal similarity of powers of 2 (Parlett and
/// Reinsch): the states of the Floquet map mix metres, metres per second and newtons, and the
/// eigenvalues of the balanced matrix are as accurate as its now comparable entries allow.
void balance(Eigen::MatrixXd& a) {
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

}  // namespace

std::complex<double> BodyPoint::harmonic(const Vec6& row, int h) const {
  const int nf = 2 * harmonics + 1;
  if (h < 0 || h > harmonics) throw std::out_of_range(fmt::format("harmonic {} outside 0..{}", h, harmonics));
  double a = 0.0, b = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double rk = row[static_cast<std::size_t>(k)];
    if (h == 0) {
      a += rk * coefficients[static_cast<std::size_t>(k * nf)];
    } else {
      a += rk * coefficients[static_cast<std::size_t>(k * nf + 2 * h - 1)];
      b += rk * coefficients[static_cast<std::size_t>(k * nf + 2 * h)];
    }
  }
  return {a, -b};
}

std::vector<double> BodyPoint::series(const Vec6& row) const {
  const int nf = 2 * harmonics + 1;
  std::vector<double> s(static_cast<std::size_t>(nf), 0.0);
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < nf; ++i)
      s[static_cast<std::size_t>(i)] +=
          row[static_cast<std::size_t>(k)] * coefficients[static_cast<std::size_t>(k * nf + i)];
  return s;
}

// ---------------------------------------------------------------------------------------------
struct BodyHarmonicBalance::Impl {
  struct Axis {
    Vec6d b;                              // B_e
    std::unique_ptr<detail::AftLaw> law;  // the axis's AFT evaluator
    double f_s = 0.0;                     // static force at zero deflection
    double loss = 0.0;                    // k''_e
  };

  BodySystem system;
  Options options;
  int h = 1, n = 64, nf = 3, n_q = 18;
  std::vector<int> active, harmonic_of;  // of one DOF's coefficient vector (all of them)
  RealFourier fft;
  detail::AftProjection proj;
  std::vector<Axis> axes;
  Mat6d mass, mass_inv, damping, loss;  // M, M^-1, C, sum k''_e B_e^T B_e
  Mat6d k_stuck;
  Vec6d t;  // scale of each DOF: 1 (translation), 1 / rho (rotation)
  double k0 = 0.0, w0 = 0.0;
  bool memory = false;                            // some axis's law has hysteresis memory (Floquet rather than Hill)
  std::vector<std::complex<double>> multipliers;  // of the last floquet()

  // Work arrays (sized once).
  std::vector<double> d_full, u, f, f_hat;
  Eigen::MatrixXd jac_e, jac;
  Eigen::VectorXd r_act, drdw, q_work;
  Eigen::VectorXd nw_r, nw_r_try, nw_dx, nw_x_try;
  Eigen::MatrixXd nw_j;
  Eigen::PartialPivLU<Eigen::MatrixXd> nw_lu;

  // The problem of one call.
  BodyExcitation exc;
  Vec6d y_b = Vec6d::Zero(), load = Vec6d::Zero();  // cached for exc (Y_b at w_cached)
  Parameter param = Parameter::Frequency;
  double omega = 0.0;   // fixed omega in level mode
  double length = 1.0;  // L

  Impl(const BodySystem& s, Options o);

  /// R(w) = w^2 M Y_b + F (times the level factor) and dR/dw.
  void forcing(double w, double level, Vec6d& r, Vec6d& dr) const;
  double length_scale(const BodyExcitation& e) const;
  void set_problem(const BodyExcitation& e);
  bool eval(double w, double level, const double* q, bool with_jacobian);

  // The Problem interface of arclength.hpp.
  bool eval_scaled(const Eigen::Ref<const Eigen::VectorXd>& x, double p, Eigen::VectorXd& r, Eigen::MatrixXd* j,
                   Eigen::VectorXd* rp);
  double relative_residual(const Eigen::VectorXd& r, double p) const;
  double omega_at(double p) const noexcept { return param == Parameter::Frequency ? p * w0 : omega; }
  double level_at(double p) const noexcept { return param == Parameter::Level ? p : 1.0; }
  PointStatus newton(Eigen::VectorXd& x, double p, double& res, int& iterations);
  BodyPoint make_point(const Eigen::Ref<const Eigen::VectorXd>& x, double p, double residual, int iterations,
                       PointStatus status) const;
  void hill(BodyPoint& point);
  /// The Floquet verdict (BodyHarmonicBalance::stability); false when some axis's law has no
  /// tangent march or the eigenvalues failed (the point is then left Unknown).
  bool floquet(BodyPoint& point, int start = -1);
  std::vector<std::vector<double>> axis_u;  // floquet(): each axis's sampled deflection

  /// Scaled linear solution (stuck stiffness) at w, times `level`.
  Eigen::VectorXd linear_start(double w, double level) const;
  bool solve_by_level_continuation(double frequency_hz, BodyPoint& out);
};

BodyHarmonicBalance::Impl::Impl(const BodySystem& s, Options o)
    : system(s),
      options(o),
      h(o.harmonics),
      n(body_samples(s, o)),
      nf(2 * o.harmonics + 1),
      n_q(6 * nf),
      fft(o.harmonics, n) {
  if (options.odd_only)
    throw std::invalid_argument("odd_only is not available on the rigid body (its harmonics need not be odd)");
  for (int i = 0; i < nf; ++i) {
    active.push_back(i);
    harmonic_of.push_back((i + 1) / 2);
  }
  proj.setup(h, n, active, harmonic_of);
  for (std::size_t a = 0; a < system.mounts.size(); ++a) {
    const Mount& m = system.mounts[a];
    for (int ax = 0; ax < 3; ++ax) {
      Axis e;
      const Vec6 row = system.axis_row(a, ax);
      for (int k = 0; k < 6; ++k) e.b[k] = row[static_cast<std::size_t>(k)];
      const IsolatorModel& model = *m.models[static_cast<std::size_t>(ax)];
      e.law = detail::make_aft_law(model, 0.0, n, options.generic_aft);  // throws for tables
      memory = memory || e.law->has_memory();
      e.f_s = model.static_force(0.0);
      e.loss = m.structural_loss_N_per_m[static_cast<std::size_t>(ax)];
      axes.push_back(std::move(e));
    }
  }
  mass = to_eigen(system.mass_matrix());
  mass_inv = mass.inverse();
  damping = to_eigen(system.damping_matrix());
  loss.setZero();
  for (const Axis& e : axes) loss += e.loss * e.b * e.b.transpose();
  k_stuck = to_eigen(system.stiffness_matrix(system.axis_stiffness(StiffnessState::Stuck)));
  const double rho = system.radius_of_gyration();
  t << 1.0, 1.0, 1.0, 1.0 / rho, 1.0 / rho, 1.0 / rho;
  k0 = 0.0;
  for (int k = 0; k < 6; ++k) k0 += k_stuck(k, k) * t[k] * t[k] / 6.0;
  if (!(std::isfinite(k0) && k0 > 0.0))
    throw std::invalid_argument(fmt::format("the mean stuck stiffness of the body must be > 0, got {}", k0));
  w0 = std::sqrt(k0 / system.body.mass_kg);
  d_full.assign(static_cast<std::size_t>(nf), 0.0);
  f_hat.assign(static_cast<std::size_t>(nf), 0.0);
  u.assign(static_cast<std::size_t>(n), 0.0);
  f.assign(static_cast<std::size_t>(n), 0.0);
  jac_e.resize(nf, nf);
  jac.resize(n_q, n_q);
  for (Eigen::VectorXd* v : {&r_act, &drdw, &q_work, &nw_r, &nw_r_try, &nw_dx, &nw_x_try}) v->resize(n_q);
  nw_j.resize(n_q, n_q);
  nw_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n_q);
}

void BodyHarmonicBalance::Impl::set_problem(const BodyExcitation& e) {
  exc = e;
  const Vec6 lv = e.load_vector(system.body.cg_m);
  for (int k = 0; k < 6; ++k) load[k] = lv[static_cast<std::size_t>(k)];
  // The direction of the base motion (Y_b at w = 1 for a displacement; the acceleration's Y_b
  // scales as 1 / w^2 and is rebuilt in forcing()).
  y_b.setZero();
  if (e.has_base_motion()) {
    const Vec3 d = unit_direction(e.base_direction, "base_direction");
    for (int k = 0; k < 3; ++k) y_b[k] = d[static_cast<std::size_t>(k)];
  }
  length = length_scale(e);
}

void BodyHarmonicBalance::Impl::forcing(double w, double level, Vec6d& r, Vec6d& dr) const {
  // Displacement: R = w^2 M Y d + F, dR/dw = 2 w M Y d; acceleration: Y = -A / w^2, so
  // R = -M A d + F, constant.
  if (exc.base_input == BaseInput::Displacement) {
    r = (w * w * exc.base_amplitude) * (mass * y_b) + load;
    dr = (2.0 * w * exc.base_amplitude) * (mass * y_b);
  } else {
    r = -exc.base_amplitude * (mass * y_b) + load;
    dr.setZero();
  }
  r *= level;
  dr *= level;
}

double BodyHarmonicBalance::Impl::length_scale(const BodyExcitation& e) const {
  if (e.has_base_motion()) {
    return e.base_input == BaseInput::Displacement ? std::abs(e.base_amplitude)
                                                   : std::abs(e.base_amplitude) / (w0 * w0);
  }
  Vec6d tf = t.cwiseProduct(load);
  const double l = tf.lpNorm<Eigen::Infinity>() / k0;
  return l > 0.0 ? l : 1.0;
}

bool BodyHarmonicBalance::Impl::eval(double w, double level, const double* q, bool with_jacobian) {
  r_act.setZero();
  if (with_jacobian) jac.setZero();
  // Mount axes: d_e = B_e z, force harmonics by AFT, B_e^T F_e into the rows.
  for (Axis& e : axes) {
    std::fill(d_full.begin(), d_full.end(), 0.0);
    bool moves = false;
    for (int k = 0; k < 6; ++k) {
      const double bk = e.b[k];
      if (bk == 0.0) continue;
      for (int i = 0; i < nf; ++i) d_full[static_cast<std::size_t>(i)] += bk * q[k * nf + i];
      moves = true;
    }
    if (!moves) continue;  // an axis that no DOF deflects (B_e = 0) carries no force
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
    for (int k = 0; k < 6; ++k) {
      const double bk = e.b[k];
      if (bk == 0.0) continue;
      for (int i = 0; i < nf; ++i) r_act[k * nf + i] += bk * f_hat[static_cast<std::size_t>(i)];
    }
    if (!with_jacobian) continue;
    proj.jacobian(*e.law, 1.0, jac_e);
    for (int k = 0; k < 6; ++k) {
      const double bk = e.b[k];
      if (bk == 0.0) continue;
      for (int l = 0; l < 6; ++l) {
        const double bl = e.b[l];
        if (bl == 0.0) continue;
        jac.block(k * nf, l * nf, nf, nf) += (bk * bl) * jac_e;
      }
    }
  }
  if (with_jacobian) {
    // The structural loss's part of dF_e/dd_e (linear, so summed over the axes as one matrix).
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l) {
        const double v = loss(k, l);
        if (v == 0.0) continue;
        for (int hh = 1; hh <= h; ++hh) {
          jac(k * nf + 2 * hh - 1, l * nf + 2 * hh) += v;
          jac(k * nf + 2 * hh, l * nf + 2 * hh - 1) -= v;
        }
      }
  }
  // Linear part: -(h w)^2 M on each harmonic, h w C between a_h and b_h; the forcing on a_1.
  Vec6d big_r, d_big_r;
  forcing(w, level, big_r, d_big_r);
  for (int k = 0; k < 6; ++k) {
    r_act[k * nf] += 0.0;
    drdw[k * nf] = 0.0;
    for (int hh = 1; hh <= h; ++hh) {
      const int ia = k * nf + 2 * hh - 1, ib = ia + 1;
      const double hw = hh * w;
      double ra = 0.0, rb = 0.0, da = 0.0, db = 0.0;
      for (int l = 0; l < 6; ++l) {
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
  return r_act.allFinite() && (!with_jacobian || jac.allFinite());
}

bool BodyHarmonicBalance::Impl::eval_scaled(const Eigen::Ref<const Eigen::VectorXd>& x, double p, Eigen::VectorXd& r,
                                            Eigen::MatrixXd* j, Eigen::VectorXd* rp) {
  const double w = omega_at(p), level = level_at(p);
  for (int k = 0; k < 6; ++k) q_work.segment(k * nf, nf) = x.segment(k * nf, nf) * (t[k] * length);
  if (!eval(w, level, q_work.data(), j != nullptr || rp != nullptr)) return false;
  const double sc = 1.0 / (k0 * length);
  r.resize(n_q);
  for (int k = 0; k < 6; ++k) r.segment(k * nf, nf) = r_act.segment(k * nf, nf) * (t[k] * sc);
  if (j) {
    j->resize(n_q, n_q);
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l)
        j->block(k * nf, l * nf, nf, nf) = jac.block(k * nf, l * nf, nf, nf) * (t[k] * t[l] / k0);
  }
  if (rp) {
    rp->resize(n_q);
    if (param == Parameter::Frequency) {
      for (int k = 0; k < 6; ++k) rp->segment(k * nf, nf) = drdw.segment(k * nf, nf) * (t[k] * w0 * sc);
    } else {
      // r holds -level R(w) on the a_1 rows.
      Vec6d big_r, d_big_r;
      forcing(w, 1.0, big_r, d_big_r);
      rp->setZero();
      for (int k = 0; k < 6; ++k) (*rp)[k * nf + 1] = -big_r[k] * t[k] * sc;
    }
  }
  return true;
}

double BodyHarmonicBalance::Impl::relative_residual(const Eigen::VectorXd& r, double p) const {
  Vec6d big_r, d_big_r;
  forcing(omega_at(p), level_at(p), big_r, d_big_r);
  const double rn = t.cwiseProduct(big_r).lpNorm<Eigen::Infinity>();
  return r.lpNorm<Eigen::Infinity>() * k0 * length / rn;
}

PointStatus BodyHarmonicBalance::Impl::newton(Eigen::VectorXd& x, double p, double& res, int& it) {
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

BodyPoint BodyHarmonicBalance::Impl::make_point(const Eigen::Ref<const Eigen::VectorXd>& x, double p, double residual,
                                                int iterations, PointStatus status) const {
  BodyPoint pt;
  pt.frequency_hz = omega_at(p) / (2.0 * kPi);
  pt.harmonics = h;
  pt.coefficients.resize(static_cast<std::size_t>(n_q));
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < nf; ++i) pt.coefficients[static_cast<std::size_t>(k * nf + i)] = x[k * nf + i] * t[k] * length;
  pt.residual = residual;
  pt.iterations = iterations;
  pt.status = status;
  return pt;
}

bool BodyHarmonicBalance::Impl::floquet(BodyPoint& pt, int start_sample) {
  const double w = 2.0 * kPi * pt.frequency_hz;
  // The laws' periodic states at the point (the smooth laws keep their march for the tangent; the
  // Masing family rebuilds its own from the samples).
  bool needs = false;
  for (const Axis& e : axes) needs = needs || e.law->tangent_needs_evaluate();
  if (needs && !eval(w, 0.0, pt.coefficients.data(), false)) return false;
  // Each axis's deflection samples; the march starts at the maximum of the axis that moves most
  // (its slipping elements are all clamped there: no memory states for it).
  axis_u.resize(axes.size());
  std::vector<char> moves(axes.size(), 0);
  int start = 0;
  double widest = -1.0;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const Axis& e = axes[a];
    std::fill(d_full.begin(), d_full.end(), 0.0);
    for (int k = 0; k < 6; ++k) {
      if (e.b[k] == 0.0) continue;
      moves[a] = 1;
      for (int i = 0; i < nf; ++i)
        d_full[static_cast<std::size_t>(i)] += e.b[k] * pt.coefficients[static_cast<std::size_t>(k * nf + i)];
    }
    if (!moves[a]) continue;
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
  Eigen::Index d = 12;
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
  // of each axis over a step, (c1 M + c3 C + sum kt_e B_e B_e^T) dq_new = M (c1 dq + c2 dq' + dq'')
  // + C (c3 dq + dq') - sum B_e rho_e; C with the structural loss as the dashpot k''_e / w.
  const double dt = 2.0 * kPi / (w * n);
  const double c1 = 4.0 / (dt * dt), c2 = 4.0 / dt, c3 = 2.0 / dt;
  const Mat6d c_eff = damping + loss / w;
  // The moving axes as the columns of B (6 x n_e): their deflections B^T dq and forces B rho in one
  // product each per step.
  std::vector<std::size_t> live;
  for (std::size_t a = 0; a < axes.size(); ++a)
    if (moves[a]) live.push_back(a);
  const auto ne = static_cast<Eigen::Index>(live.size());
  Eigen::Matrix<double, 6, Eigen::Dynamic> bm(6, ne);
  for (Eigen::Index e = 0; e < ne; ++e) bm.col(e) = axes[live[static_cast<std::size_t>(e)]].b;
  Eigen::Matrix<double, 6, Eigen::Dynamic> dq = Eigen::MatrixXd::Zero(6, d), dv = Eigen::MatrixXd::Zero(6, d),
                                           acc(6, d), rhs(6, d), dq_new(6, d);
  detail::RowMat dd(ne, d), dd_new(ne, d), rho(ne, d);
  Eigen::VectorXd kt(ne);
  dq.leftCols(6).setIdentity();
  dv.middleCols(6, 6).setIdentity();
  dd.noalias() = bm.transpose() * dq;
  for (Eigen::Index e = 0; e < ne; ++e) {
    kt[e] = axes[live[static_cast<std::size_t>(e)]].law->tangent_start(dd.row(e), rho.row(e));
    rho.row(e) += kt[e] * dd.row(e);  // the whole df_e at the start
  }
  rhs.noalias() = -c_eff * dv;
  rhs.noalias() -= bm * rho;
  acc.noalias() = mass_inv * rhs;
  Mat6d k_t;
  Eigen::PartialPivLU<Mat6d> lu;
  for (int s = 0; s < n; ++s) {
    for (Eigen::Index e = 0; e < ne; ++e)
      kt[e] = axes[live[static_cast<std::size_t>(e)]].law->tangent_predict(s, dd.row(e), rho.row(e));
    k_t.noalias() = c1 * mass + c3 * c_eff;
    k_t.noalias() += bm * kt.asDiagonal() * bm.transpose();
    dq_new = c1 * dq + c2 * dv + acc;
    rhs.noalias() = mass * dq_new;
    dq_new = c3 * dq + dv;
    rhs.noalias() += c_eff * dq_new;
    rhs.noalias() -= bm * rho;
    lu.compute(k_t);
    dq_new.noalias() = lu.solve(rhs);
    rhs = c1 * (dq_new - dq) - c2 * dv - acc;  // the new acceleration
    dv += 0.5 * dt * (acc + rhs);
    acc = rhs;
    dq = dq_new;
    dd_new.noalias() = bm.transpose() * dq;
    for (Eigen::Index e = 0; e < ne; ++e)
      axes[live[static_cast<std::size_t>(e)]].law->tangent_advance(s, dd.row(e), dd_new.row(e));
    dd.swap(dd_new);
  }
  Eigen::MatrixXd mono(d, d);
  mono.topRows(6) = dq;
  mono.middleRows(6, 6) = dv;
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
  pt.max_exponent_real = std::log(std::max(mu, 1e-300)) * w / (2.0 * kPi);
  pt.stability = mu <= 1.0 + detail::kFloquetTol ? Stability::Stable : Stability::Unstable;
  return true;
}

void BodyHarmonicBalance::Impl::hill(BodyPoint& pt) {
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
  const double w = 2.0 * kPi * pt.frequency_hz;
  // The Jacobian does not depend on the forcing: evaluate at level 0.
  if (!eval(w, 0.0, pt.coefficients.data(), true)) return;
  // First-order form of lambda^2 M_H p + lambda (2 M_H D + C_H) p + J p = 0 in (p, lambda p):
  // [0 I; -M_H^-1 J, -(2 D + M_H^-1 C_H)], M_H, C_H the matrices acting on every harmonic (C_H with
  // the structural loss as the dashpot k''_e / (h w) of harmonic h, as the single-axis solver),
  // D the harmonic derivative: (a cos + b sin)' = h w b cos - h w a sin.
  const int nn = n_q;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * nn, 2 * nn);
  a.topRightCorner(nn, nn).setIdentity();
  for (int k = 0; k < 6; ++k)
    for (int l = 0; l < 6; ++l) {
      const double mi = mass_inv(k, l);
      if (mi == 0.0) continue;
      a.block(nn + k * nf, 0, nf, nn) -= mi * jac.block(l * nf, 0, nf, nn);
    }
  const Mat6d mc = mass_inv * damping, ml = mass_inv * loss;
  for (int k = 0; k < 6; ++k) {
    for (int hh = 1; hh <= h; ++hh) {
      const int ia = k * nf + 2 * hh - 1, ib = ia + 1;
      a(nn + ia, nn + ib) -= 2.0 * hh * w;
      a(nn + ib, nn + ia) += 2.0 * hh * w;
    }
    for (int l = 0; l < 6; ++l) {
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

Eigen::VectorXd BodyHarmonicBalance::Impl::linear_start(double w, double level) const {
  Vec6d big_r, d_big_r;
  forcing(w, level, big_r, d_big_r);
  const Eigen::Matrix<std::complex<double>, 6, 6> dyn =
      (k_stuck - w * w * mass).cast<std::complex<double>>() +
      std::complex<double>(0.0, 1.0) * (w * damping + loss).cast<std::complex<double>>();
  const Eigen::Matrix<std::complex<double>, 6, 1> z = dyn.partialPivLu().solve(big_r.cast<std::complex<double>>());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n_q);
  for (int k = 0; k < 6; ++k) {
    x[k * nf + 1] = z[k].real() / (t[k] * length);
    x[k * nf + 2] = -z[k].imag() / (t[k] * length);
  }
  return x;
}

bool BodyHarmonicBalance::Impl::solve_by_level_continuation(double frequency_hz, BodyPoint& out) {
  ContinuationOptions o;
  o.stability = false;
  o.locate_folds = false;
  o.max_points = 2000;
  param = Parameter::Level;
  omega = 2.0 * kPi * frequency_hz;
  for (Axis& e : axes) e.law->reset();
  Eigen::VectorXd x = linear_start(omega, kLevelStart);
  double res = 0.0;
  int it = 0;
  const PointStatus st = newton(x, kLevelStart, res, it);
  bool ok = false;
  if (st == PointStatus::Converged) {
    BodyCurve c;
    detail::Tracer<Impl> tr(*this, o);
    detail::trace_from(*this, tr, x, kLevelStart, 1.0, 1.0, o, make_point(x, kLevelStart, res, it, st), c,
                       [](BodyFold&) {});
    if (c.status == CurveStatus::Completed && !c.points.empty()) {
      out = c.points.back();
      out.frequency_hz = frequency_hz;
      ok = true;
    }
  }
  param = Parameter::Frequency;
  return ok;
}

// ---------------------------------------------------------------------------------------------
BodyHarmonicBalance::BodyHarmonicBalance(const BodySystem& system, Options options) {
  system.validate();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  m_impl = std::make_unique<Impl>(system, options);
}

BodyHarmonicBalance::~BodyHarmonicBalance() = default;
BodyHarmonicBalance::BodyHarmonicBalance(BodyHarmonicBalance&&) noexcept = default;
BodyHarmonicBalance& BodyHarmonicBalance::operator=(BodyHarmonicBalance&&) noexcept = default;

const BodySystem& BodyHarmonicBalance::system() const noexcept { return m_impl->system; }
const Options& BodyHarmonicBalance::options() const noexcept { return m_impl->options; }
int BodyHarmonicBalance::harmonics() const noexcept { return m_impl->h; }
int BodyHarmonicBalance::samples() const noexcept { return m_impl->n; }
int BodyHarmonicBalance::unknowns() const noexcept { return m_impl->n_q; }
double BodyHarmonicBalance::reference_stiffness() const noexcept { return m_impl->k0; }
double BodyHarmonicBalance::reference_omega() const noexcept { return m_impl->w0; }

BodyPoint BodyHarmonicBalance::solve(const BodyExcitation& excitation, double frequency_hz,
                                     const std::vector<double>& initial) {
  Impl& s = *m_impl;
  excitation.validate();
  BodyPoint bad;
  bad.frequency_hz = frequency_hz;
  bad.harmonics = s.h;
  if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0)) return bad;
  s.set_problem(excitation);
  s.param = Parameter::Frequency;
  const double w = 2.0 * kPi * frequency_hz, p = w / s.w0;
  Eigen::VectorXd x;
  const bool warm = initial.size() == static_cast<std::size_t>(s.n_q);
  if (warm) {
    x.resize(s.n_q);
    for (int k = 0; k < 6; ++k)
      for (int i = 0; i < s.nf; ++i)
        x[k * s.nf + i] = initial[static_cast<std::size_t>(k * s.nf + i)] / (s.t[k] * s.length);
  } else {
    x = s.linear_start(w, 1.0);
  }
  double res = 0.0;
  int it = 0;
  PointStatus status = s.newton(x, p, res, it);
  if (status != PointStatus::Converged && warm && s.options.cold_fallback) {
    BodyPoint cold = solve(excitation, frequency_hz);
    cold.iterations += it;
    if (cold.converged()) return cold;
    s.param = Parameter::Frequency;
  }
  if (status != PointStatus::Converged && !warm) {
    BodyPoint pt;
    if (s.solve_by_level_continuation(frequency_hz, pt)) return pt;
  }
  return s.make_point(x, p, res, it, status);
}

void BodyHarmonicBalance::stability(BodyPoint& point) { m_impl->hill(point); }

std::vector<std::complex<double>> BodyHarmonicBalance::floquet_multipliers(const BodyPoint& point, int start_sample) {
  Impl& s = *m_impl;
  if (!point.converged() || point.harmonics != s.h || point.coefficients.size() != static_cast<std::size_t>(s.n_q))
    return {};
  BodyPoint p = point;
  if (!s.floquet(p, start_sample)) return {};
  return s.multipliers;
}

bool BodyHarmonicBalance::residual(const BodyExcitation& excitation, double omega, const std::vector<double>& q,
                                   std::vector<double>& r, std::vector<double>* jacobian) {
  Impl& s = *m_impl;
  if (q.size() != static_cast<std::size_t>(s.n_q))
    throw std::invalid_argument(fmt::format("q must have unknowns() = {} values, got {}", s.n_q, q.size()));
  s.set_problem(excitation);
  if (!s.eval(omega, 1.0, q.data(), jacobian != nullptr)) return false;
  r.assign(s.r_act.data(), s.r_act.data() + s.n_q);
  if (jacobian) jacobian->assign(s.jac.data(), s.jac.data() + s.jac.size());
  return true;
}

BodyCurve continue_in_frequency(BodyHarmonicBalance& solver, const BodyExcitation& excitation, double f_from_hz,
                                double f_to_hz, const ContinuationOptions& options) {
  BodyCurve curve;
  if (!options.is_valid(nullptr) ||
      !(std::isfinite(f_from_hz) && f_from_hz > 0.0 && std::isfinite(f_to_hz) && f_to_hz > 0.0 && f_to_hz != f_from_hz))
    return curve;
  BodyHarmonicBalance::Impl& s = *solver.m_impl;
  for (auto& e : s.axes) e.law->reset();
  const BodyPoint first = solver.solve(excitation, f_from_hz);
  s.set_problem(excitation);
  s.param = Parameter::Frequency;
  if (!first.converged()) {
    curve.points.push_back(first);
    curve.status = CurveStatus::StartFailed;
    return curve;
  }
  const double p_from = 2.0 * kPi * f_from_hz / s.w0, p_to = 2.0 * kPi * f_to_hz / s.w0;
  Eigen::VectorXd x(s.n_q);
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < s.nf; ++i)
      x[k * s.nf + i] = first.coefficients[static_cast<std::size_t>(k * s.nf + i)] / (s.t[k] * s.length);
  double res = 0.0;
  int it = 0;
  const PointStatus st = s.newton(x, p_from, res, it);
  BodyPoint start = s.make_point(x, p_from, res, it, st);
  if (st != PointStatus::Converged) {
    curve.points.push_back(start);
    curve.status = CurveStatus::StartFailed;
    return curve;
  }
  detail::Tracer<BodyHarmonicBalance::Impl> tr(s, options);
  detail::trace_from(s, tr, x, p_from, p_to, p_to > p_from ? 1.0 : -1.0, options, std::move(start), curve,
                     [](BodyFold& fold) { fold.frequency_hz = fold.point.frequency_hz; });
  if (options.stability)
    for (std::size_t i = 0; i + 1 < curve.points.size(); ++i)
      if (curve.points[i].stability != Stability::Unknown && curve.points[i + 1].stability != Stability::Unknown &&
          curve.points[i].stability != curve.points[i + 1].stability)
        curve.stability_changes.push_back(i);
  return curve;
}

}  // namespace wri::hbm
