#pragma once
/// \file sweep_structure.hpp
/// Frequency sweeps of a flexible structure on isolators (docs/structure.md §Nonlinear response):
/// the structure reduced by Craig-Bampton (wri::structure::reduce), its reduced matrices handed to
/// the iterative method's mounted carrier (wri::iterative::CarrierSolver) or to harmonic balance
/// on the same carrier (wri::hbm::CarrierHarmonicBalance), and one CSV row per
/// (level, frequency, solution, output) in the rigid body's shape (sweep_body.hpp). What
/// `wri sweep` runs on a structure system file. Nothing here prints; bad settings throw
/// SettingError naming the setting.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wri/iterative/carrier.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/reduction.hpp"
#include "wri/structure/system.hpp"
#include "wri/study/sweep.hpp"

namespace wri::study {

/// An output of a structure sweep.
struct StructureOutput {
  enum class Kind {
    Dof,    ///< `dof:NAME`: a named output DOF's absolute motion
    Mount,  ///< `mount:NAME.tc|shear|roll`: a mount axis's deflection (structure minus base)
  };
  Kind kind = Kind::Dof;
  std::string name;
  std::size_t index = 0;  ///< in system.outputs or system.mounts
  int component = 0;      ///< mount: 0..2 (tc, shear, roll)

  std::string label() const;
};

/// Parses `dof:NAME` or `mount:NAME.tc|shear|roll` against the system's outputs and mounts. Throws
/// std::invalid_argument naming the label and what exists.
StructureOutput parse_structure_output(std::string_view label, const structure::StructureSystem& system);
/// Every named output DOF, then every mount's three axes.
std::vector<StructureOutput> default_structure_outputs(const structure::StructureSystem& system);

/// A structure as a mounted carrier: the coordinates of the reduction (or of the full model), the
/// rows that recover each named output DOF from them, and what turns DOF loads into coordinate
/// forces.
struct StructureCarrier {
  CarrierSystem system;
  std::vector<std::vector<double>> output_rows;  ///< per system.outputs: x_dof = row . X
  /// The reduction (x = T q); null: the coordinates are the full model's DOFs.
  std::shared_ptr<const structure::CraigBampton> reduction;
};

/// The Craig-Bampton coordinates q = (x_b, eta) as the carrier: K_r, M_r, the structure's loss
/// factor, and each mount axis's row e on the boundary coordinates of its three DOFs. Throws
/// std::invalid_argument when a mount DOF is not a boundary DOF of the reduction.
StructureCarrier reduced_carrier(const structure::StructureSystem& system, structure::CraigBampton reduction);
/// The full model as a dense carrier (every DOF a coordinate): the reference of the reduction, for
/// models of a few thousand DOFs at most (n^2 doubles per matrix).
StructureCarrier full_carrier(const structure::StructureSystem& system);
/// The carrier's excitation: b_e = e . d per axis (d normalised), Y or A, loads at DOFs as forces
/// on the coordinates (T^T F). Throws std::invalid_argument for a zero direction or a load outside
/// the model.
CarrierExcitation carrier_excitation(const structure::StructureSystem& system, const StructureCarrier& carrier,
                                     const structure::StructureExcitation& excitation);

/// Which method sweeps the structure.
enum class StructureSolverKind {
  Iterative,  ///< iterative::CarrierSolver, continuation in both directions
  Hbm,        ///< hbm::CarrierHarmonicBalance: arclength continuation, rows at the grid's crossings
};

struct StructureSweepSettings {
  StructureSolverKind solver = StructureSolverKind::Iterative;
  std::optional<Definition> definition;  ///< none: first-harmonic (iterative only)
  iterative::CarrierOptions options;     ///< iterative only
  Vec3 base_direction{0.0, 0.0, 1.0};    ///< the base translation's direction
  std::vector<std::string> outputs;      ///< labels (StructureOutput::label); empty: default_structure_outputs
  bool up = true, down = true;           ///< continuation directions of the iterative method (at least one)
  /// Harmonic balance (solver Hbm): H and N (odd_only is refused: the mounts couple through the
  /// structure) and its own directions (up: from the grid's low end; down: from the high end).
  HbmSettings hbm;
};

/// The rows of one solved grid point for each output: dof outputs the absolute motion row . X over
/// the base amplitude Y (Y = -A / w^2 for an acceleration), mount outputs the deflection d_e over Y
/// with the axis's k' and (k'' + k''_s) / k'. Returns the number of converged solutions.
std::size_t append_structure_point_rows(const StructureCarrier& carrier, const iterative::CarrierPoint& point,
                                        ExcitationKind kind, double level, const std::vector<StructureOutput>& outputs,
                                        std::vector<SweepRow>& rows);

/// The sweep of a structure at the levels of `spec` (base displacement or acceleration along the
/// direction), rows streamed into `sink` in grid order per level, one report per (level, dof
/// output): its peak over the converged stable rows only. Throws SettingError("base_direction")
/// for a zero or non-finite direction, SettingError("output") for an unknown label,
/// SettingError("options") for invalid options, SettingError("direction") with neither direction,
/// SettingError("excitation") for a force (it needs the DOF it acts at: the library's
/// carrier_excitation takes loads at DOFs). With settings.solver Hbm: sweep_structure_hbm.
SweepResult sweep_structure(const structure::StructureSystem& system, const StructureCarrier& carrier,
                            const ExcitationSpec& spec, const std::vector<double>& grid,
                            const StructureSweepSettings& settings, RowSink& sink, const ProgressFn& progress = {});

/// The harmonic-balance sweep of the structure, as sweep_body_hbm on a body (sweep_body.hpp): per
/// level and direction one pseudo-arclength curve of hbm::CarrierHarmonicBalance over the grid's
/// band; every grid frequency a curve crosses solved by Newton at exactly that frequency from the
/// interpolated coefficients, with its stability (Hill for memory-free laws, the Floquet map for
/// laws with memory). Rows as sweep_structure's (dof outputs the first harmonic of the absolute
/// motion over Y, mount outputs the first harmonic of the deflection B_e x - s_e over Y; no k', k''
/// columns) plus peak_accel_ratio of dof outputs (max |x''(t)| over all harmonics, over w^2 |Y|)
/// and harmonics; `not_reached` rows where no curve reaches a grid frequency, `stability_unknown`
/// and `unstable` in the status. Throws as sweep_structure, and SettingError("harmonics"),
/// ("samples"), ("odd_only"), ("direction"), ("freq") for bad harmonic-balance settings.
SweepResult sweep_structure_hbm(const structure::StructureSystem& system, const StructureCarrier& carrier,
                                const ExcitationSpec& spec, const std::vector<double>& grid,
                                const StructureSweepSettings& settings, RowSink& sink, const ProgressFn& progress = {});

}  // namespace wri::study
