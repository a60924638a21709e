#pragma once
// `wri sweep --solver hbm`: multi-harmonic balance on the sweep's frequency grid (cmd_sweep_hbm.cpp).
// Per level and direction, pseudo-arclength continuation in frequency over the grid's band
// (wri::hbm::continue_in_frequency); then every grid frequency that the curve crosses, once per
// crossing (a folded curve crosses some frequencies three times), is solved by Newton's method at
// exactly that frequency from the coefficients interpolated between the two bracketing curve
// points, and its stability is decided (HarmonicBalance::stability). Rows are only ever converged
// solutions at the grid frequency; a crossing whose Newton solve fails is a converged=false row
// without numbers.

#include <string>
#include <vector>

#include "sweep_common.hpp"
#include "wri/core/system.hpp"

namespace wri::app::sweep {

struct HbmSettings {
  int harmonics = 7;      ///< H (--harmonics)
  int samples = 0;        ///< N (--samples); 0: the solver's default for H and the model
  bool odd_only = false;  ///< --odd-only
  bool up = true;         ///< --direction up or both
  bool down = false;      ///< --direction down or both
};

/// Largest H accepted on the command line, and the limits on N (a power of two, > 2H, at most
/// kMaxSamples, and N (2H + 1) <= kMaxSampleMatrix so the AFT work matrices stay below ~64 MB).
constexpr int kMaxHarmonics = 127;
constexpr int kMaxSamples = 1 << 20;
constexpr long kMaxSampleMatrix = 1L << 23;

/// Throws CLI::ValidationError naming --harmonics or --samples when a value breaks the rules above.
void check_hbm_settings(const HbmSettings& settings);

/// Parses --direction up|down|both into settings; throws CLI::ValidationError naming --direction.
void parse_direction(const std::string& text, HbmSettings& settings);

/// The sweep by harmonic balance on `threads` threads (results independent of the count). With
/// `sink`, the rows are written into it a window of grid frequencies at a time instead of returned
/// (the memory is then independent of the grid size).
/// Throws std::invalid_argument when the model has no time-domain law (a measured table), and
/// CLI::ValidationError naming --odd-only when the steady state is not odd-symmetric.
SolverOutput run_hbm(const System& system, const ExcitationSpec& spec, const std::vector<double>& grid,
                     const HbmSettings& settings, int threads, CsvStream* sink = nullptr);

}  // namespace wri::app::sweep
