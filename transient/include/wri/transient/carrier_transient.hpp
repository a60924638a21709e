#pragma once
/// \file carrier_transient.hpp
/// Time integration of a linear carrier on many hysteretic isolator axes (core/carrier.hpp: a
/// flexible structure reduced by Craig-Bampton, its full model, or a rigid body written as six
/// coordinates) under a base acceleration pulse (docs/shock.md §Flexible structure). The same
/// integrator as the rigid body's (body_transient.hpp: Dormand-Prince steps, every axis's
/// reversals located, the laws committed per step, the energy balance); only the linear part
/// differs: dense M, K and C on n coordinates.
///
/// Coordinates relative to the base: X = z + r y(t), y the base translation along d (y'' = a(t),
/// the pulse) and r the carrier's motion under a unit base translation: the rigid translation with
/// B_e r = b_e on every axis and K r = 0, C r = 0 (for a free structure r is the translation of
/// every node along d, exact in Craig-Bampton coordinates too). Then the deflections are
/// d_e = B_e z exactly (no base displacement, which grows without bound after a pulse with a
/// velocity change, enters), and
///   M z'' + (C + sum c_e B_e^T B_e) z' + K z + sum B_e^T f_e(d_e, history) = -M r a(t).
/// r solves (K + k sum B_e^T B_e) r = k sum B_e^T b_e (k = the largest diagonal entry of K, or 1);
/// a carrier for which that r misses B_e r = b_e, K r = 0 or C r = 0 by more than
/// kRigidTranslationTolerance (grounded otherwise than through its axes) is refused.
///
/// Energy, in the frame translating with the base (relative coordinates z):
///   W_in = int z'^T (-M r a) dt = KE + E_K + W_visc + W_mount,
/// KE = z'^T M z' / 2, E_K = z^T K z / 2 the carrier's elastic energy (EnergyBalance::elastic_J),
/// W_visc the carrier's and the axes' dashpots, W_mount the work on the mounts.
///
/// A carrier with a loss factor (K (1 + j eta), structural damping) has no time-domain law and is
/// refused, as are axes with a structural loss or a model without a time-domain law (naming the
/// axis).
///
/// Thread safety: functions keep no state; concurrent calls on distinct inputs are safe.

#include <string>
#include <vector>

#include "wri/core/carrier.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/pulse.hpp"

namespace wri::transient {

/// See the file comment: relative to the largest entry of the term checked.
inline constexpr double kRigidTranslationTolerance = 1e-8;
/// The carrier's kReversalVelocityFloor (body_transient.hpp): reversals of an axis slower than this
/// times the fastest axis so far are not located. Higher than the body's: a Craig-Bampton basis
/// carries its eigensolver's round-off, so an axis the excitation does not drive (a shear axis
/// under a vertical pulse on a symmetric structure) moves at ~1e-9 of the driven ones and would
/// end most steps at a "reversal" (the example frame, 0.1 s: 10 942 reversals in 13 600 steps at
/// 1e-12, 2 288 in 5 056 at 1e-7, the peaks unchanged to 1e-8); the
/// hysteresis such an axis misses is of the order of its motion, below 1e-7 of the driven axes'.
inline constexpr double kCarrierReversalVelocityFloor = 1e-7;

/// An output of a carrier's transient.
struct CarrierOutput {
  enum class Kind {
    Acceleration,  ///< absolute acceleration row . X'' [m/s^2] (a DOF recovered from the coordinates)
    Deflection,    ///< an axis's deflection B_e X - b_e y = B_e z [m]
  };
  Kind kind = Kind::Acceleration;
  std::string name;         ///< the label ("dof:tip_z", "mount:A1.tc")
  std::vector<double> row;  ///< Acceleration: one entry per coordinate
  std::size_t axis = 0;     ///< Deflection: index into CarrierSystem::axes

  std::string label() const { return name; }
  bool is_relative() const noexcept { return kind == Kind::Deflection; }
};

using CarrierTransientResult = BasicTransientResult<CarrierOutput>;

/// The carrier's motion r under a unit base translation (file comment), given b_e per axis.
/// Throws std::invalid_argument when there is none (naming the condition missed and by how much).
std::vector<double> carrier_base_translation(const CarrierSystem& system, const std::vector<double>& axis_base);

/// The transient of `system` when its base accelerates by pulse(t) along the direction whose
/// components along the axes are `axis_base` (b_e = e . d, d a unit vector), from rest.
/// `outputs` empty: every axis's deflection. `axis_labels` (empty, or one per axis) name the
/// axes in TransientResult::axes (default: CarrierAxis::name). options.outputs must be empty (the
/// body's outputs). Throws std::invalid_argument for an invalid system, pulse or option, a loss
/// factor, structural loss or a model without a time-domain law (naming the axis), an output row
/// of the wrong size or an axis outside the system, and as carrier_base_translation.
CarrierTransientResult simulate_shock(const CarrierSystem& system, const std::vector<double>& axis_base,
                                      const Pulse& pulse, const std::vector<CarrierOutput>& outputs,
                                      const TransientOptions& options = {},
                                      const std::vector<std::string>& axis_labels = {});

}  // namespace wri::transient
