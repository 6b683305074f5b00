#include "whirl/centre_manifold.hpp"
#include "whirl/eigen.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace whirl {

namespace detail {

/// Dense storage of polynomials in (vc1, vc2[, p_hat]) of total degree <= `degree`,
/// monomials sorted by total degree so that "degree <= T" is a prefix.
struct MonomialLayout {
  int degree = 0;
  bool parameter = false;  ///< whether p_hat is a variable (else only l = 0 monomials exist)
  std::vector<std::array<int, 3>> exponents;
  std::vector<int> total;
  std::vector<Eigen::Index> start;  ///< start[d] = first index of total degree d; start[degree + 1] = size
  std::vector<int> table;           ///< (i, j, l) -> index, -1 when absent

  MonomialLayout() = default;
  MonomialLayout(int max_degree, bool with_parameter) : degree(max_degree), parameter(with_parameter) {
    const int n1 = degree + 1;
    table.assign(static_cast<std::size_t>(n1) * n1 * n1, -1);
    start.assign(static_cast<std::size_t>(degree) + 2, 0);
    for (int d = 0; d <= degree; ++d) {
      start[d] = static_cast<Eigen::Index>(exponents.size());
      for (int i = d; i >= 0; --i)
        for (int j = d - i; j >= 0; --j) {
          const int l = d - i - j;
          if (!parameter && l != 0) continue;
          table[slot(i, j, l)] = static_cast<int>(exponents.size());
          exponents.push_back({i, j, l});
          total.push_back(d);
        }
    }
    start[degree + 1] = static_cast<Eigen::Index>(exponents.size());
  }

