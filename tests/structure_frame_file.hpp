#pragma once
// The 6 x 5 steel frame (180 DOFs) on four bilinear isolators at its corners, as a structure system
// file (the shipped apps/examples/structure-frame has the same matrices), with a chosen loss factor
// and cutoff: for the structure's shock tests.
#include <filesystem>
#include <fstream>
#include <string>

#include "structure_fe.hpp"
#include "wri/structure/matrix_market.hpp"

namespace wri::test {

inline std::filesystem::path write_frame(const std::filesystem::path& dir, double loss_factor, double cutoff_hz = 400,
                                         const char* model = "bilinear") {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(6, 5, 0.6, 0.4, 1, 0.0, 0.1), {});
  structure::write_matrix_market((dir / "K.mtx").string(), m.K);
  structure::write_matrix_market((dir / "M.mtx").string(), m.M);
  const std::string mdl = model;
  const std::string iso = R"("axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
        "tc": {"model": ")" +
                          mdl + R"(", "k_inf": 2e4, "k": 3e4, "slip_force": 1},
        "shear": {"model": ")" +
                          mdl + R"(", "k_inf": 1e4, "k": 2e4, "slip_force": 1},
        "roll": {"model": ")" +
                          mdl + R"(", "k_inf": 1.5e4, "k": 1e4, "slip_force": 1}})";
  std::string mounts;
  int i = 0;
  for (int node : {0, 5, 24, 29}) {
    if (i++ > 0) mounts += ", ";
    mounts += "{\"name\": \"A" + std::to_string(i) + "\", \"dofs\": [" + std::to_string(6 * node) + ", " +
              std::to_string(6 * node + 1) + ", " + std::to_string(6 * node + 2) + "], " + iso;
  }
  const std::filesystem::path file = dir / "frame.json";
  std::ofstream(file) << R"({"name": "frame", "structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": )"
                      << cutoff_hz << R"(, "loss_factor": )" << loss_factor << R"(}, "mounts": [)" << mounts
                      << R"(], "outputs": {"mid_z": 92, "edge_z": 20}, "viscous_Ns_per_m": 4})";
  return file;
}

}  // namespace wri::test
