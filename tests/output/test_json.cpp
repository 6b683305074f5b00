// whirl/json.hpp: the converters give the keys the CLI has always printed (the
// interface the CLI tests, the report checks and the bindings read), values that
// are the result's own fields, and the provenance of the model.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "whirl/json.hpp"
#include "whirl/version.hpp"

namespace {

namespace fs = std::filesystem;
using whirl::Json;

const fs::path kTwoDof = fs::path(WHIRL_TEST_MODELS_DIR) / "two-dof-mode-coupling.toml";

std::vector<std::string> keys(const Json& j) {
  std::vector<std::string> out;
  for (const auto& [k, v] : j.items()) out.push_back(k);
  return out;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Json, Fnv1a64MatchesPublishedVectors) {
  // The reference values of the FNV-1a 64 specification (Fowler, Noll, Vo).
  EXPECT_EQ(whirl::fnv1a_64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(whirl::fnv1a_64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(whirl::fnv1a_64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(whirl::hash_text(0x85944171f73967e8ULL), "fnv1a64:85944171f73967e8");
  EXPECT_EQ(whirl::hash_text(0x1ULL), "fnv1a64:0000000000000001");
}

TEST(Json, ProvenanceNamesVersionModelHashAndOverrides) {
  whirl::Model m = whirl::Model::from_file(kTwoDof);
  EXPECT_EQ(m.source_hash(), whirl::fnv1a_64(file_bytes(kTwoDof)));
  Json p = whirl::provenance(m);
  EXPECT_EQ(keys(p), (std::vector<std::string>{"version", "model", "model_hash", "overrides"}));
  EXPECT_EQ(p["version"], whirl::version());
  EXPECT_EQ(p["model"], "two-dof-mode-coupling");
  EXPECT_EQ(p["model_hash"], whirl::hash_text(whirl::fnv1a_64(file_bytes(kTwoDof))));
  EXPECT_TRUE(p["overrides"].empty());
  m.set_from_string("kc=0.25");
  m.set("c", 0.02);
  p = whirl::provenance(m);
  EXPECT_EQ(p["overrides"].size(), 2u);
  EXPECT_EQ(p["overrides"]["kc"].get<double>(), 0.25);
  EXPECT_EQ(p["overrides"]["c"].get<double>(), 0.02);
  // The hash is of the text, not of the parameter values.
  EXPECT_EQ(p["model_hash"], whirl::hash_text(whirl::fnv1a_64(file_bytes(kTwoDof))));
}

TEST(Json, HopfKeysAndValues) {
  const whirl::Model m = whirl::Model::from_file(kTwoDof);
  whirl::HopfOptions o;
  o.from = 0.05;
  o.to = 1.5;
  const whirl::HopfResult h = whirl::find_hopf(m, o);
  ASSERT_TRUE(h.ok()) << h.message;
  const Json j = whirl::to_json(h, m);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"status", "message", "model", "parameter", "range", "critical_value",
                                               "frequency_hz", "omega_rad_s", "transversality", "direction", "margin",
                                               "eigenvalue_condition", "critical_value_error", "coalescence",
                                               "nearest_other_eigenvalue", "critical_mode_dofs", "equilibrium",
                                               "evaluations", "full_eigen_problems", "iterations", "refinement",
                                               "lyapunov_coefficient", "c1", "criticality", "whirl"}));
  EXPECT_TRUE(j["lyapunov_coefficient"].is_null() && j["criticality"].is_null());  // the dense path has none
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["critical_value"].get<double>(), h.critical_value);
  EXPECT_EQ(j["omega_rad_s"].get<double>(), h.omega_rad_s);
  EXPECT_EQ(j["range"], Json({h.range_from, h.range_to}));
  EXPECT_EQ(keys(j["equilibrium"]), h.dof_names);
  EXPECT_EQ(j["whirl"], whirl::provenance(m));
  // The summary.json form: the report's keys.
  EXPECT_EQ(keys(whirl::summary_json(h)),
            (std::vector<std::string>{"status", "message", "critical_value", "frequency_hz", "transversality",
                                      "direction", "margin", "eigenvalue_condition", "critical_value_error",
                                      "coalescence", "critical_mode_dofs"}));
  EXPECT_EQ(j["eigenvalue_condition"].get<double>(), h.eigenvalue_condition);
}

