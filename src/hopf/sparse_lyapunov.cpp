// The first Lyapunov coefficient of a sparse model's Hopf point from its own matrices
// (whirl/lyapunov.hpp; docs/fe-models.md "Criticality on the sparse path").

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "whirl/lyapunov.hpp"
#include "whirl/polynomial_system.hpp"
#include "equilibrium/sparse_lu.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {
namespace {

using Complex = std::complex<double>;

/// The order-th derivative of f_nl at q0 applied to x[0..order-1]:
/// sum over the force points of weight N^(order)(g0) (a.x1)...(a.x_order) b.
Eigen::VectorXcd derivative(const SparseSystem& s, const Eigen::VectorXd& q0, const std::array<const Eigen::VectorXcd*, 3>& x,
                            int order) {
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(s.size());
  for (const auto& el : s.elements)
    for (const auto& p : el.points) {
      const double g0 = sparse_dot(p.a, q0);
      if (el.unilateral && g0 <= 0.0)
        throw std::runtime_error("the contact '" + el.name +
                                 "' is open or at its kink at the equilibrium: its force has no Taylor expansion there");
      Complex f = p.weight * el.law_derivative(g0, order);
      for (int k = 0; k < order; ++k) f *= sparse_dot(p.a, *x[static_cast<std::size_t>(k)]);
      for (const auto& [i, v] : p.b) out[i] += f * v;
    }
  return out;
}

template <class Matrix>
Eigen::VectorXcd solve(const Matrix& a, const Eigen::VectorXcd& rhs, const char* what) {
  Eigen::UmfPackLU<Matrix> lu;
  use_fill_reducing_ordering(lu);
  lu.compute(a);
  if (lu.info() != Eigen::Success) throw std::runtime_error(std::string("the normal form: ") + what + " is singular");
  if constexpr (std::is_same_v<typename Matrix::Scalar, double>) {
    Eigen::VectorXcd out(rhs.size());
    out.real() = lu.solve(Eigen::VectorXd(rhs.real()));
    out.imag() = lu.solve(Eigen::VectorXd(rhs.imag()));
    return out;
  } else {
    return lu.solve(rhs);
  }
}

}  // namespace

LyapunovCoefficient sparse_lyapunov(const SparseSystem& system, const Eigen::VectorXd& q0, Complex lambda,
                                    const Eigen::VectorXcd& u_in, const Eigen::VectorXcd& left) {
  if (left.size() != u_in.size() || !left.allFinite() || left.norm() == 0.0)
    throw std::runtime_error("the normal form: no left eigenvector of the critical pair");
  const SparseMatrix kt = system.tangent_stiffness(q0);
  const double omega = lambda.imag();
  // The state vector (u, lambda u) of unit 2-norm, as the centre manifold's eigenvector.
  const Eigen::VectorXcd u = u_in / (u_in.norm() * std::sqrt(1.0 + std::norm(lambda)));
  const Eigen::VectorXcd slope = quadratic_pencil_slope_times(system.mass, system.damping, lambda, u);
  const Eigen::VectorXcd w = left / std::conj(left.dot(slope));  // w^H Q'(lambda) u = 1

  const Eigen::VectorXcd ubar = u.conjugate();
  const Eigen::VectorXcd h11 = solve(kt, derivative(system, q0, {&u, &ubar, nullptr}, 2), "K_t");
  const Complex s2(0.0, 2.0 * omega);
  Eigen::SparseMatrix<Complex> q2 = quadratic_pencil(system.mass, system.damping, kt, s2);
  q2.makeCompressed();
  const Eigen::VectorXcd h20 = solve(q2, derivative(system, q0, {&u, &u, nullptr}, 2), "Q(2 i omega0)");
  const Complex c1 = 0.5 * (w.dot(derivative(system, q0, {&u, &u, &ubar}, 3)) +
                            2.0 * w.dot(derivative(system, q0, {&u, &h11, nullptr}, 2)) +
                            w.dot(derivative(system, q0, {&ubar, &h20, nullptr}, 2)));
  LyapunovCoefficient out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.f20 = out.f11 = out.f02 = out.f21 = Complex(nan, nan);
  out.c1 = c1;
  out.omega0 = omega;
  out.l1 = c1.real() / omega;
  out.supercritical = c1.real() < 0.0;
  return out;
}

}  // namespace whirl
