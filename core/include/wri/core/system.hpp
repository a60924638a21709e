#pragma once
/// \file system.hpp
/// A rigid mass on n identical isolators in parallel, with optional viscous damping and a static
/// preload (DESIGN.md "Base excitation"):  m z'' + c z' + n f(z + u_s, history) = -m y''.

#include <memory>
#include <string>

#include "wri/core/isolator_model.hpp"

namespace wri {

struct System {
  std::string name;            ///< from the file name or a "name" key
  double mass_kg = 0.0;        ///< m
  int isolators = 1;           ///< n, identical isolators in parallel
  IsolatorModelPtr isolator;   ///< the model of ONE isolator
  double viscous_Ns_per_m = 0.0;  ///< c, total
  double preload_m = 0.0;      ///< u_s, static deflection of each isolator (compression < 0)

  /// Throws std::invalid_argument naming the violated condition.
  void validate() const;
};

}  // namespace wri
