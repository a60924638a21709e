#pragma once
/// \file carrier.hpp
/// Harmonic balance of a linear carrier on many isolator axes (docs/structure.md §Nonlinear
/// response, "Harmonic balance"): a structure reduced by Craig-Bampton, its full model, or any
/// wri::CarrierSystem (dense M, K, C, loss factor eta, axes with rows B_e, models, dashpots and
/// structural losses). The same code as the rigid body's (body.hpp; one core, src/mounted.hpp),
/// in the carrier's absolute coordinates.
///
/// Unknowns: the Fourier coefficients of the coordinates x (wri/core/carrier.hpp), coordinate-
/// major: coefficient i of coordinate k at k (2H + 1) + i. Axis e deflects by d_e(t) = B_e x(t) -
/// s_e(t), s_e = Y(w) b_e cos wt the base's motion along it (Y(w) = -A / w^2 for a base
/// acceleration); its restoring force f_e(t) comes from the single-axis AFT of its model. With
/// X_h = a_h - j b_h, the balance of harmonic h >= 1 is
///
///   (K (1 + j eta) - (h w)^2 M + j h w C) X_h + sum_e B_e^T (F_e,h + j k''_e D_e,h)
///       - (F + j w sum_e c_e S_e B_e^T) [h = 1] = 0,
///
/// and of h = 0: K X_0 + sum_e B_e^T (F_e,0 - f_s,e) = 0. C is the carrier's own damping plus
/// sum_e c_e B_e^T B_e, k''_e the axis's structural loss, S_e = Y b_e, F the coordinate forces,
/// f_s,e the law's static force at zero deflection. The carrier's loss eta K acts as j eta K on
/// every harmonic h >= 1 (the constant loss stiffness of the iterative method, as the axes'
/// k''_e: in the time domain a dashpot eta K / (h w) on harmonic h) and not on the mean. H = 1 is
/// the iterative method (iterative/carrier.hpp) with the first-harmonic Definition.
///
/// Jacobian exact, as the body's. Scaling: z_s = T x / L, r_s = T r / (K_0 L) with
/// T = diag(sqrt(m_ref / M_kk)) (coordinates of unlike units, e.g. mass-normalised modal ones,
/// made lengths), m_ref = trace(M) / n, K_0 = mean over the coordinates the axes touch of
/// (T K_a T)_kk with K_a = sum_e k_stuck,e B_e^T B_e (the isolators' stuck stiffness: the
/// suspension, not the structure's own modes), w_0 = sqrt(K_0 / m_ref), L = |Y| (displacement),
/// |A| / w_0^2 (acceleration), max |T F| / K_0 (forces only). Converged when max |r_s| <=
/// Options::residual_tolerance max_k |T_k R_k| / (K_0 L), R = F + sum_e (k_stuck,e + j k''_e +
/// j w c_e) S_e B_e^T the forcing of the linear (stuck) problem.
///
/// Stability as the body's: Hill's method for memory-free laws (size 2 n (2H + 1); C_H with
/// eta K / (h w) and k''_e / (h w)), the Floquet map for laws with memory (state 2 n plus the
/// axes' memory perturbations; the Newmark step solves (c1 M + c3 C + K + sum kt_e B_e B_e^T)).
///
/// One CarrierHarmonicBalance per thread (FFT work arrays, one AFT evaluator per axis).
/// Construction throws std::invalid_argument for an invalid system or options (odd_only is
/// refused), an axis model without a time-domain law, or a carrier with no axis stiffness.

#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

#include "wri/core/carrier.hpp"
#include "wri/hbm/continuation.hpp"
#include "wri/hbm/solver.hpp"

namespace wri::hbm {

/// One periodic steady state of the carrier.
struct CarrierPoint {
  double frequency_hz = 0.0;
  int harmonics = 0;  ///< H
  /// Fourier coefficients of the absolute coordinates x, coordinate-major: [k (2H + 1) + i].
  std::vector<double> coefficients;
  double residual = 0.0;  ///< max |r_s| relative to the forcing (see the file comment)
  int iterations = 0;
  PointStatus status = PointStatus::InvalidArgument;
  Stability stability = Stability::Unknown;
  double max_exponent_real = 0.0;  ///< as BodyPoint [1/s]

