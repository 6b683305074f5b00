#pragma once
/// \file json.hpp
/// JSON form of every result: the object `whirl COMMAND --json` prints, one
/// function per result type, shared by the command line and the language bindings
/// (a binding's `to_dict()` is exactly the CLI's object). Keys keep the order in
/// which they are written (status first); units are in the key names (`_hz`,
/// `_rad_s`, `_pa`, `_s`) or SI; a value by DOF is an object {dof name: value}.
///
/// Every object `to_json(result, model)` returns ends with the provenance
/// `"whirl": provenance(model)`, so that the result can be reproduced:
///
///     "whirl": {"version": "0.1.0", "model": "brake-sinou2004",
///               "model_hash": "fnv1a64:9c1d...", "overrides": {"P": 1500000.0}}

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "whirl/commands.hpp"
#include "whirl/continuation.hpp"
#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/hopf.hpp"
#include "whirl/hopf_curve.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/map.hpp"
#include "whirl/model.hpp"
#include "whirl/report.hpp"
#include "whirl/simulate.hpp"
#include "whirl/study.hpp"

namespace whirl {

/// A JSON object that keeps its keys in insertion order.
using Json = nlohmann::ordered_json;

/// {"version": whirl version, "model": name, "model_hash": "fnv1a64:" + 16 hex digits
/// of Model::source_hash() (FNV-1a 64 of the model file's bytes), "overrides":
/// {parameter: value} for every Model::overrides() entry (the --set values, SI)}.
[[nodiscard]] Json provenance(const Model& model);
/// `hash` as "fnv1a64:" followed by 16 lower-case hex digits.
[[nodiscard]] std::string hash_text(std::uint64_t hash);
/// {names[i]: values[i]} for a vector over the DOFs (the first min(size) entries).
[[nodiscard]] Json by_dof(const std::vector<std::string>& names, const Eigen::VectorXd& values);
/// A displacement vector: by_dof up to kFullVectorDofs DOFs; above, {"largest": by_dof of the
/// 20 largest |values|, "max_abs": their maximum} (an FE model's 10^5 entries are not printed).
inline constexpr std::size_t kFullVectorDofs = 1000;
[[nodiscard]] Json dof_vector(const std::vector<std::string>& names, const Eigen::VectorXd& values);

/// `whirl equilibrium --json`: status, residual, Newton iterations, load steps, q0
/// by DOF (m, rad), the smallest contact stress (Pa; null without contact).
[[nodiscard]] Json to_json(const EquilibriumResult& r, const MechanicalSystem& system, const Model& model);
/// The same on the sparse path (docs/fe-models.md).
[[nodiscard]] Json to_json(const EquilibriumResult& r, const SparseSystem& system, const Model& model);
/// One complex mode: frequency (Hz), real part (1/s), imaginary part (rad/s),
/// damping ratio, unstable flag and the three dominant DOFs with their energy shares.
[[nodiscard]] Json to_json(const Mode& m);
/// `whirl eigen --json`: stability at the operating point, q0 by DOF, every mode.
[[nodiscard]] Json to_json(const StabilityResult& r, const OperatingPoint& op, const Model& model);
/// The same on the sparse path: the band's modes.
[[nodiscard]] Json to_json(const StabilityResult& r, const SparseSystem& system, const Model& model);
/// `whirl sweep --json`: the parameter values and, per tracked branch, its dominant
/// DOFs, real parts (1/s) and frequencies |Im| / 2 pi (Hz).
[[nodiscard]] Json to_json(const SweepResult& r, const Model& model);
/// `whirl hopf --json`: the search range and, when found, p0, omega0 (rad/s and Hz),
/// transversality d sigma/dp, direction, margin, the critical mode and q0.
[[nodiscard]] Json to_json(const HopfResult& h, const Model& model);
/// `whirl map --json`: the grid (x, y), max real part per point (rows over y, null
/// where a point failed), the Hopf boundary curves and the failed-point count.
[[nodiscard]] Json to_json(const StabilityMap& m, const Model& model);

/// `whirl hopf-curve --json`: `points` (each with the second parameter's value,
/// critical_value, frequency_hz, lyapunov_coefficient, criticality) and
/// `generalized_hopf` (each with both parameter values).
[[nodiscard]] Json to_json(const HopfCurveResult& r, const Model& model);

/// `whirl map --nonlinear`: the map's object with `fold_of_cycles` (the points, both
/// parameter values by name, frequency_hz, max_half_peak_to_peak), `generalized_hopf`,
/// `nonlinear_boundary` (status, message, start and the ends of the curve) and
/// `bistable` (the grid of bistable_cells, rows = y).
[[nodiscard]] Json to_json(const StabilityMap& m, const FoldOfCyclesResult& folds, const Model& model);
/// The map's object, with the fold of cycles when it was computed.
[[nodiscard]] Json to_json(const NonlinearMap& m, const Model& model);
/// `whirl simulate --json`: the settled cycle's frequency, amplitudes and offsets by
/// DOF, growth rates (1/s), integration counters and the contact diagnostics.
[[nodiscard]] Json to_json(const SimulationResult& r, const Model& model);
/// `whirl limit-cycle --json`: the cycle's frequency, amplitudes by DOF, harmonic
/// amplitudes, Lyapunov coefficient, criticality, timings and solver diagnostics.
[[nodiscard]] Json to_json(const LimitCycleResult& r, const Model& model);
/// `whirl branch --json`: every branch point (value, factor p/p0, frequency,
/// amplitudes, Floquet moduli), the bifurcations and the time-integration checks.
[[nodiscard]] Json to_json(const BranchResult& r, const Model& model);
/// `whirl study --json`: per value, the Hopf point and the cycles (each the
/// limit-cycle object without the provenance).
[[nodiscard]] Json to_json(const StudyResult& r, const Model& model);
/// `whirl report --json`: directory, figures, data files and every stage.
[[nodiscard]] Json to_json(const ReportResult& r, const Model& model);
/// One report stage: name, status, message, wall time (s).
[[nodiscard]] Json to_json(const ReportStage& s);

/// The commands on either linear path (whirl/commands.hpp), `model` the one they were given:
/// the result's object with "dofs" and "linear_solver" (docs/fe-models.md "Sparse path")
/// after the provenance, as `whirl COMMAND --json` prints it.
/// {"dofs": ..., "linear_solver": "sparse" or "dense"}.
[[nodiscard]] Json to_json(const PathTaken& path);
[[nodiscard]] Json to_json(const EquilibriumOnPath& r, const Model& model);
[[nodiscard]] Json to_json(const EigenOnPath& r, const Model& model);
[[nodiscard]] Json to_json(const OnPath<SweepResult>& r, const Model& model);
[[nodiscard]] Json to_json(const OnPath<NonlinearMap>& r, const Model& model);
[[nodiscard]] Json to_json(const OnPath<SimulationResult>& r, const Model& model);
/// With a reduction: the reduction's Hopf object, linear_solver "dense" and "reduction"
/// (modes, static_modes, coordinates).
[[nodiscard]] Json to_json(const HopfOnPath& r, const Model& model);
/// A cycle of a reduction: the reduction's cycle object, then "reduction" (modes,
/// static_modes, coordinates, mode_frequencies_hz), "physical" (half_peak_to_peak of the
/// full DOFs, null unless converged), "dofs" and "linear_solver"; a whole model's: the
/// limit-cycle object, then "dofs" and "linear_solver" for a model with [matrices].
[[nodiscard]] Json to_json(const CycleOnPath& r, const Model& model);
/// A branch of a reduction: the reduction's branch object, then "reduction", "physical"
/// (largest_half_peak_to_peak: per point the full DOF of largest amplitude), "dofs" and
/// "linear_solver"; a whole model's: the branch object, with the path as for a cycle.
[[nodiscard]] Json to_json(const BranchOnPath& r, const Model& model);
[[nodiscard]] Json to_json(const OnPath<StudyResult>& r, const Model& model);

/// The compact forms in the report's summary.json.
/// The Hopf point: status, message and, when found, p0, frequency, transversality,
/// direction, margin and the four dominant DOFs of the critical mode.
[[nodiscard]] Json summary_json(const HopfResult& h);
/// A limit cycle: status, message and, when converged, method, value, frequency,
/// amplitudes by DOF, criticality, contact diagnostics, warnings and total time (s).
[[nodiscard]] Json summary_json(const LimitCycleResult& r);

}  // namespace whirl
