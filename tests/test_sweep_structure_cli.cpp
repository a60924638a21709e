// `wri sweep` on a flexible-structure file against the library (wri/study/sweep_structure.hpp):
// the CSV is the library's byte for byte and its numbers are the carrier solver's, any base
// direction is swept, and bad outputs, directions, harmonic-balance settings and the methods that
// do not run on a structure are refused naming the option, with no output written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "structure_fe.hpp"
#include "wri/structure/matrix_market.hpp"
#include "wri/study/sweep_structure.hpp"

namespace {

using namespace wri;
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
/// The CSV prints 10 significant digits: a number read back is the library's to 1e-9.
constexpr double kPrinted = 1e-9;

/// The grid of `--freq a:b:n:log` as wri sweep builds it (apps/cmd_sweep_common.cpp).
std::vector<double> log_grid(double a, double b, int n) {
  std::vector<double> f;
  for (int i = 0; i < n; ++i) f.push_back(a * std::pow(b / a, double(i) / double(n - 1)));
  f.front() = a, f.back() = b;
  return f;
}

/// A 6 x 5 steel frame (180 DOFs) on four bilinear isolators at its corners.
fs::path write_structure(const fs::path& dir) {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(6, 5, 0.6, 0.4, 1, 0.0, 0.1), {});
  structure::write_matrix_market((dir / "K.mtx").string(), m.K);
  structure::write_matrix_market((dir / "M.mtx").string(), m.M);
  const char* iso =
      R"("axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
        "tc": {"model": "bilinear", "k_inf": 2e4, "k": 3e4, "slip_force": 1},
        "shear": {"model": "bilinear", "k_inf": 1e4, "k": 2e4, "slip_force": 1},
        "roll": {"model": "bilinear", "k_inf": 1.5e4, "k": 1e4, "slip_force": 1}})";
  std::string mounts;
  int i = 0;
  for (int node : {0, 5, 24, 29}) {
    if (i++ > 0) mounts += ", ";
    mounts += "{\"name\": \"A" + std::to_string(i) + "\", \"dofs\": [" + std::to_string(6 * node) + ", " +
              std::to_string(6 * node + 1) + ", " + std::to_string(6 * node + 2) + "], " + iso;
  }
  const fs::path file = dir / "frame.json";
  std::ofstream(file) << R"({"name": "frame", "structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": 400,)"
                      << R"( "loss_factor": 0.02}, "mounts": [)" << mounts
                      << R"(], "outputs": {"mid_z": 92, "edge_z": 20}, "viscous_Ns_per_m": 4})";
  return file;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t s = 0;
  for (std::size_t e; (e = line.find(',', s)) != std::string::npos; s = e + 1) out.push_back(line.substr(s, e - s));
  out.push_back(line.substr(s));
  return out;
}

TEST(SweepStructureCli, TheCsvIsTheLibrarysAndItsNumbersTheCarrierSolvers) {
  test::ScratchDir dir("csv");
  const fs::path file = write_structure(dir.dir);
  const fs::path out = dir.dir / "frame.csv";
  const test::CliRun r = test::run_wri("sweep " + file.string() +
                                       " --base-amplitude 1e-4,3e-4 --freq 5:200:30:log --base-direction 0.3,0.2,0.9 "
                                       "--output dof:mid_z --output mount:A1.tc --quiet --out " +
                                       out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const structure::StructureSystemFile sf = structure::read_structure_system(file.string());
  const study::StructureCarrier carrier = study::reduced_carrier(sf.system, structure::reduce(sf.system));
  study::StructureSweepSettings s;
  s.base_direction = {0.3, 0.2, 0.9};
  s.outputs = {"dof:mid_z", "mount:A1.tc"};
  study::RowCollector rows;
  const std::vector<double> grid = log_grid(5.0, 200.0, 30);
  const study::SweepResult res =
      study::sweep_structure(sf.system, carrier, {ExcitationKind::BaseDisplacement, {1e-4, 3e-4}}, grid, s, rows);
  EXPECT_EQ(res.converged * 2, rows.rows.size());  // every row converged here
  const std::string lib = study::to_csv(rows.rows);
  const std::string csv = test::slurp(out);
  EXPECT_EQ(csv, lib);
  EXPECT_EQ(lib.substr(0, lib.find('\n')),
            "solver,excitation,level,output,frequency_hz,branch,z_amplitude_m,transmissibility,phase_deg,"
            "storage_N_per_m,loss_factor,converged,iterations,stable,status");

  // The numbers of the CSV are the carrier solver's: |T . X| / Y at mid_z and |d| of A1.tc.
  const iterative::CarrierSolver solver(carrier.system, Definition::FirstHarmonic);
  structure::StructureExcitation e;
  e.base_amplitude = 3e-4;
  e.base_direction = s.base_direction;
  const iterative::CarrierSweep sw =
      iterative::sweep_carrier(solver, study::carrier_excitation(sf.system, carrier, e), grid);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  std::size_t checked = 0;
  while (std::getline(lines, line)) {
    const std::vector<std::string> c = split(line);
    if (std::stod(c[2]) != 3e-4 || c[5] != "0") continue;
    const double f = std::stod(c[4]);
    const std::size_t i =
        static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), f * (1 - 1e-9)) - grid.begin());
    ASSERT_LT(i, grid.size());
    const iterative::CarrierSolution* sol = nullptr;
    for (const iterative::CarrierSolution& x : sw.points[i].solutions)
      if (x.branch == 0) sol = &x;
    ASSERT_NE(sol, nullptr) << f;
    double expected = 0.0;
    if (c[3] == "dof:mid_z") {
      std::complex<double> v = 0.0;
      const std::size_t o = study::parse_structure_output("dof:mid_z", sf.system).index;
      for (std::size_t k = 0; k < sol->motion.size(); ++k) v += carrier.output_rows[o][k] * sol->motion[k];
      expected = std::abs(v) / 3e-4;
    } else {
      ASSERT_EQ(c[3], "mount:A1.tc");
      expected = sol->axis_amplitude_m[0] / 3e-4;
      EXPECT_NEAR(std::stod(c[9]), sol->axis_stiffness[0].storage, kPrinted * sol->axis_stiffness[0].storage);
    }
    EXPECT_NEAR(std::stod(c[7]), expected, kPrinted * expected) << line;
    ++checked;
  }
  EXPECT_EQ(checked, 2 * grid.size());
  (void)kPi;
}

