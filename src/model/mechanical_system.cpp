// Forces, tangents, the state-space form and the exact polynomial expansion of a
// MechanicalSystem (docs/model.md "Equations"; docs/method.md sections 2, 3, 5).

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "whirl/model.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {
namespace {

/// Horner evaluation of N(g) = sum_{k>=1} law[k-1] g^k.
double law_value(const std::vector<double>& law, double g) {
  double s = 0.0;
  for (auto it = law.rbegin(); it != law.rend(); ++it) s = (s + *it) * g;
  return s;
}

double law_slope(const std::vector<double>& law, double g) {
  double s = 0.0;
  for (std::size_t k = law.size(); k >= 1; --k) s = s * g + static_cast<double>(k) * law[k - 1];
  return s;
}

/// Adds f_nl(q) into out (out += f_nl).
void add_nonlinear_force(const std::vector<PolynomialElement>& elements, const Eigen::Ref<const Eigen::VectorXd>& q,
                         Eigen::Ref<Eigen::VectorXd> out) {
  for (const auto& el : elements)
    for (const auto& p : el.points) {
      const double f = p.weight * el.force(sparse_dot(p.a, q));
      for (const auto& [i, v] : p.b) out[i] += f * v;
    }
}

/// Calls add(i, j, v) for every term v of row_scale_i * d f_nl,i / dq_j (row_scale: 1 when
/// null); the dense and sparse Jacobians are both built from it.
template <typename Add>
void nonlinear_jacobian_terms(const std::vector<PolynomialElement>& elements, const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::VectorXd* row_scale, Add&& add) {
  // Column by column (j outer): the dense Jacobian is column-major.
  for (const auto& el : elements)
    for (const auto& p : el.points) {
      const double k = p.weight * el.force_slope(sparse_dot(p.a, q));
      for (const auto& [j, av] : p.a)
        for (const auto& [i, bv] : p.b) add(i, j, k * bv * (row_scale ? (*row_scale)[i] : 1.0) * av);
    }
}

/// Adds d f_nl/dq (rows scaled by row_scale) into the block out.
template <typename Block>
void add_nonlinear_jacobian(const std::vector<PolynomialElement>& elements, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::VectorXd* row_scale, Block&& out) {
  nonlinear_jacobian_terms(elements, q, row_scale, [&](Eigen::Index i, Eigen::Index j, double v) { out(i, j) += v; });
}

/// The laws' slopes N_p'(g_p) at the points' gaps g (the weights are in points.directions).
void slopes_at(const std::vector<PolynomialElement>& elements, const DensePoints& points,
               const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::Ref<Eigen::VectorXd> slopes) {
  for (Eigen::Index p = 0; p < g.size(); ++p)
    slopes[p] = elements[points.element[static_cast<std::size_t>(p)]].force_slope(g[p]);
}

/// The same at q, from the points' dense arguments.
Eigen::VectorXd point_slopes(const std::vector<PolynomialElement>& elements, const DensePoints& points,
                             const Eigen::VectorXd& q) {
  const Eigen::VectorXd g = points.arguments.transpose() * q;
  Eigen::VectorXd k(g.size());
  slopes_at(elements, points, g, k);
  return k;
}

std::vector<std::string> names_of(const std::vector<Dof>& dofs) {
  std::vector<std::string> out;
  for (const auto& d : dofs) out.push_back(d.name);
  return out;
}

}  // namespace

double PolynomialElement::force(double g) const { return unilateral && g < 0.0 ? 0.0 : law_value(law, g); }

double PolynomialElement::force_slope(double g) const { return unilateral && g < 0.0 ? 0.0 : law_slope(law, g); }

const PolynomialElement* MechanicalSystem::unilateral_element() const {
  for (const auto& el : elements)
    if (el.unilateral) return &el;
  return nullptr;
}

double PolynomialElement::law_derivative(double g, int order) const {
  // d^order/dg^order of sum law[k-1] g^k.
  double s = 0.0;
  for (int k = degree(); k >= 1; --k) {
    if (k < order) break;
    double falling = 1.0;
    for (int t = 0; t < order; ++t) falling *= k - t;
    s += law[static_cast<std::size_t>(k - 1)] * falling * std::pow(g, k - order);
  }
  return s;
}

