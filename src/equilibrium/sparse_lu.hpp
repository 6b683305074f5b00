#pragma once
// whirl's sparse LUs: UMFPACK (SuiteSparse) through Eigen's wrapper, with one choice of
// fill-reducing ordering for every factorisation (docs/fe-models.md "The sparse path").
// Internal to the library: UMFPACK's headers are its private dependency.

#include <Eigen/UmfPackSupport>
#include <limits>

namespace whirl {

/// Sets the ordering of `lu` before its analysis: the one CHOLMOD picks, AMD, or METIS's
/// nested dissection where AMD's fill is large. On the generated brake AMD stays at 9449
/// DOFs (a thin plate, whose LU fills in as in 2D), and METIS is taken at 99,090 (more than
/// two elements through the disc): a complex LU of Q(sigma) there takes 7.8 s instead of
/// 15.2 s, and a solve 0.145 s instead of 0.21 s.
template <class Matrix>
void use_fill_reducing_ordering(Eigen::UmfPackLU<Matrix>& lu) {
  lu.umfpackControl()(UMFPACK_ORDERING) = UMFPACK_ORDERING_CHOLMOD;
}

/// Turns off UMFPACK's iterative refinement of the solves (by default up to two steps, each
/// a residual and one more solve): for the callers that correct their own errors against the
/// true residual (Newton, chord steps, residual inverse iteration) or need no more than the
/// LU's accuracy (Arnoldi). The refinement made each solve about three.
template <class Matrix>
void without_refinement(Eigen::UmfPackLU<Matrix>& lu) {
  lu.umfpackControl()(UMFPACK_IRSTEP) = 0;
}

/// UMFPACK's LU with the solve of the adjoint system A^H x = b on the same factors
/// (UMFPACK_At), which Eigen's wrapper does not offer: a left eigenvector then takes no LU
/// of its own. A failed solve is NaN, as a failed factorisation's step is in the equilibrium:
/// the iterations that take it stop there and say so.
template <class Matrix>
class AdjointUmfPackLU : public Eigen::UmfPackLU<Matrix> {
 public:
  using Scalar = typename Matrix::Scalar;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  [[nodiscard]] Vector solve_adjoint(const Vector& b) const {
    Vector x(b.size());
    const auto code = Eigen::umfpack_solve(UMFPACK_At, this->mp_matrix.outerIndexPtr(), this->mp_matrix.innerIndexPtr(),
                                           this->mp_matrix.valuePtr(), x.data(), const_cast<Scalar*>(b.data()),
                                           this->m_numeric, this->m_control.data(), this->m_umfpackInfo.data());
    if (code != UMFPACK_OK && code != UMFPACK_WARNING_singular_matrix)
      x.setConstant(Scalar(std::numeric_limits<double>::quiet_NaN()));
    return x;
  }
};

}  // namespace whirl
