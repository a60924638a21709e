// wri validate: the validation report. The numbers, checks and figure data come from
// wri::validation::run_validation (validation/report.hpp); this file reads the canonical cases,
// shows progress, and writes DIR/report.md, DIR/*.svg and DIR/summary.json all at once: they are
// staged in a temporary folder beside DIR and renamed into place at the end, so DIR is either the
// complete new report or left as it was.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <fmt/core.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "staged_output.hpp"
#include "plot.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/validation/report.hpp"

namespace wri::app {
namespace {

namespace fs = std::filesystem;

struct ValidateOptions {
  std::string out = "validation-report";
  std::string cases;
  bool quick = false;
};

std::string default_cases_dir() {
#ifdef WRI_SOURCE_CASES_DIR
  if (fs::is_directory(WRI_SOURCE_CASES_DIR)) return WRI_SOURCE_CASES_DIR;
#endif
  // Installed layout: <prefix>/bin/wri and <prefix>/share/wri/cases.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "wri" / "cases";
    if (fs::is_directory(installed)) return installed.string();
  }
  return "validation/cases";
}

validation::Cases read_cases(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw InputError(
        fmt::format("--cases {}: not a folder (it should hold thesis-bilinear.json, typeB-masing23.json, "
                    "bouc-wen-benchmark.json, typeB-table.json, typeB-backbone.csv, canister.json)",
                    dir));
  validation::Cases c;
  c.thesis_bilinear = io::read_system(dir + "/thesis-bilinear.json");
  c.typeB_masing23 = io::read_system(dir + "/typeB-masing23.json");
  c.bouc_wen_benchmark = io::read_system(dir + "/bouc-wen-benchmark.json");
  c.typeB_table = io::read_system(dir + "/typeB-table.json");
  c.typeB_backbone = io::read_backbone(dir + "/typeB-backbone.csv");
  c.canister = io::read_body_system(dir + "/canister.json").system;
  return c;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.3e}", v) : std::string("–"); }

std::string render_markdown(const validation::ValidationReport& r, double seconds) {
  std::string md = "# wri validation report\n\n";
  md +=
      "The three solvers of wri (iterative Table 3.3 on k(Z), eta(Z); multi-harmonic balance; Ruzicka's closed form) "
      "cross-checked on the canonical cases of docs/design.md against each other, against the exact time-domain "
      "reference (shooting) and against the analytic formulas. Regenerate with `wri validate" +
      std::string(r.quick ? " --quick" : "") + "`.\n\n";
  const auto failed = r.failed_gated();
  int gated = 0, reported = 0;
  for (const auto& c : r.checks) (c.gated ? gated : reported)++;
  md += failed.empty()
            ? fmt::format("**Result: all {} gated checks pass** ({} further numbers are reported, not gated). ", gated,
                          reported)
            : fmt::format("**Result: {} of {} gated checks FAIL:** {}. ", failed.size(), gated,
                          fmt::format("`{}`", fmt::join(failed, "`, `")));
  md += fmt::format("Computed in {:.1f} s.\n\n", seconds);
  md +=
      "## Settings\n\nWhat this run used (a `--quick` run uses coarser grids and fewer levels; each check still tests "
      "the same statement).\n\n| setting | value |\n|---|---|\n";
  for (const auto& [k, v] : r.settings) md += fmt::format("| {} | {} |\n", k, v);
  for (const auto& s : r.sections) {
    md += "\n## " + s.heading + "\n\n" + s.intro + "\n\n";
    for (const auto& f : s.figures) md += fmt::format("![{}]({}.svg)\n\n", f.caption, f.file);
    md += s.body + "\n";
  }
  md +=
      "\n## All checks\n\nEvery check of this run as in summary.json: `value` is the measured error, `threshold` "
      "its limit; gated checks make `wri validate` exit non-zero when they fail, reported ones are findings.\n\n"
      "| check | value | threshold | gated | pass |\n|---|---|---|---|---|\n";
  for (const auto& c : r.checks)
    md += fmt::format("| `{}` | {} | {} | {} | {} |\n", c.name, num(c.value), num(c.threshold), c.gated ? "yes" : "no",
                      c.pass ? "yes" : "**NO**");
  return md;
}

std::string render_json(const validation::ValidationReport& r, double seconds) {
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : r.checks) {
    nlohmann::json j;
    j["name"] = c.name;
    j["value"] = std::isfinite(c.value) ? nlohmann::json(c.value) : nlohmann::json(nullptr);
    j["threshold"] = c.threshold;
    j["pass"] = c.pass;
    j["gated"] = c.gated;
    j["description"] = c.description;
    checks.push_back(std::move(j));
  }
  nlohmann::json doc;
  doc["mode"] = r.quick ? "quick" : "full";
  doc["seconds"] = seconds;
  doc["checks"] = std::move(checks);
  return doc.dump(2) + "\n";
}

