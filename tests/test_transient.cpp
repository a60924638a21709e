// wri::transient: pulses, the shock response spectrum against closed forms, the body integrator's
// energy balance, the single-axis special case and rotation invariance (docs/shock.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"
#include "wri/core/masing.hpp"
#include "wri/core/numerics/ode.hpp"
#include "wri/transient/body_transient.hpp"
#include "wri/transient/pulse.hpp"
#include "wri/transient/srs.hpp"

using namespace wri;
using namespace wri::transient;

namespace {

std::string source_path(const std::string& relative) {
  const char* dir = std::getenv("WRI_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/" + relative;
}

// Undamped SRS of a half-sine A sin(pi t / tau) (absolute acceleration, maximax): the primary
// response during the pulse, x'' = A w^2 / (w^2 - W^2) (sin W t - (W / w) sin w t), W = pi / tau,
// searched on a fine grid, and the residual amplitude 2 A W w |cos(w tau / 2)| / |w^2 - W^2|.
double half_sine_srs_brute_force(double A, double tau, double f) {
  const double w = 2.0 * M_PI * f, W = M_PI / tau;
  const double residual = 2.0 * A * W * w * std::abs(std::cos(w * tau / 2.0)) / std::abs(w * w - W * W);
  double primary = 0.0;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double t = tau * i / n;
    primary = std::max(primary, std::abs(A * w * w / (w * w - W * W) * (std::sin(W * t) - (W / w) * std::sin(w * t))));
  }
  return std::max(primary, residual);
}

std::shared_ptr<const MasingModel> masing_typeb_like() {
  // A few Jenkins elements with a parallel spring: 10 kN/m stuck, 2 kN/m slipping.
  return std::make_shared<MasingModel>(2000.0,
                                       std::vector<JenkinsElement>{{3000.0, 1.5}, {3000.0, 4.5}, {2000.0, 8.0}});
}

}  // namespace

TEST(Pulse, ParsesTheSpecStringAndRefusesWhatIsWrong) {
  const Pulse p = parse_pulse("half-sine:50g:11ms");
  EXPECT_EQ(p.shape, PulseShape::HalfSine);
  EXPECT_DOUBLE_EQ(p.peak_m_per_s2, 50.0 * kStandardGravity);
  EXPECT_DOUBLE_EQ(p.duration_s, 0.011);
  EXPECT_EQ(parse_pulse("sawtooth:100m/s^2:0.006").shape, PulseShape::TerminalPeakSawtooth);
  EXPECT_EQ(parse_pulse("haversine:10g:6ms").describe(), "haversine:10g:6ms");
  for (const char* bad : {"half-sine:50g", "square:50g:11ms", "half-sine:-5g:11ms", "half-sine:50g:11min",
                          "half-sine:abc:11ms", "half-sine:50g:0ms"})
    EXPECT_THROW(parse_pulse(bad), std::invalid_argument) << bad;
}

TEST(Pulse, ShapesAndVelocityChangeMatchTheirDefinitions) {
  const double A = 100.0, tau = 0.01;
  const Pulse hs = Pulse::classical(PulseShape::HalfSine, A, tau);
  const Pulse hv = Pulse::classical(PulseShape::Haversine, A, tau);
  const Pulse st = Pulse::classical(PulseShape::TerminalPeakSawtooth, A, tau);
  EXPECT_NEAR(hs.acceleration(tau / 2), A, 1e-12);
  EXPECT_NEAR(hv.acceleration(tau / 2), A, 1e-12);
  EXPECT_NEAR(hv.acceleration(tau / 4), A / 2, 1e-12);
  EXPECT_NEAR(st.acceleration(0.999 * tau), 0.999 * A, 1e-9);
  EXPECT_EQ(st.acceleration(tau), 0.0);
  EXPECT_EQ(hs.acceleration(-1e-6), 0.0);
  // int a dt by the midpoint rule on a fine grid (exact for the sawtooth, O(n^-2) for the others)
  for (const Pulse* p : {&hs, &hv, &st}) {
    const int n = 100000;
    double v = 0.0;
    for (int i = 0; i < n; ++i) v += p->acceleration(tau * (i + 0.5) / n) * tau / n;
    EXPECT_NEAR(v, p->velocity_change(), 1e-6 * p->velocity_change());
  }
}

