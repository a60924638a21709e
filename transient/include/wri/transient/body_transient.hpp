#pragma once
/// \file body_transient.hpp
/// Time integration of a rigid body on many hysteretic isolators (docs/shock.md): the exact
/// time-domain reference of the body, under a base acceleration pulse (shock) or under harmonic
/// excitation until the response is periodic (the reference for harmonic balance on the body).
///
/// Equation, in the motion relative to the base z = q - q_b (q the CG motion, docs/multibody.md
/// §Kinematics; the base translates rigidly, q_b = (y_b, 0)):
///   M z'' + C z' + sum_e B_e^T f_e(d_e, history) = -M q_b''(t) + F(t),   d_e = B_e z,
/// each mount axis e its own hysteresis law state (the axis model's IsolatorModel::hysteresis_law),
/// f_e its force. A single-axis system (mass m on n identical isolators along z, preload u_s) is the
/// special case of one mount at the CG whose tc axis carries n [f(u_s + d) - f(u_s)].
///
/// Integrator: Dormand-Prince 5(4) steps (numerics::dopri5_step, the project's one integrator) on
/// y = (z, z', W_in, W_visc, W_mount). Every stage of a step evaluates each law from its state
/// committed at the step start, moved monotonically to the stage's deflection (laws are rate
/// independent, so this is exact while the deflection path within the step is monotonic). A step
/// in which any axis's deflection rate B_e z' changes sign is cut back to the first such reversal
/// (Illinois regula falsi on the step length, each trial a full step from the committed states), so
/// no step contains a reversal of any axis; the laws are committed at each accepted step's end.
/// A reversal of an axis moving slower than kReversalVelocityFloor times the fastest axis so far is
/// not located (an axis at rest by symmetry would otherwise reverse on round-off at every step).
/// Error norm: max over z, z' of |e_i| / (rtol (max(|y_i|, |y5_i|) + s_i)), s_i the largest |y_i|
/// so far (at least a scale from the excitation; rotations scaled by the radius of gyration).
/// Steps end on every breakpoint of the excitation (pulse end, measured samples, period ends).
///
/// Energy (relative frame): d/dt (z'^T M z' / 2) = z'^T (-M q_b'' + F) - z'^T C z' - sum f_e d_e',
/// so with W_in = int z'^T (-M q_b'' + F) dt (the work of the base's inertia load and the applied
/// loads), W_visc = int z'^T C z' dt and W_mount = int sum f_e d_e' dt (quadratures integrated
/// with the state), W_in = KE + W_visc + W_mount holds to the integrator's accuracy; its residual
/// is the energy balance error. W_mount = stored + dissipated per axis; the stored energy is known
/// for the Masing family (parallel spring energy + sum H_i^2 / (2 k_i)), so the hysteretic
/// dissipation is W_mount - stored where every law is of that family, and NaN otherwise (then, once
/// the body has come to rest, W_mount is all dissipated).
///
/// Structural loss (a constant loss stiffness) has no time-domain law: a system with one is refused
/// (std::invalid_argument naming the mount axis), as by the single-axis shooting reference. A model
/// without a time-domain law (a measured table) is refused the same way.
///
/// Thread safety: functions keep no state; concurrent calls on distinct inputs are safe.

#include <complex>
#include <string>
#include <vector>

#include "wri/core/body_excitation.hpp"
#include "wri/core/body_system.hpp"
#include "wri/core/system.hpp"
#include "wri/transient/pulse.hpp"

