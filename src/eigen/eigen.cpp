#include "whirl/eigen.hpp"

#include "lapack.hpp"
#include "modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace whirl {

OperatingPoint linearise(const Model& model, const std::optional<Eigen::VectorXd>& initial_guess) {
  OperatingPoint p{model.assemble(), {}, {}};
  EquilibriumOptions eo;
  eo.initial_guess = initial_guess;
  p.equilibrium = solve_equilibrium(p.system, eo);
  if (p.equilibrium.status == Status::InvalidInput) throw std::invalid_argument(p.equilibrium.message);
  if (!p.equilibrium.ok()) throw std::runtime_error(p.equilibrium.message);
  p.state_matrix = p.system.state_matrix(p.equilibrium.q);
  return p;
}

namespace {

/// Below this size Eigen's EigenSolver is the faster. Measured with dgeev called directly:
/// at 30 states (the lumped brake's) it takes 1.5 times as long as Eigen's, at 100 1.6
/// times (OpenBLAS's overheads); at 236 they are even; at 946 dgeev is 3.7 times as fast
/// (bench/bench_dense).
constexpr int kLapackQrFrom = 256;

/// Eigen's EigenSolver after a diagonal similarity balancing B = D^-1 A D. Parlett-Reinsch,
/// powers of two, until the off-diagonal row and column norms match (as LAPACK's dgebal
/// without permutation, which at these sizes costs 8 % of the lumped brake's stability map
/// in OpenBLAS's norms and wakes its threads). Balancing only conditions the QR iteration:
/// a capped number of sweeps is always safe, and norms that overflow (entries near 1e308)
/// are left unscaled.
EigenDecomposition balanced_eigen_solver(const Eigen::MatrixXd& A, bool vectors) {
  constexpr int kMaxBalancingSweeps = 100;
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd B = A;
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  bool converged = false;
  for (int sweep = 0; sweep < kMaxBalancingSweeps && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = B.col(i).cwiseAbs().sum() - std::abs(B(i, i));
      const double r = B.row(i).cwiseAbs().sum() - std::abs(B(i, i));
      if (c == 0.0 || r == 0.0 || !std::isfinite(c + r)) continue;
      double f = 1.0;
      const double s = c + r;
      double cc = c, rr = r;
      while (cc < rr / 2.0) { cc *= 2.0; rr /= 2.0; f *= 2.0; }
      while (cc >= rr * 2.0) { cc /= 2.0; rr *= 2.0; f /= 2.0; }
      if ((cc + rr) < 0.95 * s) {
        converged = false;
        d[i] *= f;
        B.row(i) /= f;
        B.col(i) *= f;
      }
    }
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(B, vectors);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigen_decompose: the QR iteration did not converge");
  EigenDecomposition out{es.eigenvalues(), {}};
  if (vectors) out.vectors = d.asDiagonal() * es.eigenvectors();
  return out;
}

/// LAPACK's dgeev: balancing (dgebal, permutation and scaling), blocked Hessenberg
/// reduction, then the small-bulge multishift QR with aggressive early deflation.
EigenDecomposition lapack_eigen_solver(const Eigen::MatrixXd& A, bool vectors) {
  const int n = detail::lapack_size(A.rows(), "eigen_decompose");
  Eigen::MatrixXd B = A;
  Eigen::VectorXd wr(n), wi(n);
  Eigen::MatrixXd vr(vectors ? n : 1, vectors ? n : 1);
  const char jobvr = vectors ? 'V' : 'N';
  const int ldvr = static_cast<int>(vr.rows()), one = 1;
  double left = 0.0, size = 0.0;
  int lwork = -1, info = 0;
  dgeev_("N", &jobvr, &n, B.data(), &n, wr.data(), wi.data(), &left, &one, vr.data(), &ldvr, &size, &lwork, &info, 1, 1);
  lwork = static_cast<int>(size);
  Eigen::VectorXd work(std::max(lwork, 1));
  dgeev_("N", &jobvr, &n, B.data(), &n, wr.data(), wi.data(), &left, &one, vr.data(), &ldvr, work.data(), &lwork,
         &info, 1, 1);
  if (info != 0) throw std::runtime_error("eigen_decompose: the QR iteration did not converge");
  EigenDecomposition out;
  out.values.resize(n);
  for (int j = 0; j < n; ++j) out.values[j] = {wr[j], wi[j]};
  if (!vectors) return out;
  // A complex pair (wi[j] > 0, wi[j + 1] < 0) is stored as the real and imaginary parts
  // of the first vector in columns j and j + 1; the second is its conjugate.
  out.vectors.resize(n, n);
  for (int j = 0; j < n; ++j) {
    if (wi[j] == 0.0) {
      out.vectors.col(j) = vr.col(j).cast<std::complex<double>>();
    } else {
      out.vectors.col(j).real() = vr.col(j);
      out.vectors.col(j).imag() = vr.col(j + 1);
      out.vectors.col(j + 1) = out.vectors.col(j).conjugate();
      ++j;
    }
  }
  return out;
}

}  // namespace

