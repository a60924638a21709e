// Identification of an isolator model from system frequency responses (frf_fit.hpp).
// Truths are Masing systems; their responses are synthesised by harmonic balance (H = 5, an
// independent method from the first-harmonic iterative solver the fit runs through).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>

#include "wri/calibration/frf_fit.hpp"
#include "wri/calibration/identification.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/hbm/solver.hpp"
#include "wri/iterative/solver.hpp"

namespace {
using namespace wri;
using namespace wri::calibration;
using namespace wri::calibration::frf;
constexpr double kPi = 3.14159265358979323846;

// Prediction of held-out levels near resonance: RMS relative error of |T| over the band.
constexpr double kHeldOutTolerance = 0.02;
// An undeclared added mass is sized within 5 %.
constexpr double kAddedMassTolerance = 0.05;

/// Per isolator: the type-B-like backbone F = k_slip u + (k_stick - k_slip) u_c (1 - exp(-u/u_c))
/// (docs/design.md §typeB-masing23) reduced to 4 Masing elements (break points 0.02 .. 1 mm).
System truth_system(double mass_kg) {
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

/// |X_1/Y| (base levels) or w^2 |X_1/F| (force levels) by HBM (H = 5, odd harmonics) on a log grid
/// from 0.75 to 1.3 times the iterative resonance of each level.
FrfData synthesise(const System& s, const std::vector<double>& levels, FrfKind kind = FrfKind::Transmissibility,
                   int points = 31) {
  FrfData d;
  d.kind = kind;
  hbm::Options ho;
  ho.harmonics = 5;
  ho.odd_only = true;
  hbm::HarmonicBalance hb(s, ho);
  const iterative::IterativeSolver it(s, Definition::FirstHarmonic);
  const auto value = [&](double f, double response) {
    const double w = 2 * kPi * f;
    return kind == FrfKind::Transmissibility ? response : w * w * response;
  };
  for (double level : levels) {
    const iterative::Excitation e = excitation_of(kind, level);
    double f_r = 0.0, v_max = 0.0;
    for (double f = 8.0; f < 60.0; f *= 1.005) {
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
      lv.value.push_back(value(f, p.transmissibility()));
      lv.lines.push_back(i + 2);
    }
    d.levels.push_back(std::move(lv));
  }
  return d;
}

const std::vector<double> kLevels{0.01e-3, 0.02e-3, 0.04e-3, 0.08e-3};
const std::vector<double> kForces{1.5, 3.0, 6.0, 12.0};  // N: about the same amplitudes at resonance

std::string fmt_row(double f, double level, double value) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g\n", f, level, value);
  return buf;
}

TEST(FrfFit, HeldOutLevelsPredictedWithinTwoPercent) {
  const System truth = truth_system(2.59);
  const FrfData data = synthesise(truth, kLevels);
  for (const auto& e : level_errors(data, truth, 0.7, {}))
    std::printf("truth by the iterative solver against HBM, level %g mm: RMS %.3g %%\n", e.level * 1e3, 100 * e.rms);
  CalibrationOptions o;
  o.system.held_out = {1, 2};  // fitted on the lowest and the highest level
  const auto t0 = std::chrono::steady_clock::now();
  const SystemResult r = calibrate(data, truth, o);
  std::printf("baseline fit: %s, %d evaluations, in-sample %.3g %%; calibrate %.2f s; seed: %s\n",
              r.baseline.status.c_str(), r.baseline.evaluations, 100 * r.baseline.error,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), r.seed_note.c_str());
  for (const auto& e : r.baseline_levels) {
    double mx = 0.0;
    for (double x : e.relative_error) mx = std::max(mx, std::abs(x));
    std::printf("level %g mm%s: RMS %.3g %%, max %.3g %% over %zu band points\n", e.level * 1e3,
                e.held_out ? " (held out)" : "", 100 * e.rms, 100 * mx, e.relative_error.size());
    if (e.held_out) {
      EXPECT_LE(e.rms, kHeldOutTolerance) << "level " << e.level;
    }
  }
}

