#pragma once
/// \file fourier.hpp
/// The frequency <-> time half of alternating frequency-time (AFT) evaluation: a real FFT of one
/// period, planned once per sample count and process with FFTW and shared by every RealFourier of
/// that count, each executing it on its own arrays (the plan is the only FFTW object in wri; this
/// file is FFTW's one wrapper).
///
/// Harmonic convention: x(theta) = a_0 + sum_{h=1..H} (a_h cos(h theta) + b_h sin(h theta)), with
/// theta_j = 2 pi j / N. The coefficient vector is [a_0, a_1, b_1, ..., a_H, b_H] (2H + 1 values).

#include <memory>
#include <vector>

namespace wri::hbm {

class RealFourier {
 public:
  /// `samples` time points per period; needs samples > 2 * harmonics (no aliasing of H).
  RealFourier(int harmonics, int samples);
  ~RealFourier();
  RealFourier(const RealFourier&) = delete;
  RealFourier& operator=(const RealFourier&) = delete;
  RealFourier(RealFourier&&) noexcept;
  RealFourier& operator=(RealFourier&&) noexcept;

  int harmonics() const noexcept { return m_h; }
  int samples() const noexcept { return m_n; }

  /// Time samples (size samples()) from coefficients (size 2H + 1). Not thread-safe on one object
  /// (it uses the object's work arrays): one RealFourier per thread.
  void to_time(const double* coefficients, double* time) noexcept;
  /// Coefficients (size 2H + 1) of the time samples, truncated at H.
  void to_coefficients(const double* time, double* coefficients) noexcept;

 private:
  struct Plans;
  int m_h = 0, m_n = 0;
  std::unique_ptr<Plans> m_plans;
};

}  // namespace wri::hbm
