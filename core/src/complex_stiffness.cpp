#include "wri/core/complex_stiffness.hpp"

namespace wri {

std::string_view to_string(Definition d) noexcept {
  return d == Definition::FirstHarmonic ? "first-harmonic" : "secant";
}

bool parse_definition(std::string_view text, Definition& out) noexcept {
  if (text == "first-harmonic" || text == "first_harmonic") {
    out = Definition::FirstHarmonic;
    return true;
  }
  if (text == "secant") {
    out = Definition::Secant;
    return true;
  }
  return false;
}

std::string_view to_string(RangeStatus r) noexcept {
  switch (r) {
    case RangeStatus::Inside: return "inside";
    case RangeStatus::BelowRange: return "below-range";
    case RangeStatus::AboveRange: return "above-range";
  }
  return "inside";
}

}  // namespace wri
