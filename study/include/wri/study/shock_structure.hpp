#pragma once
/// \file shock_structure.hpp
/// The shock of a flexible structure on isolators (docs/structure.md §Shock, docs/shock.md): the
/// structure as a carrier (sweep_structure.hpp's reduced_carrier or full_carrier), its outputs as
/// the transient's (a named DOF's absolute acceleration, a mount axis's deflection), and
/// transient::run_shock on it. What `wri shock` runs on a structure system file. Nothing here
/// prints.
///
/// Thread safety: pure functions on plain values.

#include <string>
#include <vector>

#include "wri/structure/system.hpp"
#include "wri/study/sweep_structure.hpp"
#include "wri/transient/shock.hpp"

namespace wri::study {

/// The transient's outputs for labels (dof:NAME: the DOF's absolute acceleration recovered from the
/// carrier's coordinates; mount:NAME.tc|shear|roll: the axis's deflection); empty labels: every
/// named DOF, then every mount axis (default_structure_outputs). Throws std::invalid_argument
/// naming an unknown label (parse_structure_output).
std::vector<transient::CarrierOutput> structure_shock_outputs(const structure::StructureSystem& system,
                                                              const StructureCarrier& carrier,
                                                              const std::vector<std::string>& labels);

/// "mount:NAME.tc" etc. for every axis of the carrier, in its order (mount-major).
std::vector<std::string> structure_axis_labels(const structure::StructureSystem& system);

/// The shock of the structure when its base accelerates by pulse(t) along base_direction (any
/// length > 0): the carrier's transient and spectra (transient::run_shock). settings.outputs must be
/// empty (the outputs are `labels`). Throws std::invalid_argument as structure_shock_outputs and
/// transient::run_shock do (a loss factor, a model without a time-domain law, bad settings), and for
/// a zero or non-finite direction.
transient::CarrierShockRun structure_shock(const structure::StructureSystem& system, const StructureCarrier& carrier,
                                           const transient::Pulse& pulse, const Vec3& base_direction,
                                           const std::vector<std::string>& labels,
                                           const transient::ShockSettings& settings);

}  // namespace wri::study
