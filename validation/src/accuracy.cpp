#include "wri/validation/accuracy.hpp"

#include <cmath>
#include <stdexcept>

namespace wri::validation {

CurveComparison compare_curves(const std::vector<double>& f, const std::vector<double>& v,
                               const std::vector<double>& ref, const std::vector<bool>& valid,
                               double band_fraction) {
  const std::size_t n = f.size();
  if (v.size() != n || ref.size() != n || valid.size() != n)
    throw std::invalid_argument("compare_curves: frequency, value, reference and valid differ in size");
  std::size_t i_ref = n, i_val = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    if (i_ref == n || ref[i] > ref[i_ref]) i_ref = i;
    if (i_val == n || v[i] > v[i_val]) i_val = i;
  }
  if (i_ref == n) throw std::invalid_argument("compare_curves: no point is valid in both curves");
  CurveComparison c;
  double s_band = 0.0, s_out = 0.0;
  const double threshold = band_fraction * ref[i_ref];
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    const double e = std::abs(v[i] - ref[i]) / std::abs(ref[i]);
    if (ref[i] > threshold) {
      ++c.points_band;
      c.max_rel_band = std::max(c.max_rel_band, e);
      s_band += e * e;
    } else {
      ++c.points_outside;
      c.max_rel_outside = std::max(c.max_rel_outside, e);
      s_out += e * e;
    }
  }
  if (c.points_band) c.rms_rel_band = std::sqrt(s_band / c.points_band);
  if (c.points_outside) c.rms_rel_outside = std::sqrt(s_out / c.points_outside);
  c.peak_value_rel = (v[i_val] - ref[i_ref]) / ref[i_ref];
  c.peak_frequency_rel = (f[i_val] - f[i_ref]) / f[i_ref];
  return c;
}

}  // namespace wri::validation
