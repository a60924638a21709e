// `wri sweep --solver hbm` (sweep_hbm.hpp): continuation curves, then Newton at every grid
// frequency each curve crosses, rows labelled with branches as the iterative solver labels them.
//
// Determinism (--threads): the work is split into tasks whose results do not depend on which
// thread runs them or on what ran before: each continuation curve, and each block of kBlock
// crossings, gets a HarmonicBalance of its own (the smooth laws warm-start their periodic state
// from the previous evaluation of the same object, so sharing an object across tasks would make
// the last digits depend on the schedule). The block boundaries are fixed by the crossing list,
// not by the thread count, so every run computes exactly the same sequence of solves.
#include "sweep_hbm.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "wri/hbm/continuation.hpp"
#include "wri/hbm/solver.hpp"

namespace wri::app::sweep {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
/// Two curves (up and down) crossing one grid frequency with guesses this close (relative
/// distance of the coefficient vectors) are on the same solution: it is solved once.
constexpr double kSameGuess = 1e-2;
/// One curve passing the same grid frequency at one of its own points gives that point from both
/// neighbouring intervals: guesses this close are one crossing.
constexpr double kSamePoint = 1e-12;
/// Relative rounding allowed between a curve's end and the band's end frequency.
constexpr double kEndSlack = 1e-12;
/// Refined solutions this close are the same solution: the duplicate row is dropped.
constexpr double kSameSolution = 1e-6;
/// A Newton solve that lands on a solution already listed at this frequency, this far (relative)
/// from its own guess, has jumped off its branch: far more than the interpolation error between
/// two continuation points. It becomes a converged=false row `left_branch` (its branch's value
/// at this frequency is missing); closer, it is the same solution found twice and is dropped.
constexpr double kJumped = 0.2;
/// Crossings refined per task; each block builds its own solver (see the file comment).
constexpr std::size_t kBlock = 16;

double norm(const std::vector<double>& a) {
  double s = 0.0;
  for (double v : a) s += v * v;
  return std::sqrt(s);
}

/// |a - b| / max(|a|, |b|) of two coefficient vectors of one size.
double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  const double scale = std::max({norm(a), norm(b), std::numeric_limits<double>::min()});
  return std::sqrt(s) / scale;
}

double first_harmonic(const std::vector<double>& c) { return c.size() >= 3 ? std::hypot(c[1], c[2]) : 0.0; }

hbm::Excitation to_excitation(ExcitationKind kind, double level) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return hbm::Excitation::base_displacement(level);
    case ExcitationKind::BaseAcceleration: return hbm::Excitation::base_acceleration(level);
    case ExcitationKind::Force: return hbm::Excitation::force(level);
  }
  return {};
}

struct CurveTask {
  std::size_t level = 0;
  bool up = true;
  hbm::Curve curve;
};

struct Crossing {
  std::size_t level = 0, grid_index = 0, curve = 0;
  std::vector<double> guess;  ///< coefficients interpolated between the bracketing curve points
  hbm::Point result;
};

/// One candidate row at a grid frequency before labelling.
struct Candidate {
  const Crossing* crossing = nullptr;
  bool converged = false;
  std::string failure;  ///< status of a failed crossing
  double z_m = 0.0;     ///< |Z_1| of the solution, or of the guess when it failed (for labelling)
};

std::string band_text(double a, double b) {
  return a == b ? fmt::format("{:.5g} Hz", a) : fmt::format("{:.5g}–{:.5g} Hz", std::min(a, b), std::max(a, b));
}

