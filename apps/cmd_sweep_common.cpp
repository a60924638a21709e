// The solver-independent half of `wri sweep` (sweep_common.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

#include <fmt/core.h>

#include "command.hpp"
#include "plot.hpp"
#include "sweep_common.hpp"
#include "wri/core/io.hpp"

namespace wri::app::sweep {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) break;
    start = at + 1;
  }
  return parts;
}

std::string cell(double v) {
  if (!std::isfinite(v)) return std::string();
  return fmt::format("{:.10g}", v == 0.0 ? 0.0 : v);  // no "-0"
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

const char* to_string(ExcitationKind kind) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return "base_displacement";
    case ExcitationKind::BaseAcceleration: return "base_acceleration";
    case ExcitationKind::Force: return "force";
  }
  return "unknown";
}

std::vector<double> parse_positive_list(const std::string& text, const std::string& option) {
  std::vector<double> v = parse_number_list(text, option);
  for (double x : v)
    if (!(x > 0.0)) throw CLI::ValidationError(option, fmt::format("every value must be > 0 (got {} in '{}')", x, text));
  return v;
}

std::vector<double> parse_frequency_grid(const std::string& text, const std::string& option) {
  const std::vector<std::string> parts = split(text, ':');
  const std::string syntax = fmt::format("'{}' is not a grid START:STOP:COUNT[:log|:lin] in Hz", text);
  if (parts.size() < 3 || parts.size() > 4) throw CLI::ValidationError(option, syntax);
  bool log = false;
  if (parts.size() == 4) {
    if (parts[3] != "log" && parts[3] != "lin")
      throw CLI::ValidationError(option, syntax + fmt::format(" ('{}' is not 'log' or 'lin')", parts[3]));
    log = parts[3] == "log";
  }
  if (parts[0].find(',') != std::string::npos || parts[1].find(',') != std::string::npos)
    throw CLI::ValidationError(option, syntax);
  const double a = parse_number_list(parts[0], option).at(0);
  const double b = parse_number_list(parts[1], option).at(0);
  std::size_t used = 0;
  long n = 0;
  try {
    n = std::stol(parts[2], &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (parts[2].empty() || used != parts[2].size()) throw CLI::ValidationError(option, syntax);
  if (!(a > 0.0 && b > 0.0))
    throw CLI::ValidationError(option, fmt::format("frequencies must be > 0 Hz (in '{}')", text));
  // Beyond these, w^2 under- or overflows against any physical mass and stiffness.
  constexpr double kLowest_hz = 1e-6, kHighest_hz = 1e9;
  if (!(a >= kLowest_hz && b >= kLowest_hz && a <= kHighest_hz && b <= kHighest_hz))
    throw CLI::ValidationError(option, fmt::format("frequencies must lie in {:g} .. {:g} Hz (in '{}')", kLowest_hz,
                                                   kHighest_hz, text));
  if (n < 1 || n > 10'000'000)
    throw CLI::ValidationError(option, fmt::format("COUNT must be 1 .. 10000000 (got {} in '{}')", parts[2], text));
  if (n == 1 && a != b) throw CLI::ValidationError(option, fmt::format("COUNT 1 needs START = STOP (in '{}')", text));
  std::vector<double> f(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : double(i) / double(n - 1);
    double v = log ? a * std::pow(b / a, t) : a + (b - a) * t;
    if (!std::isfinite(v)) v = std::exp(std::log(a) + t * (std::log(b) - std::log(a)));  // b / a overflowed
    f[static_cast<std::size_t>(i)] = v;
  }
  f.front() = a, f.back() = b;
  return f;
}

std::vector<double> parse_acceleration_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (std::string item : split(text, ',')) {
    double scale = 1.0;
    if (!item.empty() && (item.back() == 'g' || item.back() == 'G')) {
      item.pop_back();
      scale = kStandardGravity;
    }
    if (item.empty()) throw CLI::ValidationError(option, fmt::format("'{}' has an empty level", text));
    const double v = parse_number_list(item, option).at(0) * scale;
    if (!(v > 0.0)) throw CLI::ValidationError(option, fmt::format("every level must be > 0 (got {} in '{}')", v, text));
    out.push_back(v);
  }
  return out;
}

std::string describe_level(ExcitationKind kind, double level) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return fmt::format("Y = {:.4g} mm", level * 1e3);
    case ExcitationKind::BaseAcceleration:
      return fmt::format("A = {:.4g} g ({:.4g} m/s²)", level / kStandardGravity, level);
    case ExcitationKind::Force: return fmt::format("F = {:.4g} N", level);
  }
  return fmt::format("{}", level);
}

std::string csv_header() {
  return "solver,excitation,level,frequency_hz,branch,z_amplitude_m,transmissibility,phase_deg,"
         "storage_N_per_m,loss_factor,converged,iterations,stable,status";
}

std::string to_csv(const std::vector<SweepRow>& rows) {
  std::string out = csv_header() + "\n";
  out.reserve(out.size() + rows.size() * 160);
  for (const SweepRow& r : rows) {
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.solver, to_string(r.excitation),
                       cell(r.level), cell(r.frequency_hz), r.branch, cell(r.z_amplitude_m),
                       cell(r.transmissibility), cell(r.phase_deg), cell(r.storage_N_per_m),
                       cell(r.loss_factor), r.converged ? "true" : "false", r.iterations,
                       r.stable ? "true" : "false", r.status);
  }
  return out;
}

