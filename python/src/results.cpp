// The result classes: every field of the library's result structs (read-only,
// arrays as numpy views), a one-line __repr__, __str__ the CLI's text report and
// to_dict() the CLI's --json object.

#include <cmath>
#include <numbers>
#include <sstream>

#include "bindings.hpp"
#include "convert.hpp"

namespace whirl::python {
namespace {

constexpr auto kView = py::return_value_policy::reference_internal;

// ------------------------------------------------------------------ the Runs' gathered arrays

Eigen::MatrixXcd mode_shape_matrix(const StabilityResult& r, Eigen::Index dofs) {
  Eigen::MatrixXcd out(dofs, static_cast<Eigen::Index>(r.modes.size()));
  for (std::size_t k = 0; k < r.modes.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = r.modes[k].state_vector.head(dofs);
  return out;
}

}  // namespace

EigenRun::EigenRun(EigenOnPath r, Model m) : Run(std::move(r), std::move(m)) {
  eigenvalues.resize(static_cast<Eigen::Index>(modes.size()));
  for (std::size_t k = 0; k < modes.size(); ++k) eigenvalues[static_cast<Eigen::Index>(k)] = modes[k].eigenvalue;
  mode_shapes = mode_shape_matrix(*this, path.dofs);
}

SweepRun::SweepRun(OnPath<SweepResult> r, Model m) : Run(std::move(r), std::move(m)) {
  eigenvalue_table.resize(static_cast<Eigen::Index>(eigenvalues.size()), static_cast<Eigen::Index>(branches()));
  for (std::size_t k = 0; k < eigenvalues.size(); ++k)
    for (std::size_t b = 0; b < branches(); ++b)
      eigenvalue_table(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(b)) = eigenvalues[k][b];
}

MapRun::MapRun(OnPath<NonlinearMap> r, Model m)
    : Run(std::move(r.map), std::move(m)), folds(std::move(r.folds)), path(r.path) {
  if (folds) {
    fold_array.resize(static_cast<Eigen::Index>(folds->points.size()), 3);
    for (std::size_t k = 0; k < folds->points.size(); ++k)
      fold_array.row(static_cast<Eigen::Index>(k)) << folds->points[k].value, folds->points[k].along,
          folds->points[k].frequency_hz;
  }
  for (const auto& curve : boundary) {
    Eigen::MatrixXd a(static_cast<Eigen::Index>(curve.size()), 3);
    for (std::size_t k = 0; k < curve.size(); ++k)
      a.row(static_cast<Eigen::Index>(k)) << curve[k].x, curve[k].y, curve[k].frequency_hz;
    boundary_arrays.push_back(std::move(a));
  }
}

BranchRun::BranchRun(BranchOnPath r, Model m) : Run(std::move(r), std::move(m)) {
  const auto n = static_cast<Eigen::Index>(points.size());
  values.resize(n);
  frequencies_hz.resize(n);
  stable_points.resize(n);
  amplitudes.resize(n, static_cast<Eigen::Index>(amplitude_dofs.size()));
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& p = points[static_cast<std::size_t>(k)];
    values[k] = p.value;
    frequencies_hz[k] = p.frequency_hz;
    stable_points[k] = p.stable;
    amplitudes.row(k) = BranchOnPath::amplitudes[static_cast<std::size_t>(k)].transpose();
  }
}

StudyRun::StudyRun(OnPath<StudyResult> r, Model m) : Run(std::move(r), std::move(m)) {
  const PathTaken dense{path.dofs, false};  // a lumped model's path, and an FE reduction's Hopf search
  for (const auto& p : points) {
    Model at = model;
    at.set(parameter, p.value);
    const Model& on = p.reduced_model ? *p.reduced_model : at;
    StudyPointRun run{p.value,       HopfRun(HopfOnPath{p.hopf, std::nullopt, dense}, on),
                      std::nullopt,  std::nullopt,
                      std::nullopt,  p.coordinates,
                      p.full_cycle_amplitudes, p.full_reduced_amplitudes};
    if (p.cycle) run.cycle.emplace(CycleOnPath{*p.cycle, std::nullopt, {}, std::nullopt}, on);
    if (p.reduced) run.reduced.emplace(CycleOnPath{*p.reduced, std::nullopt, {}, std::nullopt}, on);
    if (p.full_hopf) run.full_hopf.emplace(HopfOnPath{*p.full_hopf, std::nullopt, path}, at);
    point_runs.push_back(std::move(run));
  }
}

Json json_of(const MapRun& r) {
  return to_json(OnPath<NonlinearMap>{NonlinearMap{static_cast<const StabilityMap&>(r), r.folds}, r.path}, r.model);
}

namespace {

// ------------------------------------------------------------------ shared parts

/// The path a result took (none for results that do not say).
template <class W>
std::optional<PathTaken> path_of(const W& w) {
  if constexpr (requires { w.path; }) return w.path;
  else return std::nullopt;
}

/// `value` as a view into `self`'s memory, or None.
template <class T>
py::object optional_view(const T* value, py::handle self) {
  return value ? py::cast(*value, py::return_value_policy::reference_internal, self) : py::object(py::none());
}

/// A property of the dense path's part of a Run (`run.dense`): a view of pick(*run.dense),
/// None on the sparse path.
template <class W, class Pick>
auto dense_only(Pick pick) {
  return [pick](py::object self) {
    const W& r = self.cast<const W&>();
    return optional_view(r.dense ? &pick(*r.dense) : nullptr, self);
  };
}

/// The class of a Run: status, ok, message, model, to_dict, __str__ (the CLI's text).
template <class W, class Text>
py::class_<W> result_class(py::module_& m, const char* name, const char* doc, Text text) {
  py::class_<W> c(m, name, doc);
  c.def_property_readonly(
       "status", [](const W& w) { return std::string(to_string(w.status)); },
       "how the computation ended: 'converged', 'not-found', 'max-iterations', 'singular', 'diverged' or "
       "'invalid-input' (the spelling of the JSON)")
      .def_property_readonly("ok", [](const W& w) { return w.status == Status::Converged; }, "status == 'converged'")
      .def_readonly("message", &W::message, "one line on the outcome")
      .def_readonly("model", &W::model, "the Model it was computed for, with its parameter values")
      .def(
          "to_dict", [](const W& w) { return to_python(json_of(w)); },
          "The CLI's --json object of this result (the same library function), as Python objects: dicts in the\n"
          "JSON's key order, floats equal to the CLI's to the last digit, None for null; it ends with the\n"
          "provenance 'whirl': {version, model, model_hash, overrides}.")
      .def("__str__", text)
      .def_property_readonly(
          "linear_solver",
          [](const W& w) {
            const auto p = path_of(w);
            return p ? std::optional<std::string>(p->linear_solver()) : std::nullopt;
          },
          "the linear path taken: 'sparse' or 'dense' (the JSON's linear_solver; None where the CLI's JSON has none: "
          "a lumped model's limit cycle or branch)")
      .def_property_readonly(
          "dofs",
          [](const W& w) {
            const auto p = path_of(w);
            return p ? std::optional<Eigen::Index>(p->dofs) : std::nullopt;
          },
          "DOFs of the model given (the JSON's dofs; an FE model's full DOFs, not its reduction's)");
  return c;
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(8);
  os << v;
  return os.str();
}

void bind_modes(py::module_& m) {
  py::class_<Mode>(m, "Mode", "One complex mode: an eigenvalue lambda = sigma + i omega (Im >= 0) and its shape.")
      .def_readonly("eigenvalue", &Mode::eigenvalue, "lambda (complex, 1/s)")
      .def_readonly("real_part", &Mode::real_part, "sigma (1/s): > 0 unstable")
      .def_readonly("frequency_hz", &Mode::frequency_hz, "omega / (2 pi) (Hz)")
      .def_readonly("damping_ratio", &Mode::damping_ratio, "-sigma / |lambda|")
      .def_readonly("state_vector", &Mode::state_vector,
                    "right eigenvector in state space (2n,), (q, q') order, unit 2-norm, largest component real > 0")
      .def_readonly("dominant_dofs", &Mode::dominant_dofs,
                    "[(DOF, share)] by share of the displacement part |phi_i|^2 / ||phi||^2, largest first")
      .def_property_readonly("unstable", [](const Mode& mo) { return mo.real_part > 0; }, "real_part > 0")
      .def("__repr__", [](const Mode& mo) {
        return "Mode(" + number(mo.frequency_hz) + " Hz, sigma = " + number(mo.real_part) + " 1/s" +
               (mo.real_part > 0 ? ", unstable" : "") + ")";
      });
}

// ------------------------------------------------------------------ linear results

/// The equilibrium, the eigenvalues at one point and their sweep.
void bind_stability(py::module_& m) {
  result_class<EquilibriumRun>(m, "EquilibriumResult",
                               "Static equilibrium K q0 - F - f_nl(q0) = 0 (paper eq. 14), from whirl.equilibrium().",
                               [](const EquilibriumRun& r) {
                                 // the CLI's text: the dense path's report, the sparse path's JSON
                                 return "model " + r.model.name() + "\n" +
                                        (r.dense ? r.report(*r.dense) : json_of(r).dump(2) + "\n");
                               })
      .def_readonly("q", &EquilibriumResult::q, "the equilibrium displacements q0 (n,), m and rad by DOF")
      .def_readonly("residual_norm", &EquilibriumResult::residual_norm, "||R(q0)|| (N, N m mixed)")
      .def_readonly("iterations", &EquilibriumResult::iterations, "Newton iterations in total (each a factorisation)")
      .def_readonly("chord_steps", &EquilibriumResult::chord_steps,
                    "sparse path: chord steps on the last factorisation after Newton's steps (0 on the dense path)")
      .def_readonly("load_steps", &EquilibriumResult::load_steps, "0: direct Newton; else the load increments used")
      .def_property_readonly(
          "system", dense_only<EquilibriumRun>([](const MechanicalSystem& s) -> const auto& { return s; }),
          "the MechanicalSystem at the model's parameters (dense path; None on the sparse one)")
      .def_property_readonly(
          "dof_names", [](const EquilibriumRun& r) { return r.dense ? r.dense->dof_names() : r.sparse->dof_names(); },
          "DOF order")
      .def_property_readonly(
          "min_contact_stress_pa",
          [](const EquilibriumRun& r) -> std::optional<double> {
            if (r.dense) return r.dense->has_contact() ? std::optional(r.dense->min_contact_stress(r.q)) : std::nullopt;
            return r.sparse->has_contact() ? std::optional(r.sparse->min_contact_stress(r.q)) : std::nullopt;
          },
          "smallest contact stress over the annulus at q0 (Pa); None without contact")
      .def("__repr__", [](const EquilibriumRun& r) {
        return "EquilibriumResult(" + std::string(to_string(r.status)) + ", residual " + number(r.residual_norm) + ")";
      });

  result_class<EigenRun>(m, "StabilityResult",
                         "Complex eigenvalues and modes of the state matrix at the equilibrium (paper eqs. 15-28), from "
                         "whirl.eigen().",
                         [](const EigenRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_readonly("modes", &StabilityResult::modes, "every mode (list of Mode), sorted by frequency then real part")
      .def_readonly("eigenvalues", &EigenRun::eigenvalues, "lambda of the modes (complex, 1/s), in their order")
      .def_readonly("mode_shapes", &EigenRun::mode_shapes,
                    "(n, modes) complex: column k is the displacement part of mode k's state vector (DOF order)")
      .def_readonly("stable", &StabilityResult::stable, "every real part < 0")
      .def_readonly("unstable_modes", &StabilityResult::unstable_modes, "modes with real part > 0")
      .def_readonly("max_real_part", &StabilityResult::max_real_part, "largest real part (1/s)")
      .def_readonly("least_stable", &StabilityResult::least_stable,
                    "index into modes of the largest real part (0-based; the JSON's least_stable_mode is 1-based)")
      .def_property_readonly(
          "equilibrium",
          [](const EigenRun& r) -> const Eigen::VectorXd& { return r.dense ? r.dense->equilibrium.q : r.equilibrium.q; },
          "q0 (n,), m and rad by DOF")
      .def_property_readonly(
          "state_matrix", dense_only<EigenRun>([](const OperatingPoint& p) -> const auto& { return p.state_matrix; }),
          "A (2n, 2n) at q0 (eq. 43), states (q, q'); None on the sparse path (the band's modes only)")
      .def_property_readonly(
          "system", dense_only<EigenRun>([](const OperatingPoint& p) -> const auto& { return p.system; }),
          "the MechanicalSystem at the model's parameters (dense path; None on the sparse one)")
      .def_property_readonly(
          "dof_names", [](const EigenRun& r) { return r.dense ? r.dense->system.dof_names() : r.sparse->dof_names(); },
          "DOF order")
      .def("__repr__", [](const EigenRun& r) {
        return "StabilityResult(" + std::string(r.stable ? "stable" : "unstable") + ", " +
               std::to_string(r.modes.size()) + " modes, max real part " + number(r.max_real_part) + " 1/s)";
      });

  result_class<SweepRun>(m, "SweepResult",
                         "Eigenvalues versus one parameter, modes tracked by MAC into branches (paper Figs 3-5), from "
                         "whirl.sweep().",
                         [](const SweepRun& r) { return r.message; })
      .def_readonly("parameter", &SweepResult::parameter, "the swept parameter")
      .def_property_readonly(
          "values", [](py::object self) { return view(self.cast<const SweepRun&>().values, self); },
          "the parameter values (steps,), SI")
      .def_readonly("eigenvalues", &SweepRun::eigenvalue_table,
                    "(steps, branches) complex (1/s): branch b at values[k]; a branch is one continuous mode")
      .def_property_readonly(
          "frequencies_hz",
          [](const SweepRun& r) -> Eigen::MatrixXd { return r.eigenvalue_table.imag().cwiseAbs() / (2 * std::numbers::pi); },
          "(steps, branches): |Im lambda| / (2 pi) (Hz)")
      .def_property_readonly(
          "real_parts", [](const SweepRun& r) -> Eigen::MatrixXd { return r.eigenvalue_table.real(); },
          "(steps, branches): Re lambda (1/s)")
      .def_readonly("branch_dofs", &SweepResult::branch_dofs, "dominant DOFs of each branch at the first value")
      .def("__repr__", [](const SweepRun& r) {
        return "SweepResult(" + r.parameter + ": " + std::to_string(r.values.size()) + " values, " +
               std::to_string(r.branches()) + " branches)";
      });
}

/// The Hopf point, and the Hopf curve with its generalised Hopf points.
void bind_hopf(py::module_& m) {
  result_class<HopfRun>(m, "HopfResult",
                        "The Hopf point p0 where one pair lambda = +-i omega0 crosses the imaginary axis (eq. 29), from "
                        "whirl.hopf().",
                        [](const HopfRun& r) { return r.ok() ? "model " + r.model.name() + "\n" + r.report() : r.message; })
      .def_readonly("parameter", &HopfResult::parameter, "the parameter varied")
      .def_readonly("critical_value", &HopfResult::critical_value, "p0 (in the parameter's unit)")
      .def_readonly("omega_rad_s", &HopfResult::omega_rad_s, "omega0 (rad/s)")
      .def_readonly("frequency_hz", &HopfResult::frequency_hz, "omega0 / (2 pi) (Hz)")
      .def_readonly("transversality", &HopfResult::transversality, "d sigma / dp at p0 (1/s per unit of p)")
      .def_readonly("direction", &HopfResult::direction, "'stable-to-unstable' (unstable above p0) or the reverse")
      .def_readonly("margin", &HopfResult::margin, "min |Re lambda| over the other eigenvalues (1/s)")
      .def_readonly("eigenvalue_condition", &HopfResult::eigenvalue_condition,
                    "relative condition number of the critical eigenvalue (docs/method.md section 4)")
      .def_readonly("critical_value_error", &HopfResult::critical_value_error,
                    "p0's first-order error from the critical eigenvalue's (units of p)")
      .def_readonly("coalescence", &HopfResult::coalescence,
                    "the critical eigenvalue's error over its distance to the nearest other one: about the relative "
                    "error of the transversality and the normal form")
      .def_readonly("nearest_other_eigenvalue", &HopfResult::nearest_other_eigenvalue, "the one setting the margin")
      .def_readonly("right_eigenvector", &HopfResult::right_eigenvector, "phi (2n,) complex: A phi = i omega0 phi")
      .def_readonly("left_eigenvector", &HopfResult::left_eigenvector, "psi (2n,) complex, psi^H phi = 1")
      .def_readonly("equilibrium", &HopfResult::equilibrium, "q0 at p0 (n,), m and rad by DOF")
      .def_readonly("dof_names", &HopfResult::dof_names, "DOF order")
      .def_readonly("dominant_dofs", &HopfResult::dominant_dofs, "[(DOF, share)] of the critical mode")
      .def_property_readonly(
          "range", [](const HopfRun& r) { return py::make_tuple(r.range_from, r.range_to); }, "the search range")
      .def_readonly("evaluations", &HopfResult::evaluations, "linearisations with an eigenvalue problem")
      .def_readonly("full_eigen_problems", &HopfResult::full_eigen_problems, "of which full eigen-decompositions")
      .def_readonly("iterations", &HopfResult::iterations, "iterations of the refinement of p0")
      .def_readonly("refinement", &HopfResult::refinement,
                    "'Brent' (on a bracket) or 'Newton' (the sparse path's, from a reduction's prediction)")
      .def_readonly("lyapunov", &HopfResult::lyapunov,
                    "LyapunovCoefficient of the full model's normal form (the sparse path; None on the dense path and "
                    "where it cannot be computed: the message says why)")
      .def("__repr__", [](const HopfRun& r) {
        if (!r.ok()) return "HopfResult(" + std::string(to_string(r.status)) + ": " + r.message + ")";
        return "HopfResult(" + r.parameter + "0 = " + number(r.critical_value) + ", " + number(r.frequency_hz) +
               " Hz, " + r.direction + ")";
      });

  py::class_<HopfCurvePoint>(m, "HopfCurvePoint", "One point of the Hopf curve.")
      .def_readonly("along", &HopfCurvePoint::along, "the second parameter's value")
      .def_property_readonly(
          "status", [](const HopfCurvePoint& p) { return std::string(to_string(p.status)); }, "of the Hopf search there")
      .def_readonly("message", &HopfCurvePoint::message, "")
      .def_readonly("critical_value", &HopfCurvePoint::critical_value, "p0 there")
      .def_readonly("frequency_hz", &HopfCurvePoint::frequency_hz, "Hz")
      .def_property_readonly(
          "lyapunov_coefficient",
          [](const HopfCurvePoint& p) { return p.lyapunov ? py::cast(p.lyapunov->l1) : py::none(); },
          "l1 = Re(c1) / omega0, or None where the point failed")
      .def_readonly("criticality", &HopfCurvePoint::criticality, "'supercritical' or 'subcritical'")
      .def_readonly("eigenvalue_condition", &HopfCurvePoint::eigenvalue_condition,
                    "the critical eigenvalue's relative condition number (NaN if none was found)")
      .def_readonly("coalescence", &HopfCurvePoint::coalescence,
                    "its error over the distance to the nearest other eigenvalue: l1's relative error above 1e-5");
  py::class_<GeneralizedHopf>(m, "GeneralizedHopf", "A generalised Hopf (Bautin) point: Re c1 = 0 on the Hopf curve.")
      .def_readonly("along", &GeneralizedHopf::along, "the second parameter's value")
      .def_readonly("critical_value", &GeneralizedHopf::critical_value, "p0 there")
      .def_readonly("frequency_hz", &GeneralizedHopf::frequency_hz, "Hz")
      .def_readonly("located", &GeneralizedHopf::located, "refined to the tolerance")
      .def_readonly("subcritical_side", &GeneralizedHopf::subcritical_side, "+1: subcritical above it, -1: below");
  result_class<HopfCurveRun>(m, "HopfCurveResult",
                             "The Hopf curve in two parameters and its generalised Hopf points, from whirl.hopf_curve().",
                             [](const HopfCurveRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_readonly("parameter", &HopfCurveResult::parameter, "the parameter of the Hopf point")
      .def_readonly("along", &HopfCurveResult::along, "the second parameter")
      .def_readonly("points", &HopfCurveResult::points, "list of HopfCurvePoint")
      .def_readonly("generalized_hopf", &HopfCurveResult::generalized_hopf, "list of GeneralizedHopf")
      .def("__repr__", [](const HopfCurveRun& r) {
        return "HopfCurveResult(" + r.parameter + " along " + r.along + ": " + std::to_string(r.points.size()) +
               " points, " + std::to_string(r.generalized_hopf.size()) + " generalised Hopf points)";
      });
}

void bind_map(py::module_& m) {
  result_class<MapRun>(m, "StabilityMap",
                       "Two-parameter stability map with its Hopf boundary (paper Figs 6-10), from whirl.map().",
                       [](const MapRun& r) { return r.report(); })
      .def_readonly("x_parameter", &StabilityMap::x_parameter, "horizontal axis")
      .def_readonly("y_parameter", &StabilityMap::y_parameter, "vertical axis")
      .def_property_readonly(
          "x", [](py::object self) { return view(self.cast<const MapRun&>().x, self); }, "grid axis (x_steps,)")
      .def_property_readonly(
          "y", [](py::object self) { return view(self.cast<const MapRun&>().y, self); }, "grid axis (y_steps,)")
      .def_readonly("max_real_part", &StabilityMap::max_real_part,
                    "(y_steps, x_steps): largest real part sigma_max (1/s), row j at y[j]; NaN where the point failed")
      .def_readonly("frequency_hz", &StabilityMap::frequency_hz, "(y_steps, x_steps): of the least stable mode (Hz)")
      .def_property_readonly(
          "stable",
          [](const MapRun& r) -> Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> { return r.max_real_part.array() < 0.0; },
          "(y_steps, x_steps) bool: sigma_max < 0 (False where the point failed)")
      .def_readonly("boundary", &MapRun::boundary_arrays,
                    "the Hopf curve: one (points, 3) array per traced branch, columns x, y, frequency_hz")
      .def_readonly("fold_of_cycles", &MapRun::fold_array,
                    "nonlinear=True: the fold-of-cycles curve, (points, 3) array of x, y, frequency_hz (empty otherwise)")
      .def_readonly("failed_points", &StabilityMap::failed_points, "grid points whose equilibrium failed")
      .def_readonly("wall_s", &StabilityMap::wall_s, "wall time (s)")
      .def("__repr__", [](const MapRun& r) {
        return "StabilityMap(" + r.x_parameter + " x " + r.y_parameter + ": " + r.message + ")";
      });
}

void bind_linear(py::module_& m) {
  bind_stability(m);
  bind_hopf(m);
  bind_map(m);
}

// ------------------------------------------------------------------ non-linear results

void bind_simulation(py::module_& m) {
  using S = SimulationResult;
  result_class<SimulationRun>(m, "SimulationResult",
                              "Full non-linear time integration to a settled limit cycle (the reference; Figs 11-12), "
                              "from whirl.simulate().",
                              [](const SimulationRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_readonly("settled", &S::settled, "the cycle settled (see IntegrationResult.settled in the C++ docs)")
      .def_readonly("parameter", &S::parameter, "the parameter scaled by mu_factor")
      .def_readonly("value", &S::value, "the parameter value simulated")
      .def_readonly("critical_value", &S::critical_value, "p0 when mu_factor was given, else None")
      .def_readonly("frequency_hz", &S::frequency_hz, "of the settled cycle (Hz)")
      .def_readonly("dof_names", &S::dof_names, "DOF order")
      .def_readonly("equilibrium", &S::equilibrium, "q0 at value (n,)")
      .def_readonly("half_peak_to_peak", &S::half_peak_to_peak, "(n,) per DOF over the last periods (m, rad)")
      .def_readonly("mean_offset", &S::mean_offset, "(n,) per DOF: time mean minus q0")
      .def_readonly("growth_rate_per_s", &S::growth_rate_per_s, "of the transient envelope (1/s), or None")
      .def_readonly("linear_growth_rate_per_s", &S::linear_growth_rate_per_s, "Re lambda of the least stable mode")
      .def_readonly("min_contact_stress_pa", &S::min_contact_stress_pa, "over the annulus and the final period (Pa)")
      .def_readonly("static_contact_stress_pa", &S::static_contact_stress_pa, "mean contact stress at q0 (Pa)")
      .def_readonly("contact_lost", &S::contact_lost, "the stress went negative (the model assumes contact)")
      .def_property_readonly(
          "times_s", [](const SimulationRun& r) -> const Eigen::VectorXd& { return r.integration.sample_times; },
          "sample times (samples,) (s), uniform, decimated to at most 20000")
      .def_property_readonly(
          "states", [](const SimulationRun& r) -> const Eigen::MatrixXd& { return r.integration.sample_states; },
          "(samples, 2n): row k is the state (q, q') at times_s[k]")
      .def_property_readonly(
          "displacements",
          [](const SimulationRun& r) {
            const auto& s = r.integration.sample_states;
            return Eigen::Map<const Eigen::MatrixXd>(s.data(), s.rows(), s.cols() / 2);
          },
          "(samples, n): q(t), the first half of states (a view), DOF order")
      .def_property_readonly(
          "velocities",
          [](const SimulationRun& r) {
            const auto& s = r.integration.sample_states;
            return Eigen::Map<const Eigen::MatrixXd>(s.data() + s.rows() * (s.cols() / 2), s.rows(), s.cols() / 2);
          },
          "(samples, n): q'(t), the second half of states (a view)")
      .def_property_readonly(
          "method", [](const SimulationRun& r) { return std::string(to_string(r.integration.method)); },
          "'rk4', 'adaptive' or 'implicit'")
      .def_property_readonly("steps", [](const SimulationRun& r) { return r.integration.steps; }, "accepted steps")
      .def_property_readonly("t_final_s", [](const SimulationRun& r) { return r.integration.t_final_s; }, "end time (s)")
      .def_property_readonly("period_s", [](const SimulationRun& r) { return r.integration.period_s; }, "T (s)")
      .def_property_readonly("wall_s", [](const SimulationRun& r) { return r.integration.wall_s; }, "wall time (s)")
      .def_property_readonly(
          "envelope_times_s",
          [](py::object self) { return view(self.cast<const SimulationRun&>().integration.envelope_times_s, self); },
          "middle time of each period of the reference DOF (s)")
      .def_property_readonly(
          "envelope_amplitude",
          [](py::object self) { return view(self.cast<const SimulationRun&>().integration.envelope_amplitude, self); },
          "half peak-to-peak amplitude of the reference DOF per period")
      .def("__repr__", [](const SimulationRun& r) {
        return "SimulationResult(" + std::string(to_string(r.status)) + ", " + r.parameter + " = " + number(r.value) +
               ", " + number(r.frequency_hz) + " Hz, " + std::to_string(r.integration.sample_times.size()) + " samples)";
      });
}

void bind_limit_cycle(py::module_& m) {
  py::class_<LyapunovCoefficient>(m, "LyapunovCoefficient", "The normal form of the Hopf point (centre manifold at p0, or the sparse path's full model).")
      .def_readonly("c1", &LyapunovCoefficient::c1, "the cubic normal-form coefficient (complex)")
      .def_readonly("l1", &LyapunovCoefficient::l1, "first Lyapunov coefficient Re(c1) / omega0")
      .def_readonly("omega0", &LyapunovCoefficient::omega0, "rad/s")
      .def_readonly("supercritical", &LyapunovCoefficient::supercritical, "Re(c1) < 0")
      .def("__repr__", [](const LyapunovCoefficient& l) { return "LyapunovCoefficient(l1 = " + number(l.l1) + ")"; });
  py::class_<ResonanceWarning>(m, "ResonanceWarning", "A near-resonant monomial of the centre manifold.")
      .def_readonly("stable_eigenvalue", &ResonanceWarning::stable_eigenvalue, "lambda_sk (rad/s)")
      .def_property_readonly("monomial", [](const ResonanceWarning& w) { return py::make_tuple(w.i, w.j, w.l); },
                             "powers (i, j, l) of vc1, vc2, p_hat")
      .def_readonly("relative_distance", &ResonanceWarning::relative_distance, "|denominator| / omega0");
  using D = LimitCycleDiagnostics;
  py::class_<D>(m, "LimitCycleDiagnostics", "How far a limit cycle can be trusted.")
      .def_readonly("newton_iterations", &D::newton_iterations, "of the final harmonic-balance solve")
      .def_readonly("final_residual", &D::final_residual, "delta1 (eq. 66), relative")
      .def_readonly("step_norm", &D::step_norm, "delta2 (eq. 66)")
      .def_readonly("min_contact_stress_pa", &D::min_contact_stress_pa, "over the annulus and the cycle (Pa)")
      .def_readonly("static_contact_stress_pa", &D::static_contact_stress_pa, "mean contact stress at q0 (Pa)")
      .def_readonly("contact_margin", &D::contact_margin, "min stress / static mean stress (< 0: separation)")
      .def_readonly("contact_lost", &D::contact_lost, "the discs separate on the cycle")
      .def_readonly("invariance_residual", &D::invariance_residual, "reduced: relative invariance residual")
      .def_readonly("out_of_depth", &D::out_of_depth, "reduced: invariance_residual above invariance_warning")
      .def_readonly("pade_condition", &D::pade_condition, "reduced: condition numbers of the two Pade systems")
      .def_readonly("pade_min_denominator", &D::pade_min_denominator, "reduced: min |Q| on the cycle")
      .def_readonly("conjugacy_error", &D::conjugacy_error, "reduced: f2 versus conj f1 on the cycle")
      .def_readonly("lift_imaginary", &D::lift_imaginary, "reduced: max ||Im y|| of the lifted states")
      .def_readonly("resonances", &D::resonances, "reduced: near-resonances (list of ResonanceWarning)")
      .def_readonly("amplitude_change_h_plus_2", &D::amplitude_change_h_plus_2,
                    "hb: max relative change of the amplitudes from H to H + 2, or None")
      .def_readonly("warnings", &D::warnings, "what the CLI prints as warnings (list of str)");

  using L = LimitCycleResult;
  result_class<LimitCycleRun>(m, "LimitCycleResult",
                              "A limit cycle near the Hopf point in physical coordinates, from whirl.limit_cycle().",
                              [](const LimitCycleRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_property_readonly("method", [](const LimitCycleRun& r) { return std::string(to_string(r.method)); },
                             "'hb' (full-system harmonic balance) or 'reduced' (the paper's chain)")
      .def_readonly("variant", &L::variant, "e.g. 'full HB H=7' or 'm=2 simplified pade[3/2] H=1'")
      .def_readonly("parameter", &L::parameter, "the bifurcation parameter")
      .def_readonly("value", &L::value, "p = mu_factor * p0")
      .def_readonly("critical_value", &L::critical_value, "p0")
      .def_readonly("omega_rad_s", &L::omega_rad_s, "rad/s")
      .def_readonly("frequency_hz", &L::frequency_hz, "Hz")
      .def_readonly("harmonics", &L::harmonics, "H")
      .def_readonly("dof_names", &L::dof_names, "DOF order")
      .def_readonly("equilibrium", &L::equilibrium, "x0(p) (n,)")
      .def_readonly("half_peak_to_peak", &L::half_peak_to_peak,
                    "(n,) per DOF of dof_names (m, rad; an FE model's: of its reduced coordinates)")
      .def_property_readonly(
          "full_half_peak_to_peak",
          [](py::object self) {
            const auto& r = self.cast<const LimitCycleRun&>();
            return optional_view(r.reduction && r.ok() ? &r.full_half_peak_to_peak : nullptr, self);
          },
          "an FE model's cycle: (full DOFs,) half peak-to-peak of every full DOF (m), in full_dof_names; else None")
      .def_property_readonly(
          "full_dof_names",
          [](const LimitCycleRun& r) { return r.reduction ? std::optional(r.reduction->full_dofs) : std::nullopt; },
          "an FE model's full DOFs; else None")
      .def_readonly("mean_offset", &L::mean_offset, "(n,) time mean minus x0(p)")
      .def_readonly("harmonic_amplitudes", &L::harmonic_amplitudes,
                    "(n, H + 1): |a_0 - x0|, then sqrt(a_k^2 + b_k^2) per harmonic k")
      .def_readonly("times_s", &L::times_s, "one period (samples,) (s)")
      .def_readonly("displacements", &L::displacements, "(samples, n): x(t), absolute (SI)")
      .def_readonly("velocities", &L::velocities, "(samples, n): x'(t) (SI per s)")
      .def_readonly("lyapunov", &L::lyapunov, "LyapunovCoefficient at p0, or None")
      .def_readonly("criticality", &L::criticality, "'supercritical', 'subcritical' or '' (unknown)")
      .def_readonly("reduced_coefficients", &L::reduced_coefficients,
                    "reduced: (2, 2H + 1) Fourier coefficients of (Re vc1, Im vc1)")
      .def_readonly("timings_s", &L::timings_s, "wall time per stage (s), and 'total_s'")
      .def_readonly("diagnostics", &L::diagnostics, "LimitCycleDiagnostics")
      .def("__repr__", [](const LimitCycleRun& r) {
        if (!r.ok()) return "LimitCycleResult(" + std::string(to_string(r.status)) + ": " + r.message + ")";
        Eigen::Index k = 0;
        r.half_peak_to_peak.maxCoeff(&k);
        return "LimitCycleResult(" + r.variant + ", " + r.parameter + " = " + number(r.value) + ", " +
               number(r.frequency_hz) + " Hz, largest amplitude " + r.dof_names[static_cast<std::size_t>(k)] + " " +
               number(r.half_peak_to_peak[k]) + ")";
      });
}

void bind_branch(py::module_& m) {
  using P = BranchPoint;
  py::class_<P>(m, "BranchPoint", "One cycle of a limit-cycle branch.")
      .def_readonly("value", &P::value, "p")
      .def_readonly("omega_rad_s", &P::omega_rad_s, "rad/s")
      .def_readonly("frequency_hz", &P::frequency_hz, "Hz")
      .def_readonly("period_s", &P::period_s, "s")
      .def_readonly("arclength", &P::arclength, "cumulative weighted arclength")
      .def_readonly("coefficients", &P::coefficients, "(2n, 2H + 1) Fourier coefficients of the state (eq. 61)")
      .def_readonly("half_peak_to_peak", &P::half_peak_to_peak, "(n,) per DOF")
      .def_readonly("mean", &P::mean, "(n,) a_0 of the DOFs")
      .def_readonly("newton_iterations", &P::newton_iterations, "corrector iterations")
      .def_readonly("relative_residual", &P::relative_residual, "||R_hb|| / ||D(w) V||")
      .def_readonly("floquet_computed", &P::floquet_computed, "the multipliers were computed")
      .def_readonly("multipliers", &P::multipliers, "Floquet multipliers (complex), decreasing modulus")
      .def_readonly("floquet_moduli", &P::floquet_moduli, "their moduli")
      .def_readonly("trivial_index", &P::trivial_index, "index of the trivial multiplier")
      .def_readonly("trivial_error", &P::trivial_error, "|trivial multiplier - 1|")
      .def_readonly("stable", &P::stable, "every non-trivial modulus < 1")
      .def("initial_state", &P::initial_state, "y(0) of the cycle (2n,)")
      .def("__repr__", [](const P& p) {
        return "BranchPoint(p = " + number(p.value) + ", " + number(p.frequency_hz) + " Hz, " +
               (p.stable ? "stable" : "unstable") + ")";
      });
  py::class_<Bifurcation>(m, "Bifurcation", "A bifurcation of the cycle located on the branch.")
      .def_readonly("type", &Bifurcation::type, "'fold', 'period-doubling' or 'neimark-sacker'")
      .def_readonly("value", &Bifurcation::value, "p there")
      .def_readonly("frequency_hz", &Bifurcation::frequency_hz, "Hz")
      .def_readonly("half_peak_to_peak", &Bifurcation::half_peak_to_peak, "(n,)")
      .def_readonly("multiplier", &Bifurcation::multiplier, "the critical multiplier (complex)")
      .def_readonly("located", &Bifurcation::located, "refined to the tolerance")
      .def("__repr__", [](const Bifurcation& b) { return "Bifurcation(" + b.type + " at p = " + number(b.value) + ")"; });
  py::class_<BranchCheck>(m, "BranchCheck", "A branch cycle compared with the full time integration.")
      .def_readonly("value", &BranchCheck::value, "p")
      .def_property_readonly("status", [](const BranchCheck& c) { return std::string(to_string(c.status)); }, "of the run")
      .def_readonly("message", &BranchCheck::message, "one line")
      .def_readonly("branch_half_peak_to_peak", &BranchCheck::branch_half_peak_to_peak, "(n,) HB")
      .def_readonly("integration_half_peak_to_peak", &BranchCheck::integration_half_peak_to_peak, "(n,) integration")
      .def_readonly("branch_frequency_hz", &BranchCheck::branch_frequency_hz, "Hz")
      .def_readonly("integration_frequency_hz", &BranchCheck::integration_frequency_hz, "Hz")
      .def_readonly("max_relative_difference", &BranchCheck::max_relative_difference, "over the significant DOFs")
      .def_readonly("reduced_half_peak_to_peak", &BranchCheck::reduced_half_peak_to_peak, "(n,) reduced chain, or None")
      .def_readonly("wall_s", &BranchCheck::wall_s, "s");

  using B = BranchResult;
  result_class<BranchRun>(m, "BranchResult",
                          "The limit-cycle branch from the Hopf point with Floquet stability and its bifurcations, from "
                          "whirl.branch().",
                          [](const BranchRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_readonly("parameter", &B::parameter, "the continuation parameter")
      .def_readonly("critical_value", &B::critical_value, "p0")
      .def_readonly("dof_names", &B::dof_names, "DOF order")
      .def_readonly("points", &B::points, "list of BranchPoint")
      .def_readonly("bifurcations", &B::bifurcations, "list of Bifurcation")
      .def_readonly("checks", &B::checks, "list of BranchCheck")
      .def_readonly("harmonics", &B::harmonics, "H")
      .def_readonly("max_trivial_error", &B::max_trivial_error, "worst |trivial multiplier - 1|")
      .def_readonly("timings_s", &B::timings_s, "wall time per stage (s)")
      .def_readonly("values", &BranchRun::values, "(points,) p of every point")
      .def_readonly("frequencies_hz", &BranchRun::frequencies_hz, "(points,) Hz")
      .def_readonly("stable", &BranchRun::stable_points, "(points,) bool")
      .def_readonly("half_peak_to_peak", &BranchRun::amplitudes,
                    "(points, n) per DOF of amplitude_dofs (an FE model's: its full DOFs, not the reduced coordinates)")
      .def_readonly("amplitude_dofs", &BranchOnPath::amplitude_dofs,
                    "the DOFs of half_peak_to_peak: dof_names, or an FE model's full DOFs")
      .def("__repr__", [](const BranchRun& r) {
        return "BranchResult(" + std::string(to_string(r.status)) + ", " + std::to_string(r.points.size()) +
               " points, " + std::to_string(r.bifurcations.size()) + " bifurcations)";
      });
}

/// A study point's amplitudes in the full DOFs, a view into `self`; None when empty.
py::object full_amplitudes(py::object self, Eigen::VectorXd StudyPointRun::*member) {
  const Eigen::VectorXd& a = self.cast<const StudyPointRun&>().*member;
  return a.size() ? py::cast(a, kView, self) : py::object(py::none());
}

void bind_study(py::module_& m) {
  py::class_<StudyPointRun>(m, "StudyPoint",
                            "One value of a study: the Hopf point and the cycles, each with the model it was computed "
                            "on (an FE model's: the reduction made at that value, docs/fe-models.md).")
      .def_readonly("value", &StudyPointRun::value, "the studied parameter's value")
      .def_readonly("hopf", &StudyPointRun::hopf, "HopfResult (an FE model's: of its reduction)")
      .def_readonly("cycle", &StudyPointRun::cycle, "LimitCycleResult of the chosen method, or None")
      .def_readonly("reduced", &StudyPointRun::reduced, "LimitCycleResult of the paper's chain, or None")
      .def_readonly("full_hopf", &StudyPointRun::full_hopf,
                    "an FE model's own Hopf point (HopfResult, sparse path, in the band), the reference for the "
                    "reduction's; None for a lumped model")
      .def_property_readonly(
          "reduction_coordinates",
          [](const StudyPointRun& p) { return p.full_hopf ? py::cast(p.reduction_coordinates) : py::object(py::none()); },
          "an FE model's: the coordinates of the reduction made at this value (0: it failed); None for a lumped "
          "model")
      .def_property_readonly(
          "full_cycle_half_peak_to_peak",
          [](py::object self) { return full_amplitudes(self, &StudyPointRun::full_cycle_half_peak_to_peak); },
          "an FE model's: (full DOFs,) half peak-to-peak (m) of `cycle` in the full model's DOFs "
          "(StudyResult.dof_names); None without a cycle or for a lumped model")
      .def_property_readonly(
          "full_reduced_half_peak_to_peak",
          [](py::object self) { return full_amplitudes(self, &StudyPointRun::full_reduced_half_peak_to_peak); },
          "the same for `reduced`, the paper's chain")
      .def("__repr__", [](const StudyPointRun& p) { return "StudyPoint(" + number(p.value) + ")"; });
  result_class<StudyRun>(m, "StudyResult",
                         "A parametric study (paper Table 2, Figs 21-22), from whirl.study().",
                         [](const StudyRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_readonly("parameter", &StudyResult::parameter, "the studied parameter")
      .def_readonly("points", &StudyRun::point_runs, "list of StudyPoint")
      .def_readonly("fe", &StudyResult::fe, "an FE model studied on its reductions (docs/fe-models.md)")
      .def_readonly("dof_names", &StudyResult::dof_names, "the model's DOFs (an FE model's: its full ones)")
      .def_property_readonly(
          "values",
          [](const StudyRun& r) {
            Eigen::VectorXd v(static_cast<Eigen::Index>(r.points.size()));
            for (std::size_t k = 0; k < r.points.size(); ++k) v[static_cast<Eigen::Index>(k)] = r.points[k].value;
            return v;
          },
          "(values,) the studied values")
      .def_property_readonly(
          "critical_values",
          [](const StudyRun& r) {
            Eigen::VectorXd v(static_cast<Eigen::Index>(r.points.size()));
            for (std::size_t k = 0; k < r.points.size(); ++k)
              v[static_cast<Eigen::Index>(k)] = r.points[k].hopf.ok() ? r.points[k].hopf.critical_value : NAN;
            return v;
          },
          "(values,) p0 at each value; NaN where no Hopf point was found")
      .def("__repr__", [](const StudyRun& r) {
        return "StudyResult(" + r.parameter + ": " + std::to_string(r.points.size()) + " values, " + r.message + ")";
      });
}

void bind_report(py::module_& m) {
  py::class_<ReportStage>(m, "ReportStage", "One stage of the report.")
      .def_readonly("name", &ReportStage::name, "e.g. 'map (mu, P)'")
      .def_property_readonly("status", [](const ReportStage& s) { return std::string(to_string(s.status)); }, "str")
      .def_readonly("message", &ReportStage::message, "one line")
      .def_readonly("wall_s", &ReportStage::wall_s, "s")
      .def("__repr__", [](const ReportStage& s) { return "ReportStage(" + s.name + ": " + std::string(to_string(s.status)) + ")"; });
  result_class<ReportRun>(m, "ReportResult", "What whirl.report() wrote: the paper's figures, their data, index.html.",
                          [](const ReportRun& r) { return "model " + r.model.name() + "\n" + r.report(); })
      .def_property_readonly("directory", [](const ReportRun& r) { return r.directory.string(); }, "output directory")
      .def_readonly("data_files", &ReportResult::data_files, "CSV files and summary.json (relative to directory)")
      .def_readonly("figures", &ReportResult::figures, "PNG files (relative to directory)")
      .def_readonly("stages", &ReportResult::stages, "list of ReportStage")
      .def_readonly("wall_s", &ReportResult::wall_s, "s")
      .def("__repr__", [](const ReportRun& r) {
        return "ReportResult(" + std::string(to_string(r.status)) + ", " + std::to_string(r.figures.size()) +
               " figures in " + r.directory.string() + ")";
      });
}

}  // namespace

void bind_results(py::module_& m) {
  bind_modes(m);
  bind_linear(m);
  bind_simulation(m);
  bind_limit_cycle(m);
  bind_branch(m);
  bind_study(m);
  bind_report(m);
}

}  // namespace whirl::python
