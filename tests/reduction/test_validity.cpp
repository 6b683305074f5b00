// The reduced chain's validity check (check_manifold_validity): a cycle whose invariance
// residual exceeds kManifoldValidityLimit is no answer (`--order 12` on the brake printed
// "converged" with amplitudes of metres); within the limit, or from another method, the
// result is untouched.

#include <gtest/gtest.h>

#include "whirl/limit_cycle.hpp"
#include "whirl/model.hpp"

namespace {

whirl::LimitCycleResult cycle(whirl::LimitCycleMethod method, double residual) {
  whirl::LimitCycleResult r;
  r.status = whirl::Status::Converged;
  r.message = "converged";
  r.method = method;
  r.diagnostics.invariance_residual = residual;
  return r;
}

TEST(ManifoldValidity, BeyondTheLimitTheReducedCycleIsNotConverged) {
  const auto bad = whirl::check_manifold_validity(cycle(whirl::LimitCycleMethod::Reduced, 2.3e4));
  EXPECT_EQ(bad.status, whirl::Status::Diverged);
  EXPECT_NE(bad.message.find("validity"), std::string::npos) << bad.message;
  // the README's paper-chain case (residual 0.6, flagged "out of its depth") stays an answer
  EXPECT_TRUE(whirl::check_manifold_validity(cycle(whirl::LimitCycleMethod::Reduced, 0.6)).ok());
  // harmonic balance of the full system has no manifold to leave
  EXPECT_TRUE(whirl::check_manifold_validity(cycle(whirl::LimitCycleMethod::HarmonicBalance, 2.3e4)).ok());
  auto failed = cycle(whirl::LimitCycleMethod::Reduced, 2.3e4);
  failed.status = whirl::Status::Singular;
  failed.message = "singular Pade system";
  EXPECT_EQ(whirl::check_manifold_validity(failed).message, "singular Pade system");  // the first failure is kept
}

TEST(ManifoldValidity, OrderCapIsCheckedBeforeTheManifoldIsBuilt) {
  whirl::CentreManifoldOptions o;
  o.order = whirl::kMaxManifoldOrder + 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.order = whirl::kMaxManifoldOrder;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace

// compute_limit_cycle applies the check itself: a library caller (not only the CLI, the
// study, the report and Python) gets no "converged" order-12 cycle with amplitudes of metres.
TEST(ManifoldValidity, ComputeLimitCycleJudgesItsOwnResult) {
  whirl::Model model = whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml");
  whirl::LimitCycleOptions o;
  o.method = whirl::LimitCycleMethod::Reduced;
  o.order = 12;
  const whirl::LimitCycleResult r = whirl::compute_limit_cycle(model, o);
  EXPECT_EQ(r.status, whirl::Status::Diverged) << r.message;
  EXPECT_GT(r.diagnostics.invariance_residual, whirl::kManifoldValidityLimit);
  o.order = 2;  // the paper's order stays an answer
  EXPECT_TRUE(whirl::compute_limit_cycle(model, o).ok());
}
