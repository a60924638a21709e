#pragma once
// The hysteretic time integrator shared by the rigid body and the linear carrier (internal to
// wri::transient; the method is described in body_transient.hpp): Dormand-Prince steps on
// y = (z, z', W_in, W_visc, W_mount), every axis's law evaluated from its committed state, each
// step cut back to the first reversal of any axis. What differs between a body and a carrier (the
// linear part: mass, dashpots, stiffness, excitation; the coordinates' scale; the energies of the
// motion) is the model's, a class with
//   State, Vector, Load, Forcing, Row      the state (2 n + 3 values), a force vector, one
//                                          evaluation's excitation, the excitation, an axis row
//   coordinates(), zero_state(), zero_load(), coordinate_scale(i)
//   begin(t, forcing, load, g)             load at t, g = the applied forces
//   finish(y, load, g, p_mount, dy)        g minus the linear forces, dy = (z', M^-1 g, powers)
//   kinetic_energy(y), elastic_energy(y)
//   reversal_velocity_floor()              reversals of axes slower than this times the fastest
//                                          so far are not located
//   axes                                   AxisLawT<Row> per axis with a model
// and dot_row / subtract_row overloads for its Row.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "wri/core/masing.hpp"
#include "wri/core/numerics/ode.hpp"
#include "wri/transient/body_transient.hpp"

namespace wri::transient::detail {

/// One isolator axis with a time-domain law; Row its deflection row on the coordinates.
template <class Row>
struct AxisLawT {
  Row row{};
  const HysteresisLaw* law = nullptr;
  const MasingModel* masing = nullptr;  // for the stored energy; null when unknown
  double count = 1.0;                   // identical isolators in parallel (single-axis systems)
  double preload = 0.0, static_force = 0.0;
  std::size_t offset = 0;  // into the law states
  std::size_t mount = 0;
  int axis = 0;
};

/// A sparse row: (coordinate, coefficient) pairs.
using SparseRow = std::vector<std::pair<std::size_t, double>>;

inline double dot_row(const Vec6& a, const double* b) {
  double s = 0.0;
  for (int i = 0; i < 6; ++i) s += a[i] * b[i];
  return s;
}
inline double dot_row(const SparseRow& a, const double* b) {
  double s = 0.0;
  for (const auto& [i, c] : a) s += c * b[i];
  return s;
}
inline void subtract_row(Vec6& g, const Vec6& row, double f) {
  for (int i = 0; i < 6; ++i) g[i] -= row[i] * f;
}
inline void subtract_row(std::vector<double>& g, const SparseRow& row, double f) {
  for (const auto& [i, c] : row) g[i] -= c * f;
}

/// Stored elastic energy of a Masing-family law in state s at u (parallel spring + Jenkins springs).
inline double masing_energy(const MasingModel& law, const double* s, double u) {
  const auto& p = law.poly();
  double e = p[0] * u * u / 2.0 + p[1] * u * u * u / 3.0 + p[2] * u * u * u * u / 4.0;
  const auto& el = law.elements();
  for (std::size_t i = 0; i < el.size(); ++i) e += s[1 + i] * s[1 + i] / (2.0 * el[i].k);
  return e;
}

template <class Md>
class Integrator {
 public:
  using State = typename Md::State;
  using Forcing = typename Md::Forcing;

  Integrator(const Md& md, Forcing forcing, double rtol, double disp_scale, double vel_scale)
      : m_md(md), m_forcing(std::move(forcing)), m_rtol(rtol), m_n(md.coordinates()) {
    m_y = md.zero_state();
    m_y1 = m_err = m_zdd_end = m_y;
    for (State& k : m_stages.k) k = m_y;
    m_g = md.zero_load();
    m_scale.assign(2 * m_n, 0.0);
    m_S.resize(md.state_size);
    m_tmp.resize(std::max<std::size_t>(md.max_law_state, 1));
    m_d0.resize(md.axes.size());
    for (const auto& e : md.axes) {
      e.law->virgin_state(m_S.data() + e.offset);
      if (e.preload != 0.0) e.law->step(m_S.data() + e.offset, 0.0, e.preload);
    }
    m_S0 = m_S;
    for (std::size_t i = 0; i < m_n; ++i) {
      const double r = md.coordinate_scale(i);
      m_scale[i] = disp_scale * r;
      m_scale[m_n + i] = vel_scale * r;
    }
  }