/// Runs of grid indices (in ascending frequency order `order`) where flag(i) holds, as text.
template <class Flag>
std::string bands(const std::vector<double>& grid, const std::vector<std::size_t>& order, const Flag& flag) {
  std::string s;
  for (std::size_t k = 0; k < order.size();) {
    if (!flag(order[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e + 1 < order.size() && flag(order[e + 1])) ++e;
    s += (s.empty() ? "" : ", ") + band_text(grid[order[k]], grid[order[e]]);
    k = e + 1;
  }
  return s;
}

/// Coefficients interpolated linearly in frequency along `cv` at f, from the curve segment of
/// points[k-1..k+1] that holds f (k is the point the search starts from).
std::vector<double> guess_at(const hbm::Curve& cv, std::size_t k, double f) {
  const auto& pts = cv.points;
  for (std::size_t a : {k > 0 ? k - 1 : k, k}) {
    if (a + 1 >= pts.size()) continue;
    const double fa = pts[a].frequency_hz, fb = pts[a + 1].frequency_hz;
    if ((f - fa) * (f - fb) <= 0.0 && fa != fb) {
      const double t = (f - fa) / (fb - fa);
      std::vector<double> g(pts[a].coefficients.size());
      for (std::size_t j = 0; j < g.size(); ++j)
        g[j] = (1 - t) * pts[a].coefficients[j] + t * pts[a + 1].coefficients[j];
      return g;
    }
  }
  return pts[k].coefficients;
}

/// The resonance of one continuation curve: the largest |T| over its points, then golden-section
/// search in ln f between that point's neighbours, each trial a Newton solve at the trial frequency
/// from the coefficients interpolated along the curve. Where the curve folds at its largest point
/// the located fold is the peak (the stable branch ends there). The result's stability is decided;
/// an unconverged result has status != Converged.
hbm::Point curve_peak(hbm::HarmonicBalance& hb, const hbm::Excitation& e, const hbm::Curve& cv) {
  const auto& pts = cv.points;
  std::size_t k = pts.size();
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].converged() && (k == pts.size() || pts[i].transmissibility() > pts[k].transmissibility())) k = i;
  if (k == pts.size()) return {};
  hbm::Point best = pts[k];
  if (k > 0 && k + 1 < pts.size()) {
    const double fa = pts[k - 1].frequency_hz, fk = pts[k].frequency_hz, fb = pts[k + 1].frequency_hz;
    if ((fa - fk) * (fb - fk) < 0.0) {  // the curve runs through f_k: a maximum in frequency
      const auto value = [&](double lf) {
        const double f = std::exp(lf);
        hbm::Point p = hb.solve(e, f, guess_at(cv, k, f));
        const double t = p.converged() ? p.transmissibility() : -1.0;
        if (t > best.transmissibility()) best = std::move(p);
        return t;
      };
      constexpr double kGolden = 0.3819660112501051;
      constexpr int kSteps = 40;  // the bracket shrinks by 0.618^40 ~ 4e-9
      double a = std::log(std::min(fa, fb)), b = std::log(std::max(fa, fb));
      double x1 = a + kGolden * (b - a), x2 = b - kGolden * (b - a);
      double v1 = value(x1), v2 = value(x2);
      for (int i = 0; i < kSteps; ++i) {
        if (v1 >= v2) {
          b = x2, x2 = x1, v2 = v1;
          x1 = a + kGolden * (b - a), v1 = value(x1);
        } else {
          a = x1, x1 = x2, v1 = v2;
          x2 = b - kGolden * (b - a), v2 = value(x2);
        }
      }
    } else {  // a fold next to the largest point: the located fold is the end of the stable branch
      for (const hbm::Fold& fd : cv.folds)
        if (fd.located && fd.point.converged() && (fd.after_point + 1 == k || fd.after_point == k) &&
            fd.point.transmissibility() > best.transmissibility())
          best = fd.point;
    }
  }
  hb.stability(best);
  return best;
}

