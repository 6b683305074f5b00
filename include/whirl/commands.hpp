#pragma once
/// \file commands.hpp
/// The commands of `whirl` and of the Python module on the linear path a model takes
/// (docs/fe-models.md "Sparse path"): the dense one (Eigen) or the sparse one (UMFPACK LU +
/// Spectra, IDA + KLU), and for the non-linear commands an FE model's reduction. Both
/// front ends call these functions, so that a choice made on one path is made once; each
/// returns the library's result together with what the path adds, and to_json (json.hpp)
/// gives the object `whirl COMMAND --json` prints.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "whirl/continuation.hpp"
#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/map.hpp"
#include "whirl/modal_reduction.hpp"
#include "whirl/model.hpp"
#include "whirl/simulate.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/sparse_system.hpp"
#include "whirl/study.hpp"

namespace whirl {

/// The path a command ran on: the JSON's "dofs" (of the model given) and "linear_solver".
struct PathTaken {
  Eigen::Index dofs = 0;
  bool sparse = false;
  [[nodiscard]] const char* linear_solver() const { return sparse ? "sparse" : "dense"; }
};

/// The choice of the linear solver (--linear-solver, --band-max-hz, --band-shifts).
struct LinearPath {
  std::string solver = "auto";  ///< "auto", "dense" or "sparse"
  BandOptions band;             ///< the sparse eigen-solver's band (its `stage` tells the long stages)
  bool band_given = false;      ///< the band was chosen: a reduction's Hopf search keeps to it (else every mode)
  /// Throws std::invalid_argument naming the choices when `solver` is none of them.
  void validate() const;
  /// auto: sparse for a model with [matrices], dense for a lumped one.
  [[nodiscard]] bool sparse(const Model& model) const;
  /// The path `model` takes, as the JSON reports it.
  [[nodiscard]] PathTaken taken(const Model& model) const;
  /// "linear solver: sparse (1086 DOFs, UMFPACK LU + Spectra shift-invert Arnoldi, band 0-10000 Hz)".
  [[nodiscard]] std::string describe(const Model& model) const;
};

/// `whirl equilibrium`: on the sparse path the SparseSystem, on the dense one the MechanicalSystem.
struct EquilibriumOnPath : EquilibriumResult {
  std::optional<MechanicalSystem> dense;
  std::optional<SparseSystem> sparse;
  PathTaken path;
};
[[nodiscard]] EquilibriumOnPath run_equilibrium(const Model& model, const LinearPath& path);

/// `whirl eigen`: every mode (dense, with its operating point) or the band's (sparse).
struct EigenOnPath : StabilityResult {
  std::optional<OperatingPoint> dense;
  std::optional<SparseSystem> sparse;
  PathTaken path;
};
[[nodiscard]] EigenOnPath run_eigen(const Model& model, const LinearPath& path);

/// A result that the path only annotates (sweep, map, simulate).
template <class R>
struct OnPath : R {
  PathTaken path;
};
[[nodiscard]] OnPath<SweepResult> run_sweep(const Model& model, const SweepOptions& options, const LinearPath& path);
/// Throws std::invalid_argument for options.nonlinear on the sparse path.
[[nodiscard]] OnPath<NonlinearMap> run_map(const Model& model, const MapOptions& options, const LinearPath& path,
                                           const std::function<void(double, double)>& fold_progress = {});
/// The sparse path integrates with IDA BDF + KLU whatever options.integration.method says and
/// records `record_dofs` (empty: the contact pairs' DOFs and the least stable mode's largest).
[[nodiscard]] OnPath<SimulationResult> run_simulate(const Model& model, SimulationOptions options,
                                                    const LinearPath& path,
                                                    const std::vector<std::string>& record_dofs = {});

/// `whirl hopf`: of the full model on its path, or (with `reduction`, the CLI's --modes) of
/// the model's reduction (dense; within the band when path.band_given).
struct HopfOnPath : HopfResult {
  std::optional<Reduction> reduction;
  PathTaken path;
};
[[nodiscard]] HopfOnPath run_hopf(const Model& model, HopfOptions options, const LinearPath& path,
                                  const std::optional<ReductionOptions>& reduction = std::nullopt);

/// `whirl limit-cycle`: on the sparse path (an FE model's default) the cycle is that of the
/// model's reduction, from the reduction's Hopf point, with the half peak-to-peak of every
/// full DOF; on the dense path that of the whole model.
struct CycleOnPath : LimitCycleResult {
  std::optional<Reduction> reduction;
  Eigen::VectorXd full_half_peak_to_peak;  ///< of the full DOFs (reduction only, when converged)
  std::optional<PathTaken> path;           ///< set for a model with [matrices]
};
[[nodiscard]] CycleOnPath run_limit_cycle(const Model& model, LimitCycleOptions options, const LinearPath& path,
                                          const ReductionOptions& reduction = {});

/// `whirl branch`: on the sparse path the branch of the model's reduction, its amplitudes in
/// the full DOFs; on the dense path the whole model's.
struct BranchOnPath : BranchResult {
  std::optional<Reduction> reduction;
  std::vector<std::string> amplitude_dofs;  ///< the DOFs of `amplitudes`: the full model's
  std::vector<Eigen::VectorXd> amplitudes;  ///< per point: half peak-to-peak in amplitude_dofs
  std::optional<PathTaken> path;            ///< set for a model with [matrices]
};
[[nodiscard]] BranchOnPath run_branch(const Model& model, const ContinuationOptions& options, const LinearPath& path,
                                      const ReductionOptions& reduction = {});

/// `whirl study`: on the sparse path each value's reduction (`reduction`) and its cycles, with
/// the full model's own Hopf point in `path.band` (options.fe is set from the arguments).
[[nodiscard]] OnPath<StudyResult> run_study(const Model& model, StudyOptions options, const LinearPath& path,
                                            const ReductionOptions& reduction = {});

/// The indices of the DOFs `names` in `all` (every DOF when `names` is empty); throws
/// std::invalid_argument naming an unknown one and listing `all`.
[[nodiscard]] std::vector<Eigen::Index> dof_selection(const std::vector<std::string>& names,
                                                      const std::vector<std::string>& all);

}  // namespace whirl
