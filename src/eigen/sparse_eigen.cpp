// Eigenvalues of a sparse model near the imaginary axis (docs/fe-models.md "Sparse path"):
// shift-invert Arnoldi (Spectra) on the first-order form, one UMFPACK complex LU of
// Q(sigma) = sigma^2 M + sigma C + K_t per shift; a followed eigenpair refined by residual
// inverse iteration on one LU, or Newton.

#include "whirl/sparse_eigen.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <Spectra/GenEigsBase.h>
#include <Spectra/GenEigsSolver.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "modes.hpp"
#include "equilibrium/sparse_lu.hpp"

namespace whirl {

void BandOptions::validate() const {
  if (!(max_hz > 0.0) || !std::isfinite(max_hz))
    throw std::invalid_argument("the band's upper frequency must be a positive number of Hz, got " + std::to_string(max_hz));
  if (shifts < 1 || shifts > 1000) throw std::invalid_argument("the band needs 1 to 1000 shifts, got " + std::to_string(shifts));
  if (modes_per_shift < 1 || modes_per_shift > 500)
    throw std::invalid_argument("modes per shift must be 1 to 500, got " + std::to_string(modes_per_shift));
}

using Complex = std::complex<double>;
using ComplexSparse = Eigen::SparseMatrix<Complex>;

/// A complex LU of a pencil Q(sigma) with the Q it factorises (Eigen's UmfPackLU solves with a
/// reference to it): a QuadraticPencil's, or one kept from pencil to pencil (sparse_eigen.hpp).
struct PencilLU {
  AdjointUmfPackLU<ComplexSparse> lu;
  ComplexSparse Q;
  bool factorised = false;
};

std::shared_ptr<PencilLU> make_pencil_lu() { return std::make_shared<PencilLU>(); }

namespace {

/// Q(s) = s^2 M + s C + K_t and its LU, the symbolic analysis done once (the pattern is
/// the union of those of M, C and K_t for every s). With `kept` holding an earlier pencil's
/// LU, the solves are on it until this pencil factorises (kept() says so).
class QuadraticPencil {
 public:
  QuadraticPencil(const SparseSystem& s, const SparseMatrix& tangent, std::shared_ptr<PencilLU> kept = nullptr)
      : M_(s.mass), C_(s.damping), K_(tangent), lu_(kept ? std::move(kept) : make_pencil_lu()),
        norm_M_(M_.cwiseAbs().sum()), norm_C_(C_.cwiseAbs().sum()), norm_K_(K_.cwiseAbs().sum()) {
    configure(lu_->lu);
    configure(real_lu_);
  }

