// `wri shock`: its files, that it gives the library's numbers, single-axis files, and what it refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"
#include "wri/core/io.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/shock.hpp"

namespace {

using wri::test::run_wri;
using wri::test::ScratchDir;
using wri::test::slurp;
using wri::test::source_path;
namespace fs = std::filesystem;

TEST(ShockCli, CanisterHalfSineWritesTheThreeFilesWithTheLibrarysNumbers) {
  ScratchDir tmp("canister");
  const fs::path out = tmp.dir / "shock";
  const std::string file = source_path("validation/cases/canister.json");
  const auto r = run_wri("shock " + file + " --pulse half-sine:20g:11ms --base-direction 0,0,1 --duration 0.08 --out " +
                         out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"time.csv", "srs.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::string time = slurp(out / "time.csv");
  EXPECT_EQ(time.rfind("time_s,base_accel_m_per_s2,cg.x_m_per_s2,cg.y_m_per_s2,cg.z_m_per_s2,", 0), 0u);
  EXPECT_NE(time.find("mount:B1.tc_m"), std::string::npos);
  EXPECT_EQ(slurp(out / "srs.csv").substr(0, 31), "frequency_hz,input_m_per_s2,cg.");
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["largest_deflections"].size(), 30u);
  EXPECT_LT(j["energy"]["balance_relative_error"].get<double>(), 1e-6);

  // The library with the command's settings (its sample interval is in the summary).
  wri::transient::TransientOptions o;
  o.duration_s = 0.08;
  o.sample_interval_s = j["sample_interval_s"].get<double>();
  const wri::BodySystem b = wri::io::read_body_system(file).system;
  const auto lib = wri::transient::simulate_shock(b, wri::transient::parse_pulse("half-sine:20g:11ms"), {0, 0, 1}, o);
  ASSERT_TRUE(lib.ok());
  EXPECT_DOUBLE_EQ(j["peak_accelerations"]["cg.z"]["peak_abs_accel_m_per_s2"].get<double>(), lib.peak[2]);
  for (const auto& a : lib.axes) EXPECT_DOUBLE_EQ(j["largest_deflections"][a.label()]["max_m"].get<double>(), a.max_m);
}

TEST(ShockCli, SingleAxisFileAndMeasuredPulse) {
  ScratchDir tmp("single");
  const fs::path csv = tmp.dir / "pulse.csv";
  std::ofstream(csv) << "time[ms],accel[g]\n0,0\n3,15\n6,0\n";
  const std::string file = source_path("validation/cases/thesis-bilinear.json");
  auto r = run_wri("shock " + file + " --pulse " + csv.string() + " --out " + (tmp.dir / "a").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(tmp.dir / "a" / "summary.json"));
  EXPECT_EQ(j["pulse"], "measured:3 samples");
  EXPECT_TRUE(j["largest_deflections"].contains("mount:isolators.tc"));
  r = run_wri("shock " + file + " --pulse half-sine:10g:5ms --base-direction 1,0,0 --out " + (tmp.dir / "b").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("single-axis"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.dir / "b"));
}

TEST(ShockCli, RefusesBadPulsesDirectionsAndFilesWritingNothing) {
  ScratchDir tmp("bad");
  const std::string file = source_path("validation/cases/canister.json");
  const std::string out = (tmp.dir / "o").string();
  struct Case {
    std::string args, names;
  } cases[] = {
      {"--pulse half-sine:50g --out " + out, "SHAPE:PEAK:DURATION"},
      {"--pulse square:50g:11ms --out " + out, "square"},
      {"--pulse half-sine:50kg:11ms --out " + out, "kg"},
      {"--pulse half-sine:50g:11ms --base-direction 0,0,0 --out " + out, "--base-direction"},
      {"--pulse half-sine:50g:11ms --base-direction 1,2 --out " + out, "--base-direction"},
      {"--pulse missing.csv --out " + out, "missing.csv"},
  };
  for (const auto& c : cases) {
    const auto r = run_wri("shock " + file + " " + c.args);
    EXPECT_EQ(r.code, 3) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  const auto r = run_wri("shock " + (tmp.dir / "nope.json").string() + " --pulse half-sine:50g:11ms --out " + out);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// The command's three files are the library's texts of the same run (transient/shock.hpp), and the
// run's default sample interval is the documented rule.
TEST(ShockRun, CommandFilesAreTheLibrarysTexts) {
  ScratchDir tmp("shock_run");
  const fs::path out = tmp.dir / "s";
  const std::string file = source_path("validation/cases/canister.json");
  const auto r = run_wri("shock " + file +
                         " --pulse haversine:10g:8ms --base-direction 1,0,1 --duration 0.06 "
                         "--outputs cg.x,cg.rz,cg.z,mount:B1.tc --srs-max 1000 --out " +
                         out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  namespace tr = wri::transient;
  const wri::BodySystem b = wri::io::read_body_system(file).system;
  const tr::Pulse pulse = tr::parse_pulse("haversine:10g:8ms");
  tr::ShockSettings s;
  s.duration_s = 0.06;
  s.srs_max_hz = 1000.0;
  for (const char* label : {"cg.x", "cg.rz", "cg.z", "mount:B1.tc"})
    s.outputs.push_back(wri::parse_body_output(label, b));
  EXPECT_DOUBLE_EQ(tr::shock_sample_interval(pulse, s),
                   std::min(1.0 / (10.0 * 1000.0), std::min(0.008 / 200.0, 0.06 / 4096.0)));
  const wri::Vec3 dir = wri::unit_direction({1.0, 0.0, 1.0}, "direction");
  const tr::ShockRun run = tr::run_shock(b, pulse, dir, s);
  ASSERT_TRUE(run.transient.ok());
  EXPECT_EQ(slurp(out / "time.csv"), tr::shock_time_csv(run));
  EXPECT_EQ(slurp(out / "srs.csv"), tr::shock_srs_csv(run));
  EXPECT_EQ(slurp(out / "summary.json"), tr::shock_summary_json(run, file, pulse, dir, s));
  // SRS columns: the input and the translational accelerations only (cg.x, cg.z).
  EXPECT_EQ(run.srs_names, (std::vector<std::string>{"input", "cg.x", "cg.z"}));
}

// The input's SRS against the half-sine's closed forms: far below 1 / duration the oscillator sees an
// impulse of velocity change dV = 2 A tau / pi (undamped maximax -> dV w); far above, it follows the
// base (maximax -> the peak A).
TEST(ShockRun, HalfSineInputSpectrumMatchesItsLimits) {
  namespace tr = wri::transient;
  const double A = 100.0, tau = 0.011;
  const tr::Pulse pulse = tr::Pulse::classical(tr::PulseShape::HalfSine, A, tau);
  const double dt = 1e-6;
  std::vector<double> a;
  for (double t = 0.0; t < 0.5; t += dt) a.push_back(pulse.acceleration(t));
  const auto srs = tr::shock_response_spectrum(a, dt, {0.5, 5000.0}, 0.0);
  const double dv = 2.0 * A * tau / 3.14159265358979323846;
  EXPECT_NEAR(srs[0].maximax / (dv * 2.0 * 3.14159265358979323846 * 0.5), 1.0, 2e-3);  // (w tau)^2 terms: 1e-3
  // Above: the base's slope jumps by A pi / tau at the start and the end of the pulse, each leaving a
  // free oscillation of acceleration amplitude (A pi / tau) / w = A / (2 f tau); the maximax lies
  // between A and A (1 + 1 / (f tau)).
  EXPECT_GE(srs[1].maximax / A, 1.0 - 1e-3);
  EXPECT_LE(srs[1].maximax / A, 1.0 + 1.0 / (5000.0 * tau));
  tr::ShockSettings bad;
  bad.srs_damping = 1.0;
  EXPECT_THROW(tr::run_shock(wri::io::read_body_system(source_path("validation/cases/canister.json")).system, pulse,
                             {0.0, 0.0, 1.0}, bad),
               std::invalid_argument);
  tr::ShockSettings coarse;
  coarse.sample_interval_s = 1e-3;  // 0.5 samples per period of 2000 Hz
  EXPECT_THROW(tr::run_shock(wri::io::read_body_system(source_path("validation/cases/canister.json")).system, pulse,
                             {0.0, 0.0, 1.0}, coarse),
               std::invalid_argument);
}

}  // namespace
