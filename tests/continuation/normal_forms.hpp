#pragma once
// Planar normal forms with exactly known limit cycles and Floquet multipliers,
// written in real coordinates (x, y) = r (cos theta, sin theta):
//
//     r' = r g(r^2),  theta' = w + b r^2,     g(s) = p + a s + c s^2.
//
// A cycle r = r* (g(r*^2) = 0) is a circle of angular frequency w + b r*^2 and
// period T = 2 pi / (w + b r*^2). Its non-trivial multiplier follows from the
// radial variational equation dr' = d(r g(r^2))/dr dr = 2 r*^2 g'(r*^2) dr:
//
//     mu = exp(2 r*^2 g'(r*^2) T),   g'(s) = a + 2 c s.
//
// Supercritical Hopf (a = -1, c = 0): r*^2 = p, mu = exp(-2 p T).
// Subcritical with quintic saturation (a = +1, c = -1): r*^2 = (1 +- sqrt(1 + 4p))/2,
// a fold at p = -1/4, r*^2 = 1/2 (where 2 r^2 g' = 2 r^2 (1 - 2 r^2) = 0), and
// mu = exp(T (2 r*^2 - 4 r*^4)).

#include <Eigen/Core>
#include <cmath>

#include "whirl/continuation.hpp"

namespace whirl::test {

/// The second parameter (TwoParameterFamily) is a: a = 0 is a generalised Hopf
/// point, and for a > 0, c < 0 the fold of cycles lies at p = a^2 / (4c), r*^2 = -a / (2c).
class PlanarNormalForm final : public TwoParameterFamily {
 public:
  PlanarNormalForm(double p, double a, double c, double w, double b) : p_(p), a_(a), c_(c), w_(w), b_(b) {}
  [[nodiscard]] Eigen::Index dimension() const override { return 2; }
  void set_parameter(double p) override { p_ = p; }
  [[nodiscard]] double parameter() const override { return p_; }
  void set_second_parameter(double a) override { a_ = a; }
  [[nodiscard]] double second_parameter() const override { return a_; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> d) const override {
    const double s = y[0] * y[0] + y[1] * y[1];
    const double g = p_ + a_ * s + c_ * s * s, om = w_ + b_ * s;
    d[0] = g * y[0] - om * y[1];
    d[1] = g * y[1] + om * y[0];
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    const double s = y[0] * y[0] + y[1] * y[1];
    const double g = p_ + a_ * s + c_ * s * s, om = w_ + b_ * s, gs = a_ + 2 * c_ * s;
    // ds/dx = 2x, ds/dy = 2y.
    j(0, 0) = g + y[0] * gs * 2 * y[0] - y[1] * b_ * 2 * y[0];
    j(0, 1) = y[0] * gs * 2 * y[1] - om - y[1] * b_ * 2 * y[1];
    j(1, 0) = y[1] * gs * 2 * y[0] + om + y[0] * b_ * 2 * y[0];
    j(1, 1) = g + y[1] * gs * 2 * y[1] + y[0] * b_ * 2 * y[1];
  }
  /// Angular frequency of the cycle of radius^2 s.
  [[nodiscard]] double omega(double s) const { return w_ + b_ * s; }
  /// The exact non-trivial multiplier of the cycle of radius^2 s.
  [[nodiscard]] double multiplier(double s) const {
    const double T = 2 * M_PI / omega(s);
    return std::exp(2 * s * (a_ + 2 * c_ * s) * T);
  }
  /// Fourier coefficients (2 x (2H+1)) of the exact cycle x = r cos(wt), y = r sin(wt).
  [[nodiscard]] Eigen::MatrixXd cycle(double s, int harmonics) const {
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2 * harmonics + 1);
    c(0, 1) = std::sqrt(s);
    c(1, 2) = std::sqrt(s);
    return c;
  }

 private:
  double p_, a_, c_, w_, b_;
};

}  // namespace whirl::test
