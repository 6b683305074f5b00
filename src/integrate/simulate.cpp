#include "whirl/simulate.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"

namespace whirl {

IntegrationOptions SimulationOptions::default_integration() {
  IntegrationOptions o;
  o.t_end_s = 14.0;
  return o;
}

void SimulationOptions::validate() const {
  if (factor && !(*factor > 0.0 && std::isfinite(*factor)))
    throw std::invalid_argument("SimulationOptions::factor must be a positive number, got " + std::to_string(*factor));
  if (!(perturbation > 0.0 && std::isfinite(perturbation)))
    throw std::invalid_argument("SimulationOptions::perturbation must be > 0, got " + std::to_string(perturbation));
  if (cycle_samples < 16) throw std::invalid_argument("SimulationOptions::cycle_samples must be >= 16");
}

SimulationResult simulate(Model model, const SimulationOptions& options) {
  options.validate();
  SimulationResult out;
  out.parameter = options.parameter;
  out.integration.method = options.integration.method;  // also when no run follows (reported in the JSON)
  if (options.factor) {
    HopfOptions ho;
    ho.parameter = options.parameter;
    const HopfResult h = find_hopf(model, ho);
    if (!h.ok()) {
      out.status = h.status;
      out.message = "no Hopf point to scale: " + h.message;
      return out;
    }
    out.critical_value = h.critical_value;
    model.set(options.parameter, *options.factor * h.critical_value);
  }
  out.value = model.parameter(options.parameter);
  const OperatingPoint op = linearise(model);
  const StabilityResult stab = analyse_stability(op);
  const Mode& mode = stab.modes.at(stab.least_stable);
  const Eigen::Index n = op.system.size();
  out.dof_names = op.system.dof_names();
  out.equilibrium = op.equilibrium.q;
  out.linear_growth_rate_per_s = mode.real_part;

  Eigen::VectorXd y0(2 * n);
  if (options.initial_state) {
    if (options.initial_state->size() != 2 * n)
      throw std::invalid_argument("simulate: the initial state needs " + std::to_string(2 * n) + " entries (q, q'), got " +
                                  std::to_string(options.initial_state->size()));
    y0 = *options.initial_state;
  } else {
    const Eigen::VectorXd shape = mode.state_vector.real();
    const double scale = options.perturbation * std::max(op.equilibrium.q.cwiseAbs().maxCoeff(), 1e-3) /
                         shape.head(n).cwiseAbs().maxCoeff();
    y0 << op.equilibrium.q, Eigen::VectorXd::Zero(n);
    y0 += scale * shape;
  }

  IntegrationOptions io = options.integration;
  const double omega = std::max(std::abs(mode.eigenvalue.imag()), 1e-12);
  if (io.sample_dt_s <= 0.0) io.sample_dt_s = 2.0 * std::numbers::pi / omega / 200.0;
  if (io.method == IntegrationMethod::Rk4 && io.step_s <= 0.0) {
    // One step per sample, but never h |lambda|_max > 1: RK4 stays stable (limit 2.8)
    // and resolves even the fastest (unexcited) modes of the linearisation.
    double radius = 0.0;
    for (const Mode& md : stab.modes) radius = std::max(radius, std::abs(md.eigenvalue));
    io.step_s = std::min(io.sample_dt_s, 1.0 / std::max(radius, 1e-300));
  }
  if (io.monitor.empty())
    for (Eigen::Index i = 0; i < n; ++i) io.monitor.push_back(i);
  out.integration = integrate(StateSpaceSystem(op.system), y0, io);
  const IntegrationResult& r = out.integration;
  out.settled = r.settled;
  out.status = r.status;
  out.message = r.message;
  out.growth_rate_per_s = r.growth_rate_per_s;
  if (r.cycle_measured) {
    out.frequency_hz = r.frequency_hz;
    out.half_peak_to_peak.resize(n);
    out.mean_offset.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      out.half_peak_to_peak[i] = r.components[static_cast<std::size_t>(i)].half_peak_to_peak;
      out.mean_offset[i] = r.components[static_cast<std::size_t>(i)].mean - op.equilibrium.q[i];
    }
  }
  // A motion that decays to round-off (a stable equilibrium) has no cycle: the "period"
  // measured on the last samples would be noise (6 kHz on the brake at mu = 0.3).
  constexpr double kDecayed = 1e-6;  // of the initial displacement from the equilibrium
  const double initial = (y0.head(n) - op.equilibrium.q).cwiseAbs().maxCoeff();
  const double last = r.cycle_measured ? out.half_peak_to_peak.maxCoeff()
                                       : (r.final_state.head(n) - op.equilibrium.q).cwiseAbs().maxCoeff();
  if (r.status != Status::Diverged && initial > 0.0 && last < kDecayed * initial) {
    std::ostringstream os;
    os << "the motion decays to the equilibrium (displacement " << initial << " at the start, " << last << " at t = "
       << r.t_final_s << " s; linear growth rate " << mode.real_part << " 1/s): no limit cycle at " << options.parameter
       << " = " << out.value;
    out.status = Status::NotFound;
    out.message = os.str();
    out.settled = false;
    out.frequency_hz = 0.0;
    out.half_peak_to_peak.resize(0);
    out.mean_offset.resize(0);
  }
  // Contact check over one more period, finely sampled.
  out.static_contact_stress_pa = op.system.mean_contact_stress(op.equilibrium.q);
  out.min_contact_stress_pa = op.system.min_contact_stress(r.final_state.head(n));
  if (op.system.has_contact() && r.cycle_measured && r.period_s > 0 && r.status != Status::Diverged) {
    IntegrationOptions one = io;
    one.t_start_s = 0.0;
    one.t_end_s = r.period_s;
    one.sample_dt_s = r.period_s / options.cycle_samples;
    one.stop_when_settled = false;
    one.progress = nullptr;
    const IntegrationResult cyc = integrate(StateSpaceSystem(op.system), r.final_state, one);
    for (Eigen::Index k = 0; k < cyc.sample_states.rows(); ++k)
      out.min_contact_stress_pa =
          std::min(out.min_contact_stress_pa, op.system.min_contact_stress(cyc.sample_states.row(k).head(n).transpose()));
  }
  out.contact_lost = op.system.has_contact() && out.min_contact_stress_pa < 0.0;
  return out;
}

