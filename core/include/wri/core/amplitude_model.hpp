#pragma once
/// \file amplitude_model.hpp
/// The shared k(Z), eta(Z) interface of the three solvers.
///
/// To plug a model into the iterative, harmonic-balance (H = 1) and Ruzicka-comparison paths,
/// derive from AmplitudeModel and implement
///   - `Definition definition() const noexcept`  which definition the values are in, and
///   - `AmplitudePoint at(double Z) const noexcept`  the complex stiffness of ONE isolator at
///     displacement amplitude Z > 0 [m].
/// `at` must be thread-safe (no mutable state), must not allocate, and must return finite values
/// for every finite Z > 0. Shipped implementations: every IsolatorModel's amplitude_model()
/// (analytic for the Masing family, tabulated describing functions for Bouc-Wen and Dahl) and
/// TableModel (measured data).

#include "wri/core/complex_stiffness.hpp"

namespace wri {

class AmplitudeModel {
 public:
  virtual ~AmplitudeModel() = default;

  /// Which definition the values of at() are in.
  virtual Definition definition() const noexcept = 0;

  /// Complex stiffness k'(Z) + j k''(Z) of one isolator at displacement amplitude Z [m].
  virtual AmplitudePoint at(double amplitude_m) const noexcept = 0;

  /// Stiffness as Z -> 0 (stuck limit) [N/m]; a solver's linear starting point.
  virtual double small_amplitude_storage() const noexcept = 0;
};

}  // namespace wri
