#include "wri/core/masing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

namespace wri {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check_elements(const std::vector<JenkinsElement>& elements) {
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    if (!(std::isfinite(e.k) && e.k > 0.0))
      throw std::invalid_argument(fmt::format("elements[{}].k must be finite and > 0, got {}", i, e.k));
    if (!(std::isfinite(e.slip_force) && e.slip_force >= 0.0))
      throw std::invalid_argument(
          fmt::format("elements[{}].slip_force must be finite and >= 0, got {}", i, e.slip_force));
  }
}

/// The analytic describing function of a Masing-family model about a preload.
class MasingAmplitudeModel final : public AmplitudeModel {
 public:
  MasingAmplitudeModel(const MasingModel& m, Definition d, double u_s)
      : m_model(m), m_definition(d), m_preload(u_s) {}
  Definition definition() const noexcept override { return m_definition; }
  AmplitudePoint at(double z) const noexcept override {
    return m_model.complex_stiffness(z, m_definition, m_preload);
  }
  double small_amplitude_storage() const noexcept override {
    return m_model.small_amplitude_stiffness(m_preload);
  }

 private:
  MasingModel m_model;  // a copy: the view stays valid on its own
  Definition m_definition;
  double m_preload;
};

}  // namespace

ComplexStiffness jenkins_first_harmonic(const JenkinsElement& e, double a) noexcept {
  const double d = e.slip_force / e.k;
  if (a <= d) return {e.k, 0.0};
  const double c = 1.0 - 2.0 * d / a;  // cos(theta)
  const double theta = std::acos(c);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  // sin(2 theta) / 2 = sin(theta) cos(theta)
  return {(e.k / kPi) * (theta - s * c), 4.0 * e.slip_force * (a - d) / (kPi * a * a)};
}

double jenkins_energy_per_cycle(const JenkinsElement& e, double a) noexcept {
  const double d = e.slip_force / e.k;
  return a > d ? 4.0 * e.slip_force * (a - d) : 0.0;
}

MasingModel::MasingModel(double k_inf, std::vector<JenkinsElement> elements)
    : MasingModel(std::array<double, 3>{k_inf, 0.0, 0.0}, std::move(elements)) {
  if (!(std::isfinite(k_inf) && k_inf >= 0.0))
    throw std::invalid_argument(fmt::format("k_inf must be finite and >= 0, got {}", k_inf));
}

MasingModel::MasingModel(std::array<double, 3> poly, std::vector<JenkinsElement> elements)
    : m_poly(poly), m_elements(std::move(elements)) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(m_poly[i]))
      throw std::invalid_argument(fmt::format("poly[{}] (g{}) must be finite, got {}", i, i + 1, m_poly[i]));
  check_elements(m_elements);
  const bool no_spring = m_poly[0] == 0.0 && m_poly[1] == 0.0 && m_poly[2] == 0.0;
  if (m_elements.empty() && no_spring)
    throw std::invalid_argument("the model has no stiffness at all: no elements and a zero spring");
  // Zero slip force on every element and no spring: the isolator carries no force at any
  // amplitude (k' = k'' = 0, so eta = k''/k' is undefined). One frictionless element is fine.
  if (no_spring && std::all_of(m_elements.begin(), m_elements.end(),
                               [](const JenkinsElement& e) { return e.slip_force == 0.0; }))
    throw std::invalid_argument("the model carries no force at any amplitude: every slip_force is 0 and there is "
                                "no parallel spring (k_inf or poly)");
}

double MasingModel::stuck_stiffness() const noexcept {
  double k = m_poly[0];
  for (const auto& e : m_elements) k += e.k;
  return k;
}

double MasingModel::spring_force(double u) const noexcept {
  return u * (m_poly[0] + u * (m_poly[1] + u * m_poly[2]));
}

double MasingModel::spring_slope(double u) const noexcept {
  return m_poly[0] + u * (2.0 * m_poly[1] + 3.0 * m_poly[2] * u);
}

double MasingModel::backbone_force(double a) const noexcept {
  double f = spring_force(a);
  const double s = a < 0.0 ? -1.0 : 1.0;
  for (const auto& e : m_elements) f += s * std::min(e.k * std::abs(a), e.slip_force);
  return f;
}

