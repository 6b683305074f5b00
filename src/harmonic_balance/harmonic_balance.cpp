/// \file harmonic_balance.cpp
/// AFT harmonic balance (paper section 6, eqs. 61-66, Appendix D; method.md section 9).
///
/// Conventions (see harmonic_balance.hpp): theta_j = 2 pi j / N, samples stored
/// n x N column-major (one state vector per column, so f can be evaluated in
/// place), FFTW transforms n interleaved series (stride n, distance 1).

#include "whirl/harmonic_balance.hpp"

#include <fftw3.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace whirl {

namespace detail {
namespace {

// ---------------------------------------------------------------------------
// FFTW plan cache. Planning is not thread-safe in FFTW, execution is: plans are
// created once per (direction, number of series, N) under a mutex and executed
// with the new-array interface on fftw_malloc'd (hence equally aligned) buffers.
// The cache is never destroyed (plans stay reachable until exit).
// ---------------------------------------------------------------------------

enum class PlanKind { r2c, c2r };

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

fftw_plan cached_plan(PlanKind kind, int series, int samples) {
  using Key = std::tuple<int, int, int>;
  static auto* cache = new std::map<Key, fftw_plan>();
  const Key key{static_cast<int>(kind), series, samples};
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  if (auto it = cache->find(key); it != cache->end()) return it->second;

  const int complex_len = samples / 2 + 1;
  auto* real_buf = static_cast<double*>(fftw_malloc(sizeof(double) * static_cast<std::size_t>(series) * samples));
  auto* cplx_buf = static_cast<fftw_complex*>(
      fftw_malloc(sizeof(fftw_complex) * static_cast<std::size_t>(series) * complex_len));
  if (real_buf == nullptr || cplx_buf == nullptr) {
    fftw_free(real_buf);
    fftw_free(cplx_buf);
    throw std::bad_alloc();
  }
  int n_arr[1] = {samples};
  // FFTW_ESTIMATE never touches the arrays while planning and is fast; the sizes
  // here (N <= a few hundred) gain little from FFTW_MEASURE.
  fftw_plan plan = nullptr;
  if (kind == PlanKind::r2c) {
    plan = fftw_plan_many_dft_r2c(1, n_arr, series, real_buf, nullptr, series, 1, cplx_buf, nullptr, series, 1,
                                  FFTW_ESTIMATE);
  } else {
    plan = fftw_plan_many_dft_c2r(1, n_arr, series, cplx_buf, nullptr, series, 1, real_buf, nullptr, series, 1,
                                  FFTW_ESTIMATE);
  }
  fftw_free(real_buf);
  fftw_free(cplx_buf);
  if (plan == nullptr) throw std::runtime_error("whirl::harmonic_balance: FFTW could not create a plan");
  cache->emplace(key, plan);
  return plan;
}

template <class T>
T* fftw_array(std::size_t count) {
  auto* p = static_cast<T*>(fftw_malloc(sizeof(T) * std::max<std::size_t>(count, 1)));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

/// The Toeplitz + Hankel assembly of Appendix D's J from the cosine and sine
/// coefficients C_q, S_q (q = 0..2H) of a sampled matrix function J(t) (any block shape):
///   (a0,a0)=C_0      (a0,a_m)=C_m                  (a0,b_m)=S_m
///   (a_k,a0)=2C_k    (a_k,a_m)=C_{|k-m|}+C_{k+m}   (a_k,b_m)=S_{k+m}+S_{m-k}
///   (b_k,a0)=2S_k    (b_k,a_m)=S_{k+m}+S_{k-m}     (b_k,b_m)=C_{|k-m|}-C_{k+m}
void assemble_blocks(const std::vector<Eigen::MatrixXd>& C, const std::vector<Eigen::MatrixXd>& S, int h,
                     Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index br = C[0].rows(), bc = C[0].cols();
  auto blk = [&](Eigen::Index row_col, Eigen::Index col_col) { return out.block(row_col * br, col_col * bc, br, bc); };
  blk(0, 0) = C[0];
  for (int m = 1; m <= h; ++m) {
    blk(0, cosine_column(m)) = C[static_cast<std::size_t>(m)];
    blk(0, sine_column(m)) = S[static_cast<std::size_t>(m)];
  }
  for (int k = 1; k <= h; ++k) {
    const Eigen::Index ak = cosine_column(k);
    const Eigen::Index bk = sine_column(k);
    blk(ak, 0) = 2.0 * C[static_cast<std::size_t>(k)];
    blk(bk, 0) = 2.0 * S[static_cast<std::size_t>(k)];
    for (int m = 1; m <= h; ++m) {
      const Eigen::Index am = cosine_column(m);
      const Eigen::Index bm = sine_column(m);
      const auto d = static_cast<std::size_t>(std::abs(k - m)), sum = static_cast<std::size_t>(k + m);
      const double sgn = (k >= m) ? 1.0 : -1.0;  // S_{k-m} = sgn * S_{|k-m|}
      blk(ak, am) = C[d] + C[sum];
      blk(bk, bm) = C[d] - C[sum];
      blk(ak, bm) = S[sum] - sgn * S[d];
      blk(bk, am) = S[sum] + sgn * S[d];
    }
  }
}

/// C_q, S_q (q = 0..2H) of `series` real series of N samples (time: series x N,
/// column-major; freq: series x (N/2+1)) into C[q] and S[q] (series entries each). Indices
/// past N/2 come from the conjugate symmetry of a real series' DFT (X_q = conj(X_{N-q})),
/// which keeps the Jacobian exact even when N is small enough for the products to alias.
void transform_products(fftw_plan r2c, double* time, fftw_complex* freq, Eigen::Index series, int samples,
                        int harmonics, std::vector<Eigen::MatrixXd>& C, std::vector<Eigen::MatrixXd>& S) {
  fftw_execute_dft_r2c(r2c, time, freq);
  const double inv_n = 1.0 / samples;
  for (int q = 0; q <= 2 * harmonics; ++q) {
    const int qq = (q <= samples / 2) ? q : samples - q;
    const double sign = (q <= samples / 2) ? 1.0 : -1.0;
    const fftw_complex* src = freq + static_cast<std::ptrdiff_t>(qq) * series;
    double* c = C[static_cast<std::size_t>(q)].data();
    double* s = S[static_cast<std::size_t>(q)].data();
    for (Eigen::Index e = 0; e < series; ++e) {
      c[e] = src[e][0] * inv_n;
      s[e] = -sign * src[e][1] * inv_n;
    }
  }
}

}  // namespace

/// Buffers and plans of one HarmonicBalanceProblem (sizes fixed at construction).
struct HarmonicBalanceWorkspace {
  Eigen::Index n = 0;
  int harmonics = 0;
  int samples = 0;
  int complex_len = 0;
  double* y_time = nullptr;          // n x N, y(t_j)
  double* f_time = nullptr;          // n x N, f(y(t_j))
  fftw_complex* y_freq = nullptr;    // n x (N/2+1)
  double* j_time = nullptr;          // (n n) x N, df/dy(t_j) column-major per sample
  fftw_complex* j_freq = nullptr;    // (n n) x (N/2+1)
  fftw_plan c2r_state = nullptr;     // n series
  fftw_plan r2c_state = nullptr;     // n series
  fftw_plan r2c_jacobian = nullptr;  // n^2 series
  std::vector<Eigen::MatrixXd> cos_coeff;  // C_q = (1/N) sum_j J_j cos(q theta_j), q = 0..2H
  std::vector<Eigen::MatrixXd> sin_coeff;  // S_q = (1/N) sum_j J_j sin(q theta_j)

