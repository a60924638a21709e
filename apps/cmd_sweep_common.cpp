// The solver-independent half of `wri sweep` (sweep_common.hpp).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

#include <fmt/core.h>

#include "command.hpp"
#include "plot.hpp"
#include "sweep_common.hpp"
#include "wri/core/input_error.hpp"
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
  const auto trim = [](std::string& s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    s.erase(0, std::min(s.size(), s.find_first_not_of(" \t")));
  };
  for (std::string item : split(text, ',')) {
    double scale = 1.0;
    trim(item);  // "0.1 g", "0.5g, 1g"
    if (!item.empty() && (item.back() == 'g' || item.back() == 'G')) {
      item.pop_back();
      scale = kStandardGravity;
    } else if (item.size() > 5 && item.compare(item.size() - 5, 5, "m/s^2") == 0) {
      item.resize(item.size() - 5);
    }
    trim(item);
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

std::string csv_header(bool harmonic_columns, bool accel_column) {
  return std::string("solver,excitation,level,frequency_hz,branch,z_amplitude_m,transmissibility,phase_deg,"
                     "storage_N_per_m,loss_factor,converged,iterations,stable,") +
         (harmonic_columns ? "peak_accel_ratio,harmonics," : "") + (accel_column ? "peak_accel_m_per_s2," : "") +
         "status";
}

double peak_accel_m_per_s2(const SweepRow& r) {
  if (r.excitation != ExcitationKind::BaseAcceleration || !r.converged) return kNaN;
  // max|y''| is the level A: harmonic balance's ratio gives max|x''|; a first-harmonic row's |X/Y|
  // gives the amplitude w^2 |X| = |T| A of the mass's acceleration.
  return r.level * (std::isfinite(r.peak_accel_ratio) ? r.peak_accel_ratio : r.transmissibility);
}

iterative::Excitation to_iterative(ExcitationKind kind, double level) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return iterative::Excitation::base_displacement(level);
    case ExcitationKind::BaseAcceleration: return iterative::Excitation::base_acceleration(level);
    case ExcitationKind::Force: return iterative::Excitation::force(level);
  }
  return {};
}

iterative::Options iterative_options(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                                     iterative::Options opt) {
  if (opt.z_max_m == 0.0 && spec.kind != ExcitationKind::Force && !grid.empty() && !spec.levels.empty()) {
    // The automatic grid (1e4 x the characteristic displacement) ends below the deflections a large
    // base motion drives (Y = 1 m on a 14 um element): extend it to 10 x the largest base amplitude
    // the run asks for, up to kLargestBaseZ_m, so those points are solved instead of flagged.
    constexpr double kLargestBaseZ_m = 1e3;
    const double zc = system.isolator->characteristic_displacement();
    const double w_min = 2.0 * 3.14159265358979323846 * *std::min_element(grid.begin(), grid.end());
    double y_max = *std::max_element(spec.levels.begin(), spec.levels.end());
    if (spec.kind == ExcitationKind::BaseAcceleration) y_max /= w_min * w_min;
    // Never above the model's validity limit (a Bouc-Wen law that never saturates).
    const double wanted = std::min({10.0 * y_max, kLargestBaseZ_m, system.isolator->validity_limit()});
    if (std::isfinite(zc) && zc > 0.0 && wanted > 1e4 * zc && !(opt.z_min_m > 0.0 && wanted <= opt.z_min_m))
      opt.z_max_m = wanted;
  }
  return opt;
}

System read_payload_system(const std::string& path, const std::string& option) {
  System s = io::read_system(path);
  if (s.mass_kg > 0.0) return s;
  try {  // a bare isolator file: the message says what it is and how to wrap it
    io::read_solver_system(path);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", option, e.what()));
  }
  return s;
}

namespace {
std::string solution_status(const iterative::PointResult& p, const iterative::Solution& x) {
  std::string s(iterative::to_string(x.status));
  if (x.range != RangeStatus::Inside) s += ";" + std::string(to_string(x.range));  // as wri describe
  if (p.status == iterative::PointStatus::AboveAmplitudeRange) s += ";more_above_z_max";
  if (p.status == iterative::PointStatus::TooManySolutions) s += ";too_many_solutions";
  return s;
}
}  // namespace

