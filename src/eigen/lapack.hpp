#pragma once
// The LAPACK routines whirl calls (OpenBLAS's at run time), declared with gfortran's
// calling convention: arguments by address and, last, the hidden lengths of the character
// arguments. Used by eigen.cpp (dgeev) and dense_lu.cpp (dgetrf, dgetrs, dgecon).

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

extern "C" {
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr, double* wi,
            double* vl, const int* ldvl, double* vr, const int* ldvr, double* work, const int* lwork, int* info,
            std::size_t jobvl_length, std::size_t jobvr_length);
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info, std::size_t trans_length);
void dgecon_(const char* norm, const int* n, const double* a, const int* lda, const double* anorm, double* rcond,
             double* work, int* iwork, int* info, std::size_t norm_length);
}

namespace whirl::detail {

/// n as LAPACK's 32-bit integer; invalid_argument, naming `who`, beyond it.
inline int lapack_size(Eigen::Index n, const char* who) {
  if (n > std::numeric_limits<int>::max())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(n) + " rows exceed LAPACK's 32-bit sizes");
  return static_cast<int>(n);
}

}  // namespace whirl::detail
