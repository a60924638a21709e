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
#include "mounted.hpp"

namespace wri::hbm {
namespace {

using Mat6d = Eigen::Matrix<double, 6, 6>;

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
  using Core = detail::MountedBalance<6, BodyPoint>;
  BodySystem system;
  Core core;

  Impl(const BodySystem& s, Options o);
  void set_problem(const BodyExcitation& e);
};

BodyHarmonicBalance::Impl::Impl(const BodySystem& s, Options o) : system(s), core(o, 6, body_samples(s, o)) {
  for (std::size_t a = 0; a < system.mounts.size(); ++a) {
    const Mount& m = system.mounts[a];
    for (int ax = 0; ax < 3; ++ax) {
      Core::Axis e;
      const Vec6 row = system.axis_row(a, ax);
      for (int k = 0; k < 6; ++k) e.b[k] = row[static_cast<std::size_t>(k)];
      const IsolatorModel& model = *m.models[static_cast<std::size_t>(ax)];
      e.law = detail::make_aft_law(model, 0.0, core.n, core.options.generic_aft);  // throws for tables
      e.f_s = model.static_force(0.0);
      e.loss = m.structural_loss_N_per_m[static_cast<std::size_t>(ax)];
      core.axes.push_back(std::move(e));
    }
  }
  core.mass = to_eigen(system.mass_matrix());
  core.damping = to_eigen(system.damping_matrix());
  core.k_stuck = to_eigen(system.stiffness_matrix(system.axis_stiffness(StiffnessState::Stuck)));
  const double rho = system.radius_of_gyration();
  core.t << 1.0, 1.0, 1.0, 1.0 / rho, 1.0 / rho, 1.0 / rho;
  double k0 = 0.0;
  for (int k = 0; k < 6; ++k) k0 += core.k_stuck(k, k) * core.t[k] * core.t[k] / 6.0;
  if (!(std::isfinite(k0) && k0 > 0.0))
    throw std::invalid_argument(fmt::format("the mean stuck stiffness of the body must be > 0, got {}", k0));
  core.k0 = k0;
  core.w0 = std::sqrt(k0 / system.body.mass_kg);
  core.prepare();
}

void BodyHarmonicBalance::Impl::set_problem(const BodyExcitation& e) {
  core.base_input = e.base_input;
  core.base_amplitude = e.base_amplitude;
  const Vec6 lv = e.load_vector(system.body.cg_m);
  for (int k = 0; k < 6; ++k) core.load[k] = lv[static_cast<std::size_t>(k)];
  // The direction of the base motion (Y_b at w = 1 for a displacement; the acceleration's Y_b
  // scales as 1 / w^2 and is rebuilt in forcing()).
  core.y_b.setZero();
  if (e.has_base_motion()) {
    const Vec3 d = unit_direction(e.base_direction, "base_direction");
    for (int k = 0; k < 3; ++k) core.y_b[k] = d[static_cast<std::size_t>(k)];
  }
  core.length = core.length_scale(e.has_base_motion());
}

// ---------------------------------------------------------------------------------------------
BodyHarmonicBalance::BodyHarmonicBalance(const BodySystem& system, Options options) {
  system.validate();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (options.odd_only)
    throw std::invalid_argument("odd_only is not available on the rigid body (its harmonics need not be odd)");
  m_impl = std::make_unique<Impl>(system, options);
}

BodyHarmonicBalance::~BodyHarmonicBalance() = default;
BodyHarmonicBalance::BodyHarmonicBalance(BodyHarmonicBalance&&) noexcept = default;
BodyHarmonicBalance& BodyHarmonicBalance::operator=(BodyHarmonicBalance&&) noexcept = default;

const BodySystem& BodyHarmonicBalance::system() const noexcept { return m_impl->system; }
const Options& BodyHarmonicBalance::options() const noexcept { return m_impl->core.options; }
int BodyHarmonicBalance::harmonics() const noexcept { return m_impl->core.h; }
int BodyHarmonicBalance::samples() const noexcept { return m_impl->core.n; }
int BodyHarmonicBalance::unknowns() const noexcept { return m_impl->core.n_q; }
double BodyHarmonicBalance::reference_stiffness() const noexcept { return m_impl->core.k0; }
double BodyHarmonicBalance::reference_omega() const noexcept { return m_impl->core.w0; }

BodyPoint BodyHarmonicBalance::solve(const BodyExcitation& excitation, double frequency_hz,
                                     const std::vector<double>& initial) {
  Impl& s = *m_impl;
  excitation.validate();
  if (std::isfinite(frequency_hz) && frequency_hz > 0.0) s.set_problem(excitation);
  return s.core.solve(frequency_hz, initial, [&] { return solve(excitation, frequency_hz); });
}

void BodyHarmonicBalance::stability(BodyPoint& point) { m_impl->core.hill(point); }

std::vector<std::complex<double>> BodyHarmonicBalance::floquet_multipliers(const BodyPoint& point, int start_sample) {
  Impl::Core& s = m_impl->core;
  if (!point.converged() || point.harmonics != s.h || point.coefficients.size() != static_cast<std::size_t>(s.n_q))
    return {};
  BodyPoint p = point;
  if (!s.floquet(p, start_sample)) return {};
  return s.multipliers;
}

bool BodyHarmonicBalance::residual(const BodyExcitation& excitation, double omega, const std::vector<double>& q,
                                   std::vector<double>& r, std::vector<double>* jacobian) {
  Impl::Core& s = m_impl->core;
  if (q.size() != static_cast<std::size_t>(s.n_q))
    throw std::invalid_argument(fmt::format("q must have unknowns() = {} values, got {}", s.n_q, q.size()));
  m_impl->set_problem(excitation);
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
  for (auto& e : s.core.axes) e.law->reset();
  const BodyPoint first = solver.solve(excitation, f_from_hz);
  s.set_problem(excitation);
  s.core.continue_from(first, f_from_hz, f_to_hz, options, curve);
  return curve;
}

}  // namespace wri::hbm
