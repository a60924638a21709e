// The iterative amplitude-dependent method on a mounted linear carrier (wri/iterative/carrier.hpp):
// the Newton core of the rigid body (amplitude_newton.hpp) at a dynamic size.
#include "wri/iterative/carrier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/core.h>

#include "amplitude_newton.hpp"
#include "wri/core/body_system.hpp"

namespace wri::iterative {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
using cd = std::complex<double>;
using FrameN = detail::Frame<Eigen::Dynamic>;

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::vector<detail::SparseRow> sparse_rows(const CarrierSystem& s) {
  std::vector<detail::SparseRow> out(s.axes.size());
  for (std::size_t e = 0; e < s.axes.size(); ++e) {
    std::vector<std::pair<std::size_t, double>> r = s.axes[e].row;
    std::sort(r.begin(), r.end());
    for (const auto& [i, v] : r) {
      if (v == 0.0) continue;
      out[e].index.push_back(static_cast<int>(i));
      out[e].value.push_back(v);
    }
  }
  return out;
}

/// The frame of one frequency: D0 = K (1 + j eta) + j w C - w^2 M + sum_e j w c_e B_e^T B_e and
/// F0 = F + sum_e j w c_e s_e B_e^T; s_e = Y b_e (none when the base does not move).
bool make_frame(const CarrierSystem& sys, const std::vector<detail::SparseRow>& rows, const CarrierExcitation& x,
                double f_hz, FrameN& fr) noexcept {
  if (!(std::isfinite(f_hz) && f_hz > 0.0)) return false;
  if ((!x.axis_base.empty() && x.axis_base.size() != rows.size()) || (!x.force.empty() && x.force.size() != sys.size))
    return false;
  try {
    const auto n = static_cast<Eigen::Index>(sys.size);
    fr.omega = 2.0 * kPi * f_hz;
    const double w = fr.omega;
    fr.base.resize(n, n);
    fr.rhs = Eigen::VectorXcd::Zero(n);
    const cd kfac(1.0, sys.loss_factor);
    for (Eigen::Index r = 0; r < n; ++r)
      for (Eigen::Index c = 0; c < n; ++c) {
        const std::size_t at = static_cast<std::size_t>(r) * sys.size + static_cast<std::size_t>(c);
        cd v = kfac * sys.stiffness[at] - w * w * sys.mass[at];
        if (!sys.damping.empty()) v += cd(0.0, w * sys.damping[at]);
        fr.base(r, c) = v;
      }
    for (Eigen::Index i = 0; i < n && !x.force.empty(); ++i) fr.rhs(i) = x.force[static_cast<std::size_t>(i)];
    const double Y = x.base_displacement(w);
    fr.s.clear();
    if (Y != 0.0 && !x.axis_base.empty()) {
      fr.s.resize(rows.size());
      for (std::size_t e = 0; e < rows.size(); ++e) fr.s[e] = Y * x.axis_base[e];
    }
    for (std::size_t e = 0; e < rows.size(); ++e) {
      const double c = sys.axes[e].viscous_Ns_per_m;
      if (c == 0.0) continue;
      const cd jc(0.0, w * c);
      const detail::SparseRow& row = rows[e];
      for (std::size_t p = 0; p < row.index.size(); ++p) {
        for (std::size_t q = 0; q < row.index.size(); ++q)
          fr.base(row.index[p], row.index[q]) += jc * row.value[p] * row.value[q];
        if (!fr.s.empty()) fr.rhs(row.index[p]) += jc * fr.s[e] * row.value[p];
      }
    }
    bool ok = true;
    for (Eigen::Index r = 0; r < n; ++r) ok = ok && std::isfinite(fr.rhs(r).real()) && std::isfinite(fr.rhs(r).imag());
    return ok;
  } catch (...) {
    return false;
  }
}

}  // namespace

bool CarrierPoint::any_converged() const noexcept {
  for (const CarrierSolution& s : solutions)
    if (s.converged()) return true;
  return false;
}

struct CarrierContinuation::Impl : detail::ChordLU {};
CarrierContinuation::CarrierContinuation() : impl(std::make_unique<Impl>()) {}
CarrierContinuation::~CarrierContinuation() = default;
CarrierContinuation::CarrierContinuation(CarrierContinuation&&) noexcept = default;
CarrierContinuation& CarrierContinuation::operator=(CarrierContinuation&&) noexcept = default;
void CarrierContinuation::reset() noexcept {
  if (impl) impl->valid = false;
}

