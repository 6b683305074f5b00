#pragma once
/// \file harmonic_balance.hpp
/// Alternating frequency/time (AFT) harmonic balance for the periodic orbits
/// (limit cycles) of any autonomous first-order system y' = f(y)
/// (paper section 6, eqs. 61-66 and Appendix D; method.md section 9; errata 11-12).
///
/// Real Fourier representation (eq. 61), one column per coefficient vector:
///
///     y(t) = a_0 + sum_{k=1}^{H} a_k cos(k w t) + b_k sin(k w t),
///     coefficients = [a_0, a_1, b_1, a_2, b_2, ..., a_H, b_H]   (n x (2H+1)).
///
/// Unknowns z = [vec(coefficients); w] (column-major: harmonic-major blocks of n,
/// the paper's {V_0, V_1, V_2, ..., V_2H}, then the frequency w in rad/s;
/// errata 11: the system is autonomous, the period is an unknown).
///
/// Residual (eq. 65 with the phase condition):
///
///     R_hb(V, w) = D(w) V - F_NL(V),   F_NL = DFT[ f( IDFT[V] ) ]   (eq. 64)
///     R_phase    = b_1[phase_coordinate]
///
/// D(w) is the spectral derivative (Appendix D's A): on the pair (a_k, b_k) the
/// block [[0, k w I], [-k w I, 0]]. The DFT is the standard real DFT on N
/// equally spaced samples of one period (FFTW r2c / c2r), an exact inverse
/// pair for N >= 2H+1 (errata 12, tested by the round trip).
///
/// The Jacobian is the exact derivative of this discrete residual: dF_NL/dV is
/// assembled from the discrete Fourier coefficients of df/dy(t_j) in
/// Toeplitz + Hankel form (Appendix D's J = (Gamma (x) I) diag(df/dy) (Gamma^-1 (x) I)),
/// exact even when N is small enough to alias.

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "whirl/dense_lu.hpp"
#include "whirl/status.hpp"
#include "whirl/system.hpp"

