#pragma once
// The Newton core of the iterative amplitude-dependent method on many mount axes, shared by the
// rigid body (body.cpp, 6 coordinates, fixed-size Eigen) and the mounted linear carrier
// (carrier.cpp, n coordinates, dynamic size). With X the coordinates, B_e the row of mount axis e,
// s_e the base motion along it (0 for the body in its relative coordinates) and F0 the rest of the
// load:
//
//   D(a) X = F0 + sum_e k*_e(a_e) s_e B_e^T,   D(a) = D0 + sum_e k*_e(a_e) B_e^T B_e,
//   d_e = B_e X - s_e,   a_e = |d_e|,
//
// D0 holding everything that does not depend on the amplitudes (mass, dashpots, the carrier's own
// stiffness) and F0 the dashpots' share of the base load, j w c_e s_e B_e^T, with the forces. The
// unknowns are s = ln a; R_e(s) = ln max(|d_e|, floor_e) - s_e; the Jacobian
// dR_e/ds_f = Re(conj(d_e) B_e dX/ds_f) / |d_e|^2 - delta_ef with dX/ds_f = -D^-1 B_f^T dk*_f/d(ln a_f) d_f
// (differentiating D X - F0 - sum k* s B^T in a_f gives k*_f' B_f^T (B_f X - s_f) = k*_f' B_f^T d_f).
// Internal to wri::iterative (not installed).
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "wri/core/amplitude_model.hpp"
#include "wri/iterative/body.hpp"

