/// \file newton_matrix.cpp
/// The bordered Newton matrix of the harmonic balance, factorised by condensation
/// onto the inputs of the non-linear forces (Woodbury identity on the
/// per-harmonic blocks of the linear part), with a dense fallback
/// (harmonic_balance.hpp, BorderedNewtonMatrix).
///
/// Notation: z = [vec(V); extras], nc = n(2H+1) Fourier unknowns. L0 = D(w) - I (x) A:
/// harmonic 0 is the block -A0 on a_0 (A0 = A plus the mean tangent of g), harmonic
/// h >= 1 the block [[-A, h w I], [-h w I, -A]] on (a_h, b_h) (the pair is contiguous
/// in z). The rest of dF_NL/dV factors as (I (x) P) Bn (I (x) G), with G (s x n) and
/// P (n x r) one of two choices:
///   - the input states S and the active rows R: G = P_S^T, P = P_R, and Bn the
///     Jacobian's block on them (less A, and less A0 - A on harmonic 0);
///   - point forces g = P phi(G y) (LinearSplit::point_forces), when they have fewer
///     arguments than g has inputs: Bn is Appendix D's J of diag(phi'(G y(t))), less its
///     mean on harmonic 0.
/// The Woodbury identity is applied to
///   K = K1 + U W,   K1 = diag(L0, I_k),
///   U = [[-(I (x) P) Bn, C, 0], [0, 0, I]],   W = [[I (x) G, 0], [0, I], [B^T, E - I]],
///   K^-1 f = g - K1^-1 U Cap^-1 W g,   g = K1^-1 f,   Cap = I + W K1^-1 U,
/// a (s(2H+1) + 2k)-square capacitance matrix, regular exactly when K is (the borders
/// stay in the capacitance: L0 bordered by C and B can be singular when K is not).
/// |K| |x| in the backward error is taken as |L0| |x| + |P| |Bn| |G| |x| + ..., exact for
/// the selections and an upper bound for point forces. L0's blocks are solved as complex
/// n x n matrices, and for a mechanical A = [[0, I], [-K, -C]] through their halves, the
/// dynamic stiffness (factorise_blocks).

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include <Eigen/SparseCore>

#include "whirl/harmonic_balance.hpp"

namespace whirl {
namespace {

/// Row scales 1 / max |row| (1 for an empty row): partial pivoting then compares rows of
/// one size, which matters in mechanical states (entries 1 next to stiffness / mass ~1e9).
Eigen::VectorXd row_scales(const Eigen::MatrixXd& m) {
  Eigen::VectorXd s = m.cwiseAbs().rowwise().maxCoeff();
  for (Eigen::Index i = 0; i < s.size(); ++i) s[i] = s[i] > 0.0 ? 1.0 / s[i] : 1.0;
  return s;
}

/// (I_Q (x) m) v: m applied to each of the Q coefficient blocks of v's rows
/// (v has Q m.cols() rows, coefficient-major).
Eigen::MatrixXd per_coefficient(const Eigen::MatrixXd& m, const Eigen::MatrixXd& v) {
  const Eigen::Index q = m.cols() == 0 ? 0 : v.rows() / m.cols();
  Eigen::MatrixXd out(q * m.rows(), v.cols());
  for (Eigen::Index c = 0; c < q; ++c) out.middleRows(c * m.rows(), m.rows()).noalias() = m * v.middleRows(c * m.cols(), m.cols());
  return out;
}

/// The rows of the identity at `states` (|states| x n), or their columns (n x |states|).
Eigen::MatrixXd selection(const std::vector<Eigen::Index>& states, Eigen::Index n, bool columns) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(states.size()), n);
  for (std::size_t i = 0; i < states.size(); ++i) out(static_cast<Eigen::Index>(i), states[i]) = 1.0;
  if (columns) out.transposeInPlace();
  return out;
}

/// Backward error of x as a solution of K x = f: max_i |f - K x|_i / (|K| |x| + |f|)_i.
double backward_error(const Eigen::VectorXd& residual, const Eigen::VectorXd& abs_kx, const Eigen::VectorXd& f) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const double scale = abs_kx[i] + std::abs(f[i]);
    if (scale > 0.0) worst = std::max(worst, std::abs(residual[i]) / scale);
  }
  return worst;
}

}  // namespace