  double t() const { return m_t; }
  const State& y() const { return m_y; }
  const std::vector<double>& law_states() const { return m_S; }
  /// Restarts at t = 0 from (z, z') = y[0 .. 2n) with the committed law states S (the quadratures
  /// y[2n .. 2n + 3) from zero); the step size is kept.
  void restart(const State& y, const std::vector<double>& S) {
    m_t = 0.0;
    m_y = y;
    for (std::size_t i = 2 * m_n; i < m_y.size(); ++i) m_y[i] = 0.0;
    m_S = S;
    for (std::size_t k = 0; k < m_md.axes.size(); ++k) m_d0[k] = dot_row(m_md.axes[k].row, m_y.data());
  }
  const IntegratorStats& stats() const { return m_stats; }
  const numerics::Dopri5Dense<State>& dense() const { return m_dense; }
  double last_step() const { return m_h; }

  /// The right-hand side with the committed law states moved monotonically from each axis's
  /// deflection at the step start to the deflection of ys: the axes' forces here, the linear part
  /// (mass, dashpots, stiffness, excitation and the power quadratures) by the model.
  void rhs(double t, const State& ys, State& dy) {
    typename Md::Load load{};
    m_md.begin(t, m_forcing, load, m_g);
    double p_mount = 0.0;
    for (std::size_t k = 0; k < m_md.axes.size(); ++k) {
      const auto& e = m_md.axes[k];
      const double d = dot_row(e.row, ys.data());
      const double v = dot_row(e.row, ys.data() + m_n);
      std::copy(m_S.begin() + e.offset, m_S.begin() + e.offset + e.law->state_size(), m_tmp.begin());
      const double f = e.count * (e.law->step(m_tmp.data(), e.preload + m_d0[k], e.preload + d).force - e.static_force);
      subtract_row(m_g, e.row, f);
      p_mount += f * v;
    }
    m_md.finish(ys, load, m_g, p_mount, dy);
  }

  /// One accepted step ending at most at t_stop (and at the first axis reversal). `observe` is
  /// called with the step's dense output before the laws are committed (so rhs() evaluates
  /// inside the step). Returns false on failure (status in `failure`).
  template <class Observe>
  bool advance(double t_stop, double h_max, long max_attempts, const Observe& observe, TransientStatus& failure) {
    double h = m_h > 0.0 ? m_h : std::min(h_max, t_stop - m_t);
    while (true) {
      if (++m_attempts > max_attempts) {
        failure = TransientStatus::TooManySteps;
        return false;
      }
      h = std::min(h, h_max);
      bool hits = false;
      if (m_t + h >= t_stop - 1e-13 * std::max(std::abs(t_stop), h)) {
        h = t_stop - m_t;
        hits = true;
      }
      if (!(h > 1e-15 * std::max(1.0, std::abs(m_t))) && !hits) {
        failure = TransientStatus::IntegrationFailed;
        return false;
      }
      if (!(h > 0.0)) {  // already at the stop
        m_t = t_stop;
        return true;
      }
      trial(h);
      const double en = error_norm();
      if (!std::isfinite(en) || en > 1.0) {
        ++m_stats.rejected;
        h *= std::isfinite(en) ? std::max(0.2, 0.9 * std::pow(en, -0.2)) : 0.2;
        continue;
      }
      const double h_next = h * std::min(5.0, std::max(0.2, 0.9 * std::pow(std::max(en, 1e-10), -0.2)));
      const bool cut = locate_reversals(h);
      if (cut) hits = false;
      // Accept the trial of length h (m_y1, m_stages).
      m_dense.set(m_t, h, m_y, m_y1, m_stages);
      observe(m_dense, m_t, m_t + h);
      for (std::size_t k = 0; k < m_md.axes.size(); ++k) {
        const auto& e = m_md.axes[k];
        const double d1 = dot_row(e.row, m_y1.data());
        e.law->step(m_S.data() + e.offset, e.preload + m_d0[k], e.preload + d1);
        m_d0[k] = d1;
      }
      m_y = m_y1;
      m_t = hits ? t_stop : m_t + h;
      m_zdd_end = m_stages.k[6];
      ++m_stats.accepted;
      for (std::size_t i = 0; i < 2 * m_n; ++i) m_scale[i] = std::max(m_scale[i], std::abs(m_y[i]));
      for (double v : m_y)
        if (!std::isfinite(v)) {
          failure = TransientStatus::IntegrationFailed;
          return false;
        }
      // After a cut (reversal or breakpoint) the next step need not be as short as this one.
      m_h = cut ? std::max(h, h_next) : (hits ? std::max(h_next, m_h) : h_next);
      return true;
    }
  }