  /// Factorise Q(s); false if singular. The LU of the last s is kept: a shift whose Arnoldi
  /// is asked again for more eigenvalues reuses it.
  bool factorise(Complex s) {
    if (factorised_ && s == factorised_at_) return lu_->lu.info() == Eigen::Success;
    lu_->Q = quadratic_pencil(M_, C_, K_, s);
    lu_->Q.makeCompressed();
    ++factorisations_;
    if (!factorised_) lu_->lu.analyzePattern(lu_->Q);  // a kept LU may be of another pattern
    lu_->lu.factorize(lu_->Q);
    lu_->factorised = factorised_ = true;
    factorised_at_ = s;
    return lu_->lu.info() == Eigen::Success;
  }
  /// Whether the solves are on an earlier pencil's LU (this one has not factorised).
  [[nodiscard]] bool kept() const { return !factorised_ && lu_->factorised && lu_->lu.info() == Eigen::Success; }
  [[nodiscard]] Eigen::VectorXcd solve(const Eigen::VectorXcd& b) const {
    ++solves_;
    return lu_->lu.solve(b);
  }
  /// Factorise Q(s) for a real s in real arithmetic, beside the complex LU (which it leaves
  /// as it is): half the memory of a complex LU, and its solves about twice as fast.
  bool factorise_real(double s) {
    if (real_factorised_ && s == real_factorised_at_) return real_lu_.info() == Eigen::Success;
    real_factorised_ = true;
    real_factorised_at_ = s;
    real_Q_ = quadratic_pencil(M_, C_, K_, s);
    real_Q_.makeCompressed();
    ++factorisations_;
    real_lu_.compute(real_Q_);
    return real_lu_.info() == Eigen::Success;
  }
  [[nodiscard]] Eigen::VectorXd solve_real(const Eigen::VectorXd& b) const {
    ++solves_;
    return real_lu_.solve(b);
  }
  /// Q(s)^-H b, on the same LU.
  [[nodiscard]] Eigen::VectorXcd solve_adjoint(const Eigen::VectorXcd& b) const {
    ++solves_;
    return lu_->lu.solve_adjoint(b);
  }
  [[nodiscard]] int factorisations() const { return factorisations_; }
  [[nodiscard]] long solves() const { return solves_; }
  /// Q(s) u and Q'(s) u = (2 s M + C) u (real matrices times complex vectors: half the work
  /// of complex ones).
  [[nodiscard]] Eigen::VectorXcd apply(Complex s, const Eigen::VectorXcd& u) const {
    return quadratic_pencil_times(M_, C_, K_, s, u);
  }
  [[nodiscard]] Eigen::VectorXcd slope(Complex s, const Eigen::VectorXcd& u) const {
    return quadratic_pencil_slope_times(M_, C_, s, u);
  }
  /// Q(s)^H w.
  [[nodiscard]] Eigen::VectorXcd apply_adjoint(Complex s, const Eigen::VectorXcd& w) const {
    const Complex c = std::conj(s);
    return (c * c) * (M_.transpose() * w) + c * (C_.transpose() * w) + K_.transpose() * w;
  }
  [[nodiscard]] const SparseMatrix& mass() const { return M_; }
  [[nodiscard]] const SparseMatrix& damping() const { return C_; }
  [[nodiscard]] const SparseMatrix& stiffness() const { return K_; }
  /// |Q(s) u| / ((|K_t| + |s| |C| + |s|^2 |M|) |u|), entry-wise 1-norms.
  [[nodiscard]] double residual(Complex s, const Eigen::VectorXcd& u) const {
    return apply(s, u).cwiseAbs().sum() / (scale(s) * u.cwiseAbs().sum());
  }
  /// The same of Q(s)^H w.
  [[nodiscard]] double adjoint_residual(Complex s, const Eigen::VectorXcd& w) const {
    return apply_adjoint(s, w).cwiseAbs().sum() / (scale(s) * w.cwiseAbs().sum());
  }

 private:
  [[nodiscard]] double scale(Complex s) const {
    const double a = std::abs(s);
    return norm_K_ + a * norm_C_ + a * a * norm_M_;
  }

  template <class LU>
  static void configure(LU& lu) {
    without_refinement(lu);  // Arnoldi needs the LU's accuracy only; the pair's iterations correct themselves
    // Q is structurally symmetric (FE matrices): the symmetric strategy orders by AMD on
    // the pattern of Q + Q^T and keeps the diagonal as pivots (far less fill than COLAMD).
    lu.umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
    use_fill_reducing_ordering(lu);
  }

  const SparseMatrix &M_, &C_;  // the system's, which outlives the pencil
  SparseMatrix K_, real_Q_;
  std::shared_ptr<PencilLU> lu_;
  double norm_M_, norm_C_, norm_K_;  // entry-wise 1-norms, for the residuals
  Eigen::UmfPackLU<SparseMatrix> real_lu_;
  bool factorised_ = false, real_factorised_ = false;
  Complex factorised_at_;
  double real_factorised_at_ = 0.0;
  int factorisations_ = 0;
  mutable long solves_ = 0;
};

/// Spectra's operator Re{(A - sigma I)^-1 x} for the first-order form A = [[0, I], [-M^-1 K_t,
/// -M^-1 C]], never formed: with x = (u, v), (A - sigma I)^-1 x = (w, u + sigma w) where
/// Q(sigma) w = -(M v + C u + sigma M u).
class ShiftInvert {
 public:
  using Scalar = double;
  explicit ShiftInvert(QuadraticPencil& pencil, Eigen::Index n) : pencil_(pencil), n_(n) {}
  [[nodiscard]] Eigen::Index rows() const { return 2 * n_; }
  [[nodiscard]] Eigen::Index cols() const { return 2 * n_; }
  void set_shift(double sr, double si) {
    sigma_ = {sr, si};
    if (!pencil_.factorise(sigma_)) throw std::runtime_error("the shift is an eigenvalue (singular Q(sigma))");
  }
  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Map<const Eigen::VectorXd> u(x_in, n_), v(x_in + n_, n_);
    const Eigen::VectorXd a = pencil_.mass() * v + pencil_.damping() * u;  // x is real: real products
    const Eigen::VectorXd b = pencil_.mass() * u;
    const Eigen::VectorXcd w = pencil_.solve(-(a.cast<Complex>() + sigma_ * b.cast<Complex>()));
    Eigen::Map<Eigen::VectorXd>(y_out, n_) = w.real();
    Eigen::Map<Eigen::VectorXd>(y_out + n_, n_) = u + (sigma_ * w).real();
  }

