#include "whirl/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/hopf.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/sparse_integrate.hpp"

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

namespace {

// The parameter at factor * its Hopf value (dense search, or sparse with `band`); false
// (status and message in `out`) when there is no Hopf point.
bool scale_to_hopf(Model& model, const SimulationOptions& options, const BandOptions* band, SimulationResult& out) {
  out.parameter = options.parameter;
  out.integration.method = options.integration.method;  // also when no run follows (reported in the JSON)
  if (options.factor) {
    HopfOptions ho;
    ho.parameter = options.parameter;
    const HopfResult h = band ? find_hopf(model, ho, *band) : find_hopf(model, ho);
    if (!h.ok()) {
      out.status = h.status;
      out.message = "no Hopf point to scale: " + h.message;
      return false;
    }
    out.critical_value = h.critical_value;
    model.set(options.parameter, *options.factor * h.critical_value);
  }
  out.value = model.parameter(options.parameter);
  return true;
}

// y0: the user's state, or q0 plus the mode's shape scaled so that its largest
// displacement is `perturbation` times max(|q0|_inf, 1e-3).
Eigen::VectorXd start_state(const SimulationOptions& options, const Eigen::VectorXd& q0, const Mode& mode) {
  const Eigen::Index n = q0.size();
  if (options.initial_state) {
    if (options.initial_state->size() != 2 * n)
      throw std::invalid_argument("simulate: the initial state needs " + std::to_string(2 * n) + " entries (q, q'), got " +
                                  std::to_string(options.initial_state->size()));
    return *options.initial_state;
  }
  const Eigen::VectorXd shape = mode.state_vector.real();
  const double scale = options.perturbation * std::max(q0.cwiseAbs().maxCoeff(), 1e-3) / shape.head(n).cwiseAbs().maxCoeff();
  Eigen::VectorXd y0(2 * n);
  y0 << q0, Eigen::VectorXd::Zero(n);
  return y0 + scale * shape;
}

// The run's options: sample_dt_s, when 0, 1/200 of the mode's linear period.
IntegrationOptions run_options(const SimulationOptions& options, const Mode& mode) {
  IntegrationOptions io = options.integration;
  const double omega = std::max(std::abs(mode.eigenvalue.imag()), 1e-12);
  if (io.sample_dt_s <= 0.0) io.sample_dt_s = 2.0 * std::numbers::pi / omega / 200.0;
  return io;
}

// The cycle of the run in physical terms: amplitudes and mean offsets of the DOFs
// `dofs` (the components of r in order), or NotFound when the motion decayed.
void measure(const IntegrationResult& r, const Eigen::VectorXd& y0, const Eigen::VectorXd& q0,
             const std::vector<Eigen::Index>& dofs, const Mode& mode, const SimulationOptions& options,
             SimulationResult& out) {
  const Eigen::Index n = q0.size();
  out.settled = r.settled;
  out.status = r.status;
  out.message = r.message;
  out.growth_rate_per_s = r.growth_rate_per_s;
  out.linear_growth_rate_per_s = mode.real_part;
  if (r.cycle_measured) {
    out.frequency_hz = r.frequency_hz;
    out.half_peak_to_peak.resize(static_cast<Eigen::Index>(dofs.size()));
    out.mean_offset.resize(static_cast<Eigen::Index>(dofs.size()));
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      out.half_peak_to_peak[static_cast<Eigen::Index>(k)] = r.components[k].half_peak_to_peak;
      out.mean_offset[static_cast<Eigen::Index>(k)] = r.components[k].mean - q0[dofs[k]];
    }
  }
  // A motion that decays to round-off (a stable equilibrium) has no cycle: the "period"
  // measured on the last samples would be noise (6 kHz on the brake at mu = 0.3).
  constexpr double kDecayed = 1e-6;  // of the initial displacement from the equilibrium
  const double initial = (y0.head(n) - q0).cwiseAbs().maxCoeff();
  const double last = r.cycle_measured ? out.half_peak_to_peak.maxCoeff()
                                       : (r.final_state.head(n) - q0).cwiseAbs().maxCoeff();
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
}

// Whether the contact check over one more period applies.
bool check_contact(bool has_contact, const IntegrationResult& r) {
  return has_contact && r.cycle_measured && r.period_s > 0 && r.status != Status::Diverged;
}

// One more period from the final state, finely sampled and never stopped early.
IntegrationOptions one_period(const IntegrationOptions& io, const IntegrationResult& r, int samples) {
  IntegrationOptions one = io;
  one.t_start_s = 0.0;
  one.t_end_s = r.period_s;
  one.sample_dt_s = r.period_s / samples;
  one.stop_when_settled = false;
  one.progress = nullptr;
  return one;
}

std::vector<Eigen::Index> all_dofs(Eigen::Index n) {
  std::vector<Eigen::Index> dofs(static_cast<std::size_t>(n));
  std::iota(dofs.begin(), dofs.end(), Eigen::Index{0});
  return dofs;
}

// The DOFs the contact elements read (their gaps a . q).
std::vector<Eigen::Index> contact_dofs(const SparseSystem& s) {
  std::vector<Eigen::Index> dofs;
  for (const auto& el : s.elements)
    if (el.is_contact)
      for (const auto& p : el.points)
        for (const auto& [j, av] : p.a) dofs.push_back(j);
  std::sort(dofs.begin(), dofs.end());
  dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
  return dofs;
}