  /// with_jacobian = false skips the (n n) x N buffers and plan (the free Fourier helpers).
  HarmonicBalanceWorkspace(Eigen::Index n_, int h_, int samples_, bool with_jacobian)
      : n(n_), harmonics(h_), samples(samples_) {
    complex_len = samples / 2 + 1;
    const auto nn = static_cast<std::size_t>(n);
    const auto ns = static_cast<std::size_t>(samples);
    const auto nc = static_cast<std::size_t>(complex_len);
    try {
      y_time = fftw_array<double>(nn * ns);
      f_time = fftw_array<double>(nn * ns);
      y_freq = fftw_array<fftw_complex>(nn * nc);
      c2r_state = cached_plan(PlanKind::c2r, static_cast<int>(n), samples);
      r2c_state = cached_plan(PlanKind::r2c, static_cast<int>(n), samples);
      if (with_jacobian) {
        j_time = fftw_array<double>(nn * nn * ns);
        j_freq = fftw_array<fftw_complex>(nn * nn * nc);
        r2c_jacobian = cached_plan(PlanKind::r2c, static_cast<int>(n * n), samples);
      }
    } catch (...) {
      release();
      throw;
    }
    if (with_jacobian) {
      cos_coeff.assign(static_cast<std::size_t>(2 * harmonics + 1), Eigen::MatrixXd::Zero(n, n));
      sin_coeff.assign(static_cast<std::size_t>(2 * harmonics + 1), Eigen::MatrixXd::Zero(n, n));
    }
  }
  ~HarmonicBalanceWorkspace() { release(); }
  HarmonicBalanceWorkspace(const HarmonicBalanceWorkspace&) = delete;
  HarmonicBalanceWorkspace& operator=(const HarmonicBalanceWorkspace&) = delete;

  void release() noexcept {
    fftw_free(y_time);
    fftw_free(f_time);
    fftw_free(y_freq);
    fftw_free(j_time);
    fftw_free(j_freq);
    y_time = f_time = j_time = nullptr;
    y_freq = j_freq = nullptr;
  }

  /// coefficients (n x (2H+1), column-major) -> y_time via c2r.
  void synthesise(const double* coeff) {
    const Eigen::Index nn = n;
    for (Eigen::Index i = 0; i < nn; ++i) {
      y_freq[i][0] = coeff[i];
      y_freq[i][1] = 0.0;
    }
    for (int k = 1; k < complex_len; ++k) {
      fftw_complex* col = y_freq + static_cast<std::ptrdiff_t>(k) * nn;
      if (k <= harmonics) {
        const double* a = coeff + cosine_column(k) * nn;
        const double* b = coeff + sine_column(k) * nn;
        for (Eigen::Index i = 0; i < nn; ++i) {
          col[i][0] = 0.5 * a[i];
          col[i][1] = -0.5 * b[i];
        }
      } else {
        for (Eigen::Index i = 0; i < nn; ++i) col[i][0] = col[i][1] = 0.0;
      }
    }
    fftw_execute_dft_c2r(c2r_state, y_freq, y_time);  // destroys y_freq: refilled on every call
  }

  /// series (n x N) -> coefficients (n x (2H+1), column-major) via r2c.
  void analyse(double* series, double* coeff) {
    fftw_execute_dft_r2c(r2c_state, series, y_freq);
    const Eigen::Index nn = n;
    const double inv_n = 1.0 / samples;
    for (Eigen::Index i = 0; i < nn; ++i) coeff[i] = y_freq[i][0] * inv_n;
    for (int k = 1; k <= harmonics; ++k) {
      const fftw_complex* col = y_freq + static_cast<std::ptrdiff_t>(k) * nn;
      double* a = coeff + cosine_column(k) * nn;
      double* b = coeff + sine_column(k) * nn;
      for (Eigen::Index i = 0; i < nn; ++i) {
        a[i] = 2.0 * inv_n * col[i][0];
        b[i] = -2.0 * inv_n * col[i][1];
      }
    }
  }

  void evaluate_rhs(const FirstOrderSystem& g) {
    for (int j = 0; j < samples; ++j) {
      const Eigen::Map<const Eigen::VectorXd> y(y_time + static_cast<std::ptrdiff_t>(j) * n, n);
      Eigen::Map<Eigen::VectorXd> dy(f_time + static_cast<std::ptrdiff_t>(j) * n, n);
      g.rhs(y, dy);
    }
  }

  void evaluate_jacobian(const FirstOrderSystem& g) {
    const Eigen::Index nsq = n * n;
    for (int j = 0; j < samples; ++j) {
      const Eigen::Map<const Eigen::VectorXd> y(y_time + static_cast<std::ptrdiff_t>(j) * n, n);
      Eigen::Map<Eigen::MatrixXd> jac(j_time + static_cast<std::ptrdiff_t>(j) * nsq, n, n);
      g.jacobian(y, jac);
    }
    transform_products(r2c_jacobian, j_time, j_freq, nsq, samples, harmonics, cos_coeff, sin_coeff);
  }