Eigen::Index MechanicalSystem::dof_index(const std::string& name) const {
  for (std::size_t i = 0; i < dofs->size(); ++i)
    if ((*dofs)[i].name == name) return static_cast<Eigen::Index>(i);
  std::string list;
  for (const auto& d : *dofs) list += (list.empty() ? "" : ", ") + d.name;
  throw std::invalid_argument("unknown DOF '" + name + "' (DOFs: " + list + ")");
}

std::vector<std::string> MechanicalSystem::dof_names() const { return names_of(*dofs); }

Eigen::VectorXd MechanicalSystem::nonlinear_force(const Eigen::VectorXd& q) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(size());
  add_nonlinear_force(elements, q, f);
  return f;
}

bool DensePoints::fills(const std::vector<PolynomialElement>& elements, Eigen::Index n) {
  Eigen::Index r = 0, filled = 0;
  for (const auto& el : elements)
    for (const auto& p : el.points) {
      ++r;
      filled += static_cast<Eigen::Index>(p.a.size() + p.b.size());
    }
  return r > 0 && 4 * filled >= 2 * r * n;
}

DensePoints::DensePoints(const std::vector<PolynomialElement>& elements, Eigen::Index n) : dense(fills(elements, n)) {
  Eigen::Index r = 0;
  for (const auto& el : elements) r += static_cast<Eigen::Index>(el.points.size());
  arguments = Eigen::MatrixXd::Zero(n, r);
  directions = Eigen::MatrixXd::Zero(n, r);
  Eigen::Index k = 0;
  for (std::size_t e = 0; e < elements.size(); ++e)
    for (const auto& p : elements[e].points) {
      for (const auto& [j, v] : p.a) arguments(j, k) += v;
      for (const auto& [i, v] : p.b) directions(i, k) += p.weight * v;
      element.push_back(e);
      ++k;
    }
}

