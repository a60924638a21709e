#pragma once
/// \file carrier.hpp
/// The iterative amplitude-dependent method on a linear carrier of n coordinates on many isolator
/// axes (docs/structure.md §Nonlinear response): a finite-element structure reduced by
/// Craig-Bampton, or its full model, or any linear model given by dense M, K, C. The coordinates X
/// are absolute; mount axis e has the row B_e (its deflection is B_e X - s_e, s_e the base's motion
/// along it). At angular frequency w, with x(t) = Re(X e^{j w t}):
///
///   D(a) X = F + sum_e (k*_e(a_e) + j w c_e) s_e B_e^T,
///   D(a) = K (1 + j eta) + j w C - w^2 M + sum_e (k*_e(a_e) + j w c_e) B_e^T B_e,
///   d_e = B_e X - s_e,   a_e = |d_e|,   s_e = Y(w) b_e,
///
/// k*_e(a) = k'_e(a) + j (k''_e(a) + k''_s,e) the axis's amplitude model (the same k(Z), eta(Z) and
/// Definition the single-axis IterativeSolver and the rigid body use) plus its structural loss, c_e
/// its dashpot, eta the carrier's loss factor, Y(w) the base displacement amplitude (Y = -A / w^2
/// for a base acceleration A), b_e = e . d the axis's share of the base direction, F the forces.
/// The unknowns are the axis amplitudes, found by the Newton method of the rigid body (body.hpp:
/// R_e(s) = ln g_e(e^s) - s_e on s = ln a, the Jacobian exact but for dk*/da, the chord of the
/// previous frequency tried first, several starts, continuation both ways); it is the same code
/// (one Newton core; the body is the case s_e = 0 in its relative coordinates, at the fixed size 6).
///
/// Thread safety: the solver is immutable after construction; every member is const and may be
/// called from any number of threads. Construction throws std::invalid_argument for an invalid
/// system or options; everything per point is a status, never an exception or a silent NaN.

#include <complex>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wri/core/amplitude_model.hpp"
#include "wri/core/body_excitation.hpp"
#include "wri/core/carrier.hpp"
#include "wri/iterative/body.hpp"
#include "wri/iterative/solver.hpp"

namespace wri::iterative {

/// The Newton settings are the rigid body's.
using CarrierOptions = BodyOptions;

/// One steady state of the carrier at one frequency.
struct CarrierSolution {
  std::vector<std::complex<double>> motion;      ///< X, every coordinate (absolute)
  std::vector<std::complex<double>> deflection;  ///< d_e = B_e X - s_e of every axis
  std::vector<double> axis_amplitude_m;          ///< |d_e|
  std::vector<ComplexStiffness> axis_stiffness;  ///< k*_e at those amplitudes, structural loss included
  std::vector<RangeStatus> axis_range;           ///< where each amplitude lies relative to a table's data
  SolutionStatus status = SolutionStatus::NotConverged;
  double residual = 0.0;  ///< max_e |ln(|d_e| / a_e)| at the last iterate
  int iterations = 0;     ///< Newton iterations
  bool stable = false;    ///< the saddle-node sign of BodySolution::stable
  int branch = 0;         ///< set by sweep_carrier as BodySolution::branch

  bool converged() const noexcept { return status == SolutionStatus::Converged; }
};

/// Every solution found at one frequency (as BodyPoint).
struct CarrierPoint {
  double frequency_hz = 0.0;
  std::vector<CarrierSolution> solutions;
  bool multiple = false;

  bool any_converged() const noexcept;
  static constexpr double kDistinct = BodyPoint::kDistinct;
};

/// The held Jacobian of a continuation (as BodyContinuation). One per caller.
class CarrierContinuation {
 public:
  CarrierContinuation();
  ~CarrierContinuation();
  CarrierContinuation(CarrierContinuation&&) noexcept;
  CarrierContinuation& operator=(CarrierContinuation&&) noexcept;
  void reset() noexcept;

  struct Impl;  // carrier.cpp
  std::unique_ptr<Impl> impl;
};

class CarrierSolver {
 public:
  /// Validates the system and builds each axis's amplitude model in `definition`. Throws
  /// std::invalid_argument (the system, the options, a model that cannot give `definition`).
  CarrierSolver(CarrierSystem system, Definition definition, CarrierOptions options = {});

  /// Newton's method from the axis amplitudes `start_m` (as BodySolver::solve_from).
  CarrierSolution solve_from(const CarrierExcitation& excitation, double frequency_hz,
                             const std::vector<double>& start_m, CarrierContinuation* chord = nullptr) const noexcept;
  /// Several starts (every axis stuck, slipping, their geometric mean), as BodySolver::solve.
  CarrierPoint solve(const CarrierExcitation& excitation, double frequency_hz) const noexcept;
  /// The axis amplitudes of the linear response with every axis's stiffness at `state`.
  std::vector<double> linear_start(const CarrierExcitation& excitation, double frequency_hz,
                                   StiffnessState state) const noexcept;
  /// The linear response X with every axis at the fixed complex stiffness `k` (size axis_count());
  /// empty when D is singular or the sizes do not match.
  std::vector<std::complex<double>> linear_response(const CarrierExcitation& excitation, double frequency_hz,
                                                    const std::vector<ComplexStiffness>& k) const;

  /// The defining equation checked independently of the iteration: with k*_e evaluated afresh at
  /// a_e = |B_e X - s_e| of the given X, |D(a) X - F - sum_e (k*_e + j w c_e) s_e B_e^T|_inf over
  /// the size of its terms, |K (1 + j eta) X|_inf + sum of the isolator and dashpot forces' |.|_inf
  /// + w |C X|_inf + w^2 |M X|_inf + |F|_inf.
  double equation_residual(const CarrierExcitation& excitation, double frequency_hz,
                           const std::vector<std::complex<double>>& motion) const noexcept;

  const CarrierSystem& system() const noexcept { return m_system; }
  Definition definition() const noexcept { return m_definition; }
  const CarrierOptions& options() const noexcept { return m_options; }
  std::size_t axis_count() const noexcept { return m_system.axes.size(); }
  double axis_floor(std::size_t e) const noexcept { return m_floor[e]; }
  /// k*_e(a) of one axis, structural loss included.
  AmplitudePoint axis_stiffness(std::size_t e, double amplitude_m) const noexcept;

  static constexpr double kChordContraction = BodySolver::kChordContraction;
  static constexpr double kFloorRatio = BodySolver::kFloorRatio;

 private:
  CarrierSystem m_system;
  Definition m_definition;
  CarrierOptions m_options;
  std::vector<std::shared_ptr<const AmplitudeModel>> m_models;
  std::vector<double> m_floor, m_stuck, m_slipping;
  std::vector<SparseAxisRow> m_sparse_rows;  // B_e, from the axes' rows, built once
};

using CarrierSweepOptions = BodySweepOptions;

struct CarrierSweep {
  CarrierExcitation excitation;
  std::vector<CarrierPoint> points;  ///< one per grid frequency, in grid order
  bool cancelled = false;
};

/// Continuation over the grid in both directions, as sweep_body.
CarrierSweep sweep_carrier(const CarrierSolver& solver, const CarrierExcitation& excitation,
                           const std::vector<double>& frequencies_hz, const CarrierSweepOptions& options = {});

}  // namespace wri::iterative