  /// dF_NL/dV into out (n(2H+1) square), from C_q, S_q (Appendix D's J).
  void assemble(Eigen::Ref<Eigen::MatrixXd> out) const { assemble_blocks(cos_coeff, sin_coeff, harmonics, out); }
};

}  // namespace detail

// ---------------------------------------------------------------------------
// Free helpers
// ---------------------------------------------------------------------------

int minimum_time_samples(int harmonics, int degree) {
  if (harmonics < 1)
    throw std::invalid_argument("whirl::minimum_time_samples: harmonics = " + std::to_string(harmonics) +
                                ", expected >= 1");
  if (degree < 1)
    throw std::invalid_argument("whirl::minimum_time_samples: degree = " + std::to_string(degree) +
                                ", expected >= 1");
  return std::max((degree + 1) * harmonics + 1, 2 * harmonics + 1);
}

int default_time_samples(int harmonics) {
  if (harmonics < 1)
    throw std::invalid_argument("whirl::default_time_samples: harmonics = " + std::to_string(harmonics) +
                                ", expected >= 1");
  const int want = std::max(64, 4 * (2 * harmonics + 1));
  int n = 1;
  while (n < want) n *= 2;
  return n;
}

Eigen::VectorXd fourier_half_peak_to_peak(const Eigen::MatrixXd& coefficients, Eigen::Index states) {
  const int harmonics = static_cast<int>(coefficients.cols() / 2);
  const Eigen::MatrixXd y = fourier_to_samples(coefficients, std::max(256, 8 * harmonics)).topRows(states);
  return 0.5 * (y.rowwise().maxCoeff() - y.rowwise().minCoeff());
}

Eigen::MatrixXd fourier_to_samples(const Eigen::MatrixXd& coefficients, int samples) {
  const Eigen::Index cols = coefficients.cols();
  if (cols < 1 || cols % 2 == 0)
    throw std::invalid_argument("whirl::fourier_to_samples: coefficients have " + std::to_string(cols) +
                                " columns, expected an odd number 2H+1 >= 1");
  const int h = static_cast<int>((cols - 1) / 2);
  if (samples < 2 * h + 1)
    throw std::invalid_argument("whirl::fourier_to_samples: samples = " + std::to_string(samples) +
                                ", expected >= 2H+1 = " + std::to_string(2 * h + 1));
  const Eigen::Index n = coefficients.rows();
  if (n == 0) return Eigen::MatrixXd(0, samples);
  detail::HarmonicBalanceWorkspace w(n, std::max(h, 1), samples, false);
  Eigen::MatrixXd padded = Eigen::MatrixXd::Zero(n, 2 * std::max(h, 1) + 1);
  padded.leftCols(cols) = coefficients;
  w.synthesise(padded.data());
  return Eigen::Map<const Eigen::MatrixXd>(w.y_time, n, samples);
}

Eigen::MatrixXd samples_to_fourier(const Eigen::MatrixXd& samples, int harmonics) {
  if (harmonics < 0)
    throw std::invalid_argument("whirl::samples_to_fourier: harmonics = " + std::to_string(harmonics) +
                                ", expected >= 0");
  const auto count = static_cast<int>(samples.cols());
  if (count < 2 * harmonics + 1)
    throw std::invalid_argument("whirl::samples_to_fourier: " + std::to_string(count) +
                                " samples, expected >= 2H+1 = " + std::to_string(2 * harmonics + 1));
  const Eigen::Index n = samples.rows();
  const int h = std::max(harmonics, 1);
  if (n == 0 || count < 2 * h + 1) {
    // H = 0 with a single sample (or no rows): the mean is all there is.
    Eigen::MatrixXd out(n, 2 * harmonics + 1);
    out.col(0) = samples.rowwise().mean();
    return out;
  }
  detail::HarmonicBalanceWorkspace w(n, h, count, false);
  std::copy(samples.data(), samples.data() + samples.size(), w.f_time);
  Eigen::MatrixXd out(n, 2 * h + 1);
  w.analyse(w.f_time, out.data());
  return out.leftCols(2 * harmonics + 1);
}

Eigen::MatrixXd resize_harmonics(const Eigen::MatrixXd& coefficients, int harmonics) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(coefficients.rows(), 2 * harmonics + 1);
  const Eigen::Index cols = std::min(coefficients.cols(), out.cols());
  out.leftCols(cols) = coefficients.leftCols(cols);
  return out;
}

Eigen::MatrixXd linear_mode_guess(const Eigen::VectorXd& equilibrium, const Eigen::VectorXcd& mode, double amplitude,
                                  int harmonics, Eigen::Index phase_coordinate) {
  if (harmonics < 1)
    throw std::invalid_argument("whirl::linear_mode_guess: harmonics = " + std::to_string(harmonics) +
                                ", expected >= 1");
  if (equilibrium.size() != mode.size())
    throw std::invalid_argument("whirl::linear_mode_guess: equilibrium has size " +
                                std::to_string(equilibrium.size()) + " but mode has size " +
                                std::to_string(mode.size()));
  if (phase_coordinate < 0 || phase_coordinate >= mode.size())
    throw std::invalid_argument("whirl::linear_mode_guess: phase_coordinate = " + std::to_string(phase_coordinate) +
                                ", expected in [0, " + std::to_string(mode.size()) + ")");
  if (!std::isfinite(amplitude))
    throw std::invalid_argument("whirl::linear_mode_guess: amplitude is not finite");
  const double pivot = std::abs(mode(phase_coordinate));
  if (!(pivot > 1e-12 * mode.norm()))
    throw std::invalid_argument("whirl::linear_mode_guess: the mode vanishes at phase_coordinate = " +
                                std::to_string(phase_coordinate) +
                                " (|phi_k| = " + std::to_string(pivot) + "): the phase cannot be fixed there");
  const std::complex<double> rotation = std::conj(mode(phase_coordinate)) / pivot;  // e^{-i arg phi_k}
  const Eigen::VectorXcd phi = mode * rotation;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(mode.size(), 2 * harmonics + 1);
  c.col(0) = equilibrium;
  c.col(cosine_column(1)) = amplitude * phi.real();
  c.col(sine_column(1)) = -amplitude * phi.imag();
  c(phase_coordinate, sine_column(1)) = 0.0;  // exactly, not to rounding
  return c;
}

