// wri calibrate on a real rig record (tests/data/brfd-excerpt, CC BY-SA 4.0, its README): a
// friction damper with free play, the amplitude ramped up and down at the ends, ringing after
// reversal. Handled and reported, never a crash; the verdict honest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace wri;

/// The record's free play, as the loops show it without a model (docs/calibration.md "Real rig
/// data": 1.87 mm on the full-rate record of this test, 1.80 mm on this excerpt).
constexpr double kPlateauLow = 1.0e-3, kPlateauHigh = 3.0e-3;

TEST(CalibrationRig, FrictionDamperRecordIsAnalysedAndReportedHonestly) {
  const std::string data = test::source_path("tests/data/brfd-excerpt/1Hz80lbtension-every2nd.csv");
  const fs::path out = fs::temp_directory_path() / fmt::format("wri_rig_{}", ::getpid());
  fs::remove_all(out);
  const auto run = test::run_wri(fmt::format("calibrate --data {} --out {} --no-plots", data, out.string()));
  ASSERT_EQ(run.code, 0) << run.err;
  std::ifstream sj(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
  const auto& t = j["conditioning"]["tests"].at(0);
  // The ramp: one partial cycle at the start and two at the end, left out and not read as drift.
  EXPECT_EQ(t["partial_cycles_dropped"][0], 1) << t.dump();
  EXPECT_EQ(t["partial_cycles_dropped"][1], 2) << t.dump();
  EXPECT_EQ(t["trend"], "stable") << t.dump();
  // The free play is measured on the loop itself.
  EXPECT_GT(t["plateau_width_m"].get<double>(), kPlateauLow) << t.dump();
  EXPECT_LT(t["plateau_width_m"].get<double>(), kPlateauHigh) << t.dump();
  // The noise is measured (not the misfit), and the Masing family does not reach it on this loop:
  // the verdict says so and names where.
  ASSERT_TRUE(j["noise"].is_number()) << j.dump();
  EXPECT_LT(j["noise"].get<double>(), j["final_error"].get<double>());
  EXPECT_EQ(j["explained"], false);
  EXPECT_NE(j["largest_misfit"].get<std::string>().find("1Hz80lbtension-every2nd.csv:"), std::string::npos);
  EXPECT_NE(run.out.find("not explained"), std::string::npos) << run.out;
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
