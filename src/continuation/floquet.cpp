// Floquet multipliers of a limit cycle: monodromy matrix from the variational
// equations, and Hill's method on a harmonic-balance solution (method.md section 12).

#include "whirl/floquet.hpp"

#include "whirl/dense_lu.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "whirl/eigen.hpp"
#include "whirl/integrate.hpp"

namespace whirl {

void FloquetOptions::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("whirl::FloquetOptions::" + what); };
  if (!(rtol > 0.0 && rtol < 1.0)) bad("rtol = " + std::to_string(rtol) + ", expected in (0, 1)");
  if (!(atol >= 0.0)) bad("atol = " + std::to_string(atol) + ", expected >= 0");
  if (max_steps < 1) bad("max_steps = " + std::to_string(max_steps) + ", expected >= 1");
  if (!(stability_tolerance >= 0.0 && stability_tolerance < 1.0))
    bad("stability_tolerance = " + std::to_string(stability_tolerance) + ", expected in [0, 1)");
  if (!(scale_floor > 0.0 && scale_floor <= 1.0)) bad("scale_floor = " + std::to_string(scale_floor) + ", expected in (0, 1]");
  if (collocation_steps < 0 || collocation_steps > kMaxCollocationSteps)
    bad("collocation_steps = " + std::to_string(collocation_steps) + ", expected in [0, " +
        std::to_string(kMaxCollocationSteps) + "]");
}

std::string_view to_string(FloquetMethod method) noexcept {
  switch (method) {
    case FloquetMethod::Hill: return "hill";
    case FloquetMethod::Collocation: return "collocation";
    default: return "monodromy";
  }
}

namespace detail {
namespace {

/// The orbit and its variational equation in scaled, centred coordinates
/// u = S^-1 (y - c): state [u; vec(Phi_u)] of size n + n^2 (column-major Phi).
/// rhs uses mutable buffers: one object per integration (not thread-safe).
class VariationalSystem final : public FirstOrderSystem {
 public:
  VariationalSystem(const FirstOrderSystem& f, Eigen::VectorXd centre, Eigen::VectorXd scale)
      : f_(f), n_(f.dimension()), c_(std::move(centre)), s_(std::move(scale)), inv_s_(s_.cwiseInverse()), y_(n_), fy_(n_), jac_(n_, n_) {}
  [[nodiscard]] Eigen::Index dimension() const override { return n_ + n_ * n_; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) const override {
    scaled_jacobian(x.head(n_));
    f_.rhs(y_, fy_);
    dx.head(n_) = fy_.cwiseProduct(inv_s_);
    const Eigen::Map<const Eigen::MatrixXd> phi(x.data() + n_, n_, n_);
    Eigen::Map<Eigen::MatrixXd> dphi(dx.data() + n_, n_, n_);
    dphi.noalias() = jac_ * phi;
  }
  /// Exact in the u and Phi blocks; d(J_u Phi)/du by central differences of J.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> jac) const override {
    jac.setZero();
    const Eigen::Map<const Eigen::MatrixXd> phi(x.data() + n_, n_, n_);
    Eigen::VectorXd u = x.head(n_);
    for (Eigen::Index i = 0; i < n_; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(u[i]));
      u[i] += h;
      scaled_jacobian(u);
      const Eigen::MatrixXd jp = jac_ * phi;
      u[i] -= 2 * h;
      scaled_jacobian(u);
      const Eigen::MatrixXd jm = jac_ * phi;
      u[i] += h;
      const Eigen::MatrixXd d = (jp - jm) / (2 * h);
      jac.col(i).tail(n_ * n_) = Eigen::Map<const Eigen::VectorXd>(d.data(), n_ * n_);
    }
    scaled_jacobian(u);
    jac.topLeftCorner(n_, n_) = jac_;
    for (Eigen::Index k = 0; k < n_; ++k) jac.block(n_ + k * n_, n_ + k * n_, n_, n_) = jac_;
  }
  /// y(u) and J_u = S^-1 J(y) S into the buffers.
  void scaled_jacobian(const Eigen::Ref<const Eigen::VectorXd>& u) const {
    y_ = c_ + s_.cwiseProduct(u);
    f_.jacobian(y_, jac_);
    jac_.array().colwise() *= inv_s_.array();          // rows by 1 / s (no temporary)
    jac_.array().rowwise() *= s_.transpose().array();  // columns by s
  }

