// Rows, their CSV (written whole or streamed), branch labels and per-level reports of a sweep
// (wri/study/sweep.hpp).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/study/parallel.hpp"
#include "wri/study/sweep.hpp"

namespace wri::study {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string cell(double v) {
  if (!std::isfinite(v)) return std::string();
  return fmt::format("{:.10g}", v == 0.0 ? 0.0 : v);  // no "-0"
}

}  // namespace

std::string describe_level(ExcitationKind kind, double level) {
  switch (kind) {
    case ExcitationKind::BaseDisplacement: return fmt::format("Y = {:.4g} mm", level * 1e3);
    case ExcitationKind::BaseAcceleration:
      return fmt::format("A = {:.4g} g ({:.4g} m/s²)", level / kStandardGravity, level);
    case ExcitationKind::Force: return fmt::format("F = {:.4g} N", level);
  }
  return fmt::format("{}", level);
}

std::string csv_header(bool harmonic_columns, bool accel_column, bool output_column) {
  return std::string("solver,excitation,level,") + (output_column ? "output," : "") +
         "frequency_hz,branch,z_amplitude_m,transmissibility,phase_deg,"
         "storage_N_per_m,loss_factor,converged,iterations,stable," +
         (harmonic_columns ? "peak_accel_ratio,harmonics," : "") + (accel_column ? "peak_accel_m_per_s2," : "") +
         "status";
}

double peak_accel_m_per_s2(const SweepRow& r) {
  if (r.excitation != ExcitationKind::BaseAcceleration || !r.converged || !r.translation_output) return kNaN;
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
  const bool output = !rows.empty() && !rows.front().output.empty();
  std::string out = csv_header(harmonic_columns, accel, output) + "\n";
  out.reserve(out.size() + rows.size() * 160);
  append_csv_rows(out, rows.data(), rows.data() + rows.size(), harmonic_columns);
  return out;
}

void append_csv_rows(std::string& out, const SweepRow* begin, const SweepRow* end, bool harmonic_columns) {
  for (const SweepRow* row = begin; row != end; ++row) {
    const SweepRow& r = *row;
    const bool accel = r.excitation == ExcitationKind::BaseAcceleration;  // as in to_csv's header
    out += fmt::format("{},{},{},", r.solver, to_string(r.excitation), cell(r.level));
    if (!r.output.empty()) out += r.output + ",";  // as in to_csv's header (a rigid body's rows)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},", cell(r.frequency_hz), r.branch, cell(r.z_amplitude_m),
                       cell(r.transmissibility), cell(r.phase_deg), cell(r.storage_N_per_m), cell(r.loss_factor),
                       r.converged ? "true" : "false", r.iterations, r.stable ? "true" : "false");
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
}  // namespace

CsvStream::CsvStream(const std::string& path, bool harmonic_columns, int threads, bool keep_for_plot,
                     std::size_t grid_size, std::FILE* stream)
    : m_path(path),
      m_harmonic(harmonic_columns),
      m_keep(keep_for_plot),
      m_to_stream(stream != nullptr),
      m_threads(std::max(1, threads)),
      m_stride(std::max<std::size_t>(1, (grid_size + kPlotFrequencies - 1) / kPlotFrequencies)) {
  const io::OutputTarget out = m_to_stream ? io::OutputTarget{} : io::resolve_output(path);
  if (m_to_stream) {
    m_file = stream;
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
  if (!m_to_stream && m_file) {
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
  // was solved leaves the stream empty.
  if (!m_header_written) {
    // every row of a run has the run's excitation: the first one says whether the acceleration
    // column is there (a run without rows has none)
    const bool accel = !m_buffer.empty() && m_buffer.front().excitation == ExcitationKind::BaseAcceleration;
    const bool output = !m_buffer.empty() && !m_buffer.front().output.empty();
    const std::string header = csv_header(m_harmonic, accel, output) + "\n";
    if (std::fwrite(header.data(), 1, header.size(), m_file) != header.size())
      throw InputError(fmt::format("cannot write {}: write failed (disk full?)", m_to_stream ? "the output" : m_path));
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
      throw InputError(fmt::format("cannot write {}: write failed (disk full?)", m_to_stream ? "the output" : m_path));
  m_buffer.clear();
}

void CsvStream::commit() {
  flush();
  if (m_to_stream) {
    std::fflush(m_file);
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

namespace {

/// "Z = 1.234 mm", "|X| = 1.234 mm" or "|x| = 0.001234 in the DOF's unit".
std::string amplitude(const LevelReport& r) {
  const double z = r.peak_z_m.value_or(kNaN);
  if (r.amplitude_in_dof_unit) return fmt::format("{} = {:.4g} in the DOF's unit", r.amplitude_name, z);
  return fmt::format("{} = {:.4g} mm", r.amplitude_name, 1e3 * z);
}

}  // namespace

std::string format_reports(const std::vector<LevelReport>& reports) {
  std::string out, solver;
  for (const LevelReport& r : reports) {
    if (r.solver != solver) out += "== " + r.solver + " ==\n", solver = r.solver;
    out += fmt::format("{}: {} of {} frequencies solved\n", describe_level(r.kind, r.level), r.solved, r.frequencies);
    const bool force = r.kind == ExcitationKind::Force;
    const char* what = force ? "|X/F|" : "|T|";
    const char* unit = force ? " m/N" : "";
    if (r.peak_unbounded) {
      out += fmt::format(
          "  resonance unbounded{}: the response reaches the amplitude limit, so the peak is not "
          "known; the largest solved {} is a lower bound",
          r.unbounded_near_hz ? fmt::format(" near {:.6g} Hz", *r.unbounded_near_hz) : std::string(), what);
      out += r.peak_hz ? fmt::format(": {:.6g}{} at {:.6g} Hz ({})\n", *r.peak_value, unit, *r.peak_hz, amplitude(r))
                       : std::string("\n");
    } else if (r.peak_hz) {
      std::string how;
      if (!r.peak_refined)
        how = fmt::format(
            "; grid value, not refined: the resonance may lie between grid points{} (a coarse grid "
            "misses it)",
            r.peak_at_grid_end ? " or beyond the grid" : "");
      else if (r.peak_at_grid_end)
        how = "; at the end of the grid: the response may rise beyond it";
      out += fmt::format("  resonance {:.6g} Hz, {} {:.6g}{} ({}){}\n", *r.peak_hz, what, *r.peak_value, unit,
                         amplitude(r), how);
    } else {
      out += "  resonance: no converged stable solution\n";
    }
    if (r.kind == ExcitationKind::BaseAcceleration) {
      const std::optional<double> a = r.peak_accel_m_per_s2 ? r.peak_accel_m_per_s2
                                      : r.peak_value        ? std::optional<double>(*r.peak_value * r.level)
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

}  // namespace wri::study
