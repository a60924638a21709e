// The NLopt fit of a Masing model through the iterative solver, and the effect loop of system
// tests (frf_fit.hpp, docs/frf_fit.md). This is the one file that talks to NLopt.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/core.h>
#include <nlopt.hpp>

#include "wri/calibration/frf_fit.hpp"
#include "wri/core/numerics/nlopt_run.hpp"
#include "wri/core/input_error.hpp"
#include "wri/iterative/solver.hpp"

namespace wri::calibration::frf {

using namespace wri::iterative;  // the solver the fit runs through

namespace {
constexpr double kPi = 3.14159265358979323846;

/// The band points of the fitted levels, gathered once per fit.
struct Band {
  FrfLevel level;  // the level and its kind; frequencies and values in f, v
  std::vector<double> f, v;
};

/// Sum of squared relative errors over the bands and the number of points (an unconverged point
/// counts as a relative error of 1).
double sum_squares(const System& s, FrfKind kind, const std::vector<Band>& bands, std::size_t& count) {
  count = 0;
  double sum = 0.0;
  for (const Band& b : bands) count += b.f.size();
  try {
    const IterativeSolver solver(s, Definition::FirstHarmonic);
    for (const Band& b : bands) {
      const Excitation e = excitation_of(kind, b.level);  // the FrfLevel overload
      for (std::size_t i = 0; i < b.f.size(); ++i) {
        const PointResult p = solver.solve(e, b.f[i]);
        const double w = 2.0 * kPi * b.f[i];
        double best = 1.0, best_d = std::numeric_limits<double>::infinity();
        for (const Solution& x : p) {
          if (!x.converged()) continue;
          const double v = kind == FrfKind::Transmissibility ? x.transmissibility() : w * w * x.transmissibility();
          const double d = std::abs(std::log(v / b.v[i])) + (x.stable ? 0.0 : 1e3);
          if (d < best_d) {
            best_d = d;
            best = (v - b.v[i]) / b.v[i];
          }
        }
        sum += best * best;
      }
    }
  } catch (const std::invalid_argument&) {
    return static_cast<double>(count);  // a parameter set the solver refuses: as bad as no solution
  }
  return sum;
}

/// Parameter vector of a fit: x = [k_inf / k_ref, k_1 / k_ref .. k_N / k_ref, ln s, effects...],
/// k_ref the start's stuck stiffness and s scaling every slip displacement; each effect parameter
/// is its value over its upper bound (0 .. 1). Stiffnesses are linear so that an element may
/// vanish or grow from zero.
struct Packing {
  FrfModel base;  // slip displacements before scaling, reference frequency
  EffectSet effects;
  double k_ref = 0.0, mass = 0.0;
  double max_added_mass = 0.0, max_viscous = 0.0, max_floor = 0.0;
  std::size_t n_el = 0;

