// JSON form of every result (whirl/json.hpp): the objects `whirl ... --json` prints.

#include "whirl/json.hpp"

#include "whirl/sparse_system.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <numbers>
#include <numeric>

#include "whirl/version.hpp"

namespace whirl {
namespace {

/// [re, im].
Json complex_json(std::complex<double> z) { return {z.real(), z.imag()}; }

/// The first `count` DOFs of a share list: [{"dof": name, "share": fraction}, ...].
Json dof_shares(const std::vector<std::pair<std::string, double>>& shares, std::size_t count) {
  Json out = Json::array();
  for (std::size_t k = 0; k < count && k < shares.size(); ++k)
    out.push_back({{"dof", shares[k].first}, {"share", shares[k].second}});
  return out;
}

Json timings_json(const std::map<std::string, double>& timings) {
  Json t = Json::object();
  for (const auto& [k, v] : timings) t[k] = v;
  return t;
}

/// `j` with the provenance appended (every top-level object ends with it).
Json with_provenance(Json j, const Model& model) {
  j["whirl"] = provenance(model);
  return j;
}

Json limit_cycle_diagnostics(const LimitCycleResult& r) {
  const auto& d = r.diagnostics;
  Json diag = {{"newton_iterations", d.newton_iterations}, {"final_residual", d.final_residual},
               {"step_norm", d.step_norm}, {"contact_margin", d.contact_margin},
               {"min_contact_stress_pa", d.min_contact_stress_pa}, {"static_contact_stress_pa", d.static_contact_stress_pa},
               {"contact_lost", d.contact_lost}};
  if (r.method == LimitCycleMethod::Reduced) {
    diag["invariance_residual"] = d.invariance_residual;
    diag["out_of_depth"] = d.out_of_depth;
    diag["pade_condition"] = {d.pade_condition[0], d.pade_condition[1]};
    diag["pade_min_denominator"] = d.pade_min_denominator;
    diag["conjugacy_error"] = d.conjugacy_error;
    diag["lift_imaginary"] = d.lift_imaginary;
    Json res = Json::array();
    for (const auto& w : d.resonances)
      res.push_back({{"stable_eigenvalue", complex_json(w.stable_eigenvalue)}, {"monomial", {w.i, w.j, w.l}},
                     {"relative_distance", w.relative_distance}});
    diag["resonances"] = res;
  }
  if (d.amplitude_change_h_plus_2) diag["amplitude_change_h_plus_2"] = *d.amplitude_change_h_plus_2;
  diag["warnings"] = d.warnings;
  return diag;
}

/// The limit-cycle object without the provenance (also nested in the study's points).
/// One cycle of a branch: parameter, amplitudes, frequency and its stability.
Json cycle_json(const BranchPoint& p, const std::string& parameter, double critical_value,
                const std::vector<std::string>& dof_names) {
  std::vector<double> moduli(p.floquet_moduli.data(), p.floquet_moduli.data() + p.floquet_moduli.size());
  Json j = {{parameter, p.value}, {"factor", p.value / critical_value}, {"frequency_hz", p.frequency_hz},
            {"half_peak_to_peak", by_dof(dof_names, p.half_peak_to_peak)}};
  if (p.floquet_computed)
    j.update({{"stable", p.stable}, {"unstable_multipliers", p.unstable_count}, {"instability", p.instability},
              {"floquet_moduli", moduli}, {"trivial_error", p.trivial_error}});
  else
    j["stable"] = Json();  // unknown: the multipliers could not be computed
  if (parameter != "mu") j["value"] = p.value;
  return j;
}

Json branch_cycles(const std::vector<BranchCycle>& cycles, const std::string& parameter, double critical_value,
                   const std::vector<std::string>& dof_names) {
  Json out = Json::array();
  for (const auto& c : cycles) out.push_back(cycle_json(c.cycle, parameter, critical_value, dof_names));
  return out;
}

Json limit_cycle_body(const LimitCycleResult& r, const std::string& model_name) {
  Json j = {{"status", to_string(r.status)}, {"message", r.message}, {"model", model_name},
            {"method", to_string(r.method)}, {"variant", r.variant}, {"parameter", r.parameter}, {r.parameter, r.value}};
  if (r.parameter != "mu") j["value"] = r.value;
  j["critical_value"] = r.critical_value;
  j["factor"] = r.critical_value != 0 ? r.value / r.critical_value : 0.0;
  j["frequency_hz"] = r.frequency_hz;
  j["omega_rad_s"] = r.omega_rad_s;
  j["harmonics"] = r.harmonics;
  if (r.half_peak_to_peak.size()) {
    j["half_peak_to_peak"] = by_dof(r.dof_names, r.half_peak_to_peak);
    j["mean_offset"] = by_dof(r.dof_names, r.mean_offset);
    Json harm = Json::object();
    for (std::size_t i = 0; i < r.dof_names.size(); ++i) {
      const auto row = r.harmonic_amplitudes.row(static_cast<Eigen::Index>(i));
      std::vector<double> v;
      for (Eigen::Index k = 0; k < row.size(); ++k) v.push_back(row[k]);
      harm[r.dof_names[i]] = v;
    }
    j["harmonic_amplitudes"] = harm;
  }
  j["equilibrium"] = by_dof(r.dof_names, r.equilibrium);
  j["lyapunov_coefficient"] = r.lyapunov ? Json(r.lyapunov->l1) : Json();
  if (r.lyapunov) j["c1"] = complex_json(r.lyapunov->c1);
  j["criticality"] = r.criticality;
  if (r.method == LimitCycleMethod::HarmonicBalance && r.ok()) {
    const BranchPoint& primary = r.cycles.front().cycle;
    std::vector<double> moduli(primary.floquet_moduli.data(), primary.floquet_moduli.data() + primary.floquet_moduli.size());
    j["stable"] = primary.floquet_computed ? Json(primary.stable) : Json();
    j["floquet_moduli"] = moduli;
    j["cycles"] = branch_cycles(r.cycles, r.parameter, r.critical_value, r.dof_names);
  }
  j["timings"] = timings_json(r.timings_s);
  j["diagnostics"] = limit_cycle_diagnostics(r);
  return j;
}

Json branch_points(const BranchResult& r) {
  Json pts = Json::array();
  for (const auto& p : r.points) pts.push_back(cycle_json(p, r.parameter, r.critical_value, r.dof_names));
  return pts;
}

Json branch_checks(const BranchResult& r) {
  Json checks = Json::array();
  for (const auto& k : r.checks) {
    Json j = {{r.parameter, k.value}, {"status", to_string(k.status)}, {"message", k.message},
              {"branch_half_peak_to_peak", by_dof(r.dof_names, k.branch_half_peak_to_peak)},
              {"integration_half_peak_to_peak", by_dof(r.dof_names, k.integration_half_peak_to_peak)},
              {"branch_frequency_hz", k.branch_frequency_hz}, {"integration_frequency_hz", k.integration_frequency_hz},
              {"max_relative_difference", k.max_relative_difference}};
    if (k.reduced_half_peak_to_peak) {
      j["reduced_half_peak_to_peak"] = by_dof(r.dof_names, *k.reduced_half_peak_to_peak);
      j["reduced_max_relative_difference"] = k.reduced_max_relative_difference;
    }
    checks.push_back(j);
  }
  return checks;
}

/// "dofs" and "linear_solver" of the path a command took.
Json annotated(Json j, const PathTaken& path) {
  j.update(to_json(path));
  return j;
}

Json reduction_json(const Reduction& r) {
  return {{"modes", r.modes}, {"static_modes", r.static_modes}, {"coordinates", r.size()},
          {"mode_frequencies_hz", r.mode_frequencies_hz}};
}

/// An FE study point's own parts: the full model's Hopf point, the reduction's size, and the
/// cycles' amplitudes in the full DOFs (null without a cycle).
Json study_fe_json(const StudyPoint& p, const std::vector<std::string>& dofs) {
  Json full;
  if (p.full_hopf) full = summary_json(*p.full_hopf);
  if (p.full_hopf && p.full_hopf->ok()) {  // the full model's normal form (null where not computed)
    const auto& l = p.full_hopf->lyapunov;
    full["lyapunov_coefficient"] = l ? Json(l->l1) : Json();
    full["criticality"] = l ? Json(l->supercritical ? "supercritical" : "subcritical") : Json();
  }
  auto amplitudes = [&](const Eigen::VectorXd& a) { return a.size() ? dof_vector(dofs, a) : Json(); };
  return {{"full_hopf", full},
          {"reduction_coordinates", p.coordinates},
          {"physical",
           {{"cycle_half_peak_to_peak", amplitudes(p.full_cycle_amplitudes)},
            {"reduced_half_peak_to_peak", amplitudes(p.full_reduced_amplitudes)}}}};
}

}  // namespace

// ------------------------------------------------------------------ provenance

std::string hash_text(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return std::string("fnv1a64:") + buf;
}

Json provenance(const Model& model) {
  Json overrides = Json::object();
  for (const auto& [name, value] : model.overrides()) overrides[name] = value;
  return {{"version", version()}, {"model", model.name()}, {"model_hash", hash_text(model.source_hash())},
          {"overrides", overrides}};
}

Json by_dof(const std::vector<std::string>& names, const Eigen::VectorXd& values) {
  Json j = Json::object();
  for (std::size_t i = 0; i < names.size() && static_cast<Eigen::Index>(i) < values.size(); ++i)
    j[names[i]] = values[static_cast<Eigen::Index>(i)];
  return j;
}

Json dof_vector(const std::vector<std::string>& names, const Eigen::VectorXd& values) {
  if (names.size() <= kFullVectorDofs) return by_dof(names, values);
  std::vector<std::size_t> order(names.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const std::size_t keep = 20;
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(values[static_cast<Eigen::Index>(a)]) > std::abs(values[static_cast<Eigen::Index>(b)]);
  });
  Json largest = Json::object();
  for (std::size_t k = 0; k < keep; ++k) largest[names[order[k]]] = values[static_cast<Eigen::Index>(order[k])];
  return {{"largest", largest}, {"max_abs", values.cwiseAbs().maxCoeff()}};
}

