#pragma once
/// \file study.hpp
/// Parametric studies (paper section 6, Figs 21-22, Table 2): for every value of
/// one parameter (the paper: the pressure P = 10, 15, 20 bar), the Hopf point in
/// the bifurcation parameter and the limit cycle at a chosen multiple of it.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/model.hpp"

namespace whirl {

/// Options of run_study (inline defaults; validate() throws std::invalid_argument).
struct StudyOptions {
  std::string parameter = "P";              ///< the studied parameter
  std::vector<double> values{1e6, 1.5e6, 2e6};  ///< its values (the paper's 10, 15, 20 bar)
  LimitCycleOptions cycle;                  ///< bifurcation parameter, factor, method of the cycles
  bool limit_cycles = true;                 ///< compute the cycle at cycle.factor * p0 for each value
  bool reduced_too = true;                  ///< also the paper's reduced chain, for comparison
  std::function<void(int done, int total)> progress;
  void validate() const;
};

/// One value of the study.
struct StudyPoint {
  double value = 0.0;
  HopfResult hopf;
  std::optional<LimitCycleResult> cycle;    ///< options.cycle.method (default: full HB)
  std::optional<LimitCycleResult> reduced;  ///< the paper's chain, when reduced_too
};

struct StudyResult {
  Status status = Status::InvalidInput;  ///< Converged when every Hopf point (and cycle) was found
  std::string message;
  std::string parameter;
  std::vector<StudyPoint> points;
  [[nodiscard]] std::string report() const;
};

[[nodiscard]] StudyResult run_study(const Model& model, const StudyOptions& options);

}  // namespace whirl
