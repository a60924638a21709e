// wri::structure: the Matrix Market reader and its refusals, Spectra's modes against a dense solve,
// the Craig-Bampton reduction against the full model's frequency response, the system file and the
// reduced system's modes, on frame meshes generated here (structure_fe.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "cli_support.hpp"
#include "structure_fe.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/masing.hpp"
#include "wri/structure/linear.hpp"
#include "wri/structure/matrix_market.hpp"
#include "wri/structure/modes.hpp"
#include "wri/structure/reduction.hpp"
#include "wri/structure/system.hpp"

namespace {

using namespace wri;
using namespace wri::structure;
using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
/// Spectra against the dense solve on the kept modes (the issue's accuracy goal; both are converged
/// to round-off, the Lanczos tolerance being 1e-12).
constexpr double kModeTolerance = 1e-8;
/// The reduced model's FRF against the full model's below half the cutoff (the reduction's goal).
constexpr double kFrfTolerance = 1e-3;
/// Eigenvectors agree to about the backward error times ||K|| / (gap * ||M||): 1e-6 leaves margin
/// on these meshes (measured 2e-8).
constexpr double kShapeTolerance = 1e-6;
/// Backward error of a computed pair, ||K phi - l M phi|| / ((||K|| + l ||M||) ||phi||): round-off.
/// (Spectra's Ritz tolerance 1e-12 is relative to 1/(l - sigma): measured up to 2e-11 here.)
constexpr double kBackwardTolerance = 1e-10;

std::string expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

SparseMatrix parse(const std::string& text) {
  std::istringstream in(text);
  return parse_matrix_market(in, "K.mtx");
}

std::string parse_error(const std::string& text) {
  return expect_input_error([&] { parse(text); });
}

Eigen::MatrixXd dense(const SparseMatrix& a) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(a.n), static_cast<Eigen::Index>(a.n));
  for (std::size_t j = 0; j < a.n; ++j)
    for (int k = a.col_start[j]; k < a.col_start[j + 1]; ++k)
      d(a.row[static_cast<std::size_t>(k)], static_cast<Eigen::Index>(j)) = a.value[static_cast<std::size_t>(k)];
  return d;
}

// ---- Matrix Market ----

TEST(MatrixMarket, SymmetricLowerStorageIsMirrored) {
  const SparseMatrix a =
      parse("%%MatrixMarket matrix coordinate real symmetric\n% a comment\n3 3 4\n1 1 4.0\n2 1 -1\n2 2 4\n3 3 2.5e0\n");
  EXPECT_EQ(a.n, 3u);
  EXPECT_EQ(a.nonzeros(), 5u);
  EXPECT_EQ(a.at(0, 1), -1.0);
  EXPECT_EQ(a.at(1, 0), -1.0);
  EXPECT_EQ(a.at(2, 2), 2.5);
  EXPECT_EQ(a.at(0, 2), 0.0);
}

TEST(MatrixMarket, GeneralStorageWithinToleranceIsSymmetrised) {
  const SparseMatrix a =
      parse("%%MatrixMarket matrix coordinate real general\n2 2 4\n1 1 2\n1 2 1.0\n2 1 1.00000000000001\n2 2 3\n");
  EXPECT_EQ(a.at(0, 1), a.at(1, 0));
  EXPECT_NEAR(a.at(0, 1), 1.0, 1e-13);
}

TEST(MatrixMarket, IntegerFieldAndBothTrianglesUnderASymmetricBanner) {
  // Writers that store both triangles under a 'symmetric' banner: each pair must agree.
  const SparseMatrix a =
      parse("%%MatrixMarket matrix coordinate integer symmetric\n2 2 4\n1 1 2\n1 2 -1\n2 1 -1\n2 2 2\n");
  EXPECT_EQ(a.nonzeros(), 4u);
  EXPECT_EQ(a.at(0, 1), -1.0);
}

TEST(MatrixMarket, WriteThenReadGivesTheSameDoubles) {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(4, 3, 0.5, 0.3, 1, 0.0, 0.1), {});
  std::stringstream s;
  write_matrix_market(s, m.K);
  const SparseMatrix back = parse_matrix_market(s, "round-trip");
  ASSERT_EQ(back.n, m.K.n);
  ASSERT_EQ(back.nonzeros(), m.K.nonzeros());
  for (std::size_t k = 0; k < back.value.size(); ++k) ASSERT_EQ(back.value[k], m.K.value[k]);
}