namespace whirl {

// ---------------------------------------------------------------------------
// Fourier helpers
// ---------------------------------------------------------------------------

/// Largest number of harmonics any solver accepts (a budget: the Newton matrices grow
/// as (n (2H+1))^2; checked before anything is allocated).
inline constexpr int kMaxHarmonics = 200;

/// Column index of a_k (k >= 1) in the n x (2H+1) coefficient matrix: 2k - 1.
[[nodiscard]] constexpr Eigen::Index cosine_column(int k) noexcept { return 2 * static_cast<Eigen::Index>(k) - 1; }
/// Column index of b_k (k >= 1) in the n x (2H+1) coefficient matrix: 2k.
[[nodiscard]] constexpr Eigen::Index sine_column(int k) noexcept { return 2 * static_cast<Eigen::Index>(k); }

/// Smallest number of time samples for which the AFT residual of a polynomial
/// right-hand side of degree `degree` is free of aliasing on harmonics 0..H:
/// f(y(t)) carries harmonics up to degree*H, and harmonic q aliases onto q - N,
/// so N >= (degree + 1) H + 1 (method.md pitfall 3 states d H + 1, which is the
/// bound for degree - 1; this is the safe one). Never below 2H + 1.
/// Throws std::invalid_argument if harmonics < 1 or degree < 1.
[[nodiscard]] int minimum_time_samples(int harmonics, int degree);

/// The automatic number of samples used when HarmonicBalanceOptions::time_samples
/// is 0: the smallest power of two >= max(64, 4 (2H + 1)); exact for polynomial
/// right-hand sides up to degree 7 and generous for rational ones (pitfall 3).
[[nodiscard]] int default_time_samples(int harmonics);

/// Samples of y(t) at t_j = j T / N, j = 0..N-1, of one period T = 2 pi / w:
/// returns n x N, column j = y(t_j) (eq. 61 evaluated with FFTW c2r, the IDFT of eq. 64).
/// coefficients is n x (2H+1); requires N >= 2H+1 (throws std::invalid_argument).
[[nodiscard]] Eigen::MatrixXd fourier_to_samples(const Eigen::MatrixXd& coefficients, int samples);

/// Half peak-to-peak, (max - min) / 2, of the first `states` rows of a cycle given by its
/// n x (2H+1) coefficients, over max(256, 8H) samples of the period (one per state).
[[nodiscard]] Eigen::VectorXd fourier_half_peak_to_peak(const Eigen::MatrixXd& coefficients, Eigen::Index states);

/// The real DFT of n x N samples of one period back to n x (2H+1) coefficients
/// [a_0, a_1, b_1, ..., a_H, b_H]: a_0 = mean, a_k = (2/N) sum y_j cos(2 pi jk/N),
/// b_k = (2/N) sum y_j sin(2 pi jk/N) (FFTW r2c, the DFT of eq. 64).
/// Requires N >= 2H+1 (throws std::invalid_argument). The exact inverse of
/// fourier_to_samples (errata 12).
[[nodiscard]] Eigen::MatrixXd samples_to_fourier(const Eigen::MatrixXd& samples, int harmonics);

/// The coefficients padded with zero harmonics (or truncated) to H: n x (2H+1).
[[nodiscard]] Eigen::MatrixXd resize_harmonics(const Eigen::MatrixXd& coefficients, int harmonics);

/// Initial guess from a linear mode (method.md section 9): for the complex
/// eigenvector phi of df/dy(y_eq) at the eigenvalue i w0 and an amplitude r,
/// y(t) = y_eq + r Re(phi e^{i w0 t}), i.e. a_0 = y_eq, a_1 = r Re(phi),
/// b_1 = -r Im(phi), higher harmonics zero. phi is first multiplied by the unit
/// phase e^{-i arg(phi[phase_coordinate])} (a time shift), so that
/// b_1[phase_coordinate] = 0 and a_1[phase_coordinate] > 0: the phase condition
/// holds. phi is used as given (no normalisation: r multiplies it).
/// Returns n x (2H+1). Throws std::invalid_argument on size mismatch,
/// harmonics < 1, a phase_coordinate out of range or where |phi| vanishes
/// (below 1e-12 ||phi||: the phase cannot be fixed on that coordinate).
[[nodiscard]] Eigen::MatrixXd linear_mode_guess(const Eigen::VectorXd& equilibrium, const Eigen::VectorXcd& mode,
                                                double amplitude, int harmonics,
                                                Eigen::Index phase_coordinate = 0);

// ---------------------------------------------------------------------------
// The reusable discrete problem: residual and exact Jacobian in (V, w)
// ---------------------------------------------------------------------------

namespace detail {
struct HarmonicBalanceWorkspace;  // FFTW buffers and plans (fftw3.h stays out of this header)
}

/// The discrete AFT harmonic-balance problem for one system, H and N: the
/// residual R(z) and its exact Jacobian dR/dz, z = [vec(V); w] (eqs. 62-65).
///
/// This is the building block for solvers beyond solve_harmonic_balance():
/// - continuation in a parameter p of the system: use residual()/jacobian() for
///   the (V, w) columns and add the parameter column dR/dp = -DFT[df/dp(y(t))],
///   which aft() computes for any system g of the same dimension (pass df/dp
///   as a FirstOrderSystem, or difference aft() of f at p +- h); the problem
///   keeps a reference to `system`, so a parameter changed on that object is
///   seen by the next call;
/// - Floquet / Hill analysis of a computed cycle: nonlinear_jacobian() is the
///   frequency-domain (Hill) matrix of df/dy(y(t)) and derivative_matrix() the
///   operator D(w); the Floquet exponents lambda are approximated by the
///   eigenvalues of nonlinear_jacobian(V) - D(w) (perturbations e^{lambda t} p(t),
///   p with harmonics up to H), the physically meaningful ones being those with
///   the smallest |Im lambda| in each family lambda + i k w.
///
/// Preallocates every buffer at construction (FFTW plans come from a shared,
/// mutex-guarded cache, planned once per size): no allocation in residual(),
/// jacobian() or aft(). Not thread-safe: the buffers are mutable state, use one
/// object per thread (the system itself must tolerate concurrent calls).
class HarmonicBalanceProblem {
 public:
  /// Throws std::invalid_argument if harmonics < 1, time_samples is neither 0
  /// (automatic: default_time_samples) nor >= 2H+1, the system has dimension 0,
  /// or phase_coordinate is not in [0, n).
  HarmonicBalanceProblem(const FirstOrderSystem& system, int harmonics, int time_samples = 0,
                         Eigen::Index phase_coordinate = 0);
  ~HarmonicBalanceProblem();
  HarmonicBalanceProblem(const HarmonicBalanceProblem&) = delete;
  HarmonicBalanceProblem& operator=(const HarmonicBalanceProblem&) = delete;
  HarmonicBalanceProblem(HarmonicBalanceProblem&&) noexcept;
  HarmonicBalanceProblem& operator=(HarmonicBalanceProblem&&) = delete;

