// whirl equilibrium | eigen | sweep | hopf | map: the linear part of the pipeline.

#include <cmath>
#include <complex>
#include <iomanip>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "cli.hpp"
#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/hopf.hpp"
#include "whirl/hopf_curve.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/map.hpp"
#include "whirl/modal_reduction.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl::cli {
namespace {

void add_equilibrium(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("equilibrium", "static equilibrium under the static loads (docs/method.md section 2)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, path] {
    const Model model = c->load();
    const EquilibriumOnPath eq = run_equilibrium(model, path->path);
    if (c->json) {
      print_json(to_json(eq, model));
    } else if (eq.sparse) {
      std::cout << "model " << model.name() << '\n' << path->path.describe(model) << '\n' << to_json(eq, model).dump(2) << '\n';
    } else {
      const MechanicalSystem& s = *eq.dense;
      std::cout << "model " << model.name() << '\n' << eq.report(s);
      if (s.has_contact())
        std::cout << "  contact stress over the annulus: min " << s.min_contact_stress(eq.q) << " Pa, mean "
                  << s.mean_contact_stress(eq.q) << " Pa\n";
    }
    if (!eq.ok()) std::cerr << "whirl equilibrium: " << eq.message << '\n';
    return exit_code(eq.status);
  });
}

void add_eigen(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("eigen", "complex eigenvalues and modes at the equilibrium (docs/method.md section 3)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto count = std::make_shared<std::size_t>(0);
  sub->add_option("--modes", *count, "print only the N lowest modes (0: all)");
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, count, path] {
    const Model model = c->load();
    const EigenOnPath r = run_eigen(model, path->staged(*c));
    if (c->json) print_json(to_json(r, model));
    else if (r.sparse) std::cout << "model " << model.name() << '\n' << path->path.describe(model) << '\n' << r.report(*count);
    else std::cout << "model " << model.name() << '\n' << r.report(*count);
    if (r.sparse && r.status != Status::Converged) std::cerr << "whirl eigen: " << r.message << '\n';
    return exit_code(r.status);
  });
}

void add_sweep(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("sweep", "eigenvalues versus one parameter with mode tracking (paper Figs 3-5)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<SweepOptions>();
  o->from = 0.0;
  o->to = 0.8;
  auto out = std::make_shared<std::string>();
  sub->add_option("--parameter,-p", o->parameter, "parameter to sweep")->capture_default_str();
  sub->add_option("--from", o->from, "first value")->capture_default_str();
  sub->add_option("--to", o->to, "last value")->capture_default_str();
  sub->add_option("--steps", o->steps, "number of values")->capture_default_str();
  sub->add_option("--out,-o", *out, "CSV file: one row per (value, branch): real part, imaginary part, frequency");
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, o, out, path] {
    const Model model = c->load();
    Progress progress("sweep", !c->quiet);
    SweepOptions options = *o;
    options.progress = [&](int done, int total) { progress(done, total); };
    const OnPath<SweepResult> r = run_sweep(model, options, path->path);
    progress.finish();
    if (!out->empty()) {
      OutputFile f(*out);
      f << r.parameter << ",branch,real_part_1_s,imag_rad_s,frequency_hz,dominant_dofs\n";
      for (std::size_t k = 0; k < r.values.size(); ++k)
        for (std::size_t b = 0; b < r.branches(); ++b) {
          const auto l = r.eigenvalues[k][b];
          std::string names;
          for (const auto& d : r.branch_dofs[b]) names += (names.empty() ? "" : "+") + d;
          f << r.values[k] << ',' << b + 1 << ',';
          if (std::isnan(l.real())) f << ",,";  // no mode of the branch at this value: empty, never a number
          else f << l.real() << ',' << l.imag() << ',' << std::abs(l.imag()) / (2 * std::numbers::pi);
          f << ',' << names << '\n';
        }
      f.commit();
    }
    if (c->json) {
      print_json(to_json(r, model));
    } else {
      if (r.path.sparse) std::cout << path->path.describe(model) << '\n';
      std::cout << r.message << '\n';
      if (r.status == Status::Converged) {
        std::cout << "  branch  dominant DOFs      " << std::setw(12) << "f(first) Hz" << std::setw(14)
                  << "f(last) Hz" << std::setw(16) << "max real part" << '\n';
        for (std::size_t b = 0; b < r.branches(); ++b) {
          double smax = -1e300;
          for (const auto& row : r.eigenvalues) smax = std::max(smax, row[b].real());
          std::string names;
          for (const auto& d : r.branch_dofs[b]) names += (names.empty() ? "" : "+") + d;
          const double last = std::abs(r.eigenvalues.back()[b].imag()) / (2 * std::numbers::pi);
          std::cout << "  " << std::setw(6) << b + 1 << "  " << std::left << std::setw(18) << names << std::right
                    << std::fixed << std::setprecision(2) << std::setw(12)
                    << std::abs(r.eigenvalues.front()[b].imag()) / (2 * std::numbers::pi) << std::setw(14);
          if (std::isnan(last)) std::cout << "-";  // the branch has no mode at the last value (sparse band)
          else std::cout << last;
          std::cout << std::scientific << std::setprecision(3) << std::setw(16) << smax
                    << (smax > 0 ? "  becomes unstable" : "") << '\n';
        }
        if (!out->empty()) std::cout << "branches written to " << *out << '\n';
      }
    }
    if (r.status != Status::Converged) std::cerr << "whirl sweep: " << r.message << '\n';
    return exit_code(r.status);
  });
}