TEST(MatrixMarket, BadFilesAreRefusedNamingLineAndEntry) {
  EXPECT_EQ(parse_error(""), "K.mtx: empty file: expected a Matrix Market banner '%%MatrixMarket matrix ...'");
  EXPECT_NE(parse_error("1 1 1\n").find("K.mtx:1: not a Matrix Market file"), std::string::npos);
  EXPECT_NE(parse_error("%%MatrixMarket matrix array real general\n2 2\n1\n").find("format 'array' is not supported"),
            std::string::npos);
  EXPECT_NE(parse_error("%%MatrixMarket matrix coordinate complex symmetric\n").find("field 'complex'"),
            std::string::npos);
  EXPECT_NE(parse_error("%%MatrixMarket matrix coordinate real skew-symmetric\n").find("symmetry 'skew-symmetric'"),
            std::string::npos);
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real general\n2 3 1\n1 1 1\n"),
            "K.mtx:2: the matrix is 2 x 3, not square");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n3 1 1\n"),
            "K.mtx:4: entry (3, 1) is outside the 2 x 2 matrix (indices are 1-based)");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n2 2 nan\n"),
            "K.mtx:4: entry (2, 2): 'nan' is not a finite number");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 1\n2 2 1\n"),
            "K.mtx: truncated: the size line announces 3 entries, the file holds 2");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 1 1\n2 2 1\n"),
            "K.mtx:4: more entries than the 1 the size line announces");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 1\n2 2 1\n\n1 1 2\n"),
            "K.mtx:6: entry (1, 1) is given twice (also on line 3)");
  EXPECT_EQ(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1 7\n2 2 1\n"),
            "K.mtx:3: expected an entry 'ROW COLUMN VALUE', got 4 fields");
  EXPECT_NE(parse_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 4\n1 1 2\n2 1 -1\n1 2 -1.5\n2 2 2\n")
                .find("differs from its mirror"),
            std::string::npos);
}

TEST(MatrixMarket, ANonSymmetricMatrixNamesTheWorstEntry) {
  const std::string m = parse_error(
      "%%MatrixMarket matrix coordinate real general\n3 3 6\n1 1 10\n2 2 10\n3 3 10\n1 2 1\n2 1 1\n3 2 0.5\n");
  EXPECT_EQ(m,
            "K.mtx: not symmetric: entry (3, 2) = 0.5 but (2, 3) = 0, a difference of 0.05 times the largest entry "
            "(allowed: 1e-10; 1-based indices)");
}

// ---- checks of K and M ----

TEST(StructureChecks, MassNotPositiveDefiniteIsNamed) {
  const SparseMatrix K = parse("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n2 2 1\n");
  const SparseMatrix M0 = parse("%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 1 1\n");
  EXPECT_EQ(expect_input_error([&] { check_mass(M0, "M.mtx"); }),
            "M.mtx: the mass matrix is not positive definite: its diagonal entry (2, 2) is 0 (0-based DOF 1 carries no "
            "mass; condense massless DOFs before export)");
  const SparseMatrix Mi = parse("%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 1\n2 1 2\n2 2 1\n");
  EXPECT_NE(expect_input_error([&] {
              check_mass(Mi, "M.mtx");
            }).find("M.mtx: the mass matrix is not positive definite: pivot"),
            std::string::npos);
  ModeOptions o;
  o.count = 1;
  o.mass_name = "M.mtx";
  EXPECT_NE(expect_input_error([&] { lowest_modes(K, Mi, o); }).find("M.mtx"), std::string::npos);
}

TEST(StructureChecks, StiffnessNotSemidefiniteIsNamed) {
  // A spring chain with one negative spring: K has a negative eigenvalue.
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(5, 4, 0.5, 0.3), {});
  SparseMatrix K = m.K;
  for (std::size_t j = 0; j < K.n; ++j)
    for (int k = K.col_start[j]; k < K.col_start[j + 1]; ++k) K.value[static_cast<std::size_t>(k)] *= -1.0;
  ModeOptions o;
  o.count = 4;
  o.stiffness_name = "K.mtx";
  EXPECT_NE(expect_input_error([&] {
              lowest_modes(K, m.M, o);
            }).find("K.mtx: the stiffness matrix is not positive semidefinite"),
            std::string::npos);
}