 private:
  QuadraticPencil& pencil_;
  Eigen::Index n_;
  Complex sigma_;
};

/// Spectra's operator (A - sigma I)^-1 x for a real shift, as ShiftInvert but in real
/// arithmetic: Q(sigma) w = -(M v + C u + sigma M u) on the pencil's real LU.
class RealShiftInvert {
 public:
  using Scalar = double;
  RealShiftInvert(QuadraticPencil& pencil, Eigen::Index n, double sigma) : pencil_(pencil), n_(n), sigma_(sigma) {
    if (!pencil_.factorise_real(sigma_)) throw std::runtime_error("the shift is an eigenvalue (singular Q(sigma))");
  }
  [[nodiscard]] Eigen::Index rows() const { return 2 * n_; }
  [[nodiscard]] Eigen::Index cols() const { return 2 * n_; }
  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Map<const Eigen::VectorXd> u(x_in, n_), v(x_in + n_, n_);
    const Eigen::VectorXd w =
        pencil_.solve_real(-(pencil_.mass() * v + pencil_.damping() * u + sigma_ * (pencil_.mass() * u)));
    Eigen::Map<Eigen::VectorXd>(y_out, n_) = w;
    Eigen::Map<Eigen::VectorXd>(y_out + n_, n_) = u + sigma_ * w;
  }

 private:
  QuadraticPencil& pencil_;
  Eigen::Index n_;
  double sigma_;
};

/// Spectra's GenEigsComplexShiftSolver, but with the two eigenvalues lambda of a Ritz value nu
/// told apart by the first-order form's own relation v = lambda u in its Ritz vector (u, v),
/// O(n): Spectra's own test factorises the operator again at a random real shift, which
/// doubled the band's LUs and left the pencil factorised at that shift.
class BandArnoldi : public Spectra::GenEigsBase<ShiftInvert, Spectra::IdentityBOp> {
  using Base = Spectra::GenEigsBase<ShiftInvert, Spectra::IdentityBOp>;
  using Complex = std::complex<double>;  // Spectra's base has a private one

 public:
  BandArnoldi(ShiftInvert& op, Eigen::Index nev, Eigen::Index ncv, Complex sigma)
      : Base(op, Spectra::IdentityBOp(), nev, ncv), sigma_(sigma) {
    op.set_shift(sigma.real(), sigma.imag());
  }

 private:
  // nu = (1/(lambda - sigma) + 1/(lambda - conj sigma)) / 2 has the two roots
  // lambda = Re sigma + (1 +- sqrt(1 - 4 nu^2 (Im sigma)^2)) / (2 nu).
  void sort_ritzpair(Spectra::SortRule rule) override {
    const Eigen::Index n = m_n / 2;
    for (Eigen::Index i = 0; i < m_nev; ++i) {
      const Complex nu = m_ritz_val[i];
      const Complex mid = sigma_.real() + 0.5 / nu;
      const Complex half = 0.5 * std::sqrt(1.0 - 4.0 * sigma_.imag() * sigma_.imag() * nu * nu) / nu;
      const Eigen::VectorXcd y = m_fac.matrix_V() * m_ritz_vec.col(i).real() +
                                 Complex(0.0, 1.0) * (m_fac.matrix_V() * m_ritz_vec.col(i).imag());
      const auto misfit = [&](Complex l) { return (y.tail(n) - l * y.head(n)).norm(); };
      const Complex lambda = misfit(mid + half) <= misfit(mid - half) ? mid + half : mid - half;
      m_ritz_val[i] = lambda;
      if (std::abs(lambda.imag()) > std::numeric_limits<double>::epsilon()) m_ritz_val[++i] = std::conj(lambda);  // its pair
    }
    Base::sort_ritzpair(rule);
  }

  Complex sigma_;
};