Eigen::Index BorderedNewtonMatrix::dense_size() const noexcept {
  return condensed_ ? g_.rows() * (2 * harmonics_ + 1) + 2 * k_ : nc_ + k_;
}

Status BorderedNewtonMatrix::factorise(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                                       const Eigen::MatrixXd& C, const Eigen::MatrixXd& B, const Eigen::MatrixXd& E,
                                       double rcond_floor) {
  n_ = problem.dimension();
  nc_ = problem.coefficient_count();
  harmonics_ = problem.harmonics();
  k_ = C.cols();
  if (z.size() != problem.unknown_count() || C.rows() != nc_ || B.rows() != nc_ || B.cols() != k_ ||
      E.rows() != k_ || E.cols() != k_)
    throw std::invalid_argument("whirl::BorderedNewtonMatrix::factorise: z has " + std::to_string(z.size()) +
                                " entries, C is " + std::to_string(C.rows()) + " x " + std::to_string(C.cols()) +
                                ", B " + std::to_string(B.rows()) + " x " + std::to_string(B.cols()) + ", E " +
                                std::to_string(E.rows()) + " x " + std::to_string(E.cols()) + "; expected z of " +
                                std::to_string(problem.unknown_count()) + ", C and B of " + std::to_string(nc_) +
                                " rows with k columns, E k x k");
  C_ = C;
  B_ = B;
  E_ = E;
  omega_ = z[problem.omega_index()];
  const auto split = problem.system().linear_split();
  if (split && factorise_condensed(problem, z, *split, omega_, rcond_floor)) return Status::Converged;
  return factorise_dense(problem, z, omega_, rcond_floor);
}

bool BorderedNewtonMatrix::nonlinear_factors(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                                             const LinearSplit& split) {
  const auto& pf = split.point_forces;
  const Eigen::Index inputs = static_cast<Eigen::Index>(split.nonlinear_inputs.size());
  if (pf && pf->inputs.rows() > 0 && pf->inputs.rows() < inputs) {
    // Point forces: Bn = Appendix D's J of diag(phi'(s(t))), between P and G.
    Eigen::VectorXd mean;
    bn_ = problem.slope_matrix(z, *pf, mean);
    g_ = pf->inputs;
    p_ = pf->outputs;
    a0_ = a_ + p_ * mean.asDiagonal() * g_;
    bn_.topLeftCorner(mean.size(), mean.size()).diagonal() -= mean;  // harmonic 0 took the mean into L0
    bn_sparse_ = bn_.sparseView();  // its r x r blocks are diagonal
  } else {
    // The input states and the rows they act on: G and P select them.
    const std::vector<Eigen::Index>& in = split.nonlinear_inputs;
    if (in.empty()) return false;
    problem.prepare_jacobian(z);
    const std::vector<Eigen::Index> out = problem.active_rows(in, a_);
    bn_ = problem.jacobian_block(out, in, a_);
    bn_sparse_.resize(0, 0);
    // Harmonic 0 takes the mean tangent of g into L0 (its columns are inputs, its rows
    // active), and Bn loses it: K - L0 keeps its support on the input columns.
    a0_ = a_;
    a0_(Eigen::all, in) = problem.mean_jacobian()(Eigen::all, in);
    bn_.topLeftCorner(static_cast<Eigen::Index>(out.size()), inputs) -= (a0_ - a_)(out, in);
    g_ = selection(in, n_, false);
    p_ = selection(out, n_, true);
  }
  abs_a0_ = a0_.cwiseAbs();
  abs_g_ = g_.cwiseAbs();
  abs_p_ = p_.cwiseAbs();
  return 2 * g_.rows() <= n_;  // else nothing to gain
}

