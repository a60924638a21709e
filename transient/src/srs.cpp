#include "wri/transient/srs.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

namespace wri::transient {

std::vector<SrsPoint> shock_response_spectrum(const std::vector<double>& accel, double dt,
                                              const std::vector<double>& frequencies_hz, double zeta) {
  if (!(std::isfinite(dt) && dt > 0.0)) throw std::invalid_argument(fmt::format("SRS: sample interval {} s", dt));
  if (accel.empty()) throw std::invalid_argument("SRS: empty record");
  if (!(zeta >= 0.0 && zeta < 1.0))
    throw std::invalid_argument(fmt::format("SRS: damping ratio {} is outside [0, 1)", zeta));
  std::vector<SrsPoint> out;
  out.reserve(frequencies_hz.size());
  for (double f : frequencies_hz) {
    if (!(std::isfinite(f) && f > 0.0)) throw std::invalid_argument(fmt::format("SRS: frequency {} Hz", f));
    // Smallwood's ramp-invariant coefficients (srs.hpp).
    const double w = 2.0 * M_PI * f, wd = w * std::sqrt(1.0 - zeta * zeta);
    const double E = std::exp(-zeta * w * dt), K = wd * dt, C = E * std::cos(K), S = E * std::sin(K);
    const double Sp = S / K;
    const double b0 = 1.0 - Sp, b1 = 2.0 * (Sp - C), b2 = E * E - Sp;
    const double a1 = 2.0 * C, a2 = -E * E;
    double y1 = 0.0, y2 = 0.0, x1 = 0.0, x2 = 0.0, hi = 0.0, lo = 0.0;
    for (double x : accel) {
      const double y = b0 * x + b1 * x1 + b2 * x2 + a1 * y1 + a2 * y2;
      hi = std::max(hi, y);
      lo = std::min(lo, y);
      x2 = x1, x1 = x, y2 = y1, y1 = y;
    }
    out.push_back({f, std::max(hi, -lo), hi, lo});
  }
  return out;
}

std::vector<double> octave_frequencies(double f_lo, double f_hi, int per_octave) {
  if (!(std::isfinite(f_lo) && std::isfinite(f_hi) && f_lo > 0.0 && f_hi > f_lo) || per_octave < 1)
    throw std::invalid_argument(
        fmt::format("SRS frequencies: need 0 < f_lo < f_hi and >= 1 per octave, got {} .. {} Hz, {} per octave", f_lo,
                    f_hi, per_octave));
  std::vector<double> f;
  const double step = std::pow(2.0, 1.0 / per_octave);
  for (int i = 0;; ++i) {
    const double v = f_lo * std::pow(step, i);
    if (v >= f_hi * (1.0 - 1e-9)) break;
    f.push_back(v);
  }
  f.push_back(f_hi);
  return f;
}

bool srs_sample_rate_ok(double dt, double f_max_hz) noexcept {
  return dt > 0.0 && f_max_hz > 0.0 && 1.0 / (dt * f_max_hz) >= kSrsMinSamplesPerPeriod * (1.0 - 1e-12);
}

double half_sine_srs_undamped(double A, double tau, double f) {
  if (!(std::isfinite(A) && A > 0.0 && std::isfinite(tau) && tau > 0.0 && std::isfinite(f) && f > 0.0))
    throw std::invalid_argument("half_sine_srs_undamped: the peak, duration and frequency must be finite and > 0");
  double w = 2.0 * M_PI * f;
  const double W = M_PI / tau;
  if (std::abs(w - W) <= 1e-9 * W) w = W * (1.0 + 1e-9);  // the limit w -> W, to 1e-9
  const double g = A * w * w / (w * w - W * W);
  auto primary = [&](double t) { return std::abs(g * (std::sin(W * t) - (W / w) * std::sin(w * t))); };
  const int n = 4000;
  double best = 0.0;
  int ib = 0;
  for (int i = 0; i <= n; ++i) {
    const double v = primary(tau * i / n);
    if (v > best) best = v, ib = i;
  }
  // Golden section between the best grid point's neighbours (the maximum is smooth there).
  double a = tau * std::max(ib - 1, 0) / n, b = tau * std::min(ib + 1, n) / n;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a), fc = primary(c), fd = primary(d);
  for (int it = 0; it < 60; ++it) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - r * (b - a), fc = primary(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + r * (b - a), fd = primary(d);
    }
  }
  best = std::max({best, fc, fd});
  const double residual = 2.0 * A * W * w * std::abs(std::cos(w * tau / 2.0)) / std::abs(w * w - W * W);
  return std::max(best, residual);
}

}  // namespace wri::transient
