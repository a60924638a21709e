#pragma once
/// \file reduction.hpp
/// Craig-Bampton reduction of a structure to its attachment DOFs plus its fixed-interface modes
/// below a cutoff (docs/structure.md §Reduction).
///
/// With the DOFs split into boundary b (where isolators attach) and interior i, the full motion is
///   x = T q,   q = (x_b, eta),   T = [ I      0     ]   (rows b)
///                                    [ Psi    Phi   ]   (rows i)
/// Psi = -K_ii^-1 K_ib, the static constraint modes (the interior's static response to a unit motion
/// of each boundary DOF, the others held), and Phi the fixed-interface normal modes
/// K_ii phi = omega^2 M_ii phi (boundary held) with omega < 2 pi cutoff_hz, M_ii-normalised. Then
///   K_r = T^T K T = diag(K_bb + K_bi Psi, Omega^2),   M_r = T^T M T.
/// Why Craig-Bampton: the isolators act only at the attachment DOFs, and in q those stay physical
/// displacements (the identity block), so a nonlinear mount force is added to the reduced equations
/// exactly where it acts, unchanged; the static constraint modes make the reduced model exact in
/// statics for any load at the attachments (rigid-body motion included) and the fixed-interface modes
/// carry the dynamics below the cutoff.
///
/// Thread safety: pure function; the result is a plain value.

#include <cstddef>
#include <vector>

#include "wri/structure/matrix.hpp"
#include "wri/structure/modes.hpp"

namespace wri::structure {

/// A direction of the residual vectors whose squared M-norm, after the kept modes are projected out,
/// is below this fraction of the largest residual vector's before the projection is dropped (it lies
/// in the span of the others or of the kept modes: round-off when the kept modes span the interior).
constexpr double kResidualRankTolerance = 1e-12;

struct CraigBampton {
  std::vector<std::size_t> boundary;    ///< the full model's DOF of each boundary coordinate q_k, k < nb
  std::vector<double> modal_omega2;     ///< omega^2 of each kept fixed-interface mode [rad^2/s^2]
  std::vector<double> residual_omega2;  ///< Rayleigh quotient of each residual vector (ModeOptions::residual_vectors)
  double cutoff_hz = 0.0;
  DenseMatrix stiffness;       ///< K_r (size() x size())
  DenseMatrix mass;            ///< M_r
  DenseMatrix transformation;  ///< T (n x size()): x = T q

  std::size_t size() const noexcept { return boundary.size() + modal_omega2.size() + residual_omega2.size(); }
  std::size_t boundary_count() const noexcept { return boundary.size(); }
  /// Row `dof` of T: the full model's DOF `dof` is row . q.
  std::vector<double> recovery_row(std::size_t dof) const;
  /// The boundary coordinate of full-model DOF `dof`, or size() when it is not a boundary DOF.
  std::size_t boundary_index(std::size_t dof) const noexcept;
};

/// Reduces (K, M) to the boundary DOFs (unique, < n; at least one) plus the fixed-interface modes below
/// cutoff_hz (> 0). Throws wri::InputError (names from `options`) when a boundary DOF is out of range
/// or repeated, when the structure is free to move with the boundary held (K_ii singular: a part not
/// connected to any attachment), on the checks of lowest_modes, and when the fixed-interface solve
/// does not converge; `options.count` is the first guess of how many modes lie below the cutoff.
CraigBampton craig_bampton(const SparseMatrix& K, const SparseMatrix& M, const std::vector<std::size_t>& boundary,
                           double cutoff_hz, const ModeOptions& options = {}, std::size_t max_modes = 1000);

}  // namespace wri::structure