// ---- modes: Spectra against a dense solve ----

TEST(StructureModes, SpectraEqualsDenseOnAFreeFrame) {
  // Two layers of a skewed 5 x 4 grillage joined by columns: 240 DOFs, free-free (six rigid modes),
  // no symmetry (distinct elastic modes).
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(5, 4, 0.5, 0.3, 2, 0.2, 0.15), {});
  ASSERT_EQ(m.K.n, 240u);
  ModeOptions o;
  o.count = 20;
  const StructureModes s = lowest_modes(m.K, m.M, o);
  ASSERT_EQ(s.status, ModeStatus::Converged);
  ASSERT_EQ(s.omega2.size(), 20u);
  const StructureModes d = dense_modes(m.K, m.M);
  const Eigen::MatrixXd K = dense(m.K), M = dense(m.M);
  const auto n = static_cast<Eigen::Index>(m.K.n);
  Eigen::Map<const Eigen::MatrixXd> Phi(s.shapes.data.data(), n, 20), PhiD(d.shapes.data.data(), n, n);
  // Six rigid-body modes at 0, in the dense solve's null space.
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(s.omega2[static_cast<std::size_t>(k)], 0.0) << k;
    EXPECT_EQ(d.omega2[static_cast<std::size_t>(k)], 0.0) << k;
    const Eigen::VectorXd proj = PhiD.leftCols(6).transpose() * (M * Phi.col(k));
    EXPECT_NEAR(proj.norm(), 1.0, kModeTolerance) << k;
  }
  for (int k = 6; k < 20; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    EXPECT_NEAR(s.omega2[u] / d.omega2[u], 1.0, kModeTolerance) << k;
    // Unit modal mass and the same shape (same sign convention).
    EXPECT_NEAR(Phi.col(k).dot(M * Phi.col(k)), 1.0, kModeTolerance);
    EXPECT_LT((Phi.col(k) - PhiD.col(k)).norm() / PhiD.col(k).norm(), kShapeTolerance) << k;
    // The defining equation (backward error).
    EXPECT_LT((K * Phi.col(k) - s.omega2[u] * (M * Phi.col(k))).norm() /
                  ((K.norm() + s.omega2[u] * M.norm()) * Phi.col(k).norm()),
              kBackwardTolerance);
  }
  EXPECT_GT(d.omega2[6], 0.0);
}

TEST(StructureModes, ModesBelowACutoffAreAllOfThem) {
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(6, 5, 0.5, 0.3, 1, 0.0, 0.1), {});
  const StructureModes d = dense_modes(m.K, m.M);
  const double cutoff = std::sqrt(d.omega2[30]) / (2 * kPi) * 0.999;  // just below mode 31
  ModeOptions o;
  o.count = 4;  // grows by doubling
  const StructureModes s = modes_below(m.K, m.M, cutoff, o);
  ASSERT_EQ(s.omega2.size(), 30u);
  for (std::size_t k = 6; k < 30; ++k) EXPECT_NEAR(s.omega2[k] / d.omega2[k], 1.0, kModeTolerance);
}

// ---- Craig-Bampton ----

IsolatorModelPtr bilinear(double k_inf, double k, double slip) {
  return std::make_shared<MasingModel>(k_inf, std::vector<JenkinsElement>{{k, slip}});
}