// ------------------------------------------------------------------ linear results

Json to_json(const EquilibriumResult& eq, const MechanicalSystem& s, const Model& model) {
  return with_provenance({{"status", to_string(eq.status)}, {"message", eq.message}, {"model", model.name()},
                          {"residual_norm", eq.residual_norm}, {"iterations", eq.iterations},
                          {"load_steps", eq.load_steps}, {"equilibrium", dof_vector(s.dof_names(), eq.q)},
                          {"min_contact_stress_pa", s.has_contact() ? Json(s.min_contact_stress(eq.q)) : Json()}},
                         model);
}

Json to_json(const EquilibriumResult& eq, const SparseSystem& s, const Model& model) {
  return with_provenance({{"status", to_string(eq.status)}, {"message", eq.message}, {"model", model.name()},
                          {"residual_norm", eq.residual_norm}, {"iterations", eq.iterations},
                          {"chord_steps", eq.chord_steps},
                          {"load_steps", eq.load_steps}, {"equilibrium", dof_vector(s.dof_names(), eq.q)},
                          {"min_contact_stress_pa", s.has_contact() ? Json(s.min_contact_stress(eq.q)) : Json()},
                          {"mean_contact_stress_pa", s.has_contact() ? Json(s.mean_contact_stress(eq.q)) : Json()}},
                         model);
}