/// Residual inverse iteration (Neumaier, SIAM J. Numer. Anal. 22, 1985) on the one LU of
/// Q(sigma), sigma the guess, two solves a step: y = Q(sigma)^-1 Q(lambda) u and z =
/// Q(sigma)^-1 Q'(lambda) u, the step d = -c^H y / c^H z of lambda (c^H Q(sigma)^-1 Q(lambda
/// + d) u = 0 to first order in d), then u -= y + d z, which keeps c^H u = 1. Its fixed point
/// is Q(lambda) u = 0 (y = 0). Neumaier's exact root of that quadratic in d took four solves
/// (of M u, C u and K_t u, then the residual) for the same rate. It converges linearly, at a rate of about
/// |lambda - sigma| over the distance to the next eigenvalue: a guess from a nearby
/// parameter needs a few solves where Newton needs an LU per step. True once a step of
/// lambda is below 1e-13 |lambda| while contracting at least twofold, and then u's residual
/// (QuadraticPencil::residual) is below 1e-15 or no longer halves per step (lambda
/// converges faster than u, and the first Lyapunov coefficient takes u); false when it
/// stalls first (then (lambda, u) is the last iterate, for Newton to finish).
bool residual_inverse_iteration(QuadraticPencil& pencil, Complex& lambda, Eigen::VectorXcd& u,
                                const Eigen::VectorXcd& c, int& iterations) {
  if (!pencil.kept() && !pencil.factorise(lambda)) return false;
  double previous = std::numeric_limits<double>::infinity(), residual = previous;
  bool converged = false;  // lambda; then u is refined on the same LU
  for (int it = 0; it < 20; ++it) {
    ++iterations;
    // y = Q(sigma)^-1 Q(lambda) u by a solve of the residual Q(lambda) u, not as lambda^2
    // x_M + lambda x_C + x_K: those are each about |u| / |lambda - sigma| and cancel, which
    // left u at a residual of 3e-9 on the 1077-DOF brake (the LU's error over the shift's
    // distance).
    const Eigen::VectorXcd y = pencil.solve(pencil.apply(lambda, u)), z = pencil.solve(pencil.slope(lambda, u));
    const Complex step = -c.dot(y) / c.dot(z);
    const Complex next = lambda + step;
    if (!std::isfinite(std::abs(next))) return false;
    u -= y + step * z;
    if (!u.allFinite()) return converged;
    const double size = std::abs(next - lambda) / std::abs(next);
    lambda = next;
    const double r = pencil.residual(lambda, u);
    if (converged && (r <= 1e-15 || !(r < 0.5 * residual))) return true;
    residual = r;
    converged = converged || size <= 1e-13;
    if (!converged && size > 0.5 * previous) return false;
    previous = size;
  }
  return converged;
}

/// Residual inverse iteration for the left vector of the eigenvalue lambda, on the
/// pencil's LU at sigma: w <- w - Q(sigma)^-H Q(lambda)^H w, normalised, until the residual
/// of Q(lambda)^H w (adjoint_residual) no longer halves, at most 20 steps: to round-off. (It
/// stopped below 1e-15 before; that measure divides by the entry-wise norms of the matrices,
/// a few thousand times their operator norms on an FE model, and the first Lyapunov
/// coefficient of the 9449-DOF brake then depended on the LU in its sixth digit.)
/// Its fixed point is Q(lambda)^H w = 0 whatever sigma (plain inverse iteration on
/// Q(sigma)^-H would stop O(|lambda - sigma|) away: a quadratic pencil's Q(sigma) does not
/// share its eigenvectors); it converges at about |lambda - sigma| over the next
/// eigenvalue's distance per step. Returns the residual.
double adjoint_residual_iteration(const QuadraticPencil& pencil, Complex lambda, Eigen::VectorXcd& w) {
  double residual = pencil.adjoint_residual(lambda, w);
  for (int it = 0; it < 20 && residual > 0.0; ++it) {
    Eigen::VectorXcd next = w - pencil.solve_adjoint(pencil.apply_adjoint(lambda, w));
    if (!next.allFinite() || next.norm() == 0.0) break;
    next.normalize();
    const double r = pencil.adjoint_residual(lambda, next);
    if (!(r < residual)) break;
    w = std::move(next);
    const bool halved = r < 0.5 * residual;
    residual = r;
    if (!halved) break;
  }
  return residual;
}