/// A frame on four isolators at the corner nodes of its lower layer, outputs at a few nodes.
StructureSystem frame_on_isolators(const test_fe::Mesh& mesh, const test_fe::Section& sec, int nx, int ny,
                                   double cutoff_hz) {
  const test_fe::Matrices m = test_fe::assemble(mesh, sec);
  StructureSystem s;
  s.stiffness = m.K;
  s.mass = m.M;
  s.cutoff_hz = cutoff_hz;
  s.loss_factor = 0.02;
  int i = 0;
  for (int node : {0, nx - 1, nx * (ny - 1), nx * ny - 1}) {
    StructureMount mt;
    mt.name = "A" + std::to_string(++i);
    mt.dofs = {static_cast<std::size_t>(6 * node), static_cast<std::size_t>(6 * node + 1),
               static_cast<std::size_t>(6 * node + 2)};
    mt.axes = {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
    mt.models = {bilinear(2e4, 3e4, 1.0), bilinear(1e4, 2e4, 1.0), bilinear(1.5e4, 1e4, 1.0)};
    s.mounts.push_back(mt);
  }
  const int mid = (ny / 2) * nx + nx / 2;
  s.outputs = {{"mid_z", static_cast<std::size_t>(6 * mid + 2)},
               {"mid_x", static_cast<std::size_t>(6 * mid)},
               {"edge_z", static_cast<std::size_t>(6 * (nx / 2) + 2)},
               {"mid_ry", static_cast<std::size_t>(6 * mid + 4)}};
  return s;
}

std::vector<ComplexStiffness> complex_axes(const StructureSystem& s, double eta) {
  std::vector<ComplexStiffness> k;
  for (double v : s.axis_stiffness(StiffnessState::Stuck)) k.push_back({v, eta * v});
  return k;
}

TEST(CraigBampton, ReducedMatricesHaveTheDefiningStructure) {
  const int nx = 6, ny = 5;
  const StructureSystem s = frame_on_isolators(test_fe::grillage(nx, ny, 0.6, 0.4, 1, 0.0, 0.1), {}, nx, ny, 400.0);
  const CraigBampton cb = reduce(s);
  const std::size_t nb = cb.boundary_count();
  ASSERT_EQ(nb, 12u);
  ASSERT_GT(cb.modal_omega2.size(), 0u);
  const double kscale = std::abs(cb.stiffness(0, 0));
  for (std::size_t a = 0; a < cb.modal_omega2.size(); ++a) {
    // K_r = diag(K_bb + K_bi Psi, Omega^2), modal mass block the identity.
    for (std::size_t b = 0; b < nb; ++b) EXPECT_NEAR(cb.stiffness(b, nb + a), 0.0, 1e-9 * kscale);
    EXPECT_NEAR(cb.stiffness(nb + a, nb + a) / cb.modal_omega2[a], 1.0, 1e-9);
    EXPECT_NEAR(cb.mass(nb + a, nb + a), 1.0, 1e-9);
    EXPECT_LT(std::sqrt(cb.modal_omega2[a]), 2 * kPi * 400.0);
  }
  // The boundary rows of T are the identity: attachment DOFs stay physical.
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t c = 0; c < cb.size(); ++c) EXPECT_EQ(cb.transformation(cb.boundary[b], c), b == c ? 1.0 : 0.0);
  // A free structure: the Guyan block K_bb + K_bi Psi keeps the six rigid-body modes (statics exact).
  Eigen::Map<const Eigen::MatrixXd> Kr(cb.stiffness.data.data(), static_cast<Eigen::Index>(cb.size()),
                                       static_cast<Eigen::Index>(cb.size()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Kr.topLeftCorner(nb, nb));
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(es.eigenvalues()[k]), 1e-8 * es.eigenvalues().maxCoeff()) << k;
  EXPECT_GT(es.eigenvalues()[6], 1e-6 * es.eigenvalues().maxCoeff());
}

