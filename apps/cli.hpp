#pragma once
// Shared plumbing of the `whirl` command line: common options, model loading,
// output (text, --json, CSV), progress on stderr, exit codes. No numerics here.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "whirl/commands.hpp"
#include "whirl/json.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/status.hpp"

namespace whirl::cli {

/// Exit codes: distinct per failure class (STYLE.md: "The CLI maps statuses to distinct exit codes").
enum Exit : int {
  kOk = 0,
  kInvalidInput = 2,   ///< bad option, unknown name, malformed model file
  kNotFound = 3,       ///< no crossing / no cycle in the range asked for
  kNotConverged = 4,   ///< a solver stopped without meeting its tolerances
  kEnvironment = 5,    ///< an output cannot be written, a plotting script or Python package is missing
  kTimeLimit = 7,      ///< --time-limit reached: the run was stopped, nothing was written
};

[[nodiscard]] int exit_code(Status s);

/// Options every command takes.
struct Common {
  std::string model = kDefaultModel;
  std::vector<std::string> set;
  bool json = false;
  bool quiet = false;
  void add_to(CLI::App& app);
  /// The model with every --set applied (throws ModelError / std::invalid_argument).
  [[nodiscard]] Model load() const;
};

/// --linear-solver, --band-max-hz and --band-shifts: the library's LinearPath
/// (whirl/commands.hpp, docs/fe-models.md "Sparse path").
struct PathOptions {
  LinearPath path;
  void add_to(CLI::App& app);
  /// The path with the band's stages told on stderr unless `quiet`.
  [[nodiscard]] LinearPath staged(const Common& common) const;
};

/// Print a JSON document (one object on stdout); EnvironmentError when stdout cannot take it.
void print_json(const Json& j);

/// "model fe-brake (1077 DOFs), reduced to 21 coordinates (20 modes, the static shape, 0
/// contact residual modes; docs/fe-models.md)": the first line of a command run on a reduction.
[[nodiscard]] std::string reduced_model_line(const Model& full, const Reduction& reduction);

/// An output file written whole or not at all: the text goes to a temporary file in the same
/// folder, which commit() checks (every write and the flush: a full disk is an error) and
/// renames onto the path; without commit() the temporary is removed. An existing path that is
/// not a regular file (/dev/stdout, /dev/full) is written in place and checked the same way.
class OutputFile : public std::ofstream {
 public:
  /// Numbers with `precision` significant digits (12: the commands' CSV tables).
  explicit OutputFile(const std::string& path, int precision = 12);  ///< throws EnvironmentError naming the path
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() override;
  void commit();  ///< throws EnvironmentError naming the path
 private:
  std::filesystem::path path_, temporary_;
};
/// Throws EnvironmentError unless `path` can be written: an existing writable file or device,
/// or a new name in an existing writable folder (`directory`: a folder to create or fill).
/// The CLI checks every --out and --boundary-out with it before any computation.
void check_writable(const std::filesystem::path& path, bool directory);

/// A progress line on stderr ("label: 12/61"), rewritten in place on a terminal,
/// every 10 % otherwise; silent with --quiet or --json piping nothing to a terminal.
class Progress {
 public:
  Progress(std::string label, bool enabled);
  void operator()(double done, double total);
  void finish();
 private:
  std::string label_;
  bool enabled_, tty_;
  int last_decile_ = -1;
  double last_print_ = -1.0;
};

/// Register one subcommand: `add(app)` adds options and sets its callback, which
/// returns an exit code.
using Runner = std::function<int()>;
void register_linear_commands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands);
void register_nonlinear_commands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands);
void register_report_command(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands);
void register_models_command(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands);

}  // namespace whirl::cli