std::string MasingModel::kind() const { return is_modified() ? "modified_masing" : "masing"; }

std::unique_ptr<AmplitudeModel> MasingModel::amplitude_model(Definition definition,
                                                             double preload_m) const {
  if (!std::isfinite(preload_m)) throw std::invalid_argument("preload must be finite");
  return std::make_unique<MasingAmplitudeModel>(*this, definition, preload_m);
}

AmplitudePoint MasingModel::complex_stiffness(double a, Definition definition,
                                              double u_s) const {
  // Jenkins elements: a Masing loop about any operating point has the shape of the loop about
  // zero (Masing's rule), so their contribution does not depend on the preload.
  ComplexStiffness k{0.0, 0.0};
  const double g1 = m_poly[0], g2 = m_poly[1], g3 = m_poly[2];
  if (definition == Definition::FirstHarmonic) {
    // Terms of a zero coefficient are skipped, not multiplied: 0 * (a * a) is NaN once a * a
    // overflows (a, u_s ~ 1e200), and those models must stay finite at any finite a.
    k.storage = g1;
    if (g2 != 0.0) k.storage += 2.0 * g2 * u_s;
    if (g3 != 0.0) k.storage += 3.0 * g3 * (u_s * u_s + 0.25 * a * a);
    for (const auto& e : m_elements) {
      const ComplexStiffness ke = jenkins_first_harmonic(e, a);
      k.storage += ke.storage;
      k.loss += ke.loss;
    }
  } else {
    // (F(u_s + a) - F(u_s - a)) / 2a of the polynomial, and 2 F_b(a) / 2a of the elements.
    k.storage = g1;
    if (g2 != 0.0) k.storage += 2.0 * g2 * u_s;
    if (g3 != 0.0) k.storage += 3.0 * g3 * u_s * u_s + g3 * a * a;
    double energy = 0.0;
    for (const auto& e : m_elements) {
      k.storage += std::min(e.k, e.slip_force / a);
      energy += jenkins_energy_per_cycle(e, a);
    }
    k.loss = energy > 0.0 ? energy / (kPi * a * a) : 0.0;  // a * a underflows to 0 below 1e-154 m
  }
  return {k, RangeStatus::Inside};
}

double MasingModel::static_force(double u_s) const { return backbone_force(u_s); }

double MasingModel::characteristic_displacement() const noexcept {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& e : m_elements)
    if (e.slip_force > 0.0) d = std::min(d, e.slip_force / e.k);
  if (std::isfinite(d)) return d;
  if (m_poly[2] != 0.0) return std::sqrt(std::abs(m_poly[0] / m_poly[2])) + 1e-3;
  return 1e-3;
}

void MasingModel::virgin_state(double* state) const noexcept {
  state[0] = 0.0;
  std::fill(state + 1, state + 1 + m_elements.size(), 0.0);
}

ForceTangent MasingModel::step(double* state, double u_from, double u_to) const noexcept {
  const double du = u_to - u_from;
  double dir = state[0];
  if (du > 0.0) dir = 1.0;
  else if (du < 0.0) dir = -1.0;
  state[0] = dir;
  double f = spring_force(u_to);
  double kt = spring_slope(u_to);
  for (std::size_t i = 0; i < m_elements.size(); ++i) {
    const JenkinsElement& e = m_elements[i];
    double h = state[1 + i] + e.k * du;
    if (h >= e.slip_force) h = e.slip_force;
    else if (h <= -e.slip_force) h = -e.slip_force;
    state[1 + i] = h;
    f += h;
    // Stuck unless the slider sits at its limit and the motion pushes it on.
    const bool slipping = (dir > 0.0 && h >= e.slip_force) || (dir < 0.0 && h <= -e.slip_force);
    if (!slipping) kt += e.k;
  }
  return {f, kt};
}

double MasingModel::force(const double* state, double u) const noexcept {
  double f = spring_force(u);
  for (std::size_t i = 0; i < m_elements.size(); ++i) f += state[1 + i];
  return f;
}

double MasingModel::small_amplitude_stiffness(double u_s) const noexcept {
  double k = spring_slope(u_s);
  for (const auto& e : m_elements) k += e.k;
  return k;
}

}  // namespace wri