TEST(Json, FailedHopfHasNoNumbers) {
  const whirl::Model m = whirl::Model::from_file(kTwoDof);
  whirl::HopfOptions o;
  o.from = 0.01;
  o.to = 0.02;  // below the closed-form mu0 (about 0.73): no crossing
  const whirl::HopfResult h = whirl::find_hopf(m, o);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(keys(whirl::to_json(h, m)), (std::vector<std::string>{"status", "message", "model", "parameter", "range", "whirl"}));
}

/// The keys of a converged limit cycle in parameter mu, as the CLI has printed them.
std::vector<std::string> expected_cycle_keys(const whirl::LimitCycleResult& r) {
  std::vector<std::string> k{"status", "message", "model", "method", "variant", "parameter", "mu", "critical_value",
                             "factor", "frequency_hz", "omega_rad_s", "harmonics", "half_peak_to_peak", "mean_offset",
                             "harmonic_amplitudes", "equilibrium", "lyapunov_coefficient"};
  if (r.lyapunov) k.push_back("c1");
  k.emplace_back("criticality");
  if (r.method == whirl::LimitCycleMethod::HarmonicBalance)
    for (const char* s : {"stable", "floquet_moduli", "cycles"}) k.emplace_back(s);
  for (const char* s : {"timings", "diagnostics", "contact_law", "whirl"}) k.emplace_back(s);
  return k;
}

std::vector<std::string> expected_diagnostics_keys(const whirl::LimitCycleResult& r) {
  std::vector<std::string> k{"newton_iterations", "final_residual", "step_norm", "contact_margin",
                             "min_contact_stress_pa", "static_contact_stress_pa", "contact_lost"};
  if (r.method == whirl::LimitCycleMethod::Reduced)
    for (const char* s : {"invariance_residual", "out_of_depth", "pade_condition", "pade_min_denominator",
                          "conjugacy_error", "lift_imaginary", "resonances"})
      k.emplace_back(s);
  if (r.diagnostics.amplitude_change_h_plus_2) k.emplace_back("amplitude_change_h_plus_2");
  k.emplace_back("warnings");
  return k;
}

TEST(Json, LimitCycleKeysAndValues) {
  const whirl::Model m = whirl::Model::from_file(kTwoDof);
  for (auto method : {whirl::LimitCycleMethod::HarmonicBalance, whirl::LimitCycleMethod::Reduced}) {
    whirl::LimitCycleOptions o;
    o.method = method;
    o.pade.reset();  // the two-DOF series has no pure x^i terms: no SOD Pade approximant
    const whirl::LimitCycleResult r = whirl::compute_limit_cycle(m, o);
    SCOPED_TRACE(std::string(whirl::to_string(method)));
    ASSERT_TRUE(r.ok()) << r.message;
    const Json j = whirl::to_json(r, m);
    EXPECT_EQ(keys(j), expected_cycle_keys(r));
    EXPECT_EQ(keys(j["diagnostics"]), expected_diagnostics_keys(r));
    EXPECT_EQ(j["contact_law"], "polynomial");
    EXPECT_EQ(j["mu"].get<double>(), r.value);
    EXPECT_EQ(j["factor"].get<double>(), r.value / r.critical_value);
    EXPECT_EQ(j["frequency_hz"].get<double>(), r.frequency_hz);
    if (method == whirl::LimitCycleMethod::HarmonicBalance) {
      // The primary cycle heads the list of every cycle at this value, with its stability.
      ASSERT_EQ(j["cycles"].size(), r.cycles.size());
      EXPECT_EQ(j["cycles"][0]["frequency_hz"].get<double>(), r.frequency_hz);
      EXPECT_EQ(j["cycles"][0]["stable"].get<bool>(), r.cycles.front().cycle.stable);
      EXPECT_EQ(j["stable"].get<bool>(), r.cycles.front().cycle.stable);
      for (const char* key : {"half_peak_to_peak", "frequency_hz", "stable", "floquet_moduli", "unstable_multipliers", "instability"})
        EXPECT_TRUE(j["cycles"][0].contains(key)) << key;
    }
    for (std::size_t i = 0; i < r.dof_names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      EXPECT_EQ(j["half_peak_to_peak"][r.dof_names[i]].get<double>(), r.half_peak_to_peak[k]);
      EXPECT_EQ(j["harmonic_amplitudes"][r.dof_names[i]].size(), static_cast<std::size_t>(r.harmonic_amplitudes.cols()));
    }
    std::vector<std::string> summary{"status", "message", "method", "variant", "value", "critical_value",
                                     "frequency_hz", "harmonics", "half_peak_to_peak", "criticality", "contact_lost",
                                     "contact_margin", "warnings", "total_s"};
    if (r.lyapunov) summary.emplace_back("lyapunov_coefficient");
    if (method == whirl::LimitCycleMethod::Reduced) summary.insert(summary.end(), {"invariance_residual", "out_of_depth"});
    if (r.diagnostics.amplitude_change_h_plus_2) summary.emplace_back("amplitude_change_h_plus_2");
    EXPECT_EQ(keys(whirl::summary_json(r)), summary);
  }
}

