// Harmonic balance on a flexible structure (wri/hbm/carrier.hpp on the carrier of
// wri/study/sweep_structure.hpp): with one harmonic it is the iterative method on the same reduced
// carrier (first-harmonic describing function against AFT), with three harmonics the Craig-Bampton
// model's periodic steady state is the full dense model's below half the cutoff, and
// `wri sweep STRUCTURE --solver hbm` writes the library's CSV byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "cli_support.hpp"
#include "structure_fe.hpp"
#include "wri/core/masing.hpp"
#include "wri/hbm/carrier.hpp"
#include "wri/iterative/carrier.hpp"
#include "wri/structure/matrix_market.hpp"
#include "wri/study/sweep_structure.hpp"

namespace {

using namespace wri;
using cd = std::complex<double>;
namespace fs = std::filesystem;

/// H = 1 against the iterative method: AFT with N = 1024 samples of the Jenkins elements against
/// their closed-form describing function (the rigid body's kAftTol, test_cross_hbm_body_iterative).
constexpr double kAftTol = 2e-5;
/// Reduced against full at H = 3, every harmonic h with h f below half the cutoff: the reduction's
/// own error on this frame (the iterative method's 8.8e-4, test_cross_structure_iterative) carried
/// through the balance.
constexpr double kReducedTol = 1e-3;
/// A harmonic above half the cutoff (the third at f = 200 Hz is 600 Hz, above the 400 Hz cutoff:
/// the kept modes do not carry it): measured 2.8e-3 of the largest coefficient; a bound, not a claim.
constexpr double kAboveCutoffTol = 1e-2;

IsolatorModelPtr bilinear(double k_inf, double k, double slip) {
  return std::make_shared<MasingModel>(k_inf, std::vector<JenkinsElement>{{k, slip}});
}

/// The 6 x 5 steel frame (180 DOFs) of test_cross_structure_iterative on four bilinear mounts.
structure::StructureSystem frame(double cutoff_hz) {
  const int nx = 6, ny = 5;
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(nx, ny, 0.6, 0.4, 1, 0.0, 0.1), {});
  structure::StructureSystem s;
  s.stiffness = m.K;
  s.mass = m.M;
  s.cutoff_hz = cutoff_hz;
  s.loss_factor = 0.02;
  int i = 0;
  for (int node : {0, nx - 1, nx * (ny - 1), nx * ny - 1}) {
    structure::StructureMount mt;
    mt.name = "A" + std::to_string(++i);
    const auto d = static_cast<std::size_t>(6 * node);
    mt.dofs = {d, d + 1, d + 2};
    mt.axes = {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
    mt.models = {bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 1.0), bilinear(1.5e4, 1e4, 1.0)};
    mt.viscous_Ns_per_m = {2.0, 1.0, 1.0};
    mt.structural_loss_N_per_m = {300.0, 0.0, 100.0};
    s.mounts.push_back(mt);
  }
  const int mid = (ny / 2) * nx + nx / 2;
  s.outputs = {{"mid_z", static_cast<std::size_t>(6 * mid + 2)},
               {"mid_x", static_cast<std::size_t>(6 * mid)},
               {"edge_z", static_cast<std::size_t>(6 * (nx / 2) + 2)}};
  return s;
}