TEST(SweepStructureCli, TheShippedExampleIsThisFrame) {
  // docs/structure.md's example runs apps/examples/structure-frame/frame.json: the same matrices
  test::ScratchDir dir("example");
  const fs::path file = write_structure(dir.dir);
  const structure::StructureSystemFile made = structure::read_structure_system(file.string());
  const structure::StructureSystemFile shipped =
      structure::read_structure_system(test::source_path("apps/examples/structure-frame/frame.json"));
  EXPECT_EQ(shipped.system.stiffness.value, made.system.stiffness.value);
  EXPECT_EQ(shipped.system.stiffness.row, made.system.stiffness.row);
  EXPECT_EQ(shipped.system.mass.value, made.system.mass.value);
  ASSERT_EQ(shipped.system.mounts.size(), made.system.mounts.size());
  for (std::size_t m = 0; m < made.system.mounts.size(); ++m)
    EXPECT_EQ(shipped.system.mounts[m].dofs, made.system.mounts[m].dofs);
}

TEST(SweepStructureCli, BadOutputsDirectionsAndMethodsAreRefusedWithNoOutput) {
  test::ScratchDir dir("bad");
  const fs::path file = write_structure(dir.dir);
  const fs::path out = dir.dir / "x.csv";
  const std::string base =
      "sweep " + file.string() + " --base-amplitude 1e-4 --freq 5:100:8:log --quiet --out " + out.string();
  struct Case {
    std::string args, names;
    int code;
  } cases[] = {
      {" --output dof:nowhere", "no output named 'nowhere' (its outputs: ", 3},
      {" --output mount:A9.tc", "no mount named 'A9'", 3},
      {" --output cg.z", "--output", 3},
      {" --base-direction 0,0,0", "--base-direction", 3},
      {" --base-direction 1,0", "--base-direction", 3},
      {" --base-direction a,b,c", "--base-direction", 3},
      {" --solver hbm --odd-only", "--odd-only", 2},
      {" --solver hbm --definition secant", "--definition", 2},
      {" --solver hbm --harmonics 0", "harmonics", 2},
      {" --solver hbm --samples 6", "samples", 2},
      {" --solver ruzicka", "Ruzicka's closed form is for one mass on one isolator axis", 2},
      {" --solver all", "--solver", 2},
      {" --method fixed-point", "--method", 2},
      {" --threads 2", "--threads", 2},
  };
  for (const Case& c : cases) {
    const test::CliRun r = test::run_wri(base + c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  const test::CliRun force =
      test::run_wri("sweep " + file.string() + " --force 1 --freq 5:100:8 --out " + out.string());
  EXPECT_EQ(force.code, 2) << force.err;
  EXPECT_NE(force.err.find("--force"), std::string::npos) << force.err;
  EXPECT_FALSE(fs::exists(out));
  // Any base direction is swept (the structure moves in 3D): in the plane, a mount's shear axis
  // takes the motion.
  const test::CliRun x = test::run_wri(base + " --base-direction 1,0,0 --output mount:A1.shear --output dof:mid_z");
  ASSERT_EQ(x.code, 0) << x.err;
  const std::string csv = test::slurp(out);
  EXPECT_NE(csv.find("mount:A1.shear"), std::string::npos);
  EXPECT_EQ(csv.find("false"), std::string::npos) << csv;  // every row converged
}

}  // namespace
