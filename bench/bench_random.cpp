// Random vibration (random/): the equivalent-linear solution of one case and level against a
// Monte Carlo run of the accuracy it is compared with in tests/test_random_accuracy.cpp (8
// realisations of 8 s, 95 % interval about +-2..4 % on typeB-masing23). Goal (docs/random.md): the
// linearised solution in milliseconds, at least 1000 x faster than that Monte Carlo run. The
// Monte Carlo benchmark reports `linearised_ms` (measured in the same process) and `ratio`.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "wri/core/io.hpp"
#include "wri/random/linearisation.hpp"
#include "wri/random/monte_carlo.hpp"

namespace {

using namespace wri;
using namespace wri::random;

System typeb() {
  return io::read_system((std::filesystem::path(WRI_SOURCE_DIR) / "validation/cases/typeB-masing23.json").string());
}

/// The spectrum at 1 % of its level (0.61 Grms, the middle level of the accuracy test).
Psd middle_level() { return parse_psd("20:0.01,80:0.04,350:0.04,2000:0.007").scaled(1e-2); }

MonteCarloOptions accuracy_run() {
  MonteCarloOptions o;
  o.realisations = 8;
  o.record_seconds = 8.0;
  o.transient_seconds = 0.5;
  return o;
}

void BM_RandomLinearised(benchmark::State& state) {
  const System sys = typeb();
  const Psd psd = middle_level();
  for (auto _ : state) {
    const LinearisationResult r = solve_linearised(sys, psd);
    benchmark::DoNotOptimize(r.solution.rms_deflection_m);
  }
}
BENCHMARK(BM_RandomLinearised)->Unit(benchmark::kMillisecond);

void BM_RandomMonteCarlo(benchmark::State& state) {
  const System sys = typeb();
  const Psd psd = middle_level();
  double lin_seconds = 0.0;
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) benchmark::DoNotOptimize(solve_linearised(sys, psd).solution.k_eq);
  lin_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
  double mc_seconds = 0.0;
  for (auto _ : state) {
    const auto t1 = std::chrono::steady_clock::now();
    const MonteCarloResult r = run_monte_carlo(sys, psd, accuracy_run());
    mc_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    benchmark::DoNotOptimize(r.response_grms.value);
  }
  state.counters["linearised_ms"] = 1e3 * lin_seconds;
  state.counters["ratio"] = mc_seconds / lin_seconds;
}
BENCHMARK(BM_RandomMonteCarlo)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
BENCHMARK_MAIN();