// ---------------------------------------------------------------------------
// HarmonicBalanceProblem
// ---------------------------------------------------------------------------

HarmonicBalanceProblem::HarmonicBalanceProblem(const FirstOrderSystem& system, int harmonics, int time_samples,
                                               Eigen::Index phase_coordinate)
    : system_(&system), n_(system.dimension()), harmonics_(harmonics), samples_(time_samples),
      phase_coordinate_(phase_coordinate) {
  if (harmonics < 1)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem: harmonics = " + std::to_string(harmonics) +
                                ", expected >= 1");
  if (time_samples == 0) samples_ = default_time_samples(harmonics);
  if (samples_ < 2 * harmonics + 1)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem: time_samples = " + std::to_string(time_samples) +
                                ", expected 0 (automatic) or >= 2H+1 = " + std::to_string(2 * harmonics + 1));
  if (n_ < 1)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem: the system has dimension " + std::to_string(n_) +
                                ", expected >= 1");
  if (phase_coordinate < 0 || phase_coordinate >= n_)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem: phase_coordinate = " +
                                std::to_string(phase_coordinate) + ", expected in [0, " + std::to_string(n_) + ")");
  work_ = std::make_unique<detail::HarmonicBalanceWorkspace>(n_, harmonics_, samples_, true);
}

HarmonicBalanceProblem::~HarmonicBalanceProblem() = default;
HarmonicBalanceProblem::HarmonicBalanceProblem(HarmonicBalanceProblem&&) noexcept = default;

void HarmonicBalanceProblem::check_z(const Eigen::Ref<const Eigen::VectorXd>& z, const char* where) const {
  if (z.size() != unknown_count())
    throw std::invalid_argument(std::string("whirl::HarmonicBalanceProblem::") + where + ": z has size " +
                                std::to_string(z.size()) + ", expected n(2H+1)+1 = " +
                                std::to_string(unknown_count()));
}

Eigen::VectorXd HarmonicBalanceProblem::pack(const Eigen::MatrixXd& coefficients, double omega_rad_s) const {
  if (coefficients.rows() != n_ || coefficients.cols() != 2 * harmonics_ + 1)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::pack: coefficients are " +
                                std::to_string(coefficients.rows()) + " x " + std::to_string(coefficients.cols()) +
                                ", expected " + std::to_string(n_) + " x " + std::to_string(2 * harmonics_ + 1));
  Eigen::VectorXd z(unknown_count());
  z.head(coefficient_count()) = Eigen::Map<const Eigen::VectorXd>(coefficients.data(), coefficient_count());
  z(omega_index()) = omega_rad_s;
  return z;
}

Eigen::MatrixXd HarmonicBalanceProblem::unpack_coefficients(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  check_z(z, "unpack_coefficients");
  Eigen::MatrixXd c(n_, 2 * harmonics_ + 1);
  Eigen::Map<Eigen::VectorXd>(c.data(), coefficient_count()) = z.head(coefficient_count());
  return c;
}

void HarmonicBalanceProblem::synthesise(const double* coefficients) { work_->synthesise(coefficients); }

void HarmonicBalanceProblem::analyse_into(double* out_coefficients) {
  work_->analyse(work_->f_time, out_coefficients);
}

void HarmonicBalanceProblem::aft(const FirstOrderSystem& g, const Eigen::Ref<const Eigen::MatrixXd>& coefficients,
                                 Eigen::Ref<Eigen::MatrixXd> out) {
  if (g.dimension() != n_)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::aft: system has dimension " +
                                std::to_string(g.dimension()) + ", expected " + std::to_string(n_));
  const Eigen::Index cols = 2 * harmonics_ + 1;
  if (coefficients.rows() != n_ || coefficients.cols() != cols || out.rows() != n_ || out.cols() != cols)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::aft: coefficients and out must be " +
                                std::to_string(n_) + " x " + std::to_string(cols));
  // Ref<const MatrixXd> may carry an outer stride; synthesis wants contiguous columns.
  if (coefficients.outerStride() == n_) {
    synthesise(coefficients.data());
  } else {
    Eigen::MatrixXd tmp = coefficients;
    synthesise(tmp.data());
  }
  work_->evaluate_rhs(g);
  if (out.outerStride() == n_) {
    analyse_into(out.data());
  } else {
    Eigen::MatrixXd tmp(n_, cols);
    analyse_into(tmp.data());
    out = tmp;
  }
}

void HarmonicBalanceProblem::nonlinear_jacobian(const Eigen::Ref<const Eigen::MatrixXd>& coefficients,
                                                Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index cols = 2 * harmonics_ + 1;
  if (coefficients.rows() != n_ || coefficients.cols() != cols)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::nonlinear_jacobian: coefficients must be " +
                                std::to_string(n_) + " x " + std::to_string(cols));
  if (out.rows() != coefficient_count() || out.cols() != coefficient_count())
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::nonlinear_jacobian: out must be " +
                                std::to_string(coefficient_count()) + " square");
  if (coefficients.outerStride() == n_) {
    synthesise(coefficients.data());
  } else {
    Eigen::MatrixXd tmp = coefficients;
    synthesise(tmp.data());
  }
  work_->evaluate_jacobian(*system_);
  work_->assemble(out);
}

Eigen::MatrixXd HarmonicBalanceProblem::derivative_matrix(double omega_rad_s) const {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(coefficient_count(), coefficient_count());
  for (int k = 1; k <= harmonics_; ++k) {
    const double kw = k * omega_rad_s;
    const Eigen::Index a = cosine_column(k) * n_;
    const Eigen::Index b = sine_column(k) * n_;
    for (Eigen::Index i = 0; i < n_; ++i) {
      d(a + i, b + i) = kw;
      d(b + i, a + i) = -kw;
    }
  }
  return d;
}

void HarmonicBalanceProblem::fill_residual(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r) {
  // work_->f_time holds f(y(t_j)) already.
  analyse_into(r.data());  // F_NL into the first n(2H+1) entries
  const double w = z(omega_index());
  // r_hb = D(w) V - F_NL: negate F_NL and add the derivative term pair by pair.
  r.head(coefficient_count()) *= -1.0;
  for (int k = 1; k <= harmonics_; ++k) {
    const double kw = k * w;
    const Eigen::Index a = cosine_column(k) * n_;
    const Eigen::Index b = sine_column(k) * n_;
    r.segment(a, n_) += kw * z.segment(b, n_);
    r.segment(b, n_) -= kw * z.segment(a, n_);
  }
  r(omega_index()) = z(phase_index());
}