bool BorderedNewtonMatrix::factorise_condensed(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                                               const LinearSplit& split, double w, double rcond_floor) {
  condensed_ = false;
  a_ = split.linear;
  abs_a_ = a_.cwiseAbs();
  if (!nonlinear_factors(problem, z, split)) return false;
  const Eigen::Index ns = g_.rows(), nr = p_.cols(), m = ns * (2 * harmonics_ + 1);

  if (!factorise_blocks(w, rcond_floor)) return false;

  // The borders: X = L0^-1 C and B^T L0^-1 (I (x) P) Bn.
  x_.resize(nc_, k_);
  Eigen::MatrixXd y(nc_, k_);
  for (Eigen::Index j = 0; j < k_; ++j) {
    x_.col(j) = solve_l0(C_.col(j), false);
    y.col(j) = solve_l0(B_.col(j), true);
  }
  // The capacitance matrix (see the file comment), (m + 2k) square:
  //   [[I - G0 Bn, (I (x) G) X, 0], [0, I, I], [-(B^T L0^-1 (I (x) P)) Bn, B^T X, E]].
  Eigen::MatrixXd cap = Eigen::MatrixXd::Zero(m + 2 * k_, m + 2 * k_);
  cap.topLeftCorner(m, m).setIdentity();
  cap.block(0, m, m, k_) = per_coefficient(g_, x_);
  cap.block(m, m, k_, k_).setIdentity();
  cap.block(m, m + k_, k_, k_).setIdentity();
  cap.block(m + k_, 0, k_, m) = -(per_coefficient(p_.transpose(), y).transpose() * bn_);
  cap.block(m + k_, m, k_, k_) = B_.transpose() * x_;
  cap.block(m + k_, m + k_, k_, k_) = E_;
  // G0 Bn, G0 = (I (x) G) L0^-1 (I (x) P) block by block: L0_h^-1 on P's columns (on
  // harmonic h, -A - i h w I solves for P in a_h; for P in b_h the solution is i times it).
  const auto times_bn_rows = [&](const Eigen::MatrixXd& left, Eigen::Index first, Eigen::Index rows) -> Eigen::MatrixXd {
    if (bn_sparse_.size() == 0) return left * bn_.middleRows(first, rows);
    return left * bn_sparse_.middleRows(first, rows);
  };
  const Eigen::MatrixXd z0 = g_ * solve_mean(p_, false);
  cap.topLeftCorner(ns, m) -= times_bn_rows(z0, 0, nr);
  const Eigen::MatrixXcd pc = p_.cast<std::complex<double>>();
  for (int h = 1; h <= harmonics_; ++h) {
    const Eigen::MatrixXcd zc = solve_harmonic(h, pc, false);
    const Eigen::MatrixXd re = g_ * zc.real(), im = g_ * zc.imag();
    Eigen::MatrixXd zr(2 * ns, 2 * nr);
    zr << re, -im, im, re;
    cap.block((2 * h - 1) * ns, 0, 2 * ns, m) -= times_bn_rows(zr, (2 * h - 1) * nr, 2 * nr);
  }
  cap_rows_ = row_scales(cap);
  cap_.compute(cap_rows_.asDiagonal() * cap);
  if (!(cap_.rcond() >= rcond_floor)) return false;
  condensed_ = true;
  // Accept the condensation only if a refined solve is backward stable.
  const Eigen::VectorXd f = Eigen::VectorXd::Ones(nc_ + k_);
  const Eigen::VectorXd sol = solve(f);
  condensed_ = sol.allFinite() && backward_error(f - apply(sol), apply_abs(sol), f) <= kCondensedBackwardError;
  return condensed_;
}

