#pragma once
/// \file system.hpp
/// The one abstraction every solver downstream of the model works on: an
/// autonomous first-order system y' = f(y) (docs/method.md section 1, state-space form).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

namespace whirl {

/// g(y) = c + P phi(G y), phi acting entry by entry (phi_i reads s_i alone): the form of
/// point forces, each a law on its own argument (a contact pair's force on its gap).
/// Its Jacobian P diag(phi'(G y)) G has rank at most r, whatever states G reads.
struct PointForces {
  Eigen::MatrixXd inputs;   ///< G, r x n: the arguments s = G y
  Eigen::MatrixXd outputs;  ///< P, n x r: where each force acts
  /// phi_i'(s_i) for the r arguments s (both vectors of size r).
  std::function<void(const Eigen::Ref<const Eigen::VectorXd>& s, Eigen::Ref<Eigen::VectorXd> slopes)> slopes;
};

/// f(y) = A y + g(y), where g depends only on a few states (the inputs of the
/// non-linear forces, e.g. the contact DOFs' displacements).
struct LinearSplit {
  Eigen::MatrixXd linear;                    ///< A = df/dy minus the Jacobian of g (constant), n x n
  std::vector<Eigen::Index> nonlinear_inputs;  ///< the states g depends on, increasing
  /// g as point forces, when the system knows it (the harmonic balance then condenses onto
  /// the r arguments instead of the inputs when r is the smaller).
  std::optional<PointForces> point_forces = std::nullopt;
};

/// An autonomous first-order system y' = f(y), y in R^n.
///
/// Integrators, harmonic balance and Floquet analysis take a `const
/// FirstOrderSystem&`; the brake model, the reduced centre-manifold system and
/// the Pade form all implement it. Implementations must not allocate in `rhs`
/// and must be safe to call concurrently from several threads on one object.
class FirstOrderSystem {
 public:
  virtual ~FirstOrderSystem() = default;

  /// Number of state variables n.
  [[nodiscard]] virtual Eigen::Index dimension() const = 0;

  /// dydt = f(y). Both vectors have size dimension().
  virtual void rhs(const Eigen::Ref<const Eigen::VectorXd>& y,
                   Eigen::Ref<Eigen::VectorXd> dydt) const = 0;

  /// jac = df/dy at y, an n x n matrix (analytic where the system knows it).
  virtual void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y,
                        Eigen::Ref<Eigen::MatrixXd> jac) const = 0;

  /// The split f = A y + g(y) when the system knows it (solvers may exploit it:
  /// the harmonic balance condenses its Newton systems onto the non-linear
  /// inputs); std::nullopt (the default) when f is to be treated as dense.
  [[nodiscard]] virtual std::optional<LinearSplit> linear_split() const { return std::nullopt; }
};

}  // namespace whirl
