#pragma once
/// \file body.hpp
/// Harmonic balance of a rigid body on many three-axis isolators (docs/multibody.md "Harmonic
/// balance on the rigid body").
///
/// Unknowns: the Fourier coefficients of the CG motion relative to the base, z = q - q_b (six
/// degrees of freedom x, y, z, rx, ry, rz; wri/core/body_system.hpp), each as the single-axis
/// vector [a_0, a_1, b_1, ..., a_H, b_H] (fourier.hpp), stored DOF-major: coefficient i of DOF k at
/// k (2H + 1) + i. Mount axis e deflects by d_e = B_e z (BodySystem::axis_row); its restoring
/// force f_e(t) comes from the single-axis AFT of its model (the same paths as solver.hpp: Masing
/// family, Bouc-Wen, Dahl, generic), and acts on the body as B_e^T f_e. With Z_h = a_h - j b_h,
/// the balance of harmonic h is
///
///   (-(h w)^2 M + j h w C) Z_h + sum_e B_e^T (F_e,h + j k''_e D_e,h) - (w^2 M Y_b + F) [h = 1] = 0
///   (h >= 1),   sum_e B_e^T (F_e,0 - f_s,e) = 0   (h = 0),
///
/// M = diag(m, m, m, I), C = sum c_e B_e^T B_e (the mounts' dashpots), k''_e the axis's structural
/// loss, Y_b and F from wri::BodyExcitation (base translation and loads at the CG), f_s,e the law's
/// static force at zero deflection (no preload on the body). The Jacobian is exact:
/// dr/dz = L(w) + sum_e (B_e^T B_e) (x) dF_e/dd_e, L the linear part harmonic by harmonic and
/// dF_e/dd_e the (2H + 1)^2 AFT derivative of the axis (aft_projection.hpp).
///
/// Scaling (as the single-axis solver): rotations are made lengths by the radius of gyration rho
/// (BodySystem::radius_of_gyration), so z_s = T z / L and r_s = T r / (K_0 L) with
/// T = diag(1, 1, 1, 1/rho, 1/rho, 1/rho) on rows and columns alike (so moments become forces);
/// K_0 = trace(T K T) / 6, the mean stuck stiffness, w_0 = sqrt(K_0 / m), and L = |Y| (base
/// displacement), |A| / w_0^2 (base acceleration), |T F| / K_0 (loads only).
///
/// Statuses: every point carries a PointStatus (solver.hpp): Converged when
/// max |r_s| <= Options::residual_tolerance max |T R| / (K_0 L) (R the forcing vector), else why not.
///
/// One BodyHarmonicBalance per thread: it owns FFT work arrays and one AFT evaluator per mount
/// axis. Construction throws std::invalid_argument for an invalid system or options (odd_only is
/// refused: the body's harmonics need not be odd), or an axis model without a time-domain law.

#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/hbm/solver.hpp"

namespace wri::hbm {

/// One periodic steady state of the body.
struct BodyPoint {
  double frequency_hz = 0.0;
  int harmonics = 0;  ///< H
  /// Fourier coefficients of z = q - q_b, DOF-major: [k (2H + 1) + i], i as in fourier.hpp [m, rad].
  std::vector<double> coefficients;
  double residual = 0.0;  ///< max |r_s| relative to the forcing (see the file comment)
  int iterations = 0;
  PointStatus status = PointStatus::InvalidArgument;
  Stability stability = Stability::Unknown;
  /// Largest real part of the Hill exponents, or ln max |mu| / T of the Floquet multipliers [1/s]
  /// (BodyHarmonicBalance::stability).
  double max_exponent_real = 0.0;

  bool converged() const noexcept { return status == PointStatus::Converged; }
  /// Coefficient i of DOF k.
  double coefficient(int dof, int i) const {
    return coefficients[static_cast<std::size_t>(dof * (2 * harmonics + 1) + i)];
  }
  /// Harmonic h of r . z, as the complex amplitude a_h - j b_h (h >= 1) or a_0 (h = 0): with r a
  /// BodyOutput row (BodyOutput::row) or BodySystem::axis_row, the relative motion along it.
  std::complex<double> harmonic(const Vec6& row, int h) const;
  /// The Fourier coefficients [a_0, a_1, b_1, ...] of r . z.
  std::vector<double> series(const Vec6& row) const;
};

/// Turning point of a body curve: the frequency component of the tangent changes sign.
struct BodyFold {
  double frequency_hz = 0.0;
  std::size_t after_point = 0;  ///< between points[after_point] and the next
  bool located = false;         ///< secant iteration converged to fold_tolerance
  BodyPoint point;
};

struct BodyCurve {
  std::vector<BodyPoint> points;  ///< converged points in order along the curve
  std::vector<BodyFold> folds;
  /// Indices i where points[i] and points[i + 1] differ in stability (a fold, a branch point or a
  /// Neimark-Sacker bifurcation lies between; with ContinuationOptions::stability).
  std::vector<std::size_t> stability_changes;
  CurveStatus status = CurveStatus::InvalidArgument;
  int failed_correctors = 0;
};

class BodyHarmonicBalance {
 public:
  /// Options as for the single-axis solver (same limits; N = 0 takes the largest default count
  /// of the axes' laws); odd_only is refused.
  BodyHarmonicBalance(const BodySystem& system, Options options = {});
  ~BodyHarmonicBalance();
  BodyHarmonicBalance(BodyHarmonicBalance&&) noexcept;
  BodyHarmonicBalance& operator=(BodyHarmonicBalance&&) noexcept;
  BodyHarmonicBalance(const BodyHarmonicBalance&) = delete;
  BodyHarmonicBalance& operator=(const BodyHarmonicBalance&) = delete;