/// The left eigenvector of a converged pair, Q(lambda)^H w = 0, from conj(u) (the left vector
/// of a symmetric pencil): residual inverse iteration on the pencil's last LU, which is at
/// lambda or near it when the pair came from a nearby guess; where that stops above 1e-12
/// (the LU's shift nearer another eigenvalue), again on an LU at lambda + 1e-7 |lambda|
/// (Q(lambda) itself is singular to round-off). Scaled to w^H Q'(lambda) u = 1; empty when
/// the residual stays above 1e-12.
Eigen::VectorXcd left_eigenvector(QuadraticPencil& pencil, Complex lambda, const Eigen::VectorXcd& u) {
  Eigen::VectorXcd w = u.conjugate().normalized();
  double residual = adjoint_residual_iteration(pencil, lambda, w);
  if (!(residual <= 1e-12) && pencil.factorise(lambda + 1e-7 * std::abs(lambda)))
    residual = adjoint_residual_iteration(pencil, lambda, w);
  if (!(residual <= 1e-12)) return {};
  const Complex scale = pencil.slope(lambda, u).dot(w);  // conj(w^H Q' u)
  return w / scale;
}

QuadraticEigenpair refine(QuadraticPencil& pencil, Complex lambda, const Eigen::VectorXcd& start, bool left) {
  QuadraticEigenpair out;
  const Eigen::VectorXcd c = start / start.squaredNorm();  // c^H start = 1
  Eigen::VectorXcd u = start;
  int iterations = 0;
  const int lus = pencil.factorisations();
  if (pencil.kept()) {  // on an earlier pencil's LU first; where it stalls, from the start on a new one
    Complex l = lambda;
    out.converged = residual_inverse_iteration(pencil, l, u, c, iterations);
    if (out.converged) lambda = l;
    else {
      u = start;
      (void)pencil.factorise(lambda);  // a singular Q(guess) fails the next iteration's test
    }
  }
  if (!out.converged) out.converged = residual_inverse_iteration(pencil, lambda, u, c, iterations);
  out.iterations = iterations;
  // Else Newton on (lambda, u) with c^H u = 1, one LU per step.
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 30 && !out.converged; ++it) {
    out.iterations = iterations + it + 1;
    if (!pencil.factorise(lambda)) {  // lambda is an eigenvalue to round-off
      out.converged = true;
      break;
    }
    const Eigen::VectorXcd x = pencil.solve(pencil.slope(lambda, u));
    const Complex cx = c.dot(x);
    if (!x.allFinite() || std::abs(cx) == 0.0) break;
    const Complex step = -1.0 / cx;
    u = x / cx;
    lambda += step;
    // Converged at round-off: a step below 1e-13 |lambda|, or below 1e-10 |lambda| and no
    // longer shrinking quadratically (the round-off floor of the LU).
    const double size = std::abs(step) / std::abs(lambda);
    if (size <= 1e-13 || (size <= 1e-10 && size > 0.1 * previous)) {
      out.converged = true;
      break;
    }
    previous = size;
  }
  out.value = lambda;
  out.u = u;
  out.residual = pencil.residual(lambda, u);
  if (left && out.converged) out.left = left_eigenvector(pencil, lambda, u);
  out.factorisations = pencil.factorisations() - lus;
  return out;
}

/// |nu| of Spectra's operator for an eigenvalue lambda: nu = (1/(lambda - sigma) + 1/(lambda -
/// conj sigma)) / 2 (1/(lambda - sigma) for a real shift).
double magnitude(Complex lambda, Complex sigma) {
  return std::abs(0.5 * (1.0 / (lambda - sigma) + 1.0 / (lambda - std::conj(sigma))));
}

/// Shift k of the band and its share: the box |Re| <= w/10, |Im - Im centre| <= w/2 with w
/// the band's width over its shifts. Spectra's operator for a complex shift has nu = (lambda
/// - Re sigma) / ((lambda - sigma)(lambda - conj sigma)): zero at lambda = Re sigma. A shift
/// on the axis would never see the slow modes near lambda = 0; w/4 into the left half-plane
/// puts that blind spot outside the box. The lowest shift is real, at -w/4: its box reaches
/// down to the real axis, and its LU and solves are real (about half the cost of complex
/// ones; on the 9449-DOF brake one real shift covers 0-10 kHz in 148 solves where four
/// complex ones took 431).
struct Shift {
  Complex sigma, centre;
  double width;
};