std::size_t append_iterative_point_rows(const iterative::PointResult& p, ExcitationKind kind, double level,
                                        std::vector<SweepRow>& rows) {
  if (p.count == 0) {
    rows.push_back({"iterative", kind, level, p.frequency_hz, -1, kNaN, kNaN, kNaN, kNaN, kNaN, false, 0, false,
                    p.status == iterative::PointStatus::AboveAmplitudeRange
                        ? "no_solution_below_z_max"
                        : std::string(iterative::to_string(p.status))});
    return 0;
  }
  std::size_t converged = 0;
  for (const iterative::Solution& x : p) {
    if (x.converged()) ++converged;
    rows.push_back({"iterative", kind, level, p.frequency_hz, x.branch, x.z_m, x.transmissibility(), x.phase_deg(),
                    x.k_total.storage, x.k_total.loss / x.k_total.storage, x.converged(), x.iterations, x.stable,
                    solution_status(p, x)});
  }
  return converged;
}

std::size_t append_iterative_rows(const iterative::LevelSweep& sweep, ExcitationKind kind, double level,
                                  std::vector<SweepRow>& rows) {
  std::size_t converged = 0;
  for (const iterative::PointResult& p : sweep.points) converged += append_iterative_point_rows(p, kind, level, rows);
  return converged;
}

std::string to_csv(const std::vector<SweepRow>& rows, bool harmonic_columns) {
  // Base-acceleration runs (every row of a run has the same excitation) carry the mass's peak
  // acceleration in m/s^2 as well as the ratios.
  const bool accel = !rows.empty() && rows.front().excitation == ExcitationKind::BaseAcceleration;
  std::string out = csv_header(harmonic_columns, accel) + "\n";
  out.reserve(out.size() + rows.size() * 160);
  append_csv_rows(out, rows.data(), rows.data() + rows.size(), harmonic_columns);
  return out;
}

void append_csv_rows(std::string& out, const SweepRow* begin, const SweepRow* end, bool harmonic_columns) {
  for (const SweepRow* row = begin; row != end; ++row) {
    const SweepRow& r = *row;
    const bool accel = r.excitation == ExcitationKind::BaseAcceleration;  // as in to_csv's header
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},", r.solver, to_string(r.excitation),
                       cell(r.level), cell(r.frequency_hz), r.branch, cell(r.z_amplitude_m),
                       cell(r.transmissibility), cell(r.phase_deg), cell(r.storage_N_per_m),
                       cell(r.loss_factor), r.converged ? "true" : "false", r.iterations,
                       r.stable ? "true" : "false");
    if (harmonic_columns)
      out += fmt::format("{},{},", cell(r.peak_accel_ratio), r.harmonics > 0 ? std::to_string(r.harmonics) : "");
    if (accel) out += cell(peak_accel_m_per_s2(r)) + ",";
    out += r.status;
    out += '\n';
  }
}

namespace {
/// Rows formatted and written per flush: bounds the memory of a run of any size.
constexpr std::size_t kFlushRows = 1 << 15;
/// Grids of at least this many points (frequencies x levels x solvers) are announced up front.
constexpr std::size_t kHugeRun = 200000;
/// Typical CSV row lengths [bytes] (measured: 128 iterative, 146 hbm) without and with the harmonic columns.
constexpr double kRowBytes = 128.0, kHarmonicRowBytes = 146.0;
}  // namespace

