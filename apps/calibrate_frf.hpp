#pragma once
// FRF calibration: system frequency responses + the system file -> DIR/model.json,
// DIR/baseline.json, DIR/summary.json and DIR/report.md with SVG plots (the outputs of the material calibration),
// written into a staging folder and renamed into place when complete. `wri calibrate --system`
// calls this.

#include <string>
#include <vector>

namespace wri::app {

/// The whole FRF calibration. Returns an exit code (command.hpp); throws wri::InputError for bad
/// files (FILE:LINE:COLUMN) and outputs that cannot be written.
int run_calibrate_frf(const std::vector<std::string>& data_files, const std::string& system_file,
                      const std::string& out_dir);

}  // namespace wri::app