Shift band_shift(const BandOptions& band, int k) {
  const double w = 2.0 * std::numbers::pi * band.max_hz / band.shifts;  // rad/s per shift
  const Complex centre(0.0, (k + 0.5) * w);
  return {Complex(-0.25 * w, k == 0 ? 0.0 : centre.imag()), centre, w};
}

/// The smallest |nu| over the edge of the shift's box (its corners and midpoints): every
/// eigenvalue in the box has a larger one.
double edge_magnitude(const Shift& s) {
  double edge = std::numeric_limits<double>::infinity();
  for (const double x : {-0.1, 0.0, 0.1})
    for (const double y : {-0.5, 0.0, 0.5})
      if (x != 0.0 || y != 0.0) edge = std::min(edge, magnitude(s.centre + Complex(x, y) * s.width, s.sigma));
  return edge;
}

/// The `nev` eigenvalues lambda of the first-order form whose |nu| is largest, and their
/// state vectors (u, v): Spectra's real Arnoldi for a real shift (lambda = sigma + 1/nu),
/// the real form of the complex one otherwise. False if Arnoldi did not converge.
bool shift_invert_arnoldi(QuadraticPencil& pencil, Eigen::Index n, Complex sigma, Eigen::Index nev, Eigen::Index ncv,
                          Eigen::VectorXcd& values, Eigen::MatrixXcd& vectors) {
  const auto run = [&](auto& eigs) {
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
    if (eigs.info() != Spectra::CompInfo::Successful) return false;
    values = eigs.eigenvalues();
    vectors = eigs.eigenvectors();
    return true;
  };
  if (sigma.imag() != 0.0) {
    ShiftInvert op(pencil, n);
    BandArnoldi eigs(op, nev, ncv, sigma);
    return run(eigs);
  }
  RealShiftInvert op(pencil, n, sigma.real());
  Spectra::GenEigsSolver<RealShiftInvert> eigs(op, nev, ncv);
  if (!run(eigs)) return false;
  values = (sigma.real() + values.array().inverse()).matrix();
  return true;
}

/// The eigenvalues nearest one shift (and its conjugate): Ritz pairs of Spectra (Im >= 0).
/// `complete` tells whether every eigenvalue in the shift's box was among them: Arnoldi
/// returns the `count` largest |nu|, so it was if the smallest |nu| returned is below the
/// smallest over the box's edge.
std::vector<QuadraticEigenpair> near_shift(QuadraticPencil& pencil, Eigen::Index n, const Shift& shift, int count,
                                           bool& complete) {
  const Eigen::Index nev = count;
  const Eigen::Index ncv = std::min<Eigen::Index>(std::max<Eigen::Index>(2 * nev + 1, 20), 2 * n);
  std::vector<QuadraticEigenpair> out;
  complete = false;
  Eigen::VectorXcd values;
  Eigen::MatrixXcd vectors;
  if (!shift_invert_arnoldi(pencil, n, shift.sigma, nev, ncv, values, vectors)) return out;
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    const Complex lambda = values[k].imag() >= 0 ? values[k] : std::conj(values[k]);
    Eigen::VectorXcd u = vectors.col(k).head(n);
    if (values[k].imag() < 0) u = u.conjugate().eval();
    smallest = std::min(smallest, magnitude(lambda, shift.sigma));
    if (u.norm() == 0.0) continue;
    QuadraticEigenpair ritz;
    ritz.value = lambda;
    ritz.u = std::move(u);
    ritz.converged = true;
    ritz.residual = pencil.residual(lambda, ritz.u);
    out.push_back(std::move(ritz));
  }
  complete = smallest < edge_magnitude(shift);
  return out;
}

/// Every eigenpair of the pencil (Im >= 0), by the dense path's balanced QR of its
/// first-order form: where a shift would need nearly all 2n eigenvalues, which Arnoldi
/// cannot return (at most 2n - 3 of them, and the rest, never seen, may lie in the band).
std::vector<QuadraticEigenpair> every_eigenpair(const QuadraticPencil& pencil, Eigen::Index n) {
  const Eigen::PartialPivLU<Eigen::MatrixXd> mass(Eigen::MatrixXd(pencil.mass()));
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -mass.solve(Eigen::MatrixXd(pencil.stiffness()));
  a.bottomRightCorner(n, n) = -mass.solve(Eigen::MatrixXd(pencil.damping()));
  if (!a.allFinite())
    throw std::runtime_error("the band of a model this small is the dense QR of its first-order form, which needs "
                             "M^-1: the mass matrix is singular");
  const EigenDecomposition qr = eigen_decompose(a, true);
  std::vector<QuadraticEigenpair> out;
  for (Eigen::Index k = 0; k < a.rows(); ++k) {
    if (qr.values[k].imag() < 0.0) continue;
    QuadraticEigenpair e;
    e.value = qr.values[k];
    e.u = qr.vectors.col(k).head(n);
    e.converged = true;
    e.residual = pencil.residual(e.value, e.u);
    out.push_back(std::move(e));
  }
  return out;
}

