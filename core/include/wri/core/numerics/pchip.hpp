#pragma once
/// \file pchip.hpp
/// The one piecewise cubic Hermite interpolant of wri with shape-preserving slopes (PCHIP;
/// Fritsch & Carlson, SIAM J. Numer. Anal. 17 (1980); the end rule of Moler's pchip, Numerical
/// Computing with MATLAB §3.4).
///
/// Nodes x_0 < ... < x_{n-1}, values y_i, secants d_i = (y_{i+1} - y_i) / h_i, h_i = x_{i+1} - x_i.
/// Interior slopes (pchip_interior_slope): 0 where d_{i-1} d_i <= 0 (a local extremum, or a flat
/// side), else the weighted harmonic mean
///   s_i = (w1 + w2) / (w1 / d_{i-1} + w2 / d_i),  w1 = 2 h_i + h_{i-1},  w2 = h_i + 2 h_{i-1}.
/// End slopes (pchip_end_slope, from the end interval 0 and its neighbour 1):
///   s = ((2 h_0 + h_1) d_0 - h_0 d_1) / (h_0 + h_1),
///   s = 0 if s d_0 <= 0;  s = 3 d_0 if d_0 d_1 <= 0 and |s| > |3 d_0|.
/// The second condition is Moler's sign(d_0) ~= sign(d_1) with sign(0) = 0; where d_1 = 0 it cannot
/// fire (then |s| < 2 |d_0|), so `<= 0` and `< 0` give the same slopes. Two nodes: both slopes are
/// the secant; one node: zero. The interpolant is monotone on every interval where the data are,
/// and has no extremum between nodes that the data do not have.
///
/// Evaluation (hermite): with t = (x - x_i) / h_i,
///   p = (2t^3 - 3t^2 + 1) y_i + (t^3 - 2t^2 + t) h s_i + (-2t^3 + 3t^2) y_{i+1} + (t^3 - t^2) h s_{i+1}.
///
/// Thread safety: the functions are pure; a constructed Pchip is immutable and may be shared.
/// Failure: the Pchip constructor throws std::invalid_argument on empty or mismatched x and y, or on
/// x not strictly increasing.

#include <cstddef>
#include <vector>

namespace wri::numerics {

/// Interior slope at a node between intervals of widths h0 (left), h1 (right) and secants d0, d1.
double pchip_interior_slope(double h0, double h1, double d0, double d1) noexcept;

/// End slope from the end interval (width h0, secant d0) and its neighbour (h1, d1).
double pchip_end_slope(double h0, double h1, double d0, double d1) noexcept;

/// Cubic Hermite value at t in [0, 1] of an interval of width h with end values y0, y1 and slopes
/// s0, s1.
inline double hermite(double y0, double y1, double s0, double s1, double h, double t) noexcept {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * s0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * s1;
}

/// PCHIP slopes at the nodes x (strictly increasing, not checked) of the values get(i).
template <class Get>
void pchip_slopes(const std::vector<double>& x, const Get& get, std::vector<double>& s) {
  const std::size_t n = x.size();
  s.assign(n, 0.0);
  if (n < 2) return;
  if (n == 2) {
    s[0] = s[1] = (get(1) - get(0)) / (x[1] - x[0]);
    return;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
    s[i] = pchip_interior_slope(h0, h1, (get(i) - get(i - 1)) / h0, (get(i + 1) - get(i)) / h1);
  }
  const double h0 = x[1] - x[0], h1 = x[2] - x[1];
  s[0] = pchip_end_slope(h0, h1, (get(1) - get(0)) / h0, (get(2) - get(1)) / h1);
  const double g0 = x[n - 1] - x[n - 2], g1 = x[n - 2] - x[n - 3];
  s[n - 1] = pchip_end_slope(g0, g1, (get(n - 1) - get(n - 2)) / g0, (get(n - 2) - get(n - 3)) / g1);
}

/// Monotone cubic Hermite interpolant through strictly increasing x (the slopes above).
class Pchip {
 public:
  Pchip() = default;
  Pchip(std::vector<double> x, std::vector<double> y);
  double operator()(double x) const noexcept;  ///< holds the end values outside [x0, xn]
  double x_front() const noexcept { return m_x.front(); }
  double x_back() const noexcept { return m_x.back(); }
  const std::vector<double>& slopes() const noexcept { return m_d; }

 private:
  std::vector<double> m_x, m_y, m_d;
};

}  // namespace wri::numerics