Eigen::MatrixXd MechanicalSystem::nonlinear_jacobian(const Eigen::VectorXd& q) const {
  if (DensePoints::fills(elements, size())) {
    const DensePoints points(elements, size());
    return points.directions * point_slopes(elements, points, q).asDiagonal() * points.arguments.transpose();
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(size(), size());
  add_nonlinear_jacobian(elements, q, nullptr, J);
  return J;
}

Eigen::VectorXd MechanicalSystem::static_residual(const Eigen::VectorXd& q) const {
  return stiffness * q - load - nonlinear_force(q);
}

Eigen::MatrixXd MechanicalSystem::tangent_stiffness(const Eigen::VectorXd& q) const {
  return stiffness - nonlinear_jacobian(q);
}

Eigen::MatrixXd MechanicalSystem::state_matrix(const Eigen::VectorXd& q) const {
  const Eigen::Index n = size();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  const Eigen::VectorXd inv_m = mass.cwiseInverse();
  A.bottomLeftCorner(n, n) = -(inv_m.asDiagonal() * tangent_stiffness(q));
  A.bottomRightCorner(n, n) = -(inv_m.asDiagonal() * damping);
  return A;
}

PolynomialSystem MechanicalSystem::expand(const Eigen::VectorXd& q0) const {
  PolynomialSystem ps;
  ps.linear = state_matrix(q0);
  const Eigen::Index n = size();
  for (const auto& el : elements)
    for (const auto& p : el.points) {
      const double g0 = sparse_dot(p.a, q0);
      if (el.unilateral && !(g0 > 0.0))
        throw std::invalid_argument("the polynomial expansion needs the unilateral contact '" + el.name +
                                    "' closed at the expansion point (it is open where the gap is " +
                                    std::to_string(g0) + " m)");
      double factorial = 1.0;
      for (int d = 2; d <= el.degree(); ++d) {
        factorial *= d;
        const double c = p.weight * el.law_derivative(g0, d) / factorial;
        PolynomialTerm t;
        t.degree = d;
        t.coefficient = c;
        t.a = p.a;  // displacement part of y
        for (const auto& [i, v] : p.b) t.b.emplace_back(n + i, v / mass[i]);  // velocity rows: M^-1 q_d
        ps.terms.push_back(std::move(t));
      }
    }
  return ps;
}

bool MechanicalSystem::has_contact() const {
  for (const auto& el : elements)
    if (el.is_contact) return true;
  return false;
}

double min_contact_stress(const std::vector<PolynomialElement>& elements, const Eigen::VectorXd& q) {
  // The gap u - r (sin(theta) a + cos(theta) b) takes every value of [u - R rho, u + R rho]
  // over the annulus (R the outer radius, rho = |(a, b)|), so the smallest stress is
  // the law's minimum on that interval: at an end or at a stationary point inside. A
  // meshed interface has one gap per pair: the smallest pair's stress.
  double m = std::numeric_limits<double>::infinity();
  for (const auto& el : elements) {
    if (!el.is_contact) continue;
    if (el.x_stator < 0) {
      for (const auto& p : el.points) m = std::min(m, law_value(el.law, sparse_dot(p.a, q)));
      continue;
    }
    const double u = q[el.x_stator] - q[el.x_rotor];
    const double spread = el.outer_radius * std::hypot(q[el.theta_stator] - q[el.theta_rotor], q[el.psi_stator] - q[el.psi_rotor]);
    m = std::min({m, law_value(el.law, u - spread), law_value(el.law, u + spread)});
    for (const double g : el.stationary_gaps)
      if (std::abs(g - u) <= spread) m = std::min(m, law_value(el.law, g));
  }
  return m;
}

double mean_contact_stress(const std::vector<PolynomialElement>& elements, const Eigen::VectorXd& q) {
  // The contact quadrature integrates N exactly over the annulus (its weights hold r dr
  // dtheta); a pair's weight is its area.
  double sum = 0.0, area = 0.0;
  for (const auto& el : elements) {
    if (!el.is_contact) continue;
    for (const auto& p : el.points) {
      sum += p.weight * el.force(sparse_dot(p.a, q));
      area += p.weight;
    }
  }
  return area > 0.0 ? sum / area : 0.0;
}

double MechanicalSystem::min_contact_stress(const Eigen::VectorXd& q) const { return whirl::min_contact_stress(elements, q); }

double MechanicalSystem::mean_contact_stress(const Eigen::VectorXd& q) const { return whirl::mean_contact_stress(elements, q); }

// ---------------------------------------------------------------- state space

StateSpaceSystem::StateSpaceSystem(MechanicalSystem system)
    : system_(std::move(system)),
      inverse_mass_(system_.mass.cwiseInverse()),
      points_(system_.elements, system_.size()) {}

void StateSpaceSystem::rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const {
  const Eigen::Index n = system_.size();
  const auto q = y.head(n);
  const auto v = y.tail(n);
  dydt.head(n) = v;
  auto acc = dydt.tail(n);
  acc = system_.load;
  acc.noalias() -= system_.stiffness * q;
  acc.noalias() -= system_.damping * v;
  if (points_.dense) {
    for (Eigen::Index p = 0; p < points_.arguments.cols(); ++p) {
      const double g = points_.arguments.col(p).dot(q);
      acc += system_.elements[points_.element[static_cast<std::size_t>(p)]].force(g) * points_.directions.col(p);
    }
  } else {
    add_nonlinear_force(system_.elements, q, acc);
  }
  acc.array() *= inverse_mass_.array();
}

void StateSpaceSystem::jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const {
  const Eigen::Index n = system_.size();
  jac.setZero();
  jac.topRightCorner(n, n).setIdentity();
  jac.bottomLeftCorner(n, n) = -(inverse_mass_.asDiagonal() * system_.stiffness);
  jac.bottomRightCorner(n, n) = -(inverse_mass_.asDiagonal() * system_.damping);
  auto block = jac.bottomLeftCorner(n, n);
  if (points_.dense)
    block.noalias() += inverse_mass_.asDiagonal() * points_.directions *
                       point_slopes(system_.elements, points_, y.head(n)).asDiagonal() * points_.arguments.transpose();
  else
    add_nonlinear_jacobian(system_.elements, y.head(n), &inverse_mass_, block);
}

std::optional<LinearSplit> StateSpaceSystem::linear_split() const {
  const Eigen::Index n = system_.size();
  LinearSplit split;
  split.linear = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  split.linear.topRightCorner(n, n).setIdentity();
  split.linear.bottomLeftCorner(n, n) = -(inverse_mass_.asDiagonal() * system_.stiffness);
  split.linear.bottomRightCorner(n, n) = -(inverse_mass_.asDiagonal() * system_.damping);
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (const auto& el : system_.elements)
    for (const auto& p : el.points)
      for (const auto& [j, av] : p.a) used[static_cast<std::size_t>(j)] = true;
  for (Eigen::Index j = 0; j < n; ++j)
    if (used[static_cast<std::size_t>(j)]) split.nonlinear_inputs.push_back(j);
  split.point_forces = point_forces();
  return split;
}

PointForces StateSpaceSystem::point_forces() const {
  // Point p of an element: the argument a_p . q, the force w_p N(a_p . q) b_p, on the
  // velocity rows through M^-1.
  const Eigen::Index n = system_.size(), r = points_.arguments.cols();
  PointForces pf;
  pf.inputs = Eigen::MatrixXd::Zero(r, 2 * n);
  pf.outputs = Eigen::MatrixXd::Zero(2 * n, r);
  pf.inputs.leftCols(n) = points_.arguments.transpose();
  pf.outputs.bottomRows(n) = inverse_mass_.asDiagonal() * points_.directions;
  pf.slopes = [this](const Eigen::Ref<const Eigen::VectorXd>& s, Eigen::Ref<Eigen::VectorXd> slopes) {
    slopes_at(system_.elements, points_, s, slopes);
  };
  return pf;
}

// ---------------------------------------------------------------- SparseSystem

std::vector<std::string> SparseSystem::dof_names() const { return names_of(*dofs); }

Eigen::VectorXd SparseSystem::nonlinear_force(const Eigen::VectorXd& q) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(size());
  add_nonlinear_force(elements, q, f);
  return f;
}

