#pragma once
// Internal: the time half of AFT. An AftLaw evaluates the steady periodic force of one isolator at
// N samples of its displacement and, optionally, the product G = (df/du) Q of the exact
// derivative of the sampled force with respect to the samples and a given N x n_q matrix Q (the
// synthesis matrix: row j holds the basis functions at theta_j). solver.hpp documents the
// periodic states and the derivatives.

#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "wri/core/isolator_model.hpp"

namespace wri::hbm::detail {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Rows of the tangent march (AftLaw::tangent_states): views of rows of the caller's RowMat.
using RowIn = Eigen::Ref<const Eigen::RowVectorXd>;
using RowOut = Eigen::Ref<Eigen::RowVectorXd>;

/// The derivative of a law whose sampled force depends on u at its own sample and at a few
/// reversal samples only (Jenkins elements): df_j/du_k = d_j [k = j] - sum_s a(j, s) [k = r_s].
/// Column s of a is a sum of runs: an element stuck since its clamp at r_s adds its k_i over the
/// contiguous (cyclic) samples until it clamps again. Then P (df/du) Q needs one FFT of d, one
/// difference of prefix sums of P per run and one outer product per reversal, instead of an
/// N n_q^2 GEMM.
struct SparseTangent {
  static constexpr int kMaxAnchors = 16;
  struct Run {
    int slot;    ///< index into anchors
    int begin;   ///< first sample
    int length;  ///< samples begin, begin + 1, ... (mod N)
    double k;    ///< the element's stiffness
  };
  std::vector<double> d;     ///< N
  std::vector<int> anchors;  ///< r_s, distinct
  std::vector<Run> runs;
};

class AftLaw {
 public:
  virtual ~AftLaw() = default;
  /// After evaluate() with a Jacobian request: the structured derivative if the law produced one
  /// (then g was not written), else nullptr (g holds (df/du) Q).
  virtual const SparseTangent* sparse() const noexcept { return nullptr; }
  /// u, f: N samples. Returns false when no periodic state was found.
  virtual bool evaluate(const double* u, double* f, const RowMat* q, RowMat* g) = 0;
  /// Forget warm starts (smooth laws keep the last periodic state as the next start).
  virtual void reset() noexcept {}
  /// True when the law has internal state (hysteresis memory); false for a plain spring.
  virtual bool has_memory() const noexcept = 0;
  /// Floquet: the monodromy matrix of the perturbation equation m dz'' + c dz' + n df = 0 over
  /// the period of the last evaluate(u) (same u), with the law linearised as the exact discrete
  /// map of the AFT march and (dz, dz') advanced by the trapezoidal rule (Newmark, average
  /// acceleration) on the sample grid, dt = 2 pi / (w N). State (dz, dz', law perturbations).
  virtual void monodromy(const double* u, double omega, double mass, double damping, double iso,
                         Eigen::MatrixXd& m) = 0;

  /// The tangent march: the same discrete perturbation map of the law as monodromy(), for a caller
  /// that marches the mechanical part itself (the rigid body, body.hpp, with one law per mount
  /// axis). Along the period of the last evaluate(u) (same u, kept until the march ends), from
  /// sample `start`, the law's perturbation is linear in the deflection perturbations dd on the
  /// sample grid and in m internal perturbation states (the memory the law carries past `start`):
  /// over step s (sample start + s to start + s + 1) the force perturbation is
  /// df = kt dd_(s+1) + rho, rho linear in the past. Every perturbation is a row over the caller's
  /// `cols` columns (the columns of its monodromy matrix). Order of the calls:
  ///   m = tangent_states(u, start); tangent_begin(cols, offset); kt_0 = tangent_start(dd_0, rho_0);
  ///   for s = 0 .. N - 1: kt = tangent_predict(s, dd_s, rho); (dd_(s+1) solved) tangent_advance(s, dd_s, dd_(s+1));
  ///   tangent_end(mono, row).
  /// tangent_states() returns m, or -1 when the law has no tangent march (the generic path).
  virtual int tangent_states(const double* /*u*/, int /*start*/) { return -1; }
  /// False when tangent_states() needs no preceding evaluate(u) (the law rebuilds its march from u).
  virtual bool tangent_needs_evaluate() const noexcept { return true; }
  /// The internal states start as unit columns offset .. offset + m - 1.
  virtual void tangent_begin(Eigen::Index /*cols*/, Eigen::Index /*offset*/) {}
  /// df_0 = kt_0 dd_0 + rho_0 at the start sample; returns kt_0.
  virtual double tangent_start(const RowIn& /*dd0*/, RowOut /*rho*/) { return 0.0; }
  virtual double tangent_predict(int /*s*/, const RowIn& /*dd*/, RowOut /*rho*/) { return 0.0; }
  virtual void tangent_advance(int /*s*/, const RowIn& /*dd*/, const RowIn& /*dd_next*/) {}
  /// The m internal states after the period into rows row .. row + m - 1 of mono.
  virtual void tangent_end(Eigen::MatrixXd& /*mono*/, Eigen::Index /*row*/) const {}