TEST(Pulse, MeasuredCsvWithUnitsInTheHeader) {
  const std::string path = "transient_pulse.csv";
  {
    std::ofstream f(path);
    f << "time[ms],accel[g]\n0,0\n1,10\n2,0\n";
  }
  const Pulse p = read_pulse_csv(path);
  EXPECT_EQ(p.shape, PulseShape::Measured);
  EXPECT_NEAR(p.duration_s, 0.002, 1e-15);
  EXPECT_NEAR(p.acceleration(0.0005), 5.0 * kStandardGravity, 1e-9);
  EXPECT_NEAR(p.velocity_change(), 10.0 * kStandardGravity * 0.001, 1e-12);
  {
    std::ofstream f(path);
    f << "time_s,accel_m_per_s2\n0,0\n0.002,1\n0.001,0\n";
  }
  EXPECT_THROW(read_pulse_csv(path), InputError);
  {
    std::ofstream f(path);
    f << "time_s,accel[mm]\n0,0\n0.001,1\n";
  }
  EXPECT_THROW(read_pulse_csv(path), InputError);
}

// The SRS routine on a sampled half-sine against the closed-form undamped spectrum. Tolerance: the
// ramp-invariant filter is exact for the piecewise-linear record, whose difference to the sine is
// O((pi dt / tau)^2) ~ 2e-7, and the peak taken on the samples is low by at most 1 - cos(w dt / 2),
// 1.5e-4 at 1 kHz with dt = tau / 2000; 1e-3 covers both with margin.
TEST(Srs, HalfSineMatchesTheClosedFormUndampedSpectrum) {
  const double A = 50.0 * kStandardGravity, tau = 0.011, dt = tau / 2000.0;
  const Pulse p = Pulse::classical(PulseShape::HalfSine, A, tau);
  std::vector<double> a;
  for (int i = 0; i * dt <= 0.3; ++i) a.push_back(p.acceleration(i * dt));
  const std::vector<double> f = octave_frequencies(5.0, 1000.0, 6);
  const std::vector<SrsPoint> srs = shock_response_spectrum(a, dt, f, 0.0);
  ASSERT_EQ(srs.size(), f.size());
  for (const SrsPoint& s : srs) {
    const double ref = half_sine_srs_brute_force(A, tau, s.frequency_hz);
    EXPECT_NEAR(s.maximax, ref, 1e-3 * ref) << s.frequency_hz << " Hz";
  }
}

// With 5 % damping, against the oscillator x'' = -2 zeta w (x' - y') - w^2 (x - y) integrated in
// relative coordinates by the project's DP5 integrator (rtol 1e-11) and sampled on its dense output
// at the same dt. Tolerance: the sampled-peak bias 1.5e-4 of the previous test.
TEST(Srs, DampedSpectrumMatchesADirectOdeSolution) {
  const double A = 100.0, tau = 0.006, dt = tau / 1000.0, zeta = kSrsDefaultDamping;
  const Pulse p = Pulse::classical(PulseShape::Haversine, A, tau);
  std::vector<double> a;
  for (int i = 0; i * dt <= 0.2; ++i) a.push_back(p.acceleration(i * dt));
  for (double f : {20.0, 150.0, 700.0}) {
    const double w = 2.0 * M_PI * f;
    using S = std::array<double, 2>;  // relative z, z'
    auto rhs = [&](double t, const S& y, S& dy) {
      dy[0] = y[1];
      dy[1] = -p.acceleration(t) - 2.0 * zeta * w * y[1] - w * w * y[0];
    };
    numerics::OdeOptions<S> o;
    o.rtol = 1e-11;
    o.atol = {1e-14, 1e-12};
    o.max_step = dt;
    double peak = 0.0;
    int next = 0;
    numerics::OdeObserver<S> obs;
    obs.on_step = [&](const numerics::Dopri5Dense<S>& d, const S&) {
      S y;
      while (next * dt <= d.t_end() + 1e-15) {
        d(next * dt, y);
        peak = std::max(peak, std::abs(2.0 * zeta * w * y[1] + w * w * y[0]));  // |x''|
        ++next;
      }
    };
    S y{0.0, 0.0};
    // Two pieces so that no step straddles the end of the pulse.
    ASSERT_TRUE(numerics::integrate(rhs, 0.0, tau, y, o, &obs).ok());
    ASSERT_TRUE(numerics::integrate(rhs, tau, 0.2, y, o, &obs).ok());
    const double srs = shock_response_spectrum(a, dt, {f}, zeta)[0].maximax;
    EXPECT_NEAR(srs, peak, 1e-3 * peak) << f << " Hz";
  }
}