TEST(CraigBampton, ReducedFrfEqualsTheFullModelBelowHalfTheCutoff) {
  // 378 DOFs, 12 attachment DOFs; measured worst error 4.9e-4 (with residual vectors; 7e-2 without).
  const int nx = 9, ny = 7;
  const double cutoff = 600.0;
  const StructureSystem s = frame_on_isolators(test_fe::grillage(nx, ny, 0.6, 0.4, 1, 0.0, 0.1), {}, nx, ny, cutoff);
  const CraigBampton cb = reduce(s);
  const std::vector<ComplexStiffness> k = complex_axes(s, 0.1);
  double worst = 0.0, worst_hz = 0.0;
  for (const Vec3 d : {Vec3{0, 0, 1}, Vec3{1, 0.3, 0}}) {
    StructureExcitation e;
    e.base_amplitude = 1e-3;
    e.base_direction = d;
    e.loads = {{2, 0.5}};  // a force at an attachment DOF (mount A1, z)
    for (int i = 0; i < 60; ++i) {
      const double f = 1.0 * std::pow(0.5 * cutoff / 1.0, i / 59.0);
      const double w = 2 * kPi * f;
      const StructureResponse full = full_response(s, k, w, e), red = reduced_response(s, cb, k, w, e);
      double num = 0.0, den = 0.0;
      for (std::size_t o = 0; o < full.outputs.size(); ++o) {
        num += std::norm(red.outputs[o] - full.outputs[o]);
        den += std::norm(full.outputs[o]);
      }
      const double err = std::sqrt(num / den);
      if (err > worst) worst = err, worst_hz = f;
    }
  }
  EXPECT_LT(worst, kFrfTolerance) << "at " << worst_hz << " Hz with " << cb.modal_omega2.size() << " modes";
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(CraigBampton, APartNotConnectedToAnyAttachmentIsRefused) {
  // Two separate grillages; isolators only under the first.
  test_fe::Mesh a = test_fe::grillage(4, 3, 0.3, 0.2), b = test_fe::grillage(3, 3, 0.2, 0.2);
  const int offset = static_cast<int>(a.nodes.size());
  for (auto p : b.nodes) a.nodes.push_back({p[0] + 1.0, p[1], p[2]});
  for (auto e : b.elements) a.elements.push_back({e[0] + offset, e[1] + offset});
  const StructureSystem s = frame_on_isolators(a, {}, 4, 3, 200.0);
  EXPECT_NE(expect_input_error([&] { reduce(s); }).find("with the attachment DOFs held the structure is still free"),
            std::string::npos);
}

// ---- the system's modes ----

TEST(StructureSystemModes, DefiningEquationsAndMassFractions) {
  const int nx = 6, ny = 5;
  const StructureSystem s = frame_on_isolators(test_fe::grillage(nx, ny, 0.6, 0.4, 1, 0.0, 0.1), {}, nx, ny, 800.0);
  const CraigBampton cb = reduce(s);
  const SystemModes stuck = system_modes(s, cb, StiffnessState::Stuck);
  const SystemModes slip = system_modes(s, cb, StiffnessState::Slipping);
  ASSERT_EQ(stuck.modes.size(), cb.size());
  Vec3 sum{};
  for (const SystemMode& m : stuck.modes)
    for (int j = 0; j < 3; ++j) sum[j] += m.mass_fraction[j];
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(sum[j], 1.0, 1e-9) << j;  // complete in the reduced space
  // The slipping isolators are softer: every mode lower or equal (Rayleigh's monotonicity).
  for (std::size_t i = 0; i < stuck.modes.size(); ++i)
    EXPECT_LE(slip.modes[i].omega2, stuck.modes[i].omega2 * (1 + 1e-12));
  // Against the full model's lowest modes with the isolators' springs added to K.
  std::vector<Triplet> t;
  for (std::size_t j = 0; j < s.stiffness.n; ++j)
    for (int p = s.stiffness.col_start[j]; p < s.stiffness.col_start[j + 1]; ++p)
      t.push_back({s.stiffness.row[static_cast<std::size_t>(p)], static_cast<int>(j),
                   s.stiffness.value[static_cast<std::size_t>(p)]});
  const std::vector<double> k = s.axis_stiffness(StiffnessState::Stuck);
  for (std::size_t a = 0; a < s.mounts.size(); ++a)
    for (int ax = 0; ax < 3; ++ax)
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
          t.push_back({static_cast<int>(s.mounts[a].dofs[p]), static_cast<int>(s.mounts[a].dofs[q]),
                       k[3 * a + ax] * s.mounts[a].axes[ax][p] * s.mounts[a].axes[ax][q]});
  ModeOptions o;
  o.count = 12;
  const StructureModes full = lowest_modes(sparse_from_triplets(s.stiffness.n, t), s.mass, o);
  // Modes below 0.5 x the cutoff: the reduction's frequency error (measured at most 3.4e-6 here, with
  // residual vectors; 4e-3 without).
  for (std::size_t i = 0; i < 12; ++i) {
    ASSERT_LT(full.frequency_hz(i), 0.5 * s.cutoff_hz);
    EXPECT_NEAR(stuck.modes[i].frequency_hz / full.frequency_hz(i), 1.0, 1e-5) << i;
  }
}

TEST(StructureSystemModes, NoIsolatorStiffnessIsAMechanism) {
  const int nx = 4, ny = 3;
  const StructureSystem s = frame_on_isolators(test_fe::grillage(nx, ny, 0.3, 0.2), {}, nx, ny, 500.0);
  const CraigBampton cb = reduce(s);
  std::vector<double> k(s.axis_count(), 0.0);
  EXPECT_THROW(system_modes(s, cb, k), std::invalid_argument);
}

// ---- the system file ----

struct Files {
  test::ScratchDir dir{"structure"};
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir.dir / name) << text;
    return (dir.dir / name).string();
  }
};

