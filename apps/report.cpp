// whirl report: every figure and table of the paper for one model, as CSV data,
// PNG figures and an index.html (the numerics are in whirl/report.hpp).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include "cli.hpp"
#include "whirl/report.hpp"

namespace whirl::cli {
namespace {

/// Progress of the report's stages on stderr. Two stages can run at once (the
/// time integration runs beside the rest), so one line shows every running stage;
/// it is rewritten in place on a terminal, and otherwise a line is printed when a
/// stage starts, ends, or passes a 25 % mark.
class StagePrinter {
 public:
  explicit StagePrinter(bool enabled) : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}

  void operator()(const std::string& stage, int done, int total) {
    if (!enabled_) return;
    const double fraction = total > 0 ? std::min(1.0, static_cast<double>(done) / total) : 1.0;
    const bool started = running_.find(stage) == running_.end();
    const bool finished = fraction >= 1.0;
    if (finished && started) return;  // a stage's own last report and the end of the stage: print once
    if (finished) {
      running_.erase(stage);
    } else {
      running_[stage] = fraction;
    }
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if (tty_) {
      if (finished) {
        std::fprintf(stderr, "\r\033[Kreport: done %s\n", stage.c_str());
      } else if (started || now - last_print_ >= 0.1) {
        std::string line;
        for (const auto& [s, f] : running_) line += (line.empty() ? "" : " | ") + s + " " + std::to_string(static_cast<int>(100 * f)) + " %";
        std::fprintf(stderr, "\r\033[Kreport: %s", line.c_str());
      } else {
        return;
      }
      last_print_ = now;
    } else {
      const int quarter = static_cast<int>(4 * fraction);
      if (finished) {
        std::fprintf(stderr, "report: done %s\n", stage.c_str());
      } else if (started || quarter != quarters_[stage]) {
        std::fprintf(stderr, "report: %s %d %%\n", stage.c_str(), 25 * quarter);
      }
      quarters_[stage] = quarter;
    }
    std::fflush(stderr);
  }

 private:
  bool enabled_, tty_;
  std::map<std::string, double> running_;
  std::map<std::string, int> quarters_;
  double last_print_ = -1.0;
};

}  // namespace

void register_report_command(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("report",
                                 "run everything for a model and write the paper's figures (PNG, matplotlib), their "
                                 "data (CSV), summary.json and index.html");
  auto c = std::make_shared<Common>();
  c->add_to(*sub);
  auto o = std::make_shared<ReportOptions>();
  sub->add_option("--out,-o", o->directory, "output directory (created)")->required();
  sub->add_flag("--fast", o->fast, "coarse grids and short runs (a check of the pipeline, seconds rather than minutes)");
  sub->add_option("--mu-factor", o->factor, "cycles at F times the Hopf value (the paper: 1.1)")->capture_default_str();
  sub->add_option("--parameter,-p", o->parameter, "the bifurcation parameter")->capture_default_str();
  sub->add_option("--pressures", o->pressures, "pressures of Table 2 and Figs 21-22 (Pa, comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_flag("!--no-branch", o->branch, "skip the limit-cycle branch continuation");
  sub->add_flag("!--no-plot", o->plot, "write the data and summary.json only (no Python)");
  sub->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  sub->add_option("--script", o->script, "plotting script (default: the bundled make_report.py)");
  sub->add_option("--threads", o->threads, "worker threads of the stability maps (0: all cores)")->capture_default_str();
  commands.emplace_back(sub, [c, o] {
    const Model model = c->load();
    ReportOptions options = *o;
    options.quiet = c->quiet;
    // The recorded commands must select the same model.
    if (c->model != kDefaultModel) options.model_arguments = {"--model", c->model};
    for (const auto& s : c->set) {
      options.model_arguments.push_back("--set");
      options.model_arguments.push_back(s);
    }
    auto printer = std::make_shared<StagePrinter>(!c->quiet);
    options.progress = [printer](const std::string& stage, int done, int total) { (*printer)(stage, done, total); };
    const ReportResult r = write_report(model, options);
    if (c->json) {
      print_json(to_json(r, model));
    } else {
      std::cout << "model " << model.name() << '\n' << r.report();
      if (!r.figures.empty()) std::cout << "open " << (r.directory / "index.html").string() << '\n';
    }
    if (!r.ok()) std::cerr << "whirl report: " << r.message << '\n';
    return exit_code(r.status);
  });
}

}  // namespace whirl::cli