  [[nodiscard]] std::size_t slot(int i, int j, int l) const {
    const std::size_t n1 = static_cast<std::size_t>(degree) + 1;
    return (static_cast<std::size_t>(i) * n1 + static_cast<std::size_t>(j)) * n1 + static_cast<std::size_t>(l);
  }
  [[nodiscard]] Eigen::Index size() const { return static_cast<Eigen::Index>(exponents.size()); }
  /// Index of vc1^i vc2^j p_hat^l, -1 when outside the layout.
  [[nodiscard]] int index(int i, int j, int l) const {
    if (i < 0 || j < 0 || l < 0 || i + j + l > degree) return -1;
    return table[slot(i, j, l)];
  }
  /// One past the last monomial of total degree <= T.
  [[nodiscard]] Eigen::Index end(int T) const {
    if (T < 0) return 0;
    return start[static_cast<std::size_t>(std::min(T, degree)) + 1];
  }
};

/// The rank-one terms in modal coordinates, column k of W and U for term k:
/// c_k p_hat^{l_k} (w_k . v)^{d_k} u_k with w_k = V^T a_k, u_k = V^-1 b_k.
struct ModalTerms {
  std::vector<int> degree;
  std::vector<int> parameter_power;
  std::vector<double> coefficient;
  Eigen::MatrixXcd W;  ///< n x K
  Eigen::MatrixXcd U;  ///< n x K
  [[nodiscard]] Eigen::Index size() const { return static_cast<Eigen::Index>(degree.size()); }
};

struct CentreManifoldData {
  Eigen::Index n = 0;
  Eigen::Index ns = 0;
  Eigen::VectorXcd lambda;                 ///< eigenvalues in the order of v
  Eigen::MatrixXcd V;
  std::vector<Eigen::MatrixXcd> B;         ///< B[l-1] = V^-1 A_l V
  ModalTerms terms;
  int max_degree = 0;
  int order = 2;
  bool unfold = false;
  MonomialLayout layout;                   ///< the layout of h (degree m)
  Eigen::MatrixXcd h;                      ///< layout.size() x ns: row = monomial, column = stable k
};

namespace {

/// How p_hat enters a composition: as a polynomial variable or as a number.
struct ParameterMode {
  bool symbolic = false;
  double value = 0.0;
  bool include = false;  ///< whether the parameter-dependent terms (A_l, terms with l_k > 0) are present
};

std::complex<double> ipow(std::complex<double> z, int e) {
  std::complex<double> r{1.0, 0.0};
  for (int k = 0; k < e; ++k) r *= z;
  return r;
}

double ipow(double x, int e) {
  double r = 1.0;
  for (int k = 0; k < e; ++k) r *= x;
  return r;
}

/// out = a * b truncated at total degree T; a and b may be shorter than the
/// layout (their missing tail is zero).
void multiply_truncated(const MonomialLayout& L, const Eigen::VectorXcd& a, const Eigen::VectorXcd& b, int T,
                        Eigen::VectorXcd& out) {
  out.setZero(L.size());
  T = std::min(T, L.degree);
  const Eigen::Index na = std::min(a.size(), L.end(T));
  for (Eigen::Index ia = 0; ia < na; ++ia) {
    const std::complex<double> ca = a[ia];
    if (ca == 0.0) continue;
    const auto& ea = L.exponents[ia];
    const Eigen::Index nb = std::min(b.size(), L.end(T - L.total[ia]));
    for (Eigen::Index ib = 0; ib < nb; ++ib) {
      const std::complex<double> cb = b[ib];
      if (cb == 0.0) continue;
      const auto& eb = L.exponents[ib];
      out[L.table[L.slot(ea[0] + eb[0], ea[1] + eb[1], ea[2] + eb[2])]] += ca * cb;
    }
  }
}

/// out += p_hat^shift * src (rows = monomials of L, possibly fewer than L.size()),
/// dropping whatever exceeds total degree T.
template <class Src, class Dst>
void shift_add(const MonomialLayout& L, const Src& src, int shift, int T, Dst& out) {
  for (Eigen::Index r = 0; r < src.rows(); ++r) {
    if (L.total[r] + shift > T) continue;
    const auto& e = L.exponents[r];
    out.row(L.index(e[0], e[1], e[2] + shift)) += src.row(r);
  }
}

/// d/d(vc_var) of a polynomial (var = 0 for vc1, 1 for vc2).
Eigen::VectorXcd derivative(const MonomialLayout& L, const Eigen::VectorXcd& c, int var) {
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(L.size());
  for (Eigen::Index r = 0; r < L.size(); ++r) {
    if (c[r] == 0.0) continue;
    auto e = L.exponents[r];
    const int power = e[static_cast<std::size_t>(var)];
    if (power == 0) continue;
    e[static_cast<std::size_t>(var)] -= 1;
    out[L.index(e[0], e[1], e[2])] += static_cast<double>(power) * c[r];
  }
  return out;
}

/// Terms are composed in blocks of this many (bounds the scratch matrix, keeps GEMMs efficient).
constexpr Eigen::Index kTermBlock = 256;

/// The first `components` rows of V^-1 N(V v, p_hat) as polynomials (rows =
/// monomials, columns = modal components), v given as polynomials in the same
/// layout whose entries vanish beyond total degree v_degree, truncated at total
/// degree T. The rank-one terms go through two GEMMs: (w_k . v) for all k at
/// once, and the accumulation of the powers against the u_k.
Eigen::MatrixXcd modal_nonlinear(const CentreManifoldData& d, const MonomialLayout& L, const Eigen::MatrixXcd& v,
                                 int v_degree, int T, const ParameterMode& p, Eigen::Index components) {
  const Eigen::Index M = L.size();
  const Eigen::Index v_rows = L.end(v_degree);
  Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(M, components);
  if (p.include) {
    double power = 1.0;
    for (std::size_t l = 1; l <= d.B.size(); ++l) {
      const int li = static_cast<int>(l);
      power *= p.value;
      if (p.symbolic) {
        if (1 + li > T) break;
        const Eigen::Index rows = std::min(v_rows, L.end(T - li));
        const Eigen::MatrixXcd t = v.topRows(rows) * d.B[l - 1].topRows(components).transpose();
        shift_add(L, t, li, T, out);
      } else if (power != 0.0) {
        out.topRows(v_rows).noalias() += power * (v.topRows(v_rows) * d.B[l - 1].topRows(components).transpose());
      }
    }
  }
  const Eigen::Index K = d.terms.size();
  Eigen::VectorXcd r, pw(M), tmp(M), shifted(M);
  for (Eigen::Index k0 = 0; k0 < K; k0 += kTermBlock) {
    const Eigen::Index kb = std::min(kTermBlock, K - k0);
    const Eigen::MatrixXcd R = v.topRows(v_rows) * d.terms.W.middleCols(k0, kb);
    Eigen::MatrixXcd P = Eigen::MatrixXcd::Zero(M, kb);
    for (Eigen::Index c = 0; c < kb; ++c) {
      const auto k = static_cast<std::size_t>(k0 + c);
      const int degree = d.terms.degree[k], power = d.terms.parameter_power[k];
      if (power > 0 && !p.include) continue;
      double scale = d.terms.coefficient[k];
      int Tt = T;
      if (p.symbolic) {
        Tt = T - power;
        if (degree > Tt) continue;
      } else {
        scale *= ipow(p.value, power);
      }
      if (scale == 0.0) continue;
      r = R.col(c);
      pw.setZero();
      pw.head(std::min(v_rows, L.end(Tt))) = r.head(std::min(v_rows, L.end(Tt)));
      for (int e = 2; e <= degree; ++e) {
        multiply_truncated(L, pw, r, Tt, tmp);
        pw.swap(tmp);
      }
      if (p.symbolic && power > 0) {
        shifted.setZero();
        shift_add(L, pw, power, T, shifted);
        pw.swap(shifted);
      }
      P.col(c) = scale * pw;
    }
    out.noalias() += P * d.terms.U.block(0, k0, components, kb).transpose();
  }
  const Eigen::Index keep = L.end(T);
  if (keep < M) out.bottomRows(M - keep).setZero();
  return out;
}

/// V^-1 N(V v, p_hat) at a numeric point, untruncated.
Eigen::VectorXcd modal_full(const CentreManifoldData& d, const Eigen::VectorXcd& v, double p_hat) {
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(d.n);
  double power = 1.0;
  for (const auto& B : d.B) {
    power *= p_hat;
    if (power != 0.0) out.noalias() += power * (B * v);
  }
  const Eigen::Index K = d.terms.size();
  if (K == 0) return out;
  const Eigen::VectorXcd z = d.terms.W.transpose() * v;
  Eigen::VectorXcd s(K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    s[k] = d.terms.coefficient[uk] * ipow(p_hat, d.terms.parameter_power[uk]) * ipow(z[k], d.terms.degree[uk]);
  }
  out.noalias() += d.terms.U * s;
  return out;
}

/// z^0, z^1, ..., z^m.
template <typename T>
std::vector<T> powers(T z, int m) {
  std::vector<T> out(static_cast<std::size_t>(m) + 1, T(1.0));
  for (std::size_t k = 1; k < out.size(); ++k) out[k] = out[k - 1] * z;
  return out;
}

/// h and its vc-derivatives at a numeric point.
void evaluate_h(const CentreManifoldData& d, std::complex<double> vc1, std::complex<double> vc2, double p_hat,
                Eigen::VectorXcd& h, Eigen::VectorXcd* dh1, Eigen::VectorXcd* dh2) {
  const MonomialLayout& L = d.layout;
  const int m = L.degree;
  const auto P1 = powers(vc1, m), P2 = powers(vc2, m);
  const auto Pp = powers(std::complex<double>(p_hat), m);
  h.setZero(d.ns);
  if (dh1) dh1->setZero(d.ns);
  if (dh2) dh2->setZero(d.ns);
  for (Eigen::Index r = 0; r < L.size(); ++r) {
    const auto [i, j, l] = L.exponents[r];
    const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j), ul = static_cast<std::size_t>(l);
    h += (P1[ui] * P2[uj] * Pp[ul]) * d.h.row(r).transpose();
    if (dh1 && i > 0) *dh1 += (static_cast<double>(i) * P1[ui - 1] * P2[uj] * Pp[ul]) * d.h.row(r).transpose();
    if (dh2 && j > 0) *dh2 += (static_cast<double>(j) * P1[ui] * P2[uj - 1] * Pp[ul]) * d.h.row(r).transpose();
  }
}

/// Rotate x so that its largest-modulus component is real and positive (docs/method.md
/// section 13, pitfall 1), after normalising to unit 2-norm.
Eigen::VectorXcd normalise(Eigen::VectorXcd x) {
  x /= x.norm();
  Eigen::Index imax = 0;
  x.cwiseAbs().maxCoeff(&imax);
  const std::complex<double> phase = std::conj(x[imax]) / std::abs(x[imax]);
  x *= phase;
  x[imax] = std::abs(x[imax]);
  return x;
}

/// The reduced series f = Jc vc + V^-1 N(...) rows c, h collapsed at p_hat.
std::array<BivariateSeries, 2> reduced(const CentreManifoldData& d, int series_degree, double p_hat,
                                       bool parameter_terms, std::complex<double> lambda1,
                                       std::complex<double> lambda2) {
  const MonomialLayout Ls(series_degree, false);
  const MonomialLayout& L = d.layout;
  Eigen::MatrixXcd v = Eigen::MatrixXcd::Zero(Ls.size(), d.n);
  v(Ls.index(1, 0, 0), 0) = 1.0;
  v(Ls.index(0, 1, 0), 1) = 1.0;
  for (Eigen::Index r = 0; r < L.size(); ++r) {
    const auto [i, j, l] = L.exponents[r];
    const double factor = ipow(p_hat, l);  // p_hat^0 = 1 even at p_hat = 0
    if (factor == 0.0) continue;
    if (i + j > series_degree || d.ns == 0) continue;  // a planar system has no h (and no row to take)
    v.row(Ls.index(i, j, 0)).tail(d.ns) += factor * d.h.row(r);
  }
  const Eigen::MatrixXcd N =
      modal_nonlinear(d, Ls, v, std::min(L.degree, series_degree), series_degree,
                      ParameterMode{false, p_hat, parameter_terms}, 2);
  std::array<BivariateSeries, 2> f{BivariateSeries::zero(series_degree), BivariateSeries::zero(series_degree)};
  for (Eigen::Index r = 0; r < Ls.size(); ++r) {
    const auto [i, j, l_unused] = Ls.exponents[r];
    (void)l_unused;
    f[0].coefficients(i, j) = N(r, 0);
    f[1].coefficients(i, j) = N(r, 1);
  }
  f[0].coefficients(1, 0) += lambda1;
  f[1].coefficients(0, 1) += lambda2;
  return f;
}

}  // namespace
}  // namespace detail

