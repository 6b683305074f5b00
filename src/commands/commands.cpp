// The commands on either linear path (whirl/commands.hpp), shared by the CLI and the Python module.

#include "whirl/commands.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "whirl/harmonic_balance.hpp"

namespace whirl {
namespace {

/// The Hopf search of an FE model's reduction: within the band when it was chosen, else
/// over every mode of the reduction.
HopfOptions in_band(HopfOptions options, const LinearPath& path) {
  if (path.band_given) options.max_hz = path.band.max_hz;
  return options;
}

/// Whether limit-cycle, branch and study reduce `model`: on the sparse path (an FE model's,
/// unless the dense path was chosen: then they run on the whole model, as for a lumped one).
/// A lumped model has no reduction: the sparse path is refused for it, saying why.
bool reduces(const Model& model, const LinearPath& path) {
  if (!path.sparse(model)) return false;
  if (!model.has_matrices())
    throw std::invalid_argument(
        "--linear-solver sparse: limit-cycle, branch and study run on the sparse path on a reduction of the model, "
        "which needs [matrices] (docs/fe-models.md); a lumped model's cycles are computed on the dense path");
  return true;
}

/// `reduction`, telling its steps where the path tells the sparse run's stages.
ReductionOptions staged(ReductionOptions reduction, const LinearPath& path) {
  if (!reduction.stage) reduction.stage = path.band.stage;
  return reduction;
}

std::optional<ReducedHopf> reduce_fe_model(const Model& model, const std::string& parameter, const LinearPath& path,
                                           const ReductionOptions& reduction) {
  if (!reduces(model, path)) return std::nullopt;
  HopfOptions ho;
  ho.parameter = parameter;
  return reduce_with_hopf(model, staged(reduction, path), in_band(ho, path));
}

}  // namespace

void LinearPath::validate() const {
  if (solver != "auto" && solver != "dense" && solver != "sparse")
    throw std::invalid_argument("linear solver '" + solver + "': expected one of auto, dense, sparse");
}

bool LinearPath::sparse(const Model& model) const {
  validate();
  return solver == "sparse" || (solver == "auto" && model.has_matrices());
}

PathTaken LinearPath::taken(const Model& model) const { return {model.dof_count(), sparse(model)}; }

std::string LinearPath::describe(const Model& model) const {
  std::ostringstream os;
  os << "linear solver: " << (sparse(model) ? "sparse" : "dense") << " (" << model.dof_count() << " DOFs";
  if (sparse(model)) os << ", UMFPACK LU + Spectra shift-invert Arnoldi, band 0-" << band.max_hz << " Hz";
  os << ")";
  return os.str();
}

EquilibriumOnPath run_equilibrium(const Model& model, const LinearPath& path) {
  EquilibriumOnPath out;
  out.path = path.taken(model);
  if (out.path.sparse) {
    out.sparse = model.assemble_sparse();
    static_cast<EquilibriumResult&>(out) = solve_equilibrium(*out.sparse);
  } else {
    out.dense = model.assemble();
    static_cast<EquilibriumResult&>(out) = solve_equilibrium(*out.dense);
  }
  return out;
}

EigenOnPath run_eigen(const Model& model, const LinearPath& path) {
  EigenOnPath out;
  out.path = path.taken(model);
  if (out.path.sparse) {
    out.sparse = model.assemble_sparse();
    static_cast<StabilityResult&>(out) = analyse_stability(*out.sparse, solve_equilibrium(*out.sparse), path.band);
  } else {
    out.dense = linearise(model);
    static_cast<StabilityResult&>(out) = analyse_stability(*out.dense);
  }
  return out;
}

OnPath<SweepResult> run_sweep(const Model& model, const SweepOptions& options, const LinearPath& path) {
  const PathTaken taken = path.taken(model);
  return {taken.sparse ? sweep(model, options, path.band) : sweep(model, options), taken};
}

OnPath<NonlinearMap> run_map(const Model& model, const MapOptions& options, const LinearPath& path,
                             const std::function<void(double, double)>& fold_progress) {
  const PathTaken taken = path.taken(model);
  if (taken.sparse && options.nonlinear)
    throw std::invalid_argument("--nonlinear needs the dense path: the fold of cycles is a harmonic balance of the "
                                "whole model (docs/fe-models.md)");
  if (taken.sparse) return {NonlinearMap{stability_map(model, options, path.band), {}}, taken};
  return {map_with_folds(model, options, fold_progress), taken};
}

OnPath<SimulationResult> run_simulate(const Model& model, SimulationOptions options, const LinearPath& path,
                                      const std::vector<std::string>& record_dofs) {
  const PathTaken taken = path.taken(model);
  if (!taken.sparse) return {simulate(model, options), taken};
  options.integration.method = IntegrationMethod::Implicit;
  if (!record_dofs.empty()) {
    std::vector<std::string> names;
    for (const auto& d : model.dofs()) names.push_back(d.name);
    options.record_dofs = dof_selection(record_dofs, names);
  }
  return {simulate_sparse(model, options, path.band), taken};
}

HopfOnPath run_hopf(const Model& model, HopfOptions options, const LinearPath& path,
                    const std::optional<ReductionOptions>& reduction) {
  HopfOnPath out;
  out.path = path.taken(model);
  if (reduction) {  // as limit-cycle's: the sparse path's reduction, its Hopf point on the dense path
    // (a lumped model gets reduce()'s own reason)
    if (model.has_matrices() && !path.sparse(model))
      throw std::invalid_argument("--modes reduces the model on the sparse path; with --linear-solver dense the Hopf "
                                  "point is the whole model's (docs/fe-models.md \"Reduction\")");
    ReducedHopf reduced = reduce_with_hopf(model, staged(*reduction, path), in_band(options, path));
    static_cast<HopfResult&>(out) = std::move(reduced.hopf);
    out.reduction = std::move(reduced.reduction);
  } else {
    static_cast<HopfResult&>(out) = out.path.sparse ? find_hopf(model, options, path.band) : find_hopf(model, options);
  }
  return out;
}

CycleOnPath run_limit_cycle(const Model& model, LimitCycleOptions options, const LinearPath& path,
                            const ReductionOptions& reduction) {
  CycleOnPath out;
  std::optional<ReducedHopf> reduced = reduce_fe_model(model, options.parameter, path, reduction);
  if (model.has_matrices()) out.path = path.taken(model);
  if (!reduced) {
    static_cast<LimitCycleResult&>(out) = compute_limit_cycle(model, options);
    return out;
  }
  options.hopf = reduced->hopf;
  static_cast<LimitCycleResult&>(out) = compute_limit_cycle(reduced->reduction.model, options);
  if (out.ok()) out.full_half_peak_to_peak = full_half_peak_to_peak(reduced->reduction, out.displacements);
  out.reduction = std::move(reduced->reduction);
  return out;
}

BranchOnPath run_branch(const Model& model, const ContinuationOptions& options, const LinearPath& path,
                        const ReductionOptions& reduction) {
  BranchOnPath out;
  std::optional<ReducedHopf> reduced = reduce_fe_model(model, options.parameter, path, reduction);
  static_cast<BranchResult&>(out) =
      reduced ? continue_limit_cycle(reduced->reduction.model, options, reduced->hopf) : continue_limit_cycle(model, options);
  out.amplitude_dofs = reduced ? reduced->reduction.full_dofs : out.dof_names;
  for (const auto& p : out.points) {
    // q = T z is linear, so T maps the Fourier coefficients (reduced coordinates first).
    out.amplitudes.push_back(reduced ? fourier_half_peak_to_peak(reduced->reduction.basis *
                                                                     p.coefficients.topRows(reduced->reduction.size()),
                                                                 reduced->reduction.basis.rows())
                                     : p.half_peak_to_peak);
  }
  if (model.has_matrices()) out.path = path.taken(model);
  if (reduced) out.reduction = std::move(reduced->reduction);
  return out;
}

OnPath<StudyResult> run_study(const Model& model, StudyOptions options, const LinearPath& path,
                              const ReductionOptions& reduction) {
  options.fe.enabled = reduces(model, path);
  options.fe.reduction = staged(reduction, path);
  options.fe.band = path.band;
  options.fe.reduced_hopf_in_band = path.band_given;
  return {run_study(model, options), path.taken(model)};
}

std::vector<Eigen::Index> dof_selection(const std::vector<std::string>& names, const std::vector<std::string>& all) {
  std::vector<Eigen::Index> out;
  if (names.empty()) {
    for (std::size_t i = 0; i < all.size(); ++i) out.push_back(static_cast<Eigen::Index>(i));
    return out;
  }
  for (const auto& n : names) {
    const auto it = std::find(all.begin(), all.end(), n);
    if (it == all.end()) {
      std::string list;
      for (const auto& a : all) list += (list.empty() ? "" : ", ") + a;
      throw std::invalid_argument("unknown DOF '" + n + "' (DOFs: " + list + ")");
    }
    out.push_back(it - all.begin());
  }
  return out;
}

}  // namespace whirl
