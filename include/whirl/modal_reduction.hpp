#pragma once
/// \file modal_reduction.hpp
/// Reduction of a finite-element model for the non-linear analysis (issue 10,
/// docs/fe-models.md "Reduction"): q = T z with T the lowest normal modes of the
/// symmetric part of the tangent stiffness at the static equilibrium, the equilibrium
/// shape itself, and optionally the static residual modes of the contact pairs
/// (K_s^-1 applied to each pair's normal and sliding force vectors), mass-orthonormalised.
/// The reduced model (`Model::project`) has an identity mass matrix: the dense machinery
/// (Hopf, centre manifold, Pade, harmonic balance, branch, Floquet) runs on it unchanged.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "whirl/equilibrium.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"

namespace whirl {

struct ReductionOptions {
  int modes = 20;             ///< normal modes kept (the lowest)
  bool static_modes = false;  ///< add the contact pairs' static residual modes
  /// Optional: told each step of the reduction in one line, as BandOptions::stage (a
  /// reduction of 10^4 DOFs takes seconds; the Python module checks for Ctrl-C here).
  std::function<void(const std::string&)> stage;
  /// Optional: the static equilibrium's LU is kept there (EquilibriumOptions::tangent), and
  /// a later equilibrium of the same model at nearby parameters starts with chord steps on it.
  std::shared_ptr<SparseTangentLU> tangent;
  void validate() const;
};

struct Reduction {
  Model model;                            ///< the reduced model (coordinates z1..zr)
  Eigen::MatrixXd basis;                  ///< T (n x r), T^T M T = I
  std::vector<std::string> full_dofs;     ///< the full model's DOF names (rows of T)
  Eigen::VectorXd equilibrium;            ///< the full model's q0 at the reduction's parameters
  std::vector<double> mode_frequencies_hz;  ///< of the kept normal modes
  int modes = 0, static_modes = 0;
  [[nodiscard]] Eigen::Index size() const { return basis.cols(); }
};

/// Reduce `model` (an FE model: [matrices] and [[contact_pairs]] only) at its current
/// parameters. Throws std::invalid_argument for other models, std::runtime_error when the
/// equilibrium or the modes are not found.
[[nodiscard]] Reduction reduce(const Model& model, const ReductionOptions& options = {});

/// A reduced displacement history (samples x r) in the full DOFs (samples x n): Z T^T.
[[nodiscard]] Eigen::MatrixXd to_full(const Reduction& reduction, const Eigen::MatrixXd& reduced);

/// Half peak-to-peak amplitude (m) of every full DOF over a reduced history (samples x r).
[[nodiscard]] Eigen::VectorXd full_half_peak_to_peak(const Reduction& reduction, const Eigen::MatrixXd& reduced);

/// An FE model's reduction and the reduction's own Hopf point.
struct ReducedHopf {
  Reduction reduction;
  HopfResult hopf;
};
/// reduce(model, reduction), then find_hopf on the reduced model with `hopf`: within
/// hopf.max_hz when set, else over all of the reduction's modes. Throws as reduce().
[[nodiscard]] ReducedHopf reduce_with_hopf(const Model& model, const ReductionOptions& reduction,
                                           const HopfOptions& hopf);

}  // namespace whirl
