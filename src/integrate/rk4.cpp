/// \file rk4.cpp
/// Classic fourth-order Runge-Kutta with a fixed step (the paper's integrator,
/// section 4, Figs 11-12), samples by cubic Hermite interpolation between steps.

#include <algorithm>
#include <cmath>

#include "integrate_detail.hpp"

namespace whirl::detail {

void run_rk4(const FirstOrderSystem& system, const Eigen::VectorXd& y0, double step_s, Run& run) {
  const Eigen::Index n = y0.size();
  const double t_start = run.options.t_start_s;
  const double t_end = run.options.t_end_s;
  Eigen::VectorXd y = y0, y_new(n), stage(n), sample(n);
  Eigen::VectorXd k1(n), k2(n), k3(n), k4(n);
  system.rhs(y, k1);
  ++run.rhs_evaluations;
  if (!run.check_finite(t_start, k1.data(), "f(y0)")) return;

  for (long j = 0; !run.stopped; ++j) {
    const double t = t_start + static_cast<double>(j) * step_s;
    const double t_next = std::min(t_start + static_cast<double>(j + 1) * step_s, t_end);
    const double h = t_next - t;
    if (!(h > 0.0)) break;

    stage.noalias() = y + (0.5 * h) * k1;
    system.rhs(stage, k2);
    stage.noalias() = y + (0.5 * h) * k2;
    system.rhs(stage, k3);
    stage.noalias() = y + h * k3;
    system.rhs(stage, k4);
    y_new.noalias() = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    ++run.steps;
    if (!run.check_state(t_next, y_new.data(), "y")) return;
    // f at the step end is the next step's first stage and the Hermite end slope.
    system.rhs(y_new, k2);
    run.rhs_evaluations += 4;
    if (!run.check_finite(t_next, k2.data(), "f(y)")) return;

    while (!run.monitor.exhausted() && run.monitor.next_time() <= t_next) {
      const double ts = run.monitor.next_time();
      const double theta = (ts - t) / h;
      if (theta >= 1.0) {
        sample = y_new;
      } else {
        const double t2 = theta * theta, t3 = t2 * theta;
        const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = t3 - 2.0 * t2 + theta;
        const double h01 = -2.0 * t3 + 3.0 * t2, h11 = t3 - t2;
        sample.noalias() = h00 * y + (h10 * h) * k1 + h01 * y_new + (h11 * h) * k2;
      }
      if (run.monitor.push(sample.data()) == SampleAction::Settled) {
        run.settle_at(ts, sample.data());
        return;
      }
    }
    y.swap(y_new);
    k1.swap(k2);
    if (!run.accept_step(t_next, y.data())) return;
    if (t_next >= t_end) break;
  }
}

}  // namespace whirl::detail