// Energy balance W_in = KE + W_visc + W_mount along the transient, to the integrator's accuracy
// (rtol 1e-10 per step; 1e-7 leaves room for the accumulation over ~1e4 steps); for a linear
// mount the mounts' work is all stored (hysteretic = 0), for a Masing mount it is >= 0 and the
// stored energy is that of the springs.
TEST(BodyTransient, EnergyBalanceOnLinearAndMasingMounts) {
  for (int kind = 0; kind < 2; ++kind) {
    System s;
    s.name = kind == 0 ? "linear" : "masing";
    s.mass_kg = 2.0;
    s.isolators = 2;
    s.isolator = kind == 0 ? std::make_shared<MasingModel>(8000.0, std::vector<JenkinsElement>{})
                           : std::static_pointer_cast<const MasingModel>(masing_typeb_like());
    s.viscous_Ns_per_m = kind == 0 ? 5.0 : 0.0;
    TransientOptions o;
    o.rtol = 1e-10;
    o.duration_s = 0.3;
    const TransientResult r = simulate_shock(s, parse_pulse("half-sine:20g:11ms"), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.energy.relative_error, 1e-7) << s.name;
    EXPECT_GT(r.energy.input_J, 0.0);
    const double scale = std::max(r.energy.input_J, r.energy.mount_work_J);
    if (kind == 0) {
      EXPECT_NEAR(r.energy.hysteretic_J, 0.0, 1e-7 * scale);
      EXPECT_GT(r.energy.viscous_J, 0.0);
    } else {
      EXPECT_GT(r.energy.hysteretic_J, 1e-3 * scale);
      EXPECT_GT(r.stats.reversals, 4);
    }
    EXPECT_NEAR(r.energy.input_J, r.energy.kinetic_J + r.energy.viscous_J + r.energy.mount_work_J, 1e-7 * scale);
  }
}

