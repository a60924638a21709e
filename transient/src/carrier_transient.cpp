// The transient of a linear carrier on isolator axes (wri/transient/carrier_transient.hpp).
#include "wri/transient/carrier_transient.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include <fmt/core.h>

#include "hysteretic_integrator.hpp"

namespace wri::transient {
namespace {

/// Solves A X = B in place (A n x n, B n x m, row-major) by Gaussian elimination with partial
/// pivoting; false when a pivot is below 1e-13 of the largest entry of A.
bool solve_in_place(std::vector<double> A, std::vector<double>& B, std::size_t n, std::size_t m) {
  double big = 0.0;
  for (double v : A) big = std::max(big, std::abs(v));
  if (!(big > 0.0) || !std::isfinite(big)) return false;
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[p * n + c])) p = r;
    if (!(std::abs(A[p * n + c]) > 1e-13 * big)) return false;
    if (p != c) {
      for (std::size_t j = 0; j < n; ++j) std::swap(A[c * n + j], A[p * n + j]);
      for (std::size_t j = 0; j < m; ++j) std::swap(B[c * m + j], B[p * m + j]);
    }
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      if (f == 0.0) continue;
      for (std::size_t j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
      for (std::size_t j = 0; j < m; ++j) B[r * m + j] -= f * B[c * m + j];
    }
  }
  for (std::size_t c = n; c-- > 0;)
    for (std::size_t j = 0; j < m; ++j) {
      double v = B[c * m + j];
      for (std::size_t k = c + 1; k < n; ++k) v -= A[c * n + k] * B[k * m + j];
      B[c * m + j] = v / A[c * n + c];
    }
  return true;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// The carrier as the integrator's model (hysteretic_integrator.hpp): n coordinates relative to
/// the base's rigid translation r y(t), dense M^-1, K and C (the carrier's damping and every
/// axis's dashpot), the base's inertia load -M r a(t).
struct CarrierModel {
  using State = std::vector<double>;
  using Vector = std::vector<double>;
  using Forcing = std::function<double(double)>;  // the base acceleration a(t)
  struct Load {
    double a = 0.0;
  };

  std::size_t n = 0;
  std::vector<double> M, Minv, K, C, Mr, r;  // K, C empty: none
  std::vector<detail::AxisLawT<detail::SparseRow>> axes;
  std::size_t state_size = 0, max_law_state = 0;

  std::size_t coordinates() const { return n; }
  State zero_state() const { return State(2 * n + 3, 0.0); }
  Vector zero_load() const { return Vector(n, 0.0); }
  double coordinate_scale(std::size_t) const { return 1.0; }
  void begin(double t, const Forcing& forcing, Load& load, Vector& g) const {
    load.a = forcing(t);
    std::fill(g.begin(), g.end(), 0.0);
  }
  void finish(const State& ys, const Load& load, Vector& g, double p_mount, State& dy) const {
    const double* v = ys.data() + n;
    double p_visc = 0.0;
    if (!C.empty())
      for (std::size_t i = 0; i < n; ++i) {
        double cv = 0.0;
        for (std::size_t j = 0; j < n; ++j) cv += C[i * n + j] * v[j];
        g[i] -= cv;
        p_visc += v[i] * cv;
      }
    if (!K.empty())
      for (std::size_t i = 0; i < n; ++i) {
        double kz = 0.0;
        for (std::size_t j = 0; j < n; ++j) kz += K[i * n + j] * ys[j];
        g[i] -= kz;
      }
    double p_in = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      g[i] -= Mr[i] * load.a;
      p_in -= v[i] * Mr[i] * load.a;
    }
    for (std::size_t i = 0; i < n; ++i) {
      dy[i] = v[i];
      double a = 0.0;
      for (std::size_t j = 0; j < n; ++j) a += Minv[i * n + j] * g[j];
      dy[n + i] = a;
    }
    dy[2 * n] = p_in;
    dy[2 * n + 1] = p_visc;
    dy[2 * n + 2] = p_mount;
  }
  double quadratic(const std::vector<double>& A, const double* x) const {
    double e = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0.0;
      for (std::size_t j = 0; j < n; ++j) s += A[i * n + j] * x[j];
      e += x[i] * s;
    }
    return 0.5 * e;
  }
  double kinetic_energy(const State& y) const { return quadratic(M, y.data() + n); }
  double reversal_velocity_floor() const { return kCarrierReversalVelocityFloor; }
  double elastic_energy(const State& y) const { return K.empty() ? 0.0 : quadratic(K, y.data()); }
};

