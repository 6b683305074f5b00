// simulate() where there is no cycle to measure: below the Hopf point the motion decays
// to the equilibrium, and the run says so (Status::NotFound, no frequency, no amplitudes)
// instead of measuring a "cycle" on round-off (6.2 kHz on the brake at mu = 0.3, exit 4).

#include <gtest/gtest.h>

#include <string>

#include "whirl/simulate.hpp"

namespace {

TEST(Simulate, DecayingMotionIsNoCycle) {
  whirl::Model model = whirl::load_model(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  model.set("mu", 0.5);  // mu0 = 0.729: every mode decays at c / 2 = 0.025 1/s
  whirl::SimulationOptions o;
  o.integration.t_end_s = 2000.0;  // 50 e-foldings: far below the 1e-6 of the start that counts as decayed
  const whirl::SimulationResult r = whirl::simulate(model, o);
  EXPECT_EQ(r.status, whirl::Status::NotFound) << r.message;
  EXPECT_NE(r.message.find("decays to the equilibrium"), std::string::npos) << r.message;
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(r.half_peak_to_peak.size(), 0);
  EXPECT_EQ(r.frequency_hz, 0.0);
  EXPECT_LT(r.linear_growth_rate_per_s, 0.0);
}

TEST(Simulate, AGrowingMotionStillEndsOnItsCycle) {
  whirl::SimulationOptions o;
  o.factor = 1.05;
  o.integration.t_end_s = 6000.0;
  const whirl::SimulationResult r =
      whirl::simulate(whirl::load_model(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml"), o);
  ASSERT_TRUE(r.settled) << r.message;
  EXPECT_EQ(r.status, whirl::Status::Converged);
  EXPECT_GT(r.half_peak_to_peak.maxCoeff(), 0.1);  // about 0.33 for x1 (docs/model.md)
}

}  // namespace