  /// n, the number of states.
  [[nodiscard]] Eigen::Index dimension() const noexcept { return n_; }
  /// H, the highest harmonic.
  [[nodiscard]] int harmonics() const noexcept { return harmonics_; }
  /// N, the number of time samples per period used by the AFT.
  [[nodiscard]] int time_samples() const noexcept { return samples_; }
  /// The coordinate whose b_1 is fixed to zero by the phase condition.
  [[nodiscard]] Eigen::Index phase_coordinate() const noexcept { return phase_coordinate_; }
  /// n (2H+1), the number of Fourier unknowns (and of harmonic-balance equations).
  [[nodiscard]] Eigen::Index coefficient_count() const noexcept { return n_ * (2 * harmonics_ + 1); }
  /// n (2H+1) + 1, the size of z and of R: Fourier unknowns plus w.
  [[nodiscard]] Eigen::Index unknown_count() const noexcept { return coefficient_count() + 1; }
  /// Index in z (and row in R) of the phase equation / of w: n (2H+1).
  [[nodiscard]] Eigen::Index omega_index() const noexcept { return coefficient_count(); }
  /// Index in z of b_1[phase_coordinate], the unknown the phase condition pins.
  [[nodiscard]] Eigen::Index phase_index() const noexcept { return sine_column(1) * n_ + phase_coordinate_; }
  /// The system the problem was built on.
  [[nodiscard]] const FirstOrderSystem& system() const noexcept { return *system_; }

  /// z = [vec(coefficients); omega_rad_s]. Throws std::invalid_argument on a shape mismatch.
  [[nodiscard]] Eigen::VectorXd pack(const Eigen::MatrixXd& coefficients, double omega_rad_s) const;
  /// The n x (2H+1) coefficients held in z.
  [[nodiscard]] Eigen::MatrixXd unpack_coefficients(const Eigen::Ref<const Eigen::VectorXd>& z) const;

  /// F = DFT[g(IDFT[coefficients])] for any system g of dimension n (eq. 64);
  /// coefficients and out are n x (2H+1). With g = system() this is F_NL.
  void aft(const FirstOrderSystem& g, const Eigen::Ref<const Eigen::MatrixXd>& coefficients,
           Eigen::Ref<Eigen::MatrixXd> out);

  /// dF_NL/dV at coefficients: the n(2H+1) square matrix, in the ordering of z,
  /// exact derivative of the discrete F_NL (Appendix D's J, built from the DFT of
  /// df/dy(t_j) in Toeplitz + Hankel form).
  void nonlinear_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& coefficients, Eigen::Ref<Eigen::MatrixXd> out);

  /// D(w), the n(2H+1) square spectral-derivative matrix (Appendix D's A).
  [[nodiscard]] Eigen::MatrixXd derivative_matrix(double omega_rad_s) const;

  /// R(z) (size unknown_count()): rows 0..n(2H+1)-1 are D(w)V - F_NL(V) (eq. 65),
  /// the last row is the phase condition b_1[phase_coordinate].
  void residual(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r);

