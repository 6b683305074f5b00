#pragma once
// whirl's sparse LUs: UMFPACK (SuiteSparse) through Eigen's wrapper, with one choice of
// fill-reducing ordering for every factorisation (docs/fe-models.md "The sparse path").
// Internal to the library: UMFPACK's headers are its private dependency.

#include <Eigen/UmfPackSupport>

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

}  // namespace whirl
