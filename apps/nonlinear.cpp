// whirl simulate | limit-cycle | branch | study | report: the non-linear part of the pipeline.

#include <algorithm>
#include <chrono>
#include <functional>
#include <iomanip>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "whirl/continuation.hpp"
#include "whirl/harmonic_balance.hpp"
#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/modal_reduction.hpp"
#include "whirl/simulate.hpp"
#include "whirl/study.hpp"

namespace whirl::cli {
namespace {

/// --modes and --static-modes of the commands that reduce an FE model first.
std::shared_ptr<ReductionOptions> add_reduction_options(CLI::App& sub) {
  auto ro = std::make_shared<ReductionOptions>();
  sub.add_option("--modes", ro->modes, "FE model: normal modes of the reduction (docs/fe-models.md)")->capture_default_str();
  sub.add_flag("--static-modes", ro->static_modes, "FE model: add the contact pairs' static residual modes");
  return ro;
}

/// "converged", or the first stage of a study point that failed ("hopf not-found", "cycle diverged").
std::string study_point_status(const StudyPoint& p) {
  const auto [stage, status] = p.first_failure();
  return stage.empty() ? "converged" : stage + " " + std::string(to_string(status));
}

/// A cycle branch's progress on stderr: a line per point, or per `interval_s` at most
/// (limit-cycle's harmonic balance, which follows the branch from the Hopf point: only a
/// long run shows it). None when `show` is false.
std::function<void(const BranchPoint&)> branch_progress(bool show, const std::string& parameter, double interval_s) {
  if (!show) return {};
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [parameter, interval_s, last](const BranchPoint& bp) {
    const auto now = std::chrono::steady_clock::now();
    if (interval_s > 0.0 && std::chrono::duration<double>(now - *last).count() < interval_s) return;
    *last = now;
    std::cerr << "branch: " << parameter << " = " << bp.value << ", " << bp.frequency_hz << " Hz, "
              << (bp.floquet_computed ? (bp.stable ? "stable" : "unstable (" + bp.instability + ")") : "") << '\n';
  };
}

void add_simulate(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("simulate", "integrate the full non-linear model to a settled limit cycle (the reference)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  auto o = std::make_shared<SimulationOptions>();
  auto factor = std::make_shared<double>(1.1);
  auto method = std::make_shared<std::string>(to_string(o->integration.method));
  auto out = std::make_shared<std::string>();
  auto dofs = std::make_shared<std::vector<std::string>>();
  auto run_to_end = std::make_shared<bool>(false);
  auto* f = sub->add_option("--mu-factor", *factor,
                            "run at F times the Hopf value of the parameter (computed first); without it, at the "
                            "model's current value");
  sub->add_option("--parameter,-p", o->parameter, "the parameter scaled by --mu-factor")->capture_default_str();
  auto* tend = sub->add_option("--t-end", o->integration.t_end_s,
                               "final time in s; given explicitly, the run goes on to it even once settled")
                   ->capture_default_str();
  sub->add_option("--method", *method,
                  "rk4 (fixed step, the paper's), adaptive (ARKODE explicit Verner 6(5), error-controlled) or "
                  "implicit (CVODE BDF, for stiff models); the sparse path always runs IDA BDF with KLU")
      ->capture_default_str();
  sub->add_option("--step", o->integration.step_s, "rk4 step in s (default: min(1/200 of the linear period, 1/max|eigenvalue|))");
  sub->add_option("--rtol", o->integration.rtol, "relative tolerance (adaptive, implicit)")->capture_default_str();
  sub->add_option("--atol", o->integration.atol, "absolute tolerance (adaptive, implicit)")->capture_default_str();
  sub->add_option("--settle-tolerance", o->integration.settle_tolerance,
                  "relative change of the per-period amplitude below which the cycle counts as settled")
      ->capture_default_str();
  sub->add_option("--perturbation", o->perturbation,
                  "initial perturbation along the least stable mode, relative to max |q0|")
      ->capture_default_str();
  sub->add_option("--out,-o", *out, "CSV time history (decimated) of the chosen DOFs");
  sub->add_option("--dofs", *dofs,
                  "DOFs written to --out (default: all); on the sparse path the DOFs recorded and reported (default: "
                  "those of the contact pairs and the largest component of the least stable mode)")
      ->delimiter(',');
  sub->add_flag("--run-to-end", *run_to_end, "do not stop once settled");
  commands.emplace_back(sub, [c, path, o, factor, method, out, dofs, run_to_end, f, tend] {
    const Model model = c->load();
    const bool sparse = path->path.sparse(model);
    SimulationOptions options = *o;
    if (f->count()) options.factor = *factor;
    if (!sparse) options.integration.method = parse_integration_method(*method);  // sparse: always IDA
    options.integration.stop_when_settled = !(*run_to_end || tend->count());
    Progress progress("simulate", !c->quiet);
    options.integration.progress = [&](double t, double t_end) { progress(t, t_end); };
    const OnPath<SimulationResult> r = run_simulate(model, options, path->staged(*c), *dofs);
    progress.finish();
    if (!out->empty()) {
      const auto idx = dof_selection(sparse ? std::vector<std::string>{} : *dofs, r.dof_names);  // sparse: as recorded
      OutputFile file(*out);
      file << "t_s";
      for (auto i : idx) file << ',' << r.dof_names[static_cast<std::size_t>(i)];
      file << '\n';
      const auto& I = r.integration;
      for (Eigen::Index k = 0; k < I.sample_times.size(); ++k) {
        file << I.sample_times[k];
        for (auto i : idx) file << ',' << I.sample_states(k, i);
        file << '\n';
      }
      file.commit();
    }
    if (c->json) {
      print_json(to_json(r, model));
    } else {
      std::cout << "model " << model.name() << '\n';
      if (sparse) std::cout << path->path.describe(model) << ", IDA BDF + KLU, " << r.dof_names.size() << " DOFs recorded\n";
      std::cout << r.report();
    }
    if (r.status != Status::Converged) std::cerr << "whirl simulate: " << r.message << '\n';
    if (r.contact_lost) std::cerr << "whirl simulate: warning: the discs separate on the cycle (min contact stress "
                                  << r.min_contact_stress_pa << " Pa); the model assumes permanent contact\n";
    return exit_code(r.status);
  });
}

/// --out of limit-cycle: one period, a column per DOF.
void write_period_csv(const std::string& path, const Eigen::VectorXd& times, const std::vector<std::string>& names,
                      const Eigen::MatrixXd& displacements) {
  OutputFile f(path);
  f << "t_s";
  for (const auto& n : names) f << ',' << n;
  f << '\n';
  for (Eigen::Index k = 0; k < times.size(); ++k) {
    f << times[k];
    for (Eigen::Index i = 0; i < displacements.cols(); ++i) f << ',' << displacements(k, i);
    f << '\n';
  }
  f.commit();
}

/// The cycle of an FE model's reduction: the reduced report, then the full DOFs' amplitudes
/// (and their period in `out`).
int report_reduced_cycle(const Common& c, const Model& full, const CycleOnPath& r, const std::string& out) {
  const Reduction& reduction = *r.reduction;
  if (!out.empty() && r.ok()) write_period_csv(out, r.times_s, reduction.full_dofs, to_full(reduction, r.displacements));
  const Json j = to_json(r, full);
  if (c.json) {
    print_json(j);
  } else {
    std::cout << reduced_model_line(full, reduction) << '\n' << r.report();
    if (r.ok()) std::cout << "full DOFs, half peak-to-peak (m): " << j["physical"]["half_peak_to_peak"].dump() << '\n';
  }
  if (!r.ok()) std::cerr << "whirl limit-cycle: " << r.message << '\n';
  for (const auto& w : r.diagnostics.warnings) std::cerr << "whirl limit-cycle: warning: " << w << '\n';
  return exit_code(r.status);
}

void add_limit_cycle(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("limit-cycle",
                                 "limit cycle near the Hopf point: full-system harmonic balance (hb) or the paper's "
                                 "reduced chain (centre manifold, SOD Pade, AFT)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<LimitCycleOptions>();
  auto method = std::make_shared<std::string>(to_string(o->method));
  auto pade = std::make_shared<std::string>(pade_text(o->pade));
  auto out = std::make_shared<std::string>();
  sub->add_option("--mu-factor", o->factor, "compute the cycle at F times the Hopf value")->capture_default_str();
  sub->add_option("--parameter,-p", o->parameter, "the bifurcation parameter")->capture_default_str();
  sub->add_option("--method", *method, "hb (full-system harmonic balance, accurate) or reduced (the paper's chain)")
      ->capture_default_str();
  sub->add_option("--order", o->order, "reduced: degree m of the centre manifold")->capture_default_str();
  sub->add_flag("--unfold", o->unfold, "reduced: full unfolding in the parameter (default: the paper's simplified eq. 50)");
  sub->add_option("--pade", *pade, "reduced: SOD Pade degrees M/N, or 'none' for the polynomial series")
      ->capture_default_str();
  sub->add_option("--harmonics,-H", o->harmonics, "harmonics H (default: 1 reduced, 25 hb)");
  sub->add_option("--time-samples", o->time_samples, "AFT time samples (default: automatic)");
  sub->add_option("--to-factor", o->to_factor,
                  "hb: follow the branch up to F times the Hopf value (default: just past --mu-factor); a wider "
                  "window lists more of the cycles that coexist at --mu-factor after the branch's folds");
  sub->add_option("--max-points", o->max_points, "hb: budget of branch points")->capture_default_str();
  sub->add_option("--invariance-warning", o->invariance_warning,
                  "reduced: relative invariance residual above which the result is flagged")
      ->capture_default_str();
  sub->add_option("--out,-o", *out, "CSV of one period of every DOF (of an FE model: its full DOFs)");
  auto ro = add_reduction_options(*sub);
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, o, method, pade, out, ro, path] {
    const Model full = c->load();
    LimitCycleOptions options = *o;
    options.method = parse_limit_cycle_method(*method);
    options.pade = parse_pade(*pade);
    options.progress = branch_progress(!c->quiet, options.parameter, 1.0);
    // An FE model: the cycle of its reduction, from the reduction's Hopf point (within the
    // band when --band-max-hz is given), mapped back to the full DOFs.
    const CycleOnPath r = run_limit_cycle(full, options, path->staged(*c), *ro);
    if (r.reduction) return report_reduced_cycle(*c, full, r, *out);
    if (!out->empty() && r.ok()) write_period_csv(*out, r.times_s, r.dof_names, r.displacements);
    if (c->json)
      print_json(to_json(r, full));
    else
      std::cout << "model " << full.name() << '\n' << r.report();
    if (!r.ok()) std::cerr << "whirl limit-cycle: " << r.message << '\n';
    for (const auto& w : r.diagnostics.warnings)
      std::cerr << "whirl limit-cycle: warning: " << w << '\n';
    return exit_code(r.status);
  });
}

/// The study's CSV: one row per value. Failed stages leave their fields empty (never zeros)
/// and say why in the status column. An FE study adds the full model's Hopf point, and its
/// amplitudes are those of the full DOFs.
void write_study_csv(const std::string& path, const StudyResult& r, const std::string& bp) {
  OutputFile f(path);
  f << r.parameter << ',' << bp << "0,frequency_hz,transversality";
  if (r.fe) f << ",full_" << bp << "0,full_frequency_hz";
  f << ",cycle_" << bp << ",cycle_frequency_hz";
  for (const auto& d : r.dof_names) f << ",amp_" << d;
  for (const auto& d : r.dof_names) f << ",reduced_amp_" << d;
  f << ",status\n";
  auto amplitudes = [&](const std::optional<LimitCycleResult>& c, const Eigen::VectorXd& full) {
    const Eigen::VectorXd* a = !(c && c->ok()) ? nullptr : (r.fe ? &full : &c->half_peak_to_peak);
    for (std::size_t i = 0; i < r.dof_names.size(); ++i) {
      f << ',';
      if (a && a->size()) f << (*a)[static_cast<Eigen::Index>(i)];
    }
  };
  auto hopf = [&](const HopfResult& h) {
    if (h.ok()) f << ',' << h.critical_value << ',' << h.frequency_hz;
    else f << ",,";
  };
  for (const auto& p : r.points) {
    f << p.value;
    hopf(p.hopf);
    f << ',';
    if (p.hopf.ok()) f << p.hopf.transversality;
    if (r.fe) hopf(p.full_hopf ? *p.full_hopf : HopfResult{});
    const bool ok = p.cycle && p.cycle->ok();
    f << ',';
    if (ok) f << p.cycle->value << ',' << p.cycle->frequency_hz;
    else f << ',';
    amplitudes(p.cycle, p.full_cycle_amplitudes);
    amplitudes(p.reduced, p.full_reduced_amplitudes);
    f << ',' << study_point_status(p) << '\n';
  }
  f.commit();
}

void add_study(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("study", "parametric study: Hopf point and limit cycle for each value of a parameter "
                                          "(paper Table 2, Figs 21-22); an FE model is reduced at each value "
                                          "and its full Hopf point found beside (docs/fe-models.md)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<StudyOptions>();
  auto method = std::make_shared<std::string>(to_string(o->cycle.method));
  auto out = std::make_shared<std::string>();
  auto no_cycles = std::make_shared<bool>(false), no_reduced = std::make_shared<bool>(false);
  sub->add_option("--parameter,-p", o->parameter, "the studied parameter")->capture_default_str();
  sub->add_option("--values", o->values, "its values (comma-separated, SI)")->delimiter(',')->capture_default_str();
  sub->add_option("--bifurcation-parameter", o->cycle.parameter, "the Hopf parameter")->capture_default_str();
  sub->add_option("--mu-factor", o->cycle.factor, "cycles at F times each Hopf value")->capture_default_str();
  sub->add_option("--method", *method, "hb or reduced, for the cycles")->capture_default_str();
  sub->add_option("--harmonics,-H", o->cycle.harmonics, "harmonics (default: 1 reduced, 25 hb)");
  sub->add_flag("--no-cycles", *no_cycles, "Hopf points only (Table 2)");
  sub->add_flag("--no-reduced", *no_reduced, "do not add the reduced chain's cycles for comparison");
  sub->add_option("--out,-o", *out, "CSV: one row per value with the Hopf point and the cycle amplitudes of every DOF");
  auto ro = add_reduction_options(*sub);
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, o, method, out, no_cycles, no_reduced, ro, path] {
    const Model model = c->load();
    StudyOptions options = *o;
    options.cycle.method = parse_limit_cycle_method(*method);
    options.limit_cycles = !*no_cycles;
    options.reduced_too = !*no_reduced;
    Progress progress("study", !c->quiet);
    options.progress = [&](int done, int total) { progress(done, total); };
    const OnPath<StudyResult> r = run_study(model, options, path->staged(*c), *ro);
    progress.finish();
    if (!out->empty()) write_study_csv(*out, r, options.cycle.parameter);
    if (c->json) {
      print_json(to_json(r, model));
    } else {
      std::cout << "model " << model.name() << '\n' << r.report();
    }
    return exit_code(r.status);
  });
}

/// The branch's CSV: one row per point, its amplitudes in the DOFs `names` (the full ones of
/// an FE model's reduction).
void write_branch_csv(const std::string& path, const BranchResult& r, const std::vector<std::string>& names,
                      const std::vector<Eigen::VectorXd>& amplitudes) {
  OutputFile f(path);
  f << r.parameter << ",factor,frequency_hz,stable,unstable_multipliers,instability,max_nontrivial_modulus,trivial_error";
  for (const auto& d : names) f << ",amp_" << d;
  f << '\n';
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const BranchPoint& p = r.points[k];
    double m = 0.0;
    for (Eigen::Index i = 0; i < p.floquet_moduli.size(); ++i)
      if (i != p.trivial_index) m = std::max(m, p.floquet_moduli[i]);
    f << p.value << ',' << p.value / r.critical_value << ',' << p.frequency_hz << ',' << (p.stable ? 1 : 0) << ','
      << p.unstable_count << ',' << p.instability << ',' << m << ',' << p.trivial_error;
    for (Eigen::Index i = 0; i < amplitudes[k].size(); ++i) f << ',' << amplitudes[k][i];
    f << '\n';
  }
  f.commit();
}