  /// dR/dz (unknown_count() square): [[D(w) - dF_NL/dV, dD/dw V], [e_phase^T, 0]].
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::MatrixXd> jac);

  /// residual() and jacobian() together, sharing the synthesis of y(t_j).
  void residual_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r,
                             Eigen::Ref<Eigen::MatrixXd> jac);

  /// dR_hb/dw = (dD/dw) V at z: k b_k on the rows of a_k, -k a_k on those of b_k
  /// (size n(2H+1): the frequency column of jacobian() without the phase row).
  [[nodiscard]] Eigen::VectorXd frequency_column(const Eigen::Ref<const Eigen::VectorXd>& z) const;

  /// Evaluate df/dy at the time samples of the cycle z and transform it: the first
  /// half of jacobian(), which jacobian_block() and active_rows() then read.
  void prepare_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z);

  /// dF_NL/dV (Appendix D's J) of the df/dy prepared last, restricted to the states
  /// `rows` (equations) and `cols` (unknowns), with the constant n x n matrix
  /// `constant` subtracted from df/dy first (pass an empty matrix for none):
  /// |rows|(2H+1) x |cols|(2H+1), coefficient-major like z (entry c |rows| + i is
  /// state rows[i] in coefficient column c).
  [[nodiscard]] Eigen::MatrixXd jacobian_block(const std::vector<Eigen::Index>& rows,
                                               const std::vector<Eigen::Index>& cols,
                                               const Eigen::MatrixXd& constant) const;

  /// The mean of df/dy over the time samples of the df/dy prepared last (n x n).
  [[nodiscard]] const Eigen::MatrixXd& mean_jacobian() const;

  /// Appendix D's J of diag(phi'(G y(t))), the point forces' slopes at the time samples
  /// of z: r(2H+1) square, coefficient-major (entry c r + i is argument i in coefficient
  /// column c). `mean` receives the slopes' mean over the samples. Throws
  /// std::invalid_argument if G, P or the slopes do not fit the system.
  [[nodiscard]] Eigen::MatrixXd slope_matrix(const Eigen::Ref<const Eigen::VectorXd>& z, const PointForces& pf,
                                             Eigen::VectorXd& mean);

  /// The states i for which df_i/dy_j - constant(i, j) is non-zero for some j in
  /// `cols` at some time sample of the df/dy prepared last (increasing).
  [[nodiscard]] std::vector<Eigen::Index> active_rows(const std::vector<Eigen::Index>& cols,
                                                      const Eigen::MatrixXd& constant) const;

  /// Amplitude of the non-constant harmonics, sqrt(sum_{k>=1} |a_k|^2 + |b_k|^2)
  /// (the quantity that vanishes on the trivial solution V = [y_eq, 0, ...]).
  [[nodiscard]] double oscillation_amplitude(const Eigen::Ref<const Eigen::VectorXd>& z) const;

 private:
  void check_z(const Eigen::Ref<const Eigen::VectorXd>& z, const char* where) const;
  void synthesise(const double* coefficients);            // coefficients -> workspace time samples
  void analyse_into(double* out_coefficients);            // workspace rhs samples -> coefficients
  void fill_residual(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r);
  void fill_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::MatrixXd> jac);

  const FirstOrderSystem* system_;
  Eigen::Index n_;
  int harmonics_;
  int samples_;
  Eigen::Index phase_coordinate_;
  std::unique_ptr<detail::HarmonicBalanceWorkspace> work_;
};

