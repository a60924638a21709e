#pragma once
/// \file hysteresis_law.hpp
/// Time-domain restoring force of a rate-independent isolator, for alternating frequency-time
/// evaluation (HBM) and time integration.
///
/// A law keeps its memory in a caller-owned array of state_size() doubles, so one law object can
/// be shared by many threads, each with its own state. To implement a law, provide
///   - `state_size()`            number of doubles of internal state,
///   - `virgin_state(s)`         the state of the unloaded isolator at u = 0 (never loaded),
///   - `step(s, u_from, u_to)`   move the displacement monotonically from u_from to u_to, update
///                               s in place, return the force at u_to and the tangent dF/du there
///                               in the direction of the move. A step of any length is exact for
///                               piecewise-linear laws (Masing) and integrated to `kStepTolerance`
///                               for smooth laws (Bouc-Wen). A zero-length step leaves s unchanged
///                               and returns the tangent for the last direction of motion.
///   - `force(s, u)`             the force at displacement u with state s (no state change).
/// Laws are rate-independent: only the displacement path matters, not its speed.

#include <cstddef>

namespace wri {

/// Force and tangent stiffness at the end of a displacement step.
struct ForceTangent {
  double force = 0.0;    ///< F [N]
  double tangent = 0.0;  ///< dF/du in the direction of the step [N/m]
};

class HysteresisLaw {
 public:
  /// Relative local tolerance to which smooth laws integrate their internal state in step().
  static constexpr double kStepTolerance = 1e-12;

  virtual ~HysteresisLaw() = default;
  virtual std::size_t state_size() const noexcept = 0;
  virtual void virgin_state(double* state) const noexcept = 0;
  virtual ForceTangent step(double* state, double u_from, double u_to) const noexcept = 0;
  virtual double force(const double* state, double u) const noexcept = 0;

  /// True when F(-path) = -F(path) (no polynomial even terms, no exponential shaping): steady
  /// loops are point-symmetric and only odd harmonics appear.
  virtual bool is_odd_symmetric() const noexcept = 0;

  /// Tangent stiffness at small amplitude about the operating point u_s [N/m].
  virtual double small_amplitude_stiffness(double u_s) const noexcept = 0;
};

}  // namespace wri
