// The FRF calibration's folds (frf_fit.hpp): leave-one-level-out with three or more levels, one
// direction with two, the error band with the mass line of force tests, and the effect rule on
// the folds' evidence - on generated driving-point accelerance (HBM, frf_support.hpp) with and
// without an undeclared added mass, over seeds, level counts and noise levels.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "frf_support.hpp"
#include "wri/calibration/frf_fit.hpp"
#include "wri/core/input_error.hpp"

namespace {
using namespace wri;
using namespace wri::calibration;
using namespace wri::calibration::frf;
using wri::test::frf_synthesise;
using wri::test::frf_truth;
using wri::test::geometric_levels;

constexpr double kMass = 2.59;
constexpr double kAddedMassFraction = 0.12;
// "explained": the final held-out error within 1.5 x the noise of the data (here the true noise).
constexpr double kExplainedFactor = 1.5;
// The first-harmonic description the fit runs through differs from HBM by up to ~0.4 % on these
// curves (docs/frf_fit.md): it adds in quadrature to the noise.
constexpr double kFirstHarmonicError = 0.004;
// An added mass sized within 5 %.
constexpr double kAddedMassTolerance = 0.05;

std::string effect_list(const SystemResult& r) {
  std::string s;
  for (const Effect& e : r.effects) s += (s.empty() ? "" : ", ") + e.name;
  return s.empty() ? "none" : s;
}

void print(const char* what, const SystemResult& r) {
  std::printf("%s: %s, baseline %.3g %%, final %.3g %%, noise %.3g %%, effects %s\n", what, r.fold_scheme.c_str(),
              100 * r.baseline_error, 100 * r.final_error, 100 * r.noise, effect_list(r).c_str());
  for (const FrfFold& f : r.folds)
    std::printf("  fold held out %zu: %.3g %% -> %.3g %%\n", f.held_out.empty() ? 99 : f.held_out[0],
                100 * f.baseline_error, 100 * f.final_error);
  for (const auto& e : r.estimates)
    std::printf("  level %g: f_r %.4g Hz, Z %.3g mm, eta %.3g\n", e.level, e.frequency_hz, 1e3 * e.z_m, e.loss_factor);
  for (const Rejected& x : r.rejected) std::printf("  rejected %s: %s\n", x.name.c_str(), x.reason.c_str());
  for (const Effect& x : r.effects) std::printf("  added %s: %s\n", x.name.c_str(), x.evidence.c_str());
}

// The case: driving-point accelerance at 4 force levels over a 37x range, 0.5 % noise, an
// undeclared 12 % added mass. Every level is predicted once from the other three; added_mass is
// named and sized, and the final held-out error is within 1.5x the noise (with the first-harmonic
// description's own error).
TEST(FrfFolds, AddedMassFoundOverFourLevelsOf37x) {
  const double noise = 0.005;
  const FrfData data = frf_synthesise(frf_truth(kMass * (1 + kAddedMassFraction)), geometric_levels(0.5, 18.5, 4),
                                      FrfKind::Accelerance, noise, 7);
  const SystemResult r = calibrate(data, frf_truth(kMass));
  print("37x, 12 % mass", r);
  EXPECT_EQ(r.fold_scheme, "leave-one-level-out");
  ASSERT_EQ(r.folds.size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) {
    ASSERT_EQ(r.folds[f].held_out, std::vector<std::size_t>{f});
    EXPECT_EQ(r.folds[f].fitted.size(), 3u);
  }
  for (const LevelError& e : r.baseline_levels) EXPECT_TRUE(e.held_out);
  ASSERT_FALSE(r.effects.empty());
  EXPECT_EQ(r.effects.front().name, "added_mass");
  EXPECT_NEAR(r.final_model.added_mass_kg, kAddedMassFraction * kMass,
              kAddedMassTolerance * kAddedMassFraction * kMass);
  // The highest level reaches amplitudes no other does: its fold extrapolates, is reported, and
  // does not decide. The deciding folds end within 1.5x the noise, each having fallen.
  std::size_t extrapolated = 0;
  for (const FrfFold& f : r.folds) {
    extrapolated += f.extrapolated;
    if (!f.extrapolated) {
      EXPECT_LT(f.final_error, f.baseline_error);
    }
  }
  EXPECT_EQ(extrapolated, 1u);
  EXPECT_TRUE(r.folds.back().extrapolated);
  EXPECT_LE(r.decision_final_error, kExplainedFactor * std::hypot(noise, kFirstHarmonicError));
  EXPECT_LT(r.decision_final_error, 0.1 * r.decision_baseline_error);
  EXPECT_TRUE(r.explained);
  const nlohmann::json j = r.summary_json();
  EXPECT_EQ(j.at("fold_scheme").get<std::string>(), "leave-one-level-out");
  EXPECT_EQ(j.at("folds").size(), 4u);
  EXPECT_EQ(j.at("level_errors").size(), 4u);
  EXPECT_TRUE(j.at("folds").at(3).at("extrapolated").get<bool>());
}

// The model-free noise estimate on generated curves with a known noise: within [0.7, 1.4] of it,
// and below 0.3 % without noise (the curves' own shape).
TEST(FrfFolds, NoiseEstimateMeasuresTheNoise) {
  constexpr double kCleanLimit = 0.003;
  for (const double noise : {0.0, 0.002, 0.005, 0.02}) {
    const FrfData data =
        frf_synthesise(frf_truth(kMass), geometric_levels(0.5, 18.5, 4), FrfKind::Accelerance, noise, 5);
    const double est = estimate_noise(data);
    std::printf("noise %.3g %%: estimated %.3g %%\n", 100 * noise, 100 * est);
    if (noise == 0.0) {
      EXPECT_LT(est, kCleanLimit);
    } else {
      EXPECT_GT(est, 0.7 * noise);
      EXPECT_LT(est, 1.4 * std::hypot(noise, kCleanLimit / 2));
    }
  }
}

// The same data without the added mass: nothing is added, over seeds and noise levels.
TEST(FrfFolds, NoEffectWithoutAddedMass) {
  for (const double noise : {0.0, 0.005, 0.02})
    for (const unsigned seed : {1u, 2u}) {
      if (noise != 0.005 && seed > 1) continue;
      const FrfData data =
          frf_synthesise(frf_truth(kMass), geometric_levels(0.5, 18.5, 4), FrfKind::Accelerance, noise, seed);
      const SystemResult r = calibrate(data, frf_truth(kMass));
      print(("no mass, noise " + std::to_string(noise) + ", seed " + std::to_string(seed)).c_str(), r);
      EXPECT_TRUE(r.effects.empty()) << "noise " << noise << " seed " << seed << ": " << effect_list(r);
    }
}

// Three and six levels: leave-one-level-out (six: the mass found); two levels: one direction (the
// higher predicted from the lower), reported as such.
TEST(FrfFolds, LevelCounts) {
  for (const int count : {3, 6}) {
    // three levels over 8x (1.5 .. 12 N): over 37x each fold would fit 11 parameters on two levels
    // 6x apart (docs/calibration.md §FRF effects)
    const FrfData data =
        frf_synthesise(frf_truth(kMass * (1 + kAddedMassFraction)),
                       count == 3 ? geometric_levels(1.5, 12.0, 3) : geometric_levels(0.5, 18.5, count),
                       FrfKind::Accelerance, 0.005, 3);
    const SystemResult r = calibrate(data, frf_truth(kMass));
    print((std::to_string(count) + " levels, 12 % mass").c_str(), r);
    EXPECT_EQ(r.folds.size(), static_cast<std::size_t>(count));
    if (count == 3) {
      // Three levels find the mass in 4 of 6 study draws (each fold fits two levels): never a
      // wrong effect, though.
      for (const Effect& e : r.effects) EXPECT_EQ(e.name, "added_mass");
      continue;
    }
    ASSERT_FALSE(r.effects.empty()) << count << " levels";
    EXPECT_EQ(r.effects.front().name, "added_mass");
  }
  const FrfData two = frf_synthesise(frf_truth(kMass), geometric_levels(0.5, 18.5, 2), FrfKind::Accelerance, 0.005, 3);
  const SystemResult r = calibrate(two, frf_truth(kMass));
  print("2 levels, no mass", r);
  EXPECT_EQ(r.fold_scheme, "one direction");
  ASSERT_EQ(r.folds.size(), 1u);
  EXPECT_EQ(r.folds[0].fitted, std::vector<std::size_t>{0});
  EXPECT_EQ(r.folds[0].held_out, std::vector<std::size_t>{1});
  const nlohmann::json j = r.summary_json();
  EXPECT_EQ(j.at("fold_scheme").get<std::string>(), "one direction");
  EXPECT_NE(j.at("error_band").get<std::string>().find("mass line"), std::string::npos);
}

// Force tests: the error band holds every point above the resonance (the mass line) besides the
// resonance band; base tests only the resonance band.
TEST(FrfFolds, ForceTestBandHoldsTheMassLine) {
  FrfLevel lv;
  lv.level = 1.0;
  lv.frequency_hz = {10, 11, 12, 13, 14, 15, 16, 17};
  lv.value = {0.2, 0.5, 0.9, 1.0, 0.8, 0.5, 0.45, 0.42};
  EXPECT_EQ(band_points(lv, 0.7), (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(error_band(lv, FrfKind::Transmissibility, 0.7), (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(error_band(lv, FrfKind::Accelerance, 0.7), (std::vector<std::size_t>{2, 3, 4, 5, 6, 7}));
}

// In-memory levels go through the checks the files do (make_frf), with the same messages naming
// the source and the row.
TEST(FrfFolds, ArraysCheckedLikeFiles) {
  FrfLevel a;
  a.level = 2.0;
  a.file = "<frf>[level 0]";
  a.frequency_hz = {10, 11, 12, 13, 14};
  a.value = {0.5, 0.8, 1.0, 0.8, 0.6};
  FrfLevel b = a;
  b.level = 1.0;
  b.file = "<frf>[level 1]";
  const FrfData d = make_frf(FrfKind::Accelerance, {a, b}, {"<frf>"});
  ASSERT_EQ(d.levels.size(), 2u);
  EXPECT_EQ(d.levels[0].level, 1.0);  // sorted
  EXPECT_EQ(d.levels[0].lines, (std::vector<int>{1, 2, 3, 4, 5}));
  const auto message = [](std::vector<FrfLevel> levels) {
    try {
      make_frf(FrfKind::Accelerance, std::move(levels), {"<frf>"});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FrfLevel bad = a;
  bad.frequency_hz[3] = 11.5;
  EXPECT_EQ(message({bad}).rfind("<frf>[level 0]:4: frequencies must increase strictly", 0), 0u) << message({bad});
  bad = a;
  bad.value[2] = std::nan("");
  EXPECT_EQ(message({bad}).rfind("<frf>[level 0]:3: accelerance must be finite and > 0", 0), 0u) << message({bad});
  bad = a;
  bad.value = {1.0, 0.8, 0.7, 0.6, 0.5};
  EXPECT_NE(message({bad}).find("the largest value is at the start"), std::string::npos) << message({bad});
  EXPECT_NE(message({a, a}).find("level 2 is also given in"), std::string::npos) << message({a, a});
}

// The study behind SystemOptions::fold_margin (docs/calibration.md §FRF effects): draws with and
// without an undeclared 12 % added mass over level counts, noise levels and seeds. Run by hand:
// test_calibration_frf_folds --gtest_also_run_disabled_tests --gtest_filter='*Study*'
TEST(FrfFolds, DISABLED_Study) {
  std::printf(
      "| levels | noise | seed | mass | baseline (deciding folds) | final (deciding) | final (all folds) | noise est. "
      "| effects | best candidate | every fold | drop / max(noise, 1 %%) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const int count : {3, 4, 6})
    for (const double noise : {0.002, 0.01})
      for (const unsigned seed : {11u, 12u, 13u})
        for (const bool mass : {false, true}) {
          const FrfData data =
              frf_synthesise(frf_truth(kMass * (mass ? 1 + kAddedMassFraction : 1.0)),
                             count == 3 ? geometric_levels(1.5, 12.0, 3) : geometric_levels(0.5, 18.5, count),
                             FrfKind::Accelerance, noise, seed);
          CalibrationOptions o;
          o.system.fold_margin = 0.0;  // record what every candidate reached
          o.system.rules.max_effects = 1;
          const SystemResult r = calibrate(data, frf_truth(kMass), o);
          // the candidate with the best held-out error: added (statistic) or rejected
          std::string name = "-";
          double stat = 0.0;
          double best = 1e9;
          bool every = true;
          for (const Effect& e : r.effects) name = e.name, stat = e.statistic, best = e.error_after;
          if (r.effects.empty())
            for (const Rejected& x : r.rejected)
              if (x.error_after < best)
                best = x.error_after, stat = x.statistic, name = x.name,
                every = x.reason.find("falls in only") == std::string::npos;
          std::printf("| %d | %.1f %% | %u | %s | %.3g %% | %.3g %% | %.3g %% | %.3g %% | %s | %s | %s | %.2f |\n",
                      count, 100 * noise, seed, mass ? "12 %" : "none", 100 * r.decision_baseline_error,
                      100 * r.decision_final_error, 100 * r.final_error, 100 * r.noise, effect_list(r).c_str(),
                      name.c_str(), every ? "yes" : "no", stat);
          std::fflush(stdout);
        }
}

}  // namespace
