#pragma once
// Truths shared by the calibration tests that are not the project's own generator family.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "wri/calibration/identification.hpp"
#include "wri/core/masing.hpp"

namespace wri::test {

/// A tanh backbone F = k_inf u + F_y tanh(u / u_y) (k_inf 2000 N/m, F_y 10 N, u_y 0.2 mm) through
/// `elements` Masing elements, break points log-spaced over 1 um - 4 mm.
inline MasingModel tanh_truth(int elements = 23) {
  const double k_inf = 2000.0, fy = 10.0, uy = 2e-4;
  std::vector<BreakPoint> bp;
  for (int i = 0; i <= elements; ++i) {
    const double u = 1e-6 * std::pow(4e-3 / 1e-6, i / static_cast<double>(elements));
    bp.push_back({u, k_inf * u + fy * std::tanh(u / uy)});
  }
  const auto r = masing_from_backbone(bp);
  EXPECT_EQ(r.status, IdentificationStatus::Ok) << r.message;
  return MasingModel(r.parameters.k_inf, r.parameters.elements);
}

}  // namespace wri::test
