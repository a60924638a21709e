// Speed of harmonic balance on the rigid body (wri/hbm/body.hpp): one pseudo-arclength curve with
// stability at every point (Hill's method, or the Floquet map for laws with memory).
// - canister (validation/cases/canister.json: 10 isolators x 3 axes, 23 Jenkins elements per axis),
//   H = 7, 5-200 Hz, base displacement 0.2 mm along (0.3, 0.5, 1). Goal: under 1 s with stability
//   (the Floquet verdict of its Jenkins elements adds ~5.5 ms of CPU per point,
//   canister_stability_point; bench/README.md has the before/after of the march and the map).
// - six mounts, one Jenkins element per axis (18 in all, each axis k_inf 5 kN/m + k 55 kN/m,
//   slip 0.75 N), a 10 kg box, H = 7, 5-40 Hz, base displacement 0.1 mm along (0.3, 0.5, 1): the
//   size of NLvib's rigid-body anchor (545 s on the reference machine).
// - the stability of one canister point (H = 7, 30 Hz, as above): the Floquet map of its 30 axes
//   (their laws have memory), per call; and of four Duffing mounts (no memory, H = 7, N = 1024)
//   by Hill's method against the Floquet map, per call.
// Counters: points, folds, stability changes, completed, the time per point, peak RSS (MB, the
// process's high-water mark: run one benchmark per process for a clean figure).
// Run: bench/bench_hbm_body --benchmark_out=hbm_body.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/hbm/body.hpp"

namespace {

using namespace wri;

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // kB on Linux
}

BodySystem six_mounts() {
  BodySystem s;
  s.name = "six-jenkins";
  s.body.mass_kg = 10.0;
  const double a = 0.5, b = 0.3, c = 0.25;  // box [m]
  s.body.inertia_kg_m2 = {Vec3{10.0 * (b * b + c * c) / 12, 0, 0}, Vec3{0, 10.0 * (a * a + c * c) / 12, 0},
                          Vec3{0, 0, 10.0 * (a * a + b * b) / 12}};
  s.body.cg_m = {0.02, -0.01, 0.12};
  const auto law = std::make_shared<MasingModel>(5000.0, std::vector<JenkinsElement>{{55000.0, 0.75}});
  const double xs[3] = {-0.2, 0.0, 0.2};
  int i = 0;
  for (double x : xs)
    for (double y : {-0.12, 0.12}) {
      Mount m;
      m.name = "M" + std::to_string(++i);
      m.at_m = {x, y, 0.0};
      // tc tilted 30 deg toward the centre line in the y-z plane, shear along x.
      const double sy = y > 0 ? -0.5 : 0.5, cz = 0.8660254037844386;
      m.axes = {Vec3{0.0, sy, cz}, Vec3{1.0, 0.0, 0.0}, Vec3{0.0, cz, -sy}};
      m.models = {law, law, law};
      m.viscous_Ns_per_m = {0.5, 0.5, 0.5};
      s.mounts.push_back(m);
    }
  s.validate();
  return s;
}

