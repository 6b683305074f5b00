// integrate_sparse (IDA + KLU on the sparse form) against the dense CVODE BDF run of the
// same model from the same state: the trajectories over 0.05 s (8.5 periods at 170 Hz)
// and the settled limit cycle of simulate; a divergent and a NaN run fail with a status.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"
#include "whirl/simulate.hpp"
#include "whirl/sparse_integrate.hpp"

namespace {

whirl::Model brake_above_hopf() {
  whirl::Model model = whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
  const whirl::HopfResult h = whirl::find_hopf(model);
  EXPECT_TRUE(h.ok()) << h.message;
  model.set("mu", 1.1 * h.critical_value);
  return model;
}

// The equilibrium plus 1 % of max |q0| along the least stable mode (simulate's start).
Eigen::VectorXd perturbed_start(const whirl::OperatingPoint& op) {
  const whirl::StabilityResult stab = whirl::analyse_stability(op);
  const Eigen::VectorXd shape = stab.modes.at(stab.least_stable).state_vector.real();
  const Eigen::Index n = op.system.size();
  Eigen::VectorXd y0(2 * n);
  y0 << op.equilibrium.q, Eigen::VectorXd::Zero(n);
  return y0 + 1e-2 * op.equilibrium.q.cwiseAbs().maxCoeff() / shape.head(n).cwiseAbs().maxCoeff() * shape;
}

whirl::IntegrationOptions span(double t_end_s) {
  whirl::IntegrationOptions o;
  o.method = whirl::IntegrationMethod::Implicit;
  o.t_end_s = t_end_s;
  o.sample_dt_s = 2.5e-5;  // ~235 samples per period
  o.stop_when_settled = false;
  return o;
}

TEST(SparseIntegrate, FollowsTheDenseCvodeTrajectory) {
  const whirl::Model model = brake_above_hopf();
  const whirl::OperatingPoint op = whirl::linearise(model);
  const Eigen::VectorXd y0 = perturbed_start(op);
  const Eigen::Index n = op.system.size();
  const whirl::IntegrationResult dense = whirl::integrate(whirl::StateSpaceSystem(op.system), y0, span(0.05));
  whirl::SparseIntegrationOptions so;
  so.integration = span(0.05);
  so.dofs.resize(static_cast<std::size_t>(n));
  std::iota(so.dofs.begin(), so.dofs.end(), Eigen::Index{0});
  const whirl::IntegrationResult sparse = whirl::integrate_sparse(model.assemble_sparse(), y0, so);
  ASSERT_EQ(dense.status, whirl::Status::Converged) << dense.message;
  ASSERT_EQ(sparse.status, whirl::Status::Converged) << sparse.message;
  ASSERT_EQ(sparse.sample_times.size(), dense.sample_times.size());
  ASSERT_EQ(sparse.sample_states.cols(), n);
  // The oscillation about q0: its largest excursion sets the scale of the difference.
  const Eigen::MatrixXd motion = dense.sample_states.leftCols(n).rowwise() - op.equilibrium.q.transpose();
  const double amplitude = motion.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (const Eigen::Index k : {dense.sample_times.size() / 4, dense.sample_times.size() / 2, dense.sample_times.size() - 1})
    worst = std::max(worst, (sparse.sample_states.row(k) - dense.sample_states.row(k).head(n)).cwiseAbs().maxCoeff());
  std::cout << "max |q_ida - q_cvode| / amplitude = " << worst / amplitude << " (amplitude " << amplitude << " m, IDA "
            << sparse.steps << " steps " << sparse.wall_s << " s, CVODE " << dense.steps << " steps " << dense.wall_s
            << " s)\n";
  // Each run keeps its local error per step below rtol |q| + atol, and |q| ~ |q0| is 100
  // times the excursion (a 1 % perturbation): 1e-6 of the amplitude per step for
  // rtol = 1e-8. The global errors of the two BDF codes, independent, stay within a few
  // times that over the ~2500 steps of 0.05 s (7.5e-6 measured): bound 2e-5.
  EXPECT_LT(worst / amplitude, 2e-5);
  EXPECT_LT((sparse.final_state - dense.final_state).head(n).cwiseAbs().maxCoeff() / amplitude, 2e-5);
}

// simulate_sparse (sparse equilibrium and band modes, IDA + KLU) settles on the cycle of
// the dense simulate (CVODE): every DOF's half peak-to-peak amplitude within 0.5 %.
TEST(SparseIntegrate, SettlesOnTheCycleOfTheDenseSimulate) {
  const whirl::Model model = brake_above_hopf();
  whirl::SimulationOptions o;
  o.integration.method = whirl::IntegrationMethod::Implicit;
  const whirl::SimulationResult dense = whirl::simulate(model, o);
  o.record_dofs.resize(static_cast<std::size_t>(model.dof_count()));
  std::iota(o.record_dofs.begin(), o.record_dofs.end(), Eigen::Index{0});
  const whirl::SimulationResult sparse = whirl::simulate_sparse(model, o, whirl::BandOptions{});
  ASSERT_TRUE(dense.settled) << dense.message;
  ASSERT_TRUE(sparse.settled) << sparse.message;
  ASSERT_EQ(sparse.half_peak_to_peak.size(), dense.half_peak_to_peak.size());
  EXPECT_EQ(sparse.dof_names, dense.dof_names);
  const double relative =
      ((sparse.half_peak_to_peak - dense.half_peak_to_peak).array() / dense.half_peak_to_peak.array()).abs().maxCoeff();
  std::cout << "amplitudes: max relative difference " << relative << "; frequency " << sparse.frequency_hz << " vs "
            << dense.frequency_hz << " Hz; IDA " << sparse.integration.steps << " steps " << sparse.integration.wall_s
            << " s to t = " << sparse.integration.t_final_s << " s, CVODE " << dense.integration.steps << " steps "
            << dense.integration.wall_s << " s to t = " << dense.integration.t_final_s << " s\n";
  // Started from the same mode: the band found the unstable one.
  EXPECT_NEAR(sparse.linear_growth_rate_per_s, dense.linear_growth_rate_per_s, 1e-6);
  EXPECT_LT(relative, 5e-3);
  EXPECT_NEAR(sparse.frequency_hz, dense.frequency_hz, 1e-4 * dense.frequency_hz);
  EXPECT_EQ(sparse.contact_lost, dense.contact_lost);
  EXPECT_NEAR(sparse.min_contact_stress_pa, dense.min_contact_stress_pa, 5e-3 * dense.static_contact_stress_pa);
}

// One DOF, M q'' = -K q with K < 0: growth e^(100 t), past the divergence bound.
whirl::SparseSystem one_dof(double stiffness, double load) {
  whirl::SparseSystem s;
  s.mass.resize(1, 1);
  s.mass.insert(0, 0) = 1.0;
  s.damping.resize(1, 1);
  s.stiffness.resize(1, 1);
  s.stiffness.insert(0, 0) = stiffness;
  s.load = Eigen::VectorXd::Constant(1, load);
  return s;
}

whirl::SparseIntegrationOptions one_dof_options() {
  whirl::SparseIntegrationOptions so;
  so.integration.t_end_s = 1.0;
  so.integration.sample_dt_s = 1e-3;
  so.dofs = {0};
  return so;
}

TEST(SparseIntegrate, DivergenceIsAFailedStatus) {
  const whirl::IntegrationResult r =
      whirl::integrate_sparse(one_dof(-1e4, 0.0), Eigen::Vector2d(1e-3, 0.0), one_dof_options());
  EXPECT_EQ(r.status, whirl::Status::Diverged) << r.message;
  EXPECT_NE(r.message.find("divergence_bound"), std::string::npos) << r.message;
  EXPECT_TRUE(r.final_state.allFinite());
  EXPECT_LT(r.t_final_s, 1.0);
}

TEST(SparseIntegrate, NaNForceIsAFailedStatus) {
  const whirl::IntegrationResult r = whirl::integrate_sparse(
      one_dof(1e4, std::numeric_limits<double>::quiet_NaN()), Eigen::Vector2d(1e-3, 0.0), one_dof_options());
  EXPECT_NE(r.status, whirl::Status::Converged) << r.message;
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.final_state.allFinite());
  std::cout << to_string(r.status) << ": " << r.message << '\n';
}

}  // namespace