Json to_json(const Mode& m) {
  return {{"frequency_hz", m.frequency_hz}, {"real_part", m.real_part}, {"imag_rad_s", m.eigenvalue.imag()},
          {"damping_ratio", m.damping_ratio}, {"unstable", m.real_part > 0}, {"dominant_dofs", dof_shares(m.dominant_dofs, 3)}};
}

Json to_json(const StabilityResult& r, const OperatingPoint& op, const Model& model) {
  Json modes = Json::array();
  for (const auto& m : r.modes) modes.push_back(to_json(m));
  return with_provenance({{"status", to_string(r.status)}, {"model", model.name()}, {"stable", r.stable},
                          {"unstable_modes", r.unstable_modes}, {"max_real_part", r.max_real_part},
                          {"least_stable_mode", r.least_stable + 1},
                          {"equilibrium", dof_vector(op.system.dof_names(), op.equilibrium.q)}, {"modes", modes}},
                         model);
}

Json to_json(const StabilityResult& r, const SparseSystem& system, const Model& model) {
  Json modes = Json::array();
  for (const auto& m : r.modes) modes.push_back(to_json(m));
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
                          {"stable", r.stable}, {"unstable_modes", r.unstable_modes}, {"max_real_part", r.max_real_part},
                          {"least_stable_mode", r.least_stable + 1},
                          {"equilibrium", dof_vector(system.dof_names(), r.equilibrium.q)}, {"modes", modes}},
                         model);
}

