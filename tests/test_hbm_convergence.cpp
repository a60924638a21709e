// Convergence of HBM in the number of harmonics H = 1, 3, 7, 15, 31 on thesis-bilinear (Jenkins
// corners: slow, algebraic convergence) and bouc-wen-benchmark (smooth: fast), at fixed
// frequencies around resonance, with the same sample count for every H so that only H varies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "wri/core/io.hpp"
#include "wri/hbm/solver.hpp"

namespace {

using namespace wri;

const std::vector<int> kH = {1, 3, 7, 15, 31};

struct Case {
  std::string file;
  hbm::Excitation excitation;
  std::vector<double> frequencies_hz;
  double tol_h15;  // |T1(15) - T1(31)| / |T1(31)| allowed
};

void run(const Case& c) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  const System sys = io::read_system(std::string(dir ? dir : ".") + "/validation/cases/" + c.file);
  std::vector<std::vector<hbm::Point>> pts(kH.size());
  for (std::size_t k = 0; k < kH.size(); ++k) {
    hbm::Options o;
    o.harmonics = kH[k];
    o.samples = 2048;
    hbm::HarmonicBalance solver(sys, o);
    for (std::size_t i = 0; i < c.frequencies_hz.size(); ++i) {
      std::vector<double> start;
      if (k > 0) {  // the previous H's solution, padded with zeros
        start = pts[k - 1][i].coefficients;
        start.resize(static_cast<std::size_t>(2 * kH[k] + 1), 0.0);
      }
      const hbm::Point p = solver.solve(c.excitation, c.frequencies_hz[i], start);
      ASSERT_TRUE(p.converged()) << c.file << " H=" << kH[k] << " f=" << c.frequencies_hz[i];
      pts[k].push_back(p);
    }
  }
  const std::size_t ref = kH.size() - 1;
  for (std::size_t i = 0; i < c.frequencies_hz.size(); ++i) {
    std::printf("%s f = %6.2f Hz: |T1|(31) = %.6f, peak ratio(31) = %.6f\n", c.file.c_str(), c.frequencies_hz[i],
                pts[ref][i].transmissibility(), pts[ref][i].peak_acceleration_ratio);
    double prev = 1.0;
    for (std::size_t k = 0; k + 1 < kH.size(); ++k) {
      const double e = std::abs(pts[k][i].transmissibility() - pts[ref][i].transmissibility()) / pts[ref][i].transmissibility();
      const double ea = std::abs(pts[k][i].peak_acceleration_ratio - pts[ref][i].peak_acceleration_ratio) /
                        pts[ref][i].peak_acceleration_ratio;
      std::printf("   H = %2d: |T1| error %.2e, peak acceleration ratio error %.2e\n", kH[k], e, ea);
      // Monotone to within a small floor (the H = 31 reference's own truncation).
      EXPECT_LE(e, std::max(prev, 1e-6)) << c.file << " H=" << kH[k];
      prev = e;
      if (kH[k] == 15) {
        EXPECT_LE(e, c.tol_h15) << c.file;
      }
    }
  }
}

TEST(HbmConvergence, ThesisBilinearInHarmonics) {
  run({"thesis-bilinear.json", hbm::Excitation::base_displacement(0.075e-3), {21.5, 23.0, 26.0, 30.0}, 2e-4});
}

TEST(HbmConvergence, BoucWenBenchmarkInHarmonics) {
  run({"bouc-wen-benchmark.json", hbm::Excitation::force(2.0), {25.0, 33.0, 38.0, 45.0}, 1e-5});
}

}  // namespace