Status BorderedNewtonMatrix::factorise_dense(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                                            double w, double rcond_floor) {
  condensed_ = false;
  problem.prepare_jacobian(z);
  std::vector<Eigen::Index> all(static_cast<std::size_t>(n_));
  for (Eigen::Index i = 0; i < n_; ++i) all[static_cast<std::size_t>(i)] = i;
  Eigen::MatrixXd k(nc_ + k_, nc_ + k_);
  k.topLeftCorner(nc_, nc_) = -problem.jacobian_block(all, all, Eigen::MatrixXd());
  for (int h = 1; h <= harmonics_; ++h) {
    const Eigen::Index a = cosine_column(h) * n_, b = sine_column(h) * n_;
    k.block(a, b, n_, n_).diagonal().array() += h * w;
    k.block(b, a, n_, n_).diagonal().array() -= h * w;
  }
  k.topRightCorner(nc_, k_) = C_;
  k.bottomLeftCorner(k_, nc_) = B_.transpose();
  k.bottomRightCorner(k_, k_) = E_;
  dense_cols_ = row_scales(k.transpose());
  k = k * dense_cols_.asDiagonal();
  dense_rows_ = row_scales(k);
  dense_.compute(dense_rows_.asDiagonal() * k);
  const double rcond = dense_.rcond();
  return rcond >= rcond_floor && std::isfinite(rcond) ? Status::Converged : Status::Singular;
}

Eigen::VectorXd BorderedNewtonMatrix::solve(const Eigen::VectorXd& rhs) const {
  if (rhs.size() != nc_ + k_)
    throw std::invalid_argument("whirl::BorderedNewtonMatrix::solve: rhs has " + std::to_string(rhs.size()) +
                                " entries, expected " + std::to_string(nc_ + k_));
  if (!condensed_) return dense_cols_.cwiseProduct(dense_.solve(dense_rows_.cwiseProduct(rhs)));
  Eigen::VectorXd x = solve_once(rhs);
  x += solve_once(rhs - apply(x));  // one step of iterative refinement
  return x;
}

Eigen::VectorXd BorderedNewtonMatrix::solve_once(const Eigen::VectorXd& rhs) const {
  // K = K1 + U W, K1 = diag(L0, I): x = g - K1^-1 U Cap^-1 W g, g = K1^-1 rhs.
  const Eigen::Index m = g_.rows() * (2 * harmonics_ + 1);
  const Eigen::VectorXd g = solve_l0(rhs.head(nc_), false);
  Eigen::VectorXd wg(m + 2 * k_);
  wg.head(m) = per_coefficient(g_, g);
  wg.segment(m, k_) = rhs.tail(k_);
  wg.tail(k_) = B_.transpose() * g + E_ * rhs.tail(k_) - rhs.tail(k_);
  const Eigen::VectorXd t = cap_.solve(cap_rows_.cwiseProduct(wg));
  const Eigen::VectorXd scattered = per_coefficient(p_, bn_ * t.head(m));
  Eigen::VectorXd x(nc_ + k_);
  x.head(nc_) = g + solve_l0(scattered, false) - x_ * t.segment(m, k_);
  x.tail(k_) = rhs.tail(k_) - t.tail(k_);
  return x;
}

Eigen::VectorXd BorderedNewtonMatrix::solve_transposed(const Eigen::VectorXd& rhs) const {
  if (rhs.size() != nc_ + k_)
    throw std::invalid_argument("whirl::BorderedNewtonMatrix::solve_transposed: rhs has " + std::to_string(rhs.size()) +
                                " entries, expected " + std::to_string(nc_ + k_));
  if (!condensed_) {
    const Eigen::VectorXd w = dense_.solve_transposed(dense_cols_.cwiseProduct(rhs));
    return dense_rows_.cwiseProduct(w);
  }
  // K^T = K1^T + W^T U^T: x = h - K1^-T W^T Cap^-T U^T h, h = K1^-T rhs.
  const Eigen::Index m = g_.rows() * (2 * harmonics_ + 1);
  const Eigen::VectorXd h = solve_l0(rhs.head(nc_), true);
  Eigen::VectorXd uh(m + 2 * k_);
  uh.head(m) = -(bn_.transpose() * per_coefficient(p_.transpose(), h));
  uh.segment(m, k_) = C_.transpose() * h;
  uh.tail(k_) = rhs.tail(k_);
  const Eigen::VectorXd y = cap_.solve_transposed(uh);
  const Eigen::VectorXd t = cap_rows_.cwiseProduct(y);
  const Eigen::VectorXd wt = B_ * t.tail(k_) + per_coefficient(g_.transpose(), t.head(m));
  Eigen::VectorXd x(nc_ + k_);
  x.head(nc_) = h - solve_l0(wt, true);
  x.tail(k_) = rhs.tail(k_) - (t.segment(m, k_) + (E_ - Eigen::MatrixXd::Identity(k_, k_)).transpose() * t.tail(k_));
  return x;
}