Json to_json(const SweepResult& r, const Model& model) {
  Json branches = Json::array();
  for (std::size_t b = 0; b < r.branches(); ++b) {
    std::vector<double> re, f;
    for (const auto& row : r.eigenvalues) {
      re.push_back(row[b].real());
      f.push_back(std::abs(row[b].imag()) / (2 * std::numbers::pi));
    }
    branches.push_back({{"branch", b + 1}, {"dominant_dofs", r.branch_dofs[b]}, {"real_part", re}, {"frequency_hz", f}});
  }
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"parameter", r.parameter},
                          {"values", r.values}, {"branches", branches}},
                         model);
}

Json to_json(const HopfResult& h, const Model& model) {
  Json j = {{"status", to_string(h.status)}, {"message", h.message}, {"model", model.name()},
            {"parameter", h.parameter}, {"range", {h.range_from, h.range_to}}};
  if (h.ok())
    j.update({{"critical_value", h.critical_value}, {"frequency_hz", h.frequency_hz},
              {"omega_rad_s", h.omega_rad_s}, {"transversality", h.transversality},
              {"direction", h.direction}, {"margin", h.margin},
              {"eigenvalue_condition", h.eigenvalue_condition}, {"critical_value_error", h.critical_value_error},
              {"coalescence", h.coalescence},
              {"nearest_other_eigenvalue", complex_json(h.nearest_other_eigenvalue)},
              {"critical_mode_dofs", dof_shares(h.dominant_dofs, 4)}, {"equilibrium", dof_vector(h.dof_names, h.equilibrium)},
              {"evaluations", h.evaluations}, {"full_eigen_problems", h.full_eigen_problems},
              {"iterations", h.iterations}, {"refinement", h.refinement},
              // the sparse path's normal form of the full model; null on the dense path and
              // where it cannot be computed (the message says why)
              {"lyapunov_coefficient", h.lyapunov ? Json(h.lyapunov->l1) : Json()},
              {"c1", h.lyapunov ? complex_json(h.lyapunov->c1) : Json()},
              {"criticality", h.lyapunov ? Json(h.lyapunov->supercritical ? "supercritical" : "subcritical") : Json()}});
  return with_provenance(j, model);
}

Json to_json(const StabilityMap& m, const Model& model) {
  Json grid = Json::array();
  for (Eigen::Index j = 0; j < m.max_real_part.rows(); ++j) {
    Json r = Json::array();
    for (Eigen::Index i = 0; i < m.max_real_part.cols(); ++i) r.push_back(m.max_real_part(j, i));
    grid.push_back(r);
  }
  Json curves = Json::array();
  for (const auto& b : m.boundary) {
    Json pts = Json::array();
    for (const auto& p : b) pts.push_back({{"x", p.x}, {"y", p.y}, {"frequency_hz", p.frequency_hz}});
    curves.push_back(pts);
  }
  return with_provenance({{"status", to_string(m.status)}, {"message", m.message}, {"x_parameter", m.x_parameter},
                          {"y_parameter", m.y_parameter}, {"x", m.x}, {"y", m.y}, {"max_real_part", grid},
                          {"boundary", curves}, {"failed_points", m.failed_points}, {"wall_s", m.wall_s}},
                         model);
}

// ------------------------------------------------------------------ non-linear results

