// The cycle branch of a model from its Hopf point (method.md section 12): the
// normal-form start on either side of p0, then the continuation core.

#include <chrono>
#include <cmath>
#include <numbers>

#include "whirl/continuation.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/polynomial_system.hpp"

namespace whirl {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

HopfBranchStart failed(Status s, std::string message) {
  HopfBranchStart out;
  out.status = s;
  out.message = std::move(message);
  return out;
}

/// The paper's reduced chain at each check point, against the branch's cycle there.
void compare_reduced(const Model& model, const ContinuationOptions& options, const HopfResult& hopf, BranchResult& out) {
  for (std::size_t i = 0; i < out.checks.size(); ++i) {
    BranchCheck& chk = out.checks[i];
    LimitCycleOptions ro;
    ro.method = LimitCycleMethod::Reduced;
    ro.parameter = options.parameter;
    ro.factor = options.check_factors[i];
    ro.output_samples = 256;
    ro.hopf = hopf;
    const LimitCycleResult red = compute_limit_cycle(model, ro);
    if (!red.ok() || chk.branch_half_peak_to_peak.size() != red.half_peak_to_peak.size()) continue;
    chk.reduced_half_peak_to_peak = red.half_peak_to_peak;
    const double floor = 1e-3 * chk.branch_half_peak_to_peak.maxCoeff();
    for (Eigen::Index k = 0; k < red.half_peak_to_peak.size(); ++k)
      if (chk.branch_half_peak_to_peak[k] >= floor)
        chk.reduced_max_relative_difference =
            std::max(chk.reduced_max_relative_difference,
                     std::abs(red.half_peak_to_peak[k] - chk.branch_half_peak_to_peak[k]) / chk.branch_half_peak_to_peak[k]);
  }
}

}  // namespace

HopfBranchStart hopf_branch_start(const Model& model, const HopfResult& hopf, int harmonics, double start_offset) {
  if (!hopf.ok()) return failed(hopf.status, "Hopf point: " + hopf.message);
  const double p0 = hopf.critical_value, tau = hopf.transversality;
  const CentreManifold cm = compute_centre_manifold(expand_about_branch(model, hopf.parameter, p0, 0), {});
  // The Hopf point is the library's own: a centre manifold that does not find its pair on
  // the axis is a numerical disagreement (Singular), not the caller's invalid input.
  if (cm.status != Status::Converged)
    return failed(cm.status == Status::InvalidInput ? Status::Singular : cm.status,
                  "centre manifold at the Hopf point: " + cm.message);
  HopfBranchStart out;
  out.lyapunov = cm.lyapunov();
  const std::complex<double> c1 = out.lyapunov->c1;
  // Normal form r' = sigma(p) r + Re(c1) r^3, sigma = tau (p - p0): the cycle r^2 = -sigma / Re c1
  // at |p - p0| = start_offset |p0|, its size capped by a frequency shift of start_offset w0.
  const double dp = start_offset * (p0 != 0.0 ? std::abs(p0) : 1.0);
  double r2 = std::abs(c1.real()) > 0.0 ? std::abs(tau) * dp / std::abs(c1.real()) : HUGE_VAL;
  r2 = std::min(r2, start_offset * hopf.omega_rad_s / std::max(std::abs(c1), 1e-300));
  if (!(r2 > 0.0 && std::isfinite(r2)) || tau == 0.0)
    return failed(Status::Singular, "no normal-form start: transversality " + std::to_string(tau) + ", c1 = " +
                                        std::to_string(c1.real()) + " + " + std::to_string(c1.imag()) + "i");
  const Eigen::Index n = hopf.equilibrium.size();
  const int samples = default_time_samples(harmonics);
  std::vector<std::array<std::complex<double>, 2>> circle(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    const std::complex<double> z = std::polar(std::sqrt(r2), 2 * std::numbers::pi * k / samples);
    circle[static_cast<std::size_t>(k)] = {z, std::conj(z)};
  }
  Eigen::MatrixXd y = cm.lift(circle).states;
  y.topRows(n).colwise() += hopf.equilibrium;
  out.start.value = p0 - c1.real() * r2 / tau;
  out.start.coefficients = samples_to_fourier(y, harmonics);
  out.start.omega_rad_s = hopf.omega_rad_s + c1.imag() * r2;
  out.start.direction = 0.0;
  hopf.right_eigenvector.head(n).cwiseAbs().maxCoeff(&out.start.phase_coordinate);
  out.status = Status::Converged;
  out.message = "normal-form cycle at " + hopf.parameter + " = " + std::to_string(out.start.value);
  return out;
}

BranchResult continue_limit_cycle(const Model& model, const ContinuationOptions& options,
                                  const std::optional<HopfResult>& known_hopf) {
  options.validate();
  const auto t0 = Clock::now();
  BranchResult out;
  out.parameter = options.parameter;
  if (!model.has_parameter(options.parameter)) {
    out.status = Status::InvalidInput;
    out.message = "the model has no parameter '" + options.parameter + "'";
    return out;
  }
  HopfOptions ho;
  ho.parameter = options.parameter;
  const HopfResult hopf = known_hopf ? *known_hopf : find_hopf(model, ho);
  out.critical_value = hopf.critical_value;
  const double p0 = hopf.critical_value;
  ContinuationOptions o = options;
  if (o.parameter_scale == 0.0) o.parameter_scale = std::abs(p0);
  o.check_values.clear();
  for (double f : options.check_factors) o.check_values.push_back(f * p0);
  o.cycle_values.clear();
  for (double f : options.cycle_factors) o.cycle_values.push_back(f * p0);
  const double a = options.from_factor * p0, b = options.to_factor * p0;
  ModelFamily family(model, options.parameter);
  const double start_s = seconds_since(t0);
  // The normal form holds closer to p0 than start_offset where the next terms are
  // large (a weakly subcritical point folds back at once): retry nearer, four times.
  HopfBranchStart hs;
  for (int attempt = 0; attempt < 4; ++attempt) {
    hs = hopf_branch_start(model, hopf, options.harmonics, options.start_offset / std::pow(4.0, attempt));
    if (hs.status != Status::Converged) break;
    out = continue_branch(family, hs.start, std::min(a, b), std::max(a, b), o);
    if (!out.points.empty()) break;
  }
  if (hs.status != Status::Converged) {
    out.status = hs.status;
    out.message = hs.message;
    out.critical_value = p0;
    return out;
  }
  out.parameter = options.parameter;
  out.critical_value = p0;
  out.dof_names = hopf.dof_names;
  out.lyapunov = hs.lyapunov;
  out.criticality = hs.lyapunov->supercritical ? "supercritical" : "subcritical";
  out.timings_s["start_s"] += start_s;
  if (options.compare_reduced && hs.lyapunov->supercritical && !model.assemble().unilateral_element()) {
    const auto t_red = Clock::now();
    compare_reduced(model, options, hopf, out);
    out.timings_s["reduced_s"] = seconds_since(t_red);
  }
  out.timings_s["total_s"] = seconds_since(t0);
  return out;
}

}  // namespace whirl
