#pragma once
/// \file study.hpp
/// Parametric studies (paper section 6, Figs 21-22, Table 2): for every value of
/// one parameter (the paper: the pressure P = 10, 15, 20 bar), the Hopf point in
/// the bifurcation parameter and the limit cycle at a chosen multiple of it. An FE
/// model (one with [matrices]) is reduced at each value first (docs/fe-models.md
/// "Studies").

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/modal_reduction.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"

namespace whirl {

/// How run_study takes an FE model: at each value the model is reduced (`reduction`), the
/// Hopf point and the cycles are those of the reduction, their amplitudes mapped to the full
/// DOFs; the full model's own Hopf point (sparse path, `band`) is found beside it as the
/// reduction's reference.
struct StudyFeOptions {
  /// Study the model on its reductions; unset: when it has [matrices] (the CLI: the sparse path).
  std::optional<bool> enabled;
  ReductionOptions reduction;
  BandOptions band;                    ///< the full model's Hopf search
  bool reduced_hopf_in_band = false;   ///< the reduction's Hopf search keeps to band.max_hz (else every mode)
  bool full_hopf = true;               ///< also the full model's Hopf point
};

/// Options of run_study (inline defaults; validate() throws std::invalid_argument).
struct StudyOptions {
  std::string parameter = "P";              ///< the studied parameter
  std::vector<double> values{1e6, 1.5e6, 2e6};  ///< its values (the paper's 10, 15, 20 bar)
  LimitCycleOptions cycle;                  ///< bifurcation parameter, factor, method of the cycles
  bool limit_cycles = true;                 ///< compute the cycle at cycle.factor * p0 for each value
  bool reduced_too = true;                  ///< also the paper's reduced chain, for comparison
  StudyFeOptions fe;                        ///< FE models only
  std::function<void(int done, int total)> progress;
  void validate() const;
};

/// One value of the study.
struct StudyPoint {
  double value = 0.0;
  HopfResult hopf;
  std::optional<LimitCycleResult> cycle;    ///< options.cycle.method (default: full HB)
  std::optional<LimitCycleResult> reduced;  ///< the paper's chain, when reduced_too
  // FE models only: `hopf`, `cycle` and `reduced` are those of the reduction made at this value.
  std::optional<HopfResult> full_hopf;      ///< the full model's own Hopf point, the reference
  Eigen::Index coordinates = 0;             ///< of the reduction
  std::optional<Model> reduced_model;       ///< the reduction's model at this value (coordinates z1..zr)
  /// Half peak-to-peak amplitudes (m) of `cycle` and `reduced` in the full DOFs (empty without).
  Eigen::VectorXd full_cycle_amplitudes, full_reduced_amplitudes;
  /// The first stage that failed, in the order full-hopf, hopf, cycle, reduced, with its
  /// status; {"", Converged} when none did.
  [[nodiscard]] std::pair<std::string, Status> first_failure() const;
};

struct StudyResult {
  Status status = Status::InvalidInput;  ///< Converged when every Hopf point (and cycle) was found
  std::string message;
  std::string parameter;
  bool fe = false;                          ///< an FE model, studied on its reductions
  std::vector<std::string> dof_names;       ///< the model's DOFs (the full ones of an FE model)
  std::vector<StudyPoint> points;
  [[nodiscard]] std::string report() const;
};

[[nodiscard]] StudyResult run_study(const Model& model, const StudyOptions& options);

}  // namespace whirl
