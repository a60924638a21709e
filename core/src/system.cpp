#include "wri/core/system.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

namespace wri {

void System::validate() const {
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0))
    throw std::invalid_argument(fmt::format("mass_kg must be finite and > 0, got {}", mass_kg));
  if (isolators < 1) throw std::invalid_argument(fmt::format("isolators must be >= 1, got {}", isolators));
  if (!isolator) throw std::invalid_argument("the system has no isolator model");
  if (!(std::isfinite(viscous_Ns_per_m) && viscous_Ns_per_m >= 0.0))
    throw std::invalid_argument(fmt::format("viscous_Ns_per_m must be finite and >= 0, got {}", viscous_Ns_per_m));
  if (!(std::isfinite(structural_loss_N_per_m) && structural_loss_N_per_m >= 0.0))
    throw std::invalid_argument(
        fmt::format("structural_loss_N_per_m must be finite and >= 0, got {}", structural_loss_N_per_m));
  if (!std::isfinite(preload_m)) throw std::invalid_argument("preload_m must be finite");
}

}  // namespace wri
