// Uses the installed wri: the Jenkins describing function (docs/design.md §Jenkins element) at a = 0.6 (k = 1, Y = 0.3)
// is k' = 0.5, k'' = 1/pi.
#include <cmath>
#include <cstdio>

#include "wri/core/masing.hpp"

int main() {
  const wri::MasingModel jenkins(0.0, {{1.0, 0.3}});
  const auto k = jenkins.complex_stiffness(0.6, wri::Definition::FirstHarmonic).k;
  const bool ok = std::abs(k.storage - 0.5) < 1e-12 && std::abs(k.loss - 1.0 / 3.14159265358979323846) < 1e-12;
  std::printf("k' = %.12f, k'' = %.12f: %s\n", k.storage, k.loss, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
