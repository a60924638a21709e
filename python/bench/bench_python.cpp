// Cost of one call of the Python module against the C++ call it wraps: the iterative solver at one
// frequency (typeB-masing23, Y = 0.075 mm, 31.6 Hz near the resonance), called from C++ directly
// and through `wri.Solver.solve` from an embedded interpreter (the call path of a Python script:
// the Python method, pybind11's argument conversion, the result dict); and the vectorised
// `peak_transmissibility` per frequency. Counter `call_time`: seconds per call (per point for
// the vectorised one). A rigid body at one frequency (the canister, 10 mounts, base acceleration
// 4 m/s^2 at 23 Hz): study::sweep_body on a one-point grid from C++ against `wri.sweep_body` on the
// same grid (the body, built once, passed in; the result's rows as arrays); and the body's solver
// built once and solved at that frequency, iterative::BodySolver::solve against `wri.BodySolver.solve`
// (one output, cg.z, in the result dict).
// Run: python/bench/bench_python --benchmark_out=python.json
#include <benchmark/benchmark.h>
#include <pybind11/embed.h>

#include <string>

#include "wri/core/io.hpp"
#include "wri/iterative/body.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/study/sweep_body.hpp"

namespace py = pybind11;

namespace {

const std::string kCase = std::string(WRI_SOURCE_DIR) + "/validation/cases/typeB-masing23.json";
constexpr double kLevel = 0.075e-3, kFrequency = 31.6;
const std::string kBody = std::string(WRI_SOURCE_DIR) + "/validation/cases/canister.json";
constexpr double kBodyLevel = 4.0, kBodyFrequency = 23.0;

void BM_CppSolve(benchmark::State& state) {
  const wri::System system = wri::io::read_solver_system(kCase);
  const wri::iterative::IterativeSolver solver(system, wri::Definition::FirstHarmonic);
  const auto e = wri::iterative::Excitation::base_displacement(kLevel);
  for (auto _ : state) {
    const wri::iterative::PointResult p = solver.solve(e, kFrequency);
    benchmark::DoNotOptimize(p.count);
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PythonSolve(benchmark::State& state) {
  py::module_ wri = py::module_::import("wri");
  py::object solver = wri.attr("Solver")(kCase);
  py::object solve = solver.attr("solve");
  const py::float_ f(kFrequency), y(kLevel);
  for (auto _ : state) {
    py::object r = solve(f, y);
    benchmark::DoNotOptimize(r.ptr());
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PythonPeakTransmissibility(benchmark::State& state) {
  py::module_ wri = py::module_::import("wri");
  py::object solver = wri.attr("Solver")(kCase);
  py::object peak = solver.attr("peak_transmissibility");
  py::object freq = wri.attr("grid")(5.0, 100.0, state.range(0), true);
  const py::float_ y(kLevel);
  for (auto _ : state) {
    py::object r = peak(freq, y);
    benchmark::DoNotOptimize(r.ptr());
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_CppBodyPoint(benchmark::State& state) {
  const wri::io::BodySystemFile file = wri::io::read_body_system(kBody);
  const wri::study::ExcitationSpec spec{wri::study::ExcitationKind::BaseAcceleration, {kBodyLevel}};
  const std::vector<double> grid{kBodyFrequency};
  for (auto _ : state) {
    wri::study::RowCollector rows;
    const wri::study::SweepResult r = wri::study::sweep_body(file.system, spec, grid, {}, rows);
    benchmark::DoNotOptimize(r.converged);
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PythonBodyPoint(benchmark::State& state) {
  py::module_ wri = py::module_::import("wri");
  py::object body = wri.attr("body")(kBody);
  py::object sweep = wri.attr("sweep_body");
  py::list levels, grid;
  levels.append(kBodyLevel);
  grid.append(kBodyFrequency);
  for (auto _ : state) {
    py::object r = sweep(body, levels, grid, "base_acceleration");
    benchmark::DoNotOptimize(r.ptr());
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_CppBodySolve(benchmark::State& state) {
  const wri::io::BodySystemFile file = wri::io::read_body_system(kBody);
  const wri::iterative::BodySolver solver(file.system, wri::Definition::FirstHarmonic);
  const wri::BodyExcitation x = wri::BodyExcitation::along(wri::iterative::Excitation::base_acceleration(kBodyLevel),
                                                           {0.0, 0.0, 1.0}, file.system.body.cg_m);
  for (auto _ : state) {
    const wri::iterative::BodyPoint p = solver.solve(x, kBodyFrequency);
    benchmark::DoNotOptimize(p.solutions.size());
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PythonBodySolve(benchmark::State& state) {
  py::module_ wri = py::module_::import("wri");
  py::object solver = wri.attr("BodySolver")(kBody);
  py::object solve = solver.attr("solve");
  py::list outputs;
  outputs.append("cg.z");
  const py::float_ f(kBodyFrequency), a(kBodyLevel);
  const py::str kind("base_acceleration");
  const py::tuple direction = py::make_tuple(0.0, 0.0, 1.0);
  for (auto _ : state) {
    py::object r = solve(f, a, kind, direction, outputs);
    benchmark::DoNotOptimize(r.ptr());
  }
  state.counters["call_time"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_CppSolve);
BENCHMARK(BM_PythonSolve);
BENCHMARK(BM_PythonPeakTransmissibility)->Arg(10)->Arg(1000);
BENCHMARK(BM_CppBodyPoint);
BENCHMARK(BM_PythonBodyPoint);
BENCHMARK(BM_CppBodySolve);
BENCHMARK(BM_PythonBodySolve);

int main(int argc, char** argv) {
  py::scoped_interpreter python;
  py::module_::import("sys").attr("path").attr("insert")(0, WRI_PYTHON_BUILD_DIR);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
