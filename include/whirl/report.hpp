#pragma once
/// \file report.hpp
/// The reproduction report (`whirl report --out DIR`): every computation behind
/// the paper's figures and tables for one model, written as data (one CSV per
/// figure, with units in the column names, and summary.json holding every number
/// the page shows), then drawn by scripts/report/make_report.py (matplotlib) into
/// one PNG per figure group and an index.html that puts each figure beside the
/// paper's caption, a line on what the paper shows and how whirl's result differs,
/// and Tables 1-2 beside the paper's values.
///
/// The C++ side does all the numerics; the script only plots and formats numbers
/// it reads from the files. Every stage is the library call that one `whirl`
/// subcommand makes, with the same options, and summary.json records that command
/// line next to the data file, so each file can be checked against the command.
///
/// Stages (paper figure -> library call):
///  - Figs 3-5: sweep() of mu, tracked eigenvalues (frequency, real part, complex plane).
///  - Figs 6-10: stability_map() in (mu, P), (mu, alpha), (P, alpha), (mu, K2), (P, K2)
///    with the traced Hopf boundary, and sweep()s of the first parameter at three
///    values of the second for the eigenvalue loci (the paper's panels b).
///  - Figs 11-12: simulate() at 1.1 mu0 with fixed-step RK4 (the paper's method).
///  - Figs 13-15: compute_limit_cycle() Reduced, m = 2, polynomial (no Pade), H = 1,
///    against the last period of the RK4 run and the full-system HB cycle.
///  - Figs 17-20: the paper's chain (m = 2, SOD Pade [3/2], AFT H = 1) against the same references.
///  - Figs 21-22, Table 2: run_study() over P = 10, 15, 20 bar.
///  - Table 1: the reduced chain's Fourier coefficients of vc for H = 1 and H = 2.
///  - Limit-cycle branch: continue_limit_cycle() (full HB + Floquet) from the Hopf
///    point, with the reduced chain at several multiples of mu0.

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "whirl/model.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Options of write_report (inline defaults; validate() throws std::invalid_argument).
struct ReportOptions {
  std::string directory;  ///< output directory (created if missing)
  /// Coarse grids, short runs (for tests): finishes in well under a minute.
  bool fast = false;
  /// Called at the start, during and at the end of every stage, possibly from two
  /// threads (calls are serialised): `stage` names it ("map (mu, P)"), done/total
  /// its progress in its own units.
  std::function<void(const std::string& stage, int done, int total)> progress;
  /// The bifurcation parameter and the multiple of its Hopf value at which the
  /// cycles of Figs 11-20 are computed (the paper: mu = 1.1 mu0).
  std::string parameter = "mu";
  double factor = 1.1;
  /// Pressures of Table 2 and Figs 21-22 (Pa; the paper's 10, 15, 20 bar).
  std::vector<double> pressures{1e6, 1.5e6, 2e6};
  bool branch = true;   ///< continue the limit-cycle branch (the costliest stage)
  bool plot = true;     ///< run the plotting script (false: data and summary.json only)
  std::string python = "/usr/bin/python3";  ///< interpreter of the plotting script
  std::string script;   ///< path of make_report.py; empty: find_report_script()
  bool quiet = false;   ///< the plotting script prints nothing (its line otherwise goes to stderr)
  int threads = 0;      ///< worker threads of the maps (0: all cores)
  /// Command-line arguments that select the same model (e.g. {"--model", "my.toml",
  /// "--set", "P=2e6"}): summary.json records, for every data file, the `whirl`
  /// command that recomputes it, and puts these after the subcommand.
  std::vector<std::string> model_arguments;
  void validate() const;
};

/// One stage of the report: what it computed and how it ended.
struct ReportStage {
  std::string name;      ///< e.g. "sweep", "map (mu, P)", "simulate", "branch"
  Status status = Status::InvalidInput;
  std::string message;
  double wall_s = 0.0;
};

/// What write_report wrote.
struct ReportResult {
  /// Converged when every stage converged and the figures were drawn; otherwise
  /// the status of the first failed stage (the data of the others is still written).
  Status status = Status::InvalidInput;
  std::string message;
  std::filesystem::path directory;
  std::vector<std::string> data_files;  ///< CSV files and summary.json (names relative to directory)
  std::vector<std::string> figures;     ///< PNG files drawn (relative to directory)
  std::vector<ReportStage> stages;
  double wall_s = 0.0;
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  /// One line per stage and the list of files.
  [[nodiscard]] std::string report() const;
};

/// make_report.py: $WHIRL_REPORT_SCRIPT if set, else the source tree's
/// scripts/report/make_report.py (build tree), else the installed
/// share/whirl/report/make_report.py. Throws std::runtime_error naming the places tried.
[[nodiscard]] std::filesystem::path find_report_script();

/// Check that `python` runs and imports matplotlib; throws std::runtime_error with
/// one line naming the Debian package (python3-matplotlib) otherwise.
void check_report_python(const std::string& python);

/// Run every stage for `model` (its current parameter values are the base point),
/// write the CSV files and summary.json into options.directory, then draw the
/// figures and index.html with the plotting script. Throws std::invalid_argument
/// on invalid options, std::runtime_error if the directory cannot be written or
/// (when plotting) the interpreter or matplotlib is missing — checked before any
/// computation. Numerical failures of a stage are statuses in the result.
[[nodiscard]] ReportResult write_report(const Model& model, const ReportOptions& options);

}  // namespace whirl