CsvStream::CsvStream(const std::string& path, bool harmonic_columns, int threads, bool keep_for_plot,
                     std::size_t grid_size)
    : m_path(path),
      m_harmonic(harmonic_columns),
      m_keep(keep_for_plot),
      m_to_stdout(path.empty() || path == "-"),
      m_threads(std::max(1, threads)),
      m_stride(std::max<std::size_t>(1, (grid_size + kPlotFrequencies - 1) / kPlotFrequencies)) {
  const io::OutputTarget out = m_to_stdout ? io::OutputTarget{} : io::resolve_output(path);
  if (m_to_stdout) {
    m_file = stdout;
  } else if (out.direct) {  // a device or descriptor (/dev/null, /dev/stdout): written into as rows come
    m_file = std::fopen(path.c_str(), "wb");
    if (!m_file) throw InputError(fmt::format("cannot write {}: it cannot be opened for writing", path));
  } else {
    namespace fs = std::filesystem;
    const fs::path target(out.file);  // a symlink's final target: the link stays
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (fs::is_directory(target, ec))
      throw InputError(fmt::format("cannot write {}: it is a folder; give a file name (e.g. {}/out.csv)", path, path));
    if (!fs::is_directory(dir, ec))
      throw InputError(fmt::format("cannot write {}: folder {} does not exist", path, dir.string()));
    m_tmp = (dir / fmt::format(".{}.{}.tmp", target.filename().string(), ::getpid())).string();
    m_target = out.file;
    m_file = std::fopen(m_tmp.c_str(), "wb");
    if (!m_file) throw InputError(fmt::format("cannot write {}: folder {} is not writable", path, dir.string()));
  }
  m_buffer.reserve(kFlushRows);
}

CsvStream::~CsvStream() {
  if (!m_to_stdout && m_file) {
    std::fclose(m_file);
    std::error_code ec;
    if (!m_tmp.empty()) std::filesystem::remove(m_tmp, ec);
  }
}

void CsvStream::add(SweepRow row, std::size_t grid_index) {
  ++m_rows;
  if (!row.converged) ++m_unconverged;
  if (m_keep && grid_index % m_stride == 0) m_plot.push_back(row);
  m_buffer.push_back(std::move(row));
  if (m_buffer.size() >= kFlushRows) flush();
}

void CsvStream::flush() {
  // The header goes out with the first rows (or at commit), so an option refused before any row
  // was solved leaves stdout empty.
  if (!m_header_written) {
    // every row of a run has the run's excitation: the first one says whether the acceleration
    // column is there (a run without rows has none)
    const bool accel = !m_buffer.empty() && m_buffer.front().excitation == ExcitationKind::BaseAcceleration;
    const std::string header = csv_header(m_harmonic, accel) + "\n";
    if (std::fwrite(header.data(), 1, header.size(), m_file) != header.size())
      throw InputError(fmt::format("cannot write {}: write failed (disk full?)", m_to_stdout ? "the output" : m_path));
    m_header_written = true;
  }
  if (m_buffer.empty()) return;
  const std::size_t n = m_buffer.size();
  const std::size_t parts = m_threads > 1 ? 4 * static_cast<std::size_t>(m_threads) : 1;
  const std::size_t per = (n + parts - 1) / parts;
  m_parts.resize(parts);
  parallel_for(parts, m_threads, [&](std::size_t i) {
    m_parts[i].clear();
    const std::size_t b = std::min(n, i * per), e = std::min(n, (i + 1) * per);
    append_csv_rows(m_parts[i], m_buffer.data() + b, m_buffer.data() + e, m_harmonic);
  });
  for (const std::string& t : m_parts)
    if (std::fwrite(t.data(), 1, t.size(), m_file) != t.size())
      throw InputError(fmt::format("cannot write {}: write failed (disk full?)", m_to_stdout ? "the output" : m_path));
  m_buffer.clear();
}

void CsvStream::commit() {
  flush();
  if (m_to_stdout) {
    std::fflush(stdout);
    return;
  }
  const bool ok = std::fflush(m_file) == 0 && !std::ferror(m_file);
  std::fclose(m_file);
  m_file = nullptr;
  std::error_code ec;
  if (!ok) {
    if (!m_tmp.empty()) std::filesystem::remove(m_tmp, ec);
    throw InputError(fmt::format("cannot write {}: write failed (disk full?)", m_path));
  }
  if (!m_tmp.empty()) io::replace_file(m_tmp, m_target, m_path);
}

std::string cost_note(std::size_t frequencies, std::size_t levels, std::size_t solvers, bool harmonic_columns) {
  const std::size_t points = frequencies * levels * solvers;
  if (points < kHugeRun) return std::string();
  const double mb = static_cast<double>(points) * (harmonic_columns ? kHarmonicRowBytes : kRowBytes) / 1e6;
  return fmt::format("{} frequencies x {} level{}{} = {} points: at least {} CSV rows, about {:.0f} MB{}; rows are "
                     "written as they are solved",
                     frequencies, levels, levels == 1 ? "" : "s",
                     solvers > 1 ? fmt::format(" x {} solvers", solvers) : std::string(), points, points, mb,
                     mb >= 1000.0 ? fmt::format(" ({:.1f} GB)", mb / 1e3) : std::string());
}

