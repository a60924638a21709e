#include "wri/transient/body_transient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <fmt/core.h>

#include "wri/core/masing.hpp"
#include "wri/core/numerics/ode.hpp"
#include "hysteretic_integrator.hpp"

namespace wri::transient {

const char* to_string(TransientStatus s) noexcept {
  switch (s) {
    case TransientStatus::Ok: return "ok";
    case TransientStatus::IntegrationFailed: return "integration_failed";
    case TransientStatus::TooManySteps: return "too_many_steps";
  }
  return "unknown";
}

const char* to_string(PeriodicStatus s) noexcept {
  switch (s) {
    case PeriodicStatus::Converged: return "converged";
    case PeriodicStatus::NotConverged: return "not_converged";
    case PeriodicStatus::IntegrationFailed: return "integration_failed";
  }
  return "unknown";
}

std::string AxisExtremes::label() const {
  if (!name.empty()) return name;
  return fmt::format("mount:{}.{}", mount, mount_axis_name(axis));
}

BodySystem single_axis_body(const System& system) {
  BodySystem b;
  b.name = system.name;
  b.body.mass_kg = system.mass_kg;
  const double r2 = 0.01;  // (0.1 m)^2: any positive inertia; nothing makes the body rotate
  for (int i = 0; i < 3; ++i) b.body.inertia_kg_m2[i][i] = system.mass_kg * r2;
  Mount m;
  m.name = "isolators";
  m.axes = {Vec3{0.0, 0.0, 1.0}, Vec3{1.0, 0.0, 0.0}, Vec3{0.0, 1.0, 0.0}};
  m.models = {system.isolator, nullptr, nullptr};
  m.viscous_Ns_per_m = {system.viscous_Ns_per_m, 0.0, 0.0};
  m.structural_loss_N_per_m = {system.structural_loss_N_per_m, 0.0, 0.0};
  b.mounts.push_back(m);
  return b;
}

namespace {

// y = (z[6], z'[6], W_in, W_visc, W_mount)
constexpr std::size_t kN = 15;
using State = std::array<double, kN>;

double dot6(const Vec6& a, const double* b) { return detail::dot_row(a, b); }

using AxisLaw = detail::AxisLawT<Vec6>;

/// Excitation at time t: base acceleration (a 3-vector) and the generalised load at the CG.
using Forcing = std::function<void(double, Vec3&, Vec6&)>;

/// The rigid body as the integrator's model (hysteretic_integrator.hpp): six coordinates, the
/// mass m and inertia I, the dashpots' C, the base's inertia load -m q_b''.
struct Model {
  using State = transient::State;
  using Vector = Vec6;
  using Forcing = transient::Forcing;
  struct Load {
    Vec3 ab{};
    Vec6 F{};
  };

  const BodySystem* body = nullptr;
  double m = 0.0;
  Mat3 I{}, Iinv{};
  Mat6 C{};
  std::vector<AxisLaw> axes;
  std::size_t state_size = 0, max_law_state = 0;
  double radius = 1.0;  // radius of gyration, for scaling rotations