  const BodySystem& system() const noexcept;
  const Options& options() const noexcept;
  int harmonics() const noexcept;
  int samples() const noexcept;
  int unknowns() const noexcept;                ///< 6 (2H + 1)
  double reference_stiffness() const noexcept;  ///< K_0 [N/m]
  double reference_omega() const noexcept;      ///< w_0 [rad/s]

  /// Newton's method at one frequency from `initial` (coefficients as BodyPoint, size unknowns()),
  /// or, when empty or when Newton fails from it, from the linear solution with the stuck
  /// stiffness and then by continuation in the level from 1e-4 of it (linear regime) up to it.
  BodyPoint solve(const BodyExcitation& excitation, double frequency_hz, const std::vector<double>& initial = {});

  /// Stability of a converged point. Sets point.stability and point.max_exponent_real.
  /// Laws without memory (polynomial springs): Hill's method (docs/multibody.md), the exponents
  /// lambda of det(lambda^2 M_H + lambda (2 M_H D + C_H) + J) = 0, J the balance Jacobian at the
  /// point; the 6 (2H + 1) of the 12 (2H + 1) eigenvalues with the smallest |Im lambda| are kept;
  /// stable when max Re lambda <= 1e-6 w. With Jenkins elements, Bouc-Wen or Dahl on some axis the
  /// Hill ansatz mis-states the force's dependence on the last reversal (solver.hpp), so the
  /// verdict is Floquet's (floquet_multipliers()): max_exponent_real = ln max |mu| / T, stable when
  /// max |mu| <= 1 + 1e-6 (as the single-axis solver). Stability::Unknown when the point did not
  /// converge, when an axis's law takes the generic AFT path (Options::generic_aft or a law
  /// without a specialised path: it has no tangent march), or when the eigenvalues fail.
  void stability(BodyPoint& point);

  /// The Floquet multipliers of a converged point: the eigenvalues of the monodromy matrix of the
  /// perturbation equation M dq'' + C dq' + sum_e B_e df_e = 0 along the point's orbit (C with the
  /// structural losses as the dashpots k''_e / w), each axis's df_e from the exact discrete map of
  /// its AFT march (the single-axis map of solver.hpp, per axis), (dq, dq') advanced by the
  /// trapezoidal rule on the sample grid, dt = 2 pi / (w N), from the maximum of the axis that moves
  /// most. State: (dq, dq', the axes' memory perturbations: one state for the elements of an axis
  /// that never slip, whose multiplier is 1 (neutral), one per clamp sample before the start that
  /// stuck elements hang from, one per Bouc-Wen or Dahl axis). Empty when not available (as
  /// Stability::Unknown above; also for a point of another H). Any law, memory or not.
  /// start_sample >= 0 starts the march there instead: the map is then the same product of step
  /// maps in another cyclic order, so the multipliers other than 0 do not change (a check).
  std::vector<std::complex<double>> floquet_multipliers(const BodyPoint& point, int start_sample = -1);

  /// Dimensional residual r (rows as the unknowns: forces [N] and moments [N m] per harmonic) at
  /// q (size unknowns()) and w; optionally the Jacobian dr/dq (column-major, unknowns()^2). False
  /// when an axis's AFT state could not be made periodic. For tests and diagnostics.
  bool residual(const BodyExcitation& excitation, double omega_rad_per_s, const std::vector<double>& q,
                std::vector<double>& r, std::vector<double>* jacobian = nullptr);

  struct Impl;  // (src/body_solver.cpp)

 private:
  friend BodyCurve continue_in_frequency(BodyHarmonicBalance&, const BodyExcitation&, double, double,
                                         const ContinuationOptions&);
  std::unique_ptr<Impl> m_impl;
};

/// Pseudo-arclength continuation in frequency from f_from_hz to f_to_hz (either direction) at one
/// excitation, as continuation.hpp does for one axis (same options, statuses, fold location); the
/// first point by BodyHarmonicBalance::solve(). With options.stability every stored point gets
/// BodyHarmonicBalance::stability() and the curve its stability changes. This is the sweep entry
/// point: one call per excitation level.
BodyCurve continue_in_frequency(BodyHarmonicBalance& solver, const BodyExcitation& excitation, double f_from_hz,
                                double f_to_hz, const ContinuationOptions& options = {});

}  // namespace wri::hbm
