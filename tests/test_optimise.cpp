// wri optimise (apps/cmd_optimise.cpp): the optimum it writes satisfies the constraints when
// checked here from the library (static deflection from the backbone, isolation onset and peak from
// the iterative solver), is no worse than a grid search over the same space, and a bad spec is
// refused with its JSON path, exit code 3 and no output files.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/iterative/iterative.hpp"

namespace {

namespace fs = std::filesystem;
using wri::test::run_wri;
using wri::test::source_path;

constexpr double kG = 9.80665;
/// Constraints hold to this relative margin (COBYLA's constraint tolerance is 1e-6).
constexpr double kConstraintTol = 1e-5;
/// The optimum's peak |T| may exceed the best feasible point of the grid below by at most this
/// fraction (the grid is finer than the command's start scan but not dense: 1 %).
constexpr double kGridTolerance = 0.01;

// The test spec: small enough for a unit test (under ASan too).
const std::vector<int> kCounts = {3, 4, 6};
constexpr double kScaleMin = 0.3, kScaleMax = 3.0, kPreloadMax = 30.0, kMass = 2.59;
constexpr double kFrom = 5.0, kTo = 200.0, kSagMax = 1e-3, kOnsetMax = 80.0, kViscous = 10.0;
constexpr int kFrequencies = 60;
const std::vector<double> kLevelsG = {0.25, 1.0};

std::string spec_text(const std::string& isolator) {
  nlohmann::json j = {{"isolator", isolator},
                      {"mass_kg", kMass},
                      {"viscous_Ns_per_m", kViscous},
                      {"isolator_counts", kCounts},
                      {"scale", {kScaleMin, kScaleMax}},
                      {"preload_N", {0.0, kPreloadMax}},
                      {"band_hz", {kFrom, kTo}},
                      {"frequencies", kFrequencies},
                      {"base_accel_g", kLevelsG},
                      {"sag_max_m", kSagMax},
                      {"isolation_onset_max_hz", kOnsetMax},
                      {"max_evaluations", 40},
                      {"scan", {5, 2}}};
  return j.dump(2);
}

struct Check {
  double peak = std::numeric_limits<double>::infinity();  ///< inf: unbounded or none converged
  double onset = std::numeric_limits<double>::infinity();
};

/// Peak |T| and isolation onset of a system over the spec's band and levels, from the library.
Check check(const wri::System& s) {
  const wri::iterative::IterativeSolver solver(s, wri::Definition::FirstHarmonic);
  std::vector<double> f;
  for (int i = 0; i < kFrequencies; ++i) f.push_back(kFrom * std::pow(kTo / kFrom, i / double(kFrequencies - 1)));
  Check c{0.0, 0.0};
  for (double g : kLevelsG) {
    const auto sw = wri::iterative::sweep(solver, wri::iterative::Excitation::base_acceleration(g * kG), f);
    const auto sum = wri::iterative::summarize(solver, sw);
    c.peak = (!sum.has_peak || sum.peak_unbounded) ? std::numeric_limits<double>::infinity()
                                                   : std::max(c.peak, sum.peak_response);
    c.onset = std::max(c.onset, !sum.has_isolation_onset ? std::numeric_limits<double>::infinity()
                                                         : (sum.isolation_at_start ? kFrom : sum.isolation_onset_hz));
  }
  return c;
}

class Optimise : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("wri_test_optimise_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    catalogue = source_path("apps/examples/typeB-hardening.json");
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
  std::string catalogue;
};

TEST_F(Optimise, OptimumSatisfiesTheConstraintsAndBeatsAGridSearch) {
  std::ofstream(dir / "spec.json") << spec_text(catalogue);
  const auto r = run_wri("optimise " + (dir / "spec.json").string() + " --history " + (dir / "h.csv").string() +
                         " --out " + (dir / "opt.json").string());
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  // a resonance frequency printed says at which of the spec's levels it was taken
  EXPECT_TRUE(std::regex_search(r.out, std::regex("optimum: .* at [0-9.]+ Hz \\(at the (0\\.25|1) g level\\)")))
      << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("n = [0-9]+: best peak .* Hz \\(at the (0\\.25|1) g level\\)")))
      << r.out;
  const wri::System opt = wri::io::read_system((dir / "opt.json").string());  // what wri sweep reads
  const auto* m = dynamic_cast<const wri::MasingModel*>(opt.isolator.get());
  ASSERT_NE(m, nullptr);
  ASSERT_TRUE(std::find(kCounts.begin(), kCounts.end(), opt.isolators) != kCounts.end());
  // Static sag: the set carries weight + preload P at u_s, with 0 <= P <= preload max.
  const double u_s = -opt.preload_m;
  EXPECT_GT(u_s, 0.0);
  EXPECT_LE(u_s, kSagMax * (1.0 + kConstraintTol));
  const double preload = opt.isolators * m->backbone_force(u_s) - kMass * kG;
  EXPECT_GE(preload, -1e-6 * kMass * kG);
  EXPECT_LE(preload, kPreloadMax * (1.0 + kConstraintTol) + 1e-6);
  // The scale is the ratio of the backbones, inside the box.
  const wri::MasingModel base = *std::dynamic_pointer_cast<const wri::MasingModel>(wri::io::read_isolator(catalogue));
  const double scale = m->backbone_force(1e-3) / base.backbone_force(1e-3);
  EXPECT_GE(scale, kScaleMin * (1.0 - 1e-12));
  EXPECT_LE(scale, kScaleMax * (1.0 + 1e-12));
  const Check c = check(opt);
  EXPECT_LE(c.onset, kOnsetMax * (1.0 + kConstraintTol));
  ASSERT_TRUE(std::isfinite(c.peak));

  // Grid search over the same space: 9 log-spaced scales x 4 preloads per count.
  double grid_best = std::numeric_limits<double>::infinity();
  for (int n : kCounts)
    for (int i = 0; i < 9; ++i)
      for (int k = 0; k < 4; ++k) {
        const double s = kScaleMin * std::pow(kScaleMax / kScaleMin, i / 8.0), p = kPreloadMax * k / 3.0;
        std::vector<wri::JenkinsElement> el = base.elements();
        for (auto& e : el) e = {e.k * s, e.slip_force * s};
        auto model = std::make_shared<const wri::MasingModel>(
            std::array<double, 3>{base.poly()[0] * s, base.poly()[1] * s, base.poly()[2] * s}, el);
        // u_s from n F_b(u_s) = m g + P by bisection.
        double lo = 0.0, hi = 1.0;
        if (n * model->backbone_force(hi) < kMass * kG + p) continue;
        for (int it = 0; it < 200; ++it) {
          const double mid = 0.5 * (lo + hi);
          (n * model->backbone_force(mid) < kMass * kG + p ? lo : hi) = mid;
        }
        if (hi > kSagMax) continue;
        wri::System sys;
        sys.mass_kg = kMass;
        sys.isolators = n;
        sys.viscous_Ns_per_m = kViscous;
        sys.isolator = model;
        sys.preload_m = -hi;
        const Check g = check(sys);
        if (g.onset <= kOnsetMax) grid_best = std::min(grid_best, g.peak);
      }
  ASSERT_TRUE(std::isfinite(grid_best)) << "no feasible grid point: the test spec has no solution";
  EXPECT_LE(c.peak, grid_best * (1.0 + kGridTolerance)) << r.out;

  // The history lists every evaluation, the optimum among them as feasible.
  std::ifstream h(dir / "h.csv");
  std::string header, line;
  std::getline(h, header);
  EXPECT_EQ(header.rfind("evaluation,phase,isolators,scale,preload_N,static_deflection_m", 0), 0u);
  int rows = 0, feasible = 0;
  while (std::getline(h, line)) {
    ++rows;
    feasible += line.size() >= 5 && line.compare(line.size() - 4, 4, "true") == 0;
  }
  EXPECT_GT(rows, int(kCounts.size()) * 10);
  EXPECT_GT(feasible, 0);
}

