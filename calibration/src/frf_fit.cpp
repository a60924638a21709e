// Learning an isolator model from system frequency responses (frf_fit.hpp, docs/frf_fit.md).
// This file holds reading, the eq. 6.5 estimates, the seed, prediction and the errors; the NLopt
// fit and the effect loop are in frf_fit_loop.cpp.
#include "wri/calibration/frf_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include <fmt/core.h>

#include "wri/calibration/identification.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/iterative/solver.hpp"

namespace wri::calibration::frf {

using namespace wri::iterative;  // the solver the fit runs through

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

const char* to_string(FrfKind kind) noexcept {
  return kind == FrfKind::Transmissibility ? "transmissibility" : "accelerance";
}

Excitation excitation_of(FrfKind kind, double level) noexcept {
  return kind == FrfKind::Transmissibility ? Excitation::base_displacement(level) : Excitation::force(level);
}

Excitation excitation_of(FrfKind kind, const FrfLevel& level) noexcept {
  if (kind == FrfKind::Transmissibility && level.base_acceleration) return Excitation::base_acceleration(level.level);
  return excitation_of(kind, level.level);
}

// ------------------------------------------------------------------------------------ reading
FrfData read_frf(const std::vector<std::string>& files, int min_points) {
  if (files.empty()) throw InputError("no frequency response file given");
  FrfData data;
  bool kind_set = false;
  std::string kind_file, accel_file;
  bool accel_set = false, data_accel = false;  // levels as base accelerations (level[g], base_accel)
  std::map<double, FrfLevel> by_level;         // merged over files; one level must come from one file
  for (const std::string& path : files) {
    // The header decides the kind; read it once without requirements to look.
    const io::CsvTable probe = io::read_csv(path, {"frequency"}, {});
    FrfKind kind;
    std::string level_col, value_col;
    if (probe.has("transmissibility")) {
      kind = FrfKind::Transmissibility;
      level_col = probe.has("base_accel") && !probe.has("level") ? "base_accel" : "level";
      value_col = "transmissibility";
    } else if (probe.has("accelerance")) {
      kind = FrfKind::Accelerance;
      level_col = "force";
      value_col = "accelerance";
    } else {
      throw InputError(
          fmt::format("{}:1: a system frequency response needs a 'transmissibility' column "
                      "(frequency_hz,level,transmissibility) or an 'accelerance' column "
                      "(frequency_hz,force_N,accelerance)",
                      path));
    }
    if (kind_set && kind != data.kind)
      throw InputError(fmt::format("{}:1: this file holds {} but {} holds {}; give files of one kind", path,
                                   to_string(kind), kind_file, to_string(data.kind)));
    kind_set = true;
    kind_file = path;
    data.kind = kind;
    std::vector<std::string> numeric{"frequency", level_col, value_col};
    if (probe.has("phase")) numeric.push_back("phase");
    const io::CsvTable t = io::read_csv(path, {"frequency", level_col, value_col}, numeric);
    const auto& f = t.column("frequency");
    const auto& lv = t.column(level_col);
    const auto& v = t.column(value_col);
    const bool accel = kind == FrfKind::Transmissibility && lv.dimension == io::Dimension::Acceleration;
    if (accel_set && accel != data_accel)
      throw InputError(
          fmt::format("{}:1:{}: this file gives its levels as base {} but {} as base {}; give files "
                      "of one kind",
                      path, lv.index + 1, accel ? "accelerations" : "displacements", accel_file,
                      data_accel ? "accelerations" : "displacements"));
    if (!accel_set) accel_file = path;
    accel_set = true;
    data_accel = accel;
    for (std::size_t r = 0; r < t.rows(); ++r) {
      const int line = t.lines[r];
      if (!(f.values[r] > 0.0))
        throw InputError(fmt::format("{}:{}:{}: frequency must be > 0, got {}", path, line, f.index + 1, f.text[r]));
      if (!(lv.values[r] > 0.0))
        throw InputError(fmt::format("{}:{}:{}: {} must be > 0, got {}", path, line, lv.index + 1,
                                     kind == FrfKind::Transmissibility
                                         ? (accel ? "the base acceleration (level)" : "the base amplitude (level)")
                                         : "the force",
                                     lv.text[r]));
      if (kind == FrfKind::Transmissibility && !accel && lv.values[r] > 1.0)
        throw InputError(
            fmt::format("{}:{}:{}: base amplitude {} m is larger than any isolator test drives; if the "
                        "column is in mm write its header as 'level[mm]'",
                        path, line, lv.index + 1, lv.text[r]));
      if (!(v.values[r] > 0.0))
        throw InputError(
            fmt::format("{}:{}:{}: {} must be > 0, got {}", path, line, v.index + 1, value_col, v.text[r]));
      const double level = lv.values[r];
      auto it = by_level.find(level);
      if (it == by_level.end()) {
        FrfLevel fl;
        fl.level = level;
        fl.base_acceleration = accel;
        fl.file = path;
        it = by_level.emplace(level, std::move(fl)).first;
      } else if (it->second.file != path) {
        throw InputError(fmt::format("{}:{}:{}: level {} is also in {}; give each level in one file", path, line,
                                     lv.index + 1, lv.text[r], it->second.file));
      }
      FrfLevel& fl = it->second;
      if (!fl.frequency_hz.empty() && !(f.values[r] > fl.frequency_hz.back()))
        throw InputError(
            fmt::format("{}:{}:{}: frequencies must increase strictly within a level ({} Hz after {} Hz "
                        "at line {} for level {})",
                        path, line, f.index + 1, f.text[r], fl.frequency_hz.back(), fl.lines.back(), lv.text[r]));
      fl.frequency_hz.push_back(f.values[r]);
      fl.value.push_back(v.values[r]);
      fl.lines.push_back(line);
    }
    data.files.push_back(path);
  }
  std::vector<FrfLevel> levels;
  for (auto& [level, fl] : by_level) levels.push_back(std::move(fl));
  std::vector<std::string> sources = data.files;
  return make_frf(data.kind, std::move(levels), std::move(sources), min_points);
}

FrfData make_frf(FrfKind kind, std::vector<FrfLevel> levels, std::vector<std::string> files, int min_points) {
  FrfData data;
  data.kind = kind;
  data.files = std::move(files);
  if (levels.empty()) throw InputError("no level in the frequency response data");
  const char* value_name = kind == FrfKind::Transmissibility ? "transmissibility" : "accelerance";
  for (FrfLevel& fl : levels) {
    if (fl.lines.empty())
      for (std::size_t i = 0; i < fl.value.size(); ++i) fl.lines.push_back(static_cast<int>(i) + 1);
    if (fl.frequency_hz.size() != fl.value.size() || fl.lines.size() != fl.value.size())
      throw InputError(fmt::format("{}: level {:g}: {} frequencies for {} values", fl.file, fl.level,
                                   fl.frequency_hz.size(), fl.value.size()));
    const int first = fl.lines.empty() ? 1 : fl.lines.front();
    if (!(fl.level > 0.0) || !std::isfinite(fl.level))
      throw InputError(
          fmt::format("{}:{}: {} must be > 0, got {}", fl.file, first,
                      kind == FrfKind::Transmissibility
                          ? (fl.base_acceleration ? "the base acceleration (level)" : "the base amplitude (level)")
                          : "the force",
                      fl.level));
    if (kind == FrfKind::Transmissibility && !fl.base_acceleration && fl.level > 1.0)
      throw InputError(fmt::format("{}:{}: base amplitude {:g} m is larger than any isolator test drives; give it in m",
                                   fl.file, first, fl.level));
    if (kind == FrfKind::Accelerance) fl.base_acceleration = false;
    for (std::size_t i = 0; i < fl.value.size(); ++i) {
      if (!(fl.frequency_hz[i] > 0.0) || !std::isfinite(fl.frequency_hz[i]))
        throw InputError(fmt::format("{}:{}: frequency must be > 0, got {}", fl.file, fl.lines[i], fl.frequency_hz[i]));
      if (i > 0 && !(fl.frequency_hz[i] > fl.frequency_hz[i - 1]))
        throw InputError(
            fmt::format("{}:{}: frequencies must increase strictly within a level ({} Hz after {} Hz at "
                        "line {} for level {:g})",
                        fl.file, fl.lines[i], fl.frequency_hz[i], fl.frequency_hz[i - 1], fl.lines[i - 1], fl.level));
      if (!(fl.value[i] > 0.0) || !std::isfinite(fl.value[i]))
        throw InputError(
            fmt::format("{}:{}: {} must be finite and > 0, got {}", fl.file, fl.lines[i], value_name, fl.value[i]));
    }
  }
  std::stable_sort(levels.begin(), levels.end(),
                   [](const FrfLevel& a, const FrfLevel& b) { return a.level < b.level; });
  for (std::size_t l = 1; l < levels.size(); ++l)
    if (levels[l].level == levels[l - 1].level)
      throw InputError(fmt::format("{}:{}: level {:g} is also given in {}; give each level once", levels[l].file,
                                   levels[l].lines.front(), levels[l].level, levels[l - 1].file));
  for (FrfLevel& fl : levels) {
    const double level = fl.level;
    if (static_cast<int>(fl.value.size()) < min_points)
      throw InputError(fmt::format("{}:{}: level {:g} has {} points; at least {} are needed to place its resonance",
                                   fl.file, fl.lines.front(), level, fl.value.size(), min_points));
    const auto peak = static_cast<std::size_t>(std::max_element(fl.value.begin(), fl.value.end()) - fl.value.begin());
    if (peak == 0 || peak + 1 == fl.value.size())
      throw InputError(
          fmt::format("{}:{}: level {:g}: the largest value is at the {} of the measured band ({:g} Hz), so "
                      "the resonance is not inside the data; measure past it on both sides",
                      fl.file, fl.lines[peak], level, peak == 0 ? "start" : "end", fl.frequency_hz[peak]));
    data.levels.push_back(std::move(fl));
  }
  return data;
}

// ------------------------------------------------------------------------------------ eq. 6.5
ResonanceEstimate estimate_resonance(const FrfLevel& lv, FrfKind kind, const System& system) {
  ResonanceEstimate e;
  e.level = lv.level;
  const auto i = static_cast<std::size_t>(std::max_element(lv.value.begin(), lv.value.end()) - lv.value.begin());
  e.frequency_hz = lv.frequency_hz[i];
  e.peak = lv.value[i];
  if (i > 0 && i + 1 < lv.value.size()) {
    // Parabola through the three points in (ln f, ln value): the peak between grid points.
    const double x0 = std::log(lv.frequency_hz[i - 1]), x1 = std::log(lv.frequency_hz[i]),
                 x2 = std::log(lv.frequency_hz[i + 1]);
    const double y0 = std::log(lv.value[i - 1]), y1 = std::log(lv.value[i]), y2 = std::log(lv.value[i + 1]);
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
    const double a = (d12 - d01) / (x2 - x0);  // second divided difference
    if (a < 0.0) {
      const double xv = 0.5 * (x0 + x1) - d01 / (2.0 * a);
      if (xv > x0 && xv < x2) {
        const double yv = y1 + d01 * (xv - x1) + a * (xv - x0) * (xv - x1);
        e.frequency_hz = std::exp(xv);
        e.peak = std::max(e.peak, std::exp(yv));
      }
    }
  }
  const double w = 2.0 * kPi * e.frequency_hz, m = system.mass_kg, n = system.isolators;
  e.k_storage_N_per_m = m * w * w / n;  // eq. 6.5: f_res = sqrt(n k_dyn / m) / 2 pi
  if (kind == FrfKind::Transmissibility) {
    // At n k' = m w^2: |T| = sqrt(1 + eta^2) / eta and Z = |T - 1| Y with the phase -90 deg - atan(eta).
    const double t2 = e.peak * e.peak - 1.0;
    e.loss_factor = t2 > 1e-4 ? 1.0 / std::sqrt(t2) : 100.0;
    const double y = lv.base_acceleration ? lv.level / (w * w) : lv.level;  // A = w^2 Y
    e.z_m = y * std::sqrt(std::max(t2, 1e-4));
  } else {
    // At n k' = m w^2: |X/F| = 1 / (eta m w^2), so |A/F| = 1 / (eta m).
    e.loss_factor = 1.0 / (m * e.peak);
    e.z_m = e.peak * lv.level / (w * w);
  }
  return e;
}

// ------------------------------------------------------------------------------------ model
MasingModel FrfModel::masing() const {
  std::vector<JenkinsElement> el;
  for (std::size_t j = 0; j < element_k.size(); ++j)
    if (element_k[j] > 0.0 && slip_displacement_m[j] > 0.0)
      el.push_back({element_k[j], element_k[j] * slip_displacement_m[j]});
  std::sort(el.begin(), el.end(), [](const JenkinsElement& a, const JenkinsElement& b) {
    return a.slip_displacement() < b.slip_displacement();
  });
  return MasingModel(k_inf, std::move(el));
}

System FrfModel::system(const System& declared) const {
  System s;
  s.name = declared.name;
  s.mass_kg = declared.mass_kg + added_mass_kg;
  s.isolators = declared.isolators;
  s.preload_m = declared.preload_m;
  s.viscous_Ns_per_m = declared.viscous_Ns_per_m + viscous_Ns_per_m;
  s.structural_loss_N_per_m = declared.structural_loss_N_per_m + declared.isolators * loss_floor_N_per_m;
  s.isolator = std::make_shared<MasingModel>(masing());
  return s;
}

nlohmann::json model_json(const FrfModel& model, const System& declared) {
  const MasingModel m = model.masing();
  nlohmann::json elements = nlohmann::json::array();
  for (const auto& e : m.elements()) elements.push_back({{"k", e.k}, {"slip_force", e.slip_force}});
  nlohmann::json j;
  j["mass_kg"] = declared.mass_kg;
  j["added_mass_kg"] = model.added_mass_kg;
  j["isolators"] = declared.isolators;
  j["viscous_Ns_per_m"] = declared.viscous_Ns_per_m + model.viscous_Ns_per_m;
  if (declared.structural_loss_N_per_m > 0.0) j["structural_loss_N_per_m"] = declared.structural_loss_N_per_m;
  j["preload_m"] = declared.preload_m;
  j["isolator"] = {{"model", "masing"}, {"k_inf", m.k_inf()}, {"elements", elements}};
  if (model.loss_floor_N_per_m > 0.0) j["isolator"]["structural_loss_N_per_m"] = model.loss_floor_N_per_m;
  return j;
}

// ------------------------------------------------------------------------------------ prediction
std::vector<double> predict_level(const System& system, FrfKind kind, const FrfLevel& level) {
  std::vector<double> out(level.frequency_hz.size(), kNaN);
  const IterativeSolver solver(system, Definition::FirstHarmonic);
  const Excitation e = excitation_of(kind, level);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double f = level.frequency_hz[i];
    const PointResult p = solver.solve(e, f);
    const double w = 2.0 * kPi * f;
    double best = kNaN, best_d = std::numeric_limits<double>::infinity();
    for (const Solution& s : p) {
      if (!s.converged()) continue;
      const double v = kind == FrfKind::Transmissibility ? s.transmissibility() : w * w * s.transmissibility();
      // Several solutions (a fold): the measured curve followed one branch; take the nearest, the
      // stable ones first.
      const double d = std::abs(std::log(v / level.value[i])) + (s.stable ? 0.0 : 1e3);
      if (d < best_d) {
        best_d = d;
        best = v;
      }
    }
    out[i] = best;
  }
  return out;
}

