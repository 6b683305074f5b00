// The polynomial form about the equilibrium branch with the parameter as an
// unfolding variable (docs/method.md section 6; paper eq. 46).

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "whirl/eigen.hpp"
#include "whirl/model.hpp"
#include "whirl/polynomial_system.hpp"

namespace whirl {

PolynomialSystem expand_about_branch(const Model& model, const std::string& parameter, double p0, int order) {
  if (order < 0) throw std::invalid_argument("expand_about_branch: order must be >= 0, got " + std::to_string(order));
  Model m = model;
  m.set(parameter, p0);
  const OperatingPoint centre = linearise(m);
  PolynomialSystem base = centre.system.expand(centre.equilibrium.q);
  const int L = order - 1;  // highest power of p_hat kept (with a degree >= 1 factor of y)
  if (L < 1) return base;

  // Exact expansions on the stencil p0 + k h, k = -L..L; the p-Taylor coefficients of
  // every matrix and vector entry follow from interpolation by a polynomial of degree 2L.
  const double h = 1e-2 * std::max(std::abs(p0), 1e-3);
  const int np = 2 * L + 1;
  std::vector<PolynomialSystem> stencil;
  std::optional<Eigen::VectorXd> guess = centre.equilibrium.q;
  for (int k = -L; k <= L; ++k) {
    if (k == 0) {
      stencil.push_back(base);
      continue;
    }
    m.set(parameter, p0 + k * h);
    const OperatingPoint op = linearise(m, guess);
    stencil.push_back(op.system.expand(op.equilibrium.q));
    if (stencil.back().terms.size() != base.terms.size())
      throw std::invalid_argument("expand_about_branch: the structure of the non-linear terms changes with '" +
                                  parameter + "'");
  }
  // Interpolation weights: coefficient_l = sum_k W(l, k) value_k, from the Vandermonde system in (k h)^j.
  Eigen::MatrixXd V(np, np);
  for (int r = 0; r < np; ++r)
    for (int j = 0; j < np; ++j) V(r, j) = std::pow((r - L) * h, j);
  const Eigen::MatrixXd W = V.inverse();  // row j: weights of the j-th Taylor coefficient

  PolynomialSystem out = base;
  for (int l = 1; l <= L; ++l) {
    Eigen::MatrixXd A_l = Eigen::MatrixXd::Zero(base.linear.rows(), base.linear.cols());
    for (int r = 0; r < np; ++r) A_l += W(l, r) * stencil[static_cast<std::size_t>(r)].linear;
    out.linear_parameter.push_back(A_l);
  }
  for (std::size_t t = 0; t < base.terms.size(); ++t) {
    const PolynomialTerm& bt = base.terms[t];
    for (int r = 0; r < np; ++r) {
      const auto& st = stencil[static_cast<std::size_t>(r)].terms[t];
      bool same = st.a.size() == bt.a.size() && st.b.size() == bt.b.size();
      for (std::size_t i = 0; same && i < st.a.size(); ++i)
        same = st.a[i].first == bt.a[i].first && std::abs(st.a[i].second - bt.a[i].second) <= 1e-12 * (std::abs(bt.a[i].second) + 1e-300);
      if (!same)
        throw std::invalid_argument("expand_about_branch: '" + parameter +
                                    "' changes the contact geometry (the gap functionals); unfold in a load or "
                                    "material parameter, or use the simplified form");
    }
    for (int l = 1; bt.degree + l <= order; ++l) {
      PolynomialTerm nt = bt;
      nt.parameter_power = l;
      nt.coefficient = 1.0;
      for (std::size_t i = 0; i < nt.b.size(); ++i) {
        double v = 0.0;
        for (int r = 0; r < np; ++r) {
          const auto& st = stencil[static_cast<std::size_t>(r)].terms[t];
          v += W(l, r) * st.coefficient * st.b[i].second;
        }
        nt.b[i].second = v;
      }
      out.terms.push_back(std::move(nt));
    }
  }
  return out;
}

}  // namespace whirl