CarrierSolver::CarrierSolver(CarrierSystem system, Definition definition, CarrierOptions options)
    : m_system(std::move(system)), m_definition(definition), m_options(options) {
  m_system.validate();
  std::string why;
  if (!m_options.is_valid(&why)) throw std::invalid_argument(why);
  for (const CarrierAxis& a : m_system.axes) {
    m_models.emplace_back(a.model->amplitude_model(definition, 0.0));
    if (!m_models.back()) throw std::invalid_argument(fmt::format("{}: the model gave no amplitude model", a.name));
    const double zc = a.model->characteristic_displacement();
    if (!(std::isfinite(zc) && zc > 0.0))
      throw std::invalid_argument(fmt::format("{}: the model gives no characteristic displacement ({})", a.name, zc));
    m_floor.push_back(kFloorRatio * zc);
    m_stuck.push_back(stuck_stiffness(*a.model));
    m_slipping.push_back(slipping_stiffness(*a.model));
  }
  m_sparse_rows = sparse_rows(m_system);
}

AmplitudePoint CarrierSolver::axis_stiffness(std::size_t e, double amplitude_m) const noexcept {
  AmplitudePoint p = m_models[e]->at(std::max(amplitude_m, m_floor[e]));
  p.k.loss += m_system.axes[e].structural_loss_N_per_m;
  return p;
}

CarrierSolution CarrierSolver::solve_from(const CarrierExcitation& excitation, double frequency_hz,
                                          const std::vector<double>& start_m,
                                          CarrierContinuation* chord) const noexcept {
  CarrierSolution out;
  out.residual = kInf;
  const std::size_t n = axis_count();
  try {
    const std::vector<detail::SparseRow>& rows = m_sparse_rows;
    FrameN fr;
    if (start_m.size() != n || !make_frame(m_system, rows, excitation, frequency_hz, fr)) return out;
    detail::ChordLU* held = chord && chord->impl ? chord->impl.get() : nullptr;
    const detail::NewtonEnd<Eigen::Dynamic> end =
        detail::newton(*this, rows, fr, m_options, start_m, held, kChordContraction);
    out.status = end.status;
    if (!end.evaluated) return out;
    const detail::Eval<Eigen::Dynamic>& ev = end.ev;
    out.iterations = end.iterations;
    out.residual = ev.norm_inf;
    out.motion.assign(ev.x.data(), ev.x.data() + ev.x.size());
    out.deflection = ev.d;
    out.axis_amplitude_m = ev.g;
    out.axis_stiffness.resize(n);
    out.axis_range.resize(n);
    for (std::size_t e = 0; e < n; ++e) {
      out.axis_stiffness[e] = ev.k[e].k;
      out.axis_range[e] = ev.k[e].range;
    }
    out.stable = end.stable;
  } catch (...) {
    out.status = SolutionStatus::NotConverged;  // out of memory: no solution
  }
  return out;
}

std::vector<double> CarrierSolver::linear_start(const CarrierExcitation& excitation, double frequency_hz,
                                                StiffnessState state) const noexcept {
  const std::size_t n = axis_count();
  try {
    const std::vector<detail::SparseRow>& rows = m_sparse_rows;
    FrameN fr;
    if (!make_frame(m_system, rows, excitation, frequency_hz, fr)) return std::vector<double>(n, 0.0);
    const std::vector<double>& k = state == StiffnessState::Stuck ? m_stuck : m_slipping;
    std::vector<cd> ke(n);
    for (std::size_t e = 0; e < n; ++e) ke[e] = cd(k[e], m_system.axes[e].structural_loss_N_per_m);
    return detail::linear_amplitudes(rows, fr, ke);
  } catch (...) {
    return std::vector<double>(n, 0.0);
  }
}

std::vector<cd> CarrierSolver::linear_response(const CarrierExcitation& excitation, double frequency_hz,
                                               const std::vector<ComplexStiffness>& k) const {
  if (k.size() != axis_count()) return {};
  const std::vector<detail::SparseRow>& rows = m_sparse_rows;
  FrameN fr;
  if (!make_frame(m_system, rows, excitation, frequency_hz, fr)) return {};
  Eigen::MatrixXcd D = fr.base;
  Eigen::VectorXcd rhs = fr.rhs;
  for (std::size_t e = 0; e < rows.size(); ++e) {
    const cd ke = k[e].value();
    const detail::SparseRow& row = rows[e];
    for (std::size_t p = 0; p < row.index.size(); ++p) {
      for (std::size_t q = 0; q < row.index.size(); ++q)
        D(row.index[p], row.index[q]) += ke * row.value[p] * row.value[q];
      if (!fr.s.empty()) rhs(row.index[p]) += ke * fr.s[e] * row.value[p];
    }
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(D);
  const Eigen::VectorXcd x = lu.solve(rhs);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!(std::isfinite(x(i).real()) && std::isfinite(x(i).imag()))) return {};
  return std::vector<cd>(x.data(), x.data() + x.size());
}

