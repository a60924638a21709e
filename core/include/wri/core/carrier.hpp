#pragma once
/// \file carrier.hpp
/// A linear carrier of n coordinates on many isolator axes (docs/structure.md §Nonlinear response):
/// a finite-element structure reduced by Craig-Bampton, its full model, or any linear model given by
/// dense M, K, C; each isolator axis between the carrier and the base has a row B_e, its deflection
/// being B_e X - s_e (X the carrier's absolute coordinates, s_e the base's motion along the axis:
/// Y b_e, b_e = e . d). The solvers take it as plain values (the iterative method:
/// iterative/carrier.hpp); study/sweep_structure.hpp builds it from a structure system file.
///
/// Thread safety: plain values.

#include <string>
#include <utility>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/isolator_model.hpp"

namespace wri {

/// One isolator axis between the carrier and the base.
struct CarrierAxis {
  std::string name;                                 ///< for messages ("A1.tc")
  std::vector<std::pair<std::size_t, double>> row;  ///< B_e: (coordinate, coefficient), each coordinate once
  IsolatorModelPtr model;                           ///< the axis's isolator model
  double viscous_Ns_per_m = 0.0;                    ///< c_e
  double structural_loss_N_per_m = 0.0;             ///< k''_s,e, added to the model's k''
};

/// The carrier: dense symmetric n x n matrices, row-major (entry (i, j) at i n + j).
struct CarrierSystem {
  std::size_t size = 0;
  std::vector<double> stiffness;  ///< K (positive semidefinite: a free carrier is held by its isolators)
  std::vector<double> mass;       ///< M (positive definite)
  std::vector<double> damping;    ///< C; empty: none
  double loss_factor = 0.0;       ///< eta: the carrier's structural damping, K (1 + j eta)
  std::vector<CarrierAxis> axes;

  /// Throws std::invalid_argument naming what is wrong: sizes, non-finite entries, an axis row
  /// outside the coordinates or repeated, a missing model, a negative dashpot or loss.
  void validate() const;
};

/// The excitation of a carrier at one level.
struct CarrierExcitation {
  BaseInput base_input = BaseInput::Displacement;
  double base_amplitude = 0.0;    ///< Y [m] or A [m/s^2]; 0: the base does not move
  std::vector<double> axis_base;  ///< b_e per axis (e . d); empty: the base does not move
  std::vector<double> force;      ///< F per coordinate; empty: none
  /// Y(w): base_amplitude, or -A / w^2 for an acceleration (0 when the base does not move).
  double base_displacement(double omega) const noexcept;
};

}  // namespace wri