/// The frequency in [f0, f1] (f0 < f1, |T| >= 1 at f0, < 1 at f1 on the grid) where the curve's
/// |T| falls through 1, by bisection with Newton solves from the interpolated coefficients; NaN when
/// no segment of the curve crosses |T| = 1 downward there.
double curve_onset(hbm::HarmonicBalance& hb, const hbm::Excitation& e, const hbm::Curve& cv, double f0, double f1) {
  const auto& pts = cv.points;
  for (std::size_t i = pts.size(); i-- > 1;) {  // the last crossing along the curve
    const hbm::Point &a = pts[i - 1], &b = pts[i];
    if (!a.converged() || !b.converged()) continue;
    const hbm::Point &lo = a.frequency_hz < b.frequency_hz ? a : b, &hi = a.frequency_hz < b.frequency_hz ? b : a;
    if (!(lo.transmissibility() >= 1.0 && hi.transmissibility() < 1.0)) continue;
    if (hi.frequency_hz < f0 || lo.frequency_hz > f1) continue;
    double x = std::max(lo.frequency_hz, f0), y = std::min(hi.frequency_hz, f1);
    for (int it = 0; it < 50 && y - x > 1e-10 * y; ++it) {
      const double m = 0.5 * (x + y);
      const hbm::Point p = hb.solve(e, m, guess_at(cv, i, m));
      if (!p.converged()) return kNaN;
      (p.transmissibility() >= 1.0 ? x : y) = m;
    }
    return y;
  }
  return kNaN;
}

}  // namespace

void check_hbm_settings(const HbmSettings& s) {
  if (s.harmonics < 1 || s.harmonics > kMaxHarmonics)
    throw CLI::ValidationError("--harmonics", fmt::format("H must be a whole number 1 .. {} (got {})", kMaxHarmonics,
                                                          s.harmonics));
  if (s.samples == 0) return;
  const long n = s.samples, nq = 2L * s.harmonics + 1;
  if (n < 0 || (n & (n - 1)) != 0)
    throw CLI::ValidationError("--samples", fmt::format("N must be a power of two (the FFT size of the "
                                                        "alternating frequency-time evaluation), got {}", n));
  if (n <= 2L * s.harmonics)
    throw CLI::ValidationError("--samples", fmt::format("N must exceed 2 H = {} (or the harmonics alias), got {}",
                                                        2 * s.harmonics, n));
  if (n > kMaxSamples || n * nq > kMaxSampleMatrix)
    throw CLI::ValidationError("--samples", fmt::format("N = {} is too large: at most {} and N (2H + 1) <= {} "
                                                        "(memory of the work matrices)", n, kMaxSamples, kMaxSampleMatrix));
}

void parse_direction(const std::string& text, HbmSettings& s) {
  if (text == "up") s.up = true, s.down = false;
  else if (text == "down") s.up = false, s.down = true;
  else if (text == "both") s.up = s.down = true;
  else throw CLI::ValidationError("--direction", fmt::format("'{}' is not up, down or both", text));
}