// A shaker coupling the fitter is not told about (§6.2.6): driving-point accelerance at four force
// levels of the truth with 12 % more mass; the loop must name added_mass and size it within 5 %.
// (Transmissibility cannot tell an added mass from stiffer isolators: m z'' + n f(z) = -m y''
// depends on f / m only. The accelerance's mass line, 1 / m above resonance, can.)
TEST(FrfFit, UndeclaredAddedMassFoundAndSized) {
  const double m = 2.59, dm = 0.12 * m;
  const FrfData data = synthesise(truth_system(m + dm), kForces, FrfKind::Accelerance);
  const System declared = truth_system(m);
  const SystemResult r = calibrate(data, declared);
  std::printf("baseline %.3g %%, final %.3g %%, noise %.3g %%\n", 100 * r.baseline_error, 100 * r.final_error,
              100 * r.noise);
  for (const auto& e : r.baseline_levels) std::printf("  baseline level %g N: %.3g %%\n", e.level, 100 * e.rms);
  ASSERT_FALSE(r.effects.empty()) << "no effect added";
  ASSERT_EQ(r.effects.front().name, "added_mass") << r.effects.front().evidence;
  const double found = r.effects.front().parameters.at("mass_kg");
  std::printf("added mass %.4g kg (true %.4g kg): %s\n", found, dm, r.effects.front().evidence.c_str());
  EXPECT_NEAR(found, dm, kAddedMassTolerance * dm);
  EXPECT_NEAR(r.final_model.added_mass_kg, dm, kAddedMassTolerance * dm);  // the refit on every level too
  EXPECT_LT(r.final_error, 0.5 * r.baseline_error);
  for (const Effect& e : r.effects) std::printf("effect %s: %.3g %%\n", e.name.c_str(), 100 * e.error_after);
}

// Clean data from the model family itself: nothing to add.
TEST(FrfFit, CleanDataAddsNoEffect) {
  const System truth = truth_system(2.59);
  const FrfData data = synthesise(truth, kLevels);
  const SystemResult r = calibrate(data, truth);
  std::printf("baseline %.3g %%, final %.3g %%, noise %.3g %%\n", 100 * r.baseline_error, 100 * r.final_error,
              100 * r.noise);
  EXPECT_TRUE(r.effects.empty()) << r.effects.front().name << ": " << r.effects.front().evidence;
  EXPECT_EQ(r.rejected.size(), effect_names(FrontEnd::System).size());
  EXPECT_LE(r.baseline_error, kHeldOutTolerance);
  // The delivered model file reads back as a system every solver takes.
  const nlohmann::json j = model_json(r.final_model, truth);
  EXPECT_EQ(j.at("isolators").get<int>(), 4);
  EXPECT_EQ(j.at("isolator").at("model").get<std::string>(), "masing");
}

// eq. 6.5 on a linear system with a dashpot, where the resonance and the peak are known in closed
// form: k = m w_r^2 / n to the accuracy of the peak location, and eta from the peak height.
TEST(FrfFit, Eq65EstimateOnALinearSystem) {
  System s;
  s.mass_kg = 2.0;
  s.isolators = 2;
  const double k = 40000.0, zeta = 0.02;
  s.isolator = std::make_shared<MasingModel>(k, std::vector<JenkinsElement>{});
  s.viscous_Ns_per_m = 2.0 * zeta * std::sqrt(2.0 * k * s.mass_kg);
  const double f_n = std::sqrt(2.0 * k / s.mass_kg) / (2.0 * kPi);
  FrfLevel lv;
  lv.level = 1e-4;
  for (int i = 0; i < 201; ++i) {
    const double f = f_n * (0.9 + 0.2 * i / 200.0);
    const double r = f / f_n;
    // |T| of a viscously damped SDOF (eq. 3.38 with c): sqrt(1 + (2 zeta r)^2) / |1 - r^2 + 2 j zeta r|.
    lv.frequency_hz.push_back(f);
    lv.value.push_back(std::sqrt(1.0 + 4 * zeta * zeta * r * r) /
                       std::sqrt((1 - r * r) * (1 - r * r) + 4 * zeta * zeta * r * r));
  }
  const ResonanceEstimate e = estimate_resonance(lv, FrfKind::Transmissibility, s);
  constexpr double kPeakLocationTolerance = 2e-3;  // the peak of |T| lies within ~zeta^2 of f_n
  EXPECT_NEAR(e.k_storage_N_per_m, k, 2 * kPeakLocationTolerance * k);
  // eta at resonance = c w_n / k = 2 zeta; the peak formula 1/sqrt(T^2 - 1) holds to O(zeta^2).
  EXPECT_NEAR(e.loss_factor, 2 * zeta, 0.05 * 2 * zeta);
}