 private:
  const FirstOrderSystem& f_;
  Eigen::Index n_;
  Eigen::VectorXd c_, s_, inv_s_;
  mutable Eigen::VectorXd y_, fy_;
  mutable Eigen::MatrixXd jac_;
};

}  // namespace

void classify_multipliers(FloquetResult& r, const Eigen::VectorXcd& multipliers, const Eigen::MatrixXcd& vectors,
                          const Eigen::VectorXd& flow, double stability_tolerance) {
  const Eigen::Index n = multipliers.size();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    const double ma = std::abs(multipliers[a]), mb = std::abs(multipliers[b]);
    if (ma != mb) return ma > mb;
    return multipliers[a].imag() > multipliers[b].imag();
  });
  r.multipliers.resize(n);
  r.moduli.resize(n);
  const bool have_vectors = vectors.cols() == n && flow.size() == vectors.rows() && flow.norm() > 0.0;
  Eigen::VectorXd alignment = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index j = order[static_cast<std::size_t>(k)];
    r.multipliers[k] = multipliers[j];
    r.moduli[k] = std::abs(multipliers[j]);
    if (have_vectors) {
      const Eigen::VectorXcd v = vectors.col(j);
      const double nv = v.norm();
      if (nv > 0.0) alignment[k] = std::abs(v.dot(flow.cast<std::complex<double>>())) / (nv * flow.norm());
    }
  }
  // Trivial multiplier: closest to 1, unless eigenvectors tell which of the
  // candidates near 1 carries the flow direction (near a Hopf point or a fold a
  // second multiplier sits close to 1 and distance alone is ambiguous).
  Eigen::Index best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double d = std::abs(r.multipliers[k] - 1.0);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  if (have_vectors) {
    double best_alignment = -1.0;
    for (Eigen::Index k = 0; k < n; ++k)
      if (std::abs(r.multipliers[k] - 1.0) <= kTrivialSearchRadius && alignment[k] > best_alignment) {
        best_alignment = alignment[k];
        best = k;
      }
  }
  r.trivial_index = best;
  r.trivial_multiplier = r.multipliers[best];
  r.trivial_error = std::abs(r.trivial_multiplier - 1.0);
  r.max_nontrivial_modulus = 0.0;
  r.unstable_count = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k == best) continue;
    r.max_nontrivial_modulus = std::max(r.max_nontrivial_modulus, r.moduli[k]);
    if (r.moduli[k] >= 1.0 - stability_tolerance) ++r.unstable_count;
  }
  r.stable = r.unstable_count == 0;
}

}  // namespace detail