namespace wri::iterative::detail {

using cd = std::complex<double>;

constexpr double kNewtonInf = std::numeric_limits<double>::infinity();
/// Armijo constant of the line search: a step of length lambda is taken when it lowers |R|_2 by at
/// least the fraction kArmijo lambda.
constexpr double kArmijo = 1e-4;
/// Halvings of the Newton step before the line search gives up.
constexpr int kLineSearchHalvings = 20;
/// An axis amplitude above this is a diverged iterate [m] (no isolator deflects by a kilometre).
constexpr double kMaxAmplitude_m = 1e3;

inline bool finite_point(const AmplitudePoint& p) noexcept {
  return std::isfinite(p.k.storage) && std::isfinite(p.k.loss);
}

/// The nonzero coefficients of one mount axis's row B_e (coordinate, value), in coordinate order.
using SparseRow = SparseAxisRow;

/// The pieces of one frequency shared by the evaluations of a solve.
template <int N>
struct Frame {
  using CMat = Eigen::Matrix<cd, N, N>;
  using CVec = Eigen::Matrix<cd, N, 1>;
  double omega = 0.0;
  CVec rhs;           ///< F0
  CMat base;          ///< D0
  std::vector<cd> s;  ///< s_e per axis; empty: every s_e = 0 (nothing added to the load)
};

/// What one evaluation of the amplitudes a = e^s gives: the stiffness, D's factors, X, the
/// deflections and the residual R_e = ln max(|d_e|, floor_e) - s_e.
template <int N>
struct Eval {
  std::vector<double> a, g, r;
  std::vector<AmplitudePoint> k;
  std::vector<cd> d;
  typename Frame<N>::CVec x;
  Eigen::PartialPivLU<typename Frame<N>::CMat> lu;
  double norm2 = kNewtonInf, norm_inf = kNewtonInf;
  SolutionStatus failure = SolutionStatus::Converged;  // ModelFailed / Diverged when it could not evaluate
};

/// The held Jacobian of a continuation (BodyContinuation, CarrierContinuation).
struct ChordLU {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  bool valid = false;
};

/// Evaluates the residual at log amplitudes s (fills ev); false when the model or the solve failed.
/// `Axes` gives axis_stiffness(e, a) (structural loss included) and axis_floor(e).
template <int N, class Axes>
bool evaluate(const Axes& axes, const std::vector<SparseRow>& rows, const Frame<N>& fr, const std::vector<double>& s,
              Eval<N>& ev) noexcept {
  const std::size_t n = rows.size();
  ev.a.resize(n);
  ev.g.resize(n);
  ev.r.resize(n);
  ev.k.resize(n);
  ev.d.resize(n);
  typename Frame<N>::CMat D = fr.base;
  const bool moving = !fr.s.empty();
  typename Frame<N>::CVec rhs;
  if (moving) rhs = fr.rhs;
  for (std::size_t e = 0; e < n; ++e) {
    ev.a[e] = std::exp(s[e]);
    if (!(ev.a[e] <= kMaxAmplitude_m)) {
      ev.failure = SolutionStatus::Diverged;
      return false;
    }
    ev.k[e] = axes.axis_stiffness(e, ev.a[e]);
    if (!finite_point(ev.k[e])) {
      ev.failure = SolutionStatus::ModelFailed;
      return false;
    }
    const cd ke(ev.k[e].k.storage, ev.k[e].k.loss);
    const SparseRow& row = rows[e];
    for (std::size_t p = 0; p < row.index.size(); ++p) {
      const cd kr = ke * row.value[p];
      for (std::size_t q = 0; q < row.index.size(); ++q) D(row.index[p], row.index[q]) += kr * row.value[q];
    }
    if (moving && fr.s[e] != 0.0) {
      const cd ks = ke * fr.s[e];
      for (std::size_t p = 0; p < row.index.size(); ++p) rhs(row.index[p]) += ks * row.value[p];
    }
  }
  ev.lu.compute(D);
  ev.x = ev.lu.solve(moving ? rhs : fr.rhs);
  for (Eigen::Index i = 0; i < ev.x.size(); ++i)
    if (!(std::isfinite(ev.x(i).real()) && std::isfinite(ev.x(i).imag()))) {
      ev.failure = SolutionStatus::Diverged;  // D singular: an undamped resonance
      return false;
    }
  double n2 = 0.0, ninf = 0.0;
  for (std::size_t e = 0; e < n; ++e) {
    cd d = 0.0;
    const SparseRow& row = rows[e];
    for (std::size_t p = 0; p < row.index.size(); ++p) d += row.value[p] * ev.x(row.index[p]);
    if (moving) d -= fr.s[e];
    ev.d[e] = d;
    ev.g[e] = std::abs(d);
    ev.r[e] = std::log(std::max(ev.g[e], axes.axis_floor(e))) - s[e];
    n2 += ev.r[e] * ev.r[e];
    ninf = std::max(ninf, std::abs(ev.r[e]));
  }
  ev.norm2 = std::sqrt(n2);
  ev.norm_inf = ninf;
  ev.failure = SolutionStatus::Converged;
  return true;
}

/// The Jacobian dR/ds at an evaluation; false when the model failed. With W = D^-1 B^T,
/// c_f = -dk*_f/d(ln a_f) d_f and u_e = conj(d_e) B_e / |d_e|^2: dR_e/ds_f = Re(u_e . W_f c_f) - delta_ef.
/// dk*/d(ln a) by a forward difference of relative step h from the model value of the evaluation
/// itself (one extra model call per axis).
template <int N, class Axes>
bool jacobian(const Axes& axes, const std::vector<SparseRow>& rows, const Eval<N>& ev, double h,
              std::vector<typename Frame<N>::CVec>& v, Eigen::MatrixXd& J) noexcept {
  const std::size_t n = rows.size();
  const Eigen::Index size = ev.x.size();
  v.resize(n);
  typename Frame<N>::CVec b(size);
  for (std::size_t f = 0; f < n; ++f) {
    const double a = ev.a[f];
    if (a <= axes.axis_floor(f) * (1.0 + h)) {
      v[f].setZero(size);  // held linear below the floor
      continue;
    }
    const AmplitudePoint kp = axes.axis_stiffness(f, a * (1.0 + h));
    if (!finite_point(kp)) return false;
    const double l = std::log1p(h);
    const cd dk_dlna((kp.k.storage - ev.k[f].k.storage) / l, (kp.k.loss - ev.k[f].k.loss) / l);
    const cd cf = -dk_dlna * ev.d[f];
    b.setZero(size);
    for (std::size_t p = 0; p < rows[f].index.size(); ++p) b(rows[f].index[p]) = rows[f].value[p];
    v[f] = ev.lu.solve(b) * cf;
  }
  const auto ni = static_cast<Eigen::Index>(n);
  J.resize(ni, ni);
  for (std::size_t e = 0; e < n; ++e) {
    const bool held = ev.g[e] <= axes.axis_floor(e);
    const cd ue = held ? 0.0 : std::conj(ev.d[e]) / (ev.g[e] * ev.g[e]);
    const SparseRow& row = rows[e];
    const std::size_t nr = row.index.size();
    // u_e's nonzero coefficients once per row (at most N of them), not once per column f.
    cd u[static_cast<std::size_t>(N > 0 ? N : 1)];
    const bool small = N > 0 && nr <= static_cast<std::size_t>(N);
    if (small && !held)
      for (std::size_t p = 0; p < nr; ++p) u[p] = ue * row.value[p];
    for (std::size_t f = 0; f < n; ++f) {
      double x = 0.0;
      if (!held)
        for (std::size_t p = 0; p < nr; ++p) {
          const cd up = small ? u[p] : ue * row.value[p];
          const cd w = v[f](row.index[p]);
          x += up.real() * w.real() - up.imag() * w.imag();
        }
      J(static_cast<Eigen::Index>(e), static_cast<Eigen::Index>(f)) = x - (e == f ? 1.0 : 0.0);
    }
  }
  return true;
}

/// How a Newton solve ended: its last evaluation, status, iterations and saddle-node sign.
template <int N>
struct NewtonEnd {
  Eval<N> ev;
  SolutionStatus status = SolutionStatus::NotConverged;
  int iterations = 0;
  bool stable = false;
  bool evaluated = false;  ///< false: the start could not be evaluated (ev.failure says why)
};

/// Newton's method with the chord of `chord` tried first (BodySolver::solve_from describes it).
/// `floor` per axis; `chord_contraction` BodySolver::kChordContraction.
template <int N, class Axes>
NewtonEnd<N> newton(const Axes& axes, const std::vector<SparseRow>& rows, const Frame<N>& fr, const BodyOptions& opt,
                    const std::vector<double>& start_m, ChordLU* chord, double chord_contraction) noexcept {
  NewtonEnd<N> out;
  const std::size_t n = rows.size();
  std::vector<double> s(n), trial(n);
  for (std::size_t e = 0; e < n; ++e) {
    const double a = start_m[e];
    const double fl = axes.axis_floor(e);
    s[e] = std::log(std::isfinite(a) && a > fl ? std::min(a, 0.1 * kMaxAmplitude_m) : fl);
  }
  Eval<N>& ev = out.ev;
  Eval<N> tr;
  Eigen::MatrixXd J;
  Eigen::VectorXd step(static_cast<Eigen::Index>(n));
  if (!evaluate(axes, rows, fr, s, ev)) {
    out.status = ev.failure;
    return out;
  }
  out.evaluated = true;
  const double h = opt.derivative_step;
  int it = 0;
  std::vector<typename Frame<N>::CVec> work;
  Eigen::PartialPivLU<Eigen::MatrixXd> local;
  Eigen::PartialPivLU<Eigen::MatrixXd>& jlu = chord ? chord->lu : local;
  bool have_lu = chord && chord->valid && jlu.rows() == static_cast<Eigen::Index>(n);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(n));
  for (;; ++it) {
    if (ev.norm_inf <= opt.tolerance) {
      out.status = SolutionStatus::Converged;
      break;
    }
    if (it >= opt.max_iterations) {
      out.status = SolutionStatus::IterationLimit;
      break;
    }
    for (std::size_t e = 0; e < n; ++e) rhs(static_cast<Eigen::Index>(e)) = -ev.r[e];
    if (have_lu) {
      // the chord: the held Jacobian's step, kept when it contracts |R| fast enough
      step = jlu.solve(rhs);
      double biggest = 0.0;
      for (Eigen::Index e = 0; e < step.size(); ++e) biggest = std::max(biggest, std::abs(step(e)));
      if (std::isfinite(biggest)) {
        const double scale = biggest > opt.max_log_step ? opt.max_log_step / biggest : 1.0;
        for (std::size_t e = 0; e < n; ++e) trial[e] = s[e] + scale * step(static_cast<Eigen::Index>(e));
        if (evaluate(axes, rows, fr, trial, tr) && tr.norm2 <= chord_contraction * ev.norm2) {
          std::swap(s, trial);
          std::swap(ev, tr);
          continue;
        }
      }
    }
    if (!jacobian(axes, rows, ev, h, work, J)) {
      out.status = SolutionStatus::ModelFailed;
      break;
    }
    jlu.compute(J);
    have_lu = true;
    step = jlu.solve(rhs);
    double biggest = 0.0;
    for (Eigen::Index e = 0; e < step.size(); ++e) {
      if (!std::isfinite(step(e))) {
        biggest = kNewtonInf;
        break;
      }
      biggest = std::max(biggest, std::abs(step(e)));
    }
    if (!std::isfinite(biggest)) {  // a singular Jacobian (exactly at a fold): a fixed-point step instead
      for (std::size_t e = 0; e < n; ++e) step(static_cast<Eigen::Index>(e)) = ev.r[e];
      biggest = ev.norm_inf;
    }
    double lambda = biggest > opt.max_log_step ? opt.max_log_step / biggest : 1.0;
    bool accepted = false;
    for (int k = 0; k <= kLineSearchHalvings; ++k, lambda *= 0.5) {
      for (std::size_t e = 0; e < n; ++e) trial[e] = s[e] + lambda * step(static_cast<Eigen::Index>(e));
      if (evaluate(axes, rows, fr, trial, tr) && tr.norm2 < (1.0 - kArmijo * lambda) * ev.norm2) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      out.status = SolutionStatus::NotConverged;  // no step lowers the residual: a local minimum of |R|
      break;
    }
    std::swap(s, trial);
    std::swap(ev, tr);
  }
  // At a converged point: the Jacobian afresh at the solution (its determinant gives the
  // stability sign at the solution itself, and it is the chord of the next frequency) and one
  // Newton step with it, kept when it does not raise the residual. Chord steps contract |R| as a
  // whole; this step also removes a slowly growing component a stale chord can leave in one
  // direction (an antisymmetric amplitude pattern of a symmetric layout, say).
  if (out.status == SolutionStatus::Converged && jacobian(axes, rows, ev, h, work, J)) {
    jlu.compute(J);
    have_lu = true;
    for (std::size_t e = 0; e < n; ++e) rhs(static_cast<Eigen::Index>(e)) = -ev.r[e];
    step = jlu.solve(rhs);
    bool finite_step = true;
    for (Eigen::Index e = 0; e < step.size(); ++e) finite_step = finite_step && std::isfinite(step(e));
    if (finite_step) {
      for (std::size_t e = 0; e < n; ++e) trial[e] = s[e] + step(static_cast<Eigen::Index>(e));
      if (evaluate(axes, rows, fr, trial, tr) && tr.norm_inf <= ev.norm_inf) {
        std::swap(s, trial);
        std::swap(ev, tr);
      }
    }
  }
  out.iterations = it;
  if (chord) chord->valid = have_lu;
  if (have_lu) {
    const double det = jlu.determinant();
    out.stable = std::isfinite(det) && det != 0.0 && ((det > 0.0) == (n % 2 == 0));
  }
  return out;
}