void write_csv(const std::string& path, const std::vector<SweepRow>& rows, bool harmonic_columns) {
  write_output(path, to_csv(rows, harmonic_columns));
}

namespace {

/// The series of one (solver, level): stable and unstable runs of `value(row)`, in the mark of the
/// solver when `mark_solvers` (several solvers in one picture).
void add_level_series(Plot& plot, const std::vector<const SweepRow*>& mine, const std::string& title, int color,
                      bool mark_solvers, double (*value)(const SweepRow&)) {
  Series stable, unstable;
  stable.title = title;
  unstable.title = title + ", unstable";
  unstable.dashed = true;
  stable.color = unstable.color = color;  // one colour per level
  const std::string& solver = mine.front()->solver;
  if (mark_solvers && solver == "hbm") {
    stable.points = unstable.points = true;
    stable.point_type = 7, unstable.point_type = 6;  // filled / open circles
  } else if (mark_solvers && solver == "ruzicka") {
    stable.points = unstable.points = true;
    stable.point_type = unstable.point_type = 9;  // triangles
  }
  // A run is a stretch of one branch, converged, with one stability; runs are separated by gaps.
  Series* current = nullptr;
  int branch = -2;
  for (const SweepRow* r : mine) {
    const double v = value(*r);
    const bool drawable = r->converged && std::isfinite(v) && v > 0.0;
    Series* target = !drawable ? nullptr : (r->stable ? &stable : &unstable);
    if (target != current || r->branch != branch) {
      for (Series* s : {&stable, &unstable})
        if (!s->x.empty() && std::isfinite(s->x.back())) s->x.push_back(kNaN), s->y.push_back(kNaN);
      current = target, branch = r->branch;
    }
    if (target) target->x.push_back(r->frequency_hz), target->y.push_back(v);
  }
  if (!stable.x.empty()) plot.series.push_back(std::move(stable));
  if (!unstable.x.empty()) plot.series.push_back(std::move(unstable));
}

double transmissibility_of(const SweepRow& r) { return r.transmissibility; }
double peak_accel_of(const SweepRow& r) { return r.peak_accel_ratio; }

}  // namespace

void write_plot(const std::string& path, const std::string& title, ExcitationKind kind,
                const std::vector<SweepRow>& rows) {
  // solvers and levels in order of appearance; per (solver, level), its rows by branch then frequency
  std::vector<std::string> solvers;
  std::vector<double> levels;
  bool any_accel = false;
  for (const SweepRow& r : rows) {
    if (std::find(solvers.begin(), solvers.end(), r.solver) == solvers.end()) solvers.push_back(r.solver);
    if (std::find(levels.begin(), levels.end(), r.level) == levels.end()) levels.push_back(r.level);
    any_accel = any_accel || (r.converged && std::isfinite(r.peak_accel_ratio));
  }
  const bool several = solvers.size() > 1;
  Plot plot;
  plot.title = title;
  plot.xlabel = "frequency [Hz]";
  plot.ylabel = kind == ExcitationKind::Force ? "receptance |X/F| [m/N]" : "transmissibility |T| = |X/Y|";
  if (any_accel) plot.ylabel += " (first harmonic)";
  plot.logx = plot.logy = true;
  plot.height = 650;
  Plot accel = plot;
  accel.title = "peak acceleration of the mass (harmonic balance, every harmonic)";
  // (no apostrophes: the labels go into gnuplot's single-quoted strings)
  accel.ylabel = kind == ExcitationKind::Force ? "max |d²x/dt²| / F [m/s² per N]" : "max |d²x/dt²| / max |d²y/dt²|";
  for (const std::string& solver : solvers)
    for (std::size_t li = 0; li < levels.size(); ++li) {
      const double level = levels[li];
      std::vector<const SweepRow*> mine;
      for (const SweepRow& r : rows)
        if (r.solver == solver && r.level == level && r.branch >= 0) mine.push_back(&r);
      if (mine.empty()) continue;
      std::stable_sort(mine.begin(), mine.end(), [](const SweepRow* a, const SweepRow* b) {
        return a->branch != b->branch ? a->branch < b->branch : a->frequency_hz < b->frequency_hz;
      });
      const std::string name = (several ? solver + " " : std::string()) + describe_level(kind, level);
      add_level_series(plot, mine, name, static_cast<int>(li), several, transmissibility_of);
      if (any_accel && solver == "hbm")
        add_level_series(accel, mine, describe_level(kind, level), static_cast<int>(li), false, peak_accel_of);
    }
  std::vector<Plot> plots{plot};
  if (any_accel) plots.push_back(std::move(accel));
  write_svg(path, plots);
}

