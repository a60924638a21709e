// The shock of a flexible structure (wri/study/shock_structure.hpp).
#include "wri/study/shock_structure.hpp"

#include <stdexcept>

#include <fmt/core.h>

namespace wri::study {

std::vector<transient::CarrierOutput> structure_shock_outputs(const structure::StructureSystem& system,
                                                              const StructureCarrier& carrier,
                                                              const std::vector<std::string>& labels) {
  std::vector<StructureOutput> outs;
  if (labels.empty()) {
    outs = default_structure_outputs(system);
  } else {
    for (const std::string& label : labels) outs.push_back(parse_structure_output(label, system));
  }
  std::vector<transient::CarrierOutput> result;
  for (const StructureOutput& o : outs) {
    transient::CarrierOutput c;
    c.name = o.label();
    if (o.kind == StructureOutput::Kind::Dof) {
      c.kind = transient::CarrierOutput::Kind::Acceleration;
      c.row = carrier.output_rows.at(o.index);
    } else {
      c.kind = transient::CarrierOutput::Kind::Deflection;
      c.axis = 3 * o.index + static_cast<std::size_t>(o.component);
    }
    result.push_back(std::move(c));
  }
  return result;
}

std::vector<std::string> structure_axis_labels(const structure::StructureSystem& system) {
  std::vector<std::string> labels;
  for (const structure::StructureMount& m : system.mounts)
    for (int a = 0; a < 3; ++a) labels.push_back(fmt::format("mount:{}.{}", m.name, mount_axis_name(a)));
  return labels;
}

transient::CarrierShockRun structure_shock(const structure::StructureSystem& system, const StructureCarrier& carrier,
                                           const transient::Pulse& pulse, const Vec3& base_direction,
                                           const std::vector<std::string>& labels,
                                           const transient::ShockSettings& settings) {
  structure::StructureExcitation unit;
  unit.base_input = BaseInput::Acceleration;
  unit.base_amplitude = 1.0;
  unit.base_direction = base_direction;
  const CarrierExcitation x = carrier_excitation(system, carrier, unit);  // b_e = e . d
  const std::vector<transient::CarrierOutput> outputs = structure_shock_outputs(system, carrier, labels);
  return transient::run_shock(carrier.system, x.axis_base, pulse, outputs, structure_axis_labels(system), settings);
}

}  // namespace wri::study
