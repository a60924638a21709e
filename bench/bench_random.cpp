// Random vibration (random/): the equivalent-linear solution of one case and level against the
// Monte Carlo run whose confidence interval the validation section's 5 % comparison uses (16
// realisations of 16 s, validation/src/random_validation.cpp; its 95 % half-widths are reported as
// counters). Goal (docs/random.md): the linearised solution in milliseconds, at least 1000 x faster
// than that Monte Carlo run. BM_RandomMonteCarlo reports `linearised_ms` (measured in the same
// process, CPU time of many solutions) and `ratio` (Monte Carlo CPU time / linearised CPU time).
#include <benchmark/benchmark.h>

#include <ctime>
#include <filesystem>
#include <string>

#include "wri/core/io.hpp"
#include "wri/random/linearisation.hpp"
#include "wri/random/monte_carlo.hpp"

namespace {

using namespace wri;
using namespace wri::random;

System read_case(const char* name) {
  return io::read_system((std::filesystem::path(WRI_SOURCE_DIR) / "validation/cases" / name).string());
}

/// The spectrum at 1 % of its level (0.61 Grms, the middle level of the validation).
Psd middle_level() { return parse_psd("20:0.01,80:0.04,350:0.04,2000:0.007").scaled(1e-2); }

/// The validation section's Monte Carlo run (full, not quick).
MonteCarloOptions validation_run(const LinearisationResult& lin) {
  MonteCarloOptions o;
  o.realisations = 16;
  o.record_seconds = 16.0;
  o.welch_segment_seconds = 4.0;
  const double zeta = 0.5 * lin.solution.eta_eq;
  const double decay = 1.0 / (zeta * 2.0 * 3.14159265358979 * lin.solution.resonance_hz);
  o.transient_seconds = std::min(20.0, std::max(0.5, 4.0 * decay));
  return o;
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void linearised(benchmark::State& state, const char* name) {
  const System sys = read_case(name);
  const Psd psd = middle_level();
  // the amplitude model (for Bouc-Wen a describing-function table of the core) is built once per
  // model and shared by every spectrum; its cost is reported separately
  const double t0 = cpu_seconds();
  const auto model = sys.isolator->amplitude_model(Definition::FirstHarmonic, sys.preload_m);
  state.counters["model_build_ms"] = 1e3 * (cpu_seconds() - t0);
  for (auto _ : state) {
    const LinearisationResult r = solve_linearised(sys, *model, psd);
    double sigma = r.solution.rms_deflection_m;
    benchmark::DoNotOptimize(sigma);
  }
}
void BM_RandomLinearised_TypeB(benchmark::State& s) { linearised(s, "typeB-masing23.json"); }
void BM_RandomLinearised_ThesisBilinear(benchmark::State& s) { linearised(s, "thesis-bilinear.json"); }
void BM_RandomLinearised_BoucWen(benchmark::State& s) { linearised(s, "bouc-wen-benchmark.json"); }
BENCHMARK(BM_RandomLinearised_TypeB)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomLinearised_ThesisBilinear)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomLinearised_BoucWen)->Unit(benchmark::kMillisecond);

void BM_RandomMonteCarlo_TypeB(benchmark::State& state) {
  const System sys = read_case("typeB-masing23.json");
  const Psd psd = middle_level();
  const auto model = sys.isolator->amplitude_model(Definition::FirstHarmonic, sys.preload_m);
  const int reps = 200;
  LinearisationResult lin;
  const double t0 = cpu_seconds();
  for (int i = 0; i < reps; ++i) {
    lin = solve_linearised(sys, *model, psd);
    double k = lin.solution.k_eq;
    benchmark::DoNotOptimize(k);
  }
  const double lin_seconds = (cpu_seconds() - t0) / reps;
  double mc_seconds = 0.0;
  MonteCarloResult mc;
  for (auto _ : state) {
    const double t1 = cpu_seconds();
    mc = run_monte_carlo(sys, psd, validation_run(lin));
    mc_seconds = cpu_seconds() - t1;
    double grms = mc.response_grms.value;  // a copy: DoNotOptimize may clobber what it is given
    benchmark::DoNotOptimize(grms);
  }
  state.counters["linearised_ms"] = 1e3 * lin_seconds;
  state.counters["monte_carlo_s"] = mc_seconds;
  state.counters["ratio"] = mc_seconds / lin_seconds;
  state.counters["ci95_acc_percent"] =
      50.0 * (mc.response_grms.ci95_high - mc.response_grms.ci95_low) / mc.response_grms.value;
  state.counters["ci95_defl_percent"] =
      50.0 * (mc.rms_deflection_m.ci95_high - mc.rms_deflection_m.ci95_low) / mc.rms_deflection_m.value;
}
BENCHMARK(BM_RandomMonteCarlo_TypeB)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
BENCHMARK_MAIN();
