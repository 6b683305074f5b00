// Modal reduction of a sparse model (docs/fe-models.md "Reduction"): normal modes by
// Spectra's shift-invert Lanczos on (K_s, M) with CHOLMOD's Cholesky of K_s, the static
// shape, optional static residual modes of the contact pairs, mass-orthonormalised by
// Gram-Schmidt.

#include "whirl/modal_reduction.hpp"

#include <Eigen/CholmodSupport>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "whirl/equilibrium.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {

void ReductionOptions::validate() const {
  if (modes < 1 || modes > 2000) throw std::invalid_argument("the reduction keeps 1 to 2000 modes, got " + std::to_string(modes));
}

namespace {

/// (K - sigma M)^-1 x for Spectra's shift-invert Lanczos, by CHOLMOD's supernodal Cholesky:
/// K - sigma M is symmetric positive definite for the shift sigma = 0 used here. The factor
/// then also gives the static residual modes K^-1 f.
class CholeskyShiftInvert {
 public:
  using Scalar = double;
  CholeskyShiftInvert(const SparseMatrix& K, const SparseMatrix& M) : K_(K), M_(M) {}
  [[nodiscard]] Eigen::Index rows() const { return K_.rows(); }
  [[nodiscard]] Eigen::Index cols() const { return K_.cols(); }
  void set_shift(double sigma) {
    llt_.compute(K_ - sigma * M_);
    if (llt_.info() != Eigen::Success)
      throw std::runtime_error("reduction: the symmetric tangent stiffness is not positive definite (a rigid-body "
                               "mode, or a negative stiffness): its normal modes cannot be computed");
  }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<Eigen::VectorXd>(y_out, K_.rows()) = llt_.solve(Eigen::Map<const Eigen::VectorXd>(x_in, K_.rows()));
  }
  [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const { return llt_.solve(b); }

 private:
  const SparseMatrix &K_, &M_;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> llt_;
};

/// The lowest `count` eigenpairs of K phi = omega^2 M phi (K symmetric positive definite);
/// `op` is left factorised at the shift 0.
std::pair<Eigen::VectorXd, Eigen::MatrixXd> lowest_modes(CholeskyShiftInvert& op, const SparseMatrix& M, int count) {
  using BOp = Spectra::SparseSymMatProd<double>;
  BOp bop(M);
  const Eigen::Index n = op.rows();
  const Eigen::Index nev = std::min<Eigen::Index>(count, n - 1);
  const Eigen::Index ncv = std::min<Eigen::Index>(std::max<Eigen::Index>(2 * nev + 1, 20), n);
  Spectra::SymGEigsShiftSolver<CholeskyShiftInvert, BOp, Spectra::GEigsMode::ShiftInvert> eigs(op, bop, nev, ncv, 0.0);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw std::runtime_error("the normal modes of the reduction did not converge (Spectra)");
  return {eigs.eigenvalues(), eigs.eigenvectors()};
}

/// Appends to the M-orthonormal columns T(:, 0..used) each column of X that does not lie in
/// their span and that of the columns appended before it, to 1e-8 of its M-norm, M-normalised:
/// classical Gram-Schmidt with a second pass. MT holds M T (M is symmetric, so T^T M y =
/// (M T)^T y): a column costs two products with M, for its norm before and after, instead of
/// one per projection. The products with T are made a block of columns at a time, then the
/// block's columns are taken one by one against its own kept ones: T is read twice per block
/// instead of twice per column. (At 99,090 DOFs, 493 columns took 39 s one by one with a
/// product with M per projection, memory-bound.) Returns whether each column was kept.
std::vector<bool> append_orthonormal(Eigen::MatrixXd& T, Eigen::MatrixXd& MT, Eigen::Index& used,
                                     const SparseMatrix& M, const Eigen::MatrixXd& X) {
  constexpr Eigen::Index kBlock = 32;
  const RowMajorSparse rows(M);
  std::vector<bool> kept;
  for (Eigen::Index first = 0; first < X.cols(); first += kBlock) {
    Eigen::MatrixXd Y = X.middleCols(first, std::min(kBlock, X.cols() - first));
    const Eigen::VectorXd norm0 =
        Y.cwiseProduct(sparse_times(rows, Y)).colwise().sum().transpose().cwiseMax(0.0).cwiseSqrt();
    for (int pass = 0; pass < 2 && used > 0; ++pass)
      Y -= T.leftCols(used) * (MT.leftCols(used).transpose() * Y);
    const Eigen::Index start = used;
    for (Eigen::Index j = 0; j < Y.cols(); ++j) {
      Eigen::VectorXd v = Y.col(j);
      const auto B = T.middleCols(start, used - start), MB = MT.middleCols(start, used - start);
      for (int pass = 0; pass < 2; ++pass) v -= B * (MB.transpose() * v);
      const Eigen::VectorXd Mv = rows * v;
      const double norm = std::sqrt(v.dot(Mv));
      kept.push_back(norm0[j] > 0.0 && norm > 1e-8 * norm0[j]);
      if (!kept.back()) continue;
      T.col(used) = v / norm;
      MT.col(used++) = Mv / norm;
    }
  }
  return kept;
}

}  // namespace