  bool converged() const noexcept { return status == PointStatus::Converged; }
  /// The Fourier coefficients [a_0, a_1, b_1, ...] of r . x for a row r over the coordinates
  /// (an output row, or an axis row B_e: then B_e x, not yet minus the base).
  std::vector<double> series(const std::vector<double>& row) const;
  /// Harmonic h of r . x as a_h - j b_h (h >= 1) or a_0.
  std::complex<double> harmonic(const std::vector<double>& row, int h) const;
};

struct CarrierFold {
  double frequency_hz = 0.0;
  std::size_t after_point = 0;
  bool located = false;
  CarrierPoint point;
};

struct CarrierCurve {
  std::vector<CarrierPoint> points;
  std::vector<CarrierFold> folds;
  std::vector<std::size_t> stability_changes;  ///< as BodyCurve
  CurveStatus status = CurveStatus::InvalidArgument;
  int failed_correctors = 0;
};

class CarrierHarmonicBalance {
 public:
  CarrierHarmonicBalance(const CarrierSystem& system, Options options = {});
  ~CarrierHarmonicBalance();
  CarrierHarmonicBalance(CarrierHarmonicBalance&&) noexcept;
  CarrierHarmonicBalance& operator=(CarrierHarmonicBalance&&) noexcept;
  CarrierHarmonicBalance(const CarrierHarmonicBalance&) = delete;
  CarrierHarmonicBalance& operator=(const CarrierHarmonicBalance&) = delete;

  const CarrierSystem& system() const noexcept;
  const Options& options() const noexcept;
  int harmonics() const noexcept;
  int samples() const noexcept;
  int unknowns() const noexcept;                ///< n (2H + 1)
  double reference_stiffness() const noexcept;  ///< K_0 [N/m]
  double reference_omega() const noexcept;      ///< w_0 [rad/s]

  /// As BodyHarmonicBalance::solve. Throws std::invalid_argument for an excitation whose sizes do
  /// not match the carrier (axis_base, force).
  CarrierPoint solve(const CarrierExcitation& excitation, double frequency_hz, const std::vector<double>& initial = {});
  /// As BodyHarmonicBalance::stability (Hill, or Floquet for laws with memory), at the excitation
  /// of the last solve() or continuation.
  void stability(CarrierPoint& point);
  /// As BodyHarmonicBalance::floquet_multipliers.
  std::vector<std::complex<double>> floquet_multipliers(const CarrierPoint& point, int start_sample = -1);
  /// The deflection d_e = B_e x - s_e of axis e as coefficients [a_0, a_1, b_1, ...] at the point
  /// (the excitation of the last solve() or continuation).
  std::vector<double> axis_deflection(const CarrierPoint& point, std::size_t axis) const;
  /// Dimensional residual (and Jacobian, column-major) at q and w; false when an AFT state
  /// could not be made periodic. For tests and diagnostics.
  bool residual(const CarrierExcitation& excitation, double omega_rad_per_s, const std::vector<double>& q,
                std::vector<double>& r, std::vector<double>* jacobian = nullptr);

  struct Impl;  // (src/carrier_solver.cpp)

 private:
  friend CarrierCurve continue_in_frequency(CarrierHarmonicBalance&, const CarrierExcitation&, double, double,
                                            const ContinuationOptions&);
  std::unique_ptr<Impl> m_impl;
};

/// Pseudo-arclength continuation in frequency, as for the body (body.hpp).
CarrierCurve continue_in_frequency(CarrierHarmonicBalance& solver, const CarrierExcitation& excitation,
                                   double f_from_hz, double f_to_hz, const ContinuationOptions& options = {});

}  // namespace wri::hbm