  std::size_t size() const { return 2 * n_el + 1 + effects.added_mass + effects.viscous + effects.loss_floor; }
  std::vector<double> pack(const FrfModel& m) const {
    std::vector<double> x;
    x.push_back(m.k_inf / k_ref);
    for (double k : m.element_k) x.push_back(k / k_ref);
    for (std::size_t j = 0; j < n_el; ++j)
      x.push_back(std::log(m.slip_displacement_m[j] / base.slip_displacement_m[j]));
    if (effects.added_mass) x.push_back(std::clamp(m.added_mass_kg / max_added_mass, 0.0, 1.0));
    if (effects.viscous) x.push_back(std::clamp(m.viscous_Ns_per_m / max_viscous, 0.0, 1.0));
    if (effects.loss_floor) x.push_back(std::clamp(m.loss_floor_N_per_m / max_floor, 0.0, 1.0));
    return x;
  }
  FrfModel unpack(const std::vector<double>& x) const {
    FrfModel m = base;
    std::size_t i = 0;
    m.k_inf = x[i++] * k_ref;
    for (std::size_t j = 0; j < n_el; ++j) m.element_k[j] = x[i++] * k_ref;
    for (std::size_t j = 0; j < n_el; ++j) m.slip_displacement_m[j] = base.slip_displacement_m[j] * std::exp(x[i++]);
    m.added_mass_kg = effects.added_mass ? x[i++] * max_added_mass : 0.0;
    m.viscous_Ns_per_m = effects.viscous ? x[i++] * max_viscous : 0.0;
    m.loss_floor_N_per_m = effects.loss_floor ? x[i++] * max_floor : 0.0;
    return m;
  }
};

struct Objective {
  const Packing* packing;
  const System* declared;
  FrfKind kind;
  const std::vector<Band>* bands;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  int evaluations = 0;
  const std::vector<double>* lower = nullptr;
  const std::vector<double>* upper = nullptr;
};

double evaluate(Objective* o, const std::vector<double>& x) {
  ++o->evaluations;
  const FrfModel m = o->packing->unpack(x);
  std::size_t n = 0;
  const double s = sum_squares(m.system(*o->declared), o->kind, *o->bands, n);
  const double f = n ? s / n : 0.0;
  if (f < o->best) {
    o->best = f;
    o->best_x = x;
  }
  return f;
}

/// Mean squared relative error; the gradient (when NLopt asks) by central differences of step
/// kFdStep in the scaled parameters, one-sided at a bound.
double objective(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* o = static_cast<Objective*>(data);
  const double f = evaluate(o, x);
  if (!grad.empty()) {
    constexpr double kFdStep = 1e-5;
    std::vector<double> y = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double h = kFdStep;
      const bool up_ok = x[i] + h <= (*o->upper)[i], down_ok = x[i] - h >= (*o->lower)[i];
      double fp = f, fm = f, span = 0.0;
      if (up_ok) {
        y[i] = x[i] + h;
        fp = evaluate(o, y);
        span += h;
      }
      if (down_ok) {
        y[i] = x[i] - h;
        fm = evaluate(o, y);
        span += h;
      }
      y[i] = x[i];
      grad[i] = span > 0.0 ? (fp - fm) / span : 0.0;
    }
  }
  return f;
}

/// Per-level resonance frequency and peak of a model against the measured ones, over each level's
/// whole measured band.
struct Diagnosis {
  std::vector<double> frequency_shift, peak_ratio;  ///< model/measured - 1, per level
  std::vector<double> measured_frequency;
};

Diagnosis diagnose(const FrfData& data, const System& s) {
  Diagnosis d;
  for (const FrfLevel& lv : data.levels) {
    const ResonanceEstimate meas = estimate_resonance(lv, data.kind, s);
    FrfLevel model = lv;
    model.value = predict_level(s, data.kind, lv);
    bool ok = std::all_of(model.value.begin(), model.value.end(), [](double v) { return std::isfinite(v) && v > 0; });
    d.measured_frequency.push_back(meas.frequency_hz);
    if (!ok) {
      d.frequency_shift.push_back(std::numeric_limits<double>::quiet_NaN());
      d.peak_ratio.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const ResonanceEstimate mod = estimate_resonance(model, data.kind, s);
    d.frequency_shift.push_back(mod.frequency_hz / meas.frequency_hz - 1.0);
    d.peak_ratio.push_back(mod.peak / meas.peak - 1.0);
  }
  return d;
}

std::string percent_list(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += fmt::format("{}{:+.2f}%", s.empty() ? "" : ", ", 100.0 * x);
  return s;
}

std::string evidence_of(const std::string& effect, const Diagnosis& d) {
  double mean = 0.0, sd = 0.0;
  std::size_t n = 0;
  for (double x : d.frequency_shift)
    if (std::isfinite(x)) mean += x, ++n;
  mean = n ? mean / n : 0.0;
  for (double x : d.frequency_shift)
    if (std::isfinite(x)) sd += (x - mean) * (x - mean);
  sd = n > 1 ? std::sqrt(sd / (n - 1)) : 0.0;
  if (effect == "added_mass")
    return fmt::format(
        "baseline resonance frequency against measured, per level: {} (mean {:+.2f}%, spread "
        "{:.2f}%); a mass the test set-up adds (§6.2.6) moves every level's resonance and the mass "
        "line above it",
        percent_list(d.frequency_shift), 100.0 * mean, 100.0 * sd);
  if (effect == "viscous")
    return fmt::format(
        "baseline peak height against measured, per level (resonances {}): {}: a loss growing "
        "with frequency is a dashpot",
        [&] {
          std::string s;
          for (double f : d.measured_frequency) s += fmt::format("{}{:.4g} Hz", s.empty() ? "" : ", ", f);
          return s;
        }(),
        percent_list(d.peak_ratio));
  return fmt::format(
      "baseline peak height against measured, per level from the lowest: {}: a peak too high where "
      "friction dissipates little is a loss floor",
      percent_list(d.peak_ratio));
}

/// Squared relative errors of the held-out points (unconverged: 1), in a fixed order.
std::vector<double> point_squares(const std::vector<LevelError>& e, const std::vector<std::size_t>& which) {
  std::vector<double> out;
  for (std::size_t l : which)
    for (double r : e[l].relative_error) out.push_back(std::isfinite(r) ? r * r : 1.0);
  return out;
}

/// Paired t (engine.hpp) of the per-point squared errors before and after.
double paired_t_of(const std::vector<double>& before, const std::vector<double>& after) {
  const std::size_t n = std::min(before.size(), after.size());
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = before[i] - after[i];
  return paired_t(d);
}

}  // namespace

// ------------------------------------------------------------------------------------ fit
FitResult fit(const FrfData& data, const System& declared, const std::vector<std::size_t>& fit_levels,
              const FrfModel& start, const EffectSet& effects, const FitOptions& options) {
  if (fit_levels.empty()) throw std::invalid_argument("frf::fit: no level to fit");
  std::vector<Band> bands;
  for (std::size_t l : fit_levels) {
    if (l >= data.levels.size()) throw std::invalid_argument("frf::fit: level index out of range");
    const FrfLevel& lv = data.levels[l];
    Band b;
    b.level.level = lv.level;
    b.level.base_acceleration = lv.base_acceleration;
    for (std::size_t i : error_band(lv, data.kind, options.band_fraction)) {
      b.f.push_back(lv.frequency_hz[i]);
      b.v.push_back(lv.value[i]);
    }
    bands.push_back(std::move(b));
  }
  Packing pk;
  pk.base = start;
  pk.effects = effects;
  pk.n_el = start.element_k.size();
  pk.k_ref = start.k_inf + std::accumulate(start.element_k.begin(), start.element_k.end(), 0.0);
  pk.mass = declared.mass_kg;
  pk.max_added_mass = declared.mass_kg;                                                      // up to doubling the mass
  pk.max_viscous = 0.2 * 2.0 * std::sqrt(declared.isolators * pk.k_ref * declared.mass_kg);  // 20 % of critical
  pk.max_floor = 0.2 * pk.k_ref;                                                             // k''_0 up to 0.2 k_stick
  if (pk.max_viscous <= 0.0 || !std::isfinite(pk.max_viscous)) pk.max_viscous = 1.0;

  std::vector<double> x = pk.pack(start);
  const std::size_t n = pk.size();
  std::vector<double> lo(n), hi(n), step(n);
  std::size_t i = 0;
  lo[i] = 1e-4, hi[i] = 3.0, step[i++] = 0.02;
  for (std::size_t j = 0; j < pk.n_el; ++j) lo[i] = 0.0, hi[i] = 3.0, step[i++] = 0.05;
  for (std::size_t j = 0; j < pk.n_el; ++j) lo[i] = std::log(0.2), hi[i] = std::log(5.0), step[i++] = 0.2;
  for (; i < n; ++i) lo[i] = 0.0, hi[i] = 1.0, step[i] = 0.05;
  for (std::size_t k = 0; k < n; ++k) x[k] = std::clamp(x[k], lo[k], hi[k]);

  Objective obj{&pk, &declared, data.kind, &bands, std::numeric_limits<double>::infinity(), {}, 0, &lo, &hi};
  FitResult r;
  // BOBYQA's trust region shrinks to the scale of the first valley it meets; restarting it from
  // the best point with the initial steps again lets it leave a narrow one. Restarts stop when one
  // improves the objective by less than 1 % or the evaluation budget is spent.
  constexpr int kMaxRestarts = 8;
  double previous = std::numeric_limits<double>::infinity();
  for (int round = 0; round < kMaxRestarts && obj.evaluations < options.max_evaluations; ++round) {
    nlopt::opt opt(round % 2 == 0 ? nlopt::LN_BOBYQA : nlopt::LD_SLSQP, static_cast<unsigned>(n));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_initial_step(step);
    opt.set_maxeval(options.max_evaluations - obj.evaluations);
    opt.set_ftol_rel(options.relative_tolerance);
    opt.set_min_objective(objective, &obj);
    if (!obj.best_x.empty()) x = obj.best_x;
    r.status = numerics::run_nlopt(opt, x).text();
    if (!(obj.best < 0.999 * previous)) break;
    previous = obj.best;
  }
  if (obj.best_x.empty()) obj.best_x = x;
  r.model = pk.unpack(obj.best_x);
  r.error = std::sqrt(std::max(obj.best, 0.0));
  r.evaluations = obj.evaluations;
  return r;
}

// ------------------------------------------------------------------------------------ the loop
namespace {

/// The splits of the levels (SystemOptions::held_out, SystemResult::fold_scheme).
std::vector<FrfFold> make_folds(std::size_t levels, std::vector<std::size_t> given, std::string& scheme) {
  std::vector<FrfFold> folds;
  if (!given.empty()) {
    std::sort(given.begin(), given.end());
    given.erase(std::unique(given.begin(), given.end()), given.end());
    FrfFold f;
    for (std::size_t h : given)
      if (h >= levels)
        throw std::invalid_argument(fmt::format("held-out level index {} out of range ({} levels)", h, levels));
    f.held_out = given;
    for (std::size_t l = 0; l < levels; ++l)
      if (!std::binary_search(given.begin(), given.end(), l)) f.fitted.push_back(l);
    if (f.fitted.empty()) throw std::invalid_argument("every level is held out: nothing left to fit");
    scheme = "given split";
    folds.push_back(std::move(f));
  } else if (levels == 1) {
    scheme = "in-sample";
    folds.push_back({{0}, {}, 0.0, 0.0});
  } else if (levels == 2) {
    // One fold: a fit on one level has one eq. 6.5 point, and two folds would give a sign test of
    // two - no evidence; the higher level is predicted (extrapolation to a larger excitation, the
    // direction a design uses).
    scheme = "one direction";
    folds.push_back({{0}, {1}, 0.0, 0.0});
  } else {
    scheme = "leave-one-level-out";
    for (std::size_t h = 0; h < levels; ++h) {
      FrfFold f;
      for (std::size_t l = 0; l < levels; ++l) (l == h ? f.held_out : f.fitted).push_back(l);
      folds.push_back(std::move(f));
    }
  }
  return folds;
}

/// The levels a fold is scored on: its held-out ones, else (in-sample) its fitted ones.
const std::vector<std::size_t>& scored_of(const FrfFold& f) { return f.held_out.empty() ? f.fitted : f.held_out; }

/// A fit and every level's errors by its model.
struct FoldState {
  FitResult fit;
  std::vector<LevelError> levels;
  FrfModel seed;  ///< the fold's §7.3 seed
};

/// The Masing baseline on `fitted`: the §7.3 seed from their eq. 6.5 estimates and a second start,
/// the same slip displacements with equal element stiffnesses (the seed's stuck stiffness shared
/// out): the fit has many parameters for few levels, so of two local minima the better in-sample
/// one is kept.
FitResult baseline_fit(const FrfData& data, const System& declared, const std::vector<std::size_t>& fitted,
                       const std::vector<ResonanceEstimate>& all_estimates, const FitOptions& options,
                       FrfModel* seed_out, std::string* note) {
  std::vector<ResonanceEstimate> estimates;
  for (std::size_t l : fitted) estimates.push_back(all_estimates[l]);
  const FrfModel seed = seed_model(estimates, options.elements, note);
  if (seed_out) *seed_out = seed;
  FitResult best = fit(data, declared, fitted, seed, {}, options);
  FrfModel alt = seed;
  const double total = std::accumulate(alt.element_k.begin(), alt.element_k.end(), 0.0);
  for (double& k : alt.element_k) k = total / alt.element_k.size();
  const FitResult second = fit(data, declared, fitted, alt, {}, options);
  if (second.error < best.error) best = second;
  return best;
}

/// Pooled RMS relative error over the scored points of every fold (`deciding`: but extrapolated ones).
double pooled_error(const std::vector<FrfFold>& folds, const std::vector<FoldState>& st, bool deciding = false) {
  std::vector<LevelError> all;
  for (std::size_t f = 0; f < folds.size(); ++f)
    if (!(deciding && folds[f].extrapolated))
      for (std::size_t l : scored_of(folds[f])) all.push_back(st[f].levels[l]);
  return rms_error(all);
}

double fold_error(const FrfFold& fold, const FoldState& st) {
  std::vector<LevelError> e;
  for (std::size_t l : scored_of(fold)) e.push_back(st.levels[l]);
  return rms_error(e);
}

/// Squared relative errors of the scored points of every fold (unconverged: 1), in a fixed order.
std::vector<double> pooled_squares(const std::vector<FrfFold>& folds, const std::vector<FoldState>& st) {
  std::vector<double> out;
  for (std::size_t f = 0; f < folds.size(); ++f) {
    if (folds[f].extrapolated) continue;
    const std::vector<double> p = point_squares(st[f].levels, scored_of(folds[f]));
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

/// Every level's errors as the result reports them: a held-out level's from the fold that held it
/// out, the others' (one split) from the one fold.
std::vector<LevelError> per_level(const std::vector<FrfFold>& folds, const std::vector<FoldState>& st, std::size_t L) {
  std::vector<LevelError> out = st.front().levels;
  for (std::size_t f = 0; f < folds.size(); ++f)
    for (std::size_t l : folds[f].held_out) {
      out[l] = st[f].levels[l];
      out[l].held_out = true;
    }
  out.resize(L);
  return out;
}

EffectSet with_effect(EffectSet e, const std::string& name) {
  if (name == "added_mass") e.added_mass = true;
  if (name == "viscous") e.viscous = true;
  if (name == "loss_floor") e.loss_floor = true;
  return e;
}

}  // namespace

}  // namespace wri::calibration::frf

namespace wri::calibration {

SystemResult calibrate(const frf::FrfData& data, const System& declared, const CalibrationOptions& all_options,
                       const Progress& progress) {
  using namespace frf;
  const SystemOptions& options = all_options.system;
  const auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  declared.validate();
  SystemResult res;
  res.band_fraction = options.fit.band_fraction;
  res.kind = data.kind;
  const std::size_t L = data.levels.size();
  if (L == 0) throw InputError("no level in the frequency response data");
  for (const FrfLevel& lv : data.levels) res.estimates.push_back(estimate_resonance(lv, data.kind, declared));

  std::vector<FrfFold> folds = make_folds(L, options.held_out, res.fold_scheme);
  const bool loo = res.fold_scheme == "leave-one-level-out";
  const std::size_t F = folds.size();
  std::size_t deciding = F;
  if (loo)
    for (FrfFold& f : folds) {
      double z_fit = 0.0;
      for (std::size_t l : f.fitted) z_fit = std::max(z_fit, res.estimates[l].z_m);
      f.extrapolated = res.estimates[f.held_out.front()].z_m > z_fit;
      deciding -= f.extrapolated;
    }
  const auto level_list = [&](const std::vector<std::size_t>& idx) {
    std::string s;
    for (std::size_t l : idx) s += fmt::format("{}{:.4g}", s.empty() ? "" : ", ", data.levels[l].level);
    return s;
  };

  // Baselines: one per fold; with leave-one-level-out also one on every level (the delivered
  // baseline.json, the noise's residual, the diagnosis of the candidates).
  std::vector<FoldState> st(F);
  for (std::size_t f = 0; f < F; ++f) {
    if (F > 1)
      say(fmt::format("fold {}/{}: fitting the Masing baseline on levels {}, predicting {}", f + 1, F,
                      level_list(folds[f].fitted), level_list(folds[f].held_out)));
    else
      say("fitting the Masing baseline");
    st[f].fit = baseline_fit(data, declared, folds[f].fitted, res.estimates, options.fit, &st[f].seed,
                             F == 1 ? &res.seed_note : nullptr);
    if (F == 1) res.seed = st[f].seed;
    st[f].levels = level_errors(data, st[f].fit.model.system(declared), options.fit.band_fraction, folds[f].held_out);
  }
  std::vector<std::size_t> all(L);
  std::iota(all.begin(), all.end(), 0);
  if (loo) {
    say("fitting the Masing baseline on every level");
    res.baseline = baseline_fit(data, declared, all, res.estimates, options.fit, &res.seed, &res.seed_note);
    res.fit_levels = all;
    res.held_out = all;
  } else {
    res.baseline = st.front().fit;
    res.fit_levels = folds.front().fitted;
    res.held_out = folds.front().held_out;
  }
  res.baseline_levels = per_level(folds, st, L);
  res.baseline_error = pooled_error(folds, st);
  res.decision_baseline_error = pooled_error(folds, st, true);
  for (std::size_t f = 0; f < F; ++f) folds[f].baseline_error = fold_error(folds[f], st[f]);
  // Noise: measured from the curves' roughness (estimate_noise), never from the model's misfit.
  res.noise = estimate_noise(data);
  say(fmt::format("baseline: held-out RMS relative error {:.3g} % ({})", 100.0 * res.baseline_error, res.fold_scheme));

  FitResult current_all = res.baseline;  // with leave-one-level-out: the fit on every level
  double current_error = res.decision_baseline_error;
  EffectSet active;
  std::vector<std::string> remaining = effect_names(FrontEnd::System);
  const double threshold = std::max(options.rules.noise_margin * res.noise, options.error_floor);
  const double margin = options.fold_margin * std::max(res.noise, options.error_floor);
  while (!remaining.empty()) {
    if (res.effects.size() >= static_cast<std::size_t>(std::max(options.rules.max_effects, 0))) {
      for (const std::string& name : remaining)
        res.rejected.push_back(
            {name, fmt::format("max_effects ({}) was reached", options.rules.max_effects), RejectionKind::Superseded});
      break;
    }
    const Diagnosis diag = diagnose(data, (loo ? current_all : st.front().fit).model.system(declared));
    struct Trial {
      std::string name;
      std::vector<FoldState> st;
      std::vector<double> fold_error;
      double error = 0.0, t = 0.0, drop = 0.0;
      std::size_t improved = 0;
    };
    std::vector<Trial> trials;
    for (const std::string& name : remaining) {
      const EffectSet e = with_effect(active, name);
      say("trying effect " + name);
      Trial t;
      t.name = name;
      t.st.resize(F);
      for (std::size_t f = 0; f < F; ++f) {
        // Two starts, the better in-sample kept: the fold's current model (the effect from zero)
        // and its seed; a mass the current model has absorbed into stiffer elements can hold the
        // first at zero.
        t.st[f].fit = fit(data, declared, folds[f].fitted, st[f].fit.model, e, options.fit);
        t.st[f].seed = st[f].seed;
        FrfModel from_seed = st[f].seed;
        const FrfModel& cur = st[f].fit.model;
        from_seed.added_mass_kg = cur.added_mass_kg, from_seed.viscous_Ns_per_m = cur.viscous_Ns_per_m;
        from_seed.loss_floor_N_per_m = cur.loss_floor_N_per_m;
        const FitResult second = fit(data, declared, folds[f].fitted, from_seed, e, options.fit);
        if (second.error < t.st[f].fit.error) t.st[f].fit = second;
        t.st[f].levels =
            level_errors(data, t.st[f].fit.model.system(declared), options.fit.band_fraction, folds[f].held_out);
        t.fold_error.push_back(fold_error(folds[f], t.st[f]));
      }
      trials.push_back(std::move(t));
    }
    const auto score = [&](Trial& t) {
      t.improved = 0;
      for (std::size_t f = 0; f < F; ++f)
        if (!folds[f].extrapolated && t.fold_error[f] < fold_error(folds[f], st[f])) ++t.improved;
      t.error = pooled_error(folds, t.st, true);
      t.drop = current_error - t.error;
      t.t = paired_t_of(pooled_squares(folds, st), pooled_squares(folds, t.st));
    };
    for (Trial& t : trials) score(t);
    auto best = std::min_element(trials.begin(), trials.end(),
                                 [](const Trial& a, const Trial& b) { return a.error < b.error; });
    {
      // A control: the model without the new effect refitted from the best candidate's isolator.
      // A candidate's other start may only have led the optimiser out of a poor local minimum of
      // the fold; where the control fits the fold's levels better than the current model, it
      // becomes the current model (a better fit without the effect), and the candidates are scored
      // again against it.
      bool changed = false;
      for (std::size_t f = 0; f < F; ++f) {
        FrfModel start = best->st[f].fit.model;
        const EffectSet before = active;
        if (!before.added_mass) start.added_mass_kg = 0.0;
        if (!before.viscous) start.viscous_Ns_per_m = 0.0;
        if (!before.loss_floor) start.loss_floor_N_per_m = 0.0;
        const FitResult control = fit(data, declared, folds[f].fitted, start, active, options.fit);
        if (control.error < st[f].fit.error) {
          st[f].fit = control;
          st[f].levels =
              level_errors(data, control.model.system(declared), options.fit.band_fraction, folds[f].held_out);
          changed = true;
        }
      }
      if (changed) {
        current_error = pooled_error(folds, st, true);
        if (res.effects.empty()) {
          res.baseline_levels = per_level(folds, st, L);
          res.baseline_error = pooled_error(folds, st);
          say(
              fmt::format("baseline refitted from the candidates' starts (a better fit of its own levels): held-out "
                          "error {:.3g} %",
                          100.0 * res.baseline_error));
          res.decision_baseline_error = current_error;
          for (std::size_t f = 0; f < F; ++f) folds[f].baseline_error = fold_error(folds[f], st[f]);
        }
        for (Trial& t : trials) score(t);
        best = std::min_element(trials.begin(), trials.end(),
                                [](const Trial& a, const Trial& b) { return a.error < b.error; });
      }
    }
    const double gain = relative_gain(current_error, best->error);
    const bool above_noise = current_error > threshold;
    const auto significant = [&](const Trial& t) {
      return loo ? t.improved == deciding && t.drop >= margin : t.t >= options.rules.t_threshold;
    };
    const auto statistic = [&](const Trial& t) {
      return loo ? t.drop / std::max(res.noise, options.error_floor) : t.t;
    };
    const auto fold_text = [&](const Trial& t) {
      std::string s;
      for (std::size_t f = 0; f < F; ++f)
        s += fmt::format("{}{:.3g}%->{:.3g}%{}", s.empty() ? "" : ", ", 100.0 * fold_error(folds[f], st[f]),
                         100.0 * t.fold_error[f], folds[f].extrapolated ? " (extrapolated, not counted)" : "");
      return s;
    };
    if (above_noise && gain >= options.rules.min_relative_gain && significant(*best)) {
      Effect eff;
      eff.name = best->name;
      eff.evidence =
          evidence_of(best->name, diag) +
          (loo ? fmt::format(
                     "; held-out RMS error {:.3g}% -> {:.3g}% over {} deciding folds, falling in every one ({}), "
                     "by {:.3g}% >= {} x max(noise, floor) = {:.3g}%",
                     100.0 * current_error, 100.0 * best->error, deciding, fold_text(*best), 100.0 * best->drop,
                     options.fold_margin, 100.0 * margin)
               : fmt::format("; held-out RMS error {:.3g}% -> {:.3g}% (paired t = {:.1f})", 100.0 * current_error,
                             100.0 * best->error, best->t));
      active = with_effect(active, best->name);
      const FrfModel& m = best->st.front().fit.model;
      if (best->name == "added_mass")
        eff.parameters["mass_kg"] = m.added_mass_kg;
      else if (best->name == "viscous")
        eff.parameters["viscous_Ns_per_m"] = m.viscous_Ns_per_m;
      else  // what model.json carries: the structural loss of one isolator (isolator.structural_loss_N_per_m)
        eff.parameters["structural_loss_N_per_m"] = m.loss_floor_N_per_m;
      if (loo) {
        // the parameters of the fit on every level (the folds' differ by what each level adds)
        say("refitting " + best->name + " on every level");
        current_all = fit(data, declared, all, current_all.model, active, options.fit);
        const FrfModel& a = current_all.model;
        if (best->name == "added_mass") eff.parameters["mass_kg"] = a.added_mass_kg;
        if (best->name == "viscous") eff.parameters["viscous_Ns_per_m"] = a.viscous_Ns_per_m;
        if (best->name == "loss_floor") eff.parameters["structural_loss_N_per_m"] = a.loss_floor_N_per_m;
      }
      eff.error_after = best->error;
      eff.statistic = statistic(*best);
      res.effects.push_back(std::move(eff));
      say(fmt::format("added {}: held-out error {:.3g} %", best->name, 100.0 * best->error));
      st = best->st;
      current_error = best->error;
      remaining.erase(std::find(remaining.begin(), remaining.end(), best->name));
      continue;
    }
    for (const Trial& t : trials) {
      Rejected r;
      r.name = t.name;
      r.error_after = t.error;
      r.statistic = statistic(t);
      const double g = relative_gain(current_error, t.error);
      if (!above_noise) {
        r.kind = RejectionKind::WithinNoise;
        r.reason = fmt::format(
            "the held-out error {:.3g}% is already within what noise ({:.3g}% x {}) and the "
            "first-harmonic description ({:.3g}%) explain",
            100.0 * current_error, 100.0 * res.noise, options.rules.noise_margin, 100.0 * options.error_floor);
      } else if (g < options.rules.min_relative_gain) {
        r.reason =
            fmt::format("held-out error {:.3g}% -> {:.3g}%: a gain of {:.1f}% < the {:.0f}% required",
                        100.0 * current_error, 100.0 * t.error, 100.0 * g, 100.0 * options.rules.min_relative_gain);
      } else if (loo && t.improved < deciding) {
        r.reason = fmt::format("held-out error {:.3g}% -> {:.3g}%, but it falls in only {} of {} deciding folds ({})",
                               100.0 * current_error, 100.0 * t.error, t.improved, deciding, fold_text(t));
      } else if (loo && t.drop < margin) {
        r.reason = fmt::format(
            "held-out error {:.3g}% -> {:.3g}% in every fold, but the drop {:.3g}% is less than {} x max(noise, "
            "floor) = {:.3g}%",
            100.0 * current_error, 100.0 * t.error, 100.0 * t.drop, options.fold_margin, 100.0 * margin);
      } else if (!loo && t.t < options.rules.t_threshold) {
        r.reason = fmt::format(
            "held-out error {:.3g}% -> {:.3g}%, but the paired t = {:.2f} < {} (noise could "
            "explain it)",
            100.0 * current_error, 100.0 * t.error, t.t, options.rules.t_threshold);
      } else {
        r.kind = RejectionKind::Superseded;
        r.reason =
            fmt::format("another effect ({}) explained the residual better; then none improved enough", best->name);
      }
      res.rejected.push_back(std::move(r));
    }
    break;
  }
  res.final_levels = per_level(folds, st, L);
  res.final_error = pooled_error(folds, st);
  res.decision_final_error = current_error;
  for (std::size_t f = 0; f < F; ++f) folds[f].final_error = fold_error(folds[f], st[f]);

  // The model delivered: the accepted effects refitted on every level.
  if (loo) {
    res.final_split = current_all;
    res.final_model = current_all.model;
  } else {
    res.final_split = st.front().fit;
    if (res.held_out.empty()) {
      res.final_model = res.final_split.model;
    } else {
      say("refitting on every level");
      res.final_model = fit(data, declared, all, res.final_split.model, active, options.fit).model;
    }
  }
  res.folds = std::move(folds);
  res.explained = res.decision_final_error <= res.explained_factor * res.noise;
  return res;
}

nlohmann::json SystemResult::summary_json() const {
  using frf::ResonanceEstimate;
  using nlohmann::json;
  json j;
  j["baseline_error"] = baseline_error;
  j["final_error"] = final_error;
  j["effects"] = effects_json(effects);
  j["rejected"] = rejected_json(rejected);
  j["error_definition"] =
      fmt::format("RMS relative error of the {} over {}, of the levels held out of the fit ({}), pooled over the folds",
                  frf::to_string(kind), frf::error_band_text(kind, band_fraction), fold_scheme);
  j["error_band"] = frf::error_band_text(kind, band_fraction);
  j["noise"] = noise;
  j["explained"] = explained;
  j["explained_rule"] = fmt::format("decision_final_error <= {} x noise", explained_factor);
  j["decision_baseline_error"] = decision_baseline_error;
  j["decision_final_error"] = decision_final_error;
  j["fold_scheme"] = fold_scheme;
  j["acceptance_rule"] =
      fold_scheme == "leave-one-level-out"
          ? "an effect is added when the held-out error of the deciding folds (all but the one extrapolated above the "
            "others' amplitudes) exceeds max(noise_margin x noise, error_floor), falls by at least min_relative_gain, "
            "falls in every deciding fold, and falls by at least fold_margin x max(noise, error_floor) pooled; "
            "statistic = that fall / max(noise, error_floor)"
          : "an effect is added when the held-out error exceeds max(noise_margin x noise, error_floor), falls by at "
            "least min_relative_gain, and the paired t of the per-point squared errors reaches t_threshold; "
            "statistic = that t";
  const auto level_values = [&](const std::vector<std::size_t>& idx) {
    json a = json::array();
    for (std::size_t l : idx) a.push_back(estimates[l].level);
    return a;
  };
  json fj = json::array();
  for (const FrfFold& f : folds)
    fj.push_back({{"fitted", level_values(f.fitted)},
                  {"held_out", level_values(f.held_out)},
                  {"baseline_error", f.baseline_error},
                  {"final_error", f.final_error},
                  {"extrapolated", f.extrapolated}});
  j["folds"] = fj;
  json lj = json::array();
  for (std::size_t l = 0; l < baseline_levels.size() && l < final_levels.size(); ++l)
    lj.push_back({{"level", baseline_levels[l].level},
                  {"held_out", baseline_levels[l].held_out},
                  {"points", baseline_levels[l].relative_error.size()},
                  {"baseline_error", baseline_levels[l].rms},
                  {"final_error", final_levels[l].rms}});
  j["level_errors"] = lj;
  j["fit_levels"] = level_values(fit_levels);
  j["held_out_levels"] = level_values(held_out);
  json est = json::array();
  for (const ResonanceEstimate& e : estimates)
    est.push_back({{"level", e.level},
                   {"resonance_hz", e.frequency_hz},
                   {"peak", e.peak},
                   {"k_storage_N_per_m", e.k_storage_N_per_m},
                   {"loss_factor", e.loss_factor},
                   {"z_m", e.z_m}});
  j["eq_6_5_estimates"] = est;
  j["seed"] = seed_note;
  return j;
}

}  // namespace wri::calibration
