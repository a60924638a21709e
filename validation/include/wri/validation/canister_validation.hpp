#pragma once
/// \file canister_validation.hpp
/// The rigid-body section of the validation report: the canister case (validation/cases/
/// canister.json, ten isolators as in thesis ch. 7) through the body's methods, each against an
/// independent one.
///
/// - Modes at the stuck and slipping limits (modal::modes): frequencies, effective-mass fractions
///   and the MAC between the two sets; gated: K phi = w^2 M phi and the fractions summing to 1.
/// - A sine sweep of base acceleration along x, y and z: the iterative first-harmonic method
///   (iterative::sweep_body) against harmonic balance with one harmonic (the same balance,
///   gated to kGateBodyIterativeHbm1), and harmonic balance with H harmonics against the exact
///   time-domain periodic state (transient::periodic_response, shooting, started from the HBM
///   state) at the resonance peaks, gated to kGateBodyHbmTransient of the peak.
/// - A half-sine shock along x, y and z (transient::simulate_shock): peak accelerations, the
///   largest deflection per isolator axis, the integration's energy balance (gated) and the SRS
///   of the input against the closed-form half-sine spectrum (gated).
///
/// Every number in a table comes from a converged point (rows say which are not); a check whose
/// value cannot be computed is NaN, which fails it.

#include <vector>

#include "wri/core/body_system.hpp"
#include "wri/validation/report.hpp"

namespace wri::validation {

/// Iterative first-harmonic = HBM(H = 1) on the body (AFT with 2048 samples), relative to the
/// sweep's peak transmissibility: as tests/test_cross_hbm_body_iterative.cpp. Measured 1.4e-5 at
/// N = 1024 and 9.8e-6 at N = 4096 (quick grid): the part that does not fall with N comes from
/// HBM's constant term, which the first-harmonic method does not have (the tension/compression
/// asymmetry's quadratic spring gives the orbit a mean offset).
inline constexpr double kGateBodyIterativeHbm1 = 2e-5;
/// HBM converged (H = 7) = the time-domain periodic state: the largest difference of the CG's
/// absolute displacement along the base over one period, each signal less its mean, relative to
/// the peak (as the single-axis HBM = shooting gate, 0.2 %). The means are reported apart: with
/// friction elements the orbit's mean offset is not fixed by the periodic equations (a
/// continuum of orbits differing by an offset the sliders hold), so the time domain's depends on
/// its start and HBM's on its constant-term balance.
inline constexpr double kGateBodyHbmTransient = 2e-3;
/// Modal solve: max |K phi - w^2 M phi| / max(|K phi|, w^2 |M phi|) over the modes.
inline constexpr double kGateModalResidual = 1e-10;
/// Effective-mass fractions of the six modes summing to 1 per direction.
inline constexpr double kGateMassFractionSum = 1e-10;
/// Shock integration: energy balance error relative to the largest energy term (rtol 1e-9).
inline constexpr double kGateShockEnergy = 1e-6;
/// SRS of the sampled half-sine input (dt = tau / 1000) against the closed-form undamped spectrum:
/// the ramp-invariant filter on the piecewise-linear record, O((pi dt / tau)^2) ~ 1e-5, and the
/// sampled peak, low by at most 1 - cos(w dt / 2) ~ 1.5e-4 at 500 Hz.
inline constexpr double kGateSrsClosedForm = 1e-3;

/// Builds the section and appends its checks ("gate.canister.*", "report.canister.*").
/// `quick`: one level, coarser grids, the time-domain reference at each peak only.
Section canister_section(const BodySystem& canister, bool quick, std::vector<Check>& checks);

}  // namespace wri::validation