namespace wri::transient {

/// See the file comment: reversals of slower axes are not located.
inline constexpr double kReversalVelocityFloor = 1e-12;

enum class TransientStatus {
  Ok,                 ///< integrated to the end time
  IntegrationFailed,  ///< the step size underflowed or a state became non-finite
  TooManySteps,       ///< more than TransientOptions::max_steps step attempts
};
const char* to_string(TransientStatus s) noexcept;  ///< "ok", "integration_failed", "too_many_steps"

/// The body system a single-axis system stands for: mass m with inertia m r^2 (r = 0.1 m, it does
/// not rotate), one mount "isolators" at the CG, tc = +z (models: shear and roll null, carrying no
/// force). Integrating it applies n, u_s and f(u_s) of `system` (see simulate_shock's overload).
BodySystem single_axis_body(const System& system);

struct TransientOptions {
  double rtol = 1e-9;              ///< step tolerance (file comment)
  double duration_s = 0.0;         ///< end time; 0: pulse end + kDefaultFreeTime_s
  double sample_interval_s = 0.0;  ///< uniform output samples; 0: min(pulse duration / 200, end / 4096)
  double max_step_s = 0.0;         ///< largest step; 0: min(pulse duration / 8, end / 64)
  long max_steps = 5000000;        ///< step attempts before TooManySteps
  /// What to record: cg and point outputs give absolute acceleration [m/s^2, rad/s^2], mount
  /// outputs the axis's deflection [m]. Empty: default_body_outputs.
  std::vector<BodyOutput> outputs;
  static constexpr double kDefaultFreeTime_s = 0.25;
};

/// Largest deflection of one mount axis over the whole transient, both signs [m]: exact (every
/// extremum of a deflection is a located reversal, a step end).
struct AxisExtremes {
  std::string mount;
  int axis = 0;  ///< 0 tc, 1 shear, 2 roll
  double max_m = 0.0, min_m = 0.0;
  std::string name;           ///< the label when not empty (a carrier's axis); else from mount and axis
  std::string label() const;  ///< "mount:NAME.tc"
};

struct EnergyBalance {
  double input_J = 0.0;       ///< W_in at the end
  double kinetic_J = 0.0;     ///< relative kinetic energy z'^T M z' / 2 at the end
  double elastic_J = 0.0;     ///< a carrier's own elastic energy z^T K z / 2 at the end (0 for a body)
  double viscous_J = 0.0;     ///< dissipated by the dashpots
  double mount_work_J = 0.0;  ///< work done on the mounts (stored + dissipated in them)
  double stored_J = 0.0;      ///< elastic energy in the mounts at the end; NaN when a law's is unknown
  double hysteretic_J = 0.0;  ///< mount_work - stored; NaN when stored is
  /// max over the step ends of |W_in - KE - W_visc - W_mount| (KE with a carrier's elastic
  /// energy), divided by the largest of W_in, KE, W_visc, |W_mount| over the transient.
  double relative_error = 0.0;
};

struct IntegratorStats {
  long accepted = 0, rejected = 0, evaluations = 0;
  long reversals = 0;  ///< located axis reversals (each ends a step)
};

/// The transient of a system whose outputs are of type Output (BodyOutput for a body,
/// CarrierOutput for a carrier: carrier_transient.hpp).
template <class Output>
struct BasicTransientResult {
  TransientStatus status = TransientStatus::Ok;
  std::string message;
  std::vector<Output> outputs;
  std::vector<double> time_s;               ///< uniform samples from 0
  std::vector<double> base_accel_m_per_s2;  ///< the base acceleration along the direction
  std::vector<std::vector<double>> values;  ///< values[o][i]: output o at time_s[i] (see options)
  std::vector<double> peak;                 ///< per output: max |value| over samples and step ends
  std::vector<AxisExtremes> axes;           ///< every mount axis with a model
  EnergyBalance energy;
  IntegratorStats stats;
  double end_time_s = 0.0;  ///< time reached
  bool ok() const noexcept { return status == TransientStatus::Ok; }
};
using TransientResult = BasicTransientResult<BodyOutput>;

/// The transient of `system` when its base accelerates by pulse(t) along `base_direction` (any
/// length > 0), from rest. Throws std::invalid_argument for a zero direction, an invalid pulse or
/// option, structural loss or a model without a time-domain law (naming the mount axis).
TransientResult simulate_shock(const BodySystem& system, const Pulse& pulse, const Vec3& base_direction,
                               const TransientOptions& options = {});
/// The single-axis system, its base accelerating by pulse(t) along z (outputs: cg.z acceleration
/// and mount:isolators.tc deflection unless chosen on single_axis_body(system)).
TransientResult simulate_shock(const System& system, const Pulse& pulse, const TransientOptions& options = {});

/// How periodic_response finds the periodic steady state.
enum class PeriodicMethod {
  /// Shooting: plain periods first, at least PeriodicOptions::transient_periods and for as long
  /// as the periods still needed to the tolerance, predicted from the last period's contraction,
  /// are fewer than two forward-difference monodromies (strong hysteretic damping: then that is
  /// the fastest way to the orbit; after the first period the laws are settled on its turning
  /// points, which wipes a virgin start). Then Newton's method on the moving components
  /// of (z, z') at t = 0, F(y0) = y(T) - y0 = 0 (scaled as the change below), with a
  /// forward-difference monodromy (one extra period per unknown) reused with Broyden updates
  /// while the residual at least halves; a step that does not lower the residual is halved once,
  /// then plain periods are integrated from the last accepted start (8, 16, ...) and Newton
  /// starts again. The law states are not unknowns: at every Newton start each axis's law is the
  /// state periodic on the closed path through that start's deflection and the axis's turning
  /// points of the last period (the law is rate independent: cycling it around those points, a
  /// few step() calls, no ODE, finds it). A component at rest after the plain periods (by
  /// symmetry) is not an unknown and stays at rest.
  Shooting,
  /// A plain run from the start until the period-to-period change is below the tolerance (slow
  /// where the only damping is hysteresis at small amplitude).
  Plain,
};

/// Periodic steady state under harmonic excitation.
struct PeriodicOptions {
  PeriodicMethod method = PeriodicMethod::Shooting;
  double rtol = 1e-10;  ///< step tolerance
  /// Convergence: the change of (z, z') over one period, max over the components of |y(T) - y(0)|
  /// relative to the period's largest |z| (translations and rotations x radius of gyration
  /// together) and w times it for z'.
  double periodicity_tolerance = 1e-8;
  int max_periods = 5000;           ///< periods integrated in all (transient, Newton, monodromy) before NotConverged
  int transient_periods = 3;        ///< Shooting: plain periods before Newton (at least 1)
  int samples_per_period = 256;     ///< for the first harmonic (trapezoid rule, exact below N / 2)
  std::vector<BodyOutput> outputs;  ///< empty: default_body_outputs
  /// Start {z(0) (6), z'(0) (6)} [m, rad, m/s, rad/s] (e.g. a harmonic-balance solution's state at
  /// t = 0, the phase of the excitation's cosine); every law is loaded monotonically from rest to
  /// its deflection there. Empty: from rest.
  std::vector<double> initial_state;
};

enum class PeriodicStatus { Converged, NotConverged, IntegrationFailed };
const char* to_string(PeriodicStatus s) noexcept;  ///< "converged", "not_converged", "integration_failed"

struct PeriodicOutput {
  BodyOutput output;
  /// First harmonic V of the output, value(t) ~ Re(V e^{j w t}): absolute motion for cg and point
  /// outputs, the deflection for mount outputs (as modal::linear_response's X and Z).
  std::complex<double> first_harmonic;
  double peak = 0.0;  ///< max |value(t)| over the last period
  /// value(t_k) over the last period, t_k = k T / N (N = PeriodicOptions::samples_per_period).
  std::vector<double> samples;
};

struct PeriodicResult {
  PeriodicStatus status = PeriodicStatus::NotConverged;
  std::string message;
  double frequency_hz = 0.0;
  int periods = 0;      ///< periods integrated (all of them: transient, Newton, monodromy)
  int iterations = 0;   ///< Shooting: Newton iterations (period-map evaluations at a new start)
  double change = 0.0;  ///< the last period's change (relative; PeriodicOptions::periodicity_tolerance)
  std::vector<PeriodicOutput> outputs;
  IntegratorStats stats;
  bool ok() const noexcept { return status == PeriodicStatus::Converged; }
};

/// The periodic steady state of the body under `excitation` at `frequency_hz` (harmonic base
/// motion along its direction, Re(Y d e^{j w t}) or its acceleration, and loads Re(f e^{j w t})),
/// by PeriodicOptions::method, until the change of (z, z') over one period falls below the
/// tolerance; returns the last period's first harmonic, peak and samples of every output.
/// Which orbit: the one the start leads to (the transient from rest or from initial_state); it is
/// not checked for stability. Throws std::invalid_argument as simulate_shock does, and for invalid
/// options.
PeriodicResult periodic_response(const BodySystem& system, const BodyExcitation& excitation, double frequency_hz,
                                 const PeriodicOptions& options = {});

}  // namespace wri::transient