TEST(CrossStructureHbm, OneHarmonicIsTheIterativeMethod) {
  const structure::StructureSystem s = frame(400.0);
  const study::StructureCarrier carrier = study::reduced_carrier(s, structure::reduce(s));
  const iterative::CarrierSolver it(carrier.system, Definition::FirstHarmonic);
  hbm::Options ho;
  ho.harmonics = 1;
  hbm::CarrierHarmonicBalance hb(carrier.system, ho);
  double worst = 0.0;
  for (const BaseInput input : {BaseInput::Displacement, BaseInput::Acceleration}) {
    structure::StructureExcitation e;
    e.base_input = input;
    e.base_amplitude = input == BaseInput::Displacement ? 1e-4 : 3.0;
    e.base_direction = {0.3, 0.2, 0.9};
    const CarrierExcitation x = study::carrier_excitation(s, carrier, e);
    std::vector<double> grid;
    for (double f = 5.0; f < 200.0; f *= 1.25) grid.push_back(f);
    const iterative::CarrierSweep sw = iterative::sweep_carrier(it, x, grid);
    // harmonic balance along its own curve, each grid point solved from the curve
    hbm::ContinuationOptions co;
    co.stability = false;
    const hbm::CarrierCurve curve = hbm::continue_in_frequency(hb, x, grid.front(), grid.back(), co);
    ASSERT_EQ(curve.status, hbm::CurveStatus::Completed);
    for (std::size_t g = 0; g < grid.size(); ++g) {
      const iterative::CarrierPoint& ip = sw.points[g];
      ASSERT_TRUE(ip.any_converged()) << grid[g];
      if (ip.multiple) continue;
      std::size_t k = 0;
      while (k + 2 < curve.points.size() && curve.points[k + 1].frequency_hz < grid[g]) ++k;
      const hbm::CarrierPoint hp = hb.solve(x, grid[g], curve.points[k].coefficients);
      ASSERT_TRUE(hp.converged()) << grid[g];
      const iterative::CarrierSolution& sol = ip.solutions.front();
      double largest = 0.0, size = 0.0;
      for (double a : sol.axis_amplitude_m) largest = std::max(largest, a);
      for (std::size_t e2 = 0; e2 < sol.axis_amplitude_m.size(); ++e2) {
        const std::vector<double> d = hb.axis_deflection(hp, e2);
        const double err = std::abs(std::hypot(d[1], d[2]) - sol.axis_amplitude_m[e2]) / largest;
        worst = std::max(worst, err);
        EXPECT_LE(err, kAftTol) << grid[g] << " Hz axis " << e2;
      }
      std::vector<cd> hx, ix;
      for (std::size_t o = 0; o < s.outputs.size(); ++o) {
        hx.push_back(hp.harmonic(carrier.output_rows[o], 1));
        cd v = 0.0;
        for (std::size_t c = 0; c < sol.motion.size(); ++c) v += carrier.output_rows[o][c] * sol.motion[c];
        ix.push_back(v);
        size = std::max(size, std::abs(v));
      }
      for (std::size_t o = 0; o < hx.size(); ++o) {
        const double err = std::abs(hx[o] - ix[o]) / size;
        worst = std::max(worst, err);
        EXPECT_LE(err, kAftTol) << grid[g] << " Hz output " << s.outputs[o].name;
      }
    }
  }
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
}

TEST(CrossStructureHbm, ThreeHarmonicsOfTheReducedModelAreTheFullModelsBelowHalfTheCutoff) {
  const double cutoff = 400.0;
  const structure::StructureSystem s = frame(cutoff);
  const structure::CraigBampton cb = structure::reduce(s);
  const study::StructureCarrier red = study::reduced_carrier(s, cb);
  const study::StructureCarrier full = study::full_carrier(s);
  ASSERT_EQ(full.system.size, 180u);
  hbm::Options ho;
  ho.harmonics = 3;
  hbm::CarrierHarmonicBalance rs(red.system, ho), fs_(full.system, ho);
  structure::StructureExcitation e;
  e.base_amplitude = 1e-4;  // the slip displacements are 3.3e-5 .. 1e-4 m
  e.base_direction = {0.3, 0.2, 0.9};
  const CarrierExcitation xr = study::carrier_excitation(s, red, e);
  const CarrierExcitation xf = study::carrier_excitation(s, full, e);
  hbm::ContinuationOptions co;
  co.stability = false;
  const hbm::CarrierCurve curve = hbm::continue_in_frequency(rs, xr, 5.0, 0.5 * cutoff, co);
  ASSERT_EQ(curve.status, hbm::CurveStatus::Completed);
  const int nf = 2 * ho.harmonics + 1;
  double worst = 0.0, worst_above = 0.0, slipping = 0.0, third = 0.0;
  for (const double f : {8.0, 19.0, 45.0, 110.0, 0.5 * cutoff}) {
    std::size_t k = 0;
    while (k + 2 < curve.points.size() && curve.points[k + 1].frequency_hz < f) ++k;
    const hbm::CarrierPoint pr = rs.solve(xr, f, curve.points[k].coefficients);
    ASSERT_TRUE(pr.converged()) << f;
    // the full model from the reduced solution recovered to every DOF (x = T q, per coefficient)
    std::vector<double> start(full.system.size * static_cast<std::size_t>(nf), 0.0);
    for (std::size_t d = 0; d < full.system.size; ++d)
      for (std::size_t c = 0; c < red.system.size; ++c) {
        const double t = cb.transformation(d, c);
        if (t == 0.0) continue;
        for (int i = 0; i < nf; ++i)
          start[d * static_cast<std::size_t>(nf) + static_cast<std::size_t>(i)] +=
              t * pr.coefficients[c * static_cast<std::size_t>(nf) + static_cast<std::size_t>(i)];
      }
    const hbm::CarrierPoint pf = fs_.solve(xf, f, start);
    ASSERT_TRUE(pf.converged()) << f;
    // every harmonic of the outputs and of the axis deflections
    double size = 0.0;
    std::vector<std::vector<double>> a, b;
    for (std::size_t o = 0; o < s.outputs.size(); ++o) {
      a.push_back(pr.series(red.output_rows[o]));
      b.push_back(pf.series(full.output_rows[o]));
    }
    for (std::size_t x = 0; x < red.system.axes.size(); ++x) {
      a.push_back(rs.axis_deflection(pr, x));
      b.push_back(fs_.axis_deflection(pf, x));
      slipping = std::max(slipping, std::hypot(b.back()[1], b.back()[2]));
      third = std::max(third, std::hypot(b.back()[5], b.back()[6]));
    }
    for (const std::vector<double>& v : b)
      for (double c : v) size = std::max(size, std::abs(c));
    for (std::size_t q = 0; q < a.size(); ++q)
      for (int i = 0; i < nf; ++i) {
        const double err = std::abs(a[q][static_cast<std::size_t>(i)] - b[q][static_cast<std::size_t>(i)]) / size;
        const bool below = ((i + 1) / 2) * f <= 0.5 * cutoff;
        (below ? worst : worst_above) = std::max(below ? worst : worst_above, err);
        EXPECT_LE(err, below ? kReducedTol : kAboveCutoffTol) << f << " Hz, series " << q << " coefficient " << i;
      }
  }
  EXPECT_GT(slipping, 1e-4);  // the mounts slip somewhere: a nonlinear test
  EXPECT_GT(third, 0.0);      // and the third harmonic is there
  RecordProperty("worst_relative_error", fmt::format("{:.3g}", worst));
  RecordProperty("worst_above_half_cutoff", fmt::format("{:.3g}", worst_above));
}