std::vector<std::size_t> band_points(const FrfLevel& level, double band_fraction) {
  const double peak = *std::max_element(level.value.begin(), level.value.end());
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < level.value.size(); ++i)
    if (level.value[i] >= band_fraction * peak) idx.push_back(i);
  return idx;
}

std::vector<std::size_t> error_band(const FrfLevel& level, FrfKind kind, double band_fraction) {
  std::vector<std::size_t> idx = band_points(level, band_fraction);
  if (kind != FrfKind::Accelerance) return idx;
  const auto peak =
      static_cast<std::size_t>(std::max_element(level.value.begin(), level.value.end()) - level.value.begin());
  for (std::size_t i = peak + 1; i < level.value.size(); ++i)
    if (std::find(idx.begin(), idx.end(), i) == idx.end()) idx.push_back(i);
  std::sort(idx.begin(), idx.end());
  return idx;
}

std::string error_band_text(FrfKind kind, double band_fraction) {
  if (kind == FrfKind::Accelerance)
    return fmt::format(
        "the resonance band (measured value >= {} x the level's peak) and every point above the resonance (the mass "
        "line, where an added mass shows)",
        band_fraction);
  return fmt::format("the resonance band (measured value >= {} x the level's peak)", band_fraction);
}

std::vector<LevelError> level_errors(const FrfData& data, const System& system, double band_fraction,
                                     const std::vector<std::size_t>& held_out) {
  std::vector<LevelError> out;
  for (std::size_t l = 0; l < data.levels.size(); ++l) {
    const FrfLevel& lv = data.levels[l];
    FrfLevel band;
    band.level = lv.level;
    band.base_acceleration = lv.base_acceleration;
    for (std::size_t i : error_band(lv, data.kind, band_fraction)) {
      band.frequency_hz.push_back(lv.frequency_hz[i]);
      band.value.push_back(lv.value[i]);
    }
    const std::vector<double> pred = predict_level(system, data.kind, band);
    LevelError e;
    e.level = lv.level;
    e.held_out = std::find(held_out.begin(), held_out.end(), l) != held_out.end();
    e.frequency_hz = band.frequency_hz;
    e.measured = band.value;
    e.predicted = pred;
    double s = 0.0;
    for (std::size_t i = 0; i < pred.size(); ++i) {
      const double r = std::isfinite(pred[i]) ? (pred[i] - band.value[i]) / band.value[i] : kNaN;
      e.relative_error.push_back(r);
      s += std::isfinite(r) ? r * r : 1.0;
    }
    e.rms = pred.empty() ? 0.0 : std::sqrt(s / pred.size());
    out.push_back(std::move(e));
  }
  return out;
}

