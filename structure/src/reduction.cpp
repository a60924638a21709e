// Craig-Bampton reduction (docs/structure.md §Reduction).
#include "wri/structure/reduction.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SparseCholesky>
#include <fmt/core.h>

#include "eigen_support.hpp"
#include "wri/core/input_error.hpp"

namespace wri::structure {
namespace {
using detail::Sparse;
}  // namespace

std::vector<double> CraigBampton::recovery_row(std::size_t dof) const {
  std::vector<double> r(size());
  for (std::size_t k = 0; k < r.size(); ++k) r[k] = transformation(dof, k);
  return r;
}

std::size_t CraigBampton::boundary_index(std::size_t dof) const noexcept {
  const auto it = std::find(boundary.begin(), boundary.end(), dof);
  return it == boundary.end() ? size() : static_cast<std::size_t>(it - boundary.begin());
}

CraigBampton craig_bampton(const SparseMatrix& K, const SparseMatrix& M, const std::vector<std::size_t>& boundary,
                           double cutoff_hz, const ModeOptions& options, std::size_t max_modes) {
  const std::size_t n = K.n;
  if (M.n != n)
    throw InputError(fmt::format("{}: the mass matrix is {} x {} but the stiffness matrix {} is {} x {}",
                                 options.mass_name, M.n, M.n, options.stiffness_name, n, n));
  if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz))
    throw InputError(fmt::format("the cutoff frequency must be > 0 Hz and finite, got {}", cutoff_hz));
  if (boundary.empty()) throw InputError("a Craig-Bampton reduction needs at least one boundary (attachment) DOF");
  check_mass(M, options.mass_name);
  // Position of each DOF in the boundary set (b) or in the interior (i).
  std::vector<long> bpos(n, -1), ipos(n, -1);
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const std::size_t d = boundary[k];
    if (d >= n)
      throw InputError(fmt::format("{}: attachment DOF {} is outside the {}-DOF model (0-based DOFs)",
                                   options.stiffness_name, d, n));
    if (bpos[d] >= 0) throw InputError(fmt::format("attachment DOF {} is given twice", d));
    bpos[d] = static_cast<long>(k);
  }
  std::vector<std::size_t> interior;
  for (std::size_t d = 0; d < n; ++d)
    if (bpos[d] < 0) {
      ipos[d] = static_cast<long>(interior.size());
      interior.push_back(d);
    }
  const auto nb = static_cast<Eigen::Index>(boundary.size()), ni = static_cast<Eigen::Index>(interior.size());

  // Partitions K_ii, M_ii (sparse) and K_ib (dense, ni x nb).
  std::vector<Triplet> kii, mii;
  Eigen::MatrixXd Kib = Eigen::MatrixXd::Zero(ni, nb);
  auto split = [&](const SparseMatrix& A, std::vector<Triplet>* ii, Eigen::MatrixXd* ib) {
    for (std::size_t j = 0; j < n; ++j)
      for (int p = A.col_start[j]; p < A.col_start[j + 1]; ++p) {
        const auto i = static_cast<std::size_t>(A.row[static_cast<std::size_t>(p)]);
        const double v = A.value[static_cast<std::size_t>(p)];
        if (ipos[i] >= 0 && ipos[j] >= 0)
          ii->push_back({static_cast<int>(ipos[i]), static_cast<int>(ipos[j]), v});
        else if (ib && ipos[i] >= 0 && bpos[j] >= 0)
          (*ib)(ipos[i], bpos[j]) = v;
      }
  };
  split(K, &kii, &Kib);
  split(M, &mii, nullptr);

  CraigBampton cb;
  cb.boundary = boundary;
  cb.cutoff_hz = cutoff_hz;
  Eigen::MatrixXd Psi(ni, nb);
  StructureModes fixed;
  if (ni > 0) {
    const SparseMatrix Kii = sparse_from_triplets(interior.size(), kii);
    const SparseMatrix Mii = sparse_from_triplets(interior.size(), mii);
    // Static constraint modes Psi = -K_ii^-1 K_ib; K_ii must be positive definite (boundary held).
    const Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::AMDOrdering<int>> f(detail::view(Kii));
    double largest = 0.0;
    for (std::size_t j = 0; j < Kii.n; ++j) largest = std::max(largest, std::abs(Kii.at(j, j)));
    const Eigen::VectorXd D = f.info() == Eigen::Success ? Eigen::VectorXd(f.vectorD()) : Eigen::VectorXd();
    Eigen::Index bad = -1;
    if (f.info() != Eigen::Success) bad = 0;
    for (Eigen::Index k = 0; bad < 0 && k < D.size(); ++k)
      if (!(D[k] > kDefiniteTolerance * largest)) bad = k;
    if (bad >= 0)
      throw InputError(fmt::format(
          "{}: with the attachment DOFs held the structure is still free to move (the stiffness of the interior DOFs "
          "is singular, near 0-based DOF {}): a part not connected to any attachment, or a DOF with no stiffness",
          options.stiffness_name, interior[static_cast<std::size_t>(f.permutationPinv().indices()[bad])]));
    Psi = -f.solve(Kib);
    // Fixed-interface normal modes below the cutoff.
    ModeOptions mo = options;
    mo.stiffness_name = options.stiffness_name + " (attachments held)";
    fixed = modes_below(Kii, Mii, cutoff_hz, mo, max_modes);
    if (fixed.status != ModeStatus::Converged)
      throw InputError(
          fmt::format("{}: the fixed-interface modes below {} Hz did not converge ({} found); raise the "
                      "iteration limit or lower the cutoff",
                      options.stiffness_name, cutoff_hz, fixed.omega2.size()));
    cb.modal_omega2 = fixed.omega2;
    if (options.residual_vectors) {
      // Residual vectors: the interior's static response to the inertia load of the constraint modes,
      // R = K_ii^-1 (M_ii Psi + M_ib), less its part in the kept modes (M_ii-orthogonal to Phi), then
      // Rayleigh-Ritz on span(R): K_ii- and M_ii-orthogonal to Phi and to each other, so K_r stays
      // block diagonal. They carry the truncated modes' quasi-static share of the base-driven response.
      Eigen::MatrixXd Mib = Eigen::MatrixXd::Zero(ni, nb);
      for (std::size_t j = 0; j < n; ++j)
        for (int p = M.col_start[j]; p < M.col_start[j + 1]; ++p) {
          const auto i = static_cast<std::size_t>(M.row[static_cast<std::size_t>(p)]);
          if (ipos[i] >= 0 && bpos[j] >= 0) Mib(ipos[i], bpos[j]) = M.value[static_cast<std::size_t>(p)];
        }
      const detail::SparseMap Miiv = detail::view(Mii);
      const Eigen::MatrixXd load = Miiv.selfadjointView<Eigen::Lower>() * Psi + Mib;
      Eigen::MatrixXd R = f.solve(load);
      // The size of the residual before the kept modes are projected out: what is left after the
      // projection is measured against it, so that when the kept modes span (nearly) all of the
      // interior the round-off that remains is dropped, not normalised into spurious vectors.
      double before = 0.0;
      for (Eigen::Index k = 0; k < R.cols(); ++k)
        before = std::max(before, R.col(k).dot(Miiv.selfadjointView<Eigen::Lower>() * R.col(k)));
      Eigen::Map<const Eigen::MatrixXd> Phi(fixed.shapes.data.data(), ni,
                                            static_cast<Eigen::Index>(fixed.omega2.size()));
      for (int pass = 0; pass < 2; ++pass) R -= Phi * (Phi.transpose() * (Miiv.selfadjointView<Eigen::Lower>() * R));
      // M_ii-orthonormal basis of span(R), dropping directions below kResidualRankTolerance.
      const Eigen::MatrixXd G = R.transpose() * (Miiv.selfadjointView<Eigen::Lower>() * R);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gs(G);
      const double gmax = before;
      std::vector<Eigen::Index> keep;
      for (Eigen::Index k = 0; k < G.rows(); ++k)
        if (gs.eigenvalues()[k] > kResidualRankTolerance * gmax) keep.push_back(k);
      Eigen::MatrixXd Q(ni, static_cast<Eigen::Index>(keep.size()));
      for (std::size_t k = 0; k < keep.size(); ++k)
        Q.col(static_cast<Eigen::Index>(k)) = R * gs.eigenvectors().col(keep[k]) / std::sqrt(gs.eigenvalues()[keep[k]]);
      if (Q.cols() > 0) {
        const detail::SparseMap Kiiv = detail::view(Kii);
        const Eigen::MatrixXd Kq = Q.transpose() * (Kiiv.selfadjointView<Eigen::Lower>() * Q);
        const Eigen::MatrixXd Mq = Q.transpose() * (Miiv.selfadjointView<Eigen::Lower>() * Q);
        const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> rr(0.5 * (Kq + Kq.transpose()),
                                                                           0.5 * (Mq + Mq.transpose()));
        const Eigen::MatrixXd V = Q * rr.eigenvectors();
        const std::size_t m0 = fixed.omega2.size(), m1 = m0 + static_cast<std::size_t>(V.cols());
        DenseMatrix shapes(static_cast<std::size_t>(ni), m1);
        std::copy(fixed.shapes.data.begin(), fixed.shapes.data.end(), shapes.data.begin());
        std::copy(V.data(), V.data() + V.size(), shapes.data.begin() + static_cast<std::ptrdiff_t>(m0 * ni));
        fixed.shapes = std::move(shapes);
        for (Eigen::Index k = 0; k < V.cols(); ++k) cb.residual_omega2.push_back(rr.eigenvalues()[k]);
      }
    }
  }
  const auto nm = static_cast<Eigen::Index>(cb.modal_omega2.size() + cb.residual_omega2.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), nb + nm);
  for (Eigen::Index k = 0; k < nb; ++k) T(static_cast<Eigen::Index>(boundary[static_cast<std::size_t>(k)]), k) = 1.0;
  for (Eigen::Index r = 0; r < ni; ++r) {
    const auto row = static_cast<Eigen::Index>(interior[static_cast<std::size_t>(r)]);
    T.row(row).head(nb) = Psi.row(r);
    for (Eigen::Index m = 0; m < nm; ++m) T(row, nb + m) = fixed.shapes(static_cast<std::size_t>(r), m);
  }
  const detail::SparseMap Kv = detail::view(K), Mv = detail::view(M);
  const Eigen::MatrixXd KT = Kv.selfadjointView<Eigen::Lower>() * T, MT = Mv.selfadjointView<Eigen::Lower>() * T;
  Eigen::MatrixXd Kr = T.transpose() * KT, Mr = T.transpose() * MT;
  Kr = 0.5 * (Kr + Kr.transpose()).eval();
  Mr = 0.5 * (Mr + Mr.transpose()).eval();
  cb.stiffness = detail::to_dense(Kr);
  cb.mass = detail::to_dense(Mr);
  cb.transformation = detail::to_dense(T);
  return cb;
}

}  // namespace wri::structure
