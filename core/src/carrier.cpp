// A linear carrier on isolator axes (wri/core/carrier.hpp): its checks.
#include "wri/core/carrier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

namespace wri {
namespace {

bool all_finite(const std::vector<double>& v) noexcept {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

void CarrierSystem::validate() const {
  const std::size_t n = size;
  if (n == 0) throw std::invalid_argument("the carrier has no coordinates");
  if (stiffness.size() != n * n || mass.size() != n * n)
    throw std::invalid_argument(fmt::format("the carrier's K and M must hold {} x {} entries (got {} and {})", n, n,
                                            stiffness.size(), mass.size()));
  if (!damping.empty() && damping.size() != n * n)
    throw std::invalid_argument(fmt::format("the carrier's C must be empty or hold {} x {} entries", n, n));
  if (!all_finite(stiffness) || !all_finite(mass) || !all_finite(damping))
    throw std::invalid_argument("the carrier's matrices hold a value that is not a finite number");
  if (!(std::isfinite(loss_factor) && loss_factor >= 0.0))
    throw std::invalid_argument(fmt::format("the carrier's loss factor must be finite and >= 0, got {}", loss_factor));
  if (axes.empty()) throw std::invalid_argument("the carrier has no isolator axes");
  for (std::size_t e = 0; e < axes.size(); ++e) {
    const CarrierAxis& a = axes[e];
    const std::string name = a.name.empty() ? fmt::format("axis {}", e) : a.name;
    if (!a.model) throw std::invalid_argument(fmt::format("{}: no isolator model", name));
    if (a.row.empty()) throw std::invalid_argument(fmt::format("{}: an empty row B_e", name));
    std::vector<std::size_t> seen;
    for (const auto& [i, v] : a.row) {
      if (i >= n) throw std::invalid_argument(fmt::format("{}: coordinate {} outside the carrier's {}", name, i, n));
      if (!std::isfinite(v)) throw std::invalid_argument(fmt::format("{}: a coefficient that is not finite", name));
      if (std::find(seen.begin(), seen.end(), i) != seen.end())
        throw std::invalid_argument(fmt::format("{}: coordinate {} given twice", name, i));
      seen.push_back(i);
    }
    if (!(std::isfinite(a.viscous_Ns_per_m) && a.viscous_Ns_per_m >= 0.0) ||
        !(std::isfinite(a.structural_loss_N_per_m) && a.structural_loss_N_per_m >= 0.0))
      throw std::invalid_argument(fmt::format("{}: the dashpot and structural loss must be finite and >= 0", name));
  }
}

double CarrierExcitation::base_displacement(double omega) const noexcept {
  if (base_amplitude == 0.0 || axis_base.empty()) return 0.0;
  if (base_input == BaseInput::Acceleration) return omega > 0.0 ? -base_amplitude / (omega * omega) : 0.0;
  return base_amplitude;
}

}  // namespace wri