/// A 6 x 5 steel frame (180 DOFs) on four bilinear isolators at its corners (the file of
/// test_sweep_structure_cli.cpp).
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

std::vector<double> log_grid(double a, double b, int n) {
  std::vector<double> f;
  for (int i = 0; i < n; ++i) f.push_back(a * std::pow(b / a, double(i) / double(n - 1)));
  f.front() = a, f.back() = b;
  return f;
}

TEST(CrossStructureHbm, TheCliCsvIsTheLibrarysAndBadSettingsAreRefused) {
  test::ScratchDir dir("hbm_csv");
  const fs::path file = write_structure(dir.dir);
  const fs::path out = dir.dir / "frame.csv";
  const test::CliRun r = test::run_wri("sweep " + file.string() +
                                       " --solver hbm --harmonics 2 --direction down --base-amplitude 2e-4 "
                                       "--freq 10:40:4:log --base-direction 0.3,0.2,0.9 "
                                       "--output dof:mid_z --output mount:A1.tc --quiet --out " +
                                       out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const structure::StructureSystemFile sf = structure::read_structure_system(file.string());
  const study::StructureCarrier carrier = study::reduced_carrier(sf.system, structure::reduce(sf.system));
  study::StructureSweepSettings s;
  s.solver = study::StructureSolverKind::Hbm;
  s.hbm.harmonics = 2;
  s.hbm.up = false;
  s.hbm.down = true;
  s.base_direction = {0.3, 0.2, 0.9};
  s.outputs = {"dof:mid_z", "mount:A1.tc"};
  study::RowCollector rows;
  const study::SweepResult res = study::sweep_structure(sf.system, carrier, {ExcitationKind::BaseDisplacement, {2e-4}},
                                                        log_grid(10.0, 40.0, 4), s, rows);
  EXPECT_EQ(res.converged, rows.rows.size());  // every row converged here
  const std::string lib = study::to_csv(rows.rows, true);
  EXPECT_EQ(test::slurp(out), lib);
  EXPECT_NE(lib.find("hbm,base_displacement,0.0002,dof:mid_z"), std::string::npos);
  EXPECT_NE(lib.find(",2,converged"), std::string::npos);  // harmonics, status

  const std::string base = "sweep " + file.string() + " --base-amplitude 1e-4 --freq 5:100:8:log --quiet --out " +
                           (dir.dir / "x.csv").string();
  struct Case {
    std::string args, names;
    int code;
  } cases[] = {
      {" --solver hbm --odd-only", "--odd-only", 2},
      {" --solver hbm --definition secant", "--definition", 2},
      {" --solver hbm --residual-tolerance 1e-6", "--residual-tolerance", 2},
      {" --solver hbm --harmonics 0", "harmonics", 2},
      {" --solver hbm --samples 6", "samples", 2},
      {" --solver hbm --direction sideways", "--direction", 2},
      {" --solver hbm --method fixed-point", "--method", 2},
      {" --harmonics 3", "--harmonics", 2},
  };
  for (const Case& c : cases) {
    const test::CliRun b = test::run_wri(base + c.args);
    EXPECT_EQ(b.code, c.code) << c.args << ": " << b.err;
    EXPECT_NE(b.err.find(c.names), std::string::npos) << c.args << ": " << b.err;
    EXPECT_FALSE(fs::exists(dir.dir / "x.csv")) << c.args;
  }
}

}  // namespace