CarrierModel build_model(const CarrierSystem& s, const std::vector<double>& axis_base) {
  s.validate();
  if (s.loss_factor != 0.0)
    throw std::invalid_argument(
        fmt::format("the carrier's loss factor {:g} (structural damping K (1 + j eta)) has no time-domain law; the "
                    "shock runs on a carrier without one (set it to 0; add damping as dashpots)",
                    s.loss_factor));
  CarrierModel md;
  const std::size_t n = s.size;
  md.n = n;
  for (std::size_t k = 0; k < s.axes.size(); ++k) {
    const CarrierAxis& ax = s.axes[k];
    if (ax.structural_loss_N_per_m != 0.0)
      throw std::invalid_argument(
          fmt::format("{}: a structural loss (structural_loss_N_per_m = {:g} N/m) has no time-domain law; this "
                      "system can be solved in the frequency domain only",
                      ax.name, ax.structural_loss_N_per_m));
    const HysteresisLaw* law = ax.model->hysteresis_law();
    if (!law)
      throw std::invalid_argument(fmt::format(
          "{}: a {} model has no time-domain law, so it cannot be integrated in time", ax.name, ax.model->kind()));
    detail::AxisLawT<detail::SparseRow> e;
    e.row = ax.row;
    e.law = law;
    e.masing = dynamic_cast<const MasingModel*>(law);
    e.static_force = ax.model->static_force(0.0);
    e.offset = md.state_size;
    e.mount = k;
    md.state_size += law->state_size();
    md.max_law_state = std::max(md.max_law_state, law->state_size());
    md.axes.push_back(std::move(e));
  }
  md.M = s.mass;
  md.Minv.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) md.Minv[i * n + i] = 1.0;
  if (!solve_in_place(s.mass, md.Minv, n, n)) throw std::invalid_argument("the carrier's mass matrix is singular");
  if (max_abs(s.stiffness) > 0.0) md.K = s.stiffness;
  // C: the carrier's damping and every axis's dashpot (its deflection rate is B_e z').
  std::vector<double> C = s.damping.empty() ? std::vector<double>(n * n, 0.0) : s.damping;
  for (const CarrierAxis& ax : s.axes)
    if (ax.viscous_Ns_per_m != 0.0)
      for (const auto& [i, bi] : ax.row)
        for (const auto& [j, bj] : ax.row) C[i * n + j] += ax.viscous_Ns_per_m * bi * bj;
  if (max_abs(C) > 0.0) md.C = std::move(C);
  md.r = carrier_base_translation(s, axis_base);
  md.Mr.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) md.Mr[i] += s.mass[i * n + j] * md.r[j];
  return md;
}

}  // namespace