Reduction reduce(const Model& model, const ReductionOptions& options) {
  options.validate();
  const auto stage = [&](const std::string& text) {
    if (options.stage) options.stage("reduction: " + text);
  };
  stage("assembly and static equilibrium");
  const SparseSystem s = model.assemble_sparse();
  EquilibriumOptions eo;
  eo.tangent = options.tangent;
  const EquilibriumResult eq = solve_equilibrium(s, eo);
  if (!eq.ok()) throw std::runtime_error("reduction: static equilibrium: " + eq.message);
  const SparseMatrix Kt = s.tangent_stiffness(eq.q);
  const SparseMatrix Ks = 0.5 * (Kt + SparseMatrix(Kt.transpose()));
  Reduction out;
  CholeskyShiftInvert op(Ks, s.mass);
  stage(std::to_string(options.modes) + " normal modes (shift-invert Lanczos)");
  const auto [values, vectors] = lowest_modes(op, s.mass, options.modes);
  out.modes = static_cast<int>(values.size());
  Eigen::MatrixXd residual;  // with static_modes: K_s^-1 of each contact point's force vector b, in one solve
  if (options.static_modes) {
    stage("contact residual modes");
    Eigen::Index points = 0;
    for (const auto& el : s.elements) points += static_cast<Eigen::Index>(el.points.size());
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(s.size(), points);
    Eigen::Index k = 0;
    for (const auto& el : s.elements)
      for (const auto& p : el.points) {
        for (const auto& [i, v] : p.b) F(i, k) += v;
        ++k;
      }
    residual = points > 0 ? op.solve(F) : F;  // CHOLMOD refuses a solve without columns
  }
  stage("orthonormal basis and projection");
  // The candidates: the modes from the lowest, the static shape (the reduced equilibrium is
  // then the full one), the residual modes.
  Eigen::MatrixXd candidates(s.size(), out.modes + 1 + residual.cols());
  for (Eigen::Index k = values.size() - 1; k >= 0; --k) {  // Spectra lists the largest 1/(lambda - 0) first
    candidates.col(values.size() - 1 - k) = vectors.col(k);
    out.mode_frequencies_hz.push_back(std::sqrt(std::max(values[k], 0.0)) / (2.0 * std::numbers::pi));
  }
  candidates.col(out.modes) = eq.q;
  candidates.rightCols(residual.cols()) = residual;
  Eigen::MatrixXd T(s.size(), candidates.cols()), MT(s.size(), candidates.cols());
  Eigen::Index used = 0;
  const std::vector<bool> kept = append_orthonormal(T, MT, used, s.mass, candidates);
  out.static_modes = static_cast<int>(std::count(kept.begin() + out.modes + 1, kept.end(), true));
  T.conservativeResize(Eigen::NoChange, used);
  std::vector<std::string> names;
  for (Eigen::Index k = 0; k < used; ++k) names.push_back("z" + std::to_string(k + 1));
  out.model = model.project(T, names,
                            model.description() + " (reduced: " + std::to_string(out.modes) + " modes, static shape" +
                                (options.static_modes ? ", " + std::to_string(out.static_modes) + " contact residual modes" : "") +
                                ")");
  out.basis = std::move(T);
  out.full_dofs = s.dof_names();
  out.equilibrium = eq.q;
  return out;
}

Eigen::MatrixXd to_full(const Reduction& reduction, const Eigen::MatrixXd& reduced) {
  return reduced * reduction.basis.transpose();
}

Eigen::VectorXd full_half_peak_to_peak(const Reduction& reduction, const Eigen::MatrixXd& reduced) {
  const Eigen::MatrixXd q = to_full(reduction, reduced);
  return 0.5 * (q.colwise().maxCoeff() - q.colwise().minCoeff()).transpose();
}

ReducedHopf reduce_with_hopf(const Model& model, const ReductionOptions& reduction, const HopfOptions& hopf) {
  ReducedHopf out{reduce(model, reduction), {}};
  if (reduction.stage)
    reduction.stage("reduction: its Hopf point (dense path, " + std::to_string(out.reduction.size()) + " coordinates)");
  out.hopf = find_hopf(out.reduction.model, hopf);
  return out;
}

}  // namespace whirl
