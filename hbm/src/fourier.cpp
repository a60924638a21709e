#include "wri/hbm/fourier.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>

#include <fftw3.h>

namespace wri::hbm {
namespace {
std::mutex& planner_mutex() {  // FFTW's planner is not thread-safe; execution is
  static std::mutex m;
  return m;
}

/// The forward and backward plan of one sample count, made once per process and shared by every
/// RealFourier of that size (planning cost more than a whole sweep of a small problem). Each
/// object executes them on its own arrays (FFTW's new-array execute: same size, out of place,
/// fftw_alloc alignment), so the transforms are those of a plan made for the object. The plans
/// stay until the process ends (reachable: not a leak).
struct SharedPlans {
  fftw_plan forward = nullptr, backward = nullptr;
};

const SharedPlans& plans_for(int samples) {  // call with planner_mutex() held
  static auto* registry = new std::map<int, SharedPlans>();
  const auto it = registry->find(samples);
  if (it != registry->end()) return it->second;
  double* time = fftw_alloc_real(static_cast<std::size_t>(samples));
  fftw_complex* freq = fftw_alloc_complex(static_cast<std::size_t>(samples / 2 + 1));
  if (!time || !freq) {
    fftw_free(time);
    fftw_free(freq);
    throw std::bad_alloc();
  }
  SharedPlans p;
  p.forward = fftw_plan_dft_r2c_1d(samples, time, freq, FFTW_ESTIMATE);
  p.backward = fftw_plan_dft_c2r_1d(samples, freq, time, FFTW_ESTIMATE);
  fftw_free(time);
  fftw_free(freq);
  if (!p.forward || !p.backward) {
    if (p.forward) fftw_destroy_plan(p.forward);
    if (p.backward) fftw_destroy_plan(p.backward);
    throw std::runtime_error("FFTW could not create a plan");
  }
  return registry->emplace(samples, p).first->second;
}
}  // namespace

struct RealFourier::Plans {
  double* time = nullptr;
  fftw_complex* freq = nullptr;
  fftw_plan forward = nullptr, backward = nullptr;  // shared (plans_for): not destroyed here
  ~Plans() {
    if (time) fftw_free(time);
    if (freq) fftw_free(freq);
  }
};

RealFourier::RealFourier(int harmonics, int samples) : m_h(harmonics), m_n(samples) {
  if (harmonics < 0) throw std::invalid_argument("harmonics must be >= 0");
  if (samples <= 2 * harmonics) throw std::invalid_argument("samples must exceed 2 * harmonics (aliasing)");
  m_plans = std::make_unique<Plans>();
  m_plans->time = fftw_alloc_real(static_cast<std::size_t>(samples));
  m_plans->freq = fftw_alloc_complex(static_cast<std::size_t>(samples / 2 + 1));
  if (!m_plans->time || !m_plans->freq) throw std::bad_alloc();
  std::lock_guard<std::mutex> lock(planner_mutex());
  const SharedPlans& p = plans_for(samples);
  m_plans->forward = p.forward;
  m_plans->backward = p.backward;
}

RealFourier::~RealFourier() = default;
RealFourier::RealFourier(RealFourier&&) noexcept = default;
RealFourier& RealFourier::operator=(RealFourier&&) noexcept = default;

void RealFourier::to_time(const double* c, double* time) noexcept {
  fftw_complex* f = m_plans->freq;
  const int nf = m_n / 2 + 1;
  for (int k = 0; k < nf; ++k) f[k][0] = f[k][1] = 0.0;
  f[0][0] = c[0];
  // x_j = a_0 + sum (a_h cos + b_h sin) = Re sum X_h e^{i h theta} with X_h = (a_h - i b_h) / 2
  // for h >= 1; FFTW's c2r computes sum over the full spectrum, so X_h is given once.
  for (int h = 1; h <= m_h; ++h) {
    f[h][0] = 0.5 * c[2 * h - 1];
    f[h][1] = -0.5 * c[2 * h];
  }
  fftw_execute_dft_c2r(m_plans->backward, f, m_plans->time);
  std::copy(m_plans->time, m_plans->time + m_n, time);
}

void RealFourier::to_coefficients(const double* time, double* c) noexcept {
  std::copy(time, time + m_n, m_plans->time);
  fftw_execute_dft_r2c(m_plans->forward, m_plans->time, m_plans->freq);
  const double inv = 1.0 / m_n;
  c[0] = m_plans->freq[0][0] * inv;
  for (int h = 1; h <= m_h; ++h) {
    c[2 * h - 1] = 2.0 * m_plans->freq[h][0] * inv;
    c[2 * h] = -2.0 * m_plans->freq[h][1] * inv;
  }
}

}  // namespace wri::hbm
