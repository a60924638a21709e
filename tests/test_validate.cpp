// wri validate: the harness's building blocks on cases with a known answer, and the
// command end to end in --quick mode.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "wri/core/masing.hpp"
#include "wri/validation/accuracy.hpp"
#include "wri/validation/report.hpp"

namespace fs = std::filesystem;
using namespace wri::validation;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kClosedFormTol = 1e-12;  // closed forms evaluated two ways
constexpr double kSolverTol = 1e-9;       // converged solvers against a closed form
constexpr double kShootingTol = 1e-6;     // shooting (periodicity 1e-8) against a closed form

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A bilinear isolator whose slider never slips at the levels used: a linear system with
// stiffness n (k_inf + k_1) and viscous damping c, whose |T| is known in closed form.
wri::System locked_system() {
  wri::System s;
  s.name = "locked";
  s.mass_kg = 1.5;
  s.isolators = 2;
  s.viscous_Ns_per_m = 12.0;
  s.isolator = std::make_shared<wri::MasingModel>(8000.0, std::vector<wri::JenkinsElement>{{32000.0, 1e6}});
  return s;
}

MethodCurve closed_form(const wri::System& s, const std::vector<double>& f) {
  MethodCurve c;
  c.method = "closed form";
  c.frequency_hz = f;
  for (double fi : f) {
    const double w = 2 * kPi * fi;
    const std::complex<double> k(2 * 40000.0, s.viscous_Ns_per_m * w);
    c.value.push_back(std::abs(k / (k - s.mass_kg * w * w)));
    c.valid.push_back(true);
  }
  return c;
}

}  // namespace

TEST(ValidationBlocks, EveryMethodMatchesTheClosedFormOfALockedBilinearSystem) {
  const wri::System s = locked_system();
  const auto f = geometric_grid(5, 200, 17);
  const Excitation e = Excitation::base_displacement(1e-4);
  const MethodCurve exact = closed_form(s, f);
  wri::hbm::Options h3;
  h3.harmonics = 3;
  EXPECT_LT(worst_relative_error(compare_methods(iterative_curve(s, wri::Definition::FirstHarmonic, e, f), exact)),
            kClosedFormTol);
  EXPECT_LT(worst_relative_error(compare_methods(hbm_curve(s, h3, e, f), exact)), kSolverTol);
  const std::vector<double> few = {10.0, 26.0, 60.0};
  EXPECT_LT(worst_relative_error(compare_methods(shooting_curve(s, {}, e, few), closed_form(s, few))), kShootingTol);
}

// The peak frequency of a comparison lies between grid points: two damped linear resonances at
// 20.5 and 21.0 Hz sampled every 0.5 Hz (so both peaks fall on or between samples) differ by
// 21.0 / 20.5 - 1 = 2.44 %, not by a whole number of grid steps (or +0.00 % on a coarse grid).
TEST(ValidationBlocks, ComparisonPeakFrequencyIsNotQuantisedToTheGrid) {
  std::vector<double> f;
  for (double x = 18.0; x <= 24.0 + 1e-9; x += 0.5) f.push_back(x);
  const auto sdof = [](double fn, double x) {
    constexpr double kZeta = 0.05;
    const double r = x / fn;
    return 1.0 / std::hypot(1 - r * r, 2 * kZeta * r);
  };
  std::vector<double> a, b;
  for (double x : f) a.push_back(sdof(21.0, x)), b.push_back(sdof(20.5, x));
  const wri::validation::CurveComparison c =
      wri::validation::compare_curves(f, a, b, std::vector<bool>(f.size(), true));
  constexpr double kParabolaOnTwoPercentSteps = 2e-3;  // vertex of a 3-point parabola on a 2.4 % grid
  EXPECT_NEAR(c.peak_frequency_rel, 21.0 / 20.5 - 1, kParabolaOnTwoPercentSteps);
  EXPECT_NEAR(c.peak_value_rel, 0.0, 2e-2);  // the same peak height, up to the parabola's error
}

TEST(ValidationBlocks, ComparisonOfAScaledCurveReportsTheScale) {
  const wri::System s = locked_system();
  const auto f = geometric_grid(5, 200, 101);
  const MethodCurve exact = closed_form(s, f);
  MethodCurve scaled = exact;
  scaled.method = "scaled";
  for (double& v : scaled.value) v *= 1.01;
  scaled.valid[3] = false;  // an unconverged point is skipped, not counted
  const CurveComparison c = compare_methods(scaled, exact);
  EXPECT_NEAR(c.max_rel_band, 0.01, kClosedFormTol);
  EXPECT_NEAR(c.rms_rel_outside, 0.01, kClosedFormTol);
  EXPECT_NEAR(c.peak_value_rel, 0.01, kClosedFormTol);
  EXPECT_NEAR(c.peak_frequency_rel, 0.0, kClosedFormTol);  // the same vertex: a scale moves no peak
  EXPECT_EQ(c.points_band + c.points_outside, 100);
  EXPECT_GT(c.points_band, 0);
  // Resonance band: reference |T| > 0.7 of the peak (docs/design.md §Measuring accuracy).
  const double peak = *std::max_element(exact.value.begin(), exact.value.end());
  int band = 0;
  for (std::size_t i = 0; i < f.size(); ++i) band += i != 3 && exact.value[i] > 0.7 * peak;
  EXPECT_EQ(c.points_band, band);
  MethodCurve other = exact;
  other.frequency_hz[0] *= 1.1;
  EXPECT_THROW(compare_methods(other, exact), std::invalid_argument);
}

