// whirl: non-linear stability analysis of friction-induced vibration.
// Every subcommand: --model NAME|FILE, repeated --set name=value, --json.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "cli.hpp"
#include "whirl/version.hpp"

namespace whirl::cli {

int exit_code(Status s) {
  switch (s) {
    case Status::Converged: return kOk;
    case Status::NotFound: return kNotFound;
    case Status::InvalidInput: return kInvalidInput;
    default: return kNotConverged;
  }
}

void Common::add_to(CLI::App& app) {
  app.add_option("--model,-m", model, "bundled model name or path to a model file (.toml)")
      ->capture_default_str();
  app.add_option("--set,-s", set, "override a parameter: name=value (SI units), repeatable");
  app.add_flag("--json", json, "print one JSON object on stdout instead of the text report");
  app.add_flag("--quiet,-q", quiet, "no progress on stderr");
}

Model Common::load() const {
  Model m = load_model(model);
  for (const auto& s : set) m.set_from_string(s);
  return m;
}

void print_json(const Json& j) { std::cout << j.dump(2) << std::endl; }

std::ofstream open_csv(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument("cannot write '" + path + "'");
  out.precision(12);
  return out;
}

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}

void Progress::operator()(double done, double total) {
  if (!enabled_ || total <= 0) return;
  const double fraction = std::min(1.0, done / total);
  if (tty_) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if (now - last_print_ < 0.1 && fraction < 1.0) return;
    last_print_ = now;
    std::fprintf(stderr, "\r%s: %5.1f %%", label_.c_str(), 100.0 * fraction);
  } else {
    const int decile = static_cast<int>(std::floor(10.0 * fraction));
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d %%\n", label_.c_str(), 10 * decile);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace whirl::cli

int main(int argc, char** argv) {
  using namespace whirl::cli;
  CLI::App app{"whirl: non-linear stability analysis of friction-induced vibration (brake whirl and squeal).\n"
               "Default model: the bundled 15-DOF brake 'brake-sinou2004'. SI units throughout."};
  app.set_version_flag("--version", std::string("whirl ") + whirl::version());
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, Runner>> commands;
  register_linear_commands(app, commands);
  register_nonlinear_commands(app, commands);
  register_report_command(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "whirl: %s\n", e.what());
    return kInvalidInput;
  }
  for (auto& [sub, run] : commands) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const whirl::ModelError& e) {
      std::fprintf(stderr, "whirl %s: %s\n", sub->get_name().c_str(), e.what());
      return kInvalidInput;
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "whirl %s: %s\n", sub->get_name().c_str(), e.what());
      return kInvalidInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "whirl %s: %s\n", sub->get_name().c_str(), e.what());
      return kNotConverged;
    }
  }
  return kInvalidInput;
}