Json to_json(const NonlinearMap& m, const Model& model) {
  return m.folds ? to_json(m.map, *m.folds, model) : to_json(m.map, model);
}

Json to_json(const StabilityMap& m, const FoldOfCyclesResult& folds, const Model& model) {
  Json j = to_json(m, model);
  const Json prov = j["whirl"];
  j.erase("whirl");
  Json pts = Json::array();
  for (const auto& p : folds.points)
    pts.push_back({{folds.parameter, p.value}, {folds.along, p.along}, {"frequency_hz", p.frequency_hz},
                   {"max_half_peak_to_peak", p.half_peak_to_peak.size() ? p.half_peak_to_peak.maxCoeff() : 0.0}});
  j["fold_of_cycles"] = pts;
  Json gh = Json::array();
  if (folds.hopf_curve)
    for (const auto& g : folds.hopf_curve->generalized_hopf)
      gh.push_back({{folds.along, g.along}, {folds.parameter, g.critical_value}, {"frequency_hz", g.frequency_hz},
                    {"located", g.located}});
  j["generalized_hopf"] = gh;
  j["nonlinear_boundary"] = {{"status", to_string(folds.status)}, {"message", folds.message},
                             {"harmonics", folds.harmonics},  {"start_" + folds.along, folds.start_along},
                             {"lower_end", folds.lower_end},   {"upper_end", folds.upper_end},
                             {"wall_s", folds.wall_s}};
  const Eigen::MatrixXi cells = bistable_cells(m, folds);
  Json grid = Json::array();
  for (Eigen::Index r = 0; r < cells.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < cells.cols(); ++c) row.push_back(cells(r, c));
    grid.push_back(row);
  }
  j["bistable"] = grid;
  j["whirl"] = prov;
  return j;
}

Json to_json(const HopfCurveResult& r, const Model& model) {
  Json pts = Json::array();
  for (const auto& p : r.points) {
    Json j = {{r.along, p.along}, {"status", to_string(p.status)}};
    if (std::isfinite(p.coalescence))
      j.update({{"eigenvalue_condition", p.eigenvalue_condition}, {"coalescence", p.coalescence}});
    if (p.lyapunov)
      j.update({{"critical_value", p.critical_value}, {"frequency_hz", p.frequency_hz},
                {"lyapunov_coefficient", p.lyapunov->l1}, {"c1", complex_json(p.lyapunov->c1)},
                {"criticality", p.criticality}});
    else
      j["message"] = p.message;
    pts.push_back(j);
  }
  Json gh = Json::array();
  for (const auto& g : r.generalized_hopf)
    gh.push_back({{r.along, g.along}, {r.parameter, g.critical_value}, {"frequency_hz", g.frequency_hz},
                  {"located", g.located}, {"subcritical_side", g.subcritical_side > 0 ? "above" : "below"}});
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
                          {"parameter", r.parameter}, {"along", r.along}, {"points", pts}, {"generalized_hopf", gh},
                          {"wall_s", r.wall_s}},
                         model);
}

