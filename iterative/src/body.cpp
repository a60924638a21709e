// The iterative amplitude-dependent method on a rigid body (wri/iterative/body.hpp): Newton's
// method on the logarithms of the mount-axis amplitudes, with a backtracking line search (the core
// shared with the mounted carrier, amplitude_newton.hpp, at the fixed size 6).
#include "wri/iterative/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/core.h>

#include "amplitude_newton.hpp"

namespace wri::iterative {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

using CMatrix6 = Eigen::Matrix<std::complex<double>, 6, 6>;
using CVector6 = Eigen::Matrix<std::complex<double>, 6, 1>;
using Frame6 = detail::Frame<6>;

bool finite(const AmplitudePoint& p) noexcept { return detail::finite_point(p); }

/// The nonzero coefficients of each B_e.
std::vector<detail::SparseRow> sparse_rows(const std::vector<Vec6>& rows) {
  std::vector<detail::SparseRow> out(rows.size());
  for (std::size_t e = 0; e < rows.size(); ++e)
    for (int i = 0; i < 6; ++i)
      if (rows[e][static_cast<std::size_t>(i)] != 0.0) {
        out[e].index.push_back(i);
        out[e].value.push_back(rows[e][static_cast<std::size_t>(i)]);
      }
  return out;
}

}  // namespace

bool BodyOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(tolerance > 0.0 && tolerance <= 1e-2))
    return fail(fmt::format("tolerance must be in (0, 1e-2], got {}", tolerance));
  if (max_iterations < 1) return fail(fmt::format("max_iterations must be >= 1, got {}", max_iterations));
  if (!(derivative_step > 0.0 && derivative_step <= 1e-2))
    return fail(fmt::format("derivative_step must be in (0, 1e-2], got {}", derivative_step));
  if (!(max_log_step > 0.0 && std::isfinite(max_log_step)))
    return fail(fmt::format("max_log_step must be finite and > 0, got {}", max_log_step));
  return true;
}

bool BodyPoint::any_converged() const noexcept {
  for (const BodySolution& s : solutions)
    if (s.converged()) return true;
  return false;
}

BodySolver::BodySolver(const BodySystem& system, Definition definition, BodyOptions options)
    : m_system(system), m_definition(definition), m_options(options) {
  m_system.validate();
  std::string why;
  if (!m_options.is_valid(&why)) throw std::invalid_argument(why);
  const std::size_t n = m_system.axis_count();
  m_models.reserve(n);
  for (std::size_t m = 0; m < m_system.mounts.size(); ++m)
    for (int a = 0; a < 3; ++a) {
      const Mount& mount = m_system.mounts[m];
      const IsolatorModel& model = *mount.models[static_cast<std::size_t>(a)];
      m_models.emplace_back(model.amplitude_model(definition, 0.0));
      if (!m_models.back())
        throw std::invalid_argument(
            fmt::format("mount {} axis {}: the model gave no amplitude model", mount.name, mount_axis_name(a)));
      m_rows.push_back(m_system.axis_row(m, a));
      const double zc = model.characteristic_displacement();
      if (!(std::isfinite(zc) && zc > 0.0))
        throw std::invalid_argument(fmt::format("mount {} axis {}: the model gives no characteristic displacement ({})",
                                                mount.name, mount_axis_name(a), zc));
      m_floor.push_back(kFloorRatio * zc);
      m_loss.push_back(mount.structural_loss_N_per_m[static_cast<std::size_t>(a)]);
      m_viscous.push_back(mount.viscous_Ns_per_m[static_cast<std::size_t>(a)]);
    }
  m_sparse_rows = sparse_rows(m_rows);
  m_stuck = m_system.axis_stiffness(StiffnessState::Stuck);
  m_slipping = m_system.axis_stiffness(StiffnessState::Slipping);
}

AmplitudePoint BodySolver::axis_stiffness(std::size_t e, double amplitude_m) const noexcept {
  AmplitudePoint p = m_models[e]->at(std::max(amplitude_m, m_floor[e]));
  p.k.loss += m_loss[e];
  return p;
}

namespace {

bool make_frame(const BodySystem& sys, const std::vector<Vec6>& rows, const std::vector<double>& viscous,
                const BodyExcitation& x, double f_hz, Frame6& fr) noexcept {
  if (!(std::isfinite(f_hz) && f_hz > 0.0)) return false;
  try {
    fr.omega = 2.0 * kPi * f_hz;
    const double w = fr.omega;
    const Mat6 M = sys.mass_matrix();
    const Vec6 yb = x.base_motion(w);
    const Vec6 f = x.load_vector(sys.body.cg_m);
    for (int r = 0; r < 6; ++r) {
      double v = f[static_cast<std::size_t>(r)];
      for (int c = 0; c < 6; ++c) v += w * w * M[r][c] * yb[static_cast<std::size_t>(c)];
      fr.rhs(r) = v;
    }
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) fr.base(r, c) = -w * w * M[r][c];
    for (std::size_t e = 0; e < rows.size(); ++e) {
      if (viscous[e] == 0.0) continue;
      const std::complex<double> jc(0.0, w * viscous[e]);
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) fr.base(r, c) += jc * rows[e][r] * rows[e][c];
    }
    bool ok = true;
    for (int r = 0; r < 6; ++r) ok = ok && std::isfinite(fr.rhs(r).real());
    return ok;
  } catch (...) {
    return false;
  }
}

}  // namespace