void HarmonicBalanceProblem::fill_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::MatrixXd> jac) {
  const Eigen::Index m = coefficient_count();
  auto top = jac.topLeftCorner(m, m);
  work_->assemble(top);
  top *= -1.0;
  const double w = z(omega_index());
  for (int k = 1; k <= harmonics_; ++k) {
    const double kw = k * w;
    const Eigen::Index a = cosine_column(k) * n_;
    const Eigen::Index b = sine_column(k) * n_;
    for (Eigen::Index i = 0; i < n_; ++i) {
      jac(a + i, b + i) += kw;
      jac(b + i, a + i) -= kw;
    }
  }
  jac.col(m).head(m) = frequency_column(z);
  jac.row(m).setZero();
  jac(m, phase_index()) = 1.0;
}

void HarmonicBalanceProblem::residual(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> r) {
  check_z(z, "residual");
  if (r.size() != unknown_count())
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::residual: r has size " + std::to_string(r.size()) +
                                ", expected " + std::to_string(unknown_count()));
  synthesise(z.data());
  work_->evaluate_rhs(*system_);
  fill_residual(z, r);
}

void HarmonicBalanceProblem::jacobian(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::MatrixXd> jac) {
  check_z(z, "jacobian");
  if (jac.rows() != unknown_count() || jac.cols() != unknown_count())
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::jacobian: jac must be " +
                                std::to_string(unknown_count()) + " square");
  synthesise(z.data());
  work_->evaluate_jacobian(*system_);
  fill_jacobian(z, jac);
}

void HarmonicBalanceProblem::residual_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z,
                                                   Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> jac) {
  check_z(z, "residual_and_jacobian");
  if (r.size() != unknown_count() || jac.rows() != unknown_count() || jac.cols() != unknown_count())
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::residual_and_jacobian: r and jac must have size " +
                                std::to_string(unknown_count()));
  synthesise(z.data());
  work_->evaluate_rhs(*system_);
  work_->evaluate_jacobian(*system_);
  fill_residual(z, r);
  fill_jacobian(z, jac);
}

Eigen::VectorXd HarmonicBalanceProblem::frequency_column(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(coefficient_count());
  for (int k = 1; k <= harmonics_; ++k) {
    const Eigen::Index a = cosine_column(k) * n_, b = sine_column(k) * n_;
    c.segment(a, n_) = k * z.segment(b, n_);
    c.segment(b, n_) = -k * z.segment(a, n_);
  }
  return c;
}

void HarmonicBalanceProblem::prepare_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z) {
  check_z(z, "prepare_jacobian");
  synthesise(z.data());
  work_->evaluate_jacobian(*system_);
}

Eigen::MatrixXd HarmonicBalanceProblem::jacobian_block(const std::vector<Eigen::Index>& rows,
                                                       const std::vector<Eigen::Index>& cols,
                                                       const Eigen::MatrixXd& constant) const {
  const auto q_count = static_cast<std::size_t>(2 * harmonics_ + 1);
  std::vector<Eigen::MatrixXd> c(q_count), s(q_count);
  for (std::size_t q = 0; q < q_count; ++q) {
    c[q] = work_->cos_coeff[q](rows, cols);
    s[q] = work_->sin_coeff[q](rows, cols);
  }
  if (constant.size() != 0) c[0] -= constant(rows, cols);
  const auto width = static_cast<Eigen::Index>(q_count);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()) * width, static_cast<Eigen::Index>(cols.size()) * width);
  detail::assemble_blocks(c, s, harmonics_, out);
  return out;
}

const Eigen::MatrixXd& HarmonicBalanceProblem::mean_jacobian() const { return work_->cos_coeff[0]; }

Eigen::MatrixXd HarmonicBalanceProblem::slope_matrix(const Eigen::Ref<const Eigen::VectorXd>& z, const PointForces& pf,
                                                     Eigen::VectorXd& mean) {
  check_z(z, "slope_matrix");
  const Eigen::Index r = pf.inputs.rows();
  if (pf.inputs.cols() != n_ || pf.outputs.rows() != n_ || pf.outputs.cols() != r || !pf.slopes)
    throw std::invalid_argument("whirl::HarmonicBalanceProblem::slope_matrix: G is " + std::to_string(pf.inputs.rows()) +
                                " x " + std::to_string(pf.inputs.cols()) + ", P " + std::to_string(pf.outputs.rows()) +
                                " x " + std::to_string(pf.outputs.cols()) + "; expected r x " + std::to_string(n_) +
                                " and " + std::to_string(n_) + " x r, with slopes");
  if (r == 0) {
    mean.resize(0);
    return {};
  }
  synthesise(z.data());
  const Eigen::MatrixXd s = pf.inputs * Eigen::Map<const Eigen::MatrixXd>(work_->y_time, n_, samples_);
  const auto rs = static_cast<std::size_t>(r), ns = static_cast<std::size_t>(samples_);
  std::unique_ptr<double, decltype(&fftw_free)> time(detail::fftw_array<double>(rs * ns), &fftw_free);
  std::unique_ptr<fftw_complex, decltype(&fftw_free)> freq(
      detail::fftw_array<fftw_complex>(rs * static_cast<std::size_t>(samples_ / 2 + 1)), &fftw_free);
  Eigen::Map<Eigen::MatrixXd> d(time.get(), r, samples_);
  for (int j = 0; j < samples_; ++j) pf.slopes(s.col(j), d.col(j));
  const auto q_count = static_cast<std::size_t>(2 * harmonics_ + 1);
  std::vector<Eigen::MatrixXd> c(q_count, Eigen::MatrixXd(r, 1)), sn(q_count, Eigen::MatrixXd(r, 1));
  detail::transform_products(detail::cached_plan(detail::PlanKind::r2c, static_cast<int>(r), samples_), time.get(),
                             freq.get(), r, samples_, harmonics_, c, sn);
  mean = c[0];
  for (std::size_t q = 0; q < q_count; ++q) {
    c[q] = Eigen::MatrixXd(c[q].col(0).asDiagonal());
    sn[q] = Eigen::MatrixXd(sn[q].col(0).asDiagonal());
  }
  const auto width = static_cast<Eigen::Index>(q_count);
  Eigen::MatrixXd out(r * width, r * width);
  detail::assemble_blocks(c, sn, harmonics_, out);
  return out;
}