double rms_error(const std::vector<LevelError>& levels) {
  double s = 0.0;
  std::size_t n = 0;
  for (const LevelError& e : levels)
    for (double r : e.relative_error) {
      s += std::isfinite(r) ? r * r : 1.0;
      ++n;
    }
  return n ? std::sqrt(s / n) : 0.0;
}

double estimate_noise(const FrfData& data) {
  std::vector<double> scaled;  // |residual| / its white-noise scale, every point
  for (const FrfLevel& lv : data.levels) {
    const std::size_t m = lv.value.size();
    if (m < 5) continue;
    for (std::size_t i = 2; i + 2 < m; ++i) {
      // the cubic through the two neighbours on each side (Lagrange, in ln f), evaluated at point i
      const std::size_t nb[4] = {i - 2, i - 1, i + 1, i + 2};
      const double x = std::log(lv.frequency_hz[i]);
      double predicted = 0.0, weights = 0.0;
      for (int a = 0; a < 4; ++a) {
        double w = 1.0;
        const double xa = std::log(lv.frequency_hz[nb[a]]);
        for (int b = 0; b < 4; ++b)
          if (b != a) {
            const double xb = std::log(lv.frequency_hz[nb[b]]);
            w *= (x - xb) / (xa - xb);
          }
        predicted += w * std::log(lv.value[nb[a]]);
        weights += w * w;
      }
      const double r = std::log(lv.value[i]) - predicted;
      scaled.push_back(std::abs(r) / std::sqrt(1.0 + weights));  // its scatter for white noise: sigma sqrt(1 + sum w^2)
    }
  }
  if (scaled.empty()) return 0.0;
  // The median, over 0.6745 (the median of |N(0, 1)|): the few points at a sharp peak, where the
  // cubic misses the curve's own shape, do not count.
  const auto mid = scaled.begin() + static_cast<std::ptrdiff_t>(scaled.size() / 2);
  std::nth_element(scaled.begin(), mid, scaled.end());
  constexpr double kMedianAbsNormal = 0.6744897501960817;
  return *mid / kMedianAbsNormal;
}