SolverOutput run_hbm(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                     const HbmSettings& settings, int threads, CsvStream* sink) {
  check_hbm_settings(settings);
  hbm::Options options;
  options.harmonics = settings.harmonics;
  options.samples = settings.samples;
  options.odd_only = settings.odd_only;
  int samples = 0;
  try {
    samples = hbm::HarmonicBalance(system, options).samples();  // fails here, before any work
  } catch (const std::invalid_argument& e) {
    if (settings.odd_only && std::string(e.what()).find("odd_only") != std::string::npos)
      throw CLI::ValidationError("--odd-only", e.what());
    throw;
  }
  hbm::ContinuationOptions copt;
  copt.stability = false;  // decided at the refined grid points instead
  const double f_lo = *std::min_element(grid.begin(), grid.end());
  const double f_hi = *std::max_element(grid.begin(), grid.end());
  const std::size_t n_levels = spec.levels.size();

  // --- 1. continuation curves, one task per (level, direction) ---
  std::vector<CurveTask> curves;
  for (std::size_t l = 0; l < n_levels; ++l) {
    if (settings.up || f_lo == f_hi) curves.push_back({l, true, {}});
    if (settings.down && f_lo != f_hi) curves.push_back({l, false, {}});
  }
  {
    SharedProgress progress(curves.size());
    parallel_for(curves.size(), threads, [&](std::size_t i) {
      CurveTask& t = curves[i];
      hbm::HarmonicBalance hb(system, options);
      const hbm::Excitation e = to_excitation(spec.kind, spec.levels[t.level]);
      if (f_lo == f_hi) {
        hbm::Point p = hb.solve(e, f_lo);
        t.curve.status = p.converged() ? hbm::CurveStatus::Completed : hbm::CurveStatus::StartFailed;
        t.curve.points.push_back(std::move(p));
      } else {
        t.curve = t.up ? hbm::continue_in_frequency(hb, e, f_lo, f_hi, copt)
                       : hbm::continue_in_frequency(hb, e, f_hi, f_lo, copt);
      }
      progress.add(1);
    });
  }

  // --- 2. crossings of the grid frequencies, in curve order ---
  std::vector<std::size_t> order(grid.size());  // grid indices by ascending frequency
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return grid[a] < grid[b]; });
  std::vector<Crossing> crossings;
  std::vector<std::vector<std::size_t>> at(n_levels * grid.size());  // crossings per (level, grid index)
  const auto add = [&](std::size_t ci, std::size_t gi, std::vector<double> guess) {
    const CurveTask& t = curves[ci];
    for (std::size_t k : at[t.level * grid.size() + gi]) {
      const Crossing& c = crossings[k];
      if (distance(c.guess, guess) <= (c.curve == ci ? kSamePoint : kSameGuess)) return;  // already there
    }
    at[t.level * grid.size() + gi].push_back(crossings.size());
    crossings.push_back({t.level, gi, ci, std::move(guess), {}});
  };
  for (std::size_t ci = 0; ci < curves.size(); ++ci) {
    const std::vector<hbm::Point>& pts = curves[ci].curve.points;
    if (pts.size() == 1 && pts[0].converged()) {
      for (std::size_t gi = 0; gi < grid.size(); ++gi)
        if (grid[gi] == pts[0].frequency_hz) add(ci, gi, pts[0].coefficients);
      continue;
    }
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const hbm::Point &a = pts[k], &b = pts[k + 1];
      if (!a.converged() || !b.converged()) continue;
      // The curve's end points are the band's ends up to rounding in w / w_0: widen by kEndSlack so
      // the first and last grid frequencies are inside (t is clamped to [0, 1]).
      double lo = std::min(a.frequency_hz, b.frequency_hz), hi = std::max(a.frequency_hz, b.frequency_hz);
      if (k == 0 || k + 2 == pts.size()) lo *= 1.0 - kEndSlack, hi *= 1.0 + kEndSlack;
      auto it = std::lower_bound(order.begin(), order.end(), lo, [&](std::size_t g, double f) { return grid[g] < f; });
      // Grid frequencies in [lo, hi], in the direction the curve runs between the two points.
      std::vector<std::size_t> inside;
      for (; it != order.end() && grid[*it] <= hi; ++it) inside.push_back(*it);
      if (b.frequency_hz < a.frequency_hz) std::reverse(inside.begin(), inside.end());
      for (std::size_t gi : inside) {
        const double t = a.frequency_hz != b.frequency_hz
                             ? std::clamp((grid[gi] - a.frequency_hz) / (b.frequency_hz - a.frequency_hz), 0.0, 1.0)
                             : 0.0;
        std::vector<double> guess(a.coefficients.size());
        for (std::size_t j = 0; j < guess.size(); ++j)
          guess[j] = (1.0 - t) * a.coefficients[j] + t * b.coefficients[j];
        add(ci, gi, std::move(guess));
      }
    }
  }

  // --- 3. Newton at each crossing's grid frequency, blocks of kBlock crossings per task ---
  {
    const std::size_t blocks = (crossings.size() + kBlock - 1) / kBlock;
    SharedProgress progress(crossings.size());
    parallel_for(blocks, threads, [&](std::size_t b) {
      hbm::HarmonicBalance hb(system, options);
      const std::size_t end = std::min(crossings.size(), (b + 1) * kBlock);
      for (std::size_t k = b * kBlock; k < end; ++k) {
        Crossing& c = crossings[k];
        c.result = hb.solve(to_excitation(spec.kind, spec.levels[c.level]), grid[c.grid_index], c.guess);
        if (c.result.converged()) hb.stability(c.result);
        std::vector<double>().swap(c.result.amplitudes);  // not used below: a quarter of a crossing's memory
      }
      progress.add(end - b * kBlock);
    });
  }

  // --- 4. rows: per level, per grid frequency, every distinct solution, labelled ---
  SolverOutput out;
  const auto emit = [&](SweepRow r, std::size_t gi) {
    if (sink) sink->add(std::move(r), gi);
    else out.rows.push_back(std::move(r));
  };
  out.subtitle = fmt::format("harmonic balance, H = {}{}, N = {}", settings.harmonics,
                             settings.odd_only ? " (odd)" : "", samples);
  const double m = system.mass_kg, c_visc = system.viscous_Ns_per_m;
  for (std::size_t l = 0; l < n_levels; ++l) {
    const double level = spec.levels[l];
    std::vector<std::vector<Candidate>> cands(grid.size());
    for (std::size_t gi = 0; gi < grid.size(); ++gi) {
      std::vector<Candidate>& mine = cands[gi];
      const std::vector<std::size_t>& list = at[l * grid.size() + gi];
      for (std::size_t k : list) {  // converged first: a failed crossing another one found is dropped
        const Crossing& c = crossings[k];
        if (!c.result.converged()) continue;
        bool duplicate = false;
        for (const Candidate& d : mine)
          duplicate = duplicate || distance(d.crossing->result.coefficients, c.result.coefficients) <= kSameSolution;
        if (duplicate && distance(c.guess, c.result.coefficients) <= kJumped) continue;  // found twice
        if (duplicate) {
          mine.push_back({&c, false, "left_branch", first_harmonic(c.guess)});  // Newton jumped to another row
          continue;
        }
        mine.push_back({&c, true, "", c.result.first_harmonic_amplitude()});
      }
      for (std::size_t k : list) {
        const Crossing& c = crossings[k];
        if (c.result.converged()) continue;
        bool found = false;
        for (const Candidate& d : mine)
          found = found || (d.converged && distance(d.crossing->result.coefficients, c.guess) <= kSameGuess);
        if (!found) mine.push_back({&c, false, std::string(hbm::to_string(c.result.status)), first_harmonic(c.guess)});
      }
      std::stable_sort(mine.begin(), mine.end(), [](const Candidate& a, const Candidate& b) { return a.z_m < b.z_m; });
    }
    std::vector<std::vector<BranchKey>> keys(grid.size());
    for (std::size_t gi = 0; gi < grid.size(); ++gi)
      for (const Candidate& d : cands[gi])
        keys[gi].push_back({d.z_m, d.converged && d.crossing->result.stability == hbm::Stability::Stable});
    std::vector<std::vector<int>> labels;
    label_branches(keys, labels);

    // why a grid frequency has no crossing: how the curves of this level ended
    std::string unreached;
    for (const CurveTask& t : curves)
      if (t.level == l && t.curve.status != hbm::CurveStatus::Completed)
        unreached += fmt::format(";{}{}", f_lo == f_hi ? "" : (t.up ? "up_" : "down_"), hbm::to_string(t.curve.status));

    LevelReport rep;
    rep.kind = spec.kind;
    rep.level = level;
    rep.frequencies = grid.size();
    std::vector<int> converged_at(grid.size(), 0), failed_at(grid.size(), 0);
    double best_accel = 0.0, best_accel_hz = 0.0;
    for (std::size_t gi = 0; gi < grid.size(); ++gi) {
      ++out.points;
      const double f = grid[gi], w = 2.0 * kPi * f;
      if (cands[gi].empty()) {
        SweepRow r{"hbm", spec.kind, level, f, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false,
                   "not_reached" + (unreached.empty() ? std::string(";curve_ended") : unreached)};
        r.harmonics = settings.harmonics;
        emit(std::move(r), gi);
        ++failed_at[gi];
        continue;
      }
      for (std::size_t j = 0; j < cands[gi].size(); ++j) {
        const Candidate& d = cands[gi][j];
        SweepRow r;
        r.solver = "hbm";
        r.excitation = spec.kind;
        r.level = level;
        r.frequency_hz = f;
        r.branch = labels[gi][j];
        r.harmonics = settings.harmonics;
        if (!d.converged) {
          r.z_amplitude_m = r.transmissibility = r.phase_deg = r.storage_N_per_m = r.loss_factor = kNaN;
          r.iterations = d.crossing->result.iterations;
          r.status = d.failure;
          ++failed_at[gi];
          emit(std::move(r), gi);
          continue;
        }
        const hbm::Point& p = d.crossing->result;
        // First-harmonic balance solved for the isolator force: n F_1 = R - (-m w^2 + j c w) Z_1,
        // Z_1 = a_1 - j b_1 (solver.hpp), and the equivalent complex stiffness n k* = n F_1 / Z_1.
        const std::complex<double> z1(p.coefficients[1], -p.coefficients[2]);
        const double rhs = spec.kind == ExcitationKind::BaseDisplacement ? m * w * w * level
                           : spec.kind == ExcitationKind::BaseAcceleration ? m * level
                                                                           : level;
        const std::complex<double> k_eq = (rhs - std::complex<double>(-m * w * w, c_visc * w) * z1) / z1;
        r.z_amplitude_m = std::abs(z1);
        r.transmissibility = p.transmissibility();
        r.phase_deg = std::arg(p.response) * 180.0 / kPi;
        r.storage_N_per_m = k_eq.real();
        r.loss_factor = k_eq.imag() / k_eq.real();
        r.converged = true;
        r.iterations = p.iterations;
        r.stable = p.stability == hbm::Stability::Stable;
        r.peak_accel_ratio = p.peak_acceleration_ratio;
        r.status = p.stability == hbm::Stability::Unknown ? "converged;stability_unknown" : "converged";
        ++out.converged;
        ++converged_at[gi];
        if (r.stable) {
          if (!rep.peak_value || r.transmissibility > *rep.peak_value)
            rep.peak_hz = f, rep.peak_value = r.transmissibility, rep.peak_z_m = r.z_amplitude_m;
          if (r.peak_accel_ratio > best_accel) best_accel = r.peak_accel_ratio, best_accel_hz = f;
        }
        emit(std::move(r), gi);
      }
    }
    for (std::size_t gi = 0; gi < grid.size(); ++gi) rep.solved += converged_at[gi] > 0;
    const hbm::Excitation level_e = to_excitation(spec.kind, level);
    hbm::HarmonicBalance hb_report(system, options);  // the solves of the refinements below
    // Resonance between grid points: each curve's own peak, refined (curve_peak), when stable and
    // at least the grid value. A curve that stopped at the amplitude limit has an unbounded
    // resonance: its last point is a lower bound and is reported as one.
    for (const CurveTask& t : curves) {
      if (t.level != l || t.curve.points.empty() || f_lo == f_hi) continue;
      if (t.curve.status == hbm::CurveStatus::AmplitudeLimit) {
        const hbm::Point& last = t.curve.points.back();
        rep.peak_unbounded = true;
        if (!rep.unbounded_near_hz) rep.unbounded_near_hz = last.frequency_hz;
        if (last.converged() && (!rep.peak_value || last.transmissibility() > *rep.peak_value))
          rep.peak_hz = last.frequency_hz, rep.peak_value = last.transmissibility(),
          rep.peak_z_m = last.first_harmonic_amplitude();
        if (last.converged() && last.peak_acceleration_ratio > best_accel)  // a lower bound, as the peak
          best_accel = last.peak_acceleration_ratio, best_accel_hz = last.frequency_hz;
        continue;
      }
      const hbm::Point p = curve_peak(hb_report, level_e, t.curve);
      if (!p.converged() || p.stability != hbm::Stability::Stable) continue;
      if (!rep.peak_value || p.transmissibility() >= *rep.peak_value * (1.0 - 1e-9)) {
        rep.peak_hz = p.frequency_hz, rep.peak_value = p.transmissibility();
        rep.peak_z_m = p.first_harmonic_amplitude();
        rep.peak_refined = true;
      }
      if (p.peak_acceleration_ratio > best_accel)
        best_accel = p.peak_acceleration_ratio, best_accel_hz = p.frequency_hz;
    }
    if (rep.peak_hz && !rep.peak_unbounded) rep.peak_at_grid_end = *rep.peak_hz <= f_lo || *rep.peak_hz >= f_hi;
    // Isolation onset, from the solved rows only: the last grid frequency with a converged |T| >= 1
    // must be followed by a solved one (else whether and where |T| falls below 1 is not known);
    // then refined to |T| = 1 along the curves between the two.
    if (spec.kind != ExcitationKind::Force) {
      const auto max_t = [&](std::size_t gi) {
        double t = -1.0;
        for (const Candidate& d : cands[gi])
          if (d.converged) t = std::max(t, d.crossing->result.transmissibility());
        return t;
      };
      std::size_t last = order.size();  // position in `order` of the last |T| >= 1
      for (std::size_t k = 0; k < order.size(); ++k)
        if (max_t(order[k]) >= 1.0) last = k;
      if (last == order.size()) {
        std::size_t first = 0;
        while (first < order.size() && converged_at[order[first]] == 0) ++first;
        if (first < order.size()) {
          rep.isolation_onset_hz = grid[order[first]];
          rep.isolation_at_start = first == 0;
        }
      } else if (last + 1 < order.size() && converged_at[order[last + 1]] > 0) {
        const double f0 = grid[order[last]], f1 = grid[order[last + 1]];
        double onset = kNaN;
        for (const CurveTask& t : curves)
          if (t.level == l && std::isnan(onset)) onset = curve_onset(hb_report, level_e, t.curve, f0, f1);
        rep.onset_refined = std::isfinite(onset);
        rep.isolation_onset_hz = std::isfinite(onset) ? onset : f1;
      } else if (last + 1 < order.size()) {
        rep.isolation_unknown_above_hz = grid[order[last]];
      }
    }
    for (const CurveTask& t : curves) {
      if (t.level != l) continue;
      const hbm::Curve& cv = t.curve;
      std::string line = fmt::format("continuation {}: {}, {} points", f_lo == f_hi ? "(one frequency, solved directly)" : (t.up ? "up" : "down"),
                                     hbm::to_string(cv.status), cv.points.size());
      if (!cv.points.empty() && cv.status != hbm::CurveStatus::Completed && f_lo != f_hi)
        line += fmt::format(" (reached {:.5g} Hz{})", cv.points.back().frequency_hz,
                            settings.up && settings.down ? "" : "; --direction both traces the rest from the other end");
      if (!cv.folds.empty()) {
        line += "; folds at";
        for (std::size_t i = 0; i < cv.folds.size(); ++i)
          line += fmt::format("{} {:.6g} Hz{}", i ? "," : "", cv.folds[i].frequency_hz, cv.folds[i].located ? "" : " (corner)");
      }
      rep.notes.push_back(line);
    }
    if (best_accel > 0.0 && spec.kind == ExcitationKind::BaseAcceleration)
      rep.peak_accel_m_per_s2 = best_accel * level, rep.peak_accel_hz = best_accel_hz;
    if (best_accel > 0.0)
      rep.notes.push_back(fmt::format("largest peak acceleration ratio {} {:.6g}{} at {:.6g} Hz ({})",
                                      spec.kind == ExcitationKind::Force ? "max|x''|/F" : "max|x''|/max|y''|",
                                      best_accel, spec.kind == ExcitationKind::Force ? " m/s² per N" : "",
                                      best_accel_hz,
                                      rep.peak_unbounded ? "stable solutions; unbounded: a lower bound"
                                                         : "stable solutions: the grid rows and the refined "
                                                           "resonance"));
    const std::string several = bands(grid, order, [&](std::size_t gi) { return converged_at[gi] > 1; });
    if (!several.empty()) rep.notes.push_back("several solutions (a fold) at " + several);
    const std::string failed = bands(grid, order, [&](std::size_t gi) { return failed_at[gi] > 0; });
    if (!failed.empty()) rep.notes.push_back("NOT converged or not reached at " + failed);
    out.reports.push_back(std::move(rep));
  }
  return out;
}

}  // namespace wri::app::sweep
