// The model level of the fold-of-cycles curve: from the Hopf curve and its
// generalised Hopf point to a fold on a subcritical branch, then the curve
// (fold_of_cycles.hpp).

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>

#include "whirl/fold_of_cycles.hpp"

namespace whirl {

namespace {

/// The q at which the branch is started: the second subcritical Hopf-curve point
/// beyond a generalised Hopf point (its fold is far enough from p0 to be found
/// reliably, yet the branch is short), else the middle subcritical point.
std::optional<double> start_along(const HopfCurveResult& curve) {
  std::vector<std::size_t> sub;
  for (std::size_t i = 0; i < curve.points.size(); ++i)
    if (curve.points[i].status == Status::Converged && curve.points[i].criticality == "subcritical") sub.push_back(i);
  if (sub.empty()) return std::nullopt;
  for (const GeneralizedHopf& gh : curve.generalized_hopf) {
    std::vector<double> side;
    for (const std::size_t i : sub)
      if ((curve.points[i].along - gh.along) * gh.subcritical_side > 0.0) side.push_back(curve.points[i].along);
    if (side.empty()) continue;
    std::sort(side.begin(), side.end(), [&](double a, double b) { return std::abs(a - gh.along) < std::abs(b - gh.along); });
    return side[std::min<std::size_t>(1, side.size() - 1)];
  }
  return curve.points[sub[sub.size() / 2]].along;
}

}  // namespace

FoldOfCyclesResult fold_of_cycles(const Model& model, const FoldOfCyclesOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  FoldOfCyclesResult out;
  out.parameter = options.parameter;
  out.along = options.along;
  out.harmonics = options.harmonics;
  HopfCurveOptions hc;
  hc.parameter = options.parameter;
  hc.along = options.along;
  hc.from = options.from;
  hc.to = options.to;
  hc.steps = options.hopf_steps;
  out.hopf_curve = hopf_curve(model, hc);
  const auto q_start = start_along(*out.hopf_curve);
  if (!q_start) {
    out.status = Status::NotFound;
    out.message = "the Hopf point in " + options.parameter + " is supercritical for every " + options.along +
                  " in [" + std::to_string(options.from) + ", " + std::to_string(options.to) +
                  "]: no fold of cycles below the Hopf curve";
    return out;
  }
  out.start_along = *q_start;
  Model m = model;
  m.set(options.along, *q_start);
  ContinuationOptions co;
  co.parameter = options.parameter;
  co.harmonics = options.harmonics;
  co.time_samples = options.time_samples;
  co.to_factor = 1.02;  // past the fold the branch comes back through p0: stop soon after
  co.check_factors.clear();
  co.compare_reduced = false;
  co.floquet = false;  // folds are found on the tangent, not on the multipliers
  const BranchResult branch = continue_limit_cycle(m, co);
  const auto fold = std::find_if(branch.bifurcations.begin(), branch.bifurcations.end(),
                                 [](const Bifurcation& b) { return b.type == "fold"; });
  if (fold == branch.bifurcations.end()) {
    out.status = Status::NotFound;
    out.message = "the cycle branch at " + options.along + " = " + std::to_string(*q_start) + " has no fold (" +
                  branch.message + ")";
    return out;
  }
  ModelFamily family(m, options.parameter, options.along);
  family.set_parameter(fold->value);
  const BranchStart start{fold->value, fold->coefficients, fold->omega_rad_s, 0.0, -1};
  FoldOfCyclesResult curve = continue_fold_of_cycles(family, start, options.from, options.to, options);
  curve.parameter = out.parameter;
  curve.along = out.along;
  curve.dof_names = branch.dof_names;
  curve.hopf_curve = std::move(out.hopf_curve);
  curve.start_along = out.start_along;
  curve.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return curve;
}

namespace {

/// Linear interpolation of the samples (q_k, p_k) (q increasing) at q; nullopt outside.
std::optional<double> interpolate(const std::vector<std::pair<double, double>>& samples, double q) {
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const auto [q0, p0] = samples[k - 1];
    const auto [q1, p1] = samples[k];
    if (q >= q0 && q <= q1) return q1 > q0 ? p0 + (p1 - p0) * (q - q0) / (q1 - q0) : p0;
  }
  return std::nullopt;
}

}  // namespace

NonlinearMap map_with_folds(const Model& model, const MapOptions& options,
                            const std::function<void(double, double)>& fold_progress) {
  NonlinearMap out{stability_map(model, options), std::nullopt};
  if (!options.nonlinear) return out;
  FoldOfCyclesOptions fo;
  fo.parameter = options.x_parameter;
  fo.along = options.y_parameter;
  fo.from = options.y_from;
  fo.to = options.y_to;
  fo.harmonics = options.harmonics;
  fo.progress = fold_progress;
  out.folds = fold_of_cycles(model, fo);
  return out;
}

Eigen::MatrixXi bistable_cells(const StabilityMap& map, const FoldOfCyclesResult& folds) {
  const auto rows = static_cast<Eigen::Index>(map.y.size()), cols = static_cast<Eigen::Index>(map.x.size());
  Eigen::MatrixXi cells = Eigen::MatrixXi::Zero(rows, cols);
  if (!folds.hopf_curve) return cells;
  std::vector<std::pair<double, double>> fold, hopf;
  for (const FoldOfCyclesPoint& p : folds.points) fold.emplace_back(p.along, p.value);
  for (const HopfCurvePoint& p : folds.hopf_curve->points)
    if (p.status == Status::Converged) hopf.emplace_back(p.along, p.critical_value);
  for (Eigen::Index j = 0; j < rows; ++j) {
    const auto pf = interpolate(fold, map.y[static_cast<std::size_t>(j)]);
    const auto p0 = interpolate(hopf, map.y[static_cast<std::size_t>(j)]);
    if (!pf || !p0) continue;
    for (Eigen::Index i = 0; i < cols; ++i) {
      const double x = map.x[static_cast<std::size_t>(i)];
      const bool between = (x - *pf) * (x - *p0) <= 0.0;
      cells(j, i) = between && map.max_real_part(j, i) < 0.0 ? 1 : 0;
    }
  }
  return cells;
}

std::string FoldOfCyclesResult::report() const {
  std::ostringstream os;
  os << "Fold of cycles in (" << parameter << ", " << along << "), H = " << harmonics << ": " << message << "\n";
  if (hopf_curve)
    for (const GeneralizedHopf& gh : hopf_curve->generalized_hopf)
      os << "  generalised Hopf point: " << along << " = " << std::setprecision(8) << gh.along << ", " << parameter
         << " = " << gh.critical_value << ", " << gh.frequency_hz << " Hz\n";
  os << "  " << std::setw(14) << along << std::setw(16) << parameter << std::setw(14) << "f [Hz]" << std::setw(14)
     << "max amp" << "\n";
  for (const FoldOfCyclesPoint& p : points)
    os << "  " << std::setw(14) << std::setprecision(8) << p.along << std::setw(16) << std::setprecision(10) << p.value
       << std::setw(14) << std::setprecision(7) << p.frequency_hz << std::setw(14) << std::setprecision(4)
       << (p.half_peak_to_peak.size() ? p.half_peak_to_peak.maxCoeff() : 0.0) << "\n";
  return os.str();
}

}  // namespace whirl
