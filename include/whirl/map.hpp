#pragma once
/// \file map.hpp
/// Two-parameter stability maps (paper Figs 6-10): the largest real part of the
/// eigenvalues on a grid of (p1, p2), and the stability boundary itself — the
/// Hopf curve sigma_max(p1, p2) = 0 — traced by pseudo-arclength continuation.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "whirl/continuation.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Budgets of stability_map, checked by MapOptions::validate() before anything is allocated:
/// grid points (two doubles each, a linearisation and an eigenvalue problem each) and threads.
inline constexpr long kMaxMapPoints = 4'000'000;
inline constexpr int kMaxMapThreads = 256;

/// Options of stability_map (inline defaults; validate() throws std::invalid_argument).
struct MapOptions {
  std::string x_parameter = "mu";
  std::string y_parameter = "P";
  double x_from = 0.1, x_to = 1.0;
  double y_from = 5e5, y_to = 2.5e6;
  int x_steps = 61, y_steps = 61;  ///< grid points per axis (>= 2, product <= kMaxMapPoints)
  int threads = 0;                 ///< 0: every hardware thread; at most kMaxMapThreads, and no more than y_steps run
  bool trace_boundary = true;      ///< continue the Hopf curve through the box
  int max_curve_points = 2000;     ///< per boundary branch
  /// map_with_folds (fold_of_cycles.hpp, `whirl map --nonlinear`): also the
  /// fold-of-cycles curve of x along y, by the harmonic balance with `harmonics` H.
  bool nonlinear = false;
  int harmonics = kDefaultBranchHarmonics;
  std::function<void(int done, int total)> progress;  ///< grid rows done (called from worker threads, serialised)
  void validate() const;
};

/// A point of the stability boundary.
struct BoundaryPoint {
  double x = 0.0, y = 0.0;
  double frequency_hz = 0.0;  ///< of the critical mode
};

/// The map and its boundary.
struct StabilityMap {
  Status status = Status::InvalidInput;
  std::string message;
  std::string x_parameter, y_parameter;
  std::vector<double> x, y;          ///< grid axes
  Eigen::MatrixXd max_real_part;     ///< (y_steps x x_steps): sigma_max (1/s), NaN where the equilibrium failed
  Eigen::MatrixXd frequency_hz;      ///< of the least stable mode
  std::vector<std::vector<BoundaryPoint>> boundary;  ///< one polyline per traced branch of the Hopf curve
  int failed_points = 0;             ///< grid points whose equilibrium failed (NaN in the matrices)
  double wall_s = 0.0;
  [[nodiscard]] std::string report() const;
};

/// Compute the map of `model` (other parameters at their current values).
[[nodiscard]] StabilityMap stability_map(const Model& model, const MapOptions& options);
/// The same on the sparse path (an FE model): sigma_max and the frequency of the least
/// stable mode within the band at every grid point. Give the band no `stage` callback: the
/// grid's rows run on several threads.
[[nodiscard]] StabilityMap stability_map(const Model& model, const MapOptions& options, const BandOptions& band);

}  // namespace whirl