/// The axis amplitudes of the linear response with axis e at the fixed complex stiffness k[e].
template <int N>
std::vector<double> linear_amplitudes(const std::vector<SparseRow>& rows, const Frame<N>& fr,
                                      const std::vector<cd>& k) noexcept {
  const std::size_t n = rows.size();
  std::vector<double> a(n, 0.0);
  typename Frame<N>::CMat D = fr.base;
  typename Frame<N>::CVec rhs = fr.rhs;
  for (std::size_t e = 0; e < n; ++e) {
    const SparseRow& row = rows[e];
    for (std::size_t p = 0; p < row.index.size(); ++p)
      for (std::size_t q = 0; q < row.index.size(); ++q)
        D(row.index[p], row.index[q]) += k[e] * row.value[p] * row.value[q];
    if (!fr.s.empty() && fr.s[e] != 0.0)
      for (std::size_t p = 0; p < row.index.size(); ++p) rhs(row.index[p]) += k[e] * fr.s[e] * row.value[p];
  }
  const typename Frame<N>::CVec x = D.partialPivLu().solve(rhs);
  for (std::size_t e = 0; e < n; ++e) {
    cd d = 0.0;
    const SparseRow& row = rows[e];
    for (std::size_t p = 0; p < row.index.size(); ++p) d += row.value[p] * x(row.index[p]);
    if (!fr.s.empty()) d -= fr.s[e];
    a[e] = std::abs(d);  // not finite at an undamped resonance: the solve starts that axis at its floor
  }
  return a;
}

