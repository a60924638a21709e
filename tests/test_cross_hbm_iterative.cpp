// Cross-check of two independent solvers that share only the model: harmonic balance with H = 1 is
// the iterative method with the first-harmonic definition (robust mode), on thesis-bilinear at the
// nine base amplitudes of thesis Fig. 3.14.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "wri/core/io.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/iterative.hpp"

namespace {

using namespace wri;
using cplx = std::complex<double>;
/// H = 1 against the iterative solver (first-harmonic definition): 1e-8 relative.
constexpr double kFirstHarmonicTol = 1e-8;

std::string source(const std::string& rel) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + rel;
}

// H = 1 is the iterative method with the first-harmonic definition.

TEST(HbmFirstHarmonic, EqualsIterativeRobustOnThesisBilinear) {
  const System sys = io::read_system(source("validation/cases/thesis-bilinear.json"));
  iterative::Options io_opt;
  io_opt.residual_tolerance = 1e-13;
  const iterative::IterativeSolver ref(sys, Definition::FirstHarmonic, io_opt);
  hbm::Options o;
  o.harmonics = 1;
  o.samples = 1 << 17;  // Jenkins corners: the AFT harmonics converge like 1/N^2
  o.residual_tolerance = 1e-13;
  hbm::HarmonicBalance solver(sys, o);
  double worst = 0.0;
  int compared = 0;
  // The nine base amplitudes of thesis Fig. 3.14 over 5 - 100 Hz.
  for (double level : {0.01e-3, 0.02e-3, 0.035e-3, 0.05e-3, 0.075e-3, 0.1e-3, 0.2e-3, 0.5e-3, 1.0e-3}) {
    const auto e = hbm::Excitation::base_displacement(level);
    for (int i = 0; i < 24; ++i) {
      const double f = 5.0 * std::pow(20.0, i / 23.0);
      const iterative::PointResult pr = ref.solve(e, f);
      for (const iterative::Solution& s : pr) {
        if (!s.converged()) continue;
        // Start at the iterative solution: the same branch.
        const cplx z = (s.response - 1.0) * level;
        const hbm::Point p = solver.solve(e, f, {0.0, z.real(), -z.imag()});
        ASSERT_TRUE(p.converged()) << level << " " << f << " " << to_string(p.status);
        const double err = std::abs(p.first_harmonic_amplitude() - s.z_m) / s.z_m;
        const double err_t = std::abs(p.response - s.response) / std::abs(s.response);
        worst = std::max({worst, err, err_t});
        ++compared;
        EXPECT_LE(err, kFirstHarmonicTol) << level << " " << f;
        EXPECT_LE(err_t, kFirstHarmonicTol) << level << " " << f;
      }
    }
  }
  EXPECT_GT(compared, 200);
  std::printf("H = 1 vs iterative: %d solutions, worst relative error %.2e\n", compared, worst);
}

}  // namespace