// ------------------------------------------------------------------------------------ seed
namespace {
/// The backbone F_i = k_i Z_i through the points with its slopes (from the origin, then between
/// points) made non-increasing by pool-adjacent-violators, each slope weighted by its amplitude step.
std::vector<CharacterisationPoint> monotone_backbone(const std::vector<CharacterisationPoint>& table) {
  struct Block {
    double slope, width;
    std::size_t count;
  };
  std::vector<Block> blocks;
  double z_prev = 0.0, f_prev = 0.0;
  for (const CharacterisationPoint& p : table) {
    const double f = p.k_dyn_N_per_m * p.amplitude_m, dz = p.amplitude_m - z_prev;
    blocks.push_back({(f - f_prev) / dz, dz, 1});
    z_prev = p.amplitude_m, f_prev = f;
    while (blocks.size() > 1 && blocks[blocks.size() - 1].slope > blocks[blocks.size() - 2].slope) {
      const Block b = blocks.back();
      blocks.pop_back();
      Block& a = blocks.back();
      a.slope = (a.slope * a.width + b.slope * b.width) / (a.width + b.width);
      a.width += b.width;
      a.count += b.count;
    }
  }
  std::vector<CharacterisationPoint> out = table;
  std::size_t i = 0;
  double z = 0.0, f = 0.0;
  for (const Block& b : blocks)
    for (std::size_t c = 0; c < b.count; ++c, ++i) {
      f += b.slope * (out[i].amplitude_m - z);
      z = out[i].amplitude_m;
      out[i].k_dyn_N_per_m = f / z;
    }
  return out;
}
}  // namespace