  /// z'' at the end of the last accepted step (the stage k7 of the step).
  const State& derivative_at_end() const { return m_zdd_end; }

  /// Stored energy of every axis relative to the start (NaN when a law is not of the Masing family).
  double stored_energy() const {
    double e = 0.0;
    for (std::size_t k = 0; k < m_md.axes.size(); ++k) {
      const auto& a = m_md.axes[k];
      if (!a.masing) return std::numeric_limits<double>::quiet_NaN();
      const double d = dot_row(a.row, m_y.data());
      e += a.count * (masing_energy(*a.masing, m_S.data() + a.offset, a.preload + d) -
                      masing_energy(*a.masing, m_S0.data() + a.offset, a.preload) - a.static_force * d);
    }
    return e;
  }

  /// Kinetic energy of the relative motion z'^T M z' / 2.
  double kinetic_energy() const { return m_md.kinetic_energy(m_y); }
  /// Elastic energy of the carrier's own stiffness z^T K z / 2 (0 for a rigid body).
  double elastic_energy() const { return m_md.elastic_energy(m_y); }
  /// The quadratures W_in, W_visc, W_mount at the last step end.
  double input_work() const { return m_y[2 * m_n]; }
  double viscous_work() const { return m_y[2 * m_n + 1]; }
  double mount_work() const { return m_y[2 * m_n + 2]; }

 private:
  void trial(double h) {
    rhs(m_t, m_y, m_stages.k[0]);
    auto f = [this](double ts, const State& ys, State& dy) { rhs(ts, ys, dy); };
    numerics::dopri5_step(f, m_t, m_y, h, m_stages, m_y1, m_err);
    m_stats.evaluations += 7;
  }

  double error_norm() const {
    double en = 0.0;
    for (std::size_t i = 0; i < 2 * m_n; ++i)
      en = std::max(en, std::abs(m_err[i]) / (m_rtol * (std::max(std::abs(m_y[i]), std::abs(m_y1[i])) + m_scale[i])));
    return en;
  }

  // Does axis k reverse within the trial ending at m_y1? (sign change of its rate, or a start at
  // rest moving against the displacement it made)
  bool reverses(std::size_t k, double vfloor) const {
    const auto& e = m_md.axes[k];
    const double v0 = dot_row(e.row, m_y.data() + m_n), v1 = dot_row(e.row, m_y1.data() + m_n);
    if (std::max(std::abs(v0), std::abs(v1)) <= vfloor) return false;
    if (v0 > 0.0) return v1 < 0.0;
    if (v0 < 0.0) return v1 > 0.0;
    const double dd = dot_row(e.row, m_y1.data()) - dot_row(e.row, m_y.data());
    return v1 * dd < 0.0;
  }

