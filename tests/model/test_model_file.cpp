// Model files (issue 2, docs/model.md): the bundled brake assembles to the matrices written
// from docs/model.md's element list in brake_reference.hpp (independently of the TOML), the
// parameters it derives follow `set`, and every malformed or non-physical model gives
// one clear error naming the problem (and the file and line where there is one).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

#include "model/brake_reference.hpp"
#include "whirl/model.hpp"

namespace {

using namespace whirl_test;

// Entries are sums of at most a handful of products of the same decimal numbers:
// a few ulps. 1e-13 relative to the largest contribution to the entry.
constexpr double kAssemblyTolerance = 1e-13;

std::string brake_path() { return std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml"; }
whirl::Model brake() { return whirl::Model::from_file(brake_path()); }
whirl::Model two_dof() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
}

/// Every entry of `K` equals `reference`; entries of the reference that are zero must be exactly zero.
void expect_matrix_equal(const Eigen::MatrixXd& K, const Eigen::MatrixXd& reference, const Eigen::MatrixXd& size,
                         const std::string& what) {
  ASSERT_EQ(K.rows(), reference.rows());
  ASSERT_EQ(K.cols(), reference.cols());
  const char* names[] = {"xs", "ths", "pss", "phis", "xr", "thr", "psr", "yb", "thb", "zb", "psb", "ya", "tha", "za", "psa"};
  for (Eigen::Index i = 0; i < K.rows(); ++i)
    for (Eigen::Index j = 0; j < K.cols(); ++j)
      EXPECT_NEAR(K(i, j), reference(i, j), kAssemblyTolerance * size(i, j))
          << what << "(" << names[i] << ", " << names[j] << ")";
}

/// |K_s| + K_rod |g| |g|^T: the size of each stiffness entry's contributions.
Eigen::MatrixXd stiffness_size(const BrakeParameters& p) {
  const Eigen::VectorXd g = brake_rod_gradient(p).cwiseAbs();
  return brake_structural_stiffness(p).cwiseAbs() + p.K_rod * g * g.transpose();
}

// ---------------------------------------------------------------- the bundled brake

TEST(BrakeModel, DofsInTheOrderOfModelMd) {
  const whirl::MechanicalSystem s = brake().assemble();
  const std::vector<std::string> expected{"xs", "ths", "pss", "phis", "xr", "thr", "psr", "yb",
                                          "thb", "zb", "psb", "ya", "tha", "za", "psa"};
  EXPECT_EQ(s.dof_names(), expected);
  EXPECT_EQ(s.dof_index("phis"), phis);
  EXPECT_THROW((void)s.dof_index("phi_s"), std::invalid_argument);
}

TEST(BrakeModel, AssembledMatricesEqualModelMdElementList) {
  const BrakeParameters p;
  const whirl::MechanicalSystem s = brake().assemble();
  const Eigen::VectorXd m = brake_mass(p);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i) EXPECT_DOUBLE_EQ(s.mass[i], m[i]) << "inertia of DOF " << i;
  expect_matrix_equal(s.stiffness, brake_stiffness(p), stiffness_size(p), "K");
  const Eigen::MatrixXd C = brake_damping(p);
  expect_matrix_equal(s.damping, C, C.cwiseAbs(), "C");
  // the structure and the rod derive from potentials: K and C are symmetric (to the
  // rounding of K_rod g_i g_j, evaluated as (K_rod g_i) g_j: one ulp of the entry)
  const Eigen::MatrixXd size = stiffness_size(p);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i)
    for (Eigen::Index j = 0; j < i; ++j)
      EXPECT_LE(std::abs(s.stiffness(i, j) - s.stiffness(j, i)), 2.3e-16 * size(i, j)) << i << ", " << j;
  EXPECT_EQ((s.damping - s.damping.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // F_hyd = P n pi (R_po^2 - R_pi^2) on xs only: 3181 N at 10 bar (docs/model.md)
  ASSERT_EQ(s.load.size(), kBrakeDofs);
  EXPECT_NEAR(s.load[xs], brake_hydraulic_force(p), 1e-12 * brake_hydraulic_force(p));
  EXPECT_NEAR(s.load[xs], 3181.0, 0.5);
  EXPECT_EQ(s.load.cwiseAbs().sum(), std::abs(s.load[xs]));
  ASSERT_EQ(s.elements.size(), 1u);
  EXPECT_TRUE(s.elements[0].is_contact);
  EXPECT_EQ(s.elements[0].law, (std::vector<double>{p.K1, p.K2, p.K3}));
  EXPECT_DOUBLE_EQ(s.elements[0].inner_radius, p.R_i);
  EXPECT_DOUBLE_EQ(s.elements[0].outer_radius, p.R_o);
}

TEST(BrakeModel, RodIsKrodGGTransposeWithTheModelMdElongation) {
  // K - K_s is the rank-one rod matrix: its non-zero entries sit on (xs, ths, pss, phis) only.
  BrakeParameters p;
  const whirl::MechanicalSystem s = brake().assemble();
  const Eigen::MatrixXd rod = s.stiffness - brake_structural_stiffness(p);
  const Eigen::VectorXd g = brake_rod_gradient(p);
  expect_matrix_equal(rod, p.K_rod * g * g.transpose(), stiffness_size(p), "K_rod");
  EXPECT_NEAR(rod(phis, phis), p.K_rod * std::pow(p.R_e * std::cos(p.alpha), 2), 1e-6);
  EXPECT_NEAR(rod(phis, pss), -p.K_rod * p.R_e * p.d_e * std::pow(std::cos(p.alpha), 2), 1e-6);
  EXPECT_NEAR(rod(phis, xs), p.K_rod * p.R_e * std::cos(p.alpha) * std::sin(p.alpha), 1e-6);
  EXPECT_NEAR(rod(xs, ths), -p.K_rod * p.R_e * std::pow(std::sin(p.alpha), 2), 1e-9);
}

TEST(BrakeModel, SetAlphaChangesTheRodTerms) {
  whirl::Model model = brake();
  const Eigen::MatrixXd before = model.assemble().stiffness;
  model.set("alpha", 0.01);
  EXPECT_DOUBLE_EQ(model.parameter("alpha"), 0.01);
  EXPECT_DOUBLE_EQ(model.parameter("rod_xs"), std::sin(0.01));
  BrakeParameters p;
  p.alpha = 0.01;
  const Eigen::MatrixXd after = model.assemble().stiffness;
  expect_matrix_equal(after, brake_stiffness(p), stiffness_size(p), "K at alpha = 0.01");
  // the sprag-slip coupling phis-xs roughly doubles (sin(2 alpha) / sin(alpha))
  EXPECT_NEAR(after(phis, xs) / before(phis, xs), std::sin(0.02) / std::sin(0.01), 1e-12);
  // the CLI's --set path gives the same matrix
  whirl::Model other = brake();
  other.set_from_string("alpha=0.01");
  EXPECT_EQ((other.assemble().stiffness - after).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BrakeModel, SetPressureChangesTheLoad) {
  whirl::Model model = brake();
  model.set("P", 15e5);
  BrakeParameters p;
  p.P = 15e5;
  const double expected = brake_hydraulic_force(p);  // 15e5 * 6 * pi * 1.6875e-4 = 4771.3 N
  EXPECT_NEAR(expected, 1518.75 * kPi, 1e-9);
  EXPECT_NEAR(model.parameter("F_hyd"), expected, 1e-12 * expected);
  EXPECT_NEAR(model.assemble().load[xs], expected, 1e-12 * expected);
  EXPECT_NEAR(model.assemble().load[xs], 4771.3, 0.05);
}

TEST(BrakeModel, ListedKphisStaysUnused) {
  // errata 2: K_phis is listed in the parameters but appears in no equation.
  whirl::Model model = brake();
  const Eigen::MatrixXd before = model.assemble().stiffness;
  model.set("K_phis", 1e12);
  EXPECT_EQ((model.assemble().stiffness - before).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(before(phis, phis), brake_stiffness(BrakeParameters{})(phis, phis));
}

TEST(BrakeModel, ParametersCarryValuesAndDerivedFlags) {
  const whirl::Model model = brake();
  EXPECT_EQ(model.name(), "brake-sinou2004");
  EXPECT_FALSE(model.description().empty());
  EXPECT_EQ(model.dofs().size(), 15u);
  bool saw_derived = false;
  for (const auto& par : model.parameters()) {
    EXPECT_TRUE(std::isfinite(par.value)) << par.name;
    EXPECT_DOUBLE_EQ(model.parameter(par.name), par.value);
    if (par.name == "F_hyd") {
      saw_derived = true;
      EXPECT_TRUE(par.derived);
      EXPECT_FALSE(par.expression.empty());
    }
    if (par.name == "mu") {
      EXPECT_FALSE(par.derived);
    }
  }
  EXPECT_TRUE(saw_derived);
  EXPECT_TRUE(model.has_parameter("K_rod"));
  EXPECT_FALSE(model.has_parameter("K_rod2"));
}

TEST(BrakeModel, BundledModelsAreFoundByName) {
  const std::filesystem::path found = whirl::find_model("brake-sinou2004");
  EXPECT_TRUE(std::filesystem::equivalent(found, brake_path()));
  EXPECT_EQ(whirl::load_model(whirl::kDefaultModel).name(), "brake-sinou2004");
  EXPECT_EQ(whirl::load_model("two-dof-mode-coupling").dofs().size(), 2u);
  try {
    (void)whirl::find_model("no-such-model");
    FAIL() << "expected ModelError";
  } catch (const whirl::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-model"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)whirl::Model::from_file("/nonexistent/dir/model.toml"), whirl::ModelError);
}

// ---------------------------------------------------------------- the two-DOF model

TEST(TwoDofModel, MatricesAreTheModelMdCoupling) {
  whirl::Model model = two_dof();
  model.set("mu", 0.8);
  const whirl::MechanicalSystem s = model.assemble();
  const double k1 = 1.0, k2 = 1.5, kc = 0.3, c = 0.05, k3 = 0.5, mu = 0.8;
  Eigen::Matrix2d K;
  K << k1, -mu * kc, kc, k2;
  EXPECT_LE((s.stiffness - K).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((s.damping - c * Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(s.mass.isApprox(Eigen::Vector2d(1.0, 1.0), 0.0));
  EXPECT_TRUE(s.load.isZero(0.0));
  EXPECT_FALSE(s.has_contact());
  // cubic springs: f_nl = -k3 x_i^3 (restoring)
  const Eigen::Vector2d q(0.7, -1.3);
  const Eigen::VectorXd f = s.nonlinear_force(q);
  EXPECT_NEAR(f[0], -k3 * std::pow(0.7, 3), 1e-15);
  EXPECT_NEAR(f[1], k3 * std::pow(1.3, 3), 1e-15);
  EXPECT_EQ(s.min_contact_stress(q), std::numeric_limits<double>::infinity());
}

// ---------------------------------------------------------------- errors

const char* kSmallModel = R"toml(dofs = [ { name = "x", inertia = "m" } ]
[parameters]
m = 2.0
k = 8.0
c = 0.1
[derived]
w = "sqrt(k / m)"
[[spring]]
dofs = ["x"]
stiffness = "k"
damping = "c"
)toml";

/// Expect `make()` to throw E whose message contains every fragment.
template <typename E, typename F>
void expect_error(F&& make, std::initializer_list<std::string> fragments) {
  try {
    make();
    ADD_FAILURE() << "expected an exception";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

void expect_model_error(const std::string& text, std::initializer_list<std::string> fragments) {
  expect_error<whirl::ModelError>([&] { (void)whirl::Model::from_string(text, "bad.toml"); }, fragments);
}

TEST(ModelErrors, SmallModelParses) {
  whirl::Model model = whirl::Model::from_string(kSmallModel, "small.toml");
  EXPECT_EQ(model.name(), "small");
  EXPECT_DOUBLE_EQ(model.parameter("w"), 2.0);
  model.set("k", 18.0);
  EXPECT_DOUBLE_EQ(model.parameter("w"), 3.0);  // derived values follow set()
  const whirl::MechanicalSystem s = model.assemble();
  EXPECT_DOUBLE_EQ(s.stiffness(0, 0), 18.0);
  EXPECT_DOUBLE_EQ(s.damping(0, 0), 0.1);
  EXPECT_DOUBLE_EQ(s.mass[0], 2.0);
}

TEST(ModelErrors, MalformedTomlNamesFileAndLine) {
  expect_model_error("dofs = []\n[parameters]\nm = = 2\n", {"bad.toml:3"});
  expect_model_error("[parameters]\nm = 1.0\n[parameters]\n", {"bad.toml:3"});  // table redefined
}

TEST(ModelErrors, UnknownParameterInAnExpression) {
  std::string text = kSmallModel;
  text.replace(text.find("stiffness = \"k\""), 15, "stiffness = \"kk * 2\"");
  expect_model_error(text, {"bad.toml:10", "unknown parameter 'kk'"});
}

TEST(ModelErrors, UnknownDof) {
  std::string text = kSmallModel;
  text.replace(text.find("dofs = [\"x\"]"), 12, "dofs = [\"x\", \"y\"]");
  expect_model_error(text, {"bad.toml:", "unknown DOF 'y'", "DOFs: x"});
  expect_model_error(std::string(kSmallModel) + "[[load]]\ndof = \"z\"\nvalue = 1.0\n", {"unknown DOF 'z'"});
}

TEST(ModelErrors, NonPositiveMassIsRejectedAtAssembly) {
  whirl::Model model = whirl::Model::from_string(kSmallModel, "small.toml");
  model.set("m", -1.0);
  expect_error<whirl::ModelError>([&] { (void)model.assemble(); }, {"small.toml:1", "DOF 'x'", "inertia", "must be positive"});
  model.set("m", 0.0);
  expect_error<whirl::ModelError>([&] { (void)model.assemble(); }, {"must be positive"});
}

TEST(ModelErrors, InnerRadiusNotBelowOuterRadius) {
  whirl::Model model = brake();
  model.set("R_i", 0.08);
  expect_error<whirl::ModelError>([&] { (void)model.assemble(); },
                                  {"brake-sinou2004.toml:", "rotor-stator interface", "inner_radius < outer_radius"});
  model.set("R_i", 0.076);  // equal radii: an empty annulus
  expect_error<whirl::ModelError>([&] { (void)model.assemble(); }, {"inner_radius < outer_radius"});
}

TEST(ModelErrors, DerivedParameterCycle) {
  std::string text = kSmallModel;
  text.replace(text.find("w = \"sqrt(k / m)\""), 17, "w = \"v + 1\"\nv = \"2 * w\"");
  expect_model_error(text, {"bad.toml:", "depends on itself"});
  std::string self = kSmallModel;
  self.replace(self.find("w = \"sqrt(k / m)\""), 17, "w = \"w\"");
  expect_model_error(self, {"derived 'w' depends on itself"});
}

TEST(ModelErrors, UnknownSection) {
  expect_model_error(std::string(kSmallModel) + "[dampers]\nc = 1\n", {"bad.toml:12", "unknown section 'dampers'"});
  expect_model_error(std::string(kSmallModel) + "[[contacts]]\nname = \"a\"\n", {"did you mean 'contact'?"});
}

/// The bundled brake's text with the first `from` after `after` replaced by `to`.
std::string brake_text_with(const std::string& after, const std::string& from, const std::string& to) {
  std::ifstream in(brake_path());
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  const std::size_t at = text.find(from, text.find(after));
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

/// Line (1-based) of the first `what` after `after` in the bundled brake's text.
int brake_line_of(const std::string& after, const std::string& what) {
  const std::string text = brake_text_with(after, what, what);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(text.find(what, text.find(after))), '\n'));
}

TEST(ModelErrors, EveryMisspeltKeyIsRejectedWithTheNearestValidKey) {
  // Each of these loaded silently before: a misspelt optional key was dropped (the
  // friction became 0 and the brake "stable").
  const int friction_line = brake_line_of("[[contact]]", "friction");
  expect_model_error(brake_text_with("[[contact]]", "friction", "frition"),
                     {"bad.toml:" + std::to_string(friction_line) + ":", "unknown key 'frition' in [[contact]]",
                      "did you mean 'friction'?"});
  expect_model_error(brake_text_with("[[spring]]", "damping", "dampign"),
                     {"unknown key 'dampign' in [[spring]]", "did you mean 'damping'?"});
  expect_model_error(brake_text_with("[[contact]]", "phi", "phy"), {"in [[contact]] stator", "did you mean 'phi'?"});
  expect_model_error(brake_text_with("[model]", "description", "desription"), {"in [model]", "'description'"});
  expect_model_error(brake_text_with("[parameters]", "unit", "units"), {"in parameter 'mu'", "did you mean 'unit'?"});
  expect_model_error(brake_text_with("[derived]", "expression", "expresion"), {"in derived 'F_hyd'"});
  expect_model_error(brake_text_with("dofs = [", "inertia", "inertial"), {"in dofs", "did you mean 'inertia'?"});
  expect_model_error(brake_text_with("[[block]]", "stiffness", "stifness"), {"in [[block]]", "'stiffness'"});
  expect_model_error(std::string(kSmallModel) + "[[load]]\ndof = \"x\"\nvalue = 1.0\nscale = 2.0\n",
                     {"bad.toml:15", "unknown key 'scale' in [[load]] (known: dof, value)"});
  expect_model_error(std::string(kSmallModel) + "[[rod]]\nstiffness = 1.0\nelongation = { x = 1.0 }\nlenght = 1\n",
                     {"in [[rod]]"});
  expect_model_error(std::string(kSmallModel) + "[[polynomial_spring]]\ndofs = [\"x\"]\nlaws = [1.0]\n",
                     {"did you mean 'law'?"});
}

TEST(ModelErrors, NonFiniteEvaluatedValuesAreInvalidInput) {
  // inf or nan from an expression (a division by zero, an overflow) is rejected at
  // assembly, naming the line and the item, for every kind of element.
  whirl::Model small = whirl::Model::from_string(std::string(kSmallModel) + "[[load]]\ndof = \"x\"\nvalue = \"1 / (k - 8)\"\n",
                                                 "small.toml");
  expect_error<whirl::ModelError>([&] { (void)small.assemble(); }, {"small.toml:12", "load '1 / (k - 8)' = inf is not finite"});
  whirl::Model model = brake();
  model.set("K1", 1e300);  // representable, but no longer solvable beside the other DOFs
  expect_error<whirl::ModelError>([&] { (void)model.assemble(); }, {"more than 1 / machine epsilon", "DOF 'xs'"});
  struct Case {
    const char* name;
    double value;
    const char* fragment;
  };
  for (const Case& c : {Case{"K_pss", 1e308, "DOF 'pss'"},
                        Case{"I_phis", 1e-320, "DOF 'phis'"}}) {
    whirl::Model m = brake();
    m.set(c.name, c.value);
    expect_error<whirl::ModelError>([&] { (void)m.assemble(); }, {"brake-sinou2004.toml:", c.fragment, "overflows"});
  }
  whirl::Model stiff = brake();
  stiff.set("K_rod", 1e300);  // representable, but the stator torsion's K/m is 1e300 times the shafts'
  expect_error<whirl::ModelError>([&] { (void)stiff.assemble(); }, {"more than 1 / machine epsilon", "DOF 'phis'"});
  stiff.set("K_rod", 1e12);  // stiff (the rod 1e4 times the default) but solvable
  (void)stiff.assemble();
  whirl::Model radius = brake();
  radius.set("R_o", 1e200);  // R_o^2 in no expression, but the contact's r^2 overflows the tangent
  EXPECT_THROW((void)radius.assemble(), whirl::ModelError);
}

TEST(ModelErrors, StructuralProblems) {
  expect_model_error("dofs = [ { name = \"x\", inertia = 1.0 } ]\n", {"missing [parameters]"});
  expect_model_error("[parameters]\nm = 1.0\n", {"missing 'dofs'"});
  expect_model_error("dofs = [ { name = \"x\", inertia = 1.0 }, { name = \"x\", inertia = 1.0 } ]\n[parameters]\n",
                     {"duplicate DOF 'x'"});
  expect_model_error(std::string(kSmallModel) + "[[spring]]\ndofs = [\"x\"]\n", {"give 'stiffness' and/or 'damping'"});
  expect_model_error("dofs = [ { name = \"x\", inertia = 1.0 } ]\n[parameters]\nm = \"two\"\n", {"parameter 'm'"});
  expect_model_error(std::string(kSmallModel) + "[derived]\n", {"bad.toml"});  // table defined twice
  std::string both = kSmallModel;
  both.replace(both.find("w = \"sqrt(k / m)\""), 17, "k = \"2 * m\"");
  expect_model_error(both, {"derived quantity 'k' is also a parameter"});
}

TEST(ModelErrors, FrictionWithoutTorsionDof) {
  const std::string text = R"toml(dofs = [
  { name = "a", inertia = 1.0 }, { name = "b", inertia = 1.0 }, { name = "c", inertia = 1.0 },
  { name = "d", inertia = 1.0 }, { name = "e", inertia = 1.0 }, { name = "f", inertia = 1.0 },
]
[parameters]
mu = 0.3
[[contact]]
inner_radius = 0.1
outer_radius = 0.2
law = [1.0]
friction = "mu"
stator = { x = "a", theta = "b", psi = "c" }
rotor = { x = "d", theta = "e", psi = "f" }
)toml";
  expect_model_error(text, {"bad.toml:7", "friction needs the torsion DOF stator.phi"});
}

TEST(ModelErrors, SetRejectsDerivedUnknownAndNonFiniteValues) {
  whirl::Model model = brake();
  expect_error<std::invalid_argument>([&] { model.set("F_hyd", 1.0); }, {"'F_hyd' is derived"});
  expect_error<std::invalid_argument>([&] { model.set("mu_s", 0.3); }, {"unknown parameter 'mu_s'", "K_rod"});
  expect_error<std::invalid_argument>([&] { (void)model.parameter("nope"); }, {"unknown parameter 'nope'"});
  expect_error<std::invalid_argument>([&] { model.set("mu", std::numeric_limits<double>::quiet_NaN()); },
                                      {"'mu' must be finite"});
  expect_error<std::invalid_argument>([&] { model.set("mu", std::numeric_limits<double>::infinity()); },
                                      {"'mu' must be finite"});
  EXPECT_DOUBLE_EQ(model.parameter("mu"), 0.3);  // the failed set() calls left it alone
}

TEST(ModelErrors, SetFromStringRejectsMalformedAssignments) {
  whirl::Model model = brake();
  for (const char* bad : {"mu", "mu=", "=0.3", "mu=abc", "mu=0.3x", "mu 0.3"})
    EXPECT_THROW(model.set_from_string(bad), std::invalid_argument) << bad;
  EXPECT_THROW(model.set_from_string("nope=1"), std::invalid_argument);
  model.set_from_string("mu=0.45");
  EXPECT_DOUBLE_EQ(model.parameter("mu"), 0.45);
  model.set_from_string("P=1.5e6");
  EXPECT_DOUBLE_EQ(model.parameter("P"), 1.5e6);
}

}  // namespace