std::string SimulationResult::report() const {
  std::ostringstream os;
  os << "time integration (" << to_string(integration.method) << "): " << message << '\n';
  if (integration.steps == 0) return os.str();  // nothing was integrated (e.g. no Hopf point to scale)
  os << std::setprecision(8) << "  " << parameter << " = " << value;
  if (critical_value) os << "  (" << value / *critical_value << " x " << parameter << "0 = " << *critical_value << ")";
  os << "\n  settled: " << (settled ? "yes" : "no") << ", t = " << integration.t_final_s << " s, "
     << integration.steps << " steps, " << integration.rhs_evaluations << " rhs evaluations, " << std::setprecision(3)
     << integration.wall_s << " s wall\n";
  os << "  linear growth rate " << linear_growth_rate_per_s << " 1/s";
  if (growth_rate_per_s) os << ", measured transient growth " << *growth_rate_per_s << " 1/s";
  os << '\n';
  if (half_peak_to_peak.size()) {
    os << std::setprecision(7) << "  frequency = " << frequency_hz << " Hz\n"
       << "  DOF     half peak-to-peak     mean offset\n";
    for (std::size_t i = 0; i < dof_names.size(); ++i)
      os << "  " << std::left << std::setw(6) << dof_names[i] << std::right << std::scientific << std::setprecision(5)
         << std::setw(18) << half_peak_to_peak[static_cast<Eigen::Index>(i)] << std::setw(16)
         << mean_offset[static_cast<Eigen::Index>(i)] << '\n';
  }
  if (static_contact_stress_pa != 0.0)
    os << std::setprecision(4) << "  contact: min stress over the cycle " << min_contact_stress_pa << " Pa (static mean "
       << static_contact_stress_pa << " Pa)" << (contact_lost ? "  SEPARATION: the discs lose contact, the model's "
                                                                 "permanent-contact assumption is violated"
                                                              : ", discs stay in contact")
       << '\n';
  return os.str();
}

}  // namespace whirl