/// The Newton matrix of a harmonic-balance problem bordered by k extra rows and
/// columns (the frequency, a continuation parameter, the phase and arclength rows):
///
///     K = [[D(w) - dF_NL/dV, C], [B^T, E]]      ((n(2H+1) + k) square),
///
/// dF_NL/dV at the coefficients of z. When the system has a LinearSplit
/// (f = A y + g(y), g reading m of the n states) K is factorised by condensation:
/// L0 = D(w) - I (x) A is block-diagonal over the harmonics (one LU per harmonic;
/// on harmonic 0, A plus the mean tangent of g over the cycle, since a structure
/// held only by its contact has a singular A), the rest of dF_NL/dV is non-zero
/// only in the m(2H+1) columns of the inputs, and the
/// Woodbury identity leaves one dense m(2H+1) system (the capacitance matrix) in
/// place of the n(2H+1) one. When g is given as r point forces with r < m
/// (LinearSplit::point_forces), the rest of dF_NL/dV has rank r(2H+1) and the
/// capacitance matrix is r(2H+1) square instead. For a mechanical A = [[0, I], [-K, -C]]
/// each harmonic's block is solved through the n/2-square dynamic stiffness
/// K - (h w)^2 I - i h w C. Every solve is refined once against K applied exactly
/// and its componentwise backward error is measured; if it exceeds
/// kCondensedBackwardError (a harmonic of L0 near resonance), or without a split,
/// K is factorised densely instead (row and column equilibrated partial-pivot LU).
class BorderedNewtonMatrix {
 public:
  /// Factorise K at z (problem.prepare_jacobian(z) is called here unless the point
  /// forces are used). C and B are
  /// n(2H+1) x k, E is k x k. Returns Singular if K is numerically singular
  /// (reciprocal condition estimate of a factor below rcond_floor), else Converged.
  /// Throws std::invalid_argument on inconsistent sizes.
  Status factorise(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::MatrixXd& C, const Eigen::MatrixXd& B, const Eigen::MatrixXd& E,
                   double rcond_floor = 1e-14);
  /// x = K^-1 rhs (rhs of size n(2H+1) + k).
  [[nodiscard]] Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;
  /// x = K^-T rhs (the left solve, e.g. for a left null vector).
  [[nodiscard]] Eigen::VectorXd solve_transposed(const Eigen::VectorXd& rhs) const;
  /// Whether the last factorisation is the condensed one (else dense).
  [[nodiscard]] bool condensed() const noexcept { return condensed_; }
  /// Size of the dense system factorised last: m(2H+1) + 2k condensed (r(2H+1) + 2k on
  /// point forces), n(2H+1) + k dense.
  [[nodiscard]] Eigen::Index dense_size() const noexcept;

 private:
  Eigen::VectorXd solve_once(const Eigen::VectorXd& rhs) const;
  Eigen::VectorXd apply(const Eigen::VectorXd& x) const;           // K x, condensed form
  Eigen::VectorXd apply_abs(const Eigen::VectorXd& x) const;       // |K| |x|, condensed form
  Eigen::VectorXd apply_l0(const Eigen::VectorXd& x, bool absolute) const;  // (|)L0(|) x
  Eigen::VectorXd solve_l0(const Eigen::VectorXd& b, bool transpose) const;
  bool factorise_blocks(double w, double rcond_floor);  // L0's harmonic blocks; false if one is singular
  Eigen::MatrixXd solve_mean(const Eigen::MatrixXd& b, bool transpose) const;  // harmonic 0: (-A0)^-1 b or ^-T
  Eigen::MatrixXcd solve_harmonic(int h, const Eigen::MatrixXcd& c, bool adjoint) const;  // (-A - i h w I)^-1 c or ^-H
  bool nonlinear_factors(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                         const LinearSplit& split);  // G, P, Bn and A0; false if nothing to gain
  bool factorise_condensed(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                           const LinearSplit& split, double w, double rcond_floor);
  Status factorise_dense(HarmonicBalanceProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z, double w,
                         double rcond_floor);