FloquetResult floquet_multipliers(const FirstOrderSystem& system, const Eigen::VectorXd& y0_on_cycle, double period_s,
                                  const FloquetOptions& options) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n = system.dimension();
  if (y0_on_cycle.size() != n)
    throw std::invalid_argument("whirl::floquet_multipliers: y0_on_cycle has " + std::to_string(y0_on_cycle.size()) +
                                " entries, the system has dimension " + std::to_string(n));
  if (!(period_s > 0.0) || !std::isfinite(period_s))
    throw std::invalid_argument("whirl::floquet_multipliers: period_s = " + std::to_string(period_s) +
                                ", expected a finite value > 0");
  FloquetResult r;
  r.method = FloquetMethod::Monodromy;
  r.period_s = period_s;

  // Pass 1: the orbit alone, to measure the component ranges (the scales).
  IntegrationOptions io;
  io.method = IntegrationMethod::Adaptive;
  io.t_end_s = period_s;
  io.sample_dt_s = period_s / 64.0;
  io.rtol = options.rtol;
  // Pass 1 only sets the scales (and the closure check): an absolute floor
  // relative to the state's size (ARKODE needs atol > 0 where y vanishes).
  io.atol = std::max(options.rtol * 1e-3 * y0_on_cycle.cwiseAbs().maxCoeff(), 1e-300);
  io.stop_when_settled = false;
  io.max_steps = options.max_steps;
  io.monitor = {0};
  io.divergence_bound = 1e300;
  const IntegrationResult orbit = integrate(system, y0_on_cycle, io);
  r.steps += orbit.steps;
  if (orbit.status != Status::Converged || orbit.sample_states.rows() < 2) {
    r.status = orbit.status == Status::Converged ? Status::Diverged : orbit.status;
    r.message = "integration of the orbit over one period failed: " + orbit.message;
    return r;
  }
  const Eigen::VectorXd hi = orbit.sample_states.colwise().maxCoeff().transpose();
  const Eigen::VectorXd lo = orbit.sample_states.colwise().minCoeff().transpose();
  const Eigen::VectorXd range = hi - lo;
  const double largest = range.maxCoeff();
  if (!(largest > 0.0)) {
    r.status = Status::InvalidInput;
    r.message = "the orbit through y0 does not move (an equilibrium?)";
    return r;
  }
  const Eigen::VectorXd scale = range.cwiseMax(options.scale_floor * largest);
  const Eigen::VectorXd centre = 0.5 * (hi + lo);
  r.closure_error = (orbit.final_state - y0_on_cycle).cwiseAbs().maxCoeff() / largest;

  // Pass 2: orbit and Phi_u together, Phi_u(0) = I.
  const detail::VariationalSystem variational(system, centre, scale);
  Eigen::VectorXd x0(n + n * n);
  x0.head(n) = (y0_on_cycle - centre).cwiseQuotient(scale);
  Eigen::Map<Eigen::MatrixXd>(x0.data() + n, n, n).setIdentity();
  io.sample_dt_s = period_s / 4.0;
  io.atol = options.atol;
  io.max_output_points = 8;
  const IntegrationResult var = integrate(variational, x0, io);
  r.steps += var.steps;
  r.rhs_evaluations = var.rhs_evaluations;
  if (var.status != Status::Converged || var.final_state.size() != x0.size()) {
    r.status = var.status == Status::Converged ? Status::Diverged : var.status;
    r.message = "integration of the variational equations failed: " + var.message;
    return r;
  }
  const Eigen::MatrixXd monodromy = Eigen::Map<const Eigen::MatrixXd>(var.final_state.data() + n, n, n);
  if (!monodromy.allFinite()) {
    r.status = Status::Diverged;
    r.message = "the monodromy matrix is not finite";
    return r;
  }
  const EigenDecomposition es = eigen_decompose(monodromy, true);
  Eigen::VectorXd flow(n);
  system.rhs(y0_on_cycle, flow);
  flow = flow.cwiseQuotient(scale);
  detail::classify_multipliers(r, es.values, es.vectors, flow, options.stability_tolerance);
  r.exponents.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) r.exponents[k] = std::log(r.multipliers[k]) / period_s;
  r.status = Status::Converged;
  std::ostringstream os;
  os << std::setprecision(3) << "monodromy over T = " << period_s << " s: trivial multiplier off 1 by " << r.trivial_error
     << ", largest non-trivial modulus " << r.max_nontrivial_modulus << (r.stable ? " (stable)" : " (not stable)");
  r.message = os.str();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