// Four identical vertical mounts placed symmetrically under the CG, vertical pulse: the CG's
// vertical acceleration and each mount's deflection are those of the single-axis system of four
// isolators, and the body neither rotates nor moves sideways. Tolerance: both runs are integrated to
// rtol 1e-10 along slightly different step sequences; 1e-7 of the peak.
TEST(BodyTransient, FourSymmetricVerticalMountsAreTheSingleAxisSystem) {
  System s;
  s.name = "single";
  s.mass_kg = 3.0;
  s.isolators = 4;
  s.isolator = masing_typeb_like();
  s.viscous_Ns_per_m = 8.0;
  BodySystem b;
  b.body.mass_kg = 3.0;
  b.body.inertia_kg_m2 = {Vec3{0.05, 0.0, 0.0}, Vec3{0.0, 0.07, 0.0}, Vec3{0.0, 0.0, 0.1}};
  b.body.cg_m = {0.1, -0.2, 0.3};
  const auto lin = std::make_shared<MasingModel>(20000.0, std::vector<JenkinsElement>{});
  int i = 0;
  for (double x : {-0.2, 0.2})
    for (double y : {-0.15, 0.15}) {
      Mount m;
      m.name = "M" + std::to_string(++i);
      m.at_m = {0.1 + x, -0.2 + y, 0.1};
      m.axes = {Vec3{0.0, 0.0, 1.0}, Vec3{1.0, 0.0, 0.0}, Vec3{0.0, 1.0, 0.0}};
      m.models = {s.isolator, lin, lin};
      m.viscous_Ns_per_m = {2.0, 0.0, 0.0};
      b.mounts.push_back(m);
    }
  const Pulse p = parse_pulse("half-sine:30g:11ms");
  TransientOptions o;
  o.rtol = 1e-10;
  o.duration_s = 0.2;
  const TransientResult single = simulate_shock(s, p, o);
  ASSERT_TRUE(single.ok()) << single.message;
  o.outputs = {parse_body_output("cg.z", b),  parse_body_output("mount:M1.tc", b), parse_body_output("cg.x", b),
               parse_body_output("cg.rx", b), parse_body_output("cg.ry", b),       parse_body_output("cg.rz", b)};
  const TransientResult body = simulate_shock(b, p, {0.0, 0.0, 2.5}, o);
  ASSERT_TRUE(body.ok()) << body.message;
  ASSERT_EQ(body.time_s.size(), single.time_s.size());
  const double apeak = single.peak[0], dpeak = single.peak[1];
  for (std::size_t k = 0; k < body.time_s.size(); ++k) {
    ASSERT_NEAR(body.values[0][k], single.values[0][k], 1e-7 * apeak) << body.time_s[k];
    ASSERT_NEAR(body.values[1][k], single.values[1][k], 1e-7 * dpeak) << body.time_s[k];
  }
  for (std::size_t o2 = 2; o2 < 6; ++o2) EXPECT_LT(body.peak[o2], 1e-9 * apeak) << body.outputs[o2].label();
  EXPECT_NEAR(body.axes[0].max_m, single.axes[0].max_m, 1e-7 * dpeak);
  EXPECT_NEAR(body.axes[0].min_m, single.axes[0].min_m, 1e-7 * dpeak);
  EXPECT_NEAR(body.energy.input_J, single.energy.input_J, 1e-6 * single.energy.input_J);
}

namespace {
Vec3 rotate(const Mat3& R, const Vec3& v) {
  Vec3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i] += R[i][j] * v[j];
  return r;
}
}  // namespace

// Rotating the whole installation (CG, inertia, mount points and axes, base direction) leaves every
// mount axis's deflection history unchanged. Tolerance: different round-off along the same
// equations at rtol 1e-9; 1e-6 of the largest deflection.
TEST(BodyTransient, RotatingTheInstallationLeavesTheMountDeflectionsUnchanged) {
  const io::BodySystemFile f = io::read_body_system(source_path("validation/cases/canister.json"));
  const BodySystem& a = f.system;
  const double c1 = std::cos(0.4), s1 = std::sin(0.4), c2 = std::cos(-0.9), s2 = std::sin(-0.9);
  const Mat3 Rz{Vec3{c1, -s1, 0.0}, Vec3{s1, c1, 0.0}, Vec3{0.0, 0.0, 1.0}};
  const Mat3 Rx{Vec3{1.0, 0.0, 0.0}, Vec3{0.0, c2, -s2}, Vec3{0.0, s2, c2}};
  Mat3 R{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) R[i][j] += Rz[i][k] * Rx[k][j];
  BodySystem b = a;
  b.body.cg_m = rotate(R, a.body.cg_m);
  Mat3 I{};  // R I R^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) I[i][j] += R[i][k] * a.body.inertia_kg_m2[k][l] * R[j][l];
  b.body.inertia_kg_m2 = I;
  for (auto& m : b.mounts) {
    m.at_m = rotate(R, m.at_m);
    for (auto& e : m.axes) e = rotate(R, e);
  }
  const Vec3 d{0.3, -0.2, 1.0};
  const Pulse p = parse_pulse("half-sine:20g:11ms");
  TransientOptions o;
  o.duration_s = 0.06;
  const TransientResult ra = simulate_shock(a, p, d, o);
  const TransientResult rb = simulate_shock(b, p, rotate(R, d), o);
  ASSERT_TRUE(ra.ok() && rb.ok()) << ra.message << " / " << rb.message;
  ASSERT_EQ(ra.axes.size(), 30u);
  double largest = 0.0;
  for (const auto& x : ra.axes) largest = std::max({largest, x.max_m, -x.min_m});
  ASSERT_GT(largest, 1e-4);
  for (std::size_t k = 0; k < ra.axes.size(); ++k) {
    EXPECT_NEAR(ra.axes[k].max_m, rb.axes[k].max_m, 1e-6 * largest) << ra.axes[k].label();
    EXPECT_NEAR(ra.axes[k].min_m, rb.axes[k].min_m, 1e-6 * largest) << ra.axes[k].label();
  }
  for (std::size_t o2 = 0; o2 < ra.outputs.size(); ++o2) {
    if (!ra.outputs[o2].is_relative()) continue;
    for (std::size_t k = 0; k < ra.time_s.size(); k += 7)
      ASSERT_NEAR(ra.values[o2][k], rb.values[o2][k], 1e-6 * largest) << ra.outputs[o2].label();
  }
  EXPECT_LT(ra.energy.relative_error, 1e-6);
}