std::string mount_json(const std::string& dofs) {
  return R"({"name": "A", "dofs": )" + dofs +
         R"(, "axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
     "tc": {"model": "bilinear", "k_inf": 2e4, "k": 3e4, "slip_force": 1},
     "shear": {"model": "bilinear", "k_inf": 1e4, "k": 2e4, "slip_force": 1},
     "roll": {"model": "bilinear", "k_inf": 1e4, "k": 2e4, "slip_force": 1}})";
}

TEST(StructureFile, ReadsAndChecksPaths) {
  Files f;
  const test_fe::Matrices m = test_fe::assemble(test_fe::grillage(3, 3, 0.3, 0.3), {});
  write_matrix_market((f.dir.dir / "K.mtx").string(), m.K);
  write_matrix_market((f.dir.dir / "M.mtx").string(), m.M);
  const std::string ok = f.write("s.json", R"({"structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": 300},
    "mounts": [)" + mount_json("[0, 1, 2]") + R"(], "outputs": {"tip": 50}})");
  const StructureSystemFile sf = read_structure_system(ok);
  EXPECT_EQ(sf.system.dof_count(), 54u);
  EXPECT_EQ(sf.system.mounts.size(), 1u);
  EXPECT_EQ(sf.system.outputs[0].dof, 50u);
  EXPECT_EQ(sf.system.name, "s");

  auto err = [&](const std::string& json) {
    const std::string p = f.write("bad.json", json);
    return expect_input_error([&] { read_structure_system(p); });
  };
  const std::string head = R"({"structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": 300}, "mounts": [)";
  const std::string bad = (f.dir.dir / "bad.json").string();
  EXPECT_EQ(err(head + mount_json("[0, 1, 54]") + "]}"),
            bad + ": at mounts[0].dofs[2]: DOF 54 is outside the structure's 54 DOFs (0-based rows 0 .. 53 of " +
                (f.dir.dir / "K.mtx").string() + ")");
  EXPECT_EQ(err(head + mount_json("[0, 1, 1.5]") + "]}"),
            bad +
                ": at mounts[0].dofs[2]: expected a DOF number (a whole number >= 0, a 0-based row of the "
                "matrices), got 1.5");
  EXPECT_EQ(err(head + mount_json("[0, 1, 1]") + "]}"),
            bad + ": at mounts[0].dofs[2]: DOF 1 is already used by this mount; each DOF joins one isolator axis set");
  EXPECT_NE(err(head + mount_json("[0, 1, 2]") + ", " + mount_json("[2, 3, 4]") + "]}").find("at mounts[1].name"),
            std::string::npos);
  EXPECT_NE(err(R"({"structure": {"stiffness": "K.mtx", "mass": "M.mtx"}, "mounts": []})")
                .find("at structure: missing key 'cutoff_hz'"),
            std::string::npos);
  EXPECT_NE(err(R"({"structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": 10, "damping": 1}})")
                .find("at structure.damping: unknown key 'damping'"),
            std::string::npos);
  EXPECT_NE(err(R"({"structure": {"stiffness": "nope.mtx", "mass": "M.mtx", "cutoff_hz": 10}})")
                .find("at structure.stiffness: " + (f.dir.dir / "nope.mtx").string() + ": cannot open"),
            std::string::npos);
  f.write("M3.mtx", "%%MatrixMarket matrix coordinate real symmetric\n3 3 3\n1 1 1\n2 2 1\n3 3 1\n");
  EXPECT_NE(err(R"({"structure": {"stiffness": "K.mtx", "mass": "M3.mtx", "cutoff_hz": 10}})").find("is 3 x 3 but"),
            std::string::npos);
  f.write("Kbad.mtx", "%%MatrixMarket matrix coordinate real symmetric\n54 54 1\n1 1 x\n");
  EXPECT_NE(err(R"({"structure": {"stiffness": "Kbad.mtx", "mass": "M.mtx", "cutoff_hz": 10}})")
                .find("Kbad.mtx:3: entry (1, 1): 'x' is not a finite number"),
            std::string::npos);
  std::string at = mount_json("[0, 1, 2]");
  at.replace(at.find("\"dofs\""), 6, "\"at_m\"");
  EXPECT_NE(err(head + at + "]}").find("give \"dofs\": [ix, iy, iz]"), std::string::npos);
  EXPECT_NE(err(head + mount_json("[0, 1, 2]") + R"(], "outputs": {"tip": -1}})").find("at outputs.tip: DOF -1"),
            std::string::npos);
}

}  // namespace