namespace {

/// y*(t) of a Fourier series (n x (2H+1)) at phase theta = w t.
Eigen::VectorXd fourier_value(const Eigen::MatrixXd& c, double theta) {
  Eigen::VectorXd y = c.col(0);
  for (Eigen::Index k = 1; 2 * k < c.cols(); ++k) {
    const double kt = static_cast<double>(k) * theta;
    y += std::cos(kt) * c.col(2 * k - 1) + std::sin(kt) * c.col(2 * k);
  }
  return y;
}

/// Whether jac = [[0, I], [P, Q]] exactly: a second-order system in its state (x, v).
bool second_order_form(const Eigen::MatrixXd& jac) {
  const Eigen::Index n = jac.rows(), m = n / 2;
  if (n == 0 || n % 2 != 0) return false;
  return (jac.topLeftCorner(m, m).array() == 0.0).all() &&
         (jac.topRightCorner(m, m).array() == Eigen::MatrixXd::Identity(m, m).array()).all();
}

/// Steps of the 3-stage Gauss-Legendre collocation (order 6) of Phi' = J(t) Phi: c = 1/2 -
/// s/10, 1/2, 1/2 + s/10 with s = sqrt(15), b = (5, 8, 5) / 18, the classical a_ij; the
/// stages K_i = J_i (Phi + h sum_j a_ij K_j), then Phi += h sum_i b_i K_i.
class GaussCollocation {
 public:
  static constexpr std::size_t kStages = 3;
  static inline const double s15 = std::sqrt(15.0);
  static inline const std::array<double, kStages> c{0.5 - s15 / 10.0, 0.5, 0.5 + s15 / 10.0};

  explicit GaussCollocation(double h) : h_(h) {
    for (std::size_t i = 0; i < kStages; ++i)
      for (std::size_t l = 0; l < kStages; ++l) {
        a2_[i][l] = 0.0;
        for (std::size_t j = 0; j < kStages; ++j) a2_[i][l] += a_[i][j] * a_[j][l];
        ba_[l] += b_[i] * a_[i][l];
      }
  }

  /// One step of Phi at the stage Jacobians `jac`; true when it took the second-order form.
  bool step(const std::array<Eigen::MatrixXd, kStages>& jac, Eigen::MatrixXd& phi) {
    const bool second_order = std::all_of(jac.begin(), jac.end(), second_order_form);
    if (second_order) velocity_stages(jac, phi);
    else all_stages(jac, phi);
    return second_order;
  }

 private:
  /// The 3n stage system (I - h [a_ij J_i]) K = [J_i Phi].
  void all_stages(const std::array<Eigen::MatrixXd, kStages>& jac, Eigen::MatrixXd& phi) {
    const Eigen::Index n = phi.rows();
    Eigen::MatrixXd stage(3 * n, 3 * n), rhs(3 * n, n);
    for (std::size_t i = 0; i < kStages; ++i) {
      const Eigen::Index r = static_cast<Eigen::Index>(i) * n;
      for (std::size_t j = 0; j < kStages; ++j)
        stage.block(r, static_cast<Eigen::Index>(j) * n, n, n) = -h_ * a_[i][j] * jac[i];
      rhs.middleRows(r, n).noalias() = jac[i] * phi;
    }
    stage.diagonal().array() += 1.0;
    lu_.compute(std::move(stage));
    const Eigen::MatrixXd k = lu_.solve(std::move(rhs));
    for (std::size_t i = 0; i < kStages; ++i) phi += h_ * b_[i] * k.middleRows(static_cast<Eigen::Index>(i) * n, n);
  }