EigenDecomposition eigen_decompose(const Eigen::MatrixXd& A, bool vectors) {
  if (!A.allFinite()) throw std::invalid_argument("eigen_decompose: the matrix has an infinite or NaN entry");
  if (A.rows() != A.cols()) throw std::invalid_argument("eigen_decompose: the matrix is not square");
  if (A.rows() == 0) return {};
  return A.rows() < kLapackQrFrom ? balanced_eigen_solver(A, vectors) : lapack_eigen_solver(A, vectors);
}

Eigen::VectorXcd normalise_eigenvector(const Eigen::VectorXcd& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  const std::complex<double> phase = std::abs(v[k]) > 0 ? std::conj(v[k]) / std::abs(v[k]) : 1.0;
  Eigen::VectorXcd out = (v * phase) / v.norm();
  out[k] = std::abs(out[k]);  // exactly real and positive, not up to round-off
  return out;
}

Eigenpair refine_eigenpair(const Eigen::MatrixXd& A, std::complex<double> guess, const Eigen::VectorXcd* start,
                           bool left) {
  const Eigen::Index N = A.rows(), n = N / 2;
  if (A.cols() != N || N % 2 != 0 || !A.topLeftCorner(n, n).isZero(0.0) ||
      !A.topRightCorner(n, n).isIdentity(0.0))
    throw std::invalid_argument("refine_eigenpair: the matrix is not a state matrix [[0, I], [X, Y]]");
  const auto X = A.bottomLeftCorner(n, n);
  const auto Y = A.bottomRightCorner(n, n);
  // T(lambda) = lambda^2 I - lambda Y - X.
  auto T = [&](std::complex<double> l) {
    Eigen::MatrixXcd t = (-l) * Y.cast<std::complex<double>>() - X.cast<std::complex<double>>();
    t.diagonal().array() += l * l;
    return t;
  };
  Eigenpair out;
  std::complex<double> lambda = guess;
  Eigen::VectorXcd u;
  if (start && start->size() == n) {
    u = *start;
  } else {
    // Inverse iteration at the guess: each solve with the nearly singular T(guess)
    // shrinks the other eigen-directions by |guess - lambda| / |guess - lambda_other|.
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(T(lambda));
    u = Eigen::VectorXcd::Ones(n);
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXcd next = lu.solve(u);
      if (!next.allFinite()) break;
      u = next / next.norm();
    }
  }
  u /= u.norm();
  const Eigen::VectorXcd c = u;  // c^H u = 1 fixes the scale of u
  Eigen::MatrixXcd J(n + 1, n + 1);
  Eigen::VectorXcd rhs(n + 1);
  // Newton converges quadratically, e_(k+1) ~ K e_k^2 with K ~ |lambda| / (distance to
  // the next eigenvalue): after a step of relative size 1e-9 the error is round-off.
  constexpr int kMaxIterations = 30;
  constexpr double kLastStep = 1e-9;
  for (int it = 0; it < kMaxIterations; ++it) {
    ++out.iterations;
    J.topLeftCorner(n, n) = T(lambda);
    rhs.head(n).noalias() = -J.topLeftCorner(n, n) * u;
    rhs[n] = 1.0 - c.dot(u);
    J.topRightCorner(n, 1) = 2.0 * lambda * u - Y * u;
    J.bottomLeftCorner(1, n) = c.adjoint();
    J(n, n) = 0.0;
    const Eigen::VectorXcd step = Eigen::PartialPivLU<Eigen::MatrixXcd>(J).solve(rhs);
    if (!step.allFinite()) break;
    u += step.head(n);
    lambda += step[n];
    if (std::abs(step[n]) <= kLastStep * std::abs(lambda) && step.head(n).norm() <= kLastStep * u.norm()) {
      out.converged = true;
      break;
    }
  }
  Eigen::VectorXcd v(N);
  v << u, lambda * u;
  out.value = lambda;
  out.vector = normalise_eigenvector(v);
  out.residual = (A * out.vector - lambda * out.vector).norm() / A.norm();
  if (!left) return out;
  // Left: w = (w1, w2) with w2^T T(lambda) = 0 and w1^T = w2^T (lambda I - Y); two
  // inverse-iteration steps on T(lambda)^T, singular to working precision.
  Eigen::VectorXcd w2;
  for (const double shift : {0.0, 1e-12}) {  // a zero pivot (exact singularity): shift off it
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(T(lambda * (1.0 + shift)).transpose());
    w2 = lu.solve(Eigen::VectorXcd::Ones(n));
    w2 = lu.solve(w2 / w2.norm());
    if (w2.allFinite()) break;
  }
  out.left.resize(N);
  out.left << lambda * w2 - Y.transpose() * w2, w2;
  out.left /= (out.left.transpose() * out.vector).value();
  out.converged = out.converged && out.left.allFinite();
  return out;
}