bool BorderedNewtonMatrix::factorise_blocks(double w, double rcond_floor) {
  // A mechanical system's A = [[0, I], [-K, -C]] (M^-1 folded in) lets each block reduce to
  // half its size: -A0 [u; v] = [f; g] is v = -f, K0 u = g - A0_22 f (K0 = -A0_21), and
  // (-A - i s I) [u; v] = [f; g] is Z u = g + (-A22 - i s I) f, v = -i s u - f with the
  // dynamic stiffness Z = K - s^2 I - i s C (s = h w).
  const Eigen::Index half = n_ / 2;
  const auto mechanical = [&](const Eigen::MatrixXd& a) {
    return n_ % 2 == 0 && a.topLeftCorner(half, half).isZero(0.0) &&
           a.topRightCorner(half, half) == Eigen::MatrixXd::Identity(half, half);
  };
  second_order_ = mechanical(a_) && mechanical(a0_);
  block_rows_.resize(static_cast<std::size_t>(harmonics_ + 1));
  const Eigen::MatrixXd mean = second_order_ ? Eigen::MatrixXd(-a0_.bottomLeftCorner(half, half)) : Eigen::MatrixXd(-a0_);
  block_rows_[0] = row_scales(mean);
  mean_block_.compute(block_rows_[0].asDiagonal() * mean);
  if (!(mean_block_.rcond() >= rcond_floor)) return false;
  blocks_.resize(static_cast<std::size_t>(harmonics_));
  for (int h = 1; h <= harmonics_; ++h) {
    const std::complex<double> is(0.0, h * w);
    Eigen::MatrixXcd blk;
    if (second_order_) {
      blk = -a_.bottomLeftCorner(half, half).cast<std::complex<double>>() + is * a_.bottomRightCorner(half, half);
      blk.diagonal().array() += is * is;
    } else {
      blk = -a_.cast<std::complex<double>>();
      blk.diagonal().array() -= is;
    }
    const auto i = static_cast<std::size_t>(h);
    block_rows_[i] = row_scales(blk.cwiseAbs());
    blocks_[i - 1].compute(block_rows_[i].asDiagonal() * blk);
    if (!(blocks_[i - 1].rcond() >= rcond_floor)) return false;
  }
  return true;
}

Eigen::MatrixXd BorderedNewtonMatrix::solve_mean(const Eigen::MatrixXd& b, bool transpose) const {
  const auto lu_solve = [&](const Eigen::MatrixXd& r) -> Eigen::MatrixXd {
    if (!transpose) return mean_block_.solve(block_rows_[0].asDiagonal() * r);
    const Eigen::MatrixXd y = mean_block_.transpose().solve(r);
    return block_rows_[0].asDiagonal() * y;
  };
  if (!second_order_) return lu_solve(b);
  const Eigen::Index half = n_ / 2;
  const auto f = b.topRows(half), g = b.bottomRows(half);
  const auto a22 = a0_.bottomRightCorner(half, half);
  Eigen::MatrixXd x(n_, b.cols());
  if (!transpose) {  // v = -f, K0 u = g - A0_22 f
    x.topRows(half) = lu_solve(g - a22 * f);
    x.bottomRows(half) = -f;
  } else {  // K0^T v = f, u = -g - A0_22^T v
    x.bottomRows(half) = lu_solve(f);
    x.topRows(half) = -g - a22.transpose() * x.bottomRows(half);
  }
  return x;
}