// Default recording of the sparse run: the contact DOFs plus the mode's largest displacement.
std::vector<Eigen::Index> default_recorded(const SparseSystem& s, const Mode& mode) {
  std::vector<Eigen::Index> dofs = contact_dofs(s);
  Eigen::Index largest = 0;
  mode.state_vector.head(s.size()).cwiseAbs().maxCoeff(&largest);
  if (std::find(dofs.begin(), dofs.end(), largest) == dofs.end()) dofs.push_back(largest);
  return dofs;
}

}  // namespace

SimulationResult simulate(Model model, const SimulationOptions& options) {
  options.validate();
  SimulationResult out;
  if (!scale_to_hopf(model, options, nullptr, out)) return out;
  const OperatingPoint op = linearise(model);
  const StabilityResult stab = analyse_stability(op);
  const Mode& mode = stab.modes.at(stab.least_stable);
  const Eigen::Index n = op.system.size();
  out.dof_names = op.system.dof_names();
  out.equilibrium = op.equilibrium.q;
  const Eigen::VectorXd y0 = start_state(options, op.equilibrium.q, mode);
  IntegrationOptions io = run_options(options, mode);
  if (io.method == IntegrationMethod::Rk4 && io.step_s <= 0.0) {
    // One step per sample, but never h |lambda|_max > 1: RK4 stays stable (limit 2.8)
    // and resolves even the fastest (unexcited) modes of the linearisation.
    double radius = 0.0;
    for (const Mode& md : stab.modes) radius = std::max(radius, std::abs(md.eigenvalue));
    io.step_s = std::min(io.sample_dt_s, 1.0 / std::max(radius, 1e-300));
  }
  if (io.monitor.empty()) io.monitor = all_dofs(n);
  out.integration = integrate(StateSpaceSystem(op.system), y0, io);
  const IntegrationResult& r = out.integration;
  measure(r, y0, op.equilibrium.q, all_dofs(n), mode, options, out);
  out.static_contact_stress_pa = op.system.mean_contact_stress(op.equilibrium.q);
  out.min_contact_stress_pa = op.system.min_contact_stress(r.final_state.head(n));
  if (check_contact(op.system.has_contact(), r)) {
    const IntegrationResult cyc =
        integrate(StateSpaceSystem(op.system), r.final_state, one_period(io, r, options.cycle_samples));
    for (Eigen::Index k = 0; k < cyc.sample_states.rows(); ++k)
      out.min_contact_stress_pa =
          std::min(out.min_contact_stress_pa, op.system.min_contact_stress(cyc.sample_states.row(k).head(n).transpose()));
  }
  out.contact_lost = op.system.has_contact() && out.min_contact_stress_pa < 0.0;
  return out;
}

SimulationResult simulate_sparse(Model model, const SimulationOptions& options, const BandOptions& band) {
  options.validate();
  band.validate();
  SimulationResult out;
  if (!scale_to_hopf(model, options, &band, out)) return out;
  const SparseSystem system = model.assemble_sparse();
  const EquilibriumResult eq = solve_equilibrium(system);
  if (!eq.ok()) {
    out.status = eq.status;
    out.message = "no equilibrium to start from: " + eq.message;
    return out;
  }
  const StabilityResult stab = analyse_stability(system, eq, band);
  if (stab.modes.empty()) {
    out.status = Status::NotFound;
    out.message = "no mode in the band 0-" + std::to_string(band.max_hz) + " Hz to perturb along: " + stab.message;
    return out;
  }
  const Mode& mode = stab.modes.at(stab.least_stable);
  SparseIntegrationOptions so;
  so.integration = run_options(options, mode);
  so.dofs = options.record_dofs.empty() ? default_recorded(system, mode) : options.record_dofs;
  const std::vector<std::string> names = system.dof_names();
  for (const Eigen::Index i : so.dofs) out.dof_names.push_back(names.at(static_cast<std::size_t>(i)));
  out.equilibrium = eq.q(so.dofs);
  const Eigen::VectorXd y0 = start_state(options, eq.q, mode);
  out.integration = integrate_sparse(system, y0, so);
  const IntegrationResult& r = out.integration;
  measure(r, y0, eq.q, so.dofs, mode, options, out);
  const Eigen::Index n = system.size();
  out.static_contact_stress_pa = system.mean_contact_stress(eq.q);
  out.min_contact_stress_pa = system.min_contact_stress(r.final_state.head(n));
  if (check_contact(system.has_contact(), r)) {
    // The gaps read only the contact DOFs: record those, the rest of q does not matter.
    SparseIntegrationOptions one;
    one.integration = one_period(so.integration, r, options.cycle_samples);
    one.dofs = contact_dofs(system);
    const IntegrationResult cyc = integrate_sparse(system, r.final_state, one);
    Eigen::VectorXd q = r.final_state.head(n);
    for (Eigen::Index k = 0; k < cyc.sample_states.rows(); ++k) {
      q(one.dofs) = cyc.sample_states.row(k).transpose();
      out.min_contact_stress_pa = std::min(out.min_contact_stress_pa, system.min_contact_stress(q));
    }
  }
  out.contact_lost = system.has_contact() && out.min_contact_stress_pa < 0.0;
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