std::vector<Eigen::Index> HarmonicBalanceProblem::active_rows(const std::vector<Eigen::Index>& cols,
                                                              const Eigen::MatrixXd& constant) const {
  std::vector<Eigen::Index> out;
  const Eigen::Index nsq = n_ * n_;
  for (Eigen::Index i = 0; i < n_; ++i) {
    bool active = false;
    for (int j = 0; j < samples_ && !active; ++j) {
      const Eigen::Map<const Eigen::MatrixXd> jac(work_->j_time + static_cast<std::ptrdiff_t>(j) * nsq, n_, n_);
      for (const Eigen::Index col : cols)
        if (jac(i, col) != (constant.size() ? constant(i, col) : 0.0)) {
          active = true;
          break;
        }
    }
    if (active) out.push_back(i);
  }
  return out;
}

double HarmonicBalanceProblem::oscillation_amplitude(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  check_z(z, "oscillation_amplitude");
  return z.segment(n_, coefficient_count() - n_).norm();
}

// ---------------------------------------------------------------------------
// Options, result
// ---------------------------------------------------------------------------

void HarmonicBalanceOptions::validate() const {
  auto fail = [](const std::string& field, const std::string& value, const char* expected) {
    throw std::invalid_argument("whirl::HarmonicBalanceOptions: " + field + " = " + value + ", expected " + expected);
  };
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (harmonics < 1) fail("harmonics", std::to_string(harmonics), ">= 1");
  if (time_samples != 0 && time_samples < 2 * harmonics + 1)
    fail("time_samples", std::to_string(time_samples), "0 (automatic) or >= 2*harmonics+1");
  if (phase_coordinate < 0) fail("phase_coordinate", std::to_string(phase_coordinate), ">= 0");
  if (!(residual_tolerance > 0.0) || !std::isfinite(residual_tolerance))
    fail("residual_tolerance", num(residual_tolerance), "a finite value > 0");
  if (!(step_tolerance > 0.0) || !std::isfinite(step_tolerance))
    fail("step_tolerance", num(step_tolerance), "a finite value > 0");
  if (max_iterations < 1) fail("max_iterations", std::to_string(max_iterations), ">= 1");
  if (!(min_amplitude >= 0.0) || !std::isfinite(min_amplitude))
    fail("min_amplitude", num(min_amplitude), "a finite value >= 0");
  if (!(min_relative_amplitude >= 0.0) || !(min_relative_amplitude < 1.0))
    fail("min_relative_amplitude", num(min_relative_amplitude), "in [0, 1)");
  if (!(max_step_ratio > 0.0) || !std::isfinite(max_step_ratio))
    fail("max_step_ratio", num(max_step_ratio), "a finite value > 0");
  if (max_backtracks < 0) fail("max_backtracks", std::to_string(max_backtracks), ">= 0");
  if (!(singular_rcond >= 0.0) || !(singular_rcond < 1.0))
    fail("singular_rcond", num(singular_rcond), "in [0, 1)");
}

double HarmonicBalanceResult::period_s() const { return 2.0 * std::numbers::pi / omega_rad_s; }

double HarmonicBalanceResult::frequency_hz() const { return omega_rad_s / (2.0 * std::numbers::pi); }

Eigen::MatrixXd HarmonicBalanceResult::sample(int samples) const {
  if (coefficients.size() == 0) throw std::invalid_argument("whirl::HarmonicBalanceResult::sample: no coefficients");
  return fourier_to_samples(coefficients, samples);
}

Eigen::VectorXd HarmonicBalanceResult::half_peak_to_peak(int samples) const {
  const Eigen::MatrixXd y = sample(samples);
  return 0.5 * (y.rowwise().maxCoeff() - y.rowwise().minCoeff());
}

Eigen::VectorXd HarmonicBalanceResult::mean() const {
  if (coefficients.size() == 0) throw std::invalid_argument("whirl::HarmonicBalanceResult::mean: no coefficients");
  return coefficients.col(0);
}

Eigen::MatrixXd HarmonicBalanceResult::harmonic_amplitudes() const {
  const Eigen::Index h = (coefficients.cols() - 1) / 2;
  Eigen::MatrixXd amp(coefficients.rows(), h);
  for (Eigen::Index k = 1; k <= h; ++k)
    amp.col(k - 1) = (coefficients.col(2 * k - 1).array().square() + coefficients.col(2 * k).array().square()).sqrt();
  return amp;
}

std::string HarmonicBalanceResult::report() const {
  std::ostringstream s;
  s.precision(6);
  s << "harmonic balance: " << to_string(status) << " (" << message << ")\n";
  s << "  H = " << harmonics << ", N = " << time_samples << ", iterations = " << iterations << "\n";
  if (omega_rad_s > 0.0)
    s << "  omega = " << omega_rad_s << " rad/s (" << frequency_hz() << " Hz, period " << period_s() << " s)\n";
  s << std::scientific << std::setprecision(3);
  s << "  delta1 = ||R|| = " << residual_norm << " (relative " << relative_residual << "), delta2 = ||dV|| = "
    << step_norm;
  if (aliasing_residual >= 0.0) s << ", residual with 2N samples " << aliasing_residual;
  s << "\n";
  return s.str();
}

// ---------------------------------------------------------------------------
// Newton solver
// ---------------------------------------------------------------------------