void BranchLabeller::label(const std::vector<BranchKey>& cur, std::vector<int>& labels) {
  // The same costs, recursion and tie-breaking as iterative/src/sweep.cpp (match_solutions).
  constexpr double kUnmatched = 1e3, kStabilityMismatch = 10.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int m = static_cast<int>(cur.size());
  m_match.assign(cur.size(), -1);
  if (m_started && !m_prev.empty() && m > 0) {
    const int n = static_cast<int>(m_prev.size());
    const int w = m + 1;
    m_cost.assign(static_cast<std::size_t>((n + 1) * w), 0.0);
    m_move.assign(m_cost.size(), 0);
    const auto at = [w](int i, int j) { return static_cast<std::size_t>(i * w + j); };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= m; ++j) {
        if (i == 0 && j == 0) continue;
        double best = kInf;
        int how = 0;
        if (i > 0 && j > 0) {
          const BranchKey& a = m_prev[static_cast<std::size_t>(i - 1)];
          const BranchKey& b = cur[static_cast<std::size_t>(j - 1)];
          const double c = m_cost[at(i - 1, j - 1)] + std::abs(std::log(a.z_m / b.z_m)) +
                           (a.stable != b.stable ? kStabilityMismatch : 0.0);
          if (c < best) best = c, how = 0;
        }
        if (i > 0 && m_cost[at(i - 1, j)] + kUnmatched < best) best = m_cost[at(i - 1, j)] + kUnmatched, how = 1;
        if (j > 0 && m_cost[at(i, j - 1)] + kUnmatched < best) best = m_cost[at(i, j - 1)] + kUnmatched, how = 2;
        m_cost[at(i, j)] = best;
        m_move[at(i, j)] = how;
      }
    int i = n, j = m;
    while (i > 0 || j > 0) {
      const int how = m_move[at(i, j)];
      if (how == 0) {
        m_match[static_cast<std::size_t>(j - 1)] = i - 1;
        --i, --j;
      } else if (how == 1) {
        --i;
      } else {
        --j;
      }
    }
  }
  labels.resize(cur.size());
  for (std::size_t j = 0; j < cur.size(); ++j)
    labels[j] = m_match[j] >= 0 ? m_prev_labels[static_cast<std::size_t>(m_match[j])] : m_next++;
  m_prev = cur;
  m_prev_labels = labels;
  m_started = true;
}

int label_branches(const std::vector<std::vector<BranchKey>>& points, std::vector<std::vector<int>>& labels) {
  BranchLabeller labeller;
  labels.assign(points.size(), {});
  for (std::size_t p = 0; p < points.size(); ++p) labeller.label(points[p], labels[p]);
  return labeller.count();
}

LevelReport level_report(const iterative::LevelSummary& sum, ExcitationKind kind, double level) {
  LevelReport rep;
  rep.kind = kind;
  rep.level = level;
  rep.frequencies = sum.frequencies;
  rep.solved = sum.solved_points;
  if (sum.has_peak) {
    rep.peak_hz = sum.peak_frequency_hz;
    rep.peak_value = sum.peak_response;
    rep.peak_z_m = sum.peak_z_m;
    rep.peak_refined = sum.peak_refined;
    rep.peak_at_grid_end = sum.peak_at_grid_end;
  }
  rep.peak_unbounded = sum.peak_unbounded;
  if (sum.peak_unbounded) rep.unbounded_near_hz = sum.unbounded_near_hz;
  if (sum.has_isolation_onset) rep.isolation_onset_hz = sum.isolation_onset_hz;
  rep.isolation_at_start = sum.isolation_at_start;
  if (sum.isolation_unknown) rep.isolation_unknown_above_hz = sum.isolation_unknown_above_hz;
  return rep;
}

