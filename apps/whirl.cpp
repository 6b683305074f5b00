// whirl: non-linear stability analysis of friction-induced vibration.
// Every subcommand: --model NAME|FILE, repeated --set name=value, --json.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "whirl/heap.hpp"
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

void PathOptions::add_to(CLI::App& app) {
  app.add_option("--linear-solver", path.solver,
                 "dense (Eigen, small lumped models) or sparse (UMFPACK LU + Spectra shift-invert Arnoldi); auto: sparse "
                 "for a model with [matrices] (docs/fe-models.md)")
      ->check(CLI::IsMember({"auto", "dense", "sparse"}))
      ->capture_default_str();
  app.add_option("--band-max-hz", path.band.max_hz,
                 "sparse path: eigenvalues searched in 0 to this frequency (Hz); with --modes, the reduction's Hopf "
                 "search keeps to it too (else it takes every mode)")
      ->capture_default_str()
      ->each([this](const std::string&) { path.band_given = true; });
  app.add_option("--band-shifts", path.band.shifts, "sparse path: shifts of the Arnoldi search, each over an equal share of the band (the lowest real, the others complex; one suits a band of a few tens of modes)")
      ->capture_default_str();
}

LinearPath PathOptions::staged(const Common& common) const {
  LinearPath p = path;
  if (!common.quiet) p.band.stage = [](const std::string& line) { std::fprintf(stderr, "whirl: %s\n", line.c_str()); };
  return p;
}

std::string reduced_model_line(const Model& full, const Reduction& reduction) {
  return "model " + full.name() + " (" + std::to_string(full.dof_count()) + " DOFs), reduced to " +
         std::to_string(reduction.size()) + " coordinates (" + std::to_string(reduction.modes) + " modes, the static shape, " +
         std::to_string(reduction.static_modes) + " contact residual modes; docs/fe-models.md)";
}

void print_json(const Json& j) {
  std::cout << j.dump(2) << std::endl;
  if (!std::cout) throw EnvironmentError("cannot write the JSON output to stdout");
}

OutputFile::OutputFile(const std::string& path, int precision) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool in_place = fs::exists(path_, ec) && !fs::is_regular_file(path_, ec);  // a device or a pipe
  if (!in_place) {
    // A unique sibling (pid and address): renaming within one folder is atomic.
    temporary_ = path_;
    temporary_ += ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
  }
  open(in_place ? path_ : temporary_);
  if (!is_open()) throw EnvironmentError("cannot write '" + path + "'");
  this->precision(precision);
}

OutputFile::~OutputFile() {
  if (temporary_.empty()) return;
  close();
  std::error_code ec;
  std::filesystem::remove(temporary_, ec);  // not committed: leave nothing behind
}

void OutputFile::commit() {
  flush();
  const bool written = good();
  close();
  if (!written || fail()) throw EnvironmentError("writing '" + path_.string() + "' failed (disk full?); nothing written");
  if (temporary_.empty()) return;
  std::error_code ec;
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) throw EnvironmentError("cannot rename the written data onto '" + path_.string() + "': " + ec.message());
  temporary_.clear();
}

void check_writable(const std::filesystem::path& path, bool directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target = path.empty() ? fs::path(".") : path;
  if (fs::exists(target, ec)) {
    if (directory != fs::is_directory(target, ec))
      throw EnvironmentError("'" + path.string() + "' exists and is " + (directory ? "not a folder" : "a folder"));
    if (access(target.c_str(), W_OK) != 0) throw EnvironmentError("'" + path.string() + "' is not writable");
    return;
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    if (directory) return check_writable(parent, true);  // create_directories makes the missing folders
    throw EnvironmentError("cannot write '" + path.string() + "': no folder '" + parent.string() + "'");
  }
  if (access(parent.c_str(), W_OK) != 0)
    throw EnvironmentError("cannot write '" + path.string() + "': the folder '" + parent.string() + "' is not writable");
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

/// --time-limit: a watchdog that ends the process (exit kTimeLimit, nothing renamed
/// into place, so no partial output) unless the run finishes first.
class Watchdog {
 public:
  Watchdog(double seconds, std::string command) {
    if (!(seconds > 0.0)) return;
    thread_ = std::thread([this, seconds, command = std::move(command)] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (done_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) return;
      std::fprintf(stderr, "whirl %s: time limit of %g s reached: stopped, no result written\n", command.c_str(), seconds);
      std::fflush(stderr);
      std::_Exit(kTimeLimit);
    });
  }
  ~Watchdog() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_one();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace whirl::cli

int main(int argc, char** argv) {
  using namespace whirl::cli;
  whirl::keep_large_blocks_in_heap();
  CLI::App app{"whirl: non-linear stability analysis of friction-induced vibration (brake whirl and squeal).\n"
               "Default model: the bundled 15-DOF brake 'brake-sinou2004'. SI units throughout."};
  app.set_version_flag("--version", std::string("whirl ") + whirl::version());
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, Runner>> commands;
  register_linear_commands(app, commands);
  register_nonlinear_commands(app, commands);
  register_report_command(app, commands);
  register_models_command(app, commands);
  double time_limit = 0.0;
  for (auto& [sub, run] : commands)
    sub->add_option("--time-limit", time_limit, "stop after this many seconds of wall time (exit 7, nothing written)")
        ->check(CLI::NonNegativeNumber);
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
    const std::string name = sub->get_name();
    auto fail = [&](const std::exception& e, int code) {
      std::fprintf(stderr, "whirl %s: %s\n", name.c_str(), e.what());
      return code;
    };
    try {
      // Outputs that cannot be written are found before any computation.
      for (const CLI::Option* opt : sub->get_options())
        if (opt->count() && (opt->check_lname("out") || opt->check_lname("boundary-out")))
          check_writable(opt->as<std::string>(), name == "report");
      const Watchdog watchdog(time_limit, name);
      return run();
    } catch (const whirl::ModelError& e) {  // exceptions by meaning: README "exit codes"
      return fail(e, kInvalidInput);
    } catch (const std::invalid_argument& e) {
      return fail(e, kInvalidInput);
    } catch (const whirl::EnvironmentError& e) {
      return fail(e, kEnvironment);
    } catch (const std::filesystem::filesystem_error& e) {
      return fail(e, kEnvironment);
    } catch (const std::bad_alloc& e) {
      return fail(e, kEnvironment);
    } catch (const std::exception& e) {
      return fail(e, kNotConverged);
    }
  }
  return kInvalidInput;
}