Json to_json(const SimulationResult& r, const Model& model) {
  Json j = {{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
            {"settled", r.settled}, {"method", to_string(r.integration.method)}, {"parameter", r.parameter},
            {r.parameter, r.value}};
  if (r.parameter != "mu") j["value"] = r.value;
  if (r.critical_value) j["critical_value"] = *r.critical_value;
  j["frequency_hz"] = r.half_peak_to_peak.size() ? Json(r.frequency_hz) : Json();  // no cycle measured: no number
  if (r.half_peak_to_peak.size()) {
    j["half_peak_to_peak"] = by_dof(r.dof_names, r.half_peak_to_peak);
    j["mean_offset"] = by_dof(r.dof_names, r.mean_offset);
  }
  j["equilibrium"] = by_dof(r.dof_names, r.equilibrium);
  j["growth_rate_per_s"] = r.growth_rate_per_s ? Json(*r.growth_rate_per_s) : Json();
  j["linear_growth_rate_per_s"] = r.linear_growth_rate_per_s;
  j["steps"] = r.integration.steps;
  j["rhs_evaluations"] = r.integration.rhs_evaluations;
  j["t_final_s"] = r.integration.t_final_s;
  j["wall_s"] = r.integration.wall_s;
  j["contact"] = {{"min_stress_pa", r.min_contact_stress_pa}, {"static_stress_pa", r.static_contact_stress_pa},
                  {"lost", r.contact_lost}};
  return with_provenance(j, model);
}

Json to_json(const LimitCycleResult& r, const Model& model) {
  Json j = limit_cycle_body(r, model.name());
  j["contact_law"] = model.assemble().unilateral_element() ? "unilateral" : "polynomial";
  return with_provenance(j, model);
}

Json to_json(const BranchResult& r, const Model& model) {
  Json bifs = Json::array();
  for (const auto& b : r.bifurcations)
    bifs.push_back({{"type", b.type}, {r.parameter, b.value}, {"factor", b.value / r.critical_value},
                    {"frequency_hz", b.frequency_hz}, {"located", b.located}, {"multiplier", complex_json(b.multiplier)}});
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
                          {"parameter", r.parameter}, {"critical_value", r.critical_value},
                          {"lyapunov_coefficient", r.lyapunov ? Json(r.lyapunov->l1) : Json()},
                          {"criticality", r.criticality}, {"harmonics", r.harmonics},
                          {"points", branch_points(r)}, {"bifurcations", bifs}, {"checks", branch_checks(r)},
                          {"cycles", branch_cycles(r.cycles, r.parameter, r.critical_value, r.dof_names)},
                          {"max_trivial_error", r.max_trivial_error}, {"timings", timings_json(r.timings_s)}},
                         model);
}

Json to_json(const StudyResult& r, const Model& model) {
  Json pts = Json::array();
  for (const auto& p : r.points) {
    Json j = {{"value", p.value}, {"hopf_status", to_string(p.hopf.status)}};
    if (p.hopf.ok())
      j.update({{"critical_value", p.hopf.critical_value}, {"frequency_hz", p.hopf.frequency_hz},
                {"transversality", p.hopf.transversality}});
    else
      j["message"] = p.hopf.message;
    if (p.cycle) j["cycle"] = limit_cycle_body(*p.cycle, model.name());
    if (p.reduced) j["reduced"] = limit_cycle_body(*p.reduced, model.name());
    if (r.fe) j.update(study_fe_json(p, r.dof_names));
    pts.push_back(j);
  }
  const std::string bifurcation_parameter = r.points.empty() ? std::string() : r.points.front().hopf.parameter;
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
                          {"parameter", r.parameter}, {"bifurcation_parameter", bifurcation_parameter}, {"points", pts}},
                         model);
}

// ------------------------------------------------------------------ the commands on either path

Json to_json(const PathTaken& p) { return {{"dofs", p.dofs}, {"linear_solver", p.linear_solver()}}; }

Json to_json(const EquilibriumOnPath& r, const Model& model) {
  return annotated(r.sparse ? to_json(r, *r.sparse, model) : to_json(r, *r.dense, model), r.path);
}

Json to_json(const EigenOnPath& r, const Model& model) {
  return annotated(r.sparse ? to_json(r, *r.sparse, model) : to_json(r, *r.dense, model), r.path);
}

Json to_json(const OnPath<SweepResult>& r, const Model& model) {
  return annotated(to_json(static_cast<const SweepResult&>(r), model), r.path);
}

Json to_json(const OnPath<NonlinearMap>& r, const Model& model) {
  return annotated(to_json(static_cast<const NonlinearMap&>(r), model), r.path);
}

Json to_json(const OnPath<SimulationResult>& r, const Model& model) {
  return annotated(to_json(static_cast<const SimulationResult&>(r), model), r.path);
}

Json to_json(const HopfOnPath& r, const Model& model) {
  Json j = annotated(to_json(static_cast<const HopfResult&>(r), r.reduction ? r.reduction->model : model), r.path);
  if (r.reduction)
    j["reduction"] = {{"modes", r.reduction->modes}, {"static_modes", r.reduction->static_modes},
                      {"coordinates", r.reduction->size()}};
  return j;
}