TEST(BodyTransient, RefusesWhatHasNoTimeDomainLaw) {
  System s;
  s.mass_kg = 1.0;
  s.isolator = masing_typeb_like();
  s.structural_loss_N_per_m = 100.0;
  EXPECT_THROW(simulate_shock(s, parse_pulse("half-sine:5g:10ms")), std::invalid_argument);
  s.structural_loss_N_per_m = 0.0;
  const BodySystem b = single_axis_body(s);
  EXPECT_THROW(simulate_shock(b, parse_pulse("half-sine:5g:10ms"), {0.0, 0.0, 0.0}), std::invalid_argument);
}

// Mirroring the installation in the x-z plane (y -> -y: CG, inertia products, mount points, tc and
// shear axes, the base direction) mirrors the response: tc and shear deflections are unchanged, and
// the roll axis (tc x shear, which a reflection reverses) deflects the other way, its maximum the
// old minimum negated (the canister's roll models are odd-symmetric Masing laws). Tolerance as for
// the rotation.
TEST(BodyTransient, MirroringTheInstallationMirrorsTheResponse) {
  const BodySystem a = io::read_body_system(source_path("validation/cases/canister.json")).system;
  BodySystem b = a;
  auto mirror = [](Vec3 v) {
    v[1] = -v[1];
    return v;
  };
  b.body.cg_m = mirror(a.body.cg_m);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      b.body.inertia_kg_m2[i][j] = ((i == 1) != (j == 1) ? -1.0 : 1.0) * a.body.inertia_kg_m2[i][j];
  for (auto& m : b.mounts) {
    m.at_m = mirror(m.at_m);
    m.axes[0] = mirror(m.axes[0]);
    m.axes[1] = mirror(m.axes[1]);
    const Vec3 r = mirror(m.axes[2]);
    m.axes[2] = {-r[0], -r[1], -r[2]};
  }
  const Vec3 d{0.3, -0.5, 1.0};
  const Pulse p = parse_pulse("haversine:20g:8ms");
  TransientOptions o;
  o.duration_s = 0.05;
  const TransientResult ra = simulate_shock(a, p, d, o);
  const TransientResult rb = simulate_shock(b, p, mirror(d), o);
  ASSERT_TRUE(ra.ok() && rb.ok()) << ra.message << " / " << rb.message;
  double largest = 0.0;
  for (const auto& x : ra.axes) largest = std::max({largest, x.max_m, -x.min_m});
  ASSERT_GT(largest, 1e-4);
  for (std::size_t k = 0; k < ra.axes.size(); ++k) {
    const bool roll = ra.axes[k].axis == 2;
    EXPECT_NEAR(rb.axes[k].max_m, roll ? -ra.axes[k].min_m : ra.axes[k].max_m, 1e-6 * largest) << ra.axes[k].label();
    EXPECT_NEAR(rb.axes[k].min_m, roll ? -ra.axes[k].max_m : ra.axes[k].min_m, 1e-6 * largest) << ra.axes[k].label();
  }
}