TEST_F(Optimise, BadSpecGetsItsJsonPathAndExitCode3) {
  const auto expect_refused = [&](nlohmann::json spec, const std::string& message) {
    std::ofstream(dir / "bad.json") << spec.dump();
    const auto r = run_wri("optimise " + (dir / "bad.json").string() + " --history " + (dir / "h.csv").string() +
                           " --out " + (dir / "opt.json").string());
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find((dir / "bad.json").string() + ": at " + message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "h.csv"));
    EXPECT_FALSE(fs::exists(dir / "opt.json"));
  };
  const nlohmann::json good = nlohmann::json::parse(spec_text(catalogue));
  auto spec = good;
  spec["scale"] = {2.0, 1.0};
  expect_refused(spec, "scale[1]: must be >= scale[0]");
  spec = good;
  spec["isolator_counts"] = {4, 2.5};
  expect_refused(spec, "isolator_counts[1]: must be a whole number");
  spec = good;
  spec["isolator"] = source_path("validation/cases/bouc-wen-benchmark.json");
  expect_refused(spec, "isolator: is a bouc_wen model");
  spec = good;
  spec["sag_max"] = 1e-3;
  expect_refused(spec, "sag_max: unknown key");
  spec = good;
  spec["base_accel_g"] = {0.5, -1.0};
  expect_refused(spec, "base_accel_g[1]: must be > 0");
}

}  // namespace