// ---- several starts and continuation over a grid, for any solver with the BodySolver shape ----

inline double largest(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, v);
  return m;
}

/// The same solution: max_e |a_e - b_e| <= kDistinct max_e max(a_e, b_e).
template <class Solution>
bool same_solution(const Solution& x, const Solution& y, double distinct) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t e = 0; e < x.axis_amplitude_m.size(); ++e) {
    diff = std::max(diff, std::abs(x.axis_amplitude_m[e] - y.axis_amplitude_m[e]));
    scale = std::max({scale, x.axis_amplitude_m[e], y.axis_amplitude_m[e]});
  }
  return diff <= distinct * scale;
}

/// Adds `s` to the point's solutions unless it is there already; keeps converged ones first.
template <class Point, class Solution>
void merge(Point& p, Solution s) {
  if (s.converged()) {
    for (const Solution& x : p.solutions)
      if (x.converged() && same_solution(x, s, Point::kDistinct)) return;
    // an unconverged placeholder gives way to a converged solution
    p.solutions.erase(
        std::remove_if(p.solutions.begin(), p.solutions.end(), [](const Solution& x) { return !x.converged(); }),
        p.solutions.end());
    p.solutions.push_back(std::move(s));
  } else if (p.solutions.empty()) {
    p.solutions.push_back(std::move(s));
  } else if (!p.solutions.front().converged() && s.residual < p.solutions.front().residual) {
    p.solutions.front() = std::move(s);
  }
}