/// Whether `e` is not yet in `found`: neighbouring shifts find the same eigenpairs again, and
/// near a coalescence their Ritz values agree only to about 1e-8 (the FE brake at mu = 0.55
/// listed two of its 14 modes twice when 1e-8 was the test). An eigenvalue within 1e-6 of
/// found ones is one of them when its vector lies in the span of theirs; a doublet's second
/// mode (1.7e-6 apart on the FE brake) does not.
bool is_new(const std::vector<QuadraticEigenpair>& found, const QuadraticEigenpair& e) {
  std::vector<const Eigen::VectorXcd*> close;
  for (const QuadraticEigenpair& f : found)
    if (std::abs(f.value - e.value) <= 1e-6 * std::abs(e.value)) close.push_back(&f.u);
  if (close.empty()) return true;
  Eigen::MatrixXcd span(e.u.size(), static_cast<Eigen::Index>(close.size()));
  for (std::size_t k = 0; k < close.size(); ++k) span.col(static_cast<Eigen::Index>(k)) = close[k]->normalized();
  const Eigen::VectorXcd u = e.u.normalized();
  const Eigen::VectorXcd outside = u - span * span.colPivHouseholderQr().solve(u);
  return outside.norm() > 0.5;
}

/// sqrt(|A|_1 |A|_inf), an upper bound of the 2-norm (the largest column and row sums of |A|).
double two_norm_bound(const SparseMatrix& A) {
  const Eigen::RowVectorXd columns = Eigen::RowVectorXd::Ones(A.rows()) * A.cwiseAbs();
  const Eigen::VectorXd rows = A.cwiseAbs() * Eigen::VectorXd::Ones(A.cols());
  return A.nonZeros() == 0 ? 0.0 : std::sqrt(columns.maxCoeff() * rows.maxCoeff());
}

}  // namespace

EigenvalueCondition eigenvalue_condition(const SparseMatrix& M, const SparseMatrix& C, const SparseMatrix& K,
                                         Complex lambda, const Eigen::VectorXcd& u, const Eigen::VectorXcd& w) {
  if (u.size() != K.rows() || w.size() != K.rows())
    throw std::invalid_argument("eigenvalue_condition: the vectors need " + std::to_string(K.rows()) + " entries");
  const double a = std::abs(lambda);
  const double weights = a * a * two_norm_bound(M) + a * two_norm_bound(C) + two_norm_bound(K);
  const double denominator = std::abs(w.dot(quadratic_pencil_slope_times(M, C, lambda, u)));
  EigenvalueCondition out;
  out.condition = weights * w.norm() * u.norm() / (a * denominator);
  const double estimate = w.norm() * quadratic_pencil_times(M, C, K, lambda, u).norm() / denominator;
  const double rounding = out.condition * std::numeric_limits<double>::epsilon() * a;
  out.error = estimate > rounding ? estimate : rounding;  // a Jordan pair's 0/0 is the rounding's infinity
  return out;
}

QuadraticEigenpair refine_quadratic_eigenpair(const SparseSystem& system, const SparseMatrix& tangent, Complex guess,
                                              const Eigen::VectorXcd& start, bool left, std::shared_ptr<PencilLU> kept) {
  QuadraticPencil pencil(system, tangent, std::move(kept));
  return refine(pencil, guess, start, left);
}

int modes_to_cover(const BandOptions& band, const std::vector<Complex>& spectrum) {
  int most = 0;
  for (int k = 0; k < band.shifts; ++k) {
    const Shift shift = band_shift(band, k);
    const double edge = edge_magnitude(shift);
    int count = 0;
    for (const Complex lambda : spectrum)
      if (magnitude(lambda, shift.sigma) >= edge) count += lambda.imag() > 0.0 ? 2 : 1;
    most = std::max(most, count);
  }
  return most + 2;
}