Eigen::MatrixXcd BorderedNewtonMatrix::solve_harmonic(int h, const Eigen::MatrixXcd& c, bool adjoint) const {
  const auto i = static_cast<std::size_t>(h);
  const auto& lu = blocks_[i - 1];
  const auto lu_solve = [&](const Eigen::MatrixXcd& r) -> Eigen::MatrixXcd {
    if (!adjoint) return lu.solve(block_rows_[i].asDiagonal() * r);
    const Eigen::MatrixXcd y = lu.adjoint().solve(r);
    return block_rows_[i].asDiagonal() * y;
  };
  if (!second_order_) return lu_solve(c);
  const Eigen::Index half = n_ / 2;
  const std::complex<double> is(0.0, h * omega_);
  const auto f = c.topRows(half), g = c.bottomRows(half);
  const auto a22 = a_.bottomRightCorner(half, half);
  Eigen::MatrixXcd x(n_, c.cols());
  if (!adjoint) {  // Z u = g + (-A22 - i s I) f, v = -i s u - f
    x.topRows(half) = lu_solve(g - a22 * f - is * f);
    x.bottomRows(half) = -is * x.topRows(half) - f;
  } else {  // the adjoint -A^T + i s I: Z^H v = f + i s g, u = -g + (i s I - A22^T) v
    x.bottomRows(half) = lu_solve(f + is * g);
    x.topRows(half) = -g + is * x.bottomRows(half) - a22.transpose() * x.bottomRows(half);
  }
  return x;
}

Eigen::VectorXd BorderedNewtonMatrix::solve_l0(const Eigen::VectorXd& b, bool transpose) const {
  // Harmonic h's real block is the complex -A - i h w I on a_h + i b_h, and its transpose
  // the adjoint.
  Eigen::VectorXd x(nc_);
  x.head(n_) = solve_mean(b.head(n_), transpose);
  for (int h = 1; h <= harmonics_; ++h) {
    const Eigen::Index a = cosine_column(h) * n_, s = sine_column(h) * n_;
    Eigen::VectorXcd c(n_);
    c.real() = b.segment(a, n_);
    c.imag() = b.segment(s, n_);
    const Eigen::VectorXcd y = solve_harmonic(h, c, transpose);
    x.segment(a, n_) = y.real();
    x.segment(s, n_) = y.imag();
  }
  return x;
}

Eigen::VectorXd BorderedNewtonMatrix::apply_l0(const Eigen::VectorXd& x, bool absolute) const {
  // L0 x = -A a_0 on harmonic 0 and (-A a_h + h w b_h, -A b_h - h w a_h) on harmonic h;
  // |L0| |x| takes every term with its modulus (w > 0).
  const double sign = absolute ? 1.0 : -1.0;
  const Eigen::MatrixXd& a = absolute ? abs_a_ : a_;
  const Eigen::VectorXd v = absolute ? Eigen::VectorXd(x.cwiseAbs()) : x;
  Eigen::VectorXd out(nc_);
  out.head(n_) = sign * ((absolute ? abs_a0_ : a0_) * v.head(n_));
  for (int h = 1; h <= harmonics_; ++h) {
    const Eigen::Index ca = cosine_column(h) * n_, cb = sine_column(h) * n_;
    const double kw = h * omega_;
    out.segment(ca, n_) = sign * (a * v.segment(ca, n_)) + kw * v.segment(cb, n_);
    out.segment(cb, n_) = sign * (a * v.segment(cb, n_) + kw * v.segment(ca, n_));
  }
  return out;
}

Eigen::VectorXd BorderedNewtonMatrix::apply(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out(nc_ + k_);
  out.head(nc_) = apply_l0(x.head(nc_), false) + C_ * x.tail(k_) -
                  per_coefficient(p_, bn_ * per_coefficient(g_, x.head(nc_)));
  out.tail(k_) = B_.transpose() * x.head(nc_) + E_ * x.tail(k_);
  return out;
}

Eigen::VectorXd BorderedNewtonMatrix::apply_abs(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out(nc_ + k_);
  const Eigen::VectorXd ax = x.cwiseAbs();
  out.head(nc_) = apply_l0(x.head(nc_), true) + C_.cwiseAbs() * ax.tail(k_) +
                  per_coefficient(abs_p_, bn_.cwiseAbs() * per_coefficient(abs_g_, ax.head(nc_)));
  out.tail(k_) = B_.cwiseAbs().transpose() * ax.head(nc_) + E_.cwiseAbs() * ax.tail(k_);
  return out;
}

}  // namespace whirl