std::vector<double> carrier_base_translation(const CarrierSystem& s, const std::vector<double>& b) {
  const std::size_t n = s.size;
  if (b.size() != s.axes.size())
    throw std::invalid_argument(
        fmt::format("axis_base has {} values for the carrier's {} axes", b.size(), s.axes.size()));
  for (double v : b)
    if (!std::isfinite(v)) throw std::invalid_argument("axis_base must be finite");
  double kdiag = 0.0;
  for (std::size_t i = 0; i < n; ++i) kdiag = std::max(kdiag, std::abs(s.stiffness[i * n + i]));
  const double k = kdiag > 0.0 ? kdiag : 1.0;
  std::vector<double> A = s.stiffness, r(n, 0.0);
  for (std::size_t e = 0; e < s.axes.size(); ++e)
    for (const auto& [i, bi] : s.axes[e].row) {
      r[i] += k * bi * b[e];
      for (const auto& [j, bj] : s.axes[e].row) A[i * n + j] += k * bi * bj;
    }
  if (!solve_in_place(std::move(A), r, n, 1))
    throw std::invalid_argument(
        "the carrier is not held in every direction by its isolator axes and stiffness (K + k sum B_e^T B_e is "
        "singular)");
  const double rmax = max_abs(r), bmax = max_abs(b);
  for (std::size_t e = 0; e < s.axes.size(); ++e) {
    double d = 0.0;
    for (const auto& [i, c] : s.axes[e].row) d += c * r[i];
    if (std::abs(d - b[e]) > kRigidTranslationTolerance * std::max(bmax, 1e-300))
      throw std::invalid_argument(fmt::format(
          "{}: the base translation moves the carrier's side of this axis by {:.6g} along it, not {:.6g}: the "
          "carrier is not free to translate with the base (the time domain takes a carrier joined to the base "
          "only through its isolator axes)",
          s.axes[e].name, d, b[e]));
  }
  for (const auto* A2 : {&s.stiffness, &s.damping}) {
    if (A2->empty()) continue;
    const double amax = max_abs(*A2);
    for (std::size_t i = 0; i < n; ++i) {
      double v = 0.0;
      for (std::size_t j = 0; j < n; ++j) v += (*A2)[i * n + j] * r[j];
      if (std::abs(v) > kRigidTranslationTolerance * amax * rmax)
        throw std::invalid_argument(fmt::format(
            "the base translation strains the carrier ({} r = {:.3g} at coordinate {}, relative {:.3g}): the time "
            "domain takes a carrier that translates freely with its base",
            A2 == &s.stiffness ? "K" : "C", v, i, std::abs(v) / (amax * rmax)));
    }
  }
  return r;
}

CarrierTransientResult simulate_shock(const CarrierSystem& system, const std::vector<double>& axis_base,
                                      const Pulse& pulse, const std::vector<CarrierOutput>& outputs,
                                      const TransientOptions& o, const std::vector<std::string>& axis_labels) {
  pulse.validate();
  if (!o.outputs.empty())
    throw std::invalid_argument(
        "a carrier's outputs are CarrierOutput values (the outputs argument), not body outputs");
  if (!axis_labels.empty() && axis_labels.size() != system.axes.size())
    throw std::invalid_argument(
        fmt::format("{} axis labels for the carrier's {} axes", axis_labels.size(), system.axes.size()));
  const CarrierModel md = build_model(system, axis_base);
  const detail::ShockTimes st = detail::shock_times(pulse, o);
  const std::size_t n = md.n;
  CarrierTransientResult r;
  if (outputs.empty()) {
    for (std::size_t e = 0; e < system.axes.size(); ++e) {
      CarrierOutput out;
      out.kind = CarrierOutput::Kind::Deflection;
      out.name = axis_labels.empty() ? system.axes[e].name : axis_labels[e];
      out.axis = e;
      r.outputs.push_back(out);
    }
  } else {
    r.outputs = outputs;
  }
  std::vector<double> base_coefficient(r.outputs.size(), 0.0);  // row . r
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    const CarrierOutput& out = r.outputs[k];
    if (out.is_relative()) {
      if (out.axis >= system.axes.size())
        throw std::invalid_argument(
            fmt::format("output {}: axis {} outside the carrier's {} axes", out.name, out.axis, system.axes.size()));
    } else {
      if (out.row.size() != n)
        throw std::invalid_argument(
            fmt::format("output {}: a row of {} values for the carrier's {} coordinates", out.name, out.row.size(), n));
      for (std::size_t i = 0; i < n; ++i) base_coefficient[k] += out.row[i] * md.r[i];
    }
  }
  for (std::size_t e = 0; e < md.axes.size(); ++e) {
    AxisExtremes x;
    x.name = axis_labels.empty() ? system.axes[e].name : axis_labels[e];
    r.axes.push_back(x);
  }
  auto value = [&](std::size_t k, const std::vector<double>& y, const std::vector<double>& dy, double a) {
    const CarrierOutput& out = r.outputs[k];
    if (out.is_relative()) return detail::dot_row(md.axes[out.axis].row, y.data());
    double v = base_coefficient[k] * a;  // absolute acceleration: row . (z'' + r a)
    for (std::size_t i = 0; i < n; ++i) v += out.row[i] * dy[n + i];
    return v;
  };
  CarrierModel::Forcing forcing = [&pulse](double t) { return pulse.acceleration(t); };
  detail::integrate_shock(md, forcing, pulse, o, st, value, r);
  return r;
}

}  // namespace wri::transient
