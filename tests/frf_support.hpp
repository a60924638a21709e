#pragma once
// Generated system frequency responses for the FRF calibration tests (frf_fit.hpp): a Masing
// truth on four isolators, its responses by harmonic balance (H = 5, odd harmonics: an independent
// method from the first-harmonic iterative solver the fit runs through), optionally with
// multiplicative measurement noise.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "wri/calibration/frf_fit.hpp"
#include "wri/calibration/identification.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/solver.hpp"

namespace wri::test {

/// Per isolator: the type-B-like backbone F = k_slip u + (k_stick - k_slip) u_c (1 - exp(-u/u_c))
/// (docs/design.md §typeB-masing23) reduced to 4 Masing elements (break points 0.02 .. 1 mm).
inline System frf_truth(double mass_kg) {
  const double k_stick = 60000.0, k_slip = 5000.0, u_c = 1e-4;
  std::vector<BreakPoint> bb;
  for (int i = 0; i < 5; ++i) {
    const double u = 2e-5 * std::pow(50.0, i / 4.0);
    bb.push_back({u, k_slip * u + (k_stick - k_slip) * u_c * (1.0 - std::exp(-u / u_c))});
  }
  const IdentificationResult id = masing_from_backbone(bb);
  EXPECT_EQ(id.status, IdentificationStatus::Ok) << id.message;
  System s;
  s.name = "truth";
  s.mass_kg = mass_kg;
  s.isolators = 4;
  s.isolator = std::make_shared<MasingModel>(id.parameters.k_inf, id.parameters.elements);
  return s;
}

/// |X_1/Y| (base levels) or w^2 |X_1/F| (force levels) by HBM on a log grid of `points` from 0.75
/// to 1.3 times the iterative resonance of each level, each value times (1 + noise * N(0, 1)) drawn
/// with `seed`.
inline calibration::frf::FrfData frf_synthesise(const System& s, const std::vector<double>& levels,
                                                calibration::frf::FrfKind kind, double noise = 0.0, unsigned seed = 1,
                                                int points = 31) {
  using namespace calibration::frf;
  constexpr double kPi = 3.14159265358979323846;
  FrfData d;
  d.kind = kind;
  hbm::Options ho;
  ho.harmonics = 5;
  ho.odd_only = true;
  hbm::HarmonicBalance hb(s, ho);
  const iterative::IterativeSolver it(s, Definition::FirstHarmonic);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto value = [&](double f, double response) {
    const double w = 2 * kPi * f;
    return kind == FrfKind::Transmissibility ? response : w * w * response;
  };
  for (double level : levels) {
    const iterative::Excitation e = excitation_of(kind, level);
    double f_r = 0.0, v_max = 0.0;
    for (double f = 8.0; f < 80.0; f *= 1.005) {
      const auto p = it.solve(e, f);
      for (const auto& x : p)
        if (x.converged() && value(f, x.transmissibility()) > v_max) v_max = value(f, x.transmissibility()), f_r = f;
    }
    FrfLevel lv;
    lv.level = level;
    lv.file = "synthetic";
    std::vector<double> q;
    for (int i = 0; i < points; ++i) {
      const double f = 0.75 * f_r * std::pow(1.3 / 0.75, static_cast<double>(i) / (points - 1));
      hbm::Point p = hb.solve(e, f, q);
      if (!p.converged()) p = hb.solve(e, f);
      EXPECT_TRUE(p.converged()) << "HBM at " << f << " Hz, level " << level;
      q = p.coefficients;
      lv.frequency_hz.push_back(f);
      lv.value.push_back(value(f, p.transmissibility()) * (1.0 + noise * normal(rng)));
      lv.lines.push_back(i + 2);
    }
    d.levels.push_back(std::move(lv));
  }
  return d;
}

/// `count` levels spaced geometrically from `lo` to `hi`.
inline std::vector<double> geometric_levels(double lo, double hi, int count) {
  std::vector<double> v;
  for (int i = 0; i < count; ++i) v.push_back(lo * std::pow(hi / lo, count == 1 ? 0.0 : i / (count - 1.0)));
  return v;
}

}  // namespace wri::test