template <class Point>
void finish_point(Point& p) {
  using Solution = typename decltype(p.solutions)::value_type;
  std::stable_sort(p.solutions.begin(), p.solutions.end(), [](const Solution& x, const Solution& y) {
    return largest(x.axis_amplitude_m) < largest(y.axis_amplitude_m);
  });
  int converged = 0;
  for (const Solution& s : p.solutions) converged += s.converged() ? 1 : 0;
  p.multiple = converged > 1;
}

/// Several starts (every axis stuck, slipping, their geometric mean): the distinct solutions.
template <class Point, class Solver, class Excitation>
Point several_starts(const Solver& solver, const Excitation& excitation, double frequency_hz) noexcept {
  Point p;
  p.frequency_hz = frequency_hz;
  const std::vector<double> stuck = solver.linear_start(excitation, frequency_hz, StiffnessState::Stuck);
  const std::vector<double> slip = solver.linear_start(excitation, frequency_hz, StiffnessState::Slipping);
  std::vector<double> mean(stuck.size());
  for (std::size_t e = 0; e < mean.size(); ++e) mean[e] = std::sqrt(stuck[e] * slip[e]);
  for (const std::vector<double>* start : {&stuck, &slip, static_cast<const std::vector<double>*>(&mean)})
    merge(p, solver.solve_from(excitation, frequency_hz, *start));
  finish_point(p);
  return p;
}