void CentreManifoldOptions::validate() const {
  if (order < 2)
    throw std::invalid_argument("CentreManifoldOptions::order = " + std::to_string(order) +
                                ": the manifold has no constant or linear terms, need order >= 2");
  if (order > kMaxManifoldOrder)
    throw std::invalid_argument("CentreManifoldOptions::order = " + std::to_string(order) + ": at most " +
                                std::to_string(kMaxManifoldOrder) + " (the series' terms grow without bound)");
  if (!std::isfinite(resonance_threshold) || resonance_threshold < 0.0)
    throw std::invalid_argument("CentreManifoldOptions::resonance_threshold = " + std::to_string(resonance_threshold) +
                                ": need a finite value >= 0");
  if (!std::isfinite(centre_tolerance) || centre_tolerance <= 0.0 || centre_tolerance >= 1.0)
    throw std::invalid_argument("CentreManifoldOptions::centre_tolerance = " + std::to_string(centre_tolerance) +
                                ": need 0 < centre_tolerance < 1");
}

// ---------------------------------------------------------------------------------------------
// LyapunovCoefficient

double LyapunovCoefficient::amplitude(double p_hat, double dsigma_dp) const {
  const double arg = -dsigma_dp * p_hat / c1.real();
  if (!(arg >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(arg);
}

double LyapunovCoefficient::frequency(double p_hat, double dsigma_dp, double domega_dp) const {
  return omega0 + (domega_dp - dsigma_dp * c1.imag() / c1.real()) * p_hat;
}

std::string LyapunovCoefficient::report() const {
  std::ostringstream os;
  os << "first Lyapunov coefficient: c1 = " << c1.real() << (c1.imag() < 0 ? " - " : " + ") << std::abs(c1.imag())
     << "i, l1 = Re(c1)/omega0 = " << l1 << " (" << (supercritical ? "supercritical" : "subcritical") << " Hopf)";
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// CentreManifold

void CentreManifold::require_converged(const char* where) const {
  if (status != Status::Converged || !data_)
    throw std::logic_error(std::string("CentreManifold::") + where + ": the reduction did not succeed (status " +
                           std::string(to_string(status)) + ": " + message + ")");
}

Eigen::VectorXcd CentreManifold::coefficient(int i, int j, int l) const {
  require_converged("coefficient");
  const int r = data_->layout.index(i, j, l);
  if (r < 0 || i + j + l < 2) return Eigen::VectorXcd::Zero(data_->ns);
  return data_->h.row(r).transpose();
}

Eigen::VectorXcd CentreManifold::manifold(std::complex<double> vc1, std::complex<double> vc2, double p_hat) const {
  require_converged("manifold");
  Eigen::VectorXcd h;
  detail::evaluate_h(*data_, vc1, vc2, p_hat, h, nullptr, nullptr);
  return h;
}

std::array<BivariateSeries, 2> CentreManifold::reduced_series_simplified(std::complex<double> lambda_at_p) const {
  require_converged("reduced_series_simplified");
  return detail::reduced(*data_, series_degree, 0.0, false, lambda_at_p, std::conj(lambda_at_p));
}

std::array<BivariateSeries, 2> CentreManifold::reduced_series_unfolded(double p_hat) const {
  require_converged("reduced_series_unfolded");
  if (!unfold)
    throw std::logic_error("CentreManifold::reduced_series_unfolded: the manifold was computed with unfold = false; "
                           "use reduced_series_simplified or recompute with unfold = true");
  return detail::reduced(*data_, series_degree, p_hat, true, eigenvalues[0], eigenvalues[1]);
}

std::array<BivariateSeries, 2> CentreManifold::reduced_series(double p_hat, std::complex<double> lambda_at_p) const {
  return unfold ? reduced_series_unfolded(p_hat) : reduced_series_simplified(lambda_at_p);
}

LyapunovCoefficient CentreManifold::lyapunov() const {
  require_converged("lyapunov");
  // Degree 3 is all c1 needs; truncating the composition there is exact for those terms.
  const auto f = detail::reduced(*data_, std::min(3, series_degree), 0.0, false, critical_eigenvalue,
                                 std::conj(critical_eigenvalue));
  LyapunovCoefficient out;
  out.omega0 = omega0;
  out.f20 = f[0].at(2, 0);
  out.f11 = f[0].at(1, 1);
  out.f02 = f[0].at(0, 2);
  out.f21 = f[0].at(2, 1);
  const std::complex<double> I{0.0, 1.0};
  out.c1 = out.f21 + (I / omega0) * (out.f20 * out.f11 - std::norm(out.f11) - (2.0 / 3.0) * std::norm(out.f02));
  out.l1 = out.c1.real() / omega0;
  out.supercritical = out.c1.real() < 0.0;
  return out;
}

InvarianceResidual CentreManifold::invariance_residual(std::complex<double> vc1, std::complex<double> vc2,
                                                       double p_hat) const {
  require_converged("invariance_residual");
  const auto& d = *data_;
  Eigen::VectorXcd h, dh1, dh2;
  detail::evaluate_h(d, vc1, vc2, p_hat, h, &dh1, &dh2);
  Eigen::VectorXcd v(d.n);
  v[0] = vc1;
  v[1] = vc2;
  v.tail(d.ns) = h;
  const Eigen::VectorXcd g = detail::modal_full(d, v, p_hat);
  const std::complex<double> vc1_dot = d.lambda[0] * vc1 + g[0];
  const std::complex<double> vc2_dot = d.lambda[1] * vc2 + g[1];
  const Eigen::VectorXcd js_h = d.lambda.tail(d.ns).cwiseProduct(h);
  const Eigen::VectorXcd r = dh1 * vc1_dot + dh2 * vc2_dot - js_h - g.tail(d.ns);
  InvarianceResidual out;
  out.absolute = r.norm();
  out.scale = js_h.norm() + g.tail(d.ns).norm();
  if (out.scale > 0.0)
    out.relative = out.absolute / out.scale;
  else
    out.relative = out.absolute == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return out;
}

MaxInvarianceResidual CentreManifold::max_invariance_residual(
    const std::vector<std::array<std::complex<double>, 2>>& points, double p_hat) const {
  require_converged("max_invariance_residual");
  MaxInvarianceResidual out;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto r = invariance_residual(points[k][0], points[k][1], p_hat);
    out.max_absolute = std::max(out.max_absolute, r.absolute);
    if (k == 0 || r.relative > out.max_relative) {
      out.max_relative = r.relative;
      out.worst_index = k;
    }
  }
  return out;
}

LiftedState CentreManifold::lift(std::complex<double> vc1, std::complex<double> vc2, double p_hat) const {
  const LiftedStates one = lift(std::vector<std::array<std::complex<double>, 2>>{{vc1, vc2}}, p_hat);
  return {one.states.col(0), one.imaginary_norm};
}

LiftedStates CentreManifold::lift(const std::vector<std::array<std::complex<double>, 2>>& points, double p_hat) const {
  require_converged("lift");
  const auto& d = *data_;
  // y = sum over monomials vc1^i vc2^j of Y_ij, with Y_10 = V e1, Y_01 = V e2 and
  // Y_ij = V_s sum_l p_hat^l a_ijl (V_s the stable columns of V).
  const int m = d.layout.degree;
  const detail::MonomialLayout plane(m, false);
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(d.ns, plane.size());
  for (Eigen::Index r = 0; r < d.layout.size(); ++r) {
    const auto [i, j, l] = d.layout.exponents[r];
    a.col(plane.index(i, j, 0)) += detail::ipow(p_hat, l) * d.h.row(r).transpose();
  }
  Eigen::MatrixXcd Y = d.V.rightCols(d.ns) * a;
  Y.col(plane.index(1, 0, 0)) += d.V.col(0);
  Y.col(plane.index(0, 1, 0)) += d.V.col(1);
  LiftedStates out;
  out.states.resize(d.n, static_cast<Eigen::Index>(points.size()));
  Eigen::VectorXcd monomials(plane.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto P1 = detail::powers(points[k][0], m), P2 = detail::powers(points[k][1], m);
    for (Eigen::Index r = 0; r < plane.size(); ++r)
      monomials[r] = P1[static_cast<std::size_t>(plane.exponents[r][0])] * P2[static_cast<std::size_t>(plane.exponents[r][1])];
    const Eigen::VectorXcd y = Y * monomials;
    out.states.col(static_cast<Eigen::Index>(k)) = y.real();
    out.imaginary_norm = std::max(out.imaginary_norm, y.imag().norm());
  }
  return out;
}

std::string CentreManifold::report() const {
  std::ostringstream os;
  os << "centre manifold: " << to_string(status) << " - " << message << "\n";
  if (status != Status::Converged) return os.str();
  os << "  n = " << dimension << ", omega0 = " << omega0 << " rad/s (" << omega0 / (2.0 * 3.14159265358979323846)
     << " Hz), Re(lambda1) = " << critical_eigenvalue.real() << ", stability margin = " << stability_margin << " 1/s\n"
     << "  order m = " << order << (unfold ? ", unfolded in p_hat" : ", simplified (h at p0)")
     << ", reduced series degree " << series_degree << "\n"
     << "  eigen residual = " << eigen_residual << ", rcond(V) = " << inverse_rcond << "\n"
     << "  near-resonance warnings: " << warnings.size();
  for (const auto& w : warnings)
    os << "\n    k = " << w.stable_index << " (lambda = " << w.stable_eigenvalue << "), (i, j, l) = (" << w.i << ", "
       << w.j << ", " << w.l << "): |denominator| = " << w.relative_distance << " omega0";
  os << "\n";
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// compute_centre_manifold

namespace {

void check_system(const PolynomialSystem& s) {
  const Eigen::Index n = s.linear.rows();
  if (n < 2 || s.linear.cols() != n)
    throw std::invalid_argument("compute_centre_manifold: A is " + std::to_string(s.linear.rows()) + " x " +
                                std::to_string(s.linear.cols()) + ", need a square matrix of size >= 2");
  for (std::size_t l = 0; l < s.linear_parameter.size(); ++l)
    if (s.linear_parameter[l].rows() != n || s.linear_parameter[l].cols() != n)
      throw std::invalid_argument("compute_centre_manifold: A_" + std::to_string(l + 1) + " is " +
                                  std::to_string(s.linear_parameter[l].rows()) + " x " +
                                  std::to_string(s.linear_parameter[l].cols()) + ", expected " + std::to_string(n) +
                                  " x " + std::to_string(n));
  for (std::size_t k = 0; k < s.terms.size(); ++k) {
    const auto& t = s.terms[k];
    if (t.degree < 1 || t.parameter_power < 0 || t.degree + t.parameter_power < 2)
      throw std::invalid_argument("compute_centre_manifold: term " + std::to_string(k) + " has degree " +
                                  std::to_string(t.degree) + " and parameter power " +
                                  std::to_string(t.parameter_power) +
                                  ", need degree >= 1, power >= 0 and degree + power >= 2");
    for (const auto* vec : {&t.a, &t.b})
      for (const auto& [i, value] : *vec) {
        if (i < 0 || i >= n)
          throw std::invalid_argument("compute_centre_manifold: term " + std::to_string(k) + " has index " +
                                      std::to_string(i) + " outside [0, " + std::to_string(n) + ")");
        (void)value;
      }
  }
}

bool all_finite(const PolynomialSystem& s) {
  if (!s.linear.allFinite()) return false;
  for (const auto& A : s.linear_parameter)
    if (!A.allFinite()) return false;
  for (const auto& t : s.terms) {
    if (!std::isfinite(t.coefficient)) return false;
    for (const auto* vec : {&t.a, &t.b})
      for (const auto& [i, value] : *vec)
        if (!std::isfinite(value)) return false;
  }
  return true;
}

/// A homological denominator this small (relative to omega0) is an exact
/// resonance: the polynomial manifold does not exist at that order.
constexpr double kExactResonance = 1e-12;
/// V^-1 is not trusted below this reciprocal condition number (A defective).
constexpr double kMinRcond = 1e-13;

}  // namespace

namespace {

/// One real eigenvalue, or one pair by its Im > 0 representative, with its unit vector.
struct ModalPair {
  std::complex<double> lambda;
  Eigen::VectorXcd vector;
  bool pair;
};

std::vector<ModalPair> modal_pairs(const EigenDecomposition& eig) {
  std::vector<ModalPair> modes;
  for (Eigen::Index k = 0; k < eig.values.size(); ++k) {
    if (eig.values[k].imag() == 0.0) {
      Eigen::VectorXcd x = eig.vectors.col(k).real().cast<std::complex<double>>();
      modes.push_back({eig.values[k], detail::normalise(x), false});
    } else if (eig.values[k].imag() > 0.0) {
      modes.push_back({eig.values[k], detail::normalise(eig.vectors.col(k)), true});
    }
  }
  return modes;
}

/// The index of the one pair on the imaginary axis (|Re| <= tol |lambda|); empty, with the
/// reason in `message`, unless it is unique and every other eigenvalue is stable.
std::optional<std::size_t> centre_pair(const std::vector<ModalPair>& modes, double tol, double radius,
                                       std::string& message) {
  int n_centre = 0;
  std::size_t centre = 0;
  std::ostringstream problems;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    const auto lam = modes[k].lambda;
    const bool on_axis = modes[k].pair ? std::abs(lam.real()) <= tol * std::abs(lam) : std::abs(lam) <= tol * radius;
    if (on_axis) {
      if (!modes[k].pair) {
        problems << "a zero eigenvalue (" << lam.real() << "); ";
      } else {
        ++n_centre;
        centre = k;
      }
    } else if (lam.real() > 0.0) {
      problems << "an unstable eigenvalue " << lam << "; ";
    }
  }
  if (n_centre == 1 && problems.str().empty()) return centre;
  std::ostringstream msg;
  msg << "A must have exactly one pair +-i omega0 on the imaginary axis (|Re| <= " << tol
      << " |lambda|) and every other eigenvalue in the left half-plane; found " << n_centre << " critical pair(s)";
  if (!problems.str().empty()) msg << " and " << problems.str().substr(0, problems.str().size() - 2);
  message = msg.str();
  return std::nullopt;
}

/// The modal basis V = [phi, conj(phi), the stable modes] and its eigenvalues into d and cm,
/// with the stability margin.
void modal_basis(const std::vector<ModalPair>& modes, std::size_t centre, detail::CentreManifoldData& d,
                 CentreManifold& cm) {
  d.lambda.resize(d.n);
  d.V.resize(d.n, d.n);
  Eigen::Index col = 0;
  auto put = [&](std::complex<double> lam, const Eigen::VectorXcd& x) {
    d.lambda[col] = lam;
    d.V.col(col) = x;
    ++col;
  };
  put(modes[centre].lambda, modes[centre].vector);
  put(std::conj(modes[centre].lambda), modes[centre].vector.conjugate());
  double margin = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < modes.size(); ++k) {
    if (k == centre) continue;
    margin = std::min(margin, -modes[k].lambda.real());
    if (modes[k].pair) {
      put(modes[k].lambda, modes[k].vector);
      put(std::conj(modes[k].lambda), modes[k].vector.conjugate());
    } else {
      put(std::complex<double>(modes[k].lambda.real(), 0.0), modes[k].vector);
    }
  }
  cm.stability_margin = d.ns > 0 ? margin : std::numeric_limits<double>::infinity();
  cm.eigenvalues = d.lambda;
  cm.modal_basis = d.V;
  cm.critical_eigenvalue = d.lambda[0];
  cm.omega0 = d.lambda[0].imag();
}

/// The parameter's linear terms and the polynomial terms in modal coordinates.
void modal_terms(const PolynomialSystem& system, const Eigen::MatrixXcd& Vinv, detail::CentreManifoldData& d) {
  for (const auto& A_l : system.linear_parameter) d.B.push_back(Vinv * A_l.cast<std::complex<double>>() * d.V);
  const auto K = static_cast<Eigen::Index>(system.terms.size());
  d.terms.W = Eigen::MatrixXcd::Zero(d.n, K);
  d.terms.U = Eigen::MatrixXcd::Zero(d.n, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& t = system.terms[static_cast<std::size_t>(k)];
    d.terms.degree.push_back(t.degree);
    d.terms.parameter_power.push_back(t.parameter_power);
    d.terms.coefficient.push_back(t.coefficient);
    for (const auto& [i, value] : t.a) d.terms.W.col(k) += value * d.V.row(i).transpose();
    for (const auto& [i, value] : t.b) d.terms.U.col(k) += value * Vinv.col(i);
    d.max_degree = std::max(d.max_degree, t.degree);
  }
}

/// The manifold h, order by order (eq. 47 collected by monomials), with its near-resonance
/// warnings; false, with cm Singular, at an exact resonance.
bool solve_homological(detail::CentreManifoldData& d, const CentreManifoldOptions& options, CentreManifold& cm) {
  const int m = options.order;
  const Eigen::Index n = d.n;
  d.layout = detail::MonomialLayout(m, options.unfold);
  const auto& L = d.layout;
  d.h = Eigen::MatrixXcd::Zero(L.size(), d.ns);
  const detail::ParameterMode pmode{options.unfold, 0.0, options.unfold};
  const std::complex<double> l1 = d.lambda[0], l2 = d.lambda[1];
  Eigen::VectorXcd tmp1, tmp2;
  for (int q = 2; q <= m && d.ns > 0; ++q) {
    Eigen::MatrixXcd v = Eigen::MatrixXcd::Zero(L.size(), n);
    v(L.index(1, 0, 0), 0) = 1.0;
    v(L.index(0, 1, 0), 1) = 1.0;
    v.rightCols(d.ns) = d.h;
    const Eigen::MatrixXcd N = detail::modal_nonlinear(d, L, v, q - 1, q, pmode, n);
    const Eigen::VectorXcd G1 = N.col(0), G2 = N.col(1);
    for (Eigen::Index k = 0; k < d.ns; ++k) {
      const Eigen::VectorXcd hk = d.h.col(k);
      detail::multiply_truncated(L, detail::derivative(L, hk, 0), G1, q, tmp1);
      detail::multiply_truncated(L, detail::derivative(L, hk, 1), G2, q, tmp2);
      const std::complex<double> lam_s = d.lambda[k + 2];
      for (Eigen::Index r = L.start[static_cast<std::size_t>(q)]; r < L.end(q); ++r) {
        const auto [i, j, l] = L.exponents[r];
        const std::complex<double> rhs = N(r, k + 2) - tmp1[r] - tmp2[r];
        const std::complex<double> den = static_cast<double>(i) * l1 + static_cast<double>(j) * l2 - lam_s;
        const double rel = std::abs(den) / cm.omega0;
        if (rel < options.resonance_threshold) cm.warnings.push_back({k, i, j, l, lam_s, den, rel});
        if (rel < kExactResonance) {
          if (rhs == 0.0) continue;
          cm.status = Status::Singular;
          std::ostringstream msg;
          msg << "exact resonance i lambda1 + j lambda2 = lambda_s for stable mode " << k << " (lambda = " << lam_s
              << ") at (i, j, l) = (" << i << ", " << j << ", " << l
              << "): the polynomial centre manifold does not exist at order " << q;
          cm.message = msg.str();
          return false;
        }
        d.h(r, k) = rhs / den;
      }
    }
  }
  return true;
}

}  // namespace

CentreManifold compute_centre_manifold(const PolynomialSystem& system, const CentreManifoldOptions& options) {
  options.validate();
  check_system(system);

  CentreManifold cm;
  cm.order = options.order;
  cm.unfold = options.unfold;
  const Eigen::Index n = system.linear.rows();
  cm.dimension = n;
  if (!all_finite(system)) {
    cm.status = Status::InvalidInput;
    cm.message = "the system has non-finite entries";
    return cm;
  }

  // 1. Modal coordinates, from the balanced eigensolver: a reduction's A spans stiffness
  // over mass ratios of 1e11, and unbalanced QR moved the 99,090-DOF brake's critical pair
  // (a coupled, nearly defective one) off the axis by more than the tolerance below.
  EigenDecomposition eig;
  try {
    eig = eigen_decompose(system.linear, true);
  } catch (const std::exception& e) {
    cm.status = Status::Singular;
    cm.message = std::string("the eigenvalue solver failed on A: ") + e.what();
    return cm;
  }
  const std::vector<ModalPair> modes = modal_pairs(eig);
  const std::optional<std::size_t> centre =
      centre_pair(modes, options.centre_tolerance, eig.values.cwiseAbs().maxCoeff(), cm.message);
  if (!centre) {
    cm.status = Status::InvalidInput;
    return cm;
  }

  auto data = std::make_shared<detail::CentreManifoldData>();
  auto& d = *data;
  d.n = n;
  d.ns = n - 2;
  d.order = options.order;
  d.unfold = options.unfold;
  modal_basis(modes, *centre, d, cm);

  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(d.V);
  cm.inverse_rcond = lu.rcond();
  if (!(cm.inverse_rcond >= kMinRcond)) {
    cm.status = Status::Singular;
    cm.message = "the eigenvector matrix V is singular to working precision (rcond " +
                 std::to_string(cm.inverse_rcond) + "): A is not diagonalisable";
    return cm;
  }
  const Eigen::MatrixXcd Vinv = lu.inverse();
  cm.modal_basis_inverse = Vinv;
  {
    const Eigen::MatrixXcd Ac = system.linear.cast<std::complex<double>>();
    const double scale = system.linear.norm() * d.V.norm();
    cm.eigen_residual = scale > 0.0 ? (Ac * d.V - d.V * d.lambda.asDiagonal()).norm() / scale : 0.0;
  }
  modal_terms(system, Vinv, d);
  cm.series_degree = std::max(1, d.max_degree) * options.order;

  // 2. The manifold, order by order.
  if (!solve_homological(d, options, cm)) return cm;

  cm.status = Status::Converged;
  std::ostringstream msg;
  msg << "order-" << options.order << (options.unfold ? " unfolded" : " simplified") << " centre manifold of a " << n
      << "-state system at omega0 = " << cm.omega0 << " rad/s";
  if (!cm.warnings.empty()) msg << ", " << cm.warnings.size() << " near-resonance warning(s)";
  cm.message = msg.str();
  cm.data_ = std::move(data);
  return cm;
}

}  // namespace whirl
