// write_report on the two-DOF mode-coupling model, whose linear stability is
// known in closed form (docs/model.md, last section), and the report's failure paths.
// The end-to-end report of the brake (figures, and its data against the
// individual commands) is the CTest pair report_fast / report_* (check_report.py).

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <complex>
#include <map>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "whirl/report.hpp"

namespace {

namespace fs = std::filesystem;
using whirl::ReportOptions;

// Two-DOF model parameters (models/two-dof-mode-coupling.toml).
constexpr double k1 = 1.0, k2 = 1.5, kc = 0.3, c = 0.05;
/// The Hopf point is refined by Brent's method to 1e-14 relative; the eigenvalues of
/// a 4x4 state matrix carry round-off only.
constexpr double kHopfTolerance = 1e-9;
constexpr double kEigenTolerance = 1e-9;
/// docs/model.md: "half peak-to-peak of x1 about ... 0.51 at 1.1 mu0, by time integration" (two digits).
constexpr double kModelMdAmplitude = 0.51, kModelMdDigits = 0.01;
/// The settled RK4 run (relative settling 1e-4 per period, step T/800) and the full HB
/// (H = 7) are independent approximations of the same cycle.
constexpr double kHbVsIntegration = 1e-3;

whirl::Model two_dof() { return whirl::Model::from_file(fs::path(WHIRL_TEST_MODELS_DIR) / "two-dof-mode-coupling.toml"); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("whirl_test_report_" + name);
  fs::remove_all(d);
  return d;
}

/// Rows of a CSV file as strings, header first.
std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

/// Largest real part of the eigenvalues of the two-DOF model at mu, in closed form:
/// s = eigenvalues of K_eff = [[k1, -mu kc], [kc, k2]], then lambda^2 + c lambda + s = 0.
double exact_max_real_part(double mu) {
  using C = std::complex<double>;
  const C disc = std::sqrt(C(0.25 * (k1 - k2) * (k1 - k2) - mu * kc * kc));
  double best = -1e300;
  for (C s : {C(0.5 * (k1 + k2)) + disc, C(0.5 * (k1 + k2)) - disc})
    for (double sign : {1.0, -1.0}) best = std::max(best, (0.5 * (-c + sign * std::sqrt(C(c * c) - 4.0 * s))).real());
  return best;
}

TEST(Report, TwoDofDataMatchClosedForm) {
  ReportOptions o;
  o.directory = temp_dir("two_dof").string();
  o.fast = true;
  o.plot = false;
  const whirl::ReportResult r = whirl::write_report(two_dof(), o);
  ASSERT_TRUE(fs::exists(fs::path(o.directory) / "summary.json")) << r.report();
  for (const auto& f : r.data_files) EXPECT_TRUE(fs::exists(fs::path(o.directory) / f)) << f;
  std::ifstream in(fs::path(o.directory) / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);

  // Hopf point: mu0 = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2, omega0 = sqrt((k1 + k2)/2).
  const double mu0 = (0.25 * (k1 - k2) * (k1 - k2) + c * c * 0.5 * (k1 + k2)) / (kc * kc);
  const double f0 = std::sqrt(0.5 * (k1 + k2)) / (2.0 * std::numbers::pi);
  EXPECT_NEAR(s["hopf"]["critical_value"].get<double>(), mu0, kHopfTolerance * mu0);
  EXPECT_NEAR(s["hopf"]["frequency_hz"].get<double>(), f0, 1e-6 * f0);  // omega at mu0 is sqrt((k1+k2)/2) exactly

  // Sweep CSV (Figs 3-5): at every mu, the largest real part over the branches is the closed form's.
  const auto rows = read_csv(fs::path(o.directory) / s["sweep"]["file"].get<std::string>());
  ASSERT_GT(rows.size(), 10u);
  std::map<double, double> best;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double mu = std::stod(rows[k][0]), re = std::stod(rows[k][3]);
    auto [it, fresh] = best.emplace(mu, re);
    if (!fresh) it->second = std::max(it->second, re);
  }
  for (const auto& [mu, re] : best) EXPECT_NEAR(re, exact_max_real_part(mu), kEigenTolerance) << "mu = " << mu;

  // The model has no P, alpha, K2: no maps, no pressure study, and no stage claims otherwise.
  EXPECT_TRUE(s["maps"].empty());
  EXPECT_FALSE(s.contains("study"));
  // The cycle at 1.1 mu0: docs/model.md gives the half peak-to-peak of x1 as about 0.51
  // (two digits) by time integration; the report's RK4 run and its full HB, two
  // independent methods, must agree with it and with each other.
  const auto& sim = s["simulation"];
  ASSERT_EQ(sim["status"], "converged") << sim.dump();
  EXPECT_NEAR(sim["half_peak_to_peak"]["x1"].get<double>(), kModelMdAmplitude, kModelMdDigits);
  ASSERT_EQ(s["cycles"]["hb"]["status"], "converged");
  for (const char* d : {"x1", "x2"})
    EXPECT_NEAR(s["cycles"]["hb"]["half_peak_to_peak"][d].get<double>(), sim["half_peak_to_peak"][d].get<double>(),
                kHbVsIntegration * sim["half_peak_to_peak"][d].get<double>())
        << d;
  EXPECT_TRUE(fs::exists(fs::path(o.directory) / "cycle_hb.csv"));
  EXPECT_TRUE(fs::exists(fs::path(o.directory) / "cycle_integration.csv"));
  EXPECT_TRUE(fs::exists(fs::path(o.directory) / "fig13_20_amplitudes.csv"));

  // Failure path: with only cubic terms the SOD Pade [3/2] does not exist (errata 15).
  // The report records the stage as singular, says so in its status, and still
  // writes everything else.
  EXPECT_EQ(s["cycles"]["reduced_pade"]["status"], "singular");
  EXPECT_EQ(r.status, whirl::Status::Singular) << r.message;
  EXPECT_NE(r.message.find("Pade"), std::string::npos) << r.message;
  EXPECT_FALSE(s.contains("table1"));  // no coefficients to show
  EXPECT_EQ(s["cycles"]["reduced_poly"]["status"], "converged");
}

TEST(Report, InvalidOptionsThrow) {
  const whirl::Model m = two_dof();
  ReportOptions o;
  EXPECT_THROW((void)whirl::write_report(m, o), std::invalid_argument);  // no directory
  o.directory = temp_dir("invalid").string();
  o.factor = 0.9;  // below the Hopf point: no cycle to compute
  EXPECT_THROW((void)whirl::write_report(m, o), std::invalid_argument);
  o.factor = 1.1;
  o.parameter = "no_such_parameter";
  o.plot = false;
  EXPECT_THROW((void)whirl::write_report(m, o), std::invalid_argument);
}

TEST(Report, MissingPythonFailsBeforeComputing) {
  ReportOptions o;
  o.directory = temp_dir("nopython").string();
  o.python = "/nonexistent/python3";
  try {
    (void)whirl::write_report(two_dof(), o);
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("python3-matplotlib"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
  }
  // Checked first: nothing was computed (the directory is not even created).
  EXPECT_FALSE(fs::exists(o.directory));
}

TEST(Report, FindsItsScript) {
  const fs::path p = whirl::find_report_script();
  EXPECT_EQ(p.filename(), "make_report.py");
  EXPECT_TRUE(fs::exists(p));
}

}  // namespace