/// `j` with the path, when the result has one (a model with [matrices]).
Json annotated(Json j, const std::optional<PathTaken>& path) { return path ? annotated(std::move(j), *path) : j; }

Json to_json(const CycleOnPath& r, const Model& model) {
  if (!r.reduction) return annotated(to_json(static_cast<const LimitCycleResult&>(r), model), r.path);
  Json j = to_json(static_cast<const LimitCycleResult&>(r), r.reduction->model);
  j["reduction"] = reduction_json(*r.reduction);
  j["physical"] = r.ok() ? Json{{"half_peak_to_peak", dof_vector(r.reduction->full_dofs, r.full_half_peak_to_peak)}}
                         : Json();
  return annotated(j, r.path);
}

Json to_json(const BranchOnPath& r, const Model& model) {
  if (!r.reduction) return annotated(to_json(static_cast<const BranchResult&>(r), model), r.path);
  Json j = to_json(static_cast<const BranchResult&>(r), r.reduction->model);
  Json largest = Json::array();  // per branch point: the full DOF of largest amplitude
  for (const auto& a : r.amplitudes) {
    Eigen::Index i = 0;
    const double v = a.maxCoeff(&i);
    largest.push_back({{"dof", r.amplitude_dofs[static_cast<std::size_t>(i)]}, {"half_peak_to_peak", v}});
  }
  j["reduction"] = reduction_json(*r.reduction);
  j["physical"] = {{"largest_half_peak_to_peak", largest}};
  return annotated(j, r.path);
}

Json to_json(const OnPath<StudyResult>& r, const Model& model) {
  return annotated(to_json(static_cast<const StudyResult&>(r), model), r.path);
}

Json to_json(const ReportStage& s) {
  return {{"name", s.name}, {"status", to_string(s.status)}, {"message", s.message}, {"wall_s", s.wall_s}};
}

Json to_json(const ReportResult& r, const Model& model) {
  Json stages = Json::array();
  for (const auto& s : r.stages) stages.push_back(to_json(s));
  return with_provenance({{"status", to_string(r.status)}, {"message", r.message}, {"model", model.name()},
                          {"directory", r.directory.string()}, {"figures", r.figures}, {"data_files", r.data_files},
                          {"stages", stages}, {"wall_s", r.wall_s}},
                         model);
}

// ------------------------------------------------------------------ summary.json forms

Json summary_json(const HopfResult& h) {
  Json j = {{"status", to_string(h.status)}, {"message", h.message}};
  if (h.ok())
    j.update({{"critical_value", h.critical_value}, {"frequency_hz", h.frequency_hz},
              {"transversality", h.transversality}, {"direction", h.direction}, {"margin", h.margin},
              {"eigenvalue_condition", h.eigenvalue_condition}, {"critical_value_error", h.critical_value_error},
              {"coalescence", h.coalescence},
              {"critical_mode_dofs", dof_shares(h.dominant_dofs, 4)}});
  return j;
}

Json summary_json(const LimitCycleResult& r) {
  Json j = {{"status", to_string(r.status)}, {"message", r.message}};
  if (!r.ok()) return j;
  const auto& d = r.diagnostics;
  j.update({{"method", to_string(r.method)}, {"variant", r.variant}, {"value", r.value},
            {"critical_value", r.critical_value}, {"frequency_hz", r.frequency_hz}, {"harmonics", r.harmonics},
            {"half_peak_to_peak", by_dof(r.dof_names, r.half_peak_to_peak)},
            {"criticality", r.criticality}, {"contact_lost", d.contact_lost},
            {"contact_margin", d.contact_margin}, {"warnings", d.warnings},
            {"total_s", r.timings_s.count("total_s") ? r.timings_s.at("total_s") : 0.0}});
  if (r.lyapunov) j["lyapunov_coefficient"] = r.lyapunov->l1;
  if (r.method == LimitCycleMethod::Reduced) {
    j["invariance_residual"] = d.invariance_residual;
    j["out_of_depth"] = d.out_of_depth;
  }
  if (d.amplitude_change_h_plus_2) j["amplitude_change_h_plus_2"] = *d.amplitude_change_h_plus_2;
  return j;
}

}  // namespace whirl
