#include "wri/core/table_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

namespace wri {
namespace {

class TableAmplitudeModel final : public AmplitudeModel {
 public:
  explicit TableAmplitudeModel(const TableModel& t) : m_table(t) {}
  Definition definition() const noexcept override { return *m_table.native_definition(); }
  AmplitudePoint at(double z) const noexcept override { return m_table.at(z); }
  double small_amplitude_storage() const noexcept override { return m_table.points().front().k_dyn_N_per_m; }

 private:
  TableModel m_table;
};

}  // namespace

Pchip::Pchip(std::vector<double> x, std::vector<double> y) : m_x(std::move(x)), m_y(std::move(y)) {
  const std::size_t n = m_x.size();
  if (n == 0 || n != m_y.size()) throw std::invalid_argument("PCHIP needs matching, non-empty x and y");
  m_d.assign(n, 0.0);
  if (n == 1) return;
  std::vector<double> h(n - 1), delta(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = m_x[i + 1] - m_x[i];
    if (!(h[i] > 0.0)) throw std::invalid_argument("PCHIP needs strictly increasing x");
    delta[i] = (m_y[i + 1] - m_y[i]) / h[i];
  }
  if (n == 2) {
    m_d[0] = m_d[1] = delta[0];
    return;
  }
  // Fritsch-Carlson: weighted harmonic mean of neighbouring slopes, zero at extrema.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0.0) {
      m_d[i] = 0.0;
    } else {
      const double w1 = 2.0 * h[i] + h[i - 1], w2 = h[i] + 2.0 * h[i - 1];
      m_d[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (d * d0 <= 0.0) d = 0.0;
    else if (d0 * d1 <= 0.0 && std::abs(d) > std::abs(3.0 * d0)) d = 3.0 * d0;
    return d;
  };
  m_d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
  m_d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
}

double Pchip::operator()(double x) const noexcept {
  if (x <= m_x.front()) return m_y.front();
  if (x >= m_x.back()) return m_y.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(m_x.begin(), m_x.end(), x) - m_x.begin()) - 1;
  const double h = m_x[i + 1] - m_x[i], t = (x - m_x[i]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * m_y[i] + (t3 - 2 * t2 + t) * h * m_d[i] + (-2 * t3 + 3 * t2) * m_y[i + 1] +
         (t3 - t2) * h * m_d[i + 1];
}

TableModel::TableModel(std::vector<CharacterisationPoint> points, Definition definition, std::string source)
    : m_points(std::move(points)), m_definition(definition), m_source(std::move(source)) {
  if (m_points.empty()) throw std::invalid_argument("a characterisation table needs at least one point");
  std::vector<double> x, k, eta;
  for (std::size_t i = 0; i < m_points.size(); ++i) {
    const auto& p = m_points[i];
    if (!(std::isfinite(p.amplitude_m) && p.amplitude_m > 0.0))
      throw std::invalid_argument(fmt::format("point {}: amplitude must be finite and > 0", i + 1));
    if (i > 0 && !(p.amplitude_m > m_points[i - 1].amplitude_m))
      throw std::invalid_argument(fmt::format("point {}: amplitudes must increase strictly", i + 1));
    if (!(std::isfinite(p.k_dyn_N_per_m) && p.k_dyn_N_per_m > 0.0))
      throw std::invalid_argument(fmt::format("point {}: k_dyn must be finite and > 0", i + 1));
    if (!(std::isfinite(p.loss_factor) && p.loss_factor >= 0.0))
      throw std::invalid_argument(fmt::format("point {}: loss factor must be finite and >= 0", i + 1));
    x.push_back(std::log(p.amplitude_m));
    k.push_back(p.k_dyn_N_per_m);
    eta.push_back(p.loss_factor);
  }
  m_k = Pchip(x, k);
  m_eta = Pchip(x, eta);
}

AmplitudePoint TableModel::at(double z) const noexcept {
  AmplitudePoint out;
  const double lo = m_points.front().amplitude_m, hi = m_points.back().amplitude_m;
  // A relative margin of 1e-9 keeps round-trips of the end amplitudes inside.
  if (z < lo * (1.0 - 1e-9)) out.range = RangeStatus::BelowRange;
  else if (z > hi * (1.0 + 1e-9)) out.range = RangeStatus::AboveRange;
  const double x = std::log(z);
  const double k = m_k(x), eta = m_eta(x);
  out.k = {k, k * eta};
  return out;
}

std::unique_ptr<AmplitudeModel> TableModel::amplitude_model(Definition definition, double) const {
  if (definition != m_definition)
    throw std::invalid_argument(fmt::format(
        "the table {} holds {} values; {} values cannot be had from measured data alone "
        "(identify a model first: wri identify --kdyn)",
        m_source.empty() ? "" : m_source, to_string(m_definition), to_string(definition)));
  return std::make_unique<TableAmplitudeModel>(*this);
}

AmplitudePoint TableModel::complex_stiffness(double z, Definition definition, double) const {
  if (definition != m_definition) amplitude_model(definition);  // throws the explanation
  return at(z);
}

double TableModel::static_force(double u_s) const {
  // The secant backbone F = k_dyn(u) u is the best static estimate the table holds.
  if (u_s == 0.0) return 0.0;
  return at(std::abs(u_s)).k.storage * u_s;
}

double TableModel::characteristic_displacement() const noexcept { return m_points.front().amplitude_m; }

}  // namespace wri
