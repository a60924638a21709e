#pragma once
/// \file bouc_wen.hpp
/// Bouc-Wen hysteresis in the thesis's dimensional form (eq. 3.15-3.17):
///   F = k_inf u + z,   dz/du = alpha - |z|^n (gamma + beta sgn(du z))
/// and the modified Bouc-Wen model (eq. 3.18-3.21):
///   F = b^(c u) [g1 u + g2 sgn(u) u^2 + g3 u^3 + z]   with the same z law.
/// No closed-form describing function: it is computed from the steady periodic loop and, for
/// use inside sweeps, tabulated once per model (see describing_function.hpp).

#include <array>

#include "wri/core/isolator_model.hpp"

namespace wri {

struct BoucWenParameters {
  double alpha = 0.0;  ///< initial hysteretic stiffness [N/m]
  double beta = 0.0;   ///< [N^(1-n)/m], multiplies sgn(du z)
  double gamma = 0.0;  ///< [N^(1-n)/m]
  double n = 1.0;      ///< sharpness of the yield transition [-]
};

class BoucWenModel final : public IsolatorModel, public HysteresisLaw {
 public:
  /// Plain Bouc-Wen: F = k_inf u + z.
  BoucWenModel(double k_inf, BoucWenParameters p);
  /// Modified Bouc-Wen: F = b^(c u) [g1 u + g2 sgn(u) u^2 + g3 u^3 + z].
  BoucWenModel(std::array<double, 3> poly, double b, double c, BoucWenParameters p);

  bool is_modified() const noexcept { return m_modified; }
  const BoucWenParameters& parameters() const noexcept { return m_p; }
  const std::array<double, 3>& poly() const noexcept { return m_poly; }
  double b() const noexcept { return m_b; }
  double c() const noexcept { return m_c; }

  /// dz/du on a move in direction s = +-1.
  double z_rate(double z, int direction) const noexcept;
  /// Force for given z and u, and its partial derivatives.
  double force_of(double z, double u) const noexcept;
  double dforce_dz(double u) const noexcept;
  double dforce_du(double z, double u) const noexcept;

  // IsolatorModel
  std::string kind() const override;
  std::unique_ptr<AmplitudeModel> amplitude_model(Definition definition,
                                                  double preload_m = 0.0) const override;
  AmplitudePoint complex_stiffness(double amplitude_m, Definition definition,
                                   double preload_m = 0.0) const override;
  const HysteresisLaw* hysteresis_law() const noexcept override { return this; }
  double static_force(double preload_m) const override;
  double characteristic_displacement() const noexcept override;

  // HysteresisLaw: state = [last direction, z]
  std::size_t state_size() const noexcept override { return 2; }
  void virgin_state(double* state) const noexcept override;
  ForceTangent step(double* state, double u_from, double u_to) const noexcept override;
  double force(const double* state, double u) const noexcept override;
  bool is_odd_symmetric() const noexcept override;
  double small_amplitude_stiffness(double u_s) const noexcept override;

 private:
  bool m_modified;
  std::array<double, 3> m_poly;  // plain: {k_inf, 0, 0}
  double m_b = 1.0, m_c = 0.0, m_log_b = 0.0;
  BoucWenParameters m_p;
};

}  // namespace wri