namespace {

/// ||D(w) V|| = w sqrt(sum_k k^2 (|a_k|^2 + |b_k|^2)): the size of the balance.
double derivative_norm(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Index n, int h) {
  double s = 0.0;
  for (int k = 1; k <= h; ++k) s += double(k) * k * z.segment(2 * k * n - n, 2 * n).squaredNorm();
  return std::abs(z(n * (2 * h + 1))) * std::sqrt(s);
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

/// The start's shapes and values against the system's dimension n (std::invalid_argument).
void check_start(Eigen::Index n, const Eigen::MatrixXd& initial_coefficients, double initial_omega_rad_s,
                 const HarmonicBalanceOptions& options) {
  if (initial_coefficients.rows() != n)
    throw std::invalid_argument("whirl::solve_harmonic_balance: initial_coefficients have " +
                                std::to_string(initial_coefficients.rows()) + " rows, the system has dimension " +
                                std::to_string(n));
  if (initial_coefficients.cols() < 1 || initial_coefficients.cols() % 2 == 0)
    throw std::invalid_argument("whirl::solve_harmonic_balance: initial_coefficients have " +
                                std::to_string(initial_coefficients.cols()) + " columns, expected an odd number 2H+1");
  if (!initial_coefficients.allFinite())
    throw std::invalid_argument("whirl::solve_harmonic_balance: initial_coefficients are not finite");
  if (!(initial_omega_rad_s > 0.0) || !std::isfinite(initial_omega_rad_s))
    throw std::invalid_argument("whirl::solve_harmonic_balance: initial_omega_rad_s = " + sci(initial_omega_rad_s) +
                                ", expected a finite value > 0");
  if (options.phase_coordinate >= n)
    throw std::invalid_argument("whirl::solve_harmonic_balance: options.phase_coordinate = " +
                                std::to_string(options.phase_coordinate) + ", expected < dimension " +
                                std::to_string(n));
}

/// Equilibrate the Newton matrix's rows and columns, then factorise it; returns the LU's
/// rcond. A mechanical state mixes displacements (~1e-4 m), velocities and stiffness/inertia
/// ratios (~1e9), and the raw matrix looks singular (rcond ~1e-15) while the scaled one is
/// benign. The Newton step is the same in exact arithmetic.
double factorise_equilibrated(Eigen::MatrixXd& jac, Eigen::PartialPivLU<Eigen::MatrixXd>& lu, Eigen::VectorXd& row_scale,
                              Eigen::VectorXd& col_scale) {
  const Eigen::Index size = jac.rows();
  col_scale = jac.cwiseAbs().colwise().maxCoeff().transpose();
  for (Eigen::Index k = 0; k < size; ++k) col_scale[k] = col_scale[k] > 0.0 ? 1.0 / col_scale[k] : 1.0;
  jac = jac * col_scale.asDiagonal();
  row_scale = jac.cwiseAbs().rowwise().maxCoeff();
  for (Eigen::Index k = 0; k < size; ++k) row_scale[k] = row_scale[k] > 0.0 ? 1.0 / row_scale[k] : 1.0;
  jac = row_scale.asDiagonal() * jac;
  lu.compute(jac);
  return lu.rcond();
}

/// The step limit (pitfall 2): the largest fraction of dz, at most 1, that moves neither the
/// orbit (the oscillating coefficients) nor the frequency z(m) by more than `ratio` of its size.
double step_limit(const Eigen::VectorXd& z, const Eigen::VectorXd& dz, Eigen::Index n, double amplitude, double ratio) {
  const Eigen::Index m = z.size() - 1;
  const double omega = z(m);
  const double dv_osc = dz.segment(n, m - n).norm();
  double fraction = 1.0;
  if (dv_osc > ratio * amplitude) fraction = ratio * amplitude / dv_osc;
  if (std::abs(dz(m)) > ratio * omega) fraction = std::min(fraction, ratio * omega / std::abs(dz(m)));
  return fraction;
}

/// Convergence (eq. 66): delta1 relative to ||D V|| (`dnorm`) and the phase row relative to the
/// amplitude, the full Newton step relative to ||V|| and omega.
bool converged(const Eigen::VectorXd& z, const Eigen::VectorXd& r, const Eigen::VectorXd& dz, double dnorm,
               double amplitude, const HarmonicBalanceOptions& options) {
  const Eigen::Index m = z.size() - 1;
  const bool residual_ok = r.head(m).norm() <= options.residual_tolerance * dnorm &&
                           std::abs(r(m)) <= options.residual_tolerance * amplitude;
  const bool step_ok = dz.head(m).norm() <= options.step_tolerance * z.head(m).norm() &&
                       std::abs(dz(m)) <= options.step_tolerance * z(m);
  return residual_ok && step_ok;
}

/// Backtracking on the merit from z + fraction dz, halving the fraction: the first trial
/// that decreases the merit (Armijo, 1e-4), or else the shortest finite trial (`accepted`
/// false; recorded with a negative step_fraction). The trial in z_trial and r_trial, its
/// fraction in `fraction`; false if no trial was finite with a positive frequency.
template <class Merit>
bool backtrack(HarmonicBalanceProblem& problem, int max_backtracks, const Merit& merit, double merit0,
               const Eigen::VectorXd& z, const Eigen::VectorXd& dz, double& fraction, Eigen::VectorXd& z_trial,
               Eigen::VectorXd& r_trial, bool& accepted) {
  const Eigen::Index m = problem.coefficient_count();
  double fallback = -1.0;
  for (int b = 0; b <= max_backtracks; ++b, fraction *= 0.5) {
    z_trial = z + fraction * dz;
    if (!(z_trial(m) > 0.0)) continue;
    problem.residual(z_trial, r_trial);
    if (!r_trial.allFinite() || !(problem.oscillation_amplitude(z_trial) > 0.0)) continue;
    fallback = fraction;
    if (merit(z_trial, r_trial) <= (1.0 - 1e-4 * fraction) * merit0) {
      accepted = true;
      return true;
    }
  }
  if (fallback < 0.0) return false;
  fraction = fallback;
  z_trial = z + fraction * dz;
  problem.residual(z_trial, r_trial);
  return true;
}

/// The relative residual of the converged z with twice the time samples: above 1e-6 the
/// result's message warns of aliasing.
void check_aliasing(const FirstOrderSystem& system, const HarmonicBalanceProblem& problem,
                    const HarmonicBalanceOptions& options, const Eigen::VectorXd& z, double dnorm,
                    HarmonicBalanceResult& result) {
  const Eigen::Index m = problem.coefficient_count();
  HarmonicBalanceProblem doubled(system, options.harmonics, 2 * problem.time_samples(), options.phase_coordinate);
  Eigen::VectorXd r2(problem.unknown_count());
  doubled.residual(z, r2);
  result.aliasing_residual = dnorm > 0.0 ? r2.head(m).norm() / dnorm : r2.head(m).norm();
  if (result.aliasing_residual > 1e-6)
    result.message += "; warning: relative residual " + sci(result.aliasing_residual) + " with 2N = " +
                      std::to_string(2 * problem.time_samples()) + " samples, increase time_samples (aliasing)";
}

}  // namespace

HarmonicBalanceResult solve_harmonic_balance(const FirstOrderSystem& system, const Eigen::MatrixXd& initial_coefficients,
                                             double initial_omega_rad_s, const HarmonicBalanceOptions& options) {
  options.validate();
  const Eigen::Index n = system.dimension();
  check_start(n, initial_coefficients, initial_omega_rad_s, options);

  const int h = options.harmonics;
  HarmonicBalanceProblem problem(system, h, options.time_samples, options.phase_coordinate);
  const Eigen::Index m = problem.coefficient_count();
  const Eigen::Index size = problem.unknown_count();

  Eigen::MatrixXd start = Eigen::MatrixXd::Zero(n, 2 * h + 1);
  const Eigen::Index copy_cols = std::min<Eigen::Index>(initial_coefficients.cols(), 2 * h + 1);
  start.leftCols(copy_cols) = initial_coefficients.leftCols(copy_cols);
  Eigen::VectorXd z = problem.pack(start, initial_omega_rad_s);

  HarmonicBalanceResult result;
  result.harmonics = h;
  result.time_samples = problem.time_samples();
  result.omega_rad_s = initial_omega_rad_s;
  result.coefficients = start;

  const double amplitude0 = problem.oscillation_amplitude(z);
  const double floor = std::max(options.min_amplitude, options.min_relative_amplitude * amplitude0);
  if (!(amplitude0 > options.min_amplitude)) {
    result.status = Status::NotFound;
    result.message = "the initial guess has no oscillation (amplitude " + sci(amplitude0) + " <= min_amplitude " +
                     sci(options.min_amplitude) + "): it would only find the equilibrium";
    return result;
  }

  // Pre-sized buffers of the iteration.
  Eigen::VectorXd r(size), r_trial(size), dz(size), z_trial(size), grad(size);
  Eigen::MatrixXd jac(size, size);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(size);
  Eigen::VectorXd row_scale(size), col_scale(size);
  bool factorise = true;  // false: reuse the last factorisation (chord step, options.reuse_jacobian)
  double rcond = 0.0;

  // Merit: ||R_hb|| / amplitude (scaled) or ||R_hb||, plus the phase row.
  auto merit = [&](const Eigen::VectorXd& zz, const Eigen::VectorXd& rr) {
    const double hb = rr.head(m).norm();
    const double scale = options.amplitude_scaled_residual ? problem.oscillation_amplitude(zz) : 1.0;
    return std::hypot(hb / scale, rr(m));
  };
  auto finish = [&](Status status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.coefficients = problem.unpack_coefficients(z);
    result.omega_rad_s = z(m);
    result.residual_norm = r.head(m).norm();
    const double dnorm = derivative_norm(z, n, h);
    result.relative_residual = dnorm > 0.0 ? result.residual_norm / dnorm : std::numeric_limits<double>::infinity();
    return result;
  };

  problem.residual_and_jacobian(z, r, jac);
  if (!r.allFinite()) return finish(Status::Diverged, "the residual at the initial guess is not finite");

  for (int it = 1; it <= options.max_iterations; ++it) {
    result.iterations = it;
    const double amplitude = problem.oscillation_amplitude(z);
    const double merit0 = merit(z, r);

    if (factorise) {
      if (options.amplitude_scaled_residual) {
        // Newton on F = [R_hb / A; R_phase]: multiplying its rows by A gives
        // (J_hb - (R_hb / A) grad(A)^T) dz = -R_hb, a rank-one change of the Jacobian.
        grad.setZero();
        grad.segment(n, m - n) = z.segment(n, m - n) / amplitude;
        jac.topRows(m).noalias() -= (r.head(m) / amplitude) * grad.transpose();
      }
      rcond = factorise_equilibrated(jac, lu, row_scale, col_scale);
      if (!(rcond >= options.singular_rcond) || !std::isfinite(rcond))
        return finish(Status::Singular, "the Newton matrix is singular (rcond " + sci(rcond) + ") at iteration " +
                                            std::to_string(it));
    }
    dz.noalias() = lu.solve(-(row_scale.asDiagonal() * r));
    dz.array() *= col_scale.array();
    if (!dz.allFinite())
      return finish(Status::Singular, "the Newton step is not finite at iteration " + std::to_string(it));

    double fraction = step_limit(z, dz, n, amplitude, options.max_step_ratio);
    bool accepted = false;
    if (!backtrack(problem, options.max_backtracks, merit, merit0, z, dz, fraction, z_trial, r_trial, accepted))
      return finish(Status::Diverged, "every trial step at iteration " + std::to_string(it) +
                                          " gave a non-finite residual or a non-positive frequency");
    z.swap(z_trial);
    r.swap(r_trial);

    const double new_amplitude = problem.oscillation_amplitude(z);
    HarmonicBalanceIteration rec;
    rec.iteration = it;
    rec.residual_norm = r.head(m).norm();
    rec.step_norm = fraction * dz.head(m).norm();
    rec.omega_rad_s = z(m);
    rec.amplitude = new_amplitude;
    rec.step_fraction = accepted ? fraction : -fraction;
    rec.rcond = rcond;
    result.history.push_back(rec);
    result.step_norm = rec.step_norm;

    if (!(new_amplitude > floor))
      return finish(Status::NotFound, "Newton fell onto the trivial solution (oscillation amplitude " +
                                          sci(new_amplitude) + " below " + sci(floor) + " at iteration " +
                                          std::to_string(it) + "): no limit cycle found from this guess");

    const double dnorm = derivative_norm(z, n, h);
    if (converged(z, r, dz, dnorm, new_amplitude, options)) {
      finish(Status::Converged, "delta1 and delta2 below tolerance after " + std::to_string(it) + " iterations");
      if (options.check_aliasing) check_aliasing(system, problem, options, z, dnorm, result);
      return result;
    }
    // Chord iterations: keep the factorisation while it still contracts the merit
    // tenfold per step (the caller's start is close); otherwise a fresh Jacobian.
    factorise = !(options.reuse_jacobian && merit(z, r) < 0.1 * merit0);
    if (factorise) problem.jacobian(z, jac);
  }
  return finish(Status::MaxIterations, "tolerances not met after " + std::to_string(options.max_iterations) +
                                           " iterations");
}

}  // namespace whirl
