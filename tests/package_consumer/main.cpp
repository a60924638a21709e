// Uses the installed wri: the Jenkins describing function (docs/design.md §Jenkins element) at a = 0.6
// (k = 1, Y = 0.3) is k' = 0.5, k'' = 1/pi; and wri::modal: 1 kg on it, stuck, has its mode at
// sqrt(k / m) / 2 pi.
#include <cmath>
#include <cstdio>
#include <memory>

#include "wri/core/masing.hpp"
#include "wri/modal/modes.hpp"

int main() {
  const wri::MasingModel jenkins(0.0, {{1.0, 0.3}});
  const auto k = jenkins.complex_stiffness(0.6, wri::Definition::FirstHarmonic).k;
  wri::System sys;
  sys.mass_kg = 1.0;
  sys.isolator = std::make_shared<wri::MasingModel>(jenkins);
  const double f = wri::modal::modes(sys, wri::StiffnessState::Stuck).modes.at(0).frequency_hz;
  const bool ok = std::abs(k.storage - 0.5) < 1e-12 && std::abs(k.loss - 1.0 / 3.14159265358979323846) < 1e-12 &&
                  std::abs(f - 0.5 / 3.14159265358979323846) < 1e-12;
  std::printf("k' = %.12f, k'' = %.12f, f = %.12f Hz: %s\n", k.storage, k.loss, f, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
