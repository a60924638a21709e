// `wri shock` on a flexible-structure file: its files are the library's texts
// (wri::study::structure_shock) byte for byte, the full model runs with --model full, and a loss
// factor, a bad model or output is refused naming it, with no output written; `wri random`
// refuses a structure file naming what it runs on.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_support.hpp"
#include "structure_frame_file.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/shock_structure.hpp"

namespace {

using namespace wri;
namespace fs = std::filesystem;

TEST(ShockStructureCli, TheFilesAreTheLibrarysTexts) {
  test::ScratchDir dir("files");
  const fs::path file = test::write_frame(dir.dir, 0.0);
  const fs::path out = dir.dir / "shock";
  const auto r = test::run_wri("shock " + file.string() + " --pulse half-sine:20g:11ms --duration 0.04 --out " +
                               out.string() + " --outputs dof:mid_z,mount:A1.tc");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("dof:mid_z"), std::string::npos) << r.out;
  const structure::StructureSystem s = structure::read_structure_system(file.string()).system;
  const study::StructureCarrier c = study::reduced_carrier(s, structure::reduce(s));
  transient::ShockSettings settings;
  settings.duration_s = 0.04;
  const transient::Pulse pulse = transient::parse_pulse("half-sine:20g:11ms");
  const transient::CarrierShockRun run =
      study::structure_shock(s, c, pulse, {0, 0, 1}, {"dof:mid_z", "mount:A1.tc"}, settings);
  ASSERT_TRUE(run.transient.ok());
  EXPECT_EQ(test::slurp(out / "time.csv"), transient::shock_time_csv(run));
  EXPECT_EQ(test::slurp(out / "srs.csv"), transient::shock_srs_csv(run));
  EXPECT_EQ(test::slurp(out / "summary.json"),
            transient::shock_summary_json(run, file.string(), pulse, {0, 0, 1}, settings));
  EXPECT_EQ(transient::shock_time_csv(run).rfind("time_s,base_accel_m_per_s2,dof:mid_z_m_per_s2,mount:A1.tc_m\n", 0),
            0u);
  EXPECT_EQ(transient::shock_srs_csv(run).rfind("frequency_hz,input_m_per_s2,dof:mid_z_m_per_s2\n", 0), 0u);
  EXPECT_LT(run.transient.energy.relative_error, 1e-6);
}

TEST(ShockStructureCli, TheFullModelRunsAndDefaultOutputsAreEveryDofAndAxis) {
  test::ScratchDir dir("full");
  const fs::path file = test::write_frame(dir.dir, 0.0);
  const fs::path out = dir.dir / "shock";
  const auto r = test::run_wri("shock " + file.string() +
                               " --pulse half-sine:20g:11ms --duration 0.02 --model full --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string time = test::slurp(out / "time.csv");
  EXPECT_EQ(time.rfind("time_s,base_accel_m_per_s2,dof:edge_z_m_per_s2,dof:mid_z_m_per_s2,mount:A1.tc_m,"
                       "mount:A1.shear_m,mount:A1.roll_m,mount:A2.tc_m",
                       0),
            0u);
}

TEST(ShockStructureCli, RefusalsNameTheReasonAndWriteNothing) {
  test::ScratchDir dir("bad");
  const fs::path lossy = test::write_frame(dir.dir, 0.02);
  const fs::path out = dir.dir / "shock";
  struct Case {
    std::string args, expect;
  };
  const std::string f = lossy.string();
  for (const Case& c : {
           Case{f + " --pulse half-sine:20g:11ms", "loss factor 0.02"},
           Case{f + " --pulse half-sine:20g:11ms --model modal", "--model modal: expected reduced or full"},
       }) {
    const auto r = test::run_wri("shock " + c.args + " --out " + out.string());
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  test::ScratchDir d2("bad2");
  const fs::path file = test::write_frame(d2.dir, 0.0);
  auto r =
      test::run_wri("shock " + file.string() + " --pulse half-sine:20g:11ms --outputs dof:nope --out " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("output 'dof:nope'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = test::run_wri("shock " + test::source_path("validation/cases/canister.json") +
                    " --pulse half-sine:20g:11ms --model full --out " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("applies to a flexible structure only"), std::string::npos) << r.err;
  r = test::run_wri("random " + file.string() + " --psd 10:1e-3,100:1e-3 --out " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("a flexible-structure system file; wri random runs on a single-axis system or a rigid body"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