namespace {

/// The mode's eigenvalue fields (no vector).
Mode mode_of(std::complex<double> lambda) {
  Mode m;
  m.eigenvalue = lambda;
  m.real_part = lambda.real();
  m.frequency_hz = std::abs(lambda.imag()) / (2.0 * std::numbers::pi);
  m.damping_ratio = std::abs(lambda) > 0 ? -lambda.real() / std::abs(lambda) : 0.0;
  return m;
}

}  // namespace

Mode make_mode(std::complex<double> lambda, const Eigen::VectorXcd& vector, const std::vector<Dof>& dofs,
               std::size_t keep) {
  Mode m = mode_of(lambda);
  m.state_vector = normalise_eigenvector(vector);
  const auto n = static_cast<Eigen::Index>(dofs.size());
  const Eigen::VectorXd share = m.state_vector.head(n).cwiseAbs2();
  const double total = share.sum();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  keep = std::min(keep, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return share[a] > share[b]; });
  for (std::size_t k = 0; k < keep; ++k)
    m.dominant_dofs.emplace_back(dofs[static_cast<std::size_t>(order[k])].name, total > 0 ? share[order[k]] / total : 0.0);
  return m;
}

void summarise(StabilityResult& r) {
  std::sort(r.modes.begin(), r.modes.end(), [](const Mode& a, const Mode& b) {
    return a.frequency_hz != b.frequency_hz ? a.frequency_hz < b.frequency_hz : a.real_part < b.real_part;
  });
  r.max_real_part = -std::numeric_limits<double>::infinity();
  r.unstable_modes = 0;
  for (std::size_t i = 0; i < r.modes.size(); ++i) {
    if (r.modes[i].real_part > r.max_real_part) {
      r.max_real_part = r.modes[i].real_part;
      r.least_stable = i;
    }
    if (r.modes[i].real_part > 0) ++r.unstable_modes;
  }
  r.stable = r.unstable_modes == 0;
  r.status = Status::Converged;
  r.message = r.stable ? "stable" : std::to_string(r.unstable_modes) + " unstable mode(s)";
}

StabilityResult analyse_stability(const OperatingPoint& point, bool vectors) {
  StabilityResult r;
  r.equilibrium = point.equilibrium;
  const EigenDecomposition es = eigen_decompose(point.state_matrix, vectors);
  const auto& dofs = *point.system.dofs;
  for (Eigen::Index k = 0; k < es.values.size(); ++k) {
    const auto lambda = es.values[k];
    if (lambda.imag() < 0) continue;
    r.modes.push_back(vectors ? make_mode(lambda, es.vectors.col(k), dofs, dofs.size()) : mode_of(lambda));
  }
  summarise(r);
  return r;
}

StabilityResult analyse_stability(const Model& model) { return analyse_stability(linearise(model)); }

std::string StabilityResult::report(std::size_t max_modes) const {
  std::ostringstream os;
  os << "linear stability: " << message << " (max real part " << std::scientific << std::setprecision(4)
     << max_real_part << " 1/s)\n";
  os << "  mode  frequency_hz   real_part_1/s  damping_ratio  dominant DOFs\n";
  const std::size_t count = max_modes ? std::min(max_modes, modes.size()) : modes.size();
  for (std::size_t i = 0; i < count; ++i) {
    const Mode& m = modes[i];
    os << "  " << std::setw(4) << i + 1 << std::fixed << std::setprecision(3) << std::setw(12) << m.frequency_hz
       << std::scientific << std::setprecision(4) << std::setw(15) << m.real_part << std::fixed << std::setprecision(5)
       << std::setw(14) << m.damping_ratio << "   ";
    for (std::size_t k = 0; k < 3 && k < m.dominant_dofs.size(); ++k)
      os << m.dominant_dofs[k].first << ' ' << std::setprecision(0) << 100 * m.dominant_dofs[k].second << "% ";
    os << (m.real_part > 0 ? " UNSTABLE" : "") << (i == least_stable ? " <- least stable" : "") << '\n';
  }
  return os.str();
}

// ---------------------------------------------------------------- sweep

void SweepOptions::validate() const {
  if (steps < 2) throw std::invalid_argument("SweepOptions::steps must be >= 2, got " + std::to_string(steps));
  if (!std::isfinite(from) || !std::isfinite(to) || from == to)
    throw std::invalid_argument("SweepOptions: the range [" + std::to_string(from) + ", " + std::to_string(to) +
                                "] must be finite and non-empty");
}