void add_hopf(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("hopf", "Hopf bifurcation of the equilibrium in one parameter (docs/method.md section 4)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<HopfOptions>();
  auto from = std::make_shared<double>(), to = std::make_shared<double>();
  sub->add_option("--parameter,-p", o->parameter, "parameter to vary")->capture_default_str();
  auto* f = sub->add_option("--from", *from, "start of the search range (default: 0.05 for mu, value/2 otherwise)");
  auto* t = sub->add_option("--to", *to, "end of the search range (default: 1.5 for mu, 2 value otherwise)");
  sub->add_option("--scan-steps", o->scan_steps, "bracketing scan points")->capture_default_str();
  sub->add_option("--refinement", o->refinement,
                  "FE model: refine the crossing by Newton's method from the reduction's prediction, or by a bracket "
                  "and Brent's method (docs/fe-models.md \"Sparse path\")")
      ->check(CLI::IsMember({"newton", "brent"}))
      ->capture_default_str();
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  auto ro = std::make_shared<ReductionOptions>();
  auto* modes = sub->add_option("--modes", ro->modes,
                                "FE model: the Hopf point of its reduction to this many modes (dense), instead of the "
                                "full model's (docs/fe-models.md \"Reduction\")");
  sub->add_flag("--static-modes", ro->static_modes, "with --modes: add the contact pairs' static residual modes");
  commands.emplace_back(sub, [c, o, from, to, f, t, path, ro, modes] {
    const Model full = c->load();
    HopfOptions options = *o;
    if (f->count()) options.from = *from;
    if (t->count()) options.to = *to;
    const HopfOnPath h = run_hopf(full, options, path->staged(*c), modes->count() ? std::optional(*ro) : std::nullopt);
    if (c->json) print_json(to_json(h, full));
    else if (h.ok() && h.reduction)
      std::cout << reduced_model_line(full, *h.reduction) << "; its Hopf point, on the dense path:\n" << h.report();
    else if (h.ok())
      std::cout << "model " << full.name() << '\n' << path->path.describe(full) << '\n' << h.report();
    if (!h.ok()) std::cerr << "whirl hopf: " << h.message << '\n';
    return exit_code(h.status);
  });
}

void add_hopf_curve(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("hopf-curve", "the Hopf point followed in a second parameter, with its first Lyapunov "
                                               "coefficient and the generalised Hopf points (docs/method.md)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<HopfCurveOptions>();
  auto from = std::make_shared<double>(), to = std::make_shared<double>();
  auto out = std::make_shared<std::string>();
  sub->add_option("--parameter,-p", o->parameter, "the parameter of the Hopf point")->capture_default_str();
  sub->add_option("--along", o->along, "the second parameter, followed from --from to --to")->capture_default_str();
  sub->add_option("--from", o->from, "first value of the second parameter (SI)")->capture_default_str();
  sub->add_option("--to", o->to, "last value of the second parameter (SI)")->capture_default_str();
  sub->add_option("--steps", o->steps, "equally spaced values of the second parameter")->capture_default_str();
  auto* pf = sub->add_option("--p-from", *from, "start of the Hopf search range in the first parameter");
  auto* pt = sub->add_option("--p-to", *to, "end of the Hopf search range in the first parameter");
  sub->add_option("--out,-o", *out, "CSV: one row per value of the second parameter");
  commands.emplace_back(sub, [c, o, from, to, pf, pt, out] {
    const Model model = c->load();
    HopfCurveOptions options = *o;
    if (pf->count()) options.hopf.from = *from;
    if (pt->count()) options.hopf.to = *to;
    const HopfCurveResult r = hopf_curve(model, options);
    if (!out->empty()) {
      OutputFile f(*out);
      f << options.along << ',' << options.parameter << "0,frequency_hz,lyapunov_coefficient,criticality,status\n";
      for (const auto& p : r.points) {
        f << p.along << ',';
        if (p.lyapunov) f << p.critical_value << ',' << p.frequency_hz << ',' << p.lyapunov->l1 << ',' << p.criticality;
        else f << ",,,";
        f << ',' << to_string(p.status) << '\n';
      }
      f.commit();
    }
    if (c->json) print_json(to_json(r, model));
    else std::cout << "model " << model.name() << '\n' << r.report();
    if (!r.ok()) std::cerr << "whirl hopf-curve: " << r.message << '\n';
    return exit_code(r.status);
  });
}

void add_map(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("map", "two-parameter stability map and its Hopf boundary (paper Figs 6-10)");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<MapOptions>();
  auto out = std::make_shared<std::string>(), boundary = std::make_shared<std::string>();
  sub->add_option("--x", o->x_parameter, "first parameter (horizontal axis)")->capture_default_str();
  sub->add_option("--y", o->y_parameter, "second parameter (vertical axis)")->capture_default_str();
  sub->add_option("--x-from", o->x_from)->capture_default_str();
  sub->add_option("--x-to", o->x_to)->capture_default_str();
  sub->add_option("--y-from", o->y_from)->capture_default_str();
  sub->add_option("--y-to", o->y_to)->capture_default_str();
  sub->add_option("--x-steps", o->x_steps)->capture_default_str();
  sub->add_option("--y-steps", o->y_steps)->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads (0: all cores)")->capture_default_str();
  sub->add_flag("!--no-boundary", o->trace_boundary, "do not trace the Hopf curve");
  sub->add_option("--out,-o", *out, "CSV file of the grid: x, y, max real part, frequency of the least stable mode");
  sub->add_option("--boundary-out", *boundary, "CSV file of the traced stability boundary");
  sub->add_flag("--nonlinear", o->nonlinear,
                "add the fold-of-cycles curve (the non-linear stability boundary past the generalised Hopf "
                "point, docs/method.md) and the bistable region");
  sub->add_option("--harmonics", o->harmonics, "H of the harmonic balance of the fold of cycles")
      ->capture_default_str();
  auto path = std::make_shared<PathOptions>();
  path->add_to(*sub);
  commands.emplace_back(sub, [c, o, out, boundary, path] {
    const Model model = c->load();
    Progress progress("map", !c->quiet);
    MapOptions options = *o;
    options.progress = [&](int done, int total) { progress(done, total); };
    const OnPath<NonlinearMap> nm = run_map(model, options, path->path, [&](double q, double p) {
      if (!c->quiet)
        std::cerr << "fold of cycles: " << options.y_parameter << " = " << q << ", " << options.x_parameter << " = "
                  << p << '\n';
    });
    const bool sparse = nm.path.sparse;
    const StabilityMap& m = nm.map;
    progress.finish();
    if (!out->empty()) {
      OutputFile f(*out);
      // A point without equilibrium (NaN) has empty fields and says so, never "unstable".
      f << m.x_parameter << ',' << m.y_parameter << ",max_real_part_1_s,frequency_hz,stable,status\n";
      for (std::size_t j = 0; j < m.y.size(); ++j)
        for (std::size_t i = 0; i < m.x.size(); ++i) {
          const double s = m.max_real_part(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
          f << m.x[i] << ',' << m.y[j] << ',';
          if (std::isnan(s))
            f << (sparse ? ",,,failed\n" : ",,,no-equilibrium\n");  // sparse: the equilibrium or the band
          else
            f << s << ',' << m.frequency_hz(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) << ','
              << (s < 0 ? 1 : 0) << ",converged\n";
        }
      f.commit();
    }
    if (!boundary->empty()) {
      OutputFile f(*boundary);
      f << "branch," << m.x_parameter << ',' << m.y_parameter << ",frequency_hz\n";
      for (std::size_t b = 0; b < m.boundary.size(); ++b)
        for (const auto& p : m.boundary[b]) f << b + 1 << ',' << p.x << ',' << p.y << ',' << p.frequency_hz << '\n';
      f.commit();
    }
    if (c->json) {
      print_json(to_json(nm, model));
    } else {
      if (sparse) std::cout << path->path.describe(model) << '\n';
      std::cout << m.report() << (nm.folds ? nm.folds->report() : "");
    }
    if (nm.folds && !nm.folds->ok()) std::cerr << "whirl map: fold of cycles: " << nm.folds->message << '\n';
    if (m.failed_points > 0)
      std::cerr << "whirl map: warning: " << m.failed_points << " grid points have no "
                << (sparse ? "result (equilibrium or band)" : "equilibrium") << " (empty in --out, null in --json)\n";
    return exit_code(m.status);
  });
}

}  // namespace

void register_linear_commands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  add_equilibrium(app, commands);
  add_eigen(app, commands);
  add_sweep(app, commands);
  add_hopf(app, commands);
  add_hopf_curve(app, commands);
  add_map(app, commands);
}

}  // namespace whirl::cli