TEST(Json, StudyNestsCyclesWithoutProvenance) {
  const whirl::Model m = whirl::Model::from_file(kTwoDof);
  whirl::StudyOptions o;
  o.parameter = "kc";
  o.values = {0.3};
  o.reduced_too = false;
  const whirl::StudyResult r = whirl::run_study(m, o);
  const Json j = whirl::to_json(r, m);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"status", "message", "model", "parameter", "bifurcation_parameter",
                                               "points", "whirl"}));
  EXPECT_EQ(j["bifurcation_parameter"], "mu");
  ASSERT_EQ(j["points"].size(), 1u);
  ASSERT_TRUE(j["points"][0].contains("cycle"));
  EXPECT_FALSE(j["points"][0]["cycle"].contains("whirl"));
  EXPECT_EQ(j["points"][0]["cycle"]["model"], "two-dof-mode-coupling");
}

TEST(Json, CommandsOnAPathSayWhichPathTheyTook) {
  // whirl/commands.hpp: the result's object, then dofs and linear_solver (after the provenance).
  const whirl::Model model = whirl::load_model(kTwoDof.string());
  whirl::LinearPath dense;
  const whirl::HopfOnPath h = whirl::run_hopf(model, {}, dense);
  const Json j = whirl::to_json(h, model);
  const std::vector<std::string> k = keys(j);
  ASSERT_GE(k.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(k.end() - 3, k.end()), (std::vector<std::string>{"whirl", "dofs", "linear_solver"}));
  EXPECT_EQ(j["dofs"], 2);
  EXPECT_EQ(j["linear_solver"], "dense");
  Json plain = whirl::to_json(static_cast<const whirl::HopfResult&>(h), model);
  plain.update(whirl::to_json(h.path));
  EXPECT_EQ(j, plain);
  whirl::LinearPath sparse;
  sparse.solver = "sparse";  // a lumped model's sparse form, as --linear-solver sparse
  EXPECT_TRUE(sparse.sparse(model));
  whirl::LinearPath bad;
  bad.solver = "umfpack";
  EXPECT_THROW((void)bad.sparse(model), std::invalid_argument);
  // A lumped model's cycle is not reduced and its object is the limit-cycle one alone.
  const whirl::CycleOnPath c = whirl::run_limit_cycle(model, {}, dense);
  EXPECT_FALSE(c.reduction);
  EXPECT_EQ(whirl::to_json(c, model), whirl::to_json(static_cast<const whirl::LimitCycleResult&>(c), model));
}

}  // namespace
