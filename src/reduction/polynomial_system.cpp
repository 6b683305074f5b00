#include "whirl/polynomial_system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace whirl {

void PolynomialSystem::rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const {
  dydt.noalias() = linear * y;
  double power = 1.0;
  for (const auto& A_l : linear_parameter) {
    power *= parameter_offset;
    dydt.noalias() += power * A_l * y;
  }
  for (const auto& t : terms) {
    const double scale = t.coefficient * std::pow(parameter_offset, t.parameter_power) *
                         std::pow(sparse_dot(t.a, y), t.degree);
    for (const auto& [i, v] : t.b) dydt[i] += scale * v;
  }
}

void PolynomialSystem::jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const {
  jac = linear;
  double power = 1.0;
  for (const auto& A_l : linear_parameter) {
    power *= parameter_offset;
    jac += power * A_l;
  }
  for (const auto& t : terms) {
    const double scale = t.coefficient * std::pow(parameter_offset, t.parameter_power) * t.degree *
                         std::pow(sparse_dot(t.a, y), t.degree - 1);
    for (const auto& [i, bv] : t.b)
      for (const auto& [j, av] : t.a) jac(i, j) += scale * bv * av;
  }
}

Eigen::VectorXcd PolynomialSystem::multilinear(int degree, const std::vector<Eigen::VectorXcd>& arguments) const {
  if (static_cast<int>(arguments.size()) != degree)
    throw std::invalid_argument("PolynomialSystem::multilinear: degree " + std::to_string(degree) + " needs " +
                                std::to_string(degree) + " arguments, got " + std::to_string(arguments.size()));
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(dimension());
  for (const auto& t : terms) {
    if (t.degree != degree || t.parameter_power != 0) continue;
    std::complex<double> prod = t.coefficient;
    for (const auto& u : arguments) prod *= sparse_dot(t.a, u);
    for (const auto& [i, v] : t.b) out[i] += prod * v;
  }
  return out;
}

int PolynomialSystem::max_degree() const {
  int d = 0;
  for (const auto& t : terms) d = std::max(d, t.degree);
  return d;
}

}  // namespace whirl