TEST(ValidationBlocks, ParabolicPeakIsExactForAParabola) {
  const auto x = linear_grid(0, 10, 11);
  std::vector<double> y;
  for (double xi : x) y.push_back(3.0 - 0.5 * (xi - 4.3) * (xi - 4.3));
  const PeakEstimate p = parabolic_peak(x, y, std::vector<bool>(x.size(), true));
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.x, 4.3, kClosedFormTol);
  EXPECT_NEAR(p.value, 3.0, kClosedFormTol);
  EXPECT_FALSE(parabolic_peak(x, y, std::vector<bool>(x.size(), false)).found);
}

TEST(ValidationBlocks, GatedChecksDecideTheVerdict) {
  ValidationReport r;
  r.checks.push_back(make_check("a", 1e-9, 1e-8, true, "passes"));
  r.checks.push_back(make_check("b", 0.3, 0.05, false, "a finding, not gated"));
  EXPECT_TRUE(r.failed_gated().empty());
  r.checks.push_back(make_check("c", std::nan(""), 1.0, true, "not computed: fails"));
  ASSERT_EQ(r.failed_gated().size(), 1u);
  EXPECT_EQ(r.failed_gated().front(), "c");
}

// `wri validate --quick` end to end (~16 s Release on a loaded 2-core machine): every section of
// the issue, every linked SVG drawn, summary.json in the issue's schema, every gated check passing
// with the issue's thresholds.
TEST(ValidateCommand, QuickReportIsCompleteAndEveryGateHolds) {
  const fs::path dir = fs::temp_directory_path() / ("wri_validate_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = wri::test::run_wri("validate --quick --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  // Progress per section on stderr.
  EXPECT_NE(r.err.find("Ruzicka error map"), std::string::npos) << r.err;
  const std::string md = slurp(dir / "report.md");
  for (const char* heading :
       {"## Settings", "## Analytic oracles", "## Fig. 3.14", "## Fig. 3.15", "## Cross-check matrix",
        "## Where Ruzicka's approximation holds", "## k(Z) and eta(Z)",
        "## typeB-masing23: resonance frequency versus level", "## What the first-harmonic methods miss",
        "## Secant (test-machine) k and eta", "## Rigid body: the canister on ten isolators", "## All checks"})
    EXPECT_NE(md.find(heading), std::string::npos) << heading;
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+\.svg)\))");
  std::set<std::string> figures;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it)
    figures.insert((*it)[1].str());
  EXPECT_GE(figures.size(), 10u);
  for (const std::string f :
       {"fig3_14_family.svg", "fig3_15_methods.svg", "ruzicka_error_map.svg", "canister-sweep.svg"}) {
    EXPECT_TRUE(figures.count(f)) << f;
  }
  for (const std::string& f : figures) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    const std::string svg = slurp(dir / f);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f << ": truncated";
  }
  // Each section opens with its sentences before any figure or table.
  for (std::size_t at = md.find("\n## "); at != std::string::npos; at = md.find("\n## ", at + 1)) {
    const std::size_t para = md.find("\n\n", at + 1);
    ASSERT_NE(para, std::string::npos);
    const char first = md[para + 2];
    EXPECT_TRUE(std::isalpha(static_cast<unsigned char>(first)) || first == '*')
        << md.substr(at + 1, md.find('\n', at + 1) - at - 1) << ": does not open with a sentence";
  }
  // The heat map is drawn as one: labelled axes and a colour box.
  const std::string map = slurp(dir / "ruzicka_error_map.svg");
  EXPECT_NE(map.find("Psi"), std::string::npos);
  EXPECT_NE(map.find("peak error"), std::string::npos);
  // summary.json: every gated check passes, with the thresholds the issue specifies.
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
  // The peak-acceleration table's HBM |T1| peaks are the refined ones of the HBM = shooting checks
  // (not a parabola through the coarse grid, which read 1.44912 against 1.4243).
  for (const std::string name : {"thesis-bilinear", "typeB-masing23"}) {
    double gate_peak = std::nan("");
    for (const auto& c : j["checks"]) {
      const std::string n = c["name"], d = c.value("description", std::string());
      const std::size_t at = d.find("HBM H = 15 (");
      if (n.find("hbm_vs_shooting_peak." + name) != std::string::npos && at != std::string::npos)
        gate_peak = std::strtod(d.c_str() + at + 12, nullptr);
    }
    const std::smatch row = [&] {
      std::smatch m;
      std::regex_search(md, m, std::regex("\\| " + name + " \\| Y = [^|]+\\| [^|]+\\| ([0-9.]+) \\|"));
      return m;
    }();
    ASSERT_FALSE(row.empty()) << name;
    EXPECT_NEAR(std::stod(row[1].str()) / gate_peak, 1.0, 1e-5) << name << ": table " << row[1] << " vs " << gate_peak;
  }
  // The cross-check matrix's peak frequency is not quantised to the grid: Ruzicka's 21.0 Hz peak
  // against the iterative 20.5 Hz reads about +2.4 %, not +0.00 %.
  {
    std::smatch m;
    const std::regex ruzicka_row(R"(\| Ruzicka vs iterative \|(?:[^|]*\|){6} ([-+0-9.]+) %[^|]*\|)");
    ASSERT_TRUE(std::regex_search(md, m, ruzicka_row));
    EXPECT_NEAR(std::stod(m[1].str()), 2.4, 0.3) << m[0];
  }
  // typeB resonance versus level: an unbounded level has no resonance frequency in the table.
  for (std::size_t at = md.find("(lower bound)"); at != std::string::npos; at = md.find("(lower bound)", at + 1)) {
    const std::size_t line = md.rfind('\n', at) + 1;
    const std::string text = md.substr(line, md.find('\n', at) - line);
    if (text.rfind("| ", 0) == 0 && text.find(">=") != std::string::npos) {
      EXPECT_NE(text.find("unbounded (no resonance frequency)"), std::string::npos) << text;
    }
  }
  ASSERT_TRUE(j.contains("checks"));
  std::set<std::string> names;
  for (const auto& c : j["checks"]) {
    ASSERT_TRUE(c.contains("name") && c.contains("value") && c.contains("threshold") && c.contains("pass") &&
                c.contains("gated"))
        << c.dump();
    EXPECT_TRUE(c["name"].is_string() && c["pass"].is_boolean() && c["gated"].is_boolean()) << c.dump();
    EXPECT_TRUE(c["threshold"].is_number()) << c.dump();
    EXPECT_TRUE(c["value"].is_number() || c["value"].is_null()) << c.dump();  // null: not computed
    const std::string name = c["name"];
    names.insert(name);
    if (c["gated"].get<bool>()) {
      EXPECT_TRUE(c["pass"].get<bool>()) << name << ": " << c.dump();
    }
    if (name.rfind("gate.iterative_vs_hbm_h1.", 0) == 0) {
      EXPECT_EQ(c["threshold"].get<double>(), 1e-8) << name;
    }
    if (name.rfind("gate.hbm_vs_shooting_peak.", 0) == 0) {
      EXPECT_EQ(c["threshold"].get<double>(), 2e-3) << name;
    }
    if (name.rfind("gate.ruzicka_", 0) == 0) {
      EXPECT_EQ(c["threshold"].get<double>(), 1e-12) << name;
    }
    if (name == "gate.canister.hbm_vs_time_domain") {
      EXPECT_EQ(c["threshold"].get<double>(), 2e-3) << name;
    }
    if (name.rfind("report.", 0) == 0) {
      EXPECT_FALSE(c["gated"].get<bool>()) << name;
    }
  }
  for (const char* required :
       {"gate.iterative_vs_hbm_h1.thesis-bilinear", "gate.iterative_vs_hbm_h1.typeB-masing23",
        "gate.hbm_vs_shooting_peak.thesis-bilinear", "gate.hbm_vs_shooting_peak.bouc-wen-benchmark",
        "gate.ruzicka_locked_formula.thesis-bilinear", "gate.ruzicka_slipping_formula.thesis-bilinear",
        "gate.typeB.resonance_falls_with_level", "report.iterative_vs_hbm_h1.bouc-wen-benchmark",
        "oracle.jenkins.a=0.45", "oracle.caughey.A=2", "oracle.caughey.A=4", "report.ruzicka_map.worst_peak_error",
        "gate.canister.modes_eigen_residual", "gate.canister.modes_mass_fraction_sum",
        "gate.canister.iterative_vs_hbm_h1", "gate.canister.hbm_vs_time_domain", "gate.canister.shock_energy_balance",
        "gate.canister.srs_half_sine_closed_form"})
    EXPECT_TRUE(names.count(required)) << required;

  // Nothing is left beside the report (the staging folder was renamed into place).
  for (const auto& entry : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find("." + dir.filename().string() + ".staging"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ValidateCommand, AnOutFolderThatIsAFileIsRefusedAndLeftAlone) {
  const fs::path file = fs::temp_directory_path() / ("wri_validate_file_" + std::to_string(::getpid()));
  std::ofstream(file) << "not a folder\n";
  const auto r = wri::test::run_wri("validate --quick --out " + file.string());
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), "not a folder\n");
  fs::remove(file);
}
