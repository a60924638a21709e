// run_calibrate_frf (calibrate_frf.hpp), behind `wri calibrate --data F.csv --system S.json --out DIR`:
// an isolator model from system frequency responses at several levels (docs/frf_fit.md).
// (A cmd_ file without a Registration of its own: the command is `calibrate`.)
#include "calibrate_frf.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include "command.hpp"
#include "plot.hpp"
#include "staged_output.hpp"
#include "sweep_common.hpp"
#include "wri/calibration/frf_fit.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/validation/frf_check.hpp"

namespace wri::app {
namespace {
namespace fs = std::filesystem;
using namespace wri::calibration;
using namespace wri::calibration::frf;

std::string level_name(FrfKind kind, const FrfLevel& lv) {
  constexpr double kStandardGravity = 9.80665;
  if (kind != FrfKind::Transmissibility) return fmt::format("F = {:.4g} N", lv.level);
  if (lv.base_acceleration) return fmt::format("A = {:.4g} g", lv.level / kStandardGravity);
  return fmt::format("Y = {:.4g} mm", lv.level * 1e3);
}

/// Measured points and the baseline and final curves over each level's whole measured band.
std::vector<Plot> curve_plots(const FrfData& data, const System& base, const System& final_system,
                              const SystemResult& r) {
  std::vector<Plot> plots;
  for (std::size_t l = 0; l < data.levels.size(); ++l) {
    const FrfLevel& lv = data.levels[l];
    const bool held = std::find(r.held_out.begin(), r.held_out.end(), l) != r.held_out.end();
    Plot p;
    // With leave-one-level-out the curves drawn are the fits on every level (their held-out
    // predictions are in residual.svg).
    p.title = fmt::format("{}{}", level_name(data.kind, lv),
                          r.fold_scheme == "leave-one-level-out" ? " (models fitted on every level)"
                          : held                                 ? " (held out of the fit)"
                                                                 : " (fitted)");
    p.xlabel = "frequency [Hz]";
    p.ylabel = data.kind == FrfKind::Transmissibility ? "|T| = |X/Y|" : "|A/F| [m/s^2/N]";
    p.logy = true;
    p.height = 360;
    Series m = make_series("measured", lv.frequency_hz, lv.value, false, true, 1, 0);
    const auto b = predict_level(base, data.kind, lv), f = predict_level(final_system, data.kind, lv);
    Series sb = make_series("baseline (Masing)", {}, {}, true, false, 1, 1);
    Series sf = make_series("final model", {}, {}, false, false, 1, 2);
    for (std::size_t i = 0; i < lv.frequency_hz.size(); ++i) {
      if (std::isfinite(b[i])) sb.x.push_back(lv.frequency_hz[i]), sb.y.push_back(b[i]);
      if (std::isfinite(f[i])) sf.x.push_back(lv.frequency_hz[i]), sf.y.push_back(f[i]);
    }
    p.series = {m, sb, sf};
    plots.push_back(std::move(p));
  }
  return plots;
}

/// Relative error against frequency over the resonance bands, before and after.
Plot residual_plot(const FrfData& data, const SystemResult& r) {
  Plot p;
  p.title = "relative error over the resonance bands (before: dashed, after: solid)";
  p.xlabel = "frequency [Hz]";
  p.ylabel = "(model - measured) / measured";
  for (std::size_t l = 0; l < data.levels.size(); ++l) {
    const bool held = std::find(r.held_out.begin(), r.held_out.end(), l) != r.held_out.end();
    const std::string name = level_name(data.kind, data.levels[l]) + (held ? " held out" : "");
    Series before = make_series(name + " before", {}, {}, true, false, 1, static_cast<int>(l));
    Series after = make_series(name + " after", {}, {}, false, false, 1, static_cast<int>(l));
    const LevelError& b = r.baseline_levels[l];
    const LevelError& a = r.final_levels[l];
    for (std::size_t i = 0; i < b.frequency_hz.size(); ++i)
      if (std::isfinite(b.relative_error[i]))
        before.x.push_back(b.frequency_hz[i]), before.y.push_back(b.relative_error[i]);
    for (std::size_t i = 0; i < a.frequency_hz.size(); ++i)
      if (std::isfinite(a.relative_error[i]))
        after.x.push_back(a.frequency_hz[i]), after.y.push_back(a.relative_error[i]);
    p.series.push_back(std::move(before));
    p.series.push_back(std::move(after));
  }
  return p;
}

/// eq. 6.5 points against the fitted model's k'(Z) and eta(Z) (first harmonic, one isolator).
Plot kdyn_plot(const SystemResult& r) {
  Plot p;
  p.title = "eq. 6.5: k'(Z) of one isolator from each level's resonance, and the fitted model";
  p.xlabel = "relative amplitude Z [m]";
  p.ylabel = "k'(Z) [N/m]";
  p.y2label = "loss factor";
  p.logx = true;
  Series pk = make_series("k' from f_res (eq. 6.5)", {}, {}, false, true, 1, 0);
  Series pe = make_series("loss factor from the peak", {}, {}, false, true, 2, 1);
  double z_lo = 1e300, z_hi = 0.0;
  for (const auto& e : r.estimates) {
    pk.x.push_back(e.z_m), pk.y.push_back(e.k_storage_N_per_m);
    pe.x.push_back(e.z_m), pe.y.push_back(e.loss_factor);
    z_lo = std::min(z_lo, e.z_m), z_hi = std::max(z_hi, e.z_m);
  }
  const MasingModel m = r.final_model.masing();
  Series mk = make_series("model k'(Z)", {}, {}, false, false, 1, 0);
  Series me = make_series("model loss factor", {}, {}, true, false, 2, 1);
  for (int i = 0; i <= 80; ++i) {
    const double z = z_lo / 10.0 * std::pow(100.0 * z_hi / z_lo, i / 80.0);
    const AmplitudePoint a = m.complex_stiffness(z, Definition::FirstHarmonic);
    mk.x.push_back(z), mk.y.push_back(a.k.storage);
    me.x.push_back(z), me.y.push_back(a.k.storage > 0 ? a.k.loss / a.k.storage : 0.0);
  }
  p.series = {pk, pe, mk, me};
  return p;
}

std::string percent(double x) { return std::isfinite(x) ? fmt::format("{:.3g} %", 100.0 * x) : "n/a"; }

}  // namespace

int run_calibrate_frf(const std::vector<std::string>& data_files, const std::string& system_file,
                      const std::string& out_dir) {
  if (out_dir.empty()) throw InputError("--out: give a folder for the results");
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
    throw InputError(fmt::format("--out {}: exists and is not a folder", out_dir));
  const fs::path out = fs::path(out_dir);
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(fmt::format("--out {}: folder {} does not exist", out_dir, parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(fmt::format("--out {}: folder {} is not writable", out_dir, parent.string()));

  const System declared = sweep::read_payload_system(system_file, "--system");
  const FrfData data = read_frf(data_files);

  const CalibrationOptions options;
  const SystemResult r =
      calibrate(data, declared, options, [](const std::string& s) { fmt::print(stderr, "wri calibrate: {}\n", s); });
  const System base_system = r.baseline.model.system(declared);
  const System final_system = r.final_model.system(declared);
  // summary.json and the HBM cross-check of the final model (wri/validation/frf_check.hpp).
  const validation::FrfSummary fs_summary = validation::frf_summary(data, declared, r);
  const validation::FrfHbmCheck& check = fs_summary.check;
  const nlohmann::json& summary = fs_summary.json;

  // Staged beside the destination and put in its place when every file is written.
  StagedFolder stage(parent / fmt::format(".{}.calibrate-staging.{}", out.filename().string(), ::getpid()));
  if (stage.error())
    throw InputError(
        fmt::format("--out {}: cannot create {}: {}", out_dir, stage.path().string(), stage.error().message()));
  {
    stage.write("model.json", model_json(r.final_model, declared).dump(2) + "\n");
    stage.write("baseline.json", model_json(r.baseline.model, declared).dump(2) + "\n");
    stage.write("summary.json", summary.dump(2) + "\n");
    std::string plots_note;
    try {
      write_svg((stage / "curves.svg").string(), curve_plots(data, base_system, final_system, r));
      stage.add("curves.svg");
      write_svg((stage / "residual.svg").string(), {residual_plot(data, r)});
      stage.add("residual.svg");
      write_svg((stage / "identification.svg").string(), {kdyn_plot(r)});
      stage.add("identification.svg");
    } catch (const InputError& e) {
      plots_note = std::string("\nPlots were not drawn: ") + e.what() + "\n";
    }
    std::string md = "# FRF calibration\n\n";
    md += fmt::format("Data: {} ({} levels of {}); system: {} (m = {:g} kg, {} isolators).\n\n",
                      fmt::format("{}", data.files.front()) + (data.files.size() > 1 ? " and others" : ""),
                      data.levels.size(), to_string(data.kind), system_file, declared.mass_kg, declared.isolators);
    md += fmt::format("Errors: RMS relative error of the {} over {}, of the levels held out of the fit.\n\n",
                      to_string(data.kind), error_band_text(data.kind, r.band_fraction));
    if (r.fold_scheme == "leave-one-level-out")
      md += fmt::format(
          "Folds: leave-one-level-out: each of the {} levels is predicted once from a fit on the other {}; the "
          "held-out errors below are those predictions, pooled over every fold. A level whose resonance amplitude "
          "exceeds every other level's is an extrapolation of the isolator above the amplitudes its fit saw: it is "
          "predicted and shown, but it does not decide the effects or `explained` (the deciding folds: held-out "
          "error {} before, {} after).\n\n",
          data.levels.size(), data.levels.size() - 1, percent(r.decision_baseline_error),
          percent(r.decision_final_error));
    else if (r.fold_scheme == "one direction")
      md +=
          "Folds: one direction: with two levels the higher is predicted from a fit on the lower (a fit on one "
          "level has one eq. 6.5 point, and two folds would be a sign test of two, no evidence). The effects are "
          "decided by the paired t of the held-out points.\n\n";
    else if (r.fold_scheme == "in-sample")
      md += "Folds: one level only: errors are in-sample.\n\n";
    else
      md += "Folds: the given split (levels held out as asked).\n\n";
    md +=
        "| level | fitted / held out | f_res [Hz] (eq. 6.5) | peak | k' of one isolator [N/m] | loss factor | Z [m] | "
        "held-out error before | after |\n|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t l = 0; l < data.levels.size(); ++l) {
      const auto& e = r.estimates[l];
      md += fmt::format("| {} | {} | {:.4g} | {:.4g} | {:.4g} | {:.3g} | {:.3g} | {} | {} |\n",
                        level_name(data.kind, data.levels[l]),
                        r.fold_scheme == "leave-one-level-out"
                            ? (r.folds[l].extrapolated ? "held out in its fold (extrapolated)" : "held out in its fold")
                            : (r.baseline_levels[l].held_out ? "held out" : "fitted"),
                        e.frequency_hz, e.peak, e.k_storage_N_per_m, e.loss_factor, e.z_m,
                        percent(r.baseline_levels[l].rms), percent(r.final_levels[l].rms));
    }
    md += fmt::format(
        "\nSeed: {}.\n\nBaseline (Masing, {} elements, NLopt through the iterative solver: {}, {} "
        "evaluations): held-out error **{}**.\n\n",
        r.seed_note, r.seed.element_k.size(), r.baseline.status, r.baseline.evaluations, percent(r.baseline_error));
    md += fmt::format(
        "Noise: {}, measured from the curves (each point against the cubic through its four neighbours in ln f), "
        "never from the model's misfit.\n\n## Effects\n\n",
        percent(r.noise));
    if (r.effects.empty()) md += "None added.\n\n";
    for (const auto& e : r.effects) {
      md +=
          fmt::format("- **{}**: held-out error after {}. {}. Parameters:", e.name, percent(e.error_after), e.evidence);
      for (const auto& [k, v] : e.parameters) md += fmt::format(" {} = {:.5g}", k, v);
      md += "\n";
    }
    md += "\nRejected:\n\n";
    for (const auto& x : r.rejected) md += fmt::format("- {}: {}\n", x.name, x.reason);
    md += fmt::format(
        "\nFinal held-out error **{}** (baseline {}); {}: the deciding folds' {} is {} {} x the noise {}. The "
        "delivered model (model.json) is refitted on every level; its in-sample error is {}.\n\n",
        percent(r.final_error), percent(r.baseline_error), r.explained ? "**explained**" : "**not explained**",
        percent(r.decision_final_error), r.explained ? "within" : "above", r.explained_factor, percent(r.noise),
        percent(fs_summary.final_model_in_sample_error));
    if (!r.explained && r.decision_final_error <= options.system.error_floor)
      md += fmt::format(
          "The remainder is below the {} by which the first-harmonic description itself may differ from the "
          "isolator's periodic response (the harmonic-balance check below), so it is not evidence of a missing "
          "effect and no effect was added for it; the data's noise alone does not explain it.\n\n",
          percent(options.system.error_floor));
    md += fmt::format(
        "Check with harmonic balance (H = {}): RMS relative difference from the iterative solver over the "
        "bands {}{}{}.\n\n",
        check.harmonics, percent(check.rms),
        check.unconverged ? fmt::format(" ({} points did not converge)", check.unconverged) : "",
        check.note.empty() ? "" : " — " + check.note);
    md +=
        "## Plots\n\n![measured and model curves per level](curves.svg)\n\n"
        "![relative error before and after](residual.svg)\n\n"
        "![eq. 6.5 identification](identification.svg)\n";
    md += plots_note;
    stage.write("report.md", md);
  }
  try {
    stage.replace_folder(out, parent / fmt::format(".{}.calibrate-previous.{}", out.filename().string(), ::getpid()));
  } catch (const fs::filesystem_error&) {
    throw InputError(fmt::format("--out {}: cannot move the results into place", out_dir));
  }

  fmt::print("baseline held-out error {}, final {}; effects:", percent(r.baseline_error), percent(r.final_error));
  if (r.effects.empty()) fmt::print(" none");
  for (const auto& e : r.effects) fmt::print(" {}", e.name);
  fmt::print(
      "\nHBM (H = {}) against the iterative solver: {}\nwrote {}/model.json, baseline.json, summary.json, "
      "report.md\n",
      check.harmonics, percent(check.rms), out_dir);
  return kOk;
}

}  // namespace wri::app
