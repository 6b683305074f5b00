#pragma once
/// \file hopf_curve.hpp
/// The Hopf point followed in a second parameter, with its first Lyapunov
/// coefficient, and the generalised Hopf (Bautin) points where that coefficient
/// changes sign (docs/method.md section 12). Past a generalised Hopf point the Hopf
/// bifurcation is subcritical: a stable large cycle coexists with the stable
/// equilibrium below p0, and the linear (complex-eigenvalue) analysis no longer
/// tells where the brake can squeal.

#include <limits>
#include <string>
#include <vector>

#include "whirl/centre_manifold.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Options of hopf_curve (inline defaults; validate() throws std::invalid_argument).
struct HopfCurveOptions {
  std::string parameter = "mu";  ///< p: the parameter of the Hopf point
  std::string along = "P";       ///< q: the parameter the Hopf point is followed in
  double from = 5e5, to = 3e6;   ///< the range of q
  int steps = 41;                ///< equally spaced values of q (>= 2, <= kMaxCurveSteps)
  /// The search for p0 at each q (its range and tolerance; parameter is set from `parameter`).
  HopfOptions hopf{};
  /// A generalised Hopf point is located when its bracket in q is below
  /// tolerance * max(|q|, |to - from|).
  double tolerance = 1e-10;
  void validate() const;
};

/// Largest HopfCurveOptions::steps (a budget: each step is a Hopf search and a centre manifold).
inline constexpr int kMaxCurveSteps = 100000;

/// One point of the Hopf curve.
struct HopfCurvePoint {
  double along = 0.0;           ///< q
  Status status = Status::NotFound;  ///< of the Hopf search at q (Converged: the numbers below are set)
  std::string message;
  double critical_value = 0.0;  ///< p0(q)
  double frequency_hz = 0.0;    ///< omega0 / (2 pi)
  std::optional<LyapunovCoefficient> lyapunov;  ///< l1 = Re(c1) / omega0 at (p0, q), order-2 centre manifold
  std::string criticality;      ///< "supercritical" (l1 < 0), "subcritical" (l1 > 0)
  /// The Hopf search's condition of the critical eigenvalue and its coalescence ratio
  /// (HopfResult; NaN where the search found no eigenvalue): above kCoalescenceWarning l1
  /// has a relative error of about the ratio, and above kCoalescenceSingular the point is
  /// Singular, its numbers empty.
  double eigenvalue_condition = std::numeric_limits<double>::quiet_NaN();
  double coalescence = std::numeric_limits<double>::quiet_NaN();
};

/// A generalised Hopf (Bautin) point: Re c1 = 0 on the Hopf curve.
struct GeneralizedHopf {
  double along = 0.0;           ///< q
  double critical_value = 0.0;  ///< p0 there
  double frequency_hz = 0.0;
  bool located = false;         ///< refined by Brent's method to the tolerance
  int evaluations = 0;          ///< Hopf searches of the refinement
  /// The side of q on which the Hopf point is subcritical: +1 above the point, -1 below.
  int subcritical_side = 0;
};

/// The curve and its generalised Hopf points.
struct HopfCurveResult {
  Status status = Status::InvalidInput;  ///< Converged if every point converged, else NotFound (some failed)
  std::string message;
  std::string parameter, along;
  std::vector<HopfCurvePoint> points;
  std::vector<GeneralizedHopf> generalized_hopf;
  double wall_s = 0.0;
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  [[nodiscard]] std::string report() const;
};

/// `whirl hopf-curve`: at each of `steps` values of q, the Hopf point in p
/// (find_hopf) and its first Lyapunov coefficient (compute_centre_manifold, order 2,
/// at p0(q)); between consecutive points where Re c1 changes sign, the generalised
/// Hopf point by Brent's method on q -> Re c1(p0(q), q). Throws std::invalid_argument
/// for unknown parameter names or invalid options.
[[nodiscard]] HopfCurveResult hopf_curve(const Model& model, const HopfCurveOptions& options);

}  // namespace whirl
