#include "whirl/equilibrium.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "equilibrium/sparse_lu.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {

void EquilibriumOptions::validate() const {
  if (!(residual_tolerance > 0.0))
    throw std::invalid_argument("EquilibriumOptions::residual_tolerance must be > 0, got " +
                                std::to_string(residual_tolerance));
  if (max_iterations < 1)
    throw std::invalid_argument("EquilibriumOptions::max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (max_load_steps < 1)
    throw std::invalid_argument("EquilibriumOptions::max_load_steps must be >= 1, got " + std::to_string(max_load_steps));
}

namespace {

/// A Newton step this small relative to q is at the round-off of the solve (1e-12 to 1e-11 on
/// the 20-node FE brakes, whose residual then stalls), and a residual within this factor of
/// the tolerance is accepted there.
constexpr double kRoundOffStep = 1e-10, kStalledResidual = 1e3;

/// Newton with backtracking and load stepping on either form of the system: `solve_step`
/// solves K_t(q) dq = r (a dense LU, or UMFPACK's sparse LU).
template <class System>
struct Newton {
  using StepSolver = std::function<Eigen::VectorXd(const System&, const Eigen::VectorXd& q, const Eigen::VectorXd& r)>;
  const System& s;
  const EquilibriumOptions& o;
  StepSolver solve_step;
  /// Optional: a solve on the last step's factorisation (the sparse path's kept LU), for
  /// chord steps after a full Newton step.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& r)> chord;
  int iterations = 0, chord_steps = 0;

  Eigen::VectorXd residual(const Eigen::VectorXd& q, double load_factor) const {
    return s.stiffness * q - load_factor * s.load - s.nonlinear_force(q);
  }
  double scale(const Eigen::VectorXd& q, double load_factor) const {
    return load_factor * s.load.norm() + s.nonlinear_force(q).norm() + (s.stiffness * q).norm() +
           std::numeric_limits<double>::min();
  }

  /// Chord steps on the last factorisation while each divides ||R|| by at least 1 /
  /// `contraction` (at most `max_steps`) and ||R|| is above `floor`. After a full Newton step
  /// (4, 10, the tolerance) they contract, in its quadratic phase, as fast as its steps, at
  /// the cost of a solve instead of a factorisation; from a kept LU of nearby parameters (2,
  /// 8, to round-off) they often converge without one.
  void chord_phase(Eigen::VectorXd& q, Eigen::VectorXd& R, double& norm, double load_factor, double contraction,
                   int max_steps, double floor) {
    for (int k = 0; k < max_steps && norm > floor; ++k) {
      const Eigen::VectorXd trial = q + chord(-R);
      Eigen::VectorXd next = residual(trial, load_factor);
      if (!trial.allFinite() || !(next.norm() <= contraction * norm)) return;
      q = trial, R = std::move(next), norm = R.norm();
      ++chord_steps;
    }
  }

  /// Newton with backtracking on ||R||; returns true when converged (q updated in place).
  bool solve(Eigen::VectorXd& q, double load_factor) {
    Eigen::VectorXd R = residual(q, load_factor);
    double norm = R.norm();
    for (int it = 0; it < o.max_iterations; ++it) {
      if (!std::isfinite(norm)) return false;
      if (norm <= o.residual_tolerance * scale(q, load_factor)) return true;
      ++iterations;
      const Eigen::VectorXd dq = solve_step(s, q, -R);
      if (!dq.allFinite()) return false;
      // Backtracking line search (Armijo on ||R||^2 / 2).
      double t = 1.0;
      Eigen::VectorXd trial;
      double trial_norm = 0.0;
      for (int k = 0; k < 30; ++k, t *= 0.5) {
        trial = q + t * dq;
        trial_norm = residual(trial, load_factor).norm();
        if (std::isfinite(trial_norm) && trial_norm <= (1.0 - 1e-4 * t) * norm) break;
      }
      if (!(trial_norm < norm)) {
        // No decrease: converged to round-off if the step is negligible, else failed.
        return (t * dq).norm() <= 1e-14 * (q.norm() + 1e-300) && norm <= kStalledResidual * o.residual_tolerance * scale(q, load_factor);
      }
      q = trial;
      R = residual(q, load_factor);
      norm = R.norm();
      if (chord && t == 1.0)
        chord_phase(q, R, norm, load_factor, 0.25, 10, o.residual_tolerance * scale(q, load_factor));
      // A step at the solve's round-off (kRoundOffStep) leaves ||R|| at its own round-off,
      // which an ill-conditioned tangent (quadratic FE elements) keeps above the tolerance:
      // converged, within kStalledResidual of it. Before, Newton went on with steps of noise
      // that the line search took for decreases (186 iterations instead of 6 at 9589 DOFs).
      if ((t * dq).norm() <= kRoundOffStep * q.norm() && norm <= kStalledResidual * o.residual_tolerance * scale(q, load_factor))
        return true;
    }
    return norm <= o.residual_tolerance * scale(q, load_factor);
  }
};

template <class System>
EquilibriumResult solve(const System& system, const EquilibriumOptions& options,
                        typename Newton<System>::StepSolver solve_step,
                        std::function<Eigen::VectorXd(const Eigen::VectorXd&)> chord = {}, bool chord_first = false) {
  options.validate();
  EquilibriumResult out;
  const Eigen::Index n = system.size();
  Eigen::VectorXd q = options.initial_guess.value_or(Eigen::VectorXd::Zero(n));
  if (q.size() != n)
    throw std::invalid_argument("solve_equilibrium: initial guess has " + std::to_string(q.size()) +
                                " entries, the model has " + std::to_string(n) + " DOFs");
  Newton<System> newton{system, options, std::move(solve_step), std::move(chord)};
  if (chord_first) {  // a factorisation kept from an earlier solve: chord steps from the guess first
    Eigen::VectorXd R = newton.residual(q, 1.0);
    double norm = R.norm();
    newton.chord_phase(q, R, norm, 1.0, 0.5, 8, 0.0);
  }
  const Eigen::VectorXd start = q;
  bool ok = newton.solve(q, 1.0);
  if (!ok) {
    // Load stepping: ramp F from 0 to its value, halving the increment on failure.
    q = start;
    double lambda = 0.0, step = 0.125;
    int steps = 0;
    ok = true;
    while (lambda < 1.0) {
      if (++steps > options.max_load_steps || step < 1e-8) {
        ok = false;
        break;
      }
      const double target = std::min(1.0, lambda + step);
      Eigen::VectorXd trial = q;
      if (newton.solve(trial, target)) {
        q = trial;
        lambda = target;
        step *= 2.0;
      } else {
        step *= 0.5;
      }
    }
    out.load_steps = steps;
    if (ok) ok = newton.solve(q, 1.0);
  }
  out.q = q;
  out.iterations = newton.iterations;
  out.chord_steps = newton.chord_steps;
  out.residual_norm = system.static_residual(q).norm();
  if (ok && q.allFinite() && system.has_contact() && system.mean_contact_stress(q) < 0.0) {
    // A contact in tension (e.g. a negative brake pressure pulling the discs apart) is
    // outside the permanent-contact model: invalid input, not an equilibrium to analyse.
    out.status = Status::InvalidInput;
    std::ostringstream os;
    os << "the contact is in tension at the static equilibrium (mean contact stress " << system.mean_contact_stress(q)
       << " Pa < 0): the permanent-contact model needs a compressive static load (e.g. a positive pressure)";
    out.message = os.str();
  } else if (ok && q.allFinite()) {
    out.status = Status::Converged;
    out.message = "converged";
    if (system.has_contact() && system.min_contact_stress(q) < 0.0)
      out.message += " (warning: part of the contact is in tension at this equilibrium (the annulus of a lumped "
                     "model, contact pairs of an FE one), least stress " +
                     std::to_string(system.min_contact_stress(q)) + " Pa; the model assumes permanent contact)";
  } else {
    out.status = q.allFinite() ? Status::MaxIterations : Status::Diverged;
    std::ostringstream os;
    os << "static equilibrium not found: Newton with load stepping stopped at residual " << out.residual_norm
       << " after " << out.iterations << " iterations";
    out.message = os.str();
  }
  return out;
}

}  // namespace

EquilibriumResult solve_equilibrium(const MechanicalSystem& system, const EquilibriumOptions& options) {
  return solve(system, options, [](const MechanicalSystem& s, const Eigen::VectorXd& q, const Eigen::VectorXd& r) {
    return Eigen::VectorXd(Eigen::PartialPivLU<Eigen::MatrixXd>(s.tangent_stiffness(q)).solve(r));
  });
}

/// The tangent's LU. Its matrix outlives the factorisation: Eigen's UmfPackLU solves with a
/// reference to it.
struct SparseTangentLU {
  SparseMatrix K;
  Eigen::UmfPackLU<SparseMatrix> lu;
  bool analysed = false, factorised = false;

  /// Factorise K_t(q): the symbolic analysis again only if the pattern changed.
  bool factorise(SparseMatrix next) {
    const bool same = analysed && next.nonZeros() == K.nonZeros() && next.rows() == K.rows() &&
                      std::equal(next.outerIndexPtr(), next.outerIndexPtr() + next.outerSize() + 1, K.outerIndexPtr()) &&
                      std::equal(next.innerIndexPtr(), next.innerIndexPtr() + next.nonZeros(), K.innerIndexPtr());
    K = std::move(next);
    if (!same) {
      use_fill_reducing_ordering(lu);
      // Newton and its chord steps correct against the true residual (at 99,090 DOFs, 3 LUs
      // and 10 chord steps: 17.3 s to 14.3 s without refinement, the same steps and residual).
      without_refinement(lu);
      lu.analyzePattern(K);
      analysed = true;
    }
    lu.factorize(K);
    factorised = lu.info() == Eigen::Success;
    return factorised;
  }
};

std::shared_ptr<SparseTangentLU> make_sparse_tangent_lu() { return std::make_shared<SparseTangentLU>(); }

EquilibriumResult solve_equilibrium(const SparseSystem& system, const EquilibriumOptions& options) {
  const std::shared_ptr<SparseTangentLU> f = options.tangent ? options.tangent : make_sparse_tangent_lu();
  const bool kept = f->factorised && f->K.rows() == system.size() && options.initial_guess &&
                    options.initial_guess->size() == system.size();
  return solve(system, options, [f](const SparseSystem& s, const Eigen::VectorXd& q, const Eigen::VectorXd& r) {
    if (!f->factorise(s.tangent_stiffness(q))) return Eigen::VectorXd(Eigen::VectorXd::Constant(r.size(), std::nan("")));
    return Eigen::VectorXd(f->lu.solve(r));
  }, [f](const Eigen::VectorXd& r) { return Eigen::VectorXd(f->lu.solve(r)); }, kept);
}

std::string EquilibriumResult::report(const MechanicalSystem& system) const {
  std::ostringstream os;
  os << "static equilibrium: " << message << " (" << iterations << " Newton iterations"
     << (load_steps ? ", " + std::to_string(load_steps) + " load steps" : std::string()) << ", |R| = "
     << std::scientific << std::setprecision(2) << residual_norm << ")\n";
  const auto& dofs = *system.dofs;
  for (std::size_t i = 0; i < dofs.size(); ++i)
    os << "  " << std::left << std::setw(6) << dofs[i].name << std::right << std::setw(14) << std::setprecision(6)
       << q[static_cast<Eigen::Index>(i)] << ' ' << dofs[i].unit << '\n';
  return os.str();
}

}  // namespace whirl