  /// J_i = [[0, I], [P_i, Q_i]] (docs/method.md section 12): K_i = (X_i, V_i) with
  /// X_i = Phi_v + h sum_l a_il V_l, so that the velocity stages solve the 3m system
  /// V_i - sum_l (h^2 (a^2)_il P_i + h a_il Q_i) V_l = P_i (Phi_x + h c_i Phi_v) + Q_i Phi_v
  /// (a quarter of the rows, an eighth of the factorisation), and the step is
  /// Phi_x += h Phi_v + h^2 sum_l (b^T a)_l V_l, Phi_v += h sum_i b_i V_i.
  void velocity_stages(const std::array<Eigen::MatrixXd, kStages>& jac, Eigen::MatrixXd& phi) {
    const Eigen::Index n = phi.rows(), m = n / 2;
    Eigen::MatrixXd stage(3 * m, 3 * m), rhs(3 * m, n);
    const auto x = phi.topRows(m), v = phi.bottomRows(m);
    for (std::size_t i = 0; i < kStages; ++i) {
      const Eigen::Index r = static_cast<Eigen::Index>(i) * m;
      const auto p = jac[i].bottomLeftCorner(m, m), q = jac[i].bottomRightCorner(m, m);
      for (std::size_t l = 0; l < kStages; ++l)
        stage.block(r, static_cast<Eigen::Index>(l) * m, m, m) = -h_ * h_ * a2_[i][l] * p - h_ * a_[i][l] * q;
      rhs.middleRows(r, m).noalias() = p * (x + h_ * c[i] * v);
      rhs.middleRows(r, m).noalias() += q * v;
    }
    stage.diagonal().array() += 1.0;
    lu_.compute(std::move(stage));
    const Eigen::MatrixXd k = lu_.solve(std::move(rhs));
    phi.topRows(m) += h_ * phi.bottomRows(m);
    for (std::size_t l = 0; l < kStages; ++l) {
      const auto kl = k.middleRows(static_cast<Eigen::Index>(l) * m, m);
      phi.topRows(m) += h_ * h_ * ba_[l] * kl;
      phi.bottomRows(m) += h_ * b_[l] * kl;
    }
  }

  double h_;
  std::array<double, kStages> b_{5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
  double a_[kStages][kStages] = {{5.0 / 36.0, 2.0 / 9.0 - s15 / 15.0, 5.0 / 36.0 - s15 / 30.0},
                                 {5.0 / 36.0 + s15 / 24.0, 2.0 / 9.0, 5.0 / 36.0 - s15 / 24.0},
                                 {5.0 / 36.0 + s15 / 30.0, 2.0 / 9.0 + s15 / 15.0, 5.0 / 36.0}};
  double a2_[kStages][kStages]{};
  std::array<double, kStages> ba_{};
  DenseLU lu_;
};

}  // namespace

FloquetResult floquet_on_orbit(const FirstOrderSystem& system, const Eigen::MatrixXd& coefficients, double omega_rad_s,
                               const FloquetOptions& options) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n = system.dimension();
  if (coefficients.rows() != n || coefficients.cols() % 2 == 0)
    throw std::invalid_argument("whirl::floquet_on_orbit: coefficients are " + std::to_string(coefficients.rows()) +
                                " x " + std::to_string(coefficients.cols()) + ", expected " + std::to_string(n) +
                                " x (2H+1)");
  if (!(omega_rad_s > 0.0) || !std::isfinite(omega_rad_s))
    throw std::invalid_argument("whirl::floquet_on_orbit: omega_rad_s = " + std::to_string(omega_rad_s) +
                                ", expected a finite value > 0");
  FloquetResult r;
  r.method = FloquetMethod::Collocation;
  r.period_s = 2 * std::numbers::pi / omega_rad_s;
  Eigen::MatrixXd j1(n, n);
  int steps = options.collocation_steps;
  if (steps == 0) {
    system.jacobian(fourier_value(coefficients, 0.0), j1);
    const double rho = eigen_decompose(j1, false).values.cwiseAbs().maxCoeff();
    steps = static_cast<int>(std::clamp(std::ceil(r.period_s * rho / 3.0), 48.0, double(kMaxCollocationSteps)));
  }
  const double h = r.period_s / steps;
  GaussCollocation rule(h);
  std::array<Eigen::MatrixXd, GaussCollocation::kStages> jac{j1, j1, j1};
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(n, n);
  int second_order_steps = 0;
  for (int k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < jac.size(); ++i)
      system.jacobian(fourier_value(coefficients, omega_rad_s * h * (k + GaussCollocation::c[i])), jac[i]);
    second_order_steps += rule.step(jac, phi) ? 1 : 0;
  }
  r.steps = steps;
  r.rhs_evaluations = 3L * steps;
  if (!phi.allFinite()) {
    r.status = Status::Diverged;
    r.message = "the monodromy matrix is not finite";
    return r;
  }
  const EigenDecomposition es = eigen_decompose(phi, true);
  Eigen::VectorXd flow(n);
  system.rhs(fourier_value(coefficients, 0.0), flow);
  detail::classify_multipliers(r, es.values, es.vectors, flow, options.stability_tolerance);
  r.exponents.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) r.exponents[k] = std::log(r.multipliers[k]) / r.period_s;
  r.status = Status::Converged;
  std::ostringstream os;
  os << std::setprecision(3) << "3-stage Gauss collocation (" << steps << " steps"
     << (second_order_steps == steps ? ", on the velocity stages" : "") << "): trivial multiplier off 1 by "
     << r.trivial_error << ", largest non-trivial modulus " << r.max_nontrivial_modulus
     << (r.stable ? " (stable)" : " (not stable)");
  r.message = os.str();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