FrfModel seed_model(const std::vector<ResonanceEstimate>& estimates, int elements, std::string* note) {
  std::vector<ResonanceEstimate> e = estimates;
  std::sort(e.begin(), e.end(), [](const ResonanceEstimate& a, const ResonanceEstimate& b) { return a.z_m < b.z_m; });
  std::vector<CharacterisationPoint> table;
  for (const auto& x : e)
    if (table.empty() || x.z_m > table.back().amplitude_m * (1.0 + 1e-9))
      table.push_back({x.z_m, x.k_storage_N_per_m, x.loss_factor});
  FrfModel m;
  constexpr double kBreakFactor = 4.0;  // break points from Z_min / 4 to 4 Z_max
  if (table.size() >= 2) {
    KdynIdentificationOptions o;
    o.elements = std::max(1, elements);
    o.first_break_factor = 1.0 / kBreakFactor;
    o.last_break_factor = kBreakFactor;
    IdentificationResult id = masing_from_kdyn(table, o);
    std::string adjusted;
    if (id.status != IdentificationStatus::Ok) {
      // eq. 6.5 points of levels with much loss, or of a set-up with an undeclared mass, need not lie
      // on a Masing backbone (its slope must not rise). The nearest backbone whose slopes do not
      // rise (pool-adjacent-violators on the slopes, weighted by the amplitude steps) is a start.
      const std::vector<CharacterisationPoint> pooled = monotone_backbone(table);
      const IdentificationResult again = masing_from_kdyn(pooled, o);
      if (again.status == IdentificationStatus::Ok) {
        adjusted = " (" + id.message + "; the backbone through them made non-stiffening first)";
        id = again;
        id.message.clear();
      }
    }
    if (id.status == IdentificationStatus::Ok) {
      // The identified backbone, resampled at `elements` geometric break points u_j (eq. 7.2 on
      // them: k_j = s_j - s_(j+1), d_j = u_j), so that the fit always has `elements` elements, a
      // collinear stretch giving a zero element the fit may still use.
      const MasingModel first(id.parameters.k_inf, id.parameters.elements);
      const int n = std::max(1, elements);
      const double z_lo = table.front().amplitude_m / kBreakFactor, z_hi = table.back().amplitude_m * kBreakFactor;
      const double ratio = n == 1 ? z_hi / z_lo : std::pow(z_hi / z_lo, 1.0 / (n - 1));
      std::vector<double> u(n + 1), slope(n + 1);
      for (int i = 0; i <= n; ++i) u[i] = z_lo * std::pow(ratio, i);
      for (int i = 0; i <= n; ++i)
        slope[i] = i == 0 ? first.backbone_force(u[0]) / u[0]
                          : (first.backbone_force(u[i]) - first.backbone_force(u[i - 1])) / (u[i] - u[i - 1]);
      m.k_inf = slope[n];
      double k_stick = slope[0];
      for (int j = 0; j < n; ++j) {
        m.slip_displacement_m.push_back(u[j]);
        m.element_k.push_back(std::max(slope[j] - slope[j + 1], 0.0));
      }
      if (!(m.k_inf > 0.0)) m.k_inf = 1e-3 * k_stick;
      if (note)
        *note = fmt::format(
            "§7.3 identification (masing_from_kdyn) from the eq. 6.5 k(Z) of {} levels{}{}, resampled "
            "to {} elements",
            table.size(), id.message.empty() ? "" : " (" + id.message + ")", adjusted, n);
      return m;
    }
    if (note) *note = "the eq. 6.5 points do not form a Masing backbone (" + id.message + "); a generic seed was used";
  } else if (note) {
    *note = "one eq. 6.5 point only; a generic seed was used";
  }
  // Generic seed: elements spread geometrically over the amplitudes reached, stuck stiffness twice
  // the largest estimate, slipping stiffness a third of the smallest.
  const double z_lo = table.front().amplitude_m / kBreakFactor, z_hi = table.back().amplitude_m * kBreakFactor;
  double k_hi = 0.0, k_lo = std::numeric_limits<double>::infinity();
  for (const auto& p : table) {
    k_hi = std::max(k_hi, p.k_dyn_N_per_m);
    k_lo = std::min(k_lo, p.k_dyn_N_per_m);
  }
  m.k_inf = k_lo / 3.0;
  const int n = std::max(1, elements);
  for (int j = 0; j < n; ++j) {
    const double t = n == 1 ? 0.5 : static_cast<double>(j) / (n - 1);
    m.slip_displacement_m.push_back(z_lo * std::pow(z_hi / z_lo, t));
    m.element_k.push_back((2.0 * k_hi - m.k_inf) / n);
  }
  return m;
}

}  // namespace wri::calibration::frf
