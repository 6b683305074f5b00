// One Python function per CLI command. For each command, its Keywords table is
// the one place that maps the Python keywords (the CLI's option names) onto the
// Options struct; the function then runs the library call with the GIL released
// and wraps the result with its model.
//
// Defaults are read from the Options structs' default-constructed values. Where
// the CLI's own default differs, the command's `defaults` function below sets it,
// with the reason; tests/python/test_cli_agreement.py checks every default against
// `whirl COMMAND --help`.

#include <charconv>
#include <map>
#include <sstream>
#include <string_view>
#include <utility>

#include "bindings.hpp"
#include "keywords.hpp"
#include "session.hpp"

namespace whirl::python {
namespace {

const char* const kModelDoc =
    "model : Model or str, default 'brake-sinou2004'\n"
    "    the model, or a bundled model name or a model file (.toml), as the CLI's --model\n";
const char* const kCommonDoc =
    "raise_on_failure : bool, default True\n"
    "    raise when the result's status is not 'converged', as the CLI's exit codes: ValueError (2),\n"
    "    whirl.NotFoundError (3), whirl.NotConvergedError (4), with the result in the exception's\n"
    "    `result`; False: return the result whatever its status\n";

// ------------------------------------------------------------------ keyword tables

const Keywords<SweepOptions>& sweep_keywords() {
  using O = SweepOptions;
  // The CLI sweeps mu over [0, 0.8], the range of the paper's Figs 3-5; SweepOptions'
  // own range [0, 1] is the library's generic default.
  static const auto k = Keywords<O>("sweep", [] { O o; o.from = 0.0; o.to = 0.8; return o; })
                            .field("parameter", &O::parameter, "", "parameter to sweep")
                            .field("from_", &O::from, "SI", "first value (the CLI's --from)")
                            .field("to", &O::to, "SI", "last value")
                            .field("steps", &O::steps, "", "number of values");
  return k;
}

const Keywords<HopfOptions>& hopf_keywords() {
  using O = HopfOptions;
  static const auto k =
      Keywords<O>("hopf", [] { return O{}; })
          .field("parameter", &O::parameter, "", "parameter to vary (any base parameter)")
          .field("from_", &O::from, "SI", "start of the search range (the CLI's --from; None: 0.05 for mu, value/2 otherwise)")
          .field("to", &O::to, "SI", "end of the search range (None: 1.5 for mu, 2 value otherwise)")
          .field("scan_steps", &O::scan_steps, "", "bracketing scan points")
          .field("refinement", &O::refinement, "",
                 "FE model: 'newton' (from the reduction's prediction) or 'brent' (a bracket and Brent's method)");
  return k;
}

const Keywords<HopfCurveOptions>& hopf_curve_keywords() {
  using O = HopfCurveOptions;
  static const auto k =
      Keywords<O>("hopf_curve", [] { return O{}; })
          .field("parameter", &O::parameter, "", "the parameter of the Hopf point")
          .field("along", &O::along, "", "the second parameter, followed from `from_` to `to`")
          .field("from_", &O::from, "SI", "first value of the second parameter (the CLI's --from)")
          .field("to", &O::to, "SI", "last value of the second parameter")
          .field("steps", &O::steps, "", "equally spaced values of the second parameter")
          .field("p_from", &O::hopf, &HopfOptions::from, "SI", "start of the Hopf search range in the first parameter")
          .field("p_to", &O::hopf, &HopfOptions::to, "SI", "end of the Hopf search range in the first parameter");
  return k;
}

const Keywords<MapOptions>& map_keywords() {
  using O = MapOptions;
  static const auto k = Keywords<O>("map", [] { return O{}; })
                            .field("x", &O::x_parameter, "", "first parameter (horizontal axis)")
                            .field("y", &O::y_parameter, "", "second parameter (vertical axis)")
                            .field("x_from", &O::x_from, "SI", "start of the x range")
                            .field("x_to", &O::x_to, "SI", "end of the x range")
                            .field("y_from", &O::y_from, "SI", "start of the y range")
                            .field("y_to", &O::y_to, "SI", "end of the y range")
                            .field("x_steps", &O::x_steps, "", "grid points along x")
                            .field("y_steps", &O::y_steps, "", "grid points along y")
                            .field("threads", &O::threads, "", "worker threads (0: all cores)")
                            .negated("no_boundary", &O::trace_boundary, "do not trace the Hopf curve")
                            .field("nonlinear", &O::nonlinear, "",
                                   "add the fold-of-cycles curve and the bistable region (docs/method.md)")
                            .field("harmonics", &O::harmonics, "", "H of the harmonic balance of the fold of cycles");
  return k;
}

const Keywords<SimulationOptions>& simulate_keywords() {
  using O = SimulationOptions;
  using I = IntegrationOptions;
  static const auto k =
      Keywords<O>("simulate", [] { return O{}; })
          .field("mu_factor", &O::factor, "-",
                 "run at F times the Hopf value of the parameter (computed first); None: at the model's current value")
          .field("parameter", &O::parameter, "", "the parameter scaled by mu_factor")
          .custom(
              "t_end", "float", "s", "final time; given explicitly, the run goes on to it even once settled",
              [](const O& o) { return py::cast(o.integration.t_end_s); },
              [](O& o, py::handle v) {
                o.integration.t_end_s = v.cast<double>();
                o.integration.stop_when_settled = false;
              })
          .custom(
              "method", "str", "",
              "'rk4' (fixed step, the paper's), 'adaptive' (ARKODE explicit Verner 6(5), error-controlled) or "
              "'implicit' (CVODE BDF, for stiff models)",
              [](const O& o) { return py::cast(std::string(to_string(o.integration.method))); },
              [](O& o, py::handle v) { o.integration.method = parse_integration_method(v.cast<std::string>()); })
          .field("step", &O::integration, &I::step_s, "s",
                 "rk4 step (0: min(1/200 of the linear period, 1/max|eigenvalue|))")
          .field("rtol", &O::integration, &I::rtol, "-", "relative tolerance (adaptive, implicit)")
          .field("atol", &O::integration, &I::atol, "state units", "absolute tolerance (adaptive, implicit)")
          .field("settle_tolerance", &O::integration, &I::settle_tolerance, "-",
                 "relative change of the per-period amplitude below which the cycle counts as settled")
          .field("perturbation", &O::perturbation, "-",
                 "initial perturbation along the least stable mode, relative to max |q0|")
          .custom(
              "run_to_end", "bool", "", "do not stop once settled", [](const O&) { return py::cast(false); },
              [](O& o, py::handle v) {
                if (v.cast<bool>()) o.integration.stop_when_settled = false;
              });
  return k;
}

const Keywords<LimitCycleOptions>& limit_cycle_keywords() {
  using O = LimitCycleOptions;
  static const auto k =
      Keywords<O>("limit_cycle", [] { return O{}; })
          .field("mu_factor", &O::factor, "-", "compute the cycle at F times the Hopf value")
          .field("parameter", &O::parameter, "", "the bifurcation parameter")
          .custom(
              "method", "str", "", "'hb' (full-system harmonic balance, accurate) or 'reduced' (the paper's chain)",
              [](const O& o) { return py::cast(std::string(to_string(o.method))); },
              [](O& o, py::handle v) { o.method = parse_limit_cycle_method(v.cast<std::string>()); })
          .field("order", &O::order, "", "reduced: degree m of the centre manifold")
          .field("unfold", &O::unfold, "", "reduced: full unfolding in the parameter (else the paper's simplified eq. 50)")
          .custom(
              "pade", "str", "", "reduced: SOD Pade degrees 'M/N', or 'none' for the polynomial series",
              [](const O& o) { return py::cast(pade_text(o.pade)); },
              [](O& o, py::handle v) { o.pade = parse_pade(v.cast<std::string>()); })
          .field("harmonics", &O::harmonics, "", "harmonics H (0: the method's default, 1 reduced, 25 hb)")
          .field("time_samples", &O::time_samples, "", "AFT time samples (0: automatic)")
          .field("to_factor", &O::to_factor, "-",
                 "hb: follow the branch up to F times the Hopf value (0: just past mu_factor); a wider window lists "
                 "more of the coexisting cycles")
          .field("max_points", &O::max_points, "", "hb: budget of branch points")
          .field("invariance_warning", &O::invariance_warning, "-",
                 "reduced: relative invariance residual above which the result is flagged");
  return k;
}

const Keywords<ContinuationOptions>& branch_keywords() {
  using O = ContinuationOptions;
  static const auto k =
      Keywords<O>("branch", [] { return O{}; })
          .field("parameter", &O::parameter, "", "the continuation parameter")
          .field("from_factor", &O::from_factor, "-",
                 "lower end of the window, times the Hopf value (a subcritical branch first runs below it, to its fold)")
          .field("to_factor", &O::to_factor, "-", "continue up to F times the Hopf value")
          .field("harmonics", &O::harmonics, "", "harmonics of the full-system HB")
          .field("check", &O::check_factors, "-", "factors (x p0) checked against the full time integration")
          .custom(
              "no_checks", "bool", "", "skip the time-integration checks", [](const O&) { return py::cast(false); },
              [](O& o, py::handle v) {
                if (v.cast<bool>()) o.check_factors.clear();
              })
          .field("max_step", &O::max_step, "-", "largest arclength step (weighted, ~relative change of the cycle)");
  return k;
}

const Keywords<StudyOptions>& study_keywords() {
  using O = StudyOptions;
  using C = LimitCycleOptions;
  static const auto k =
      Keywords<O>("study", [] { return O{}; })
          .field("parameter", &O::parameter, "", "the studied parameter")
          .field("values", &O::values, "SI", "its values")
          .field("bifurcation_parameter", &O::cycle, &C::parameter, "", "the Hopf parameter")
          .field("mu_factor", &O::cycle, &C::factor, "-", "cycles at F times each Hopf value")
          .custom(
              "method", "str", "", "'hb' or 'reduced', for the cycles",
              [](const O& o) { return py::cast(std::string(to_string(o.cycle.method))); },
              [](O& o, py::handle v) { o.cycle.method = parse_limit_cycle_method(v.cast<std::string>()); })
          .field("harmonics", &O::cycle, &C::harmonics, "", "harmonics (0: 1 reduced, 7 hb)")
          .negated("no_cycles", &O::limit_cycles, "Hopf points only (Table 2)")
          .negated("no_reduced", &O::reduced_too, "do not add the reduced chain's cycles for comparison");
  return k;
}

const Keywords<ReportOptions>& report_keywords() {
  using O = ReportOptions;
  static const auto k =
      Keywords<O>("report", [] { return O{}; })
          .custom(
              "out", "str or os.PathLike", "", "output directory (created)",
              [](const O&) { return py::object(py::none()); },
              [](O& o, py::handle v) {
                o.directory = py::module_::import("os").attr("fspath")(v).cast<std::string>();
              })
          .required()
          .field("fast", &O::fast, "", "coarse grids and short runs (a check of the pipeline, seconds rather than minutes)")
          .field("mu_factor", &O::factor, "-", "cycles at F times the Hopf value (the paper: 1.1)")
          .field("parameter", &O::parameter, "", "the bifurcation parameter")
          .field("pressures", &O::pressures, "Pa", "pressures of Table 2 and Figs 21-22")
          .negated("no_branch", &O::branch, "skip the limit-cycle branch continuation")
          .negated("no_plot", &O::plot, "write the data and summary.json only (no Python)")
          .field("python", &O::python, "", "Python interpreter with matplotlib")
          .field("script", &O::script, "", "plotting script (empty: the bundled make_report.py)")
          .field("threads", &O::threads, "", "worker threads of the stability maps (0: all cores)")
          .field("quiet", &O::quiet, "", "the plotting script prints nothing (the CLI's -q)");
  return k;
}

/// The linear path and an FE model's reduction of a command (docs/fe-models.md), given
/// to the library's run_* functions (whirl/commands.hpp) as the CLI gives its options.
struct PathChoice {
  LinearPath path;
  ReductionOptions reduction;
  bool reduce = false;  ///< hopf: `modes` given (limit_cycle, branch and study reduce on the sparse path)
  std::vector<std::string> record_dofs;  ///< simulate on the sparse path: the DOFs recorded
};

/// Which reduction keywords a command has besides the linear path's.
enum class Reducing { No, Optional, Always };

/// linear_solver, band_max_hz, band_shifts and, when `reducing`, modes and static_modes:
/// the CLI's --linear-solver, --band-max-hz, --band-shifts, --modes, --static-modes.
Keywords<PathChoice> make_path_keywords(const std::string& command, Reducing reducing) {
  using P = PathChoice;
  Keywords<P> k(command, [] { return P{}; });
  k.custom(
       "linear_solver", "str", "",
       "'dense' (Eigen, small lumped models) or 'sparse' (UMFPACK LU + Spectra shift-invert Arnoldi); 'auto': sparse "
       "for a model with [matrices] (docs/fe-models.md)",
       [](const P& p) { return py::cast(p.path.solver); },
       [command](P& p, py::handle v) {
         p.path.solver = v.cast<std::string>();
         if (p.path.solver != "auto" && p.path.solver != "dense" && p.path.solver != "sparse")
           throw py::value_error(command + "(): linear_solver must be 'auto', 'dense' or 'sparse', got '" +
                                 p.path.solver + "'");
       })
      .custom(
          "band_max_hz", "float", "Hz",
          "sparse path: eigenvalues searched in 0 to this frequency; with a reduction, its Hopf search keeps to it "
          "too (else it takes every mode)",
          [](const P& p) { return py::cast(p.path.band.max_hz); },
          [](P& p, py::handle v) {
            p.path.band.max_hz = v.cast<double>();
            p.path.band_given = true;
          })
      .custom(
          "band_shifts", "int", "", "sparse path: shifts of the Arnoldi search, each over an equal share of the band (the lowest real, the others complex; one suits a band of a few tens of modes)",
          [](const P& p) { return py::cast(p.path.band.shifts); },
          [](P& p, py::handle v) { p.path.band.shifts = v.cast<int>(); });
  if (reducing == Reducing::Optional)
    k.custom(
        "modes", "int or None", "",
        "FE model: the Hopf point of its reduction to this many modes (dense), instead of the full model's",
        [](const P&) { return py::object(py::none()); },
        [](P& p, py::handle v) {
          p.reduce = !v.is_none();
          if (p.reduce) p.reduction.modes = v.cast<int>();
        });
  if (reducing == Reducing::Always)
    k.field("modes", &P::reduction, &ReductionOptions::modes, "", "FE model: normal modes of the reduction");
  if (reducing != Reducing::No)
    k.field("static_modes", &P::reduction, &ReductionOptions::static_modes, "",
            "FE model: add the contact pairs' static residual modes");
  return k;
}

/// The path keywords of `command` (one table per command, for its messages).
const Keywords<PathChoice>& path_keywords(const std::string& command) {
  static const std::map<std::string, Keywords<PathChoice>> tables = [] {
    std::map<std::string, Keywords<PathChoice>> t;
    for (const char* c : {"equilibrium", "eigen", "sweep", "map"}) t.emplace(c, make_path_keywords(c, Reducing::No));
    t.emplace("simulate", make_path_keywords("simulate", Reducing::No)
                              .field("dofs", &PathChoice::record_dofs, "",
                                     "sparse path: the DOFs recorded and reported (default: those of the contact "
                                     "pairs and the largest component of the least stable mode); the dense path "
                                     "records every DOF"));
    t.emplace("hopf", make_path_keywords("hopf", Reducing::Optional));
    for (const char* c : {"limit_cycle", "branch", "study"}) t.emplace(c, make_path_keywords(c, Reducing::Always));
    return t;
  }();
  return tables.at(command);
}

// ------------------------------------------------------------------ running a command

/// The model argument: a Model, or a name / path for load_model (the CLI's --model).
Model to_model(py::handle model) {
  if (py::isinstance<Model>(model)) return model.cast<Model>();
  if (py::isinstance<py::str>(model) || py::hasattr(model, "__fspath__"))
    return load_model(py::module_::import("os").attr("fspath")(model).cast<std::string>());
  throw py::type_error("model must be a whirl.Model, a bundled model name or a model file path, got " +
                       py::str(py::type::handle_of(model).attr("__name__")).cast<std::string>());
}

/// How a command attaches the session's progress callbacks to its options
/// (nullptr: the command has no progress keyword).
template <class O>
using Attach = void (*)(O&, Session&);

/// One command: `raise_on_failure` and `progress` (when `attach`) are taken from
/// `kwargs`, then the path keywords (when `path`), the rest are the command's keywords;
/// `compute(model, options, path choice)` runs the library with the GIL released and
/// returns the Run (pure C++), `after` (optional) sees it with the GIL held (warnings).
/// Library exceptions are translated as the CLI classifies them; a failed status raises
/// when raise_on_failure.
template <class O, class Compute>
py::object run_command(const char* name, py::handle model_arg, py::kwargs& kwargs, const Keywords<O>& keywords,
                       const Keywords<PathChoice>* path, Attach<O> attach, Compute compute,
                       void (*after)(const decltype(compute(std::declval<const Model&>(), std::declval<const O&>(),
                                                            std::declval<const PathChoice&>()))&) = nullptr) {
  bool raise_on_failure = true;
  if (kwargs.contains("raise_on_failure")) raise_on_failure = kwargs.attr("pop")("raise_on_failure").cast<bool>();
  auto callable = [&](const char* keyword, bool has) {
    py::object f = has ? kwargs.attr("pop")(keyword, py::none()) : py::none();
    if (!f.is_none() && !PyCallable_Check(f.ptr()))
      throw py::type_error(std::string(name) + "(): " + keyword + " must be callable or None");
    return f;
  };
  py::object progress = callable("progress", attach != nullptr), stage = callable("stage", path != nullptr);
  PathChoice choice = path ? path->take(kwargs) : PathChoice{};
  O options = keywords.parse(kwargs);
  const Model model = to_model(model_arg);
  Session session{progress, stage};
  if (attach) attach(options, session);
  // The long stages of a sparse run ("band: shift 1/1 for 0-10000 Hz", seconds apart at 10^4
  // DOFs, the lines the CLI prints on stderr) go to `stage`, with a check for Ctrl-C.
  if (path) choice.path.band.stage = session.callback<const std::string&>(Relay::Stage);
  auto run = [&] {
    try {
      return session.run([&] { return compute(model, options, choice); });
    } catch (const py::error_already_set&) {
      throw;
    } catch (...) {
      raise_library_exception();
    }
  }();
  if (after) after(run);
  const Status status = run.status;
  const std::string message = run.message;
  py::object out = py::cast(std::move(run));
  if (raise_on_failure) raise_for_status(status, message, out);
  return out;
}

/// The CLI arguments selecting `model` (--model unless the bundled default, --set for
/// every override), recorded by the report next to each data file.
std::vector<std::string> model_arguments(const Model& model) {
  std::vector<std::string> out;
  bool is_default = false;
  try {
    is_default = find_model(kDefaultModel).string() == model.origin();
  } catch (const ModelError&) {
  }
  if (!is_default) out = {"--model", model.origin()};
  for (const auto& [name, value] : model.overrides()) {
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof buf, value).ptr;
    out.push_back("--set");
    out.push_back(name + "=" + std::string(buf, end));
  }
  return out;
}

// ------------------------------------------------------------------ the commands

/// The options of a command without options (equilibrium, eigen).
struct NoOptions {};

const Keywords<NoOptions>& no_keywords(const char* command) {
  static const auto equilibrium = Keywords<NoOptions>("equilibrium", [] { return NoOptions{}; });
  static const auto eigen = Keywords<NoOptions>("eigen", [] { return NoOptions{}; });
  return std::string_view(command) == "eigen" ? eigen : equilibrium;
}

void warn_cycle(const LimitCycleRun& r) {
  for (const auto& w : r.diagnostics.warnings) warn_accuracy(w);
}

void warn_simulation(const SimulationRun& r) {
  if (!r.contact_lost) return;
  std::ostringstream os;  // the CLI's warning, word for word
  os << "the discs separate on the cycle (min contact stress " << r.min_contact_stress_pa
     << " Pa); the model assumes permanent contact";
  warn_accuracy(os.str());
}

py::object equilibrium(py::handle m, py::kwargs kw) {
  return run_command<NoOptions>(
      "equilibrium", m, kw, no_keywords("equilibrium"), &path_keywords("equilibrium"), nullptr,
      [](const Model& model, const NoOptions&, const PathChoice& p) { return EquilibriumRun(run_equilibrium(model, p.path), model); });
}

py::object eigen(py::handle m, py::kwargs kw) {
  return run_command<NoOptions>(
      "eigen", m, kw, no_keywords("eigen"), &path_keywords("eigen"), nullptr,
      [](const Model& model, const NoOptions&, const PathChoice& p) { return EigenRun(run_eigen(model, p.path), model); });
}

py::object sweep(py::handle m, py::kwargs kw) {
  return run_command<SweepOptions>(
      "sweep", m, kw, sweep_keywords(), &path_keywords("sweep"),
      [](SweepOptions& o, Session& s) { o.progress = s.callback<int, int>(); },
      [](const Model& model, const SweepOptions& o, const PathChoice& p) { return SweepRun(run_sweep(model, o, p.path), model); });
}

py::object hopf(py::handle m, py::kwargs kw) {
  return run_command<HopfOptions>(
      "hopf", m, kw, hopf_keywords(), &path_keywords("hopf"), nullptr,
      [](const Model& model, const HopfOptions& o, const PathChoice& p) {
        return HopfRun(run_hopf(model, o, p.path, p.reduce ? std::optional(p.reduction) : std::nullopt), model);
      });
}

py::object hopf_curve(py::handle m, py::kwargs kw) {
  return run_command<HopfCurveOptions>("hopf_curve", m, kw, hopf_curve_keywords(), nullptr, nullptr,
                                       [](const Model& model, const HopfCurveOptions& o, const PathChoice&) {
                                         return HopfCurveRun(whirl::hopf_curve(model, o), model);
                                       });
}

py::object stability_map(py::handle m, py::kwargs kw) {
  return run_command<MapOptions>(
      "map", m, kw, map_keywords(), &path_keywords("map"),
      [](MapOptions& o, Session& s) { o.progress = s.callback<int, int>(); },
      [](const Model& model, const MapOptions& o, const PathChoice& p) { return MapRun(run_map(model, o, p.path), model); });
}

py::object simulate(py::handle m, py::kwargs kw) {
  return run_command<SimulationOptions>(
      "simulate", m, kw, simulate_keywords(), &path_keywords("simulate"),
      [](SimulationOptions& o, Session& s) { o.integration.progress = s.callback<double, double>(); },
      [](const Model& model, const SimulationOptions& o, const PathChoice& p) {
        return SimulationRun(run_simulate(model, o, p.path, p.record_dofs), model);
      },
      &warn_simulation);
}

py::object limit_cycle(py::handle m, py::kwargs kw) {
  return run_command<LimitCycleOptions>(
      "limit_cycle", m, kw, limit_cycle_keywords(), &path_keywords("limit_cycle"), nullptr,
      [](const Model& model, const LimitCycleOptions& o, const PathChoice& p) {
        return LimitCycleRun(run_limit_cycle(model, o, p.path, p.reduction), model);
      },
      &warn_cycle);
}

py::object branch(py::handle m, py::kwargs kw) {
  return run_command<ContinuationOptions>(
      "branch", m, kw, branch_keywords(), &path_keywords("branch"),
      [](ContinuationOptions& o, Session& s) {
        o.progress = s.callback<const BranchPoint&>();
        o.check_integration.progress = s.callback<double, double>(Relay::None);  // Ctrl-C only
      },
      [](const Model& model, const ContinuationOptions& o, const PathChoice& p) {
        return BranchRun(run_branch(model, o, p.path, p.reduction), model);
      });
}

py::object study(py::handle m, py::kwargs kw) {
  return run_command<StudyOptions>(
      "study", m, kw, study_keywords(), &path_keywords("study"),
      [](StudyOptions& o, Session& s) { o.progress = s.callback<int, int>(); },
      [](const Model& model, const StudyOptions& o, const PathChoice& p) {
        return StudyRun(run_study(model, o, p.path, p.reduction), model);
      });
}

py::object report(py::handle m, py::kwargs kw) {
  return run_command<ReportOptions>(
      "report", m, kw, report_keywords(), nullptr,
      [](ReportOptions& o, Session& s) { o.progress = s.callback<const std::string&, int, int>(); },
      [](const Model& model, const ReportOptions& o, const PathChoice&) {
        ReportOptions with_model = o;
        with_model.model_arguments = model_arguments(model);
        return ReportRun(write_report(model, with_model), model);
      });
}

// ------------------------------------------------------------------ registration

using Function = py::object (*)(py::handle, py::kwargs);

/// What whirl/__init__.py needs to build the public function `name`.
struct Command {
  const char* name;
  const char* cli;
  Function function;
  const char* summary;
  const char* progress;  ///< what the progress callable receives; nullptr: no progress keyword
  const char* returns;
  py::list keywords;
  std::string keyword_doc;
  bool path;  ///< the path keywords and `stage`
};

/// A command with keywords `k` (none: no_keywords) and the path keywords of `name` when `path`.
template <class O>
Command make(const char* name, const char* cli, Function f, const char* summary, const char* progress,
             const char* returns, const Keywords<O>& k, bool path = false) {
  Command c{name, cli, f, summary, progress, returns, k.describe(), k.doc(), path};
  if (path) {
    for (auto item : path_keywords(name).describe()) c.keywords.append(item);
    c.keyword_doc += path_keywords(name).doc();
  }
  return c;
}

std::vector<Command> commands() {
  return {
      make("equilibrium", "equilibrium", equilibrium,
           "Static equilibrium under the static loads (Newton with line search and load stepping; paper eq. 14).",
           nullptr, "EquilibriumResult", no_keywords("equilibrium"), true),
      make("eigen", "eigen", eigen,
           "Complex eigenvalues and modes of the state matrix at the equilibrium (paper eqs. 15-28).", nullptr,
           "StabilityResult", no_keywords("eigen"), true),
      make("sweep", "sweep", sweep, "Eigenvalues versus one parameter, modes tracked by MAC (paper Figs 3-5).",
           "(done, total): parameter values done", "SweepResult", sweep_keywords(), true),
      make("hopf", "hopf", hopf,
           "The Hopf point of the equilibrium in one parameter: scan of full spectra, Brent and Newton on the crossing "
           "eigenvalue; transversality, direction, margin, critical mode (eq. 29, Table 2).",
           nullptr, "HopfResult", hopf_keywords(), true),
      make("hopf_curve", "hopf-curve", hopf_curve,
           "The Hopf point followed in a second parameter, with its first Lyapunov coefficient and the generalised "
           "Hopf (Bautin) points where the Hopf bifurcation turns subcritical.",
           nullptr, "HopfCurveResult", hopf_curve_keywords()),
      make("map", "map", stability_map,
           "Two-parameter stability map and the Hopf boundary traced by pseudo-arclength continuation (Figs 6-10).",
           "(done, total): grid rows done, called from the map's worker threads", "StabilityMap", map_keywords(), true),
      make("simulate", "simulate", simulate,
           "Full non-linear time integration to a settled limit cycle (the reference; Figs 11-12).",
           "(t_s, t_end_s): model time reached, every 0.25 s of wall time", "SimulationResult", simulate_keywords(), true),
      make("limit_cycle", "limit-cycle", limit_cycle,
           "Limit cycle near the Hopf point: full-system harmonic balance ('hb') or the paper's reduced chain "
           "('reduced': centre manifold, SOD Pade, AFT; Figs 13-20, Table 1).",
           nullptr, "LimitCycleResult", limit_cycle_keywords(), true),
      make("branch", "branch", branch,
           "The limit-cycle branch from the Hopf point (full-system HB, pseudo-arclength) with Floquet stability, its "
           "folds, period doublings and Neimark-Sacker points, checked against time integration.",
           "(point): each accepted BranchPoint", "BranchResult", branch_keywords(), true),
      make("study", "study", study,
           "Parametric study: the Hopf point and the limit cycle for each value of a parameter (Table 2, Figs 21-22).",
           "(done, total): values done", "StudyResult", study_keywords(), true),
      make("report", "report", report,
           "Every figure of the paper for a model: CSV data, summary.json, PNG figures (matplotlib) and index.html.",
           "(stage, done, total): each stage's progress in its own units", "ReportResult", report_keywords()),
  };
}

std::string docstring(const Command& c) {
  std::string doc = std::string(c.summary) + "\n\nThe CLI's `whirl " + c.cli + "`; keywords are its options (dashes "
                    "to underscores), with its defaults; units in brackets, SI.\n\nParameters\n----------\n" +
                    kModelDoc + c.keyword_doc;
  if (c.progress)
    doc += std::string("progress : callable, optional\n    called as progress") + c.progress +
           "; an exception it raises (and Ctrl-C) stops the computation and is raised here\n";
  if (c.path)
    doc += "stage : callable, optional\n    called as stage(text) at each long stage of a sparse run (the lines "
           "`whirl` prints on stderr, e.g. 'band: shift 1/1 for 0-10000 Hz'); an exception it raises (and Ctrl-C) "
           "stops the computation and is raised here\n";
  doc += kCommonDoc;
  doc += std::string("\nReturns\n-------\n") + c.returns + "\n    to_dict() gives the CLI's `whirl " + c.cli +
         " --json` object\n";
  return doc;
}

}  // namespace

void bind_commands(py::module_& m) {
  py::dict table;
  py::options options;
  options.disable_function_signatures();  // whirl/__init__.py gives each function its real signature
  for (const auto& c : commands()) {
    const std::string doc = docstring(c);
    m.def(("_" + std::string(c.name)).c_str(), c.function, py::arg("model") = kDefaultModel, doc.c_str());
    table[c.name] =
        py::make_tuple(m.attr(("_" + std::string(c.name)).c_str()), c.keywords, c.progress != nullptr, c.path);
  }
  m.attr("_commands") = table;
}

}  // namespace whirl::python