FloquetResult hill_floquet(HarmonicBalanceProblem& problem, const Eigen::VectorXd& z, const FloquetOptions& options) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  if (z.size() != problem.unknown_count())
    throw std::invalid_argument("whirl::hill_floquet: z has " + std::to_string(z.size()) + " entries, expected " +
                                std::to_string(problem.unknown_count()));
  const Eigen::Index n = problem.dimension(), m = problem.coefficient_count();
  const double omega = z[problem.omega_index()];
  FloquetResult r;
  r.method = FloquetMethod::Hill;
  r.period_s = 2 * std::numbers::pi / omega;
  const Eigen::MatrixXd V = problem.unpack_coefficients(z);
  Eigen::MatrixXd hill(m, m);
  problem.nonlinear_jacobian(V, hill);
  hill -= problem.derivative_matrix(omega);
  const EigenDecomposition es = eigen_decompose(hill, true);
  // One representative per family lambda + i k w: the n smallest |Im lambda|.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(es.values[a].imag()) < std::abs(es.values[b].imag());
  });
  Eigen::VectorXcd lambda(n), mult(n);
  Eigen::MatrixXcd vectors(m, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index j = order[static_cast<std::size_t>(k)];
    lambda[k] = es.values[j];
    mult[k] = std::exp(es.values[j] * r.period_s);
    vectors.col(k) = es.vectors.col(j);
  }
  // The trivial eigenvector is the Fourier image of y*'(t): D(w) V.
  const Eigen::VectorXd flow = omega * problem.frequency_column(z);  // D(w) V, D linear in w
  detail::classify_multipliers(r, mult, vectors, flow, options.stability_tolerance);
  r.exponents.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) r.exponents[k] = std::log(r.multipliers[k]) / r.period_s;
  r.status = Status::Converged;
  std::ostringstream os;
  os << std::setprecision(3) << "Hill's method (H = " << problem.harmonics() << "): trivial multiplier off 1 by "
     << r.trivial_error << ", largest non-trivial modulus " << r.max_nontrivial_modulus
     << (r.stable ? " (stable)" : " (not stable)");
  r.message = os.str();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::string FloquetResult::report() const {
  std::ostringstream os;
  os << "Floquet (" << to_string(method) << "): " << to_string(status) << " - " << message << '\n';
  os << std::setprecision(6) << "  period " << period_s << " s, " << multipliers.size() << " multipliers";
  if (method == FloquetMethod::Monodromy) os << ", closure error " << closure_error << ", steps " << steps;
  os << ", wall " << wall_s << " s\n";
  const Eigen::Index shown = std::min<Eigen::Index>(multipliers.size(), 8);
  for (Eigen::Index k = 0; k < shown; ++k)
    os << "  " << (k == trivial_index ? "*" : " ") << std::setw(14) << multipliers[k].real() << std::showpos
       << std::setw(14) << multipliers[k].imag() << "i" << std::noshowpos << "   |mu| = " << moduli[k] << '\n';
  if (shown < multipliers.size()) os << "  ... (" << multipliers.size() - shown << " more)\n";
  return os.str();
}

}  // namespace whirl
