#include "wri/core/dahl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

#include "rate_law.hpp"
#include "wri/core/describing_function.hpp"

namespace wri {
namespace {

struct DahlRate {
  const DahlModel& m;
  // eq. 3.11: F_d sgn(du) = d - u_c dF_d/du, so dF_d/du = (d - sgn(du) F_d) / u_c
  double rate(double fd, double, int s) const { return (m.slip_force() - s * fd) / m.u_c(); }
  double force(double fd, double u) const { return m.k() * u + fd; }
  bool kink_at_zero() const { return false; }
  double z_scale() const { return m.slip_force() > 0.0 ? m.slip_force() : 1.0; }
};

}  // namespace

DahlModel::DahlModel(double k, double slip_force, double u_c) : m_k(k), m_d(slip_force), m_uc(u_c) {
  if (!(std::isfinite(k) && k >= 0.0)) throw std::invalid_argument(fmt::format("k must be finite and >= 0, got {}", k));
  if (!(std::isfinite(slip_force) && slip_force >= 0.0))
    throw std::invalid_argument(fmt::format("slip_force must be finite and >= 0, got {}", slip_force));
  if (!(std::isfinite(u_c) && u_c > 0.0))
    throw std::invalid_argument(fmt::format("u_c must be finite and > 0, got {}", u_c));
  if (k == 0.0 && slip_force == 0.0) throw std::invalid_argument("k and slip_force are both zero: no stiffness");
}

std::string DahlModel::kind() const { return "dahl"; }

AmplitudePoint DahlModel::complex_stiffness(double a, Definition definition, double u_s) const {
  if (m_d == 0.0) return {{m_k, 0.0}, RangeStatus::Inside};
  return {detail::rate_law_complex_stiffness(DahlRate{*this}, a, u_s, definition), RangeStatus::Inside};
}

std::unique_ptr<AmplitudeModel> DahlModel::amplitude_model(Definition definition, double u_s) const {
  if (!std::isfinite(u_s)) throw std::invalid_argument("preload must be finite");
  TabulatedDescribingFunction::Options opt;
  opt.z_min = std::max(1e-12, 1e-5 * m_uc);
  opt.z_max = std::min(1.0, 1e3 * m_uc);
  auto self = std::make_shared<const DahlModel>(*this);
  return std::make_unique<TabulatedDescribingFunction>(
      [self, definition, u_s](double a) { return self->complex_stiffness(a, definition, u_s).k; },
      definition, small_amplitude_stiffness(u_s), opt);
}

double DahlModel::static_force(double u_s) const {
  const double s = u_s >= 0.0 ? 1.0 : -1.0;
  return m_k * u_s + m_d * s * (1.0 - std::exp(-std::abs(u_s) / m_uc));
}

void DahlModel::virgin_state(double* state) const noexcept {
  state[0] = 0.0;
  state[1] = 0.0;
}

ForceTangent DahlModel::step(double* state, double u_from, double u_to) const noexcept {
  // Exact: F_d relaxes exponentially toward d sgn(du) over the deflection constant u_c.
  const double du = u_to - u_from;
  if (du > 0.0) state[0] = 1.0;
  else if (du < 0.0) state[0] = -1.0;
  const double s = state[0] < 0.0 ? -1.0 : 1.0;
  const double target = m_d * s;
  state[1] = target + (state[1] - target) * std::exp(-std::abs(du) / m_uc);
  return {m_k * u_to + state[1], m_k + (m_d - s * state[1]) / m_uc};
}

double DahlModel::force(const double* state, double u) const noexcept { return m_k * u + state[1]; }

double DahlModel::small_amplitude_stiffness(double) const noexcept { return m_k + m_d / m_uc; }

}  // namespace wri
