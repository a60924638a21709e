#include "wri/core/excitation.hpp"

namespace wri {

std::string_view to_string(ExcitationKind kind) noexcept {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return "base_displacement";
    case ExcitationKind::BaseAcceleration: return "base_acceleration";
    case ExcitationKind::Force: return "force";
  }
  return "unknown";
}

}  // namespace wri
