#pragma once
// Internal: an in-place complex FFT of a power-of-two length, by FFTW.

#include <complex>
#include <cstddef>
#include <vector>

namespace wri::random::detail {

/// x <- sum_n x[n] exp(sign 2 pi j k n / N), N = x.size() a power of two; sign = -1 forward.
void fft(std::vector<std::complex<double>>& x, int sign);

inline bool is_power_of_two(std::size_t n) { return n >= 2 && (n & (n - 1)) == 0; }

}  // namespace wri::random::detail