void write_csv(const std::string& path, const std::vector<SweepRow>& rows) {
  write_output(path, to_csv(rows));
}

void write_plot(const std::string& path, const std::string& title, ExcitationKind kind,
                const std::vector<SweepRow>& rows) {
  Plot plot;
  plot.title = title;
  plot.xlabel = "frequency [Hz]";
  plot.ylabel = kind == ExcitationKind::Force ? "receptance |X/F| [m/N]" : "transmissibility |T| = |X/Y|";
  plot.logx = plot.logy = true;
  plot.height = 650;
  // levels in order of appearance; per level, its rows by branch then frequency
  std::vector<double> levels;
  for (const SweepRow& r : rows)
    if (std::find(levels.begin(), levels.end(), r.level) == levels.end()) levels.push_back(r.level);
  for (std::size_t li = 0; li < levels.size(); ++li) {
    const double level = levels[li];
    std::vector<const SweepRow*> mine;
    for (const SweepRow& r : rows)
      if (r.level == level && r.branch >= 0) mine.push_back(&r);
    std::stable_sort(mine.begin(), mine.end(), [](const SweepRow* a, const SweepRow* b) {
      return a->branch != b->branch ? a->branch < b->branch : a->frequency_hz < b->frequency_hz;
    });
    Series stable, unstable;
    stable.title = describe_level(kind, level);
    unstable.title = describe_level(kind, level) + ", unstable";
    unstable.dashed = true;
    stable.color = unstable.color = static_cast<int>(li);  // one colour per level
    // A run is a stretch of one branch, converged, with one stability; runs are separated by gaps.
    Series* current = nullptr;
    int branch = -2;
    for (const SweepRow* r : mine) {
      const bool drawable = r->converged && std::isfinite(r->transmissibility) && r->transmissibility > 0.0;
      Series* target = !drawable ? nullptr : (r->stable ? &stable : &unstable);
      if (target != current || r->branch != branch) {
        for (Series* s : {&stable, &unstable})
          if (!s->x.empty() && std::isfinite(s->x.back())) s->x.push_back(kNaN), s->y.push_back(kNaN);
        current = target, branch = r->branch;
      }
      if (target) target->x.push_back(r->frequency_hz), target->y.push_back(r->transmissibility);
    }
    if (!stable.x.empty()) plot.series.push_back(std::move(stable));
    if (!unstable.x.empty()) plot.series.push_back(std::move(unstable));
  }
  write_svg(path, {plot});
}

std::string format_reports(const std::vector<LevelReport>& reports) {
  std::string out;
  for (const LevelReport& r : reports) {
    out += fmt::format("{}: {} of {} frequencies solved\n", describe_level(r.kind, r.level), r.solved, r.frequencies);
    if (r.peak_hz) {
      const bool force = r.kind == ExcitationKind::Force;
      out += fmt::format("  resonance {:.6g} Hz, {} {:.6g}{} (Z = {:.4g} mm){}\n", *r.peak_hz,
                         force ? "|X/F|" : "|T|", *r.peak_value, force ? " m/N" : "",
                         r.peak_z_m.value_or(kNaN) * 1e3,
                         r.peak_unbounded ? "; unbounded: the response reaches the amplitude limit "
                                            "there, the peak is a lower bound"
                                          : "");
    } else {
      out += "  resonance: no converged stable solution\n";
    }
    if (r.kind != ExcitationKind::Force) {
      if (r.isolation_onset_hz)
        out += r.isolation_at_start ? fmt::format("  isolation (|T| < 1) over the whole grid, from {:.6g} Hz\n", *r.isolation_onset_hz)
                                    : fmt::format("  isolation (|T| < 1) above {:.6g} Hz\n", *r.isolation_onset_hz);
      else
        out += "  isolation: |T| >= 1 up to the end of the grid\n";
    }
    for (const std::string& n : r.notes) out += "  " + n + "\n";
  }
  return out;
}

Progress::Progress(std::size_t total)
    : m_total(total), m_enabled(::isatty(::fileno(stderr)) == 1), m_start(now_s()) {}

Progress::~Progress() {
  if (m_drawn) std::fputs("\r\033[K", stderr);
}

void Progress::update(std::size_t done) {
  if (!m_enabled || m_total == 0) return;
  const double t = now_s();
  if (t - m_start < 0.5 || (t - m_last < 0.1 && done < m_total)) return;
  m_last = t;
  m_drawn = true;
  const int width = 40;
  const int filled = static_cast<int>(width * double(done) / double(m_total));
  const double rate = done / std::max(1e-9, t - m_start);
  fmt::print(stderr, "\r[{}{}] {:3d}%  {:.0f} s left", std::string(static_cast<std::size_t>(filled), '#'),
             std::string(static_cast<std::size_t>(width - filled), ' '),
             static_cast<int>(100.0 * double(done) / double(m_total)), (m_total - done) / std::max(rate, 1e-9));
  std::fflush(stderr);
}

}  // namespace wri::app::sweep