CarrierPoint CarrierSolver::solve(const CarrierExcitation& excitation, double frequency_hz) const noexcept {
  try {
    return detail::several_starts<CarrierPoint>(*this, excitation, frequency_hz);
  } catch (...) {
    CarrierPoint p;
    p.frequency_hz = frequency_hz;
    return p;
  }
}

double CarrierSolver::equation_residual(const CarrierExcitation& excitation, double frequency_hz,
                                        const std::vector<cd>& motion) const noexcept {
  try {
    const std::size_t n = m_system.size;
    if (motion.size() != n || !(std::isfinite(frequency_hz) && frequency_hz > 0.0)) return kInf;
    const double w = 2.0 * kPi * frequency_hz;
    const double Y = excitation.base_displacement(w);
    const Eigen::Map<const Eigen::VectorXcd> x(motion.data(), static_cast<Eigen::Index>(n));
    const auto N = static_cast<Eigen::Index>(n);
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> K(
        m_system.stiffness.data(), N, N),
        M(m_system.mass.data(), N, N);
    const Eigen::VectorXcd kx = std::complex<double>(1.0, m_system.loss_factor) * (K.cast<cd>() * x);
    const Eigen::VectorXcd mx = M.cast<cd>() * x;
    Eigen::VectorXcd cx = Eigen::VectorXcd::Zero(N);
    if (!m_system.damping.empty()) {
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> C(
          m_system.damping.data(), N, N);
      cx = C.cast<cd>() * x;
    }
    Eigen::VectorXcd iso = Eigen::VectorXcd::Zero(N), f = Eigen::VectorXcd::Zero(N);
    for (std::size_t i = 0; i < n && !excitation.force.empty(); ++i)
      f(static_cast<Eigen::Index>(i)) = excitation.force[i];
    for (std::size_t e = 0; e < axis_count(); ++e) {
      const CarrierAxis& a = m_system.axes[e];
      cd d = 0.0;
      for (const auto& [i, v] : a.row) d += v * x(static_cast<Eigen::Index>(i));
      const double s = Y * (excitation.axis_base.empty() ? 0.0 : excitation.axis_base[e]);
      d -= s;
      const AmplitudePoint k = axis_stiffness(e, std::abs(d));
      if (!detail::finite_point(k)) return kInf;
      const cd force = (cd(k.k.storage, k.k.loss) + cd(0.0, w * a.viscous_Ns_per_m)) * d;  // on the carrier: -force
      for (const auto& [i, v] : a.row) iso(static_cast<Eigen::Index>(i)) += force * v;
    }
    const std::complex<double> j(0.0, 1.0);
    const Eigen::VectorXcd res = kx + iso + j * w * cx - w * w * mx - f;
    const double scale = kx.cwiseAbs().maxCoeff() + iso.cwiseAbs().maxCoeff() + w * cx.cwiseAbs().maxCoeff() +
                         w * w * mx.cwiseAbs().maxCoeff() + f.cwiseAbs().maxCoeff();
    return scale > 0.0 ? res.cwiseAbs().maxCoeff() / scale : 0.0;
  } catch (...) {
    return kInf;
  }
}

CarrierSweep sweep_carrier(const CarrierSolver& solver, const CarrierExcitation& excitation,
                           const std::vector<double>& frequencies_hz, const CarrierSweepOptions& options) {
  if (!excitation.axis_base.empty() && excitation.axis_base.size() != solver.axis_count())
    throw std::invalid_argument(fmt::format("the excitation gives {} axis base factors for {} axes",
                                            excitation.axis_base.size(), solver.axis_count()));
  if (!excitation.force.empty() && excitation.force.size() != solver.system().size)
    throw std::invalid_argument(fmt::format("the excitation gives {} forces for {} coordinates",
                                            excitation.force.size(), solver.system().size));
  if (!std::isfinite(excitation.base_amplitude) || !all_finite(excitation.axis_base) || !all_finite(excitation.force))
    throw std::invalid_argument("the excitation holds a value that is not a finite number");
  CarrierSweep out;
  out.excitation = excitation;
  const std::size_t n = frequencies_hz.size();
  out.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.points[i].frequency_hz = frequencies_hz[i];
  out.cancelled =
      !detail::sweep_both_ways<CarrierContinuation>(solver, excitation, frequencies_hz, options, out.points);
  return out;
}

}  // namespace wri::iterative