  // Cuts the accepted trial back to the first reversal of any axis; m_y1/m_stages hold the trial of
  // the (possibly shorter) h on return. True when a reversal ends the step.
  bool locate_reversals(double& h) {
    double vmax = 0.0;
    for (const auto& e : m_md.axes)
      vmax = std::max({vmax, std::abs(dot_row(e.row, m_y.data() + m_n)), std::abs(dot_row(e.row, m_y1.data() + m_n))});
    m_vmax_seen = std::max(m_vmax_seen, vmax);
    const double vfloor = m_md.reversal_velocity_floor() * m_vmax_seen;
    std::vector<char>& ending = m_ending;
    ending.assign(m_md.axes.size(), 0);
    bool cut = false;
    const double h_full = h;
    const double tol = 1e-13 * std::max(h_full, 1e-300);
    for (int round = 0; round < 64; ++round) {
      long first = -1;
      for (std::size_t k = 0; k < m_md.axes.size(); ++k)
        if (!ending[k] && reverses(k, vfloor)) {
          first = static_cast<long>(k);
          break;
        }
      if (first < 0) break;
      const std::size_t k = static_cast<std::size_t>(first);
      const auto& row = m_md.axes[k].row;
      // Illinois on the step length: g(c) = B_k z'(t + c), each trial from the committed states.
      double a = 0.0, ga = dot_row(row, m_y.data() + m_n), b = h, gb = dot_row(row, m_y1.data() + m_n);
      if (ga == 0.0) ga = -gb * 1e-300;  // a start at rest: the root is inside (0, h)
      int side = 0;
      for (int it = 0; it < 200 && (b - a) > tol; ++it) {
        double c = (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b)) c = 0.5 * (a + b);
        trial(c);
        const double gc = dot_row(row, m_y1.data() + m_n);
        if (gc == 0.0) {
          a = b = c;
          break;
        }
        if ((gc < 0.0) == (ga < 0.0)) {
          a = c, ga = gc;
          if (side == -1) gb *= 0.5;
          side = -1;
        } else {
          b = c, gb = gc;
          if (side == 1) ga *= 0.5;
          side = 1;
        }
      }
      if (b < h - 2.0 * tol) {  // an earlier reversal: it ends the step, the others' are later
        std::fill(ending.begin(), ending.end(), 0);
        h = b;
      }
      ending[k] = 1;
      trial(h);
      cut = true;
    }
    if (cut)
      for (char c : ending) m_stats.reversals += c;
    return cut;
  }

  const Md& m_md;
  Forcing m_forcing;
  double m_rtol;
  std::size_t m_n;  // coordinates
  double m_t = 0.0, m_h = 0.0;
  State m_y{}, m_y1{}, m_err{}, m_zdd_end{};
  typename Md::Vector m_g{};
  std::vector<double> m_scale;
  double m_vmax_seen = 0.0;
  std::vector<double> m_S, m_S0, m_tmp, m_d0;
  std::vector<char> m_ending;
  numerics::Dopri5Stages<State> m_stages;
  numerics::Dopri5Dense<State> m_dense;
  IntegratorStats m_stats;
  long m_attempts = 0;
};

/// Accumulates the energy balance error over the step ends.
/// `ke` the energy of the motion (kinetic, and the carrier's own elastic energy).
struct EnergyTracker {
  double largest = 0.0, worst = 0.0;
  void update(double w_in, double ke, double w_visc, double w_mount) {
    largest = std::max({largest, std::abs(w_in), ke, std::abs(w_visc), std::abs(w_mount)});
    worst = std::max(worst, std::abs(w_in - ke - w_visc - w_mount));
  }
};

/// The output sample times and step limits of a shock run; throws std::invalid_argument for a bad
/// pulse or option.
struct ShockTimes {
  double t_end = 0.0, dt = 0.0, h_max = 0.0;
  long n_samples = 0;
};
inline ShockTimes shock_times(const Pulse& pulse, const TransientOptions& o) {
  if (!(o.rtol >= 1e-14 && o.rtol <= 1e-2)) throw std::invalid_argument("rtol must be in [1e-14, 1e-2]");
  if (!(o.duration_s >= 0.0 && std::isfinite(o.duration_s))) throw std::invalid_argument("duration must be >= 0");
  if (!(o.sample_interval_s >= 0.0 && std::isfinite(o.sample_interval_s)))
    throw std::invalid_argument("sample interval must be >= 0");
  ShockTimes st;
  st.t_end = o.duration_s > 0.0 ? o.duration_s : pulse.end_time() + TransientOptions::kDefaultFreeTime_s;
  st.dt = o.sample_interval_s > 0.0 ? o.sample_interval_s : std::min(pulse.end_time() / 200.0, st.t_end / 4096.0);
  st.h_max = o.max_step_s > 0.0 ? o.max_step_s : std::min(pulse.end_time() / 8.0, st.t_end / 64.0);
  st.n_samples = static_cast<long>(std::floor(st.t_end / st.dt * (1.0 + 1e-12))) + 1;
  if (st.n_samples > 50000000) throw std::invalid_argument("too many samples: raise the sample interval");
  return st;
}

