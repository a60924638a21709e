// wri sweep on a flexible structure: a generated frame plate (6 DOFs per node) on four bilinear
// isolators at its corners, its Craig-Bampton reduction (cutoff 400 Hz), and the iterative
// method's sweep of the reduced model over 200 log-spaced frequencies, continued both ways at one
// base level (study::sweep_structure, what `wri sweep STRUCTURE.json` runs), and harmonic balance's
// sweep of it (H = 3, continuation up, stability at every point: `--solver hbm`) over 40
// frequencies. Counters: the full and reduced sizes, and the sweep's converged rows.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "../tests/structure_fe.hpp"
#include "wri/core/masing.hpp"
#include "wri/study/sweep_structure.hpp"

namespace {

using namespace wri;

IsolatorModelPtr bilinear(double k_inf, double k, double slip) {
  return std::make_shared<MasingModel>(k_inf, std::vector<JenkinsElement>{{k, slip}});
}

/// An nx x nx steel grillage 0.6 m x 0.6 m on four isolators at its corners, two outputs.
structure::StructureSystem plate_on_isolators(int nx) {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(nx, nx, 0.6, 0.6, 1, 0.0, 0.05), {});
  structure::StructureSystem s;
  s.stiffness = m.K;
  s.mass = m.M;
  s.cutoff_hz = 400.0;
  s.loss_factor = 0.02;
  int i = 0;
  for (int node : {0, nx - 1, nx * (nx - 1), nx * nx - 1}) {
    structure::StructureMount mt;
    mt.name = "A" + std::to_string(++i);
    const auto d = static_cast<std::size_t>(6 * node);
    mt.dofs = {d, d + 1, d + 2};
    mt.axes = {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
    mt.models = {bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 1.0), bilinear(1.5e4, 1e4, 1.0)};
    mt.viscous_Ns_per_m = {1.0, 1.0, 1.0};
    s.mounts.push_back(mt);
  }
  const int mid = (nx / 2) * nx + nx / 2;
  s.outputs = {{"mid_z", static_cast<std::size_t>(6 * mid + 2)},
               {"edge_z", static_cast<std::size_t>(6 * (nx / 2) + 2)}};
  return s;
}

void BM_StructureReduce(benchmark::State& state) {
  const structure::StructureSystem s = plate_on_isolators(static_cast<int>(state.range(0)));
  std::size_t size = 0;
  for (auto _ : state) {
    const structure::CraigBampton cb = structure::reduce(s);
    size = cb.size();
    benchmark::DoNotOptimize(cb.stiffness.data.data());
  }
  state.counters["dofs"] = static_cast<double>(s.dof_count());
  state.counters["reduced"] = static_cast<double>(size);
}
BENCHMARK(BM_StructureReduce)->Arg(18)->Arg(40)->Unit(benchmark::kMillisecond);

void BM_StructureSweep200(benchmark::State& state) {
  const structure::StructureSystem s = plate_on_isolators(static_cast<int>(state.range(0)));
  const study::StructureCarrier carrier = study::reduced_carrier(s, structure::reduce(s));
  std::vector<double> grid;
  for (int i = 0; i < 200; ++i) grid.push_back(5.0 * std::pow(200.0 / 5.0, i / 199.0));
  study::StructureSweepSettings settings;
  settings.base_direction = {0.3, 0.2, 0.9};
  std::size_t converged = 0;
  for (auto _ : state) {
    study::RowCollector rows;
    const study::SweepResult r =
        study::sweep_structure(s, carrier, {ExcitationKind::BaseDisplacement, {3e-4}}, grid, settings, rows);
    converged = r.converged;
    benchmark::DoNotOptimize(rows.rows.data());
  }
  state.counters["dofs"] = static_cast<double>(s.dof_count());
  state.counters["reduced"] = static_cast<double>(carrier.system.size);
  state.counters["converged"] = static_cast<double>(converged);
}
BENCHMARK(BM_StructureSweep200)->Arg(18)->Arg(40)->Unit(benchmark::kMillisecond);

void BM_StructureHbmSweep40(benchmark::State& state) {
  const structure::StructureSystem s = plate_on_isolators(18);
  const study::StructureCarrier carrier = study::reduced_carrier(s, structure::reduce(s));
  std::vector<double> grid;
  for (int i = 0; i < 40; ++i) grid.push_back(5.0 * std::pow(200.0 / 5.0, i / 39.0));
  study::StructureSweepSettings settings;
  settings.solver = study::StructureSolverKind::Hbm;
  settings.hbm.harmonics = static_cast<int>(state.range(0));
  settings.base_direction = {0.3, 0.2, 0.9};
  std::size_t converged = 0;
  for (auto _ : state) {
    study::RowCollector rows;
    const study::SweepResult r =
        study::sweep_structure(s, carrier, {ExcitationKind::BaseDisplacement, {3e-4}}, grid, settings, rows);
    converged = r.converged;
    benchmark::DoNotOptimize(rows.rows.data());
  }
  state.counters["dofs"] = static_cast<double>(s.dof_count());
  state.counters["reduced"] = static_cast<double>(carrier.system.size);
  state.counters["converged"] = static_cast<double>(converged);
}
BENCHMARK(BM_StructureHbmSweep40)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