void add_branch(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("branch", "continue the limit cycle from the Hopf point (full-system HB, "
                                           "pseudo-arclength) with Floquet stability and its bifurcations");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<ContinuationOptions>();
  auto out = std::make_shared<std::string>();
  auto no_checks = std::make_shared<bool>(false);
  sub->add_option("--parameter,-p", o->parameter, "the continuation parameter")->capture_default_str();
  sub->add_option("--from-factor", o->from_factor,
                  "lower end of the window, times the Hopf value (a subcritical branch first runs below it, to its fold)")
      ->capture_default_str();
  sub->add_option("--to-factor", o->to_factor, "continue up to F times the Hopf value")->capture_default_str();
  sub->add_option("--harmonics,-H", o->harmonics, "harmonics of the full-system HB")->capture_default_str();
  sub->add_option("--check", o->check_factors, "factors (x p0) checked against the full time integration")
      ->delimiter(',')->capture_default_str();
  sub->add_flag("--no-checks", *no_checks, "skip the time-integration checks");
  sub->add_option("--max-step", o->max_step, "largest arclength step (weighted, ~relative change of the cycle)")
      ->capture_default_str();
  sub->add_option("--out,-o", *out, "CSV: one row per branch point (parameter, frequency, stability, amplitudes)");
  auto ro = add_reduction_options(*sub);
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, o, out, no_checks, ro, path] {
    const Model full = c->load();
    ContinuationOptions options = *o;
    if (*no_checks) options.check_factors.clear();
    options.progress = branch_progress(!c->quiet, options.parameter, 0.0);
    // An FE model: the branch of its reduction, from the reduction's Hopf point, its
    // amplitudes mapped back to the full DOFs.
    const BranchOnPath r = run_branch(full, options, path->staged(*c), *ro);
    if (!out->empty()) write_branch_csv(*out, r, r.amplitude_dofs, r.amplitudes);
    const Json j = to_json(r, full);
    if (c->json) {
      print_json(j);
    } else {
      if (r.reduction)
        std::cout << reduced_model_line(full, *r.reduction) << "; the amplitudes below are of the "
                  << "mass-normalised reduced coordinates, those of the full DOFs are in --out and --json\n";
      else
        std::cout << "model " << full.name() << '\n';
      std::cout << r.report();
      if (r.reduction && !r.amplitudes.empty())
        std::cout << "largest half peak-to-peak in the full DOFs at the last point: "
                  << j["physical"]["largest_half_peak_to_peak"].back().dump() << '\n';
    }
    if (!r.ok()) std::cerr << "whirl branch: " << r.message << '\n';
    return exit_code(r.status);
  });
}

}  // namespace

void register_nonlinear_commands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  add_simulate(app, commands);
  add_limit_cycle(app, commands);
  add_study(app, commands);
  add_branch(app, commands);
}

}  // namespace whirl::cli
