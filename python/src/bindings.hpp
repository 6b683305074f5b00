#pragma once
// The Python module whirl._whirl: what the binding files share.
//
// A result returned to Python is the library's result struct together with the
// model it was computed for (a `Run`), so that to_dict() can give the CLI's
// --json object, provenance included, from the library's own to_json(). Arrays
// that the struct does not hold contiguously (a sweep's eigenvalues, a branch's
// amplitudes) are gathered once into Eigen arrays of the Run; every array is then
// handed to numpy as a read-only view of the Run's memory (pybind11/eigen.h with
// reference_internal), never copied element by element into Python objects.

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

#include "whirl/commands.hpp"
#include "whirl/continuation.hpp"
#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/hopf.hpp"
#include "whirl/json.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/map.hpp"
#include "whirl/model.hpp"
#include "whirl/report.hpp"
#include "whirl/simulate.hpp"
#include "whirl/study.hpp"

namespace whirl::python {

namespace py = pybind11;

/// A library result with the model it was computed for (the model given to the command:
/// an FE model's, not its reduction's). The results of the commands on either linear path
/// are whirl/commands.hpp's, which carry the path taken.
template <class R>
struct Run : R {
  Run(R result, Model m) : R(std::move(result)), model(std::move(m)) {}
  Model model;
};

using EquilibriumRun = Run<EquilibriumOnPath>;

struct EigenRun : Run<EigenOnPath> {
  EigenRun(EigenOnPath r, Model m);
  Eigen::VectorXcd eigenvalues;  ///< of the modes, in their order
  Eigen::MatrixXcd mode_shapes;  ///< DOFs x modes: the displacement half of each state vector
};

struct SweepRun : Run<OnPath<SweepResult>> {
  SweepRun(OnPath<SweepResult> r, Model m);
  Eigen::MatrixXcd eigenvalue_table;  ///< values x branches
};

struct MapRun : Run<StabilityMap> {
  MapRun(OnPath<NonlinearMap> r, Model m);
  std::vector<Eigen::MatrixXd> boundary_arrays;  ///< per branch: points x (x, y, frequency_hz)
  std::optional<FoldOfCyclesResult> folds;       ///< when nonlinear=True
  Eigen::MatrixXd fold_array;                    ///< points x (x, y, frequency_hz) of the fold of cycles
  PathTaken path;
};

using SimulationRun = Run<OnPath<SimulationResult>>;

using HopfRun = Run<HopfOnPath>;

using HopfCurveRun = Run<HopfCurveResult>;

using LimitCycleRun = Run<CycleOnPath>;

struct BranchRun : Run<BranchOnPath> {
  BranchRun(BranchOnPath r, Model m);
  Eigen::VectorXd values, frequencies_hz;
  Eigen::Array<bool, Eigen::Dynamic, 1> stable_points;
  Eigen::MatrixXd amplitudes;  ///< points x amplitude_dofs: half peak-to-peak (an FE model's: of its full DOFs)
};

/// One value of a study, each result with the model it was computed on: the model at that
/// value, or for an FE model the reduction made there (and the full model for full_hopf).
struct StudyPointRun {
  double value = 0.0;
  HopfRun hopf;
  std::optional<LimitCycleRun> cycle, reduced;
  std::optional<HopfRun> full_hopf;  ///< an FE model's own Hopf point (sparse path)
  /// An FE model's: the reduction's size (0 when it failed), the cycles' half peak-to-peak
  /// amplitudes in the full DOFs (empty without a cycle).
  Eigen::Index reduction_coordinates = 0;
  Eigen::VectorXd full_cycle_half_peak_to_peak, full_reduced_half_peak_to_peak;
};

struct StudyRun : Run<OnPath<StudyResult>> {
  StudyRun(OnPath<StudyResult> r, Model m);
  std::vector<StudyPointRun> point_runs;
};

using ReportRun = Run<ReportResult>;

/// The --json object of a result (whirl/json.hpp).
[[nodiscard]] Json json_of(const MapRun& r);
template <class R>
[[nodiscard]] Json json_of(const Run<R>& r) {
  return to_json(static_cast<const R&>(r), r.model);
}

/// Raise the exception of a status other than Converged, as the CLI's exit codes:
/// InvalidInput -> ValueError (2), NotFound -> whirl.NotFoundError (3), every
/// other -> whirl.NotConvergedError (4). The exception's `result` is `result`.
void raise_for_status(Status status, const std::string& message, py::handle result);

/// Issue a whirl.AccuracyWarning (Python's warnings machinery: shown once per place
/// by default, an error under `-W error`).
void warn_accuracy(const std::string& message);

/// Translate a library exception as the CLI classifies it (whirl.cpp): ModelError
/// and std::invalid_argument -> ValueError (2), std::bad_alloc -> MemoryError,
/// any other std::exception -> whirl.NotConvergedError (4). Call from a catch block.
[[noreturn]] void raise_library_exception();

void bind_model(py::module_& m);
void bind_results(py::module_& m);
void bind_commands(py::module_& m);
void bind_exceptions(py::module_& m);

}  // namespace whirl::python