StabilityResult analyse_stability(const SparseSystem& system, const EquilibriumResult& equilibrium, const BandOptions& band) {
  band.validate();
  StabilityResult r;
  r.equilibrium = equilibrium;
  if (!equilibrium.ok()) {
    r.status = equilibrium.status;
    r.message = equilibrium.message;
    return r;
  }
  const Eigen::Index n = system.size();
  QuadraticPencil pencil(system, system.tangent_stiffness(equilibrium.q));
  std::vector<QuadraticEigenpair> found;
  int incomplete = 0, failed = 0, first_count = band.modes_per_shift;
  bool dense = false;
  for (int k = 0; k < band.shifts; ++k) {
    const Shift shift = band_shift(band, k);
    if (band.stage) {
      std::ostringstream os;
      const double hz = shift.width / (2.0 * std::numbers::pi);
      os << "band: shift " << k + 1 << "/" << band.shifts << " for " << k * hz << "-" << (k + 1) * hz << " Hz";
      band.stage(os.str());
    }
    bool complete = false;
    std::vector<QuadraticEigenpair> near;
    int count = first_count;
    for (;; count *= 2) {
      if (count > 2 * n - 3) break;
      near = near_shift(pencil, n, shift, count, complete);
      if (complete || 2 * count > 8 * band.modes_per_shift) break;
    }
    if (count > 2 * n - 3) {  // a small model: every eigenvalue at once
      found = every_eigenpair(pencil, n);
      dense = true;
      incomplete = 0;
      failed = found.empty() ? 1 : 0;
      break;
    }
    // The next shift, further up the band where the modes are denser, starts from the count
    // that covered this one: each doubling restarts Arnoldi (half the solves of the band).
    if (complete) first_count = count;
    if (near.empty()) ++failed;
    else if (!complete) ++incomplete;
    for (auto& e : near)
      if (is_new(found, e)) found.push_back(std::move(e));
  }
  const auto& dofs = *system.dofs;
  for (const auto& e : found) {
    if (e.value.imag() / (2.0 * std::numbers::pi) > band.max_hz) continue;
    Eigen::VectorXcd state(2 * n);
    state << e.u, e.value * e.u;
    r.modes.push_back(make_mode(e.value, state, dofs, 10));
  }
  summarise(r);
  std::ostringstream os;
  os << r.message << " (" << r.modes.size() << " modes in 0-" << band.max_hz << " Hz, ";
  if (dense)
    os << "every eigenvalue by the dense QR of the " << 2 * n << "-state first-order form: a shift would need nearly all)";
  else
    os << band.shifts << " shift(s) of shift-invert Arnoldi, " << pencil.factorisations() << " sparse LUs and "
       << pencil.solves() << " solves)";
  r.message = os.str();
  if (incomplete + failed) {  // an eigenvalue of the band may be missing: its stability is not known
    r.status = Status::MaxIterations;
    r.message = std::to_string(incomplete + failed) + " shift(s) did not cover their share of the band with " +
                std::to_string(8 * band.modes_per_shift) + " eigenvalues (more shifts would): " + r.message;
  }
  if (r.modes.empty()) {
    r.status = Status::NotFound;
    r.message = "no eigenvalue found in 0-" + std::to_string(band.max_hz) + " Hz";
  }
  return r;
}

StabilityResult analyse_stability_sparse(const Model& model, const BandOptions& band, std::optional<Eigen::VectorXd>* guess) {
  const SparseSystem system = model.assemble_sparse();
  EquilibriumOptions eo;
  if (guess && *guess && (*guess)->size() == system.size()) eo.initial_guess = **guess;
  const EquilibriumResult eq = solve_equilibrium(system, eo);
  if (guess && eq.ok()) *guess = eq.q;
  return analyse_stability(system, eq, band);
}

SweepResult sweep(Model model, const SweepOptions& options, const BandOptions& band) {
  band.validate();
  const auto modes_at = [&band](const Model& m, std::optional<Eigen::VectorXd>& guess) {
    StabilityResult st = analyse_stability_sparse(m, band, &guess);
    if (st.status != Status::Converged) throw std::runtime_error(st.message);
    return std::move(st.modes);
  };
  // A band gains and loses modes along the sweep: a match below MAC 0.5 is another mode.
  return track_modes(std::move(model), options, modes_at, 0.5);
}

}  // namespace whirl