namespace {

/// Greedy assignment of the modes to the branches on MAC (|v_prev^H v|^2 of unit vectors)
/// with a penalty on the eigenvalue jump, so that crossing and coalescing modes keep their
/// identity; -1 for a branch left without a mode. A pair below min_mac is no match unless the
/// eigenvalue moved by less than 1e-3 of itself (a degenerate doublet, whose vectors are any
/// basis of their plane).
std::vector<int> assign_branches(const std::vector<Mode>& previous, const std::vector<Mode>& modes, double min_mac) {
  const auto nb = static_cast<int>(previous.size()), nc = static_cast<int>(modes.size());
  double scale = 0.0;
  for (const Mode& m : previous) scale = std::max(scale, std::abs(m.eigenvalue));
  std::vector<std::tuple<double, int, int>> candidates;
  for (int b = 0; b < nb; ++b)
    for (int c = 0; c < nc; ++c) {
      const Mode &from = previous[static_cast<std::size_t>(b)], &to = modes[static_cast<std::size_t>(c)];
      const double mac = std::norm(from.state_vector.dot(to.state_vector));
      const double jump = std::abs(to.eigenvalue - from.eigenvalue);
      if (mac >= min_mac || jump <= 1e-3 * std::abs(from.eigenvalue)) candidates.emplace_back(1.0 - mac + jump / scale, b, c);
    }
  std::sort(candidates.begin(), candidates.end());
  std::vector<int> assigned(static_cast<std::size_t>(nb), -1);
  std::vector<bool> used(static_cast<std::size_t>(nc), false);
  for (const auto& [cost, b, c] : candidates) {
    if (assigned[static_cast<std::size_t>(b)] >= 0 || used[static_cast<std::size_t>(c)]) continue;
    assigned[static_cast<std::size_t>(b)] = c;
    used[static_cast<std::size_t>(c)] = true;
  }
  return assigned;
}

}  // namespace

SweepResult track_modes(Model model, const SweepOptions& options, const SweepModes& modes_at, double min_mac) {
  options.validate();
  (void)model.parameter(options.parameter);  // unknown name -> invalid_argument
  SweepResult out;
  out.parameter = options.parameter;
  std::optional<Eigen::VectorXd> guess;
  std::vector<Mode> branches;  // each branch's last mode
  int empty = 0;
  for (int k = 0; k < options.steps; ++k) {
    const double p = options.from + (options.to - options.from) * k / (options.steps - 1);
    model.set(options.parameter, p);
    std::vector<Mode> modes;
    try {
      modes = modes_at(model, guess);
    } catch (const std::exception& e) {
      if (is_input_error(e)) throw;
      out.status = Status::NotFound;
      out.message = options.parameter + " = " + std::to_string(p) + ": " + e.what();
      return out;
    }
    std::vector<std::complex<double>> row;
    if (k == 0) {
      std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) { return a.eigenvalue.imag() < b.eigenvalue.imag(); });
      for (const Mode& m : modes) {
        row.push_back(m.eigenvalue);
        std::vector<std::string> names;
        for (std::size_t t = 0; t < 2 && t < m.dominant_dofs.size(); ++t) names.push_back(m.dominant_dofs[t].first);
        out.branch_dofs.push_back(names);
      }
      branches = std::move(modes);
    } else {
      const std::vector<int> assigned = assign_branches(branches, modes, min_mac);
      for (std::size_t b = 0; b < branches.size(); ++b) {
        if (assigned[b] < 0) {  // empty, never a number: the branch keeps its last mode to be met again
          row.emplace_back(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
          ++empty;
          continue;
        }
        branches[b] = modes[static_cast<std::size_t>(assigned[b])];
        row.push_back(branches[b].eigenvalue);
      }
    }
    out.values.push_back(p);
    out.eigenvalues.push_back(row);
    if (options.progress) options.progress(k + 1, options.steps);
  }
  out.status = Status::Converged;
  out.message = "swept " + std::to_string(options.steps) + " values of " + options.parameter;
  if (empty > 0)
    out.message += "; " + std::to_string(empty) +
                   " branch values are empty (a mode that left the band, or matched neither by MAC nor by its eigenvalue)";
  return out;
}

SweepResult sweep(Model model, const SweepOptions& options) {
  const auto modes_at = [](const Model& m, std::optional<Eigen::VectorXd>& guess) {
    const OperatingPoint op = linearise(m, guess);
    guess = op.equilibrium.q;
    const EigenDecomposition es = eigen_decompose(op.state_matrix, true);
    std::vector<Mode> modes;
    for (Eigen::Index c = 0; c < es.values.size(); ++c)
      if (es.values[c].imag() >= 0) modes.push_back(make_mode(es.values[c], es.vectors.col(c), *op.system.dofs, 2));
    return modes;
  };
  return track_modes(std::move(model), options, modes_at, 0.0);
}

}  // namespace whirl