struct BodyContinuation::Impl : detail::ChordLU {};
BodyContinuation::BodyContinuation() : impl(std::make_unique<Impl>()) {}
BodyContinuation::~BodyContinuation() = default;
BodyContinuation::BodyContinuation(BodyContinuation&&) noexcept = default;
BodyContinuation& BodyContinuation::operator=(BodyContinuation&&) noexcept = default;
void BodyContinuation::reset() noexcept {
  if (impl) impl->valid = false;
}

BodySolution BodySolver::solve_from(const BodyExcitation& excitation, double frequency_hz,
                                    const std::vector<double>& start_m, BodyContinuation* chord) const noexcept {
  BodySolution out;
  out.residual = kInf;
  const std::size_t n = axis_count();
  Frame6 fr;
  if (start_m.size() != n || !make_frame(m_system, m_rows, m_viscous, excitation, frequency_hz, fr)) return out;
  const std::vector<detail::SparseRow>& rows = m_sparse_rows;  // built once: a tenth of a solve per frequency
  detail::ChordLU* held = chord && chord->impl ? chord->impl.get() : nullptr;
  const detail::NewtonEnd<6> end = detail::newton(*this, rows, fr, m_options, start_m, held, kChordContraction);
  out.status = end.status;
  if (!end.evaluated) return out;
  const detail::Eval<6>& ev = end.ev;
  out.iterations = end.iterations;
  out.residual = ev.norm_inf;
  for (int i = 0; i < 6; ++i) {
    out.relative[static_cast<std::size_t>(i)] = ev.x(i);
    out.absolute[static_cast<std::size_t>(i)] = ev.x(i) + excitation.base_motion(fr.omega)[static_cast<std::size_t>(i)];
  }
  out.axis_amplitude_m = ev.g;
  out.axis_stiffness.resize(n);
  out.axis_range.resize(n);
  for (std::size_t e = 0; e < n; ++e) {
    out.axis_stiffness[e] = ev.k[e].k;
    out.axis_range[e] = ev.k[e].range;
  }
  out.stable = end.stable;
  return out;
}

std::vector<double> BodySolver::linear_start(const BodyExcitation& excitation, double frequency_hz,
                                             StiffnessState state) const noexcept {
  const std::size_t n = axis_count();
  Frame6 fr;
  if (!make_frame(m_system, m_rows, m_viscous, excitation, frequency_hz, fr)) return std::vector<double>(n, 0.0);
  const std::vector<double>& k = state == StiffnessState::Stuck ? m_stuck : m_slipping;
  try {
    std::vector<std::complex<double>> ke(n);
    for (std::size_t e = 0; e < n; ++e) ke[e] = std::complex<double>(k[e], m_loss[e]);
    return detail::linear_amplitudes(m_sparse_rows, fr, ke);
  } catch (...) {
    return std::vector<double>(n, 0.0);
  }
}

BodyPoint BodySolver::solve(const BodyExcitation& excitation, double frequency_hz) const noexcept {
  return detail::several_starts<BodyPoint>(*this, excitation, frequency_hz);
}

double BodySolver::equation_residual(const BodyExcitation& excitation, double frequency_hz,
                                     const CVec6& relative) const noexcept {
  Frame6 fr;
  if (!make_frame(m_system, m_rows, m_viscous, excitation, frequency_hz, fr)) return kInf;
  const double w = fr.omega;
  const Mat6 M = m_system.mass_matrix();
  const Mat6 C = m_system.damping_matrix();
  CVector6 z, kz = CVector6::Zero(), cz, mz;
  for (int i = 0; i < 6; ++i) z(i) = relative[static_cast<std::size_t>(i)];
  for (std::size_t e = 0; e < axis_count(); ++e) {
    std::complex<double> d = 0.0;
    for (int i = 0; i < 6; ++i) d += m_rows[e][i] * z(i);
    const AmplitudePoint k = axis_stiffness(e, std::abs(d));
    if (!finite(k)) return kInf;
    const std::complex<double> f = std::complex<double>(k.k.storage, k.k.loss) * d;
    for (int i = 0; i < 6; ++i) kz(i) += f * m_rows[e][i];
  }
  for (int r = 0; r < 6; ++r) {
    cz(r) = 0.0;
    mz(r) = 0.0;
    for (int c = 0; c < 6; ++c) {
      cz(r) += C[r][c] * z(c);
      mz(r) += M[r][c] * z(c);
    }
  }
  const std::complex<double> j(0.0, 1.0);
  const CVector6 res = kz + j * w * cz - w * w * mz - fr.rhs;
  const double scale = kz.cwiseAbs().maxCoeff() + w * cz.cwiseAbs().maxCoeff() + w * w * mz.cwiseAbs().maxCoeff() +
                       fr.rhs.cwiseAbs().maxCoeff();
  return scale > 0.0 ? res.cwiseAbs().maxCoeff() / scale : 0.0;
}

BodySweep sweep_body(const BodySolver& solver, const BodyExcitation& excitation,
                     const std::vector<double>& frequencies_hz, const BodySweepOptions& options) {
  excitation.validate();
  BodySweep out;
  out.excitation = excitation;
  const std::size_t n = frequencies_hz.size();
  out.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.points[i].frequency_hz = frequencies_hz[i];
  out.cancelled = !detail::sweep_both_ways<BodyContinuation>(solver, excitation, frequencies_hz, options, out.points);
  return out;
}

}  // namespace wri::iterative