void draw(const fs::path& dir, const validation::Figure& f) {
  const std::string path = (dir / (f.file + ".svg")).string();
  if (f.is_heat_map) {
    HeatMap h;
    h.title = f.heat_map.title;
    h.xlabel = f.heat_map.xlabel;
    h.ylabel = f.heat_map.ylabel;
    h.zlabel = f.heat_map.zlabel;
    h.logx = f.heat_map.logx;
    h.logy = f.heat_map.logy;
    h.x = f.heat_map.x;
    h.y = f.heat_map.y;
    h.z = f.heat_map.z;
    write_heatmap_svg(path, h);
    return;
  }
  std::vector<Plot> plots;
  for (const auto& p : f.panels) {
    Plot q;
    q.title = p.title;
    q.xlabel = p.xlabel;
    q.ylabel = p.ylabel;
    q.y2label = p.y2label;
    q.logx = p.logx;
    q.logy = p.logy;
    q.height = f.panels.size() > 1 ? 420 : 600;
    for (const auto& s : p.series) {
      Series t;
      t.title = s.title;
      t.x = s.x;
      t.y = s.y;
      if (q.logy)  // a log axis cannot show zero or negative values: leave them as gaps
        for (double& v : t.y)
          if (!(v > 0)) v = std::nan("");
      t.dashed = s.dashed;
      t.points = s.points;
      t.axis = s.axis;
      q.series.push_back(std::move(t));
    }
    plots.push_back(std::move(q));
  }
  write_svg(path, plots);
}

int run(const ValidateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out(o.out);
  std::error_code ec;
  if (o.out.empty()) throw CLI::ValidationError("--out", "needs a folder name");
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError(
        fmt::format("--out {}: exists and is not a folder; the report is a folder (report.md, *.svg, "
                    "summary.json): give a folder name",
                    o.out));
  const fs::path parent = fs::absolute(out, ec).parent_path();
  if (!fs::is_directory(parent, ec))
    throw InputError(fmt::format("--out {}: folder {} does not exist", o.out, parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(fmt::format("--out {}: folder {} is not writable", o.out, parent.string()));
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw InputError("the report's figures need gnuplot, which was not found (apt-get install gnuplot-nox)");
  const std::string cases_dir = o.cases.empty() ? default_cases_dir() : o.cases;
  const validation::Cases cases = read_cases(cases_dir);

  validation::ValidationOptions vo;
  vo.quick = o.quick;
  vo.progress = [t0](std::string_view what) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print(stderr, "wri validate: [{:6.1f} s] {}\n", t, what);
  };
  const validation::ValidationReport report = validation::run_validation(cases, vo);
  vo.progress("writing the report");

  // Stage everything, then swap it in.
  const std::string name = fs::absolute(out, ec).filename().string();
  const fs::path old = parent / fmt::format(".{}.previous.{}", name, ::getpid());
  try {
    StagedFolder stage(parent / fmt::format(".{}.staging.{}", name, ::getpid()));
    if (stage.error()) throw fs::filesystem_error("cannot create directory", stage.path(), stage.error());
    std::set<std::string> seen;
    for (const auto& s : report.sections)
      for (const auto& f : s.figures) {
        if (!seen.insert(f.file).second) throw std::logic_error("validation figure named twice: " + f.file);
        draw(stage.path(), f);
      }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stage.write("report.md", render_markdown(report, seconds));
    stage.write("summary.json", render_json(report, seconds));
    stage.replace_folder(out, old);  // the previous report is put back when this fails
  } catch (const fs::filesystem_error& e) {
    throw InputError(fmt::format("--out {}: cannot write the report: {}", o.out, e.what()));
  }

  const auto failed = report.failed_gated();
  int gated = 0;
  for (const auto& c : report.checks) gated += c.gated;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!failed.empty()) {
    fmt::print(stderr, "wri validate: {} of {} gated checks FAILED: {}\n", failed.size(), gated,
               fmt::join(failed, ", "));
    for (const auto& c : report.checks)
      if (c.gated && !c.pass)
        fmt::print(stderr, "  {}: value {} > threshold {} ({})\n", c.name, num(c.value), num(c.threshold),
                   c.description);
    fmt::print(stderr, "wri validate: report written to {}/report.md ({:.1f} s)\n", o.out, seconds);
    return kCheckFailed;
  }
  fmt::print(stderr,
             "wri validate: all {} gated checks pass ({} checks in all); report written to {}/report.md ({:.1f} s)\n",
             gated, report.checks.size(), o.out, seconds);
  return kOk;
}

const Registration reg{Command{
    "validate",
    "cross-check the solvers on the canonical cases and write a report folder (report.md, figures, summary.json)",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<ValidateOptions>();
      sub.add_option("--out", o->out, "report folder (created or replaced as a whole; default validation-report)");
      sub.add_flag("--quick", o->quick, "coarser grids, fewer levels (under a minute; what the test suite runs)");
      sub.add_option("--cases", o->cases,
                     "folder of the canonical cases (default: the source tree's validation/cases, "
                     "else <prefix>/share/wri/cases)");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace wri::app