void body_curve(benchmark::State& state, const BodySystem& system, double y, double f_lo, double f_hi,
                bool stability = true) {
  hbm::Options o;
  o.harmonics = 7;
  hbm::BodyHarmonicBalance solver(system, o);
  BodyExcitation e;
  e.base_amplitude = y;
  e.base_direction = {0.3, 0.5, 1.0};
  hbm::ContinuationOptions co;
  co.stability = stability;
  std::size_t points = 0, folds = 0, changes = 0;
  bool completed = true;
  for (auto _ : state) {
    const hbm::BodyCurve c = hbm::continue_in_frequency(solver, e, f_lo, f_hi, co);
    points = c.points.size();
    folds = c.folds.size();
    changes = c.stability_changes.size();
    completed = completed && c.status == hbm::CurveStatus::Completed;
    benchmark::DoNotOptimize(c.points.data());
  }
  state.counters["points"] = double(points);
  state.counters["folds"] = double(folds);
  state.counters["stability_changes"] = double(changes);
  state.counters["completed"] = completed ? 1.0 : 0.0;
  state.counters["samples"] = solver.samples();
  state.counters["point_time"] =
      benchmark::Counter(double(points), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

void canister(benchmark::State& state) {
  const BodySystem s = io::read_body_system(std::string(WRI_SOURCE_DIR) + "/validation/cases/canister.json").system;
  body_curve(state, s, 2e-4, 5.0, 200.0);
  state.SetLabel("canister H=7 5-200 Hz with stability");
}

void six_jenkins(benchmark::State& state) {
  body_curve(state, six_mounts(), 1e-4, 5.0, 40.0);
  state.SetLabel("6 mounts x 3 axes, 1 Jenkins each, H=7 5-40 Hz with stability (NLvib anchor: 545 s)");
}

void six_jenkins_no_stability(benchmark::State& state) {
  body_curve(state, six_mounts(), 1e-4, 5.0, 40.0, false);
  state.SetLabel("as six_jenkins without stability");
}

void canister_no_stability(benchmark::State& state) {
  const BodySystem s = io::read_body_system(std::string(WRI_SOURCE_DIR) + "/validation/cases/canister.json").system;
  body_curve(state, s, 2e-4, 5.0, 200.0, false);
  state.SetLabel("as canister without stability");
}

void canister_stability_point(benchmark::State& state) {
  const BodySystem s = io::read_body_system(std::string(WRI_SOURCE_DIR) + "/validation/cases/canister.json").system;
  hbm::Options o;
  o.harmonics = 7;
  hbm::BodyHarmonicBalance solver(s, o);
  BodyExcitation e;
  e.base_amplitude = 2e-4;
  e.base_direction = {0.3, 0.5, 1.0};
  hbm::BodyPoint p = solver.solve(e, 30.0);
  for (auto _ : state) {
    solver.stability(p);
    benchmark::DoNotOptimize(p.max_exponent_real);
  }
  state.counters["converged"] = p.converged() ? 1.0 : 0.0;
  state.counters["stable"] = p.stability == hbm::Stability::Stable ? 1.0 : 0.0;
  state.counters["states"] = double(solver.floquet_multipliers(p).size());
  state.counters["samples"] = solver.samples();
  state.SetLabel("canister H=7 30 Hz: Floquet stability of one point");
}

/// Four Duffing mounts under a CG (tests/test_hbm_body.cpp), force 0.2 N along z at 16 Hz (on the
/// resonant branch below its fold).
void duffing_stability_point(benchmark::State& state, bool floquet) {
  const double k = 1e4, g3 = 1e10;
  const auto law =
      std::make_shared<MasingModel>(std::array<double, 3>{k / 4, 0.0, g3 / 4}, std::vector<JenkinsElement>{});
  BodySystem s;
  s.name = "duffing";
  s.body.mass_kg = 1.0;
  s.body.inertia_kg_m2 = {Vec3{0.05, 0, 0}, Vec3{0, 0.08, 0}, Vec3{0, 0, 0.1}};
  s.body.cg_m = {0.0, 0.0, 0.1};
  int i = 0;
  for (double x : {-0.002, 0.002})
    for (double y : {-0.0015, 0.0015}) {
      Mount m;
      m.name = "M" + std::to_string(++i);
      m.at_m = {x, y, 0.0};
      m.axes = {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
      m.models = {law, law, law};
      m.viscous_Ns_per_m = {0.5, 0.5, 0.5};
      s.mounts.push_back(m);
    }
  hbm::Options o;
  o.harmonics = 7;
  o.samples = 1024;
  hbm::BodyHarmonicBalance solver(s, o);
  Excitation ex;
  ex.kind = ExcitationKind::Force;
  ex.level = 0.2;
  const BodyExcitation e = BodyExcitation::along(ex, {0.0, 0.0, 1.0}, s.body.cg_m);
  hbm::BodyPoint p = solver.solve(e, 16.0);
  double exponent = 0.0;
  for (auto _ : state) {
    if (floquet) {
      const auto mu = solver.floquet_multipliers(p);
      double m = 0.0;
      for (const auto& z : mu) m = std::max(m, std::abs(z));
      exponent = std::log(m) * p.frequency_hz;
    } else {
      solver.stability(p);
      exponent = p.max_exponent_real;
    }
    benchmark::DoNotOptimize(exponent);
  }
  state.counters["converged"] = p.converged() ? 1.0 : 0.0;
  state.SetLabel(floquet ? "four Duffing mounts H=7 N=1024: Floquet map of one point"
                         : "four Duffing mounts H=7 N=1024: Hill of one point");
}
void duffing_hill_point(benchmark::State& state) { duffing_stability_point(state, false); }
void duffing_floquet_point(benchmark::State& state) { duffing_stability_point(state, true); }

}  // namespace

BENCHMARK(canister)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(canister_no_stability)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(canister_stability_point)->Unit(benchmark::kMillisecond);
BENCHMARK(duffing_hill_point)->Unit(benchmark::kMillisecond);
BENCHMARK(duffing_floquet_point)->Unit(benchmark::kMillisecond);
BENCHMARK(six_jenkins)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(six_jenkins_no_stability)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
