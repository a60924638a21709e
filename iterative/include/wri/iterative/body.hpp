#pragma once
/// \file body.hpp
/// The iterative amplitude-dependent method on a rigid body on many isolators (docs/multibody.md
/// §Iterative method on the rigid body). At angular frequency w the complex motion of the body
/// relative to the base, Z (a 6-vector at the CG), satisfies
///
///   D(a) Z = w^2 M Y_b + F,   D(a) = sum_e (k*_e(a_e) + j w c_e) B_e^T B_e - w^2 M,
///   a_e = |B_e Z|   for every mount axis e,
///
/// with k*_e(a) = k'_e(a) + j (k''_e(a) + k''_s,e) the axis's amplitude model (the same k(Z), eta(Z)
/// and Definition the single-axis IterativeSolver uses) plus its structural loss, c_e its dashpot,
/// Y_b and F from BodyExcitation (base_motion, load_vector). The unknowns are the axis amplitudes:
/// with s_e = ln a_e and g_e(a) = |B_e D(a)^-1 (w^2 M Y_b + F)|, the solver finds a zero of
///
///   R_e(s) = ln g_e(e^s) - s_e                                            (one per mount axis)
///
/// by Newton's method with a backtracking line search on |R|_2 (BodyOptions). Its Jacobian,
/// dR_e/ds_f = a_f Re(conj(d_e) dd_e/da_f) / |d_e|^2 - delta_ef with dd_e/da_f =
/// -k*_f'(a_f) d_f (B D^-1 B^T)_ef and d = B Z, is exact but for k*_f'(a) = dk*_f/da, taken by a
/// forward difference of the model (relative step BodyOptions::derivative_step; an error there
/// slows Newton's convergence, it never moves the zero, which is R = 0 evaluated exactly). An axis whose
/// amplitude lies below its floor (kFloorRatio of the model's characteristic displacement, where
/// every model is linear to ~1e-12: a mount axis the excitation does not reach) is held at the
/// floor. The Newton code is shared with the mounted linear carrier (carrier.hpp: a flexible
/// structure's reduced model), at the fixed size 6 here.
///
/// Thread safety: the solver is immutable after construction; every member is const and may be
/// called from any number of threads (the AmplitudeModel contract makes at() thread-safe).
/// Construction throws std::invalid_argument for an invalid system or options; everything per
/// point is a status (SolutionStatus), never an exception or a silent NaN.

#include <array>
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wri/core/amplitude_model.hpp"
#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/iterative/solver.hpp"

namespace wri::iterative {

using CVec6 = std::array<std::complex<double>, 6>;

/// The nonzero coefficients of one mount-axis row B_e (coordinate indices and their values): what
/// the Newton iterations multiply by, built once per solver.
struct SparseAxisRow {
  std::vector<int> index;
  std::vector<double> value;
};

struct BodyOptions {
  /// Converged when max_e |ln(|B_e Z| / a_e)| <= tolerance: every axis's amplitude of the returned
  /// Z equals, to this relative tolerance, the amplitude its stiffness was evaluated at.
  double tolerance = 1e-11;
  /// Newton iterations per solution.
  int max_iterations = 60;
  /// Relative step h of the forward difference dk*/d(ln a) ~ (k*(a(1+h)) - k*(a)) / ln(1+h):
  /// truncation ~h of a smooth k(Z), rounding ~1e-16 / h; a Masing model's kinks at slip
  /// displacements only slow Newton down, never change its zero.
  double derivative_step = 1e-7;
  /// Largest Newton step in any ln a_e (a factor e^2 per iteration).
  double max_log_step = 2.0;

  bool is_valid(std::string* why) const;
};

/// One steady state of the body at one frequency.
struct BodySolution {
  CVec6 relative{};                              ///< Z = X - Y_b at the CG (translation [m], rotation [rad])
  CVec6 absolute{};                              ///< X at the CG
  std::vector<double> axis_amplitude_m;          ///< |B_e Z| of every mount axis, mount-major [3 m + axis]
  std::vector<ComplexStiffness> axis_stiffness;  ///< k*_e at those amplitudes, structural loss included
  std::vector<RangeStatus> axis_range;           ///< where each amplitude lies relative to a table's data
  SolutionStatus status = SolutionStatus::NotConverged;
  /// max_e |ln(|B_e Z| / a_e)| at the last iterate (Converged: <= BodyOptions::tolerance).
  double residual = 0.0;
  int iterations = 0;  ///< Newton iterations
  /// det(dR/ds) has the sign (-1)^N it has in the linear limit: not past a fold in the saddle-node
  /// sense (the single-axis solver's dG/dZ > 0 for one axis). A necessary condition for stability.
  /// From the Jacobian at the solution (of the last iterate but one polishing Newton step).
  bool stable = false;
  int branch = 0;  ///< set by sweep_body: 0 continued from the low end of the grid, 1 from the high end

  bool converged() const noexcept { return status == SolutionStatus::Converged; }
};

/// Every solution found at one frequency.
struct BodyPoint {
  double frequency_hz = 0.0;
  /// Distinct solutions (amplitude vectors differing by more than kDistinct), sorted by their
  /// largest axis amplitude. An unconverged attempt is listed only when nothing converged.
  std::vector<BodySolution> solutions;
  /// More than one converged solution was found (from different starts or continuation
  /// directions): the response has several steady states here (a fold of the response curve).
  bool multiple = false;

