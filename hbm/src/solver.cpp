#include "wri/hbm/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "solver_impl.hpp"
#include "wri/core/masing.hpp"

namespace wri::hbm {
namespace {

constexpr double kPi = 3.14159265358979323846;
using detail::kFloquetTol;  // aft.hpp
/// Hill's method splits into the even and the odd harmonics when the Jacobian's entries between
/// them are at most this fraction of its largest (rounding of the vanishing harmonics).
constexpr double kHillDecoupled = 1e-13;
/// Least default N of the generic AFT path.
constexpr int kGenericMinSamples = 4096;

/// Jenkins elements make the discrete AFT map piecewise smooth with a kink wherever a slip onset
/// crosses a sample; at N = 256 those kinks showed as spurious fold pairs (26.3889 Hz on
/// thesis-bilinear at 0.035 mm, 1e-5 Hz apart) and isolated "unstable" points, gone at N = 1024.
int default_samples(int h, bool jenkins) {
  int n = jenkins ? 1024 : 256;
  while (n < 16 * (h + 1)) n *= 2;
  return n;
}

/// Degree d of the law when its force is a polynomial in u (a Masing model without Jenkins
/// elements: g1 u + g2 u^2 + g3 u^3), else 0. Its sampled force has harmonics up to d H, so AFT
/// with N > (d + 1) H samples aliases nothing onto the harmonics kept (residual and Jacobian exact).
int polynomial_degree(const IsolatorModel& model, bool generic) {
  if (detail::takes_generic_path(model, generic)) return 0;
  const auto* ms = dynamic_cast<const MasingModel*>(&model);
  if (!ms || !ms->elements().empty()) return 0;
  int d = 1;
  for (int i = 0; i < 3; ++i)
    if (ms->poly()[static_cast<std::size_t>(i)] != 0.0) d = i + 1;
  return d;
}

/// Least power of two N > (d + 1) H (at least 8): the exact AFT of a polynomial law of degree d.
int exact_polynomial_samples(int h, int degree) {
  int n = 8;
  while (n <= (degree + 1) * h) n *= 2;
  return n;
}

int default_samples(int h, const IsolatorModel& model, bool generic) {
  // The generic path does not know whether the law has corners, and free play has more of them than
  // Jenkins elements (contact, release, inner slip): backlash stalled at 6 of 12 cold points at
  // N = 1024 and solved all 12 at 4096 (docs/hbm.md).
  if (detail::takes_generic_path(model, generic)) {
    int n = kGenericMinSamples;
    while (n < 16 * (h + 1)) n *= 2;
    return n;
  }
  if (const int d = polynomial_degree(model, generic); d > 0) return exact_polynomial_samples(h, d);
  const auto* ms = dynamic_cast<const MasingModel*>(&model);
  return default_samples(h, ms && !ms->elements().empty());
}

/// Samples of the response's time series (the peak acceleration): the AFT count, except for a
/// polynomial law at its default (exact) count, which keeps the count of the smooth laws so that
/// the sampled peak does not depend on how few samples the force needs.
int output_samples(int h, int n, const Options& o, const IsolatorModel& model) {
  if (o.samples > 0 || polynomial_degree(model, o.generic_aft) == 0) return n;
  return std::max(n, default_samples(h, false));
}

}  // namespace

int detail::default_aft_samples(int h, const IsolatorModel& model, bool generic) {
  return default_samples(h, model, generic);
}

std::string_view to_string(PointStatus s) noexcept {
  switch (s) {
    case PointStatus::Converged: return "converged";
    case PointStatus::NotConverged: return "not_converged";
    case PointStatus::SingularJacobian: return "singular_jacobian";
    case PointStatus::PeriodicStateFailed: return "periodic_state_failed";
    case PointStatus::InvalidArgument: return "invalid_argument";
  }
  return "unknown";
}

std::string_view to_string(Stability s) noexcept {
  switch (s) {
    case Stability::Unknown: return "unknown";
    case Stability::Stable: return "stable";
    case Stability::Unstable: return "unstable";
  }
  return "unknown";
}

bool Options::is_valid(std::string* why) const {
  auto fail = [&](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (harmonics < 1 || harmonics > kMaxHarmonics)
    return fail(fmt::format("harmonics must be in [1, {}], got {}", kMaxHarmonics, harmonics));
  if (samples < 0 || (samples != 0 && samples <= 2 * harmonics))
    return fail(fmt::format("samples must be 0 (default) or exceed 2 * harmonics = {} (aliasing), got {}",
                            2 * harmonics, samples));
  if (samples > kMaxSamples) return fail(fmt::format("samples must be at most {}, got {}", kMaxSamples, samples));
  // The synthesis, analysis and (df/du) Q matrices are N x (2H + 1) each.
  const long n_eff = samples > 0 ? samples : default_samples(harmonics, true);
  if (n_eff * (2L * harmonics + 1) > kMaxSampleMatrix)
    return fail(fmt::format("samples x (2 harmonics + 1) = {} exceeds {} (the AFT work matrices)",
                            n_eff * (2L * harmonics + 1), kMaxSampleMatrix));
  if (!(residual_tolerance > 0.0 && residual_tolerance < 1.0))
    return fail(fmt::format("residual_tolerance must be in (0, 1), got {}", residual_tolerance));
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

double Point::first_harmonic_amplitude() const noexcept {
  return coefficients.size() >= 3 ? std::hypot(coefficients[1], coefficients[2]) : 0.0;
}

// ---------------------------------------------------------------------------------------------
HarmonicBalance::Impl::Impl(const System& s, Options o)
    : system(s),
      options(o),
      h(o.harmonics),
      n(o.samples > 0 ? o.samples : default_samples(o.harmonics, *s.isolator, o.generic_aft)),
      n_full(2 * o.harmonics + 1),
      fft(o.harmonics, n) {
  const IsolatorModel& model = *system.isolator;
  n_out = output_samples(h, n, o, model);
  if (n_out != n) fft_out = std::make_unique<RealFourier>(h, n_out);
  const HysteresisLaw* hl = model.hysteresis_law();
  law = detail::make_aft_law(model, system.preload_m, n, options.generic_aft);  // throws for tables
  iso = system.isolators;
  mass = system.mass_kg;
  damping = system.viscous_Ns_per_m;
  structural = system.structural_loss_N_per_m;
  u_s = system.preload_m;
  f_s = model.static_force(u_s);
  k0 = iso * hl->small_amplitude_stiffness(u_s);
  free_at_rest = !(k0 > 0.0);
  if (free_at_rest) {
    // No stiffness at small amplitude (free play open at the operating point): the scales come from
    // the first-harmonic storage stiffness at twice the model's characteristic displacement.
    const double z_ref = 2.0 * model.characteristic_displacement();
    if (std::isfinite(z_ref) && z_ref > 0.0)
      k0 = iso * model.complex_stiffness(z_ref, Definition::FirstHarmonic, u_s).k.storage;
  }
  if (!(std::isfinite(k0) && k0 > 0.0))
    throw std::invalid_argument(fmt::format("the small-amplitude stiffness n k(u_s) must be > 0, got {}", k0));
  w0 = std::sqrt(k0 / mass);
  if (options.odd_only) {
    if (!hl->is_odd_symmetric() || u_s != 0.0)
      throw std::invalid_argument(
          "odd_only needs an odd-symmetric law and zero preload (even harmonics do not vanish)");
    for (int hh = 1; hh <= h; hh += 2) {
      active.push_back(2 * hh - 1);
      active.push_back(2 * hh);
    }
  } else {
    for (int i = 0; i < n_full; ++i) active.push_back(i);
  }
  n_q = static_cast<int>(active.size());
  for (int i : active) harmonic_of.push_back((i + 1) / 2);
  proj.setup(h, n, active, harmonic_of);
  q_full.assign(static_cast<std::size_t>(n_full), 0.0);
  r_full.assign(static_cast<std::size_t>(n_full), 0.0);
  f_hat.assign(static_cast<std::size_t>(n_full), 0.0);
  u.assign(static_cast<std::size_t>(n), 0.0);
  f.assign(static_cast<std::size_t>(n), 0.0);
  t_work.assign(static_cast<std::size_t>(n_out), 0.0);
  jac.resize(n_q, n_q);
  q_work.resize(n_q);
  for (Eigen::VectorXd* v : {&nw_r, &nw_r_try, &nw_dx, &nw_x_try}) v->resize(n_q);
  nw_j.resize(n_q, n_q);
  nw_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n_q);
  r_act.resize(n_q);
  drdw.resize(n_q);
}

double HarmonicBalance::Impl::rhs(const Excitation& e, double w, double m) noexcept {
  switch (e.kind) {
    case ExcitationKind::BaseDisplacement: return m * w * w * e.level;
    case ExcitationKind::BaseAcceleration: return m * e.level;
    case ExcitationKind::Force: return e.level;
  }
  return 0.0;
}

double HarmonicBalance::Impl::rhs_domega(const Excitation& e, double w, double m) noexcept {
  return e.kind == ExcitationKind::BaseDisplacement ? 2.0 * m * w * e.level : 0.0;
}

double HarmonicBalance::Impl::length_scale(const Excitation& e) const noexcept {
  switch (e.kind) {
    case ExcitationKind::BaseDisplacement: return e.level;
    case ExcitationKind::BaseAcceleration: return e.level / (w0 * w0);
    case ExcitationKind::Force: return e.level / k0;
  }
  return 1.0;
}

bool HarmonicBalance::Impl::eval(const Excitation& e, double w, const double* q, bool with_jacobian) {
  std::fill(q_full.begin(), q_full.end(), 0.0);
  for (int k = 0; k < n_q; ++k) q_full[static_cast<std::size_t>(active[static_cast<std::size_t>(k)])] = q[k];
  fft.to_time(q_full.data(), u.data());
  for (double& v : u) v += u_s;
  if (!law->evaluate(u.data(), f.data(), with_jacobian ? &proj.q_mat : nullptr, with_jacobian ? &proj.g_mat : nullptr))
    return false;
  fft.to_coefficients(f.data(), f_hat.data());
  const double big_r = rhs(e, w, mass), dr = rhs_domega(e, w, mass);
  r_full[0] = iso * (f_hat[0] - f_s);
  for (int hh = 1; hh <= h; ++hh) {
    const std::size_t ia = static_cast<std::size_t>(2 * hh - 1), ib = ia + 1;
    // cd: the loss of harmonic h beyond the law, viscous c h w plus structural k''_s (h >= 1 only)
    const double a = q_full[ia], b = q_full[ib], kd = -mass * hh * hh * w * w, cd = damping * hh * w + structural;
    r_full[ia] = kd * a + cd * b + iso * f_hat[ia] - (hh == 1 ? big_r : 0.0);
    r_full[ib] = kd * b - cd * a + iso * f_hat[ib];
  }
  for (int k = 0; k < n_q; ++k) r_act[k] = r_full[static_cast<std::size_t>(active[static_cast<std::size_t>(k)])];
  if (!r_act.allFinite()) return false;
  if (!with_jacobian) return true;
  proj.jacobian(*law, iso, jac);
  for (int k = 0; k < n_q; ++k) {
    const int i = active[static_cast<std::size_t>(k)], hh = harmonic_of[static_cast<std::size_t>(k)];
    if (i == 0) {
      drdw[k] = 0.0;
      continue;
    }
    jac(k, k) += -mass * hh * hh * w * w;
    const double a = q_full[static_cast<std::size_t>(i % 2 == 1 ? i : i - 1)];
    const double b = q_full[static_cast<std::size_t>(i % 2 == 1 ? i + 1 : i)];
    if (i % 2 == 1) {  // a_h row; b_h is the next unknown
      jac(k, k + 1) += damping * hh * w + structural;
      drdw[k] = -2.0 * mass * hh * hh * w * a + damping * hh * b - (hh == 1 ? dr : 0.0);
    } else {
      jac(k, k - 1) -= damping * hh * w + structural;
      drdw[k] = -2.0 * mass * hh * hh * w * b - damping * hh * a;
    }
  }
  return jac.allFinite();
}

Excitation HarmonicBalance::Impl::excitation_at(double p) const noexcept {
  Excitation e = exc;
  if (param == Parameter::Level) e.level = p * level0;
  return e;
}

double HarmonicBalance::Impl::omega_at(double p) const noexcept {
  return param == Parameter::Frequency ? p * w0 : omega;
}

bool HarmonicBalance::Impl::eval_scaled(const Eigen::Ref<const Eigen::VectorXd>& x, double p, Eigen::VectorXd& r,
                                        Eigen::MatrixXd* j, Eigen::VectorXd* rp) {
  const Excitation e = excitation_at(p);
  const double w = omega_at(p);
  q_work = x * length;
  if (!eval(e, w, q_work.data(), j != nullptr || rp != nullptr)) return false;
  const double sc = 1.0 / (k0 * length);
  r = r_act * sc;
  if (j) *j = jac / k0;
  if (rp) {
    if (param == Parameter::Frequency) {
      *rp = drdw * (w0 * sc);
    } else {
      rp->setZero();
      // r contains -R(level) on the a_1 row; R is proportional to the level.
      for (int k = 0; k < n_q; ++k)
        if (active[static_cast<std::size_t>(k)] == 1) (*rp)[k] = -rhs(e, w, mass) / e.level * level0 * sc;
    }
  }
  return true;
}

double HarmonicBalance::Impl::relative_residual(const Eigen::VectorXd& r, double p) const noexcept {
  const Excitation e = excitation_at(p);
  const double big_r = rhs(e, omega_at(p), mass);
  return r.lpNorm<Eigen::Infinity>() * k0 * length / big_r;
}

Point HarmonicBalance::Impl::make_point(const Eigen::Ref<const Eigen::VectorXd>& x, double p, double residual,
                                        int iterations, PointStatus status) {
  Point pt;
  const Excitation e = excitation_at(p);
  const double w = omega_at(p);
  pt.frequency_hz = w / (2.0 * kPi);
  pt.excitation = e;
  pt.coefficients.assign(static_cast<std::size_t>(n_full), 0.0);
  for (int k = 0; k < n_q; ++k)
    pt.coefficients[static_cast<std::size_t>(active[static_cast<std::size_t>(k)])] = x[k] * length;
  pt.amplitudes.assign(static_cast<std::size_t>(h) + 1, 0.0);
  pt.amplitudes[0] = std::abs(pt.coefficients[0]);
  for (int hh = 1; hh <= h; ++hh)
    pt.amplitudes[static_cast<std::size_t>(hh)] = std::hypot(pt.coefficients[static_cast<std::size_t>(2 * hh - 1)],
                                                             pt.coefficients[static_cast<std::size_t>(2 * hh)]);
  const std::complex<double> z1(pt.coefficients[1], -pt.coefficients[2]);
  const double y = e.is_base() ? e.base_amplitude_m(w) : 0.0;
  pt.response = e.is_base() ? (z1 + y) / y : z1 / e.level;
  // Absolute acceleration x'' = z'' + y'' sampled over the period.
  std::fill(q_full.begin(), q_full.end(), 0.0);
  for (int hh = 1; hh <= h; ++hh) {
    const double s = -(hh * w) * (hh * w);
    q_full[static_cast<std::size_t>(2 * hh - 1)] = s * pt.coefficients[static_cast<std::size_t>(2 * hh - 1)];
    q_full[static_cast<std::size_t>(2 * hh)] = s * pt.coefficients[static_cast<std::size_t>(2 * hh)];
  }
  q_full[1] += -w * w * y;
  (fft_out ? *fft_out : fft).to_time(q_full.data(), t_work.data());
  // Largest |x''| over the samples, refined by the parabola through the largest and its two
  // neighbours (the series is smooth: error O((2 pi / N)^4) relative).
  std::size_t jm = 0;
  for (std::size_t j = 1; j < t_work.size(); ++j)
    if (std::abs(t_work[j]) > std::abs(t_work[jm])) jm = j;
  const std::size_t nn = t_work.size();
  const double sg = t_work[jm] < 0.0 ? -1.0 : 1.0;
  const double v0 = sg * t_work[(jm + nn - 1) % nn], v1 = sg * t_work[jm], v2 = sg * t_work[(jm + 1) % nn];
  const double curv = v0 - 2.0 * v1 + v2;
  double peak = v1;
  if (curv < 0.0) peak = v1 - (v2 - v0) * (v2 - v0) / (8.0 * curv);
  pt.peak_acceleration_ratio = e.is_base() ? peak / (w * w * y) : peak / e.level;
  pt.residual = residual;
  pt.iterations = iterations;
  pt.status = status;
  return pt;
}

void HarmonicBalance::Impl::hill(Point& pt) {
  pt.stability = Stability::Unknown;
  if (!pt.converged()) return;
  const double w = 2.0 * kPi * pt.frequency_hz;
  Eigen::VectorXd q(n_q);
  for (int k = 0; k < n_q; ++k) q[k] = pt.coefficients[static_cast<std::size_t>(active[static_cast<std::size_t>(k)])];
  if (!eval(pt.excitation, w, q.data(), true)) return;
  if (law->has_memory()) {
    // Floquet multipliers of the sampled perturbation map (aft.hpp), exponents ln|mu| / T.
    Eigen::MatrixXd mono;
    // A structural loss has no time-domain law: the perturbation map gets the dashpot with the
    // same loss at the fundamental, c + k''_s / w (docs/hbm.md "Structural loss").
    law->monodromy(u.data(), w, mass, damping + structural / w, iso, mono);
    double mu = 0.0;
    Eigen::EigenSolver<Eigen::MatrixXd> es(mono, false);
    if (es.info() == Eigen::Success) {
      for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) mu = std::max(mu, std::abs(es.eigenvalues()[k]));
    } else {
      // The real QR iteration can stall on clusters of neutral multipliers (many elements that
      // never slip, |mu| = 1); the complex Schur form is the fallback.
      Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(mono.cast<std::complex<double>>(), false);
      if (ces.info() != Eigen::Success) return;
      for (Eigen::Index k = 0; k < ces.eigenvalues().size(); ++k) mu = std::max(mu, std::abs(ces.eigenvalues()[k]));
    }
    pt.max_exponent_real = std::log(std::max(mu, 1e-300)) * w / (2.0 * kPi);
    pt.stability = mu <= 1.0 + kFloquetTol ? Stability::Stable : Stability::Unstable;
    return;
  }
  // lambda^2 m p + lambda (2 m D + c) p + J p = 0 as a first-order system of size 2 n_q. D and
  // the losses act within each harmonic; J couples harmonics h and k through the harmonics h +- k of
  // the tangent stiffness. When the even and the odd harmonics do not couple (an odd-symmetric law
  // at zero preload: the steady state and so the tangent have only odd resp. even harmonics, and J
  // holds rounding there), the problem is two of half the size, with the same eigenvalues to
  // rounding at a quarter of the cost.
  std::vector<int> even, odd;
  for (int k = 0; k < n_q; ++k) (harmonic_of[static_cast<std::size_t>(k)] % 2 == 0 ? even : odd).push_back(k);
  const double j_max = jac.cwiseAbs().maxCoeff();
  double cross = 0.0;
  for (int i : even)
    for (int k : odd) cross = std::max({cross, std::abs(jac(i, k)), std::abs(jac(k, i))});
  std::vector<std::vector<int>> blocks;
  if (!even.empty() && !odd.empty() && cross <= kHillDecoupled * j_max) {
    blocks = {even, odd};
  } else {
    blocks.emplace_back(n_q);
    for (int k = 0; k < n_q; ++k) blocks[0][static_cast<std::size_t>(k)] = k;
  }
  std::vector<std::complex<double>> ev;
  ev.reserve(static_cast<std::size_t>(2 * n_q));
  for (const std::vector<int>& idx : blocks) {
    const int nb = static_cast<int>(idx.size());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * nb, 2 * nb);
    a.topRightCorner(nb, nb).setIdentity();
    for (int r = 0; r < nb; ++r) {
      const int k = idx[static_cast<std::size_t>(r)];
      for (int c = 0; c < nb; ++c) a(nb + r, c) = -jac(k, idx[static_cast<std::size_t>(c)]) / mass;
      // D: (a cos + b sin)' = h w b cos - h w a sin; a_h and b_h are neighbours in one block
      const int i = active[static_cast<std::size_t>(k)], hh = harmonic_of[static_cast<std::size_t>(k)];
      if (i != 0) a(nb + r, nb + (i % 2 == 1 ? r + 1 : r - 1)) = -2.0 * (i % 2 == 1 ? hh * w : -hh * w);
      a(nb + r, nb + r) -= damping / mass;
      // A structural loss k''_s acts on harmonic h as the dashpot k''_s / (h w) (J already holds its
      // k''_s cross terms); the static term has none (docs/hbm.md "Structural loss").
      if (structural > 0.0 && hh > 0) a(nb + r, nb + r) -= structural / (hh * w) / mass;
    }
    Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
    if (es.info() != Eigen::Success) return;
    ev.insert(ev.end(), es.eigenvalues().data(), es.eigenvalues().data() + 2 * nb);
  }
  std::sort(ev.begin(), ev.end(), [](auto x, auto y) { return std::abs(x.imag()) < std::abs(y.imag()); });
  double mx = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_q; ++k) mx = std::max(mx, ev[static_cast<std::size_t>(k)].real());
  pt.max_exponent_real = mx;
  pt.stability = mx <= 1e-6 * w ? Stability::Stable : Stability::Unstable;
}

