// The stability map and its traced Hopf boundary (paper Figs 6-10) against independent
// values: on the two-DOF model the closed form of model.md,
//   mu0(kc) = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2,  omega0 = sqrt((k1 + k2)/2),
// for every grid point's stability and every boundary point and frequency (which catches
// x and y swapped, and rad/s labelled Hz); on the brake, the grid's frequencies against a
// separate eigen-analysis at sample points and the boundary against find_hopf at its P.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"
#include "whirl/map.hpp"
#include "whirl/model.hpp"

namespace {

constexpr double k1 = 1.0, k2 = 1.5, c = 0.05;  // the bundled two-DOF values
double mu0(double kc) { return (std::pow((k1 - k2) / 2.0, 2) + c * c * (k1 + k2) / 2.0) / (kc * kc); }
const double kOmega0Hz = std::sqrt((k1 + k2) / 2.0) / (2.0 * std::numbers::pi);

// The boundary is corrected by Newton on sigma_max = 0 with central differences of step
// 1e-6 in the scaled box: its points lie on the curve to ~1e-8 relative.
constexpr double kBoundaryTolerance = 1e-6;
// Frequencies from the same eigen-decomposition: round-off.
constexpr double kFrequencyTolerance = 1e-9;

whirl::Model load(const std::string& name) { return whirl::load_model(std::string(WHIRL_TEST_MODELS_DIR) + "/" + name); }

TEST(StabilityMap, TwoDofGridAndBoundaryAreTheClosedForm) {
  whirl::MapOptions o;
  o.x_parameter = "mu";
  o.y_parameter = "kc";
  o.x_from = 0.3, o.x_to = 1.5;
  o.y_from = 0.25, o.y_to = 0.45;
  o.x_steps = 13, o.y_steps = 9;
  o.threads = 2;
  const whirl::StabilityMap m = whirl::stability_map(load("two-dof-mode-coupling.toml"), o);
  ASSERT_EQ(m.status, whirl::Status::Converged) << m.message;
  EXPECT_EQ(m.failed_points, 0);
  for (std::size_t j = 0; j < m.y.size(); ++j)
    for (std::size_t i = 0; i < m.x.size(); ++i) {
      const double sigma = m.max_real_part(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
      if (std::abs(m.x[i] - mu0(m.y[j])) < 1e-9) continue;  // on the boundary itself
      EXPECT_EQ(sigma > 0.0, m.x[i] > mu0(m.y[j])) << "mu = " << m.x[i] << ", kc = " << m.y[j];
    }
  ASSERT_EQ(m.boundary.size(), 1u);
  ASSERT_GE(m.boundary.front().size(), 5u);
  for (const auto& p : m.boundary.front()) {
    EXPECT_NEAR(p.x, mu0(p.y), kBoundaryTolerance * mu0(p.y)) << "kc = " << p.y;
    EXPECT_NEAR(p.frequency_hz, kOmega0Hz, kBoundaryTolerance * kOmega0Hz) << "kc = " << p.y;
  }
}

TEST(StabilityMap, BrakeFrequenciesAreTheEigenAnalysisAndTheBoundaryIsTheHopfPoint) {
  const whirl::Model brake = load("brake-sinou2004.toml");
  whirl::MapOptions o;  // (mu, P)
  o.x_from = 0.3, o.x_to = 0.5;
  o.y_from = 8e5, o.y_to = 1.6e6;
  o.x_steps = 3, o.y_steps = 3;
  o.threads = 1;
  const whirl::StabilityMap m = whirl::stability_map(brake, o);
  ASSERT_EQ(m.status, whirl::Status::Converged) << m.message;
  for (std::size_t j = 0; j < m.y.size(); ++j)
    for (std::size_t i = 0; i < m.x.size(); ++i) {
      whirl::Model at = brake;
      at.set("mu", m.x[i]);
      at.set("P", m.y[j]);
      const whirl::StabilityResult s = whirl::analyse_stability(whirl::linearise(at));
      const whirl::Mode& least = s.modes.at(s.least_stable);
      const auto J = static_cast<Eigen::Index>(j), I = static_cast<Eigen::Index>(i);
      EXPECT_NEAR(m.max_real_part(J, I), least.real_part, 1e-9 * std::abs(least.eigenvalue));
      EXPECT_NEAR(m.frequency_hz(J, I), least.frequency_hz, kFrequencyTolerance * least.frequency_hz);
    }
  ASSERT_FALSE(m.boundary.empty());
  const auto& curve = m.boundary.front();
  for (std::size_t k : {std::size_t{0}, curve.size() / 2, curve.size() - 1}) {
    whirl::Model at = brake;
    at.set("P", curve[k].y);
    const whirl::HopfResult h = whirl::find_hopf(at, {});
    ASSERT_TRUE(h.ok()) << h.message;
    EXPECT_NEAR(curve[k].x, h.critical_value, kBoundaryTolerance * h.critical_value) << "P = " << curve[k].y;
    EXPECT_NEAR(curve[k].frequency_hz, h.frequency_hz, kBoundaryTolerance * h.frequency_hz) << "P = " << curve[k].y;
  }
}

TEST(StabilityMap, BudgetsAndNamesAreCheckedBeforeAnyWork) {
  const whirl::Model model = load("two-dof-mode-coupling.toml");
  whirl::MapOptions o;
  o.x_parameter = "mu";
  o.y_parameter = "kc";
  o.threads = 100000;  // aborted the process (std::thread creation failing with threads running)
  EXPECT_THROW((void)whirl::stability_map(model, o), std::invalid_argument);
  o.threads = 1;
  o.x_steps = o.y_steps = 100000;
  EXPECT_THROW((void)whirl::stability_map(model, o), std::invalid_argument);
  o.x_steps = o.y_steps = 3;
  o.threads = whirl::kMaxMapThreads;  // more threads than rows: only y_steps run
  EXPECT_EQ(whirl::stability_map(model, o).status, whirl::Status::Converged);
  whirl::Model brake = load("brake-sinou2004.toml");
  whirl::MapOptions derived;
  derived.y_parameter = "F_hyd";  // derived: every point would only fail
  EXPECT_THROW((void)whirl::stability_map(brake, derived), std::invalid_argument);
}

}  // namespace