  std::size_t coordinates() const { return 6; }
  State zero_state() const { return State{}; }
  Vec6 zero_load() const { return Vec6{}; }
  double coordinate_scale(std::size_t i) const { return i < 3 ? 1.0 : 1.0 / radius; }
  void begin(double t, const Forcing& forcing, Load& load, Vec6& g) const {
    forcing(t, load.ab, load.F);
    g = load.F;
  }
  void finish(const State& ys, const Load& load, Vec6& g, double p_mount, State& dy) const {
    double p_visc = 0.0;
    for (int i = 0; i < 6; ++i) {
      double cv = 0.0;
      for (int j = 0; j < 6; ++j) cv += C[i][j] * ys[6 + j];
      g[i] -= cv;
      p_visc += ys[6 + i] * cv;
    }
    double p_in = 0.0;
    for (int i = 0; i < 6; ++i) p_in += ys[6 + i] * load.F[i];
    for (int i = 0; i < 3; ++i) {
      g[i] -= m * load.ab[i];
      p_in -= m * ys[6 + i] * load.ab[i];
    }
    for (int i = 0; i < 6; ++i) dy[i] = ys[6 + i];
    for (int i = 0; i < 3; ++i) dy[6 + i] = g[i] / m;
    for (int i = 0; i < 3; ++i) dy[9 + i] = Iinv[i][0] * g[3] + Iinv[i][1] * g[4] + Iinv[i][2] * g[5];
    dy[12] = p_in;
    dy[13] = p_visc;
    dy[14] = p_mount;
  }
  double kinetic_energy(const State& y) const {
    double e = 0.0;
    for (int i = 0; i < 3; ++i) e += m * y[6 + i] * y[6 + i];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e += y[9 + i] * I[i][j] * y[9 + j];
    return 0.5 * e;
  }
  double elastic_energy(const State&) const { return 0.0; }
  double reversal_velocity_floor() const { return kReversalVelocityFloor; }
};

Mat3 invert3(const Mat3& a) {
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!(std::isfinite(det) && det > 0.0)) throw std::invalid_argument("the inertia tensor is singular");
  Mat3 r{};
  r[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det;
  r[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
  r[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
  r[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) / det;
  r[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
  r[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
  r[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) / det;
  r[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
  r[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
  return r;
}

Model build_model(const BodySystem& b, double count, double preload) {
  if (!(std::isfinite(b.body.mass_kg) && b.body.mass_kg > 0.0))
    throw std::invalid_argument(fmt::format("body mass must be > 0, got {} kg", b.body.mass_kg));
  Model md;
  md.body = &b;
  md.m = b.body.mass_kg;
  md.I = b.body.inertia_kg_m2;
  md.Iinv = invert3(md.I);
  md.radius = std::max(b.radius_of_gyration(), 1e-6);
  for (std::size_t a = 0; a < b.mounts.size(); ++a) {
    const Mount& mt = b.mounts[a];
    for (int ax = 0; ax < 3; ++ax) {
      const std::string where = fmt::format("mount {} axis {}", mt.name, mount_axis_name(ax));
      if (mt.structural_loss_N_per_m[ax] != 0.0)
        throw std::invalid_argument(
            fmt::format("{}: a structural loss (structural_loss_N_per_m = {:g} N/m) has no time-domain law; this "
                        "system can be solved in the frequency domain only",
                        where, mt.structural_loss_N_per_m[ax]));
      if (!mt.models[ax]) continue;  // no model: the axis carries no force (single_axis_body)
      const HysteresisLaw* law = mt.models[ax]->hysteresis_law();
      if (!law)
        throw std::invalid_argument(
            fmt::format("{}: a {} model has no time-domain law, so it cannot be integrated in "
                        "time",
                        where, mt.models[ax]->kind()));
      AxisLaw e;
      e.row = b.axis_row(a, ax);
      e.law = law;
      e.masing = dynamic_cast<const MasingModel*>(law);
      e.count = count;
      e.preload = preload;
      e.static_force = mt.models[ax]->static_force(preload);
      e.offset = md.state_size;
      e.mount = a;
      e.axis = ax;
      md.state_size += law->state_size();
      md.max_law_state = std::max(md.max_law_state, law->state_size());
      md.axes.push_back(e);
    }
  }
  // C = sum c_e B_e^T B_e over every axis with a dashpot (with or without a model), times count.
  for (std::size_t a = 0; a < b.mounts.size(); ++a)
    for (int ax = 0; ax < 3; ++ax) {
      const double c = b.mounts[a].viscous_Ns_per_m[ax];
      if (c == 0.0) continue;
      const Vec6 r = b.axis_row(a, ax);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) md.C[i][j] += c * r[i] * r[j];
    }
  return md;
}

TransientResult run_shock(const BodySystem& system, const Model& md, const Pulse& pulse, const Vec3& direction,
                          const TransientOptions& o) {
  pulse.validate();
  const Vec3 d = unit_direction(direction, "base direction");
  const detail::ShockTimes st = detail::shock_times(pulse, o);
  TransientResult r;
  r.outputs = o.outputs.empty() ? default_body_outputs(system) : o.outputs;
  std::vector<Vec6> rows;
  for (const BodyOutput& out : r.outputs) rows.push_back(out.row(system));
  // Extremes of every axis (exact at step ends: every extremum is a reversal).
  for (const AxisLaw& e : md.axes) r.axes.push_back({system.mounts[e.mount].name, e.axis, 0.0, 0.0, {}});
  Forcing forcing = [&pulse, d](double t, Vec3& ab, Vec6& F) {
    const double a = pulse.acceleration(t);
    ab = {a * d[0], a * d[1], a * d[2]};
    F = {};
  };
  auto value = [&](std::size_t k, const State& yv, const State& dyv, double a) {
    if (r.outputs[k].is_relative()) return dot6(rows[k], yv.data());
    double v = dot6(rows[k], dyv.data() + 6);  // absolute acceleration: row . (z'' + q_b'')
    for (int i = 0; i < 3; ++i) v += rows[k][i] * a * d[i];
    return v;
  };
  detail::integrate_shock(md, forcing, pulse, o, st, value, r);
  return r;
}

}  // namespace

TransientResult simulate_shock(const BodySystem& system, const Pulse& pulse, const Vec3& base_direction,
                               const TransientOptions& options) {
  const Model md = build_model(system, 1.0, 0.0);
  return run_shock(system, md, pulse, base_direction, options);
}

TransientResult simulate_shock(const System& system, const Pulse& pulse, const TransientOptions& options) {
  system.validate();
  const BodySystem body = single_axis_body(system);
  const Model md = build_model(body, static_cast<double>(system.isolators), system.preload_m);
  TransientOptions o = options;
  if (o.outputs.empty()) {
    o.outputs.push_back(parse_body_output("cg.z", body));
    o.outputs.push_back(parse_body_output("mount:isolators.tc", body));
  }
  return run_shock(body, md, pulse, {0.0, 0.0, 1.0}, o);
}

namespace {

/// The law state of one axis at deflection d0 that is periodic on the closed path
/// d0 -> r_1 -> ... -> r_k -> d0 through the turning points r_i of the last period: the law is rate
/// independent, so cycling it around those points (a few step() calls a cycle, no ODE) finds it.
void settle_axis(const AxisLaw& e, double* s, double d0, const std::vector<double>& turns, std::vector<double>& prev) {
  if (turns.empty()) return;  // no reversal: no closed path to cycle
  const std::size_t n = e.law->state_size();
  prev.resize(n);
  for (int cycle = 0; cycle < 2000; ++cycle) {
    std::copy(s, s + n, prev.begin());
    double u = e.preload + d0;
    for (double r : turns) {
      e.law->step(s, u, e.preload + r);
      u = e.preload + r;
    }
    e.law->step(s, u, e.preload + d0);
    double diff = 0.0, mag = 1e-300;
    for (std::size_t i = 0; i < n; ++i) {
      diff = std::max(diff, std::abs(s[i] - prev[i]));
      mag = std::max(mag, std::abs(s[i]));
    }
    if (diff <= 1e-13 * mag) return;
  }
}

/// Shooting: plain periods go on while the periods they need to the tolerance, predicted from
/// the last contraction, are fewer than this many forward-difference monodromies.
constexpr double kPlainBudget = 2.0;
/// A component whose largest |value| over a period is below this fraction of the response scale
/// is at rest (by symmetry) and not a Newton unknown.
constexpr double kAtRest = 1e-9;

/// One period of the harmonic steady-state search, from t = 0 to T.
struct PeriodRun {
  State end{};
  std::vector<double> law_end;
  std::vector<std::vector<double>> turns;  ///< per axis: the deflections where it reversed, in order
  std::vector<std::complex<double>> c1;    ///< per output: first harmonic of the samples
  std::vector<double> peak;                ///< per output: max |value| over the samples
  std::vector<std::vector<double>> samples;
  std::array<double, 12> zmax{};  ///< max |y_i| over the samples
};

/// Solves the dense system A x = b (n x n, row-major) by Gaussian elimination with partial
/// pivoting. False when a pivot is below 1e-13 of the largest entry.
bool solve_dense(std::vector<double> A, std::vector<double>& b, std::size_t n) {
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
      std::swap(b[c], b[p]);
    }
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      if (f == 0.0) continue;
      for (std::size_t j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
      b[r] -= f * b[c];
    }
  }
  for (std::size_t c = n; c-- > 0;) {
    double v = b[c];
    for (std::size_t j = c + 1; j < n; ++j) v -= A[c * n + j] * b[j];
    b[c] = v / A[c * n + c];
  }
  return true;
}

}  // namespace

PeriodicResult periodic_response(const BodySystem& system, const BodyExcitation& excitation, double frequency_hz,
                                 const PeriodicOptions& o) {
  excitation.validate();
  if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0))
    throw std::invalid_argument(fmt::format("frequency must be finite and > 0, got {} Hz", frequency_hz));
  if (o.samples_per_period < 8) throw std::invalid_argument("samples_per_period must be >= 8");
  if (!(o.rtol >= 1e-14 && o.rtol <= 1e-2)) throw std::invalid_argument("rtol must be in [1e-14, 1e-2]");
  if (!(o.periodicity_tolerance > 0.0 && o.periodicity_tolerance < 1.0))
    throw std::invalid_argument("periodicity_tolerance must be in (0, 1)");
  if (o.max_periods < 1) throw std::invalid_argument("max_periods must be >= 1");
  if (!o.initial_state.empty() && o.initial_state.size() != 12)
    throw std::invalid_argument(
        fmt::format("initial_state must be empty or 12 values (z then z'), got {}", o.initial_state.size()));
  for (double v : o.initial_state)
    if (!std::isfinite(v)) throw std::invalid_argument("initial_state must be finite");
  const Model md = build_model(system, 1.0, 0.0);
  const double w = 2.0 * M_PI * frequency_hz, T = 1.0 / frequency_hz;
  // Base displacement y_b = Y d cos(w t) (Y real), so y_b'' = -w^2 Y d cos(w t); loads f cos(w t).
  const Vec6 Yb = excitation.base_motion(w);
  const Vec6 L = excitation.load_vector(system.body.cg_m);
  Forcing forcing = [&](double t, Vec3& ab, Vec6& F) {
    const double c = std::cos(w * t);
    for (int i = 0; i < 3; ++i) ab[i] = -w * w * Yb[i] * c;
    for (int i = 0; i < 6; ++i) F[i] = L[i] * c;
  };
  double Ymag = std::hypot(Yb[0], Yb[1], Yb[2]);
  double Fmag = 0.0;
  for (double v : L) Fmag = std::max(Fmag, std::abs(v));
  // Displacement scale: the base amplitude, or the load over the stuck stiffness's order m w^2.
  const double D = std::max(Ymag, Fmag / (md.m * w * w));
  detail::Integrator<Model> in(md, forcing, o.rtol, D, w * D);

  PeriodicResult r;
  r.frequency_hz = frequency_hz;
  const std::vector<BodyOutput> outputs = o.outputs.empty() ? default_body_outputs(system) : o.outputs;
  std::vector<Vec6> rows;
  for (const BodyOutput& out : outputs) rows.push_back(out.row(system));
  const int N = o.samples_per_period;
  const long max_attempts = 2000000L * o.max_periods;
  TransientStatus failure = TransientStatus::Ok;

  // One period from (y0, S0) at t = 0: the end state, the law states, every axis's turning points
  // and the samples of the outputs.
  auto run_period = [&](const State& y0, const std::vector<double>& S0, PeriodRun& pr) {
    in.restart(y0, S0);
    pr.c1.assign(outputs.size(), {0.0, 0.0});
    pr.peak.assign(outputs.size(), 0.0);
    pr.samples.assign(outputs.size(), std::vector<double>(static_cast<std::size_t>(N)));
    pr.zmax.fill(0.0);
    pr.turns.assign(md.axes.size(), {});
    std::vector<double> dprev(md.axes.size()), dir(md.axes.size(), 0.0);
    for (std::size_t k = 0; k < md.axes.size(); ++k) dprev[k] = dot6(md.axes[k].row, y0.data());
    State ys{};
    auto sample = [&](const State& yv, int k) {
      const double ph = 2.0 * M_PI * k / N;
      const std::complex<double> e(std::cos(ph), -std::sin(ph));
      const double cb = std::cos(ph);
      for (std::size_t j = 0; j < rows.size(); ++j) {
        double v = dot6(rows[j], yv.data());
        if (!outputs[j].is_relative()) v += dot6(rows[j], Yb.data()) * cb;  // absolute: z + q_b
        pr.c1[j] += 2.0 / N * v * e;
        pr.peak[j] = std::max(pr.peak[j], std::abs(v));
        pr.samples[j][static_cast<std::size_t>(k)] = v;
      }
      for (int i = 0; i < 12; ++i) pr.zmax[i] = std::max(pr.zmax[i], std::abs(yv[i]));
    };
    sample(y0, 0);
    int next = 1;  // sample k at k T / N, k = 0 .. N - 1
    while (in.t() < T * (1.0 - 1e-15)) {
      const bool ok = in.advance(
          T, T / 16.0, max_attempts,
          [&](const numerics::Dopri5Dense<State>& dense, double, double t1) {
            while (next < N) {
              const double ts = next * T / N;
              if (ts > t1) break;
              dense(ts, ys);
              sample(ys, next);
              ++next;
            }
          },
          failure);
      if (!ok) return false;
      // Turning points: every extremum of a deflection is a located reversal, so a step end.
      for (std::size_t k = 0; k < md.axes.size(); ++k) {
        const double d = dot6(md.axes[k].row, in.y().data());
        const double inc = d - dprev[k];
        if (inc != 0.0) {
          if (dir[k] != 0.0 && (inc > 0.0) != (dir[k] > 0.0)) pr.turns[k].push_back(dprev[k]);
          dir[k] = inc;
        }
        dprev[k] = d;
      }
    }
    pr.end = in.y();
    pr.law_end = in.law_states();
    return true;
  };
  // Scaled period-to-period change of (z, z'): translations and rotations x radius together,
  // relative to the period's largest |z|, and w times it for z'.
  auto scale_of = [&](const std::array<double, 12>& zmax) {
    double zs = 0.0;
    for (int i = 0; i < 6; ++i) zs = std::max(zs, zmax[i] * (i < 3 ? 1.0 : md.radius));
    return std::max(zs, 1e-300);
  };
  auto unit = [&](int i, double zs) { return zs / ((i % 6 < 3 ? 1.0 : md.radius) * (i < 6 ? 1.0 : 1.0 / w)); };
  auto change_of = [&](const State& a, const State& b, double zs) {
    double c = 0.0;
    for (int i = 0; i < 12; ++i) c = std::max(c, std::abs(b[i] - a[i]) / unit(i, zs));
    return c;
  };
  auto finish = [&](const PeriodRun& pr) {
    for (std::size_t j = 0; j < outputs.size(); ++j)
      r.outputs.push_back({outputs[j], pr.c1[j], pr.peak[j], pr.samples[j]});
    r.stats = in.stats();
  };
  auto failed = [&]() {
    r.status = PeriodicStatus::IntegrationFailed;
    r.message = fmt::format("{} in period {}", to_string(failure), r.periods);
    r.stats = in.stats();
    return r;
  };

  // Start: rest, or the given state with every law loaded monotonically to its deflection.
  State y{};
  if (!o.initial_state.empty())
    for (int i = 0; i < 12; ++i) y[i] = o.initial_state[static_cast<std::size_t>(i)];
  std::vector<double> S = in.law_states();
  for (std::size_t k = 0; k < md.axes.size(); ++k) {
    const AxisLaw& e = md.axes[k];
    e.law->step(S.data() + e.offset, e.preload, e.preload + dot6(e.row, y.data()));
  }
  std::vector<double> prev;
  // The law states at the start y as if the period that led there were periodic: settled on its
  // turning points at their deflection in y0, then moved monotonically to that in y.
  auto settle = [&](std::vector<double>& St, const State& y_from, const State& y_to,
                    const std::vector<std::vector<double>>& turns) {
    for (std::size_t k = 0; k < md.axes.size(); ++k) {
      const AxisLaw& e = md.axes[k];
      const double d0 = dot6(e.row, y_from.data()), d1 = dot6(e.row, y_to.data());
      settle_axis(e, St.data() + e.offset, d0, turns[k], prev);
      e.law->step(St.data() + e.offset, e.preload + d0, e.preload + d1);
    }
  };

  PeriodRun pr;
  if (o.method == PeriodicMethod::Plain) {
    for (int p = 1; p <= o.max_periods; ++p) {
      if (!run_period(y, S, pr)) return failed();
      r.periods = p;
      r.change = change_of(y, pr.end, scale_of(pr.zmax));
      y = pr.end;
      S = pr.law_end;
      if (p >= 2 && r.change <= o.periodicity_tolerance) {
        r.status = PeriodicStatus::Converged;
        r.message = "periodic";
        break;
      }
    }
    if (r.status != PeriodicStatus::Converged)
      r.message = fmt::format("period-to-period change {:.3g} after {} periods", r.change, r.periods);
    finish(pr);
    return r;
  }

  // Shooting, first the plain periods: the first with the laws then settled on its turning
  // points (which wipes a virgin start), then the laws carried on, for at least transient_periods
  // and for as long as the contraction predicts convergence within kPlainBudget monodromies
  // (hysteresis damps strongly: then a plain run is the fastest way to the orbit).
  const int transient = std::max(1, std::min(o.transient_periods, o.max_periods));
  double last_change = std::numeric_limits<double>::infinity();
  for (int p = 1; r.periods < o.max_periods; ++p) {
    std::vector<double> S0 = S;
    if (!run_period(y, S, pr)) return failed();
    ++r.periods;
    r.change = change_of(y, pr.end, scale_of(pr.zmax));
    if (r.change <= o.periodicity_tolerance) {
      r.status = PeriodicStatus::Converged;
      r.message = "periodic";
      finish(pr);
      return r;
    }
    // Go on while the periods the contraction of the last one predicts to the tolerance cost less
    // than kPlainBudget forward-difference monodromies (one period per moving component and one).
    int moving = 0;
    for (int i = 0; i < 12; ++i) moving += pr.zmax[i] > kAtRest * unit(i, scale_of(pr.zmax)) ? 1 : 0;
    const double ratio = r.change / last_change;
    const bool more = p < transient || (ratio < 1.0 && std::log(o.periodicity_tolerance / r.change) / std::log(ratio) <=
                                                           kPlainBudget * (moving + 1));
    last_change = r.change;
    if (p == 1 || !more) {
      settle(S0, y, pr.end, pr.turns);
      S = std::move(S0);
    } else {
      S = pr.law_end;
    }
    y = pr.end;
    if (!more) break;
  }
  double zs = scale_of(pr.zmax);
  // Unknowns: the components that move (a component at rest by symmetry stays at rest).
  std::vector<int> act;
  for (int i = 0; i < 12; ++i)
    if (pr.zmax[i] > kAtRest * unit(i, zs)) act.push_back(i);
  const std::size_t n = act.size();
  std::vector<double> J(n * n), F(n), F_acc(n), step(n);
  State y_acc = y;
  std::vector<double> S_acc = S;
  std::vector<std::vector<double>> turns_acc;
  double res_acc = 0.0;
  bool have_acc = false, broyden_ok = false;
  int halvings = 0, relaxations = 0;
  const double h_fd = 1e-6;
  constexpr int kHalvings = 1;      // backtracking steps before relaxing
  constexpr int kRelaxPeriods = 8;  // plain periods of the first relaxation (then doubling)
  auto move = [&](std::vector<double>& St, const State& y_from, const State& y_to,
                  const std::vector<std::vector<double>>& turns) {
    for (std::size_t k = 0; k < md.axes.size(); ++k) {
      const AxisLaw& e = md.axes[k];
      const double d0 = dot6(e.row, y_from.data()), d1 = dot6(e.row, y_to.data());
      e.law->step(St.data() + e.offset, e.preload + d0, e.preload + d1);
      settle_axis(e, St.data() + e.offset, d1, turns[k], prev);
    }
  };
  while (true) {
    if (r.periods >= o.max_periods) break;
    if (!run_period(y, S, pr)) return failed();
    ++r.periods;
    ++r.iterations;
    zs = std::max(zs, scale_of(pr.zmax));
    const double res = change_of(y, pr.end, zs);
    r.change = res;
    if (res <= o.periodicity_tolerance) {
      r.status = PeriodicStatus::Converged;
      r.message = "periodic";
      break;
    }
    if (n == 0) break;
    if (have_acc && res > res_acc) {
      if (halvings < kHalvings) {  // backtrack: half the last step from the last accepted start
        ++halvings;
        y = y_acc;
        for (std::size_t a = 0; a < n; ++a) {
          step[a] *= 0.5;
          y[act[a]] += step[a] * unit(act[a], zs);
        }
        S = S_acc;
        move(S, y_acc, y, turns_acc);
        broyden_ok = false;
        continue;
      }
      // No progress (a kink of the period map, or a far start): let the physics settle for a
      // while from the last accepted start, then start again.
      y = y_acc;
      S = S_acc;
      const int relax = std::min(kRelaxPeriods << std::min(relaxations, 4), o.max_periods - r.periods);
      for (int p = 0; p < relax; ++p) {
        if (!run_period(y, S, pr)) return failed();
        ++r.periods;
        y = pr.end;
        S = pr.law_end;
      }
      ++relaxations;
      have_acc = broyden_ok = false;
      halvings = 0;
      continue;
    }
    halvings = 0;
    for (std::size_t a = 0; a < n; ++a) F[a] = (pr.end[act[a]] - y[act[a]]) / unit(act[a], zs);
    if (broyden_ok && res < 0.5 * res_acc) {
      // Broyden update of the Jacobian of F(y0) = y(T) - y0 (scaled).
      std::vector<double> dy(n);
      double dd = 0.0;
      for (std::size_t a = 0; a < n; ++a) {
        dy[a] = (y[act[a]] - y_acc[act[a]]) / unit(act[a], zs);
        dd += dy[a] * dy[a];
      }
      if (dd > 0.0)
        for (std::size_t i = 0; i < n; ++i) {
          double u = F[i] - F_acc[i];
          for (std::size_t j = 0; j < n; ++j) u -= J[i * n + j] * dy[j];
          for (std::size_t j = 0; j < n; ++j) J[i * n + j] += u * dy[j] / dd;
        }
    } else {
      // Forward differences (the monodromy), the laws moved with each perturbed start.
      const State y1 = pr.end;
      const std::vector<std::vector<double>> turns = pr.turns;
      PeriodRun pp;
      for (std::size_t j = 0; j < n; ++j) {
        State yp = y;
        yp[act[j]] += h_fd * unit(act[j], zs);
        std::vector<double> Sp = S;
        move(Sp, y, yp, turns);
        if (!run_period(yp, Sp, pp)) return failed();
        ++r.periods;
        for (std::size_t i = 0; i < n; ++i)
          J[i * n + j] = (pp.end[act[i]] - y1[act[i]]) / (h_fd * unit(act[i], zs)) - (i == j ? 1.0 : 0.0);
      }
      pr.turns = turns;
    }
    broyden_ok = have_acc = true;
    y_acc = y;
    F_acc = F;
    res_acc = res;
    S_acc = S;
    turns_acc = pr.turns;
    for (std::size_t a = 0; a < n; ++a) step[a] = -F[a];
    if (!solve_dense(J, step, n))
      for (std::size_t a = 0; a < n; ++a) step[a] = F[a];  // singular: a plain period's move
    double len = 0.0;
    for (double v : step) len = std::max(len, std::abs(v));
    if (len > 0.5)  // at most half the response scale
      for (double& v : step) v *= 0.5 / len;
    for (std::size_t a = 0; a < n; ++a) y[act[a]] += step[a] * unit(act[a], zs);
    move(S, y_acc, y, turns_acc);
  }
  if (r.status != PeriodicStatus::Converged)
    r.message = fmt::format("periodicity residual {:.3g} after {} periods ({} Newton iterations)", r.change, r.periods,
                            r.iterations);
  finish(pr);
  return r;
}

}  // namespace wri::transient