PointStatus HarmonicBalance::Impl::newton(Eigen::VectorXd& x, double p, double& res, int& it) {
  Eigen::VectorXd &r = nw_r, &r_try = nw_r_try, &dx = nw_dx, &x_try = nw_x_try;
  Eigen::MatrixXd& j = nw_j;
  Eigen::PartialPivLU<Eigen::MatrixXd>& lu = nw_lu;
  it = 0;
  res = std::numeric_limits<double>::infinity();
  if (!eval_scaled(x, p, r, &j, nullptr)) return PointStatus::PeriodicStateFailed;
  res = relative_residual(r, p);
  // The line search asks for a decrease of the 2-norm, for which the Newton direction is a
  // descent direction; the max-norm (the convergence test) need not decrease along it, and a
  // line search on it stalled across the steep rise of thesis-bilinear at 20.35 Hz.
  double norm2 = r.squaredNorm();
  while (true) {
    if (res <= options.residual_tolerance) return PointStatus::Converged;
    if (it >= options.max_iterations) return PointStatus::NotConverged;
    ++it;
    lu.compute(j);
    if (!detail::factor_is_regular(lu)) return PointStatus::SingularJacobian;
    dx = lu.solve(r);  // into dx directly (no temporary); the step is -dx
    dx = -dx;
    // Backtracking on the residual norm.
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

// ---------------------------------------------------------------------------------------------
HarmonicBalance::HarmonicBalance(const System& system, Options options) {
  system.validate();
  if (!system.isolator) throw std::invalid_argument("system has no isolator model");
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  m_impl = std::make_unique<Impl>(system, options);
}

HarmonicBalance::~HarmonicBalance() = default;
HarmonicBalance::HarmonicBalance(HarmonicBalance&&) noexcept = default;
HarmonicBalance& HarmonicBalance::operator=(HarmonicBalance&&) noexcept = default;

const Options& HarmonicBalance::options() const noexcept { return m_impl->options; }
const System& HarmonicBalance::system() const noexcept { return m_impl->system; }
int HarmonicBalance::harmonics() const noexcept { return m_impl->h; }
int HarmonicBalance::samples() const noexcept { return m_impl->n; }
int HarmonicBalance::unknowns() const noexcept { return m_impl->n_q; }
double HarmonicBalance::reference_stiffness() const noexcept { return m_impl->k0; }
double HarmonicBalance::reference_omega() const noexcept { return m_impl->w0; }

Point HarmonicBalance::solve(const Excitation& excitation, double frequency_hz, const std::vector<double>& initial) {
  Impl& s = *m_impl;
  Point bad;
  bad.frequency_hz = frequency_hz;
  bad.excitation = excitation;
  if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0 && std::isfinite(excitation.level) && excitation.level > 0.0))
    return bad;
  const double w = 2.0 * kPi * frequency_hz;
  s.exc = excitation;
  s.param = Parameter::Frequency;
  s.length = s.length_scale(excitation);
  const double p = w / s.w0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.n_q);
  if (initial.size() == static_cast<std::size_t>(s.n_full)) {
    for (int k = 0; k < s.n_q; ++k)
      x[k] = initial[static_cast<std::size_t>(s.active[static_cast<std::size_t>(k)])] / s.length;
  } else {
    // Free play open at rest: the isolator carries no force at small amplitude, and the mass moves
    // freely until the play closes (a start inside the play leaves the mean undetermined).
    const double k_start = s.free_at_rest ? 0.0 : s.k0;
    const std::complex<double> z =
        Impl::rhs(excitation, w, s.mass) / std::complex<double>(k_start - s.mass * w * w, s.damping * w + s.structural);
    for (int k = 0; k < s.n_q; ++k) {
      if (s.active[static_cast<std::size_t>(k)] == 1) x[k] = z.real() / s.length;
      if (s.active[static_cast<std::size_t>(k)] == 2) x[k] = -z.imag() / s.length;
    }
  }
  double res = 0.0;
  int it = 0;
  PointStatus status = s.newton(x, p, res, it);
  if (status != PointStatus::Converged && initial.empty() && s.free_at_rest) {
    // Free play: the linear solution with the reference stiffness (the play closed) is a second start.
    const std::complex<double> z =
        Impl::rhs(excitation, w, s.mass) / std::complex<double>(s.k0 - s.mass * w * w, s.damping * w + s.structural);
    Eigen::VectorXd x2 = Eigen::VectorXd::Zero(s.n_q);
    for (int k = 0; k < s.n_q; ++k) {
      if (s.active[static_cast<std::size_t>(k)] == 1) x2[k] = z.real() / s.length;
      if (s.active[static_cast<std::size_t>(k)] == 2) x2[k] = -z.imag() / s.length;
    }
    int it2 = 0;
    double res2 = 0.0;
    const PointStatus status2 = s.newton(x2, p, res2, it2);
    it += it2;
    if (status2 == PointStatus::Converged) x = x2, res = res2, status = status2;
  }
  if (status != PointStatus::Converged && !initial.empty() && s.options.cold_fallback) {
    // A warm start that stalls (across a steep part of the curve) says nothing about the
    // solution: start again from the linear solution, then by level continuation.
    Point cold = solve(excitation, frequency_hz);
    cold.iterations += it;
    if (cold.converged()) return cold;
    s.exc = excitation;
    s.param = Parameter::Frequency;
    s.length = s.length_scale(excitation);
  }
  if (status != PointStatus::Converged && initial.empty()) {
    // Newton from the linear solution can stall on non-smooth laws far from it: follow the
    // solution up from a level where it is linear instead.
    Point pt;
    if (s.solve_by_level_continuation(excitation, frequency_hz, pt)) return pt;
    s.exc = excitation;
    s.param = Parameter::Frequency;
    s.length = s.length_scale(excitation);
  }
  Point pt = s.make_point(x, p, res, it, status);
  return pt;
}

void HarmonicBalance::stability(Point& point) { m_impl->hill(point); }

bool HarmonicBalance::residual(const Excitation& excitation, double omega, const std::vector<double>& q,
                               std::vector<double>& r, std::vector<double>* jacobian) {
  Impl& s = *m_impl;
  Eigen::VectorXd qa(s.n_q);
  if (q.size() == static_cast<std::size_t>(s.n_q)) {
    for (int k = 0; k < s.n_q; ++k) qa[k] = q[static_cast<std::size_t>(k)];
  } else if (q.size() == static_cast<std::size_t>(s.n_full)) {
    for (int k = 0; k < s.n_q; ++k) qa[k] = q[static_cast<std::size_t>(s.active[static_cast<std::size_t>(k)])];
  } else {
    throw std::invalid_argument(
        fmt::format("q must have unknowns() = {} or 2H + 1 = {} values, got {}", s.n_q, s.n_full, q.size()));
  }
  if (!s.eval(excitation, omega, qa.data(), jacobian != nullptr)) return false;
  r.assign(s.r_act.data(), s.r_act.data() + s.n_q);
  if (jacobian) jacobian->assign(s.jac.data(), s.jac.data() + s.jac.size());
  return true;
}

}  // namespace wri::hbm