  Eigen::Index n_ = 0, nc_ = 0, k_ = 0;
  int harmonics_ = 0;
  double omega_ = 0.0;
  bool condensed_ = false;
  Eigen::MatrixXd C_, B_, E_;
  // condensed factors
  Eigen::MatrixXd a_, abs_a_;                  // A of the split, |A|
  Eigen::MatrixXd a0_, abs_a0_;                // A + the mean tangent of g (harmonic 0), |.|
  Eigen::MatrixXd g_, abs_g_;                  // G (s x n): the condensation's inputs, |G|
  Eigen::MatrixXd p_, abs_p_;                  // P (n x r): where they act, |P|
  // L0's blocks, row-equilibrated: -A0 (harmonic 0) and -A - i h w I (harmonic h >= 1), or
  // for a mechanical A = [[0, I], [-K, -C]] (second_order_) their halves K0 and the
  // dynamic stiffness K - (h w)^2 I - i h w C.
  bool second_order_ = false;
  Eigen::PartialPivLU<Eigen::MatrixXd> mean_block_;
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXcd>> blocks_;
  std::vector<Eigen::VectorXd> block_rows_;    // the row scales of each harmonic's block
  Eigen::MatrixXd bn_;                         // r(2H+1) x s(2H+1): dF_NL/dV - L0 terms = (I (x) P) Bn (I (x) G)
  Eigen::SparseMatrix<double, Eigen::RowMajor> bn_sparse_;  // Bn of point forces (diagonal blocks), else empty
  Eigen::MatrixXd x_;                          // L0^-1 C
  DenseLU cap_;                                // the capacitance matrix, row-equilibrated
  Eigen::VectorXd cap_rows_;
  // dense factors
  DenseLU dense_;
  Eigen::VectorXd dense_rows_, dense_cols_;
};

/// Componentwise backward error above which a condensed solve is abandoned for the dense one.
inline constexpr double kCondensedBackwardError = 1e-11;

// ---------------------------------------------------------------------------
// The solver
// ---------------------------------------------------------------------------

/// Options of solve_harmonic_balance() (Ceres style: inline defaults, validate()).
struct HarmonicBalanceOptions {
  /// H, the highest harmonic kept in eq. 61 (>= 1).
  int harmonics = 5;
  /// N, time samples per period for the AFT (eq. 64); 0 = automatic
  /// (default_time_samples(H), at least 64). Otherwise >= 2H + 1; for a polynomial
  /// f of degree d, N >= (d+1)H + 1 is alias-free (minimum_time_samples).
  int time_samples = 0;
  /// Coordinate whose first-harmonic sine coefficient b_1 is fixed to zero (method.md
  /// pitfall 2). It must oscillate at the fundamental on the cycle, else the Newton
  /// matrix is singular (status Singular); < dimension() (checked by the solver).
  Eigen::Index phase_coordinate = 0;
  /// Converged when delta1 = ||R_hb|| (eq. 66) <= residual_tolerance * ||D(w) V||
  /// (relative to the size of the derivative term, so state units do not matter) ...
  double residual_tolerance = 1e-10;
  /// ... and delta2 = ||Delta V|| (eq. 66) <= step_tolerance * ||V|| and
  /// |Delta w| <= step_tolerance * w.
  double step_tolerance = 1e-10;
  /// Newton iteration budget (>= 1).
  int max_iterations = 50;
  /// Absolute floor on the oscillation amplitude (oscillation_amplitude()): below
  /// it the iterate is the trivial solution and the status is NotFound (pitfall 2).
  double min_amplitude = 1e-12;
  /// Relative floor: an iterate whose oscillation amplitude falls below
  /// min_relative_amplitude times that of the initial guess is also trivial.
  double min_relative_amplitude = 1e-6;
  /// Newton on R_hb / amplitude instead of R_hb (a deflation of the trivial
  /// solution V -> 0, pitfall 2); same roots, same quadratic convergence, but
  /// steps that merely shrink the orbit are not rewarded. The phase row is unscaled.
  bool amplitude_scaled_residual = true;
  /// Step limit: ||Delta V_osc|| <= max_step_ratio * amplitude and
  /// |Delta w| <= max_step_ratio * w (the step is scaled down as a whole).
  double max_step_ratio = 1.0;
  /// Halvings of the step allowed while the merit ||R|| (scaled if
  /// amplitude_scaled_residual) does not decrease; if none decreases it, the
  /// shortest step is taken anyway (counted in the history).
  int max_backtracks = 8;
  /// Reciprocal condition number (LU estimate) below which the Newton matrix is Singular.
  double singular_rcond = 1e-14;
  /// After convergence, re-evaluate the relative residual with 2N samples and
  /// report it as aliasing_residual (pitfall 3: doubling N must change nothing).
  bool check_aliasing = true;
  /// Reuse the Newton matrix's factorisation while each step still reduces the
  /// merit tenfold (chord iterations): far cheaper per iteration for large systems
  /// started close to the solution; plain Newton (false) converges quadratically.
  bool reuse_jacobian = false;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// One Newton iteration of solve_harmonic_balance().
struct HarmonicBalanceIteration {
  int iteration = 0;             ///< 1-based
  double residual_norm = 0.0;    ///< delta1 = ||R_hb|| after the step (eq. 66)
  double step_norm = 0.0;        ///< delta2 = ||Delta V|| of the step taken (eq. 66)
  double omega_rad_s = 0.0;      ///< w after the step
  double amplitude = 0.0;        ///< oscillation amplitude after the step
  double step_fraction = 1.0;    ///< fraction of the Newton step taken (limit x backtracking);
                                 ///< negative if no trial decreased the merit and the shortest was taken
  double rcond = 0.0;            ///< reciprocal condition estimate of the Newton matrix
};

/// The limit cycle found by solve_harmonic_balance() and how the solve went.
struct HarmonicBalanceResult {
  Status status = Status::NotFound;  ///< Converged, MaxIterations, Singular, Diverged or NotFound (trivial)
  std::string message;               ///< one line: why it stopped
  Eigen::MatrixXd coefficients;      ///< n x (2H+1), [a_0, a_1, b_1, ..., a_H, b_H] (eq. 61)
  double omega_rad_s = 0.0;          ///< w, fundamental angular frequency [rad/s]
  int harmonics = 0;                 ///< H
  int time_samples = 0;              ///< N used by the AFT
  int iterations = 0;                ///< Newton iterations performed
  double residual_norm = 0.0;        ///< delta1 = ||R_hb|| at the returned point (eq. 66)
  double relative_residual = 0.0;    ///< delta1 / ||D(w) V||
  double step_norm = 0.0;            ///< delta2 = ||Delta V|| of the last step (eq. 66)
  double aliasing_residual = -1.0;   ///< relative residual with 2N samples (-1: not checked)
  std::vector<HarmonicBalanceIteration> history;  ///< per-iteration records