/// The shock transient of model md from rest: samples, peaks (over samples and step ends), axis
/// extremes, energy balance. `r.outputs` and `r.axes` (one per md.axes, in order) are set by the
/// caller; value(k, y, dy, a) is output k at the state y with derivative dy and base acceleration
/// a, relative(k) whether it reads the deflection (then dy is not needed).
template <class Result, class Md, class Value>
void integrate_shock(const Md& md, typename Md::Forcing forcing, const Pulse& pulse, const TransientOptions& o,
                     const ShockTimes& st, const Value& value, Result& r) {
  using State = typename Md::State;
  const double t_end = st.t_end, dt = st.dt, h_max = st.h_max;
  const long n_samples = st.n_samples;
  r.values.assign(r.outputs.size(), {});
  r.peak.assign(r.outputs.size(), 0.0);
  r.time_s.reserve(static_cast<std::size_t>(n_samples));
  // Scales: the base velocity change and the displacement it makes over the pulse.
  const double V = std::max(std::abs(pulse.velocity_change()), pulse.peak_m_per_s2 * pulse.end_time() * 1e-3);
  Integrator<Md> in(md, std::move(forcing), o.rtol, V * pulse.end_time(), V);

  std::vector<double> bps = pulse.breakpoints();
  bps.push_back(t_end);
  std::sort(bps.begin(), bps.end());
  std::size_t next_bp = 0;
  long next_sample = 0;
  State ys = md.zero_state(), dy = md.zero_state();
  auto record = [&](double ts, const State& yv, const State& dyv) {
    r.time_s.push_back(ts);
    const double a = pulse.acceleration(ts);
    r.base_accel_m_per_s2.push_back(a);
    for (std::size_t k = 0; k < r.outputs.size(); ++k) {
      const double v = value(k, yv, dyv, a);
      r.values[k].push_back(v);
      r.peak[k] = std::max(r.peak[k], std::abs(v));
    }
  };
  EnergyTracker energy;
  // Sample 0 at rest.
  in.rhs(0.0, in.y(), dy);
  record(0.0, in.y(), dy);
  next_sample = 1;
  TransientStatus failure = TransientStatus::Ok;
  while (in.t() < t_end) {
    while (next_bp < bps.size() && bps[next_bp] <= in.t() * (1.0 + 1e-15) + 1e-300) ++next_bp;
    const double t_stop = next_bp < bps.size() ? bps[next_bp] : t_end;
    const bool ok = in.advance(
        t_stop, h_max, o.max_steps,
        [&](const numerics::Dopri5Dense<State>& dense, double t0, double t1) {
          while (next_sample < n_samples) {
            const double ts = static_cast<double>(next_sample) * dt;
            if (ts > t1 * (1.0 + 1e-14)) break;
            dense(std::max(ts, t0), ys);
            in.rhs(ts, ys, dy);
            record(ts, ys, dy);
            ++next_sample;
          }
        },
        failure);
    if (!ok) {
      r.status = failure;
      r.message = fmt::format("{} at t = {:g} s", to_string(failure), in.t());
      break;
    }
    const State& y = in.y();
    for (std::size_t k = 0; k < md.axes.size(); ++k) {
      const double dk = dot_row(md.axes[k].row, y.data());
      r.axes[k].max_m = std::max(r.axes[k].max_m, dk);
      r.axes[k].min_m = std::min(r.axes[k].min_m, dk);
    }
    // Peaks at the step end (z'' from the step's last stage).
    const State& de = in.derivative_at_end();
    const double a = pulse.acceleration(in.t());
    for (std::size_t k = 0; k < r.outputs.size(); ++k) r.peak[k] = std::max(r.peak[k], std::abs(value(k, y, de, a)));
    energy.update(in.input_work(), in.kinetic_energy() + in.elastic_energy(), in.viscous_work(), in.mount_work());
  }
  r.end_time_s = in.t();
  r.stats = in.stats();
  r.energy.input_J = in.input_work();
  r.energy.viscous_J = in.viscous_work();
  r.energy.mount_work_J = in.mount_work();
  r.energy.kinetic_J = in.kinetic_energy();
  r.energy.elastic_J = in.elastic_energy();
  r.energy.stored_J = in.stored_energy();
  r.energy.hysteretic_J = r.energy.mount_work_J - r.energy.stored_J;
  r.energy.relative_error = energy.largest > 0.0 ? energy.worst / energy.largest : 0.0;
  if (r.ok()) r.message = "integrated";
}

}  // namespace wri::transient::detail
