// Harmonic balance of a linear carrier on many isolator axes (wri/hbm/carrier.hpp documents the
// equations; docs/structure.md §Nonlinear response): the rigid body's core (mounted.hpp) at a
// dynamic size, in absolute coordinates.

#include "wri/hbm/carrier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/core.h>

#include "aft.hpp"
#include "mounted.hpp"
#include "wri/core/body_system.hpp"  // stuck_stiffness

namespace wri::hbm {
namespace {

int carrier_samples(const CarrierSystem& system, const Options& o) {
  if (o.samples > 0) return o.samples;
  int n = 0;
  for (const CarrierAxis& a : system.axes)
    if (a.model) n = std::max(n, detail::default_aft_samples(o.harmonics, *a.model, o.generic_aft));
  return n;
}

std::vector<double> row_series(const std::vector<double>& c, int harmonics, const std::vector<double>& row) {
  const int nf = 2 * harmonics + 1;
  std::vector<double> s(static_cast<std::size_t>(nf), 0.0);
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (row[k] == 0.0) continue;
    for (int i = 0; i < nf; ++i)
      s[static_cast<std::size_t>(i)] += row[k] * c[k * static_cast<std::size_t>(nf) + static_cast<std::size_t>(i)];
  }
  return s;
}

}  // namespace

std::vector<double> CarrierPoint::series(const std::vector<double>& row) const {
  if (row.size() * static_cast<std::size_t>(2 * harmonics + 1) != coefficients.size())
    throw std::invalid_argument(fmt::format("a row of {} values on a point of {} coordinates", row.size(),
                                            coefficients.size() / static_cast<std::size_t>(2 * harmonics + 1)));
  return row_series(coefficients, harmonics, row);
}

std::complex<double> CarrierPoint::harmonic(const std::vector<double>& row, int h) const {
  if (h < 0 || h > harmonics) throw std::out_of_range(fmt::format("harmonic {} outside 0..{}", h, harmonics));
  const std::vector<double> s = series(row);
  if (h == 0) return s[0];
  return {s[static_cast<std::size_t>(2 * h - 1)], -s[static_cast<std::size_t>(2 * h)]};
}

struct CarrierHarmonicBalance::Impl {
  using Core = detail::MountedBalance<Eigen::Dynamic, CarrierPoint>;
  CarrierSystem system;
  Core core;

  Impl(const CarrierSystem& s, const Options& o) : system(s), core(o, static_cast<int>(s.size), carrier_samples(s, o)) {
    const auto n = static_cast<Eigen::Index>(s.size);
    const auto at = [n](const std::vector<double>& v, Eigen::Index i, Eigen::Index j) {
      return v[static_cast<std::size_t>(i * n + j)];
    };
    Eigen::MatrixXd k_axes = Eigen::MatrixXd::Zero(n, n);
    for (const CarrierAxis& a : s.axes) {
      Core::Axis e;
      e.b = Eigen::VectorXd::Zero(n);
      for (const auto& [c, v] : a.row) e.b[static_cast<Eigen::Index>(c)] = v;
      e.law = detail::make_aft_law(*a.model, 0.0, core.n, core.options.generic_aft);  // throws for tables
      e.f_s = a.model->static_force(0.0);
      e.loss = a.structural_loss_N_per_m;
      e.dashpot = a.viscous_Ns_per_m;
      e.stuck = stuck_stiffness(*a.model);
      k_axes += e.stuck * e.b * e.b.transpose();
      core.damping += e.dashpot * e.b * e.b.transpose();
      core.axes.push_back(std::move(e));
    }
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) {
        core.mass(i, j) = at(s.mass, i, j);
        core.stiffness(i, j) = at(s.stiffness, i, j);
        if (!s.damping.empty()) core.damping(i, j) += at(s.damping, i, j);
      }
    core.has_stiffness = true;
    core.eta = s.loss_factor;
    core.offsets = true;
    core.k_stuck = core.stiffness + k_axes;
    const double m_ref = core.mass.trace() / static_cast<double>(n);
    for (Eigen::Index k = 0; k < n; ++k) core.t[k] = std::sqrt(m_ref / core.mass(k, k));
    double k0 = 0.0;
    int touched = 0;
    for (Eigen::Index k = 0; k < n; ++k)
      if (k_axes(k, k) > 0.0) {
        k0 += k_axes(k, k) * core.t[k] * core.t[k];
        ++touched;
      }
    if (touched > 0) k0 /= touched;
    if (!(std::isfinite(k0) && k0 > 0.0))
      throw std::invalid_argument(
          fmt::format("the carrier's axes must have a stuck stiffness > 0 (their mean is {})", k0));
    core.k0 = k0;
    core.w0 = std::sqrt(k0 / m_ref);
    core.prepare();
  }

  void set_problem(const CarrierExcitation& e) {
    if (!e.axis_base.empty() && e.axis_base.size() != system.axes.size())
      throw std::invalid_argument(
          fmt::format("the excitation's axis_base has {} values for {} axes", e.axis_base.size(), system.axes.size()));
    if (!e.force.empty() && e.force.size() != system.size)
      throw std::invalid_argument(
          fmt::format("the excitation's force has {} values for {} coordinates", e.force.size(), system.size));
    if (!std::isfinite(e.base_amplitude)) throw std::invalid_argument("the base amplitude is not finite");
    core.base_input = e.base_input;
    core.base_amplitude = e.base_amplitude;
    core.share = e.base_amplitude != 0.0 ? e.axis_base : std::vector<double>{};
    core.load.setZero(core.nc);
    for (std::size_t k = 0; k < e.force.size(); ++k) core.load[static_cast<Eigen::Index>(k)] = e.force[k];
    core.length = core.length_scale(!core.share.empty());
  }
};