  /// Period T = 2 pi / w [s].
  [[nodiscard]] double period_s() const;
  /// Frequency w / (2 pi) [Hz].
  [[nodiscard]] double frequency_hz() const;
  /// y(t_j) at t_j = j T / samples over one period: n x samples (eq. 61).
  [[nodiscard]] Eigen::MatrixXd sample(int samples) const;
  /// Half the peak-to-peak of each coordinate over one period, from `samples` samples
  /// (the limit-cycle amplitude of method.md section 10).
  [[nodiscard]] Eigen::VectorXd half_peak_to_peak(int samples = 512) const;
  /// a_0, the mean of y over one period.
  [[nodiscard]] Eigen::VectorXd mean() const;
  /// n x H harmonic amplitudes sqrt(a_k^2 + b_k^2), column k-1 for harmonic k.
  [[nodiscard]] Eigen::MatrixXd harmonic_amplitudes() const;
  /// A few lines: status, w, T, iterations, delta1, delta2, aliasing check.
  [[nodiscard]] std::string report() const;
};

/// Limit cycle of y' = f(y) by AFT harmonic balance and Newton with the exact
/// Jacobian (eqs. 61-66), from initial coefficients (n x (2H+1), e.g. from
/// linear_mode_guess()) and an initial frequency [rad/s]. If
/// initial_coefficients has fewer harmonic columns than 2H+1 it is padded with
/// zeros (more columns are truncated), so a lower-H solution can seed a higher H.
/// Never returns a trivial solution as Converged: an iterate whose oscillation
/// amplitude falls below the floors of the options gives NotFound.
/// Throws std::invalid_argument on invalid options, a wrong number of rows, an
/// even column count, non-finite input or initial_omega_rad_s <= 0.
[[nodiscard]] HarmonicBalanceResult solve_harmonic_balance(const FirstOrderSystem& system,
                                                           const Eigen::MatrixXd& initial_coefficients,
                                                           double initial_omega_rad_s,
                                                           const HarmonicBalanceOptions& options = {});

}  // namespace whirl
