// `wri sweep --solver ruzicka`: the rows are the library's closed form, unbounded points carry no
// numbers, and systems or excitations outside Ruzicka's form are refused with a reason.
#include <gtest/gtest.h>

#include "cli_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "wri/core/io.hpp"
#include "wri/ruzicka/solver.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kPrinted = 1e-8;  // the CSV prints 10 significant digits

using wri::test::CliRun;

std::string source(const std::string& rel) { return wri::test::source_path(rel); }

CliRun sweep(const std::string& args) { return wri::test::run_wri("sweep " + args); }

std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

// Every row equals wri::ruzicka::Solver at that frequency; columns as documented.
TEST(SweepRuzicka, RowsAreTheClosedForm) {
  const std::string sys = source("validation/cases/thesis-bilinear.json");
  const CliRun r = sweep(sys + " --solver ruzicka --base-amplitude 0.075e-3 --freq 5:80:40:log");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = rows_of(r.out);
  ASSERT_EQ(rows.size(), 40u);
  const wri::ruzicka::Solver solver(wri::io::read_system(sys));
  int slipping = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 14u);
    EXPECT_EQ(row[0], "ruzicka");
    const double f = std::stod(row[3]);
    const auto ref = solver.solve(wri::Excitation::base_displacement(0.075e-3), f);
    EXPECT_NEAR(std::stod(row[6]), ref.transmissibility, kPrinted * ref.transmissibility) << "at " << f << " Hz";
    EXPECT_NEAR(std::stod(row[5]), ref.relative_amplitude_m, kPrinted * ref.relative_amplitude_m);
    EXPECT_NEAR(std::stod(row[8]), ref.storage_N_per_m, kPrinted * ref.storage_N_per_m);
    EXPECT_EQ(row[10], "true");
    EXPECT_EQ(row[11], "0");
    EXPECT_EQ(row[13], std::string(wri::ruzicka::to_string(ref.regime)));
    slipping += ref.regime == wri::ruzicka::Regime::Slipping;
  }
  EXPECT_GT(slipping, 0);
}

// At 0.2 mm (Psi = 0.75, r < 1) the resonance is unbounded: the summary says so and the peak
// grows without limit as the grid approaches f0 (exactly at beta = 1 the library returns the
// Unbounded regime with no numbers; a grid point lands there only by accident of rounding).
TEST(SweepRuzicka, UnboundedResonanceIsReported) {
  const std::string sys = source("validation/cases/thesis-bilinear.json");
  const wri::ruzicka::Solver solver(wri::io::read_system(sys));
  const double f0 = solver.natural_frequency_hz();
  char grid[128];
  std::snprintf(grid, sizeof grid, "%.17g:%.17g:3", f0 * (1.0 - 1e-6), f0 * (1.0 + 1e-6));
  const CliRun r = sweep(sys + " --solver ruzicka --base-amplitude 0.2e-3 --freq " + grid + " --summary");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = rows_of(r.out);
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& row : rows) {
    if (row[13] == "unbounded") {
      EXPECT_EQ(row[6], "");  // never inf or nan
      EXPECT_EQ(row[10], "false");
    } else {
      EXPECT_GT(std::stod(row[6]), 1e4) << "within 1e-6 of f0 the response must be huge";
    }
  }
  EXPECT_NE(r.err.find("unbounded resonance"), std::string::npos) << r.err;
  const auto at_f0 = solver.solve(wri::Excitation::base_displacement(0.2e-3), f0);
  if (at_f0.regime == wri::ruzicka::Regime::Unbounded) {
    EXPECT_TRUE(std::isnan(at_f0.transmissibility));
  }
}

// Constant base acceleration: Y = A / w^2 at each frequency.
TEST(SweepRuzicka, BaseAccelerationUsesDisplacementAOverOmegaSquared) {
  const std::string sys = source("validation/cases/thesis-bilinear.json");
  const CliRun r = sweep(sys + " --solver ruzicka --base-accel 0.5g --freq 10:60:6");
  ASSERT_EQ(r.code, 0) << r.err;
  const wri::ruzicka::Solver solver(wri::io::read_system(sys));
  for (const auto& row : rows_of(r.out)) {
    const double f = std::stod(row[3]), w = 2.0 * M_PI * f;
    const auto ref = solver.solve(wri::Excitation::base_displacement(0.5 * 9.80665 / (w * w)), f);
    EXPECT_NEAR(std::stod(row[6]), ref.transmissibility, kPrinted * ref.transmissibility);
  }
}

// Outside the form: a 23-element isolator (exit 3, with the reason) and force excitation (exit 2).
TEST(SweepRuzicka, RefusesWhatTheFormDoesNotCover) {
  const fs::path out = fs::temp_directory_path() / ("wri_sweep_ruzicka_" + std::to_string(::getpid()) + ".csv");
  const CliRun masing = sweep(source("validation/cases/typeB-masing23.json") +
                              " --solver ruzicka --base-amplitude 1e-4 --freq 5:60:10 --out " + out.string());
  EXPECT_EQ(masing.code, 3);
  EXPECT_NE(masing.err.find("bilinear model only"), std::string::npos) << masing.err;
  EXPECT_FALSE(fs::exists(out));
  const CliRun force = sweep(source("validation/cases/thesis-bilinear.json") +
                             " --solver ruzicka --force 1 --freq 5:60:10 --out " + out.string());
  EXPECT_EQ(force.code, 2);
  EXPECT_NE(force.err.find("base-excitation"), std::string::npos) << force.err;
  EXPECT_FALSE(fs::exists(out));
}