CarrierHarmonicBalance::CarrierHarmonicBalance(const CarrierSystem& system, Options options) {
  system.validate();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (options.odd_only)
    throw std::invalid_argument("odd_only is not available on a carrier (its harmonics need not be odd)");
  if (system.axes.empty()) throw std::invalid_argument("the carrier has no isolator axes");
  m_impl = std::make_unique<Impl>(system, options);
}

CarrierHarmonicBalance::~CarrierHarmonicBalance() = default;
CarrierHarmonicBalance::CarrierHarmonicBalance(CarrierHarmonicBalance&&) noexcept = default;
CarrierHarmonicBalance& CarrierHarmonicBalance::operator=(CarrierHarmonicBalance&&) noexcept = default;

const CarrierSystem& CarrierHarmonicBalance::system() const noexcept { return m_impl->system; }
const Options& CarrierHarmonicBalance::options() const noexcept { return m_impl->core.options; }
int CarrierHarmonicBalance::harmonics() const noexcept { return m_impl->core.h; }
int CarrierHarmonicBalance::samples() const noexcept { return m_impl->core.n; }
int CarrierHarmonicBalance::unknowns() const noexcept { return m_impl->core.n_q; }
double CarrierHarmonicBalance::reference_stiffness() const noexcept { return m_impl->core.k0; }
double CarrierHarmonicBalance::reference_omega() const noexcept { return m_impl->core.w0; }

CarrierPoint CarrierHarmonicBalance::solve(const CarrierExcitation& excitation, double frequency_hz,
                                           const std::vector<double>& initial) {
  Impl& s = *m_impl;
  s.set_problem(excitation);
  return s.core.solve(frequency_hz, initial, [&] { return solve(excitation, frequency_hz); });
}

void CarrierHarmonicBalance::stability(CarrierPoint& point) {
  Impl::Core& s = m_impl->core;
  if (point.coefficients.size() != static_cast<std::size_t>(s.n_q) || point.harmonics != s.h) {
    point.stability = Stability::Unknown;
    point.max_exponent_real = 0.0;
    return;
  }
  s.hill(point);
}

std::vector<std::complex<double>> CarrierHarmonicBalance::floquet_multipliers(const CarrierPoint& point,
                                                                              int start_sample) {
  Impl::Core& s = m_impl->core;
  if (!point.converged() || point.harmonics != s.h || point.coefficients.size() != static_cast<std::size_t>(s.n_q))
    return {};
  CarrierPoint p = point;
  if (!s.floquet(p, start_sample)) return {};
  return s.multipliers;
}

std::vector<double> CarrierHarmonicBalance::axis_deflection(const CarrierPoint& point, std::size_t axis) const {
  const Impl::Core& s = m_impl->core;
  if (axis >= s.axes.size()) throw std::out_of_range(fmt::format("axis {} of {}", axis, s.axes.size()));
  const Eigen::VectorXd& b = s.axes[axis].b;
  std::vector<double> row(b.data(), b.data() + b.size());
  std::vector<double> d = point.series(row);
  if (!s.share.empty()) d[1] -= s.base_y(2.0 * detail::kMountedPi * point.frequency_hz) * s.share[axis];
  return d;
}

bool CarrierHarmonicBalance::residual(const CarrierExcitation& excitation, double omega, const std::vector<double>& q,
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

CarrierCurve continue_in_frequency(CarrierHarmonicBalance& solver, const CarrierExcitation& excitation,
                                   double f_from_hz, double f_to_hz, const ContinuationOptions& options) {
  CarrierCurve curve;
  if (!options.is_valid(nullptr) ||
      !(std::isfinite(f_from_hz) && f_from_hz > 0.0 && std::isfinite(f_to_hz) && f_to_hz > 0.0 && f_to_hz != f_from_hz))
    return curve;
  CarrierHarmonicBalance::Impl& s = *solver.m_impl;
  for (auto& e : s.core.axes) e.law->reset();
  const CarrierPoint first = solver.solve(excitation, f_from_hz);
  s.set_problem(excitation);
  s.core.continue_from(first, f_from_hz, f_to_hz, options, curve);
  return curve;
}

}  // namespace wri::hbm