std::string format_reports(const std::vector<LevelReport>& reports) {
  std::string out, solver;
  for (const LevelReport& r : reports) {
    if (r.solver != solver) out += "== " + r.solver + " ==\n", solver = r.solver;
    out += fmt::format("{}: {} of {} frequencies solved\n", describe_level(r.kind, r.level), r.solved, r.frequencies);
    const bool force = r.kind == ExcitationKind::Force;
    const char* what = force ? "|X/F|" : "|T|";
    const char* unit = force ? " m/N" : "";
    if (r.peak_unbounded) {
      out += fmt::format("  resonance unbounded{}: the response reaches the amplitude limit, so the peak is not "
                         "known; the largest solved {} is a lower bound",
                         r.unbounded_near_hz ? fmt::format(" near {:.6g} Hz", *r.unbounded_near_hz) : std::string(),
                         what);
      out += r.peak_hz ? fmt::format(": {:.6g}{} at {:.6g} Hz (Z = {:.4g} mm)\n", *r.peak_value, unit, *r.peak_hz,
                                     r.peak_z_m.value_or(kNaN) * 1e3)
                       : std::string("\n");
    } else if (r.peak_hz) {
      std::string how;
      if (!r.peak_refined)
        how = fmt::format("; grid value, not refined: the resonance may lie between grid points{} (a coarse grid "
                          "misses it)", r.peak_at_grid_end ? " or beyond the grid" : "");
      else if (r.peak_at_grid_end)
        how = "; at the end of the grid: the response may rise beyond it";
      out += fmt::format("  resonance {:.6g} Hz, {} {:.6g}{} (Z = {:.4g} mm){}\n", *r.peak_hz, what, *r.peak_value,
                         unit, r.peak_z_m.value_or(kNaN) * 1e3, how);
    } else {
      out += "  resonance: no converged stable solution\n";
    }
    if (r.kind == ExcitationKind::BaseAcceleration) {
      const std::optional<double> a = r.peak_accel_m_per_s2 ? r.peak_accel_m_per_s2
                                      : r.peak_value         ? std::optional<double>(*r.peak_value * r.level)
                                                             : std::nullopt;
      const std::optional<double> at = r.peak_accel_m_per_s2 ? r.peak_accel_hz : r.peak_hz;
      if (a)
        out += fmt::format("  peak acceleration of the mass {:.4g} g ({:.4g} m/s²) at {:.6g} Hz{}\n",
                           *a / kStandardGravity, *a, at.value_or(kNaN), r.peak_unbounded ? ", a lower bound" : "");
    }
    if (!force) {
      if (r.isolation_onset_hz)
        out += r.isolation_at_start
                   ? fmt::format("  isolation (|T| < 1) over the whole grid, from {:.6g} Hz\n", *r.isolation_onset_hz)
                   : fmt::format("  isolation (|T| < 1) above {:.6g} Hz{}\n", *r.isolation_onset_hz,
                                 r.onset_refined ? ""
                                                 : " (from grid values, not refined: |T| may exceed 1 between grid "
                                                   "points)");
      else if (r.isolation_unknown_above_hz)
        out += fmt::format("  isolation: not known: |T| >= 1 at {:.6g} Hz and the rows above it are not all solved\n",
                           *r.isolation_unknown_above_hz);
      else
        out += "  isolation: |T| >= 1 up to the end of the grid\n";
    }
    for (const std::string& n : r.notes) out += "  " + n + "\n";
  }
  return out;
}

namespace {
std::atomic<bool> g_quiet{false};
}  // namespace

void Progress::set_quiet(bool quiet) { g_quiet = quiet; }

Progress::Progress(std::size_t total)
    : m_total(total), m_enabled(!g_quiet && ::isatty(::fileno(stderr)) == 1), m_start(now_s()) {}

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
