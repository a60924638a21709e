// libFuzzer target: model evaluation from fuzzed parameters. The input is a model kind, flags and
// raw doubles (seeds in seeds/models/ hold the parameters of validation/cases/, see
// make_model_seeds.py); every model that its constructor accepts must give a k(Z) without NaN at
// every finite Z > 0 (amplitude_model.hpp), and the Masing family a NaN-free steady loop.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "fuzz_support.hpp"
#include "wri/core/bouc_wen.hpp"
#include "wri/core/dahl.hpp"
#include "wri/core/masing.hpp"
#include "wri/core/steady_loop.hpp"
#include "wri/core/table_model.hpp"

namespace {

// Parameters are fuzzed over 24 decades of magnitude (N/m, N, m, 1/m alike): wide beyond any
// isolator, but not into the subnormal or 1e300 range where products of two legal doubles over- or
// underflow whatever the code does. Amplitudes and preloads up to 10 m.
constexpr double kSmallest = 1e-12, kLargest = 1e12, kLargestDisplacement = 10.0;

/// Layout: byte 0 kind, byte 1 flags (bit 0 secant, bit 1 preload), byte 2 count, then doubles.
struct Reader {
  const std::uint8_t* data;
  std::size_t size, at = 3;
  std::uint8_t byte(std::size_t i) const { return i < size ? data[i] : 0; }
  bool plausible = true;  ///< every value so far within kSmallest .. kLargest in magnitude (or 0)
  double next() {
    double v = 0.0;
    if (at + sizeof v <= size) std::memcpy(&v, data + at, sizeof v);
    at += sizeof v;
    if (!(std::isfinite(v) && (v == 0.0 || (std::abs(v) >= kSmallest && std::abs(v) <= kLargest)))) plausible = false;
    return v;
  }
};

std::vector<wri::JenkinsElement> elements(Reader& r, int n) {
  std::vector<wri::JenkinsElement> e;
  for (int i = 0; i < n; ++i) {
    const double k = r.next(), y = r.next();
    e.push_back({k, y});
  }
  return e;
}

/// `closed_form`: the Masing family and tables, cheap through amplitude_model() and with a
/// steady loop checked too; Bouc-Wen and Dahl go through one exact complex_stiffness() (their
/// amplitude_model() tabulates the whole amplitude range, too slow per fuzz input).
void check(const wri::IsolatorModel& m, wri::Definition def, double z, double u_s, bool closed_form) {
  if (!closed_form) {
    const wri::AmplitudePoint p = m.complex_stiffness(z, def, u_s);
    wri::fuzz::require_not_nan(p.k.storage, "k'(Z), exact");
    wri::fuzz::require_not_nan(p.k.loss, "k''(Z), exact");
    return;
  }
  const auto model = m.amplitude_model(def, u_s);
  const wri::AmplitudePoint p = model->at(z);
  wri::fuzz::require_not_nan(p.k.storage, "k'(Z)");
  wri::fuzz::require_not_nan(p.k.loss, "k''(Z)");
  wri::fuzz::require_not_nan(model->small_amplitude_storage(), "small-amplitude stiffness");
  if (!m.hysteresis_law()) return;
  const wri::SteadyLoop l = wri::steady_loop(*m.hysteresis_law(), z, u_s, 64);
  for (double f : l.force) wri::fuzz::require_not_nan(f, "steady-loop force");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  Reader r{data, size};
  const int kind = r.byte(0) % 5;
  const wri::Definition def = (r.byte(1) & 1) ? wri::Definition::Secant : wri::Definition::FirstHarmonic;
  const bool preloaded = (r.byte(1) & 2) != 0;
  const int count = r.byte(2) % 9;
  const double z = r.next();
  const double u_s = preloaded ? r.next() : 0.0;
  if (!(z > 0.0 && z <= kLargestDisplacement && std::abs(u_s) <= kLargestDisplacement) || !r.plausible) return 0;
  try {
    switch (kind) {
      case 0: {
        const double k_inf = r.next();
        const auto e = elements(r, count);
        if (r.plausible) check(wri::MasingModel(k_inf, e), def, z, u_s, true);
        break;
      }
      case 1: {
        const std::array<double, 3> g{r.next(), r.next(), r.next()};
        const auto e = elements(r, count);
        if (r.plausible) check(wri::MasingModel(g, e), def, z, u_s, true);
        break;
      }
      case 2: {
        const double k = r.next(), y = r.next(), u_c = r.next();
        if (r.plausible) check(wri::DahlModel(k, y, u_c), def, z, u_s, false);
        break;
      }
      case 3: {
        const double k_inf = r.next();
        wri::BoucWenParameters p;
        p.alpha = r.next(), p.beta = r.next(), p.gamma = r.next(), p.n = r.next();
        if (r.plausible) check(wri::BoucWenModel(k_inf, p), def, z, u_s, false);
        break;
      }
      default: {
        std::vector<wri::CharacterisationPoint> pts;
        for (int i = 0; i <= count; ++i) {
          const double a = r.next(), k = r.next(), eta = r.next();
          pts.push_back({a, k, eta});
        }
        if (!r.plausible) break;
        const wri::TableModel t(pts, def, "fuzz");
        check(t, def, z, 0.0, true);
        break;
      }
    }
  } catch (const std::invalid_argument&) {  // a rejected parameter set: a clean answer
  }
  return 0;
}
