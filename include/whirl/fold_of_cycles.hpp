#pragma once
/// \file fold_of_cycles.hpp
/// The fold of the cycle branch followed in two parameters (p, q): the
/// non-linear stability boundary (docs/method.md, "Fold of cycles").
///
/// Past a generalised Hopf (Bautin) point the Hopf bifurcation in p is
/// subcritical: the small unstable cycle born at p0 grows backwards (p < p0),
/// turns at a fold p_f < p0 and comes back as a large cycle. For p_f < p < p0 the
/// equilibrium is linearly stable and a large cycle coexists with it: a finite
/// disturbance starts squeal below the linear threshold. The fold-of-cycles curve
/// p_f(q) bounds that region; it starts at the generalised Hopf point, where the
/// fold's amplitude vanishes.
///
/// The fold is found by the minimally extended system (Govaerts, "Numerical
/// methods for bifurcations of dynamical equilibria", 2000, ch. 4; as in MatCont):
/// with J = dR/dz the harmonic-balance Jacobian in z = [vec(V); w] (phase row
/// included, harmonic_balance.hpp), the bordered system
///
///     [[J, b], [c^T, 0]] [v; g] = [0; 1]
///
/// defines g(z, p, q), which vanishes exactly where J is singular (for b, c not
/// orthogonal to the left and right null vectors). At fixed q, Newton solves
/// R(z; p) = 0, g(z, p) = 0 for (z, p). The gradient of g is -w^T (dJ/dX) v with
/// [w; h] the transposed solve: in z it is (J(z + d v)^T w - J(z - d v)^T w) / 2d
/// (two Jacobians), in p a mixed central difference of R. The borders are reset to
/// the normalised null vectors after every converged point. The curve is followed
/// in q by secant prediction, halving the step in q when Newton fails.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "whirl/continuation.hpp"
#include "whirl/hopf_curve.hpp"
#include "whirl/map.hpp"
#include "whirl/model.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Options of continue_fold_of_cycles() / fold_of_cycles() (inline defaults; validate()).
struct FoldOfCyclesOptions {
  // ---- model level (fold_of_cycles) ----
  std::string parameter = "mu";  ///< p: the parameter of the Hopf point and of the fold
  std::string along = "P";       ///< q: the second parameter
  double from = 5e5, to = 3e6;   ///< the range of q searched (the Hopf curve) and followed
  int hopf_steps = 26;           ///< values of q of the Hopf curve that brackets the generalised Hopf point

  // ---- core (continue_fold_of_cycles) ----
  int harmonics = kDefaultBranchHarmonics;  ///< H of the harmonic balance
  int time_samples = 0;       ///< AFT samples N (0: default_time_samples(H))
  /// Steps in q, as fractions of max(|q_start|, |upper - lower|).
  double initial_step = 0.01, min_step = 1e-5, max_step = 0.05;
  int max_points = 200;             ///< budget of curve points (each side)
  int max_newton_iterations = 12;   ///< per point, before the step in q is halved
  /// Newton converged when ||dX||_W <= newton_tolerance (weights: continuation.hpp)
  /// and |g| has fallen by the same factor.
  double newton_tolerance = 1e-9;
  double scale_floor = 1e-3;   ///< amplitude floor of the weights
  /// A side of the curve ends (the generalised Hopf point is reached) when the
  /// oscillation amplitude falls below this fraction of the starting fold's.
  double min_relative_amplitude = 0.15;
  /// Called after every converged point.
  std::function<void(double q, double p)> progress;
  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// One fold of cycles.
struct FoldOfCyclesPoint {
  double along = 0.0;          ///< q
  double value = 0.0;          ///< p_f(q)
  double omega_rad_s = 0.0;
  double frequency_hz = 0.0;
  Eigen::VectorXd half_peak_to_peak;  ///< per reported state, of the cycle at the fold
  double amplitude = 0.0;      ///< oscillation amplitude of z (harmonic_balance.hpp), the end criterion
  int newton_iterations = 0;
  double test_function = 0.0;  ///< |g| at the converged point
  Eigen::MatrixXd coefficients;
};

/// The curve (points in increasing q) and, at the model level, its origin.
struct FoldOfCyclesResult {
  /// Converged: both sides ended at a bound or at the generalised Hopf point;
  /// Diverged: a side's step in q collapsed (the message says where); NotFound: no
  /// fold to start from (the Hopf point is supercritical throughout, or the branch
  /// has no fold); others: the start failed.
  Status status = Status::InvalidInput;
  std::string message;
  std::string parameter, along;
  std::vector<std::string> dof_names;  ///< of half_peak_to_peak
  std::vector<FoldOfCyclesPoint> points;
  /// Why each side ended: "bound", "generalized-hopf", "step collapsed", "max points".
  std::string lower_end, upper_end;
  /// Model level: the Hopf curve and its generalised Hopf points, and the q of the
  /// branch whose fold started the curve.
  std::optional<HopfCurveResult> hopf_curve;
  double start_along = 0.0;
  int harmonics = 0;
  double wall_s = 0.0;
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  [[nodiscard]] std::string report() const;
};

/// Follow the fold through `fold` (a cycle of `family` at p = fold.value near a fold
/// of its branch, at q = family.second_parameter()) in q, both ways, within
/// [lower, upper]. Throws std::invalid_argument on invalid options, lower >= upper,
/// a start outside [lower, upper] or of the wrong size.
[[nodiscard]] FoldOfCyclesResult continue_fold_of_cycles(TwoParameterFamily& family, const BranchStart& fold,
                                                         double lower, double upper,
                                                         const FoldOfCyclesOptions& options = {});

/// `whirl map --nonlinear`: the Hopf curve of p along q on [from, to] (hopf_curve),
/// its generalised Hopf point, the cycle branch at a subcritical q next to it
/// (continue_limit_cycle) and its first fold, then continue_fold_of_cycles from
/// there over [from, to]. NotFound (with the Hopf curve) when no Hopf point of the
/// range is subcritical.
[[nodiscard]] FoldOfCyclesResult fold_of_cycles(const Model& model, const FoldOfCyclesOptions& options = {});

/// A stability map with, when asked, its fold-of-cycles curve.
struct NonlinearMap {
  StabilityMap map;
  std::optional<FoldOfCyclesResult> folds;  ///< set when options.nonlinear
};

/// stability_map(), then, if options.nonlinear, fold_of_cycles() of x along y over
/// [y_from, y_to] with H = options.harmonics (fold_progress(q, p) after every fold).
[[nodiscard]] NonlinearMap map_with_folds(const Model& model, const MapOptions& options,
                                          const std::function<void(double, double)>& fold_progress = {});

/// The cells of a stability map in (p, q) = (x, y) where a cycle of finite amplitude
/// coexists with the stable equilibrium: the equilibrium is stable and x lies between
/// the fold of cycles p_f(y) and the Hopf point p0(y) (both interpolated linearly in
/// y; rows outside the curve's range of y are 0). On the Bautin scenario the cycle
/// born at the fold is stable there: a finite disturbance starts squeal below the
/// linear threshold. (y_steps x x_steps) of 0 / 1.
[[nodiscard]] Eigen::MatrixXi bistable_cells(const StabilityMap& map, const FoldOfCyclesResult& folds);

}  // namespace whirl