  /// The sparse form of the march (Jenkins elements): rho changes only where an element sticks or
  /// slips, and the law needs dd at a few samples only (its clamp samples). A law that has it may
  /// be marched, instead of tangent_predict() and tangent_advance(), by: for s = 0 .. N - 1:
  ///   f = tangent_events(s); if (f & kTangentNeedsDd) tangent_anchor(s, dd_s);
  ///   if (f & kTangentRhoChanged) tangent_rho(rho) (else rho is the previous step's); kt = tangent_kt(s);
  /// then tangent_close(dd_N) before tangent_end(). The same map as the dense calls up to rounding.
  virtual bool tangent_sparse() const noexcept { return false; }
  /// Step s's clamp events (to sample start + s + 1): kTangentNeedsDd, kTangentRhoChanged or'ed.
  virtual int tangent_events(int /*s*/) { return 0; }
  /// dd_s, when tangent_events(s) asked for it.
  virtual void tangent_anchor(int /*s*/, const RowIn& /*dd*/) {}
  /// rho over the current step (after tangent_anchor()).
  virtual void tangent_rho(RowOut /*rho*/) {}
  /// kt over the current step (after tangent_rho() when rho changed).
  virtual double tangent_kt(int /*s*/) { return 0.0; }
  /// dd_N at the end of the period.
  virtual void tangent_close(const RowIn& /*dd_n*/) {}
};

/// Flags of AftLaw::tangent_events().
inline constexpr int kTangentNeedsDd = 1;
inline constexpr int kTangentRhoChanged = 2;

/// A Floquet multiplier counts as on the unit circle up to this (neutral memory modes: the offset
/// of a Jenkins element that never slips is kept exactly, |mu| = 1).
constexpr double kFloquetTol = 1e-6;

/// The generic path (any HysteresisLaw, solver.hpp): a period closes when the largest change of
/// the sampled force from the previous period, and its geometric extrapolation, are within this
/// fraction of the largest force (or the change is rounding, 64 eps of it); at most
/// kGenericMaxCycles periods from the virgin state.
constexpr double kGenericLoopClosure = 1e-12;
constexpr int kGenericMaxCycles = 1000;
/// Central-difference step of the generic path's Jacobian, relative to half the span of the sampled
/// displacement.
constexpr double kGenericFdStep = 1e-5;
/// Forward-difference step of the generic path's monodromy, relative to the same scale: small
/// enough that no sample increment near the maximum changes sign under the perturbation.
constexpr double kGenericMonodromyStep = 1e-8;

/// The specialised path for Masing, Bouc-Wen and Dahl models, the generic path for every other law
/// (and for every law when `generic`). Throws std::invalid_argument when the model has no
/// time-domain law (measured tables).
std::unique_ptr<AftLaw> make_aft_law(const IsolatorModel& model, double preload_m, int samples, bool generic = false);

/// The generic path on `law` (aft_generic.cpp); length_floor_m: the least displacement scale of
/// its differences.
std::unique_ptr<AftLaw> make_generic_aft_law(const HysteresisLaw& law, double preload_m, double length_floor_m,
                                             int samples);

/// The default AFT sample count N of a law at H harmonics (Options::samples = 0; solver.hpp).
int default_aft_samples(int h, const IsolatorModel& model, bool generic);

/// True when make_aft_law() takes the generic path for this model.
bool takes_generic_path(const IsolatorModel& model, bool generic) noexcept;

}  // namespace wri::hbm::detail