Eigen::MatrixXd sparse_times(const RowMajorSparse& A, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  constexpr Eigen::Index kBlock = 32;
  if (A.cols() != X.rows())
    throw std::invalid_argument("sparse_times: A is " + std::to_string(A.rows()) + " x " + std::to_string(A.cols()) +
                                ", X has " + std::to_string(X.rows()) + " rows");
  Eigen::MatrixXd out(A.rows(), X.cols());
  RowMajor block, product;
  for (Eigen::Index first = 0; first < X.cols(); first += kBlock) {
    const Eigen::Index width = std::min(kBlock, X.cols() - first);
    block = X.middleCols(first, width);
    product.noalias() = A * block;
    out.middleCols(first, width) = product;
  }
  return out;
}

SparseMatrix SparseSystem::nonlinear_jacobian(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Triplet<double>> t;
  nonlinear_jacobian_terms(elements, q, nullptr, [&](Eigen::Index i, Eigen::Index j, double v) { t.emplace_back(i, j, v); });
  SparseMatrix J(size(), size());
  J.setFromTriplets(t.begin(), t.end());
  return J;
}

Eigen::VectorXd SparseSystem::static_residual(const Eigen::VectorXd& q) const {
  return stiffness * q - load - nonlinear_force(q);
}

SparseMatrix SparseSystem::tangent_stiffness(const Eigen::VectorXd& q) const {
  SparseMatrix K = stiffness - nonlinear_jacobian(q);
  K.makeCompressed();
  return K;
}

bool SparseSystem::has_contact() const {
  return std::any_of(elements.begin(), elements.end(), [](const PolynomialElement& e) { return e.is_contact; });
}

double SparseSystem::min_contact_stress(const Eigen::VectorXd& q) const { return whirl::min_contact_stress(elements, q); }

double SparseSystem::mean_contact_stress(const Eigen::VectorXd& q) const { return whirl::mean_contact_stress(elements, q); }

SparseSystem SparseSystem::from_dense(const MechanicalSystem& system) {
  SparseSystem s;
  s.dofs = system.dofs;
  s.mass = Eigen::MatrixXd(system.mass.asDiagonal()).sparseView(0.0, 0.0);
  s.damping = system.damping.sparseView(0.0, 0.0);
  s.stiffness = system.stiffness.sparseView(0.0, 0.0);
  s.load = system.load;
  s.elements = system.elements;
  return s;
}

}  // namespace whirl