namespace {

// Fixed-interface modes and residual vectors that together span the whole interior: the residual
// left after projecting out the modes is round-off and must be dropped (kept, it gave M_r a direction
// of almost no mass and a spurious mode of omega^2 ~ -1e-9, read as a mechanism). The reduction is
// then exact: with springs to ground at the attachment DOFs (physical coordinates in both models),
// the reduced eigenvalues equal the full model's.
TEST(CraigBampton, ModesThatSpanTheInteriorLeaveNoRoundOffVectors) {
  const int nodes = 6, n = 3 * nodes;  // a chain of point masses, three translations each
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n), M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < nodes; ++i)
    for (int c = 0; c < 3; ++c) {
      const int a = 3 * i + c, b = 3 * (i + 1) + c;
      const double k = 1e6 * (c + 1);
      K(a, a) += k, K(b, b) += k, K(a, b) -= k, K(b, a) -= k;
    }
  for (int i = 0; i < n; ++i) M(i, i) = (i < 3 || i >= n - 3) ? 0.5 : 1.0;
  auto sparse = [n](const Eigen::MatrixXd& A) {
    std::vector<Triplet> t;
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i)
        if (A(i, j) != 0.0) t.push_back({i, j, A(i, j)});
    return sparse_from_triplets(static_cast<std::size_t>(n), t);
  };
  const std::vector<std::size_t> boundary{0, 1, 2, 15, 16, 17};
  for (double cutoff : {300.0, 600.0, 5000.0}) {
    const CraigBampton cb = craig_bampton(sparse(K), sparse(M), boundary, cutoff);
    EXPECT_LE(cb.size(), static_cast<std::size_t>(n)) << cutoff;
    Eigen::MatrixXd Kr(cb.size(), cb.size()), Mr(cb.size(), cb.size());
    for (std::size_t i = 0; i < cb.size(); ++i)
      for (std::size_t j = 0; j < cb.size(); ++j) Kr(i, j) = cb.stiffness(i, j), Mr(i, j) = cb.mass(i, j);
    Eigen::MatrixXd Kg = K;
    for (std::size_t k = 0; k < boundary.size(); ++k) {
      Kg(static_cast<Eigen::Index>(boundary[k]), static_cast<Eigen::Index>(boundary[k])) += 2e4;
      Kr(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)) += 2e4;
    }
    const Eigen::VectorXd full = Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(Kg, M).eigenvalues();
    const Eigen::VectorXd red = Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(Kr, Mr).eigenvalues();
    ASSERT_GT(red(0), 0.0) << cutoff;
    if (cb.size() == static_cast<std::size_t>(n))  // the reduction spans the model: exact
      for (Eigen::Index i = 0; i < red.size(); ++i) EXPECT_NEAR(red(i) / full(i), 1.0, 1e-9) << cutoff << " " << i;
    else  // Rayleigh-Ritz: every reduced eigenvalue at or above the full model's
      for (Eigen::Index i = 0; i < red.size(); ++i) EXPECT_GE(red(i), full(i) * (1.0 - 1e-9)) << cutoff << " " << i;
  }
}

}  // namespace