  bool any_converged() const noexcept;
  /// Two solutions are the same when max_e |a_e - b_e| <= kDistinct max_e max(a_e, b_e).
  static constexpr double kDistinct = 1e-6;
};

/// What a continuation carries from one frequency to the next: the factorised Jacobian of the last
/// Newton step, tried first as a chord by the next solve_from (see there). One per caller; not to be
/// shared between threads.
class BodyContinuation {
 public:
  BodyContinuation();
  ~BodyContinuation();
  BodyContinuation(BodyContinuation&&) noexcept;
  BodyContinuation& operator=(BodyContinuation&&) noexcept;
  /// Forgets the Jacobian (the next solve starts with a fresh one).
  void reset() noexcept;

  struct Impl;  // body.cpp
  std::unique_ptr<Impl> impl;
};

class BodySolver {
 public:
  /// Builds each mount axis's amplitude model in `definition` (no preload). Throws
  /// std::invalid_argument for an invalid system or options, or when a model cannot give
  /// `definition` (a measured table holds only its own).
  BodySolver(const BodySystem& system, Definition definition, BodyOptions options = {});

  /// Newton's method from the axis amplitudes `start_m` (size axis_count(); values <= 0 or not
  /// finite start at the axis's floor). Throws nothing; the status says how it ended.
  /// With `chord`, a factorised Jacobian held there (the previous frequency's, or this solve's
  /// last) is tried first: its step is taken when it lowers |R|_2 by kChordContraction at least,
  /// else a fresh Jacobian is factorised at the current point and the Newton step with its line
  /// search taken (and held in `chord` for the next steps and the next frequency). The zero, the
  /// tolerance and the statuses are those of plain Newton; only the work differs. A converged
  /// solve ends with the Jacobian at the solution (the stability sign) and one Newton step with it.
  BodySolution solve_from(const BodyExcitation& excitation, double frequency_hz, const std::vector<double>& start_m,
                          BodyContinuation* chord = nullptr) const noexcept;
  /// A chord step is kept when it lowers |R|_2 at least by this factor.
  static constexpr double kChordContraction = 0.02;

  /// Several starts spanning the stuck..slipping range: the axis amplitudes of the linear response
  /// with every axis stuck, with every axis slipping, and of their geometric mean; the distinct
  /// solutions found (BodyPoint::multiple when more than one converged).
  BodyPoint solve(const BodyExcitation& excitation, double frequency_hz) const noexcept;

  /// The axis amplitudes of the linear response with the stiffness of every axis held at `state`.
  std::vector<double> linear_start(const BodyExcitation& excitation, double frequency_hz,
                                   StiffnessState state) const noexcept;

  /// The defining equation checked independently of the iteration: with k*_e evaluated afresh at
  /// a_e = |B_e Z| of the given Z, |D(a) Z - (w^2 M Y_b + F)|_inf divided by the size of its terms,
  /// |K*(a) Z|_inf + w |C Z|_inf + w^2 |M Z|_inf + |w^2 M Y_b + F|_inf.
  double equation_residual(const BodyExcitation& excitation, double frequency_hz, const CVec6& relative) const noexcept;

  const BodySystem& system() const noexcept { return m_system; }
  Definition definition() const noexcept { return m_definition; }
  const BodyOptions& options() const noexcept { return m_options; }
  std::size_t axis_count() const noexcept { return m_rows.size(); }
  /// B_e of axis e (mount-major).
  const Vec6& axis_row(std::size_t e) const noexcept { return m_rows[e]; }
  /// The amplitude below which axis e is held (its model is linear there).
  double axis_floor(std::size_t e) const noexcept { return m_floor[e]; }
  /// k*_e(a) of one axis, structural loss included.
  AmplitudePoint axis_stiffness(std::size_t e, double amplitude_m) const noexcept;

  /// The floor of an axis: this fraction of its model's characteristic displacement.
  static constexpr double kFloorRatio = 1e-9;

 private:
  BodySystem m_system;
  Definition m_definition;
  BodyOptions m_options;
  std::vector<std::shared_ptr<const AmplitudeModel>> m_models;  // per axis
  std::vector<Vec6> m_rows;                                     // B_e
  std::vector<SparseAxisRow> m_sparse_rows;                     // B_e's nonzero coefficients
  std::vector<double> m_floor, m_loss, m_viscous;               // per axis
  std::vector<double> m_stuck, m_slipping;                      // per axis storage at the two limits
};

/// Continuation directions of a body sweep.
struct BodySweepOptions {
  bool up = true;    ///< from the low end of the grid, each point starting from the previous one
  bool down = true;  ///< from the high end
  /// Called after every `progress_every` frequencies of a direction with (done, total); return
  /// false to stop (the result is then marked cancelled).
  std::function<bool(std::size_t done, std::size_t total)> progress;
  std::size_t progress_every = 50;
};

/// A body sweep over a frequency grid (in the grid's order) at one excitation.
struct BodySweep {
  BodyExcitation excitation;
  std::vector<BodyPoint> points;  ///< one per grid frequency, in grid order
  bool cancelled = false;
};

/// Solves every grid frequency by continuation: upward (the first point from solve()'s several
/// starts, each next point from the previous converged amplitudes; a point that fails from there
/// is retried from solve()'s starts) and downward likewise. At each frequency the two solutions
/// are merged: the same solution once (branch 0), two distinct converged ones both (branch 0 from
/// the upward pass, 1 from the downward) with BodyPoint::multiple set. Where the two passes
/// disagree the response curve folds (a jump up or down): the grid points between the two jumps
/// are the band of several steady states. The middle (unstable) branch is not traced.
BodySweep sweep_body(const BodySolver& solver, const BodyExcitation& excitation,
                     const std::vector<double>& frequencies_hz, const BodySweepOptions& options = {});

}  // namespace wri::iterative