/// Writes `text` to a temporary file and returns its path.
std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("wri_frf_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string read_error(const std::vector<std::string>& files) {
  try {
    read_frf(files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FrfFit, BadFilesNameFileLineColumn) {
  const std::string head = "frequency_hz,level[mm],transmissibility\n";
  std::string good;
  for (int i = 0; i < 7; ++i) good += fmt_row(10.0 + i, 0.05, i == 3 ? 5.0 : 1.0 + i * 0.1);
  const std::string ok = temp_file("ok.csv", head + good);
  const FrfData d = read_frf({ok});
  ASSERT_EQ(d.levels.size(), 1u);
  EXPECT_DOUBLE_EQ(d.levels[0].level, 0.05e-3);  // mm understood

  const std::string backwards = temp_file("back.csv", head + "10,0.05,1\n12,0.05,2\n11,0.05,1\n");
  EXPECT_NE(read_error({backwards}).find(backwards + ":4:1: frequencies must increase"), std::string::npos)
      << read_error({backwards});
  const std::string negative = temp_file("neg.csv", head + "10,0.05,1\n11,0.05,-2\n");
  EXPECT_NE(read_error({negative}).find(negative + ":3:3: transmissibility must be > 0"), std::string::npos)
      << read_error({negative});
  const std::string text = temp_file("text.csv", head + "10,0.05,1\n11,abc,2\n");
  EXPECT_NE(read_error({text}).find(text + ":3:2:"), std::string::npos) << read_error({text});
  std::string rising;
  for (int i = 0; i < 7; ++i) rising += fmt_row(10.0 + i, 0.05, 1.0 + i);
  const std::string edge = temp_file("edge.csv", head + rising);
  EXPECT_NE(read_error({edge}).find(edge + ":8: level 5e-05: the largest value is at the end"), std::string::npos)
      << read_error({edge});
  const std::string few = temp_file("few.csv", head + "10,0.05,1\n11,0.05,2\n12,0.05,1\n");
  EXPECT_NE(read_error({few}).find(few + ":2: level 5e-05 has 3 points"), std::string::npos) << read_error({few});
  const std::string nocol = temp_file("nocol.csv", "frequency_hz,level,response\n10,1e-4,1\n");
  EXPECT_NE(read_error({nocol}).find(nocol + ":1:"), std::string::npos) << read_error({nocol});
  const std::string force = temp_file("force.csv", "frequency_hz,force_N,accelerance\n" + good);
  EXPECT_NE(read_error({ok, force}).find("give files of one kind"), std::string::npos) << read_error({ok, force});
  for (const auto& f : {ok, backwards, negative, text, edge, few, nocol, force}) std::filesystem::remove(f);
}

}  // namespace

namespace {
// The loss_floor effect is the structural loss of one isolator (no dashpot conversion): the model
// file carries it as isolator.structural_loss_N_per_m, FrfModel::system() and io::read_system
// give the same total n k''_0, and the dashpot stays the fitted viscous one.
TEST(FrfFit, LossFloorIsWrittenAsStructuralLoss) {
  System declared = truth_system(2.59);
  declared.viscous_Ns_per_m = 1.0;
  FrfModel m;
  m.k_inf = 5000.0;
  m.element_k = {30000.0, 20000.0};
  m.slip_displacement_m = {2e-5, 1e-4};
  m.viscous_Ns_per_m = 0.5;
  m.loss_floor_N_per_m = 150.0;
  const System s = m.system(declared);
  EXPECT_EQ(s.structural_loss_N_per_m, 4 * 150.0);
  EXPECT_EQ(s.viscous_Ns_per_m, 1.5);
  const nlohmann::json j = model_json(m, declared);
  EXPECT_EQ(j.at("isolator").at("structural_loss_N_per_m").get<double>(), 150.0);
  const System back = io::read_system(temp_file("loss_floor_model.json", j.dump(2)));
  EXPECT_EQ(back.structural_loss_N_per_m, s.structural_loss_N_per_m);
  EXPECT_EQ(back.viscous_Ns_per_m, s.viscous_Ns_per_m);
  // and every frequency-domain solver sees the same system: one point, iterative vs the FrfModel's
  const iterative::IterativeSolver a(s, Definition::FirstHarmonic), b(back, Definition::FirstHarmonic);
  const auto e = iterative::Excitation::base_displacement(2e-5);
  const auto pa = a.solve(e, 25.0), pb = b.solve(e, 25.0);
  ASSERT_EQ(pa.count, pb.count);
  ASSERT_GE(pa.count, 1);
  EXPECT_EQ(pa.solutions[0].response, pb.solutions[0].response);
  EXPECT_NEAR(pa.solutions[0].k_total.loss, 4 * a.model().at(pa.solutions[0].z_m).k.loss + s.structural_loss_N_per_m,
              1e-12 * pa.solutions[0].k_total.loss);
  // without a loss floor no key is written
  m.loss_floor_N_per_m = 0.0;
  EXPECT_FALSE(model_json(m, declared).at("isolator").contains("structural_loss_N_per_m"));
}
}  // namespace