/// One continuation pass over the grid in the order given by `order`; writes each point's solution.
template <class Chord, class Solver, class Excitation, class Point>
bool pass(const Solver& solver, const Excitation& x, const std::vector<double>& grid,
          const std::vector<std::size_t>& order, std::vector<Point>& found, int branch, const BodySweepOptions& o,
          std::size_t& done, std::size_t total) {
  using Solution = typename decltype(found[0].solutions)::value_type;
  std::vector<double> previous, before, start;  // the last two converged amplitude sets
  double f_previous = 0.0, f_before = 0.0;
  Chord chord;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    Solution s;
    bool have = false;
    if (!previous.empty()) {
      // the predictor: ln a extrapolated linearly in ln f from the last two solutions (a secant
      // along the curve), at most a factor e per axis away from the last one
      start = previous;
      if (!before.empty() && f_before != f_previous) {
        const double t = std::log(grid[i] / f_previous) / std::log(f_previous / f_before);
        for (std::size_t e = 0; e < start.size(); ++e) {
          const double lp = std::log(std::max(previous[e], solver.axis_floor(e)));
          const double lb = std::log(std::max(before[e], solver.axis_floor(e)));
          start[e] = std::exp(lp + std::clamp(t * (lp - lb), -1.0, 1.0));
        }
      }
      s = solver.solve_from(x, grid[i], start, &chord);
      have = s.converged();
    }
    if (!have) {
      chord.reset();
      // the first point, or continuation failed (a jump past a fold): the several starts
      Point fresh = solver.solve(x, grid[i]);
      for (Solution& f : fresh.solutions) {
        f.branch = 2;
        merge(found[i], std::move(f));
      }
      // continue from the solution nearest the previous one (the first, with no previous)
      Solution* best = nullptr;
      double best_d = kNewtonInf;
      for (Solution& f : found[i].solutions) {
        if (!f.converged()) continue;
        double dist = 0.0;
        for (std::size_t e = 0; e < f.axis_amplitude_m.size() && !previous.empty(); ++e)
          dist = std::max(dist, std::abs(std::log(std::max(f.axis_amplitude_m[e], solver.axis_floor(e)) /
                                                  std::max(previous[e], solver.axis_floor(e)))));
        if (dist < best_d) {
          best_d = dist;
          best = &f;
        }
      }
      before.clear();  // a restart: no secant across it
      if (best) {
        best->branch = std::min(best->branch, branch);  // this pass continues on it
        previous = best->axis_amplitude_m;
        f_previous = grid[i];
      } else {
        previous.clear();
      }
    } else {
      s.branch = branch;
      std::swap(before, previous);
      f_before = f_previous;
      previous = s.axis_amplitude_m;
      f_previous = grid[i];
      // this pass's label wins over a restart's for the same solution
      for (Solution& f : found[i].solutions)
        if (f.converged() && same_solution(f, s, Point::kDistinct)) f.branch = std::min(f.branch, branch);
      merge(found[i], std::move(s));
    }
    ++done;
    if (o.progress && o.progress_every > 0 && done % o.progress_every == 0 && !o.progress(done, total)) return false;
  }
  return true;
}

/// Both passes over the grid (sweep_body describes them); `points` sized and labelled by the caller.
template <class Chord, class Solver, class Excitation, class Point>
bool sweep_both_ways(const Solver& solver, const Excitation& excitation, const std::vector<double>& frequencies_hz,
                     const BodySweepOptions& options, std::vector<Point>& points) {
  const std::size_t n = frequencies_hz.size();
  // grid order: ascending when the grid is; "up" is from the lower frequency end
  std::vector<std::size_t> up(n);
  for (std::size_t i = 0; i < n; ++i) up[i] = i;
  if (n > 1 && frequencies_hz.front() > frequencies_hz.back()) std::reverse(up.begin(), up.end());
  std::vector<std::size_t> down(up.rbegin(), up.rend());
  const std::size_t total = n * ((options.up ? 1 : 0) + (options.down ? 1 : 0));
  std::size_t done = 0;
  bool go = true;
  if (options.up) go = pass<Chord>(solver, excitation, frequencies_hz, up, points, 0, options, done, total);
  if (go && options.down) go = pass<Chord>(solver, excitation, frequencies_hz, down, points, 1, options, done, total);
  for (Point& p : points) finish_point(p);
  return go;
}

}  // namespace wri::iterative::detail
