// The reproduction report: every computation behind the paper's figures, written
// as CSV + summary.json, then drawn by scripts/report/make_report.py.

#include "whirl/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <future>
#include <iomanip>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "whirl/continuation.hpp"
#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"
#include "whirl/integrate.hpp"
#include "whirl/json.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/map.hpp"
#include "whirl/simulate.hpp"
#include "whirl/study.hpp"

namespace whirl {
namespace {

using json = Json;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// A DOF counts in the "max over DOFs" error measures when its reference amplitude
/// is at least this fraction of the largest one of the same unit: below it the
/// relative error of a DOF that barely moves says nothing about the method.
constexpr double kSignificantAmplitude = 1e-3;
/// Length of the reference integration, in periods of the Hopf frequency, when the
/// paper's 14 s is shorter than that (slow models). The fast setting keeps the
/// full run: RK4 on the brake settles in about 2 s of wall time, beside the other stages.
constexpr double kSimulationPeriods = 2000.0;
/// 1 bar in Pa (the page shows pressures in bar, as the paper).
constexpr double kPaPerBar = 1e5;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Shortest text that reads back to the same double (command lines must reproduce the run).
std::string num(double v) {
  char buf[40];
  for (int p = 6; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// "mu" + "-" -> "mu_1", "P" + "Pa" -> "P_Pa", "K2" + "N/m^4" -> "K2_N_m4": a CSV column name with its unit.
std::string column(const std::string& name, const std::string& unit) {
  std::string u;
  for (char ch : unit) {
    if (ch == '/' || ch == ' ' || ch == '*' || ch == '.') u += '_';
    else if (ch == '^') continue;
    else if (ch == '-') u += (unit == "-" ? "1" : "");
    else u += ch;
  }
  if (u.empty()) u = "1";
  return name + "_" + u;
}

/// The unit of a model parameter ("-" if it has none).
std::string base_unit(const Model& m, const std::string& name) {
  for (const auto& p : m.parameters())
    if (p.name == name) return p.unit.empty() ? "-" : p.unit;
  return "-";
}

std::string unit_per_second(const std::string& unit) { return unit == "-" ? "1/s" : unit + "/s"; }

/// Everything the stages share: the directory, the files written, the summary, progress.
class Context {
 public:
  Context(const fs::path& dir, const ReportOptions& options) : dir_(dir), options_(options) {}

  void progress(const std::string& stage, int done, int total) {
    if (!options_.progress) return;
    std::lock_guard<std::mutex> lock(mutex_);
    options_.progress(stage, done, total);
  }

  /// Open `name` in the directory with a header line, remembering it.
  std::ofstream csv(const std::string& name, const std::vector<std::string>& header) {
    std::ofstream out(dir_ / name);
    if (!out) throw EnvironmentError("write_report: cannot write '" + (dir_ / name).string() + "'");
    out.precision(17);  // round-trips every double: the files hold exactly what was computed
    for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
    out << '\n';
    std::lock_guard<std::mutex> lock(mutex_);
    files_.push_back(name);
    return out;
  }

  /// Run one stage: time it, catch what it throws, record its status.
  template <class F>
  ReportStage run(const std::string& name, F&& body) {
    ReportStage s;
    s.name = name;
    progress(name, 0, 1);
    const auto t0 = Clock::now();
    try {
      std::tie(s.status, s.message) = body();
    } catch (const std::exception& e) {
      s.status = Status::InvalidInput;
      s.message = e.what();
    }
    s.wall_s = seconds_since(t0);
    progress(name, 1, 1);
    std::lock_guard<std::mutex> lock(mutex_);
    stages_.push_back(s);
    return s;
  }

  /// The recorded command line: options.model_arguments + args.
  json command(std::vector<std::string> args) const {
    std::vector<std::string> full{args.front()};
    full.insert(full.end(), options_.model_arguments.begin(), options_.model_arguments.end());
    full.insert(full.end(), args.begin() + 1, args.end());
    return full;
  }

  [[nodiscard]] const std::vector<std::string>& files() const { return files_; }
  [[nodiscard]] const std::vector<ReportStage>& stages() const { return stages_; }

 private:
  fs::path dir_;
  const ReportOptions& options_;
  std::mutex mutex_;
  std::vector<std::string> files_;
  std::vector<ReportStage> stages_;
};

// ------------------------------------------------------------------ eigenvalues

/// Indices of the branch that reaches the largest real part (the one that goes
/// unstable) and of its partner: the branch that comes closest to it in frequency
/// (the other eigenvalue of the coalescing pair, Fig. 3).
std::pair<std::size_t, std::size_t> critical_pair(const SweepResult& r) {
  std::size_t crit = 0, partner = 0;
  double best = -1e300;
  for (std::size_t b = 0; b < r.branches(); ++b)
    for (const auto& row : r.eigenvalues)
      if (row[b].real() > best) {
        best = row[b].real();
        crit = b;
      }
  double closest = 1e300;
  for (std::size_t b = 0; b < r.branches(); ++b) {
    if (b == crit) continue;
    for (const auto& row : r.eigenvalues) {
      const double d = std::abs(std::abs(row[b].imag()) - std::abs(row[crit].imag()));
      if (d < closest) {
        closest = d;
        partner = b;
      }
    }
  }
  return {crit, partner};
}

std::string dof_list(const std::vector<std::string>& d) {
  std::string s;
  for (const auto& n : d) s += (s.empty() ? "" : "+") + n;
  return s;
}

double hz(std::complex<double> l) { return std::abs(l.imag()) / (2 * std::numbers::pi); }

// ------------------------------------------------------------------ cycles

/// Per-DOF relative amplitude differences of `a` against the reference `ref`, and
/// their maximum over the significant DOFs (kSignificantAmplitude, per unit).
json amplitude_errors(const std::vector<Dof>& dofs, const Eigen::VectorXd& a, const Eigen::VectorXd& ref) {
  json per = json::object();
  double worst = 0.0;
  std::string worst_dof;
  std::map<std::string, double> largest;
  for (std::size_t i = 0; i < dofs.size(); ++i)
    largest[dofs[i].unit] = std::max(largest[dofs[i].unit], std::abs(ref[static_cast<Eigen::Index>(i)]));
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double e = ref[k] != 0.0 ? (a[k] - ref[k]) / ref[k] : 0.0;
    per[dofs[i].name] = e;
    if (std::abs(ref[k]) >= kSignificantAmplitude * largest[dofs[i].unit] && std::abs(e) > std::abs(worst)) {
      worst = e;
      worst_dof = dofs[i].name;
    }
  }
  return {{"max_relative", worst}, {"max_dof", worst_dof}, {"per_dof", per}};
}

/// One period of every DOF, displacement and velocity: t_s, q_i (unit), q_i' (unit/s).
void write_cycle(Context& ctx, const std::string& name, const std::vector<Dof>& dofs, const Eigen::VectorXd& t,
                 const Eigen::MatrixXd& q, const Eigen::MatrixXd& v) {
  std::vector<std::string> header{"t_s"};
  for (const auto& d : dofs) header.push_back(column(d.name, d.unit));
  for (const auto& d : dofs) header.push_back(column(d.name + "_dot", unit_per_second(d.unit)));
  auto f = ctx.csv(name, header);
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    f << t[k];
    for (Eigen::Index i = 0; i < q.cols(); ++i) f << ',' << q(k, i);
    for (Eigen::Index i = 0; i < v.cols(); ++i) f << ',' << v(k, i);
    f << '\n';
  }
}

void write_cycle(Context& ctx, const std::string& name, const std::vector<Dof>& dofs, const LimitCycleResult& r) {
  write_cycle(ctx, name, dofs, r.times_s, r.displacements, r.velocities);
}

/// The settled RK4 run's last period, integrated once more with fine sampling
/// (the run's own record is decimated): times, q, q'.
struct FinePeriod {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, v;
};

FinePeriod last_period(const Model& model, const SimulationResult& sim, int samples) {
  FinePeriod out;
  const IntegrationResult& r = sim.integration;
  if (!r.cycle_measured || !(r.period_s > 0.0)) return out;
  const StateSpaceSystem system(model.assemble());
  IntegrationOptions o;
  o.method = r.method;
  o.t_end_s = r.period_s;
  o.sample_dt_s = r.period_s / samples;
  o.step_s = o.sample_dt_s / 4.0;  // the simulate() default: 1/800 of the period
  o.stop_when_settled = false;
  o.max_output_points = samples + 2;
  const IntegrationResult one = integrate(system, r.final_state, o);
  const Eigen::Index n = system.dimension() / 2;
  const Eigen::Index rows = std::min<Eigen::Index>(one.sample_states.rows(), samples + 1);
  out.t = one.sample_times.head(rows);
  out.q = one.sample_states.topLeftCorner(rows, n);
  out.v = one.sample_states.block(0, n, rows, n);
  return out;
}

}  // namespace

// ================================================================== options

void ReportOptions::validate() const {
  if (directory.empty()) throw std::invalid_argument("ReportOptions::directory must name the output directory");
  if (!(factor > 1.0 && std::isfinite(factor)))
    throw std::invalid_argument("ReportOptions::factor must be > 1 (cycles above the Hopf point), got " + num(factor));
  for (double p : pressures)
    if (!(p > 0.0 && std::isfinite(p)))
      throw std::invalid_argument("ReportOptions::pressures must be positive (Pa), got " + num(p));
  if (threads < 0) throw std::invalid_argument("ReportOptions::threads must be >= 0, got " + std::to_string(threads));
  if (plot && python.empty()) throw std::invalid_argument("ReportOptions::python must name an interpreter");
}

fs::path find_report_script() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("WHIRL_REPORT_SCRIPT"); env && *env) tried.emplace_back(env);
  for (const auto& dir : data_directories("report")) tried.push_back(dir / "make_report.py");
  for (const auto& p : tried)
    if (fs::exists(p)) return p;
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "" : ", ") + p.string();
  throw EnvironmentError("write_report: cannot find make_report.py (tried: " + list + "; set WHIRL_REPORT_SCRIPT)");
}

void check_report_python(const std::string& python) {
  if (!fs::exists(python))
    throw EnvironmentError(python +
                             " not found; the figures need Python 3 with matplotlib (Debian: apt-get install "
                             "python3-matplotlib)");
  const std::string cmd = "'" + python + "' -c 'import matplotlib, numpy' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0)
    throw EnvironmentError(python +
                             " cannot import matplotlib; install it (Debian: apt-get install python3-matplotlib)");
}

std::string ReportResult::report() const {
  std::ostringstream os;
  os << "report in " << directory.string() << ": " << message << '\n';
  for (const auto& s : stages)
    os << "  " << std::left << std::setw(38) << s.name << std::right << std::setw(15) << to_string(s.status)
       << std::fixed << std::setprecision(1) << std::setw(8) << s.wall_s << " s"
       << (s.status == Status::Converged ? "" : "  " + s.message) << '\n';
  os << "  " << data_files.size() << " data files, " << figures.size() << " figures";
  if (!figures.empty()) os << ", index.html";
  os << std::fixed << std::setprecision(1) << ", " << wall_s << " s\n";
  return os.str();
}

// ================================================================== the report

namespace {

/// What the stages of one report share: the model and options, the context and the summary,
/// and the results that later stages build on.
struct Report {
  const Model& base;
  const ReportOptions& options;
  Context& ctx;
  json& summary;
  const std::string& bp;  ///< the bifurcation parameter
  std::vector<Dof> dofs;
  HopfResult hopf;
  double p0 = 0.0;  ///< the Hopf value (0 where none was found)
  std::optional<LimitCycleResult> hb, pade, poly, pade_h2;
  std::optional<BranchResult> branch;

  [[nodiscard]] bool has(const std::string& p) const { return base.has_parameter(p); }
};

/// The summary's description of the run: model, parameters, DOFs and the paper's published
/// values (for the page to show beside whirl's, never used in a computation).
json summary_header(const Model& base, const ReportOptions& options) {
  json summary;
  summary["model"] = base.name();
  summary["whirl"] = provenance(base);
  summary["model_description"] = base.description();
  summary["fast"] = options.fast;
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  summary["generated"] = buf;
  summary["parameter"] = options.parameter;
  summary["factor"] = options.factor;
  json params = json::object();
  for (const auto& p : base.parameters())
    if (!p.derived) params[p.name] = {{"value", p.value}, {"unit", p.unit}, {"description", p.description}};
  summary["parameters"] = params;
  json dofs = json::array();
  for (const auto& d : base.dofs()) dofs.push_back({{"name", d.name}, {"unit", d.unit}, {"description", d.description}});
  summary["dofs"] = dofs;
  summary["paper"] = {
      {"mu0", 0.41},
      {"frequency_hz", 480.0},
      {"table2", json::array({{{"P_bar", 10}, {"mu0", 0.41}}, {{"P_bar", 15}, {"mu0", 0.33}}, {{"P_bar", 20}, {"mu0", 0.47}}})},
      {"table1",
       {{"H1", json::array({json::array({-0.0005, -0.0004}), json::array({0.4918, -0.4924}), json::array({0.4923, 0.4916}),
                            json::array({0.0, 0.0}), json::array({0.0, 0.0})})},
        {"H2", json::array({json::array({-0.0005, -0.0004}), json::array({0.4927, -0.4933}), json::array({0.4932, 0.4925}),
                            json::array({0.0001, 0.0}), json::array({0.0, 0.0001})})}}}};
  return summary;
}

void hopf_stage(Report& r) {
  r.ctx.run("hopf", [&] {
    HopfOptions ho;
    ho.parameter = r.bp;
    r.hopf = find_hopf(r.base, ho);
    r.summary["hopf"] = summary_json(r.hopf);
    r.summary["hopf"]["command"] = r.ctx.command({"hopf", "--json", "--parameter", r.bp});
    return std::pair{r.hopf.status, r.hopf.message};
  });
  r.p0 = r.hopf.ok() ? r.hopf.critical_value : 0.0;
}

// ---------------------------------------------------------------- Figs 11-12 (background)

/// The reference RK4 run, on the second core while the main thread does the rest.
struct BackgroundSimulation {
  SimulationOptions options;
  json command;
  std::future<std::pair<SimulationResult, FinePeriod>> result;  ///< not valid without a Hopf point
};

/// Start the RK4 run: the longest single computation, which touches no shared state (no FFTW
/// plans). The paper's run: 14 s (2400 periods of the brake's 171 Hz cycle, which settles
/// after about 6 s), stopped once settled. A model with a slower cycle gets
/// kSimulationPeriods periods instead; an explicit --t-end runs to its end (the CLI's rule,
/// no settling stop), so the recorded command reproduces the run.
void start_simulation(const Report& r, BackgroundSimulation& sim) {
  SimulationOptions& so = sim.options;
  so.factor = r.options.factor;
  so.parameter = r.bp;
  so.integration.method = IntegrationMethod::Rk4;
  sim.command = r.ctx.command({"simulate", "--json", "--parameter", r.bp, "--mu-factor", num(r.options.factor), "--method", "rk4"});
  if (!r.hopf.ok()) return;
  if (r.hopf.frequency_hz > 0.0 && kSimulationPeriods / r.hopf.frequency_hz > so.integration.t_end_s) {
    so.integration.t_end_s = kSimulationPeriods / r.hopf.frequency_hz;
    so.integration.stop_when_settled = false;
    sim.command.push_back("--t-end");
    sim.command.push_back(num(so.integration.t_end_s));
  }
  sim.result = std::async(std::launch::async, [&ctx = r.ctx, &base = r.base, o = so, bp = r.bp]() mutable {
    o.integration.progress = [&](double t, double t_end) {
      ctx.progress("simulate (RK4, Figs 11-12)", static_cast<int>(1000 * t / t_end), 1000);
    };
    SimulationResult s = simulate(base, o);
    FinePeriod fine;
    if (s.integration.cycle_measured) {
      Model m = base;
      m.set(bp, s.value);
      fine = last_period(m, s, 512);
    }
    return std::pair{std::move(s), std::move(fine)};
  });
}

// ---------------------------------------------------------------- Figs 3-5

void sweep_stage(Report& r) {
  r.ctx.run("sweep (Figs 3-5)", [&] {
    SweepOptions o;
    o.parameter = r.bp;
    o.from = 0.0;
    o.to = r.hopf.ok() ? std::max(0.8, 2.0 * r.p0) : 0.8;
    o.steps = r.options.fast ? 41 : 161;
    o.progress = [&](int done, int total) { r.ctx.progress("sweep (Figs 3-5)", done, total); };
    const SweepResult s = sweep(r.base, o);
    json j = {{"status", std::string(to_string(s.status))}, {"message", s.message}, {"file", "fig03_05_sweep.csv"},
              {"from", o.from}, {"to", o.to}, {"steps", o.steps},
              {"command", r.ctx.command({"sweep", "--json", "--parameter", r.bp, "--from", num(o.from), "--to",
                                         num(o.to), "--steps", std::to_string(o.steps)})}};
    if (s.status == Status::Converged) {
      const auto [crit, partner] = critical_pair(s);
      auto f = r.ctx.csv("fig03_05_sweep.csv", {column(r.bp, base_unit(r.base, r.bp)), "branch", "role",
                                                "real_part_1_s", "imag_rad_s", "frequency_hz", "dominant_dofs"});
      for (std::size_t k = 0; k < s.values.size(); ++k)
        for (std::size_t b = 0; b < s.branches(); ++b) {
          const auto l = s.eigenvalues[k][b];
          f << s.values[k] << ',' << b + 1 << ',' << (b == crit ? "critical" : b == partner ? "partner" : "other") << ','
            << l.real() << ',' << l.imag() << ',' << hz(l) << ',' << dof_list(s.branch_dofs[b]) << '\n';
        }
      j.update({{"branches", s.branches()}, {"critical_branch", crit + 1}, {"partner_branch", partner + 1},
                {"critical_dofs", s.branch_dofs[crit]}, {"partner_dofs", s.branch_dofs[partner]},
                {"critical_frequency_first_hz", hz(s.eigenvalues.front()[crit])},
                {"partner_frequency_first_hz", hz(s.eigenvalues.front()[partner])}});
    }
    r.summary["sweep"] = j;
    return std::pair{s.status, s.message};
  });
}

// ---------------------------------------------------------------- Figs 6-10

struct MapSpec {
  std::string figure, x, y;
};

/// The map's range of parameter p.
std::pair<double, double> map_range(const Report& r, const std::string& p) {
  const double v = r.base.parameter(p);
  if (p == r.bp) return {0.1, r.hopf.ok() ? std::max(1.0, 2.0 * r.p0) : 1.0};
  if (p == "P") return {5e5, 2.5e6};  // 5 to 25 bar, about the paper's 10-20 bar
  if (p == "alpha") return {0.0, v > 0 ? 4.0 * v : 0.02};
  return {v > 0 ? 0.0 : 2.0 * v, v > 0 ? 2.0 * v : 0.0};
}

/// The map's grid (fig??_map.csv) and boundary (fig??_boundary.csv).
void write_map(Context& ctx, const MapSpec& spec, const StabilityMap& r, const std::string& xc, const std::string& yc) {
  {
    auto f = ctx.csv(spec.figure + "_map.csv", {xc, yc, "max_real_part_1_s", "frequency_hz", "stable"});
    for (std::size_t jy = 0; jy < r.y.size(); ++jy)
      for (std::size_t ix = 0; ix < r.x.size(); ++ix) {
        const auto j = static_cast<Eigen::Index>(jy), i = static_cast<Eigen::Index>(ix);
        const double s = r.max_real_part(j, i);
        f << r.x[ix] << ',' << r.y[jy] << ',' << s << ',' << r.frequency_hz(j, i) << ',' << (s < 0 ? 1 : 0) << '\n';
      }
  }
  auto f = ctx.csv(spec.figure + "_boundary.csv", {"branch", xc, yc, "frequency_hz"});
  for (std::size_t b = 0; b < r.boundary.size(); ++b)
    for (const auto& p : r.boundary[b]) f << b + 1 << ',' << p.x << ',' << p.y << ',' << p.frequency_hz << '\n';
}

/// Panel b: the eigenvalue loci of the coalescing pair along x at three values of y (fig??_loci.csv).
json map_loci(const Report& r, const MapSpec& spec, const Model& m, const MapOptions& o, const std::string& xc,
              const std::string& yc) {
  json loci = json::array();
  auto f = r.ctx.csv(spec.figure + "_loci.csv", {yc, xc, "role", "real_part_1_s", "frequency_hz"});
  const double ybase = m.parameter(spec.y);
  const double ymid = (ybase >= o.y_from && ybase <= o.y_to) ? ybase : 0.5 * (o.y_from + o.y_to);
  for (double yv : {o.y_from, ymid, o.y_to}) {
    Model ml = m;
    ml.set(spec.y, yv);
    SweepOptions so;
    so.parameter = spec.x;
    so.from = o.x_from;
    so.to = o.x_to;
    so.steps = r.options.fast ? 15 : 61;
    const SweepResult sr = sweep(ml, so);
    loci.push_back({{"y", yv}, {"status", std::string(to_string(sr.status))}});
    if (sr.status != Status::Converged) continue;
    const auto [crit, partner] = critical_pair(sr);
    for (std::size_t k = 0; k < sr.values.size(); ++k)
      for (auto [b, role] : {std::pair{crit, "critical"}, std::pair{partner, "partner"}})
        f << yv << ',' << sr.values[k] << ',' << role << ',' << sr.eigenvalues[k][b].real() << ','
          << hz(sr.eigenvalues[k][b]) << '\n';
  }
  return loci;
}

/// The map's entry of summary["maps"], with the parameters it fixed and its loci.
json map_summary(const Report& rep, const MapSpec& spec, const Model& m, const MapOptions& o, const StabilityMap& r,
                 const json& fixed, const json& loci) {
  int stable_points = 0;
  for (Eigen::Index a = 0; a < r.max_real_part.size(); ++a) stable_points += r.max_real_part.data()[a] < 0 ? 1 : 0;
  std::size_t boundary_points = 0;
  double fmin = 1e300, fmax = -1e300;
  for (const auto& b : r.boundary)
    for (const auto& p : b) {
      ++boundary_points;
      fmin = std::min(fmin, p.frequency_hz);
      fmax = std::max(fmax, p.frequency_hz);
    }
  const auto axis = [&](const std::string& name, double from, double to, int steps) {
    return json{{"name", name}, {"unit", base_unit(rep.base, name)}, {"from", from}, {"to", to},
                {"steps", steps}, {"base", m.parameter(name)}};
  };
  return {{"figure", spec.figure},
          {"status", std::string(to_string(r.status))},
          {"message", r.message},
          {"x", axis(spec.x, o.x_from, o.x_to, o.x_steps)},
          {"y", axis(spec.y, o.y_from, o.y_to, o.y_steps)},
          {"fixed", fixed},
          {"file", spec.figure + "_map.csv"},
          {"boundary_file", spec.figure + "_boundary.csv"},
          {"loci_file", spec.figure + "_loci.csv"},
          {"loci", loci},
          {"stable_fraction", static_cast<double>(stable_points) / static_cast<double>(r.max_real_part.size())},
          {"boundary_branches", r.boundary.size()},
          {"boundary_points", boundary_points},
          {"boundary_frequency_hz", boundary_points ? json::array({fmin, fmax}) : json()},
          {"failed_points", r.failed_points},
          {"wall_s", r.wall_s}};
}

void map_stage(Report& r, const MapSpec& spec) {
  const std::string stage = "map (" + spec.x + ", " + spec.y + ")";
  r.ctx.run(stage, [&]() -> std::pair<Status, std::string> {
    Model m = r.base;
    json fixed = json::object();
    json command = r.ctx.command({"map", "--json", "--x", spec.x, "--y", spec.y});
    if (spec.x != r.bp && spec.y != r.bp) {
      // Maps without the friction coefficient: at factor * mu0, where the base point is unstable.
      if (!r.hopf.ok()) return {r.hopf.status, "no Hopf point to place the map at: " + r.hopf.message};
      m.set(r.bp, r.options.factor * r.p0);
      fixed[r.bp] = r.options.factor * r.p0;
    }
    MapOptions o;
    o.x_parameter = spec.x;
    o.y_parameter = spec.y;
    std::tie(o.x_from, o.x_to) = map_range(r, spec.x);
    std::tie(o.y_from, o.y_to) = map_range(r, spec.y);
    o.x_steps = o.y_steps = r.options.fast ? 9 : 81;
    o.threads = r.options.threads;
    o.progress = [&](int done, int total) { r.ctx.progress(stage, done, total); };
    for (const auto& s : std::vector<std::string>{"--x-from", num(o.x_from), "--x-to", num(o.x_to), "--y-from",
                                                  num(o.y_from), "--y-to", num(o.y_to), "--x-steps",
                                                  std::to_string(o.x_steps), "--y-steps", std::to_string(o.y_steps)})
      command.push_back(s);
    for (auto& [k, v] : fixed.items()) {
      command.push_back("--set");
      command.push_back(k + "=" + num(v.get<double>()));
    }
    const StabilityMap map = stability_map(m, o);
    const std::string xc = column(spec.x, base_unit(r.base, spec.x)), yc = column(spec.y, base_unit(r.base, spec.y));
    write_map(r.ctx, spec, map, xc, yc);
    json j = map_summary(r, spec, m, o, map, fixed, map_loci(r, spec, m, o, xc, yc));
    j["command"] = command;
    r.summary["maps"].push_back(j);
    return {map.status, map.message};
  });
}

void map_stages(Report& r) {
  r.summary["maps"] = json::array();
  for (const MapSpec& spec : std::vector<MapSpec>{{"fig06", r.bp, "P"}, {"fig07", r.bp, "alpha"}, {"fig08", "P", "alpha"},
                                                  {"fig09", r.bp, "K2"}, {"fig10", "P", "K2"}})
    if (r.has(spec.x) && r.has(spec.y)) map_stage(r, spec);
}

// ---------------------------------------------------------------- cycles at factor * p0, Table 1

void cycle_stage(Report& r, const std::string& name, std::optional<LimitCycleResult>& out, LimitCycleOptions o,
                 const std::vector<std::string>& extra, const std::string& file) {
  r.ctx.run(name, [&]() -> std::pair<Status, std::string> {
    o.parameter = r.bp;
    o.factor = r.options.factor;
    o.hopf = r.hopf;
    std::vector<std::string> args{"limit-cycle", "--json", "--parameter", r.bp, "--mu-factor", num(r.options.factor)};
    args.insert(args.end(), extra.begin(), extra.end());
    out = compute_limit_cycle(r.base, o);
    r.summary["cycles"][file] = summary_json(*out);
    r.summary["cycles"][file]["command"] = r.ctx.command(args);
    if (out->ok()) {
      write_cycle(r.ctx, "cycle_" + file + ".csv", r.dofs, *out);
      r.summary["cycles"][file]["file"] = "cycle_" + file + ".csv";
    }
    return {out->status, out->message};
  });
}

void cycle_stages(Report& r) {
  r.summary["cycles"] = json::object();
  if (!r.hopf.ok()) return;
  LimitCycleOptions o;
  o.method = LimitCycleMethod::HarmonicBalance;
  cycle_stage(r, "limit cycle: full HB", r.hb, o, {}, "hb");
  o.method = LimitCycleMethod::Reduced;
  cycle_stage(r, "limit cycle: m=2 Pade [3/2] H=1", r.pade, o, {"--method", "reduced"}, "reduced_pade");
  LimitCycleOptions op = o;
  op.pade.reset();
  cycle_stage(r, "limit cycle: m=2 polynomial", r.poly, op, {"--method", "reduced", "--pade", "none"}, "reduced_poly");
  LimitCycleOptions o2 = o;
  o2.harmonics = 2;
  cycle_stage(r, "limit cycle: m=2 Pade [3/2] H=2", r.pade_h2, o2, {"--method", "reduced", "--harmonics", "2"},
              "reduced_pade_h2");
}

/// Table 1: the reduced coefficients V_k, [a0, a1, b1, a2, b2] of vc1 = Re + i Im, and of vc2 = conj(vc1).
void table1(Report& r) {
  if (!(r.pade && r.pade->ok() && r.pade_h2 && r.pade_h2->ok())) return;
  auto f = r.ctx.csv("table1.csv", {"harmonics", "vector", "vc1_re", "vc1_im", "vc2_re", "vc2_im"});
  json t = json::object();
  for (const LimitCycleResult* c : {&*r.pade, &*r.pade_h2}) {
    json rows = json::array();
    const Eigen::MatrixXd& v = c->reduced_coefficients;
    for (Eigen::Index k = 0; k < v.cols(); ++k) {
      f << c->harmonics << ",V" << k << ',' << v(0, k) << ',' << v(1, k) << ',' << v(0, k) << ',' << -v(1, k) << '\n';
      rows.push_back(json::array({v(0, k), v(1, k)}));
    }
    t["H" + std::to_string(c->harmonics)] = rows;
  }
  t["file"] = "table1.csv";
  r.summary["table1"] = t;
}

// ---------------------------------------------------------------- Figs 21-22, Table 2

void write_table2(Report& r, const StudyResult& s) {
  auto t2 = r.ctx.csv("table2.csv", {"P_Pa", "P_bar", r.bp + "0", "frequency_hz", "transversality_1_s"});
  for (const auto& p : s.points) {
    if (!p.hopf.ok()) continue;
    t2 << p.value << ',' << p.value / kPaPerBar << ',' << p.hopf.critical_value << ',' << p.hopf.frequency_hz << ','
       << p.hopf.transversality << '\n';
  }
}

/// Where the polynomial cycle separates, the same cycle with the unilateral law
/// (models with a parameter 'unilateral'); nullopt otherwise.
std::optional<LimitCycleResult> unilateral_twin(const Model& m, const LimitCycleResult& polynomial,
                                                const LimitCycleOptions& o) {
  if (!polynomial.ok() || !polynomial.diagnostics.contact_lost || !m.has_parameter("unilateral")) return std::nullopt;
  Model u = m;
  u.set("unilateral", 1.0);
  return compute_limit_cycle(u, o);
}

/// The study's point p in the summary; its cycles' amplitudes and periods to `amp` and `cyc`.
json study_point(Report& r, const StudyPoint& p, const LimitCycleOptions& cycle, std::ofstream& amp, std::ofstream& cyc) {
  json pj = {{"P_Pa", p.value}, {"hopf_status", std::string(to_string(p.hopf.status))}};
  if (p.hopf.ok())
    pj.update({{"critical_value", p.hopf.critical_value}, {"frequency_hz", p.hopf.frequency_hz},
               {"command", r.ctx.command({"hopf", "--json", "--parameter", r.bp, "--set", "P=" + num(p.value)})}});
  else
    pj["message"] = p.hopf.message;
  std::optional<LimitCycleResult> twin;
  if (!r.options.fast && p.cycle) {
    Model at = r.base;
    at.set("P", p.value);
    LimitCycleOptions uo = cycle;
    uo.hopf = p.hopf;
    twin = unilateral_twin(at, *p.cycle, uo);
  }
  for (auto [c, name] : {std::pair{&p.cycle, "hb"}, std::pair{&p.reduced, "reduced_pade"},
                         std::pair{static_cast<const std::optional<LimitCycleResult>*>(&twin), "hb_unilateral"}}) {
    if (!c->has_value()) continue;
    const LimitCycleResult& lc = **c;
    pj[name] = summary_json(lc);
    if (!lc.ok()) continue;
    amp << p.value << ',' << name;
    for (Eigen::Index i = 0; i < lc.half_peak_to_peak.size(); ++i) amp << ',' << lc.half_peak_to_peak[i];
    amp << '\n';
    for (Eigen::Index k = 0; k < lc.times_s.size(); ++k) {
      cyc << p.value << ',' << name << ',' << lc.times_s[k];
      for (Eigen::Index i = 0; i < lc.displacements.cols(); ++i) cyc << ',' << lc.displacements(k, i);
      for (Eigen::Index i = 0; i < lc.velocities.cols(); ++i) cyc << ',' << lc.velocities(k, i);
      cyc << '\n';
    }
  }
  if (p.cycle && p.cycle->ok() && p.reduced && p.reduced->ok())
    pj["reduced_vs_hb"] = amplitude_errors(r.dofs, p.reduced->half_peak_to_peak, p.cycle->half_peak_to_peak);
  return pj;
}

/// The study stage's outcome. A missing cycle above a subcritical Hopf point is a result (no
/// small stable cycle), shown on the page; any other missing Hopf point or cycle fails the
/// stage, so that the index and the summary list it instead of "every stage converged".
std::pair<Status, std::string> study_outcome(const StudyResult& s) {
  Status status = Status::Converged;
  int cycles_missing = 0, cycles_failed = 0;
  for (const auto& p : s.points) {
    if (!p.hopf.ok() && status == Status::Converged) status = p.hopf.status;
    if (!p.cycle || p.cycle->ok()) continue;
    ++cycles_missing;
    if (p.cycle->criticality == "subcritical") continue;
    ++cycles_failed;
    if (status == Status::Converged) status = p.cycle->status;
  }
  if (status == Status::Converged)
    return {status, "Hopf point at every value of P" +
                        (cycles_missing ? "; no full-HB cycle at " + std::to_string(cycles_missing) +
                                              " of them, a subcritical Hopf point (see each point)"
                                        : std::string())};
  if (cycles_failed)
    return {status, "no full-HB cycle at " + std::to_string(cycles_failed) + " of " + std::to_string(s.points.size()) +
                        " values of P (see each point); " + s.message};
  return {status, s.message};
}

void pressure_study_stage(Report& r) {
  if (!r.has("P") || r.bp == "P" || r.options.pressures.empty()) return;
  const std::string stage = "study over P (Figs 21-22, Table 2)";
  r.ctx.run(stage, [&]() -> std::pair<Status, std::string> {
    StudyOptions o;
    o.parameter = "P";
    o.values = r.options.pressures;
    o.cycle.parameter = r.bp;
    o.cycle.factor = r.options.factor;
    o.limit_cycles = true;
    o.reduced_too = true;
    o.progress = [&](int done, int total) { r.ctx.progress(stage, done, total); };
    std::string values;
    for (double v : o.values) values += (values.empty() ? "" : ",") + num(v);
    const StudyResult s = run_study(r.base, o);
    write_table2(r, s);
    std::vector<std::string> header{"P_Pa", "method"};
    for (const auto& d : r.dofs) header.push_back(column(d.name, d.unit));
    auto amp = r.ctx.csv("fig21_22_amplitudes.csv", header);
    std::vector<std::string> ch{"P_Pa", "method", "t_s"};
    for (const auto& d : r.dofs) ch.push_back(column(d.name, d.unit));
    for (const auto& d : r.dofs) ch.push_back(column(d.name + "_dot", unit_per_second(d.unit)));
    auto cyc = r.ctx.csv("fig21_22_cycles.csv", ch);
    json pts = json::array();
    for (const auto& p : s.points) pts.push_back(study_point(r, p, o.cycle, amp, cyc));
    r.summary["study"] = {{"status", std::string(to_string(s.status))}, {"message", s.message}, {"points", pts},
                          {"table2_file", "table2.csv"}, {"amplitudes_file", "fig21_22_amplitudes.csv"},
                          {"cycles_file", "fig21_22_cycles.csv"},
                          {"command", r.ctx.command({"study", "--json", "--parameter", "P", "--values", values,
                                                     "--bifurcation-parameter", r.bp, "--mu-factor",
                                                     num(r.options.factor)})}};
    return study_outcome(s);
  });
}

/// The fold-of-cycles stage (fig23): the Hopf curve of bp along P with its first
/// Lyapunov coefficient, the generalised Hopf point and the fold of cycles past it.
void nonlinear_boundary_stage(Report& rep) {
  if (!rep.has("P") || rep.bp == "P") return;
  Context& ctx = rep.ctx;
  const std::string& bp = rep.bp;
  ctx.run("fold of cycles (" + bp + ", P)", [&]() -> std::pair<Status, std::string> {
    FoldOfCyclesOptions o;
    o.parameter = bp;
    o.along = "P";
    o.from = 5e5;
    o.to = 3e6;
    o.progress = [&](double q, double) {
      ctx.progress("fold of cycles (" + bp + ", P)", static_cast<int>(1000 * (q - o.from) / (o.to - o.from)), 1000);
    };
    const FoldOfCyclesResult r = fold_of_cycles(rep.base, o);
    {
      auto f = ctx.csv("fig23_hopf_curve.csv", {"P_Pa", bp + "0", "frequency_hz", "lyapunov_coefficient", "status"});
      if (r.hopf_curve)
        for (const auto& p : r.hopf_curve->points) {
          f << p.along << ',';
          if (p.lyapunov) f << p.critical_value << ',' << p.frequency_hz << ',' << p.lyapunov->l1;
          else f << ",,";
          f << ',' << to_string(p.status) << '\n';
        }
    }
    auto f = ctx.csv("fig23_fold_of_cycles.csv", {"P_Pa", bp, "frequency_hz", "max_half_peak_to_peak"});
    for (const auto& p : r.points)
      f << p.along << ',' << p.value << ',' << p.frequency_hz << ','
        << (p.half_peak_to_peak.size() ? p.half_peak_to_peak.maxCoeff() : std::nan("")) << '\n';
    json gh = json::array();
    if (r.hopf_curve)
      for (const auto& g : r.hopf_curve->generalized_hopf)
        gh.push_back({{"P_Pa", g.along}, {"critical_value", g.critical_value}, {"frequency_hz", g.frequency_hz}});
    rep.summary["fold_of_cycles"] = {{"status", std::string(to_string(r.status))}, {"message", r.message},
                                     {"hopf_curve_file", "fig23_hopf_curve.csv"}, {"file", "fig23_fold_of_cycles.csv"},
                                     {"generalized_hopf", gh}, {"harmonics", r.harmonics},
                                     {"command", ctx.command({"map", "--json", "--x", bp, "--y", "P", "--y-from", "5e5",
                                                              "--y-to", "3e6", "--nonlinear"})}};
    // No fold because the Hopf point is supercritical throughout is a result, not a failure.
    return {r.status == Status::NotFound && r.points.empty() ? Status::Converged : r.status, r.message};
  });
}

// ---------------------------------------------------------------- the branch

void write_branch(Report& r, const BranchResult& b) {
  std::vector<std::string> header{r.bp, r.bp + "_over_" + r.bp + "0", "frequency_hz", "stable",
                                  "max_nontrivial_floquet_modulus"};
  for (const auto& d : r.dofs) header.push_back(column(d.name, d.unit));
  auto f = r.ctx.csv("branch.csv", header);
  for (const auto& pt : b.points) {
    double mmax = 0.0;
    for (Eigen::Index k = 0; k < pt.floquet_moduli.size(); ++k)
      if (k != pt.trivial_index) mmax = std::max(mmax, pt.floquet_moduli[k]);
    f << pt.value << ',' << pt.value / r.p0 << ',' << pt.frequency_hz << ',' << (pt.stable ? 1 : 0) << ','
      << (pt.floquet_computed ? mmax : std::nan(""));
    for (Eigen::Index i = 0; i < pt.half_peak_to_peak.size(); ++i) f << ',' << pt.half_peak_to_peak[i];
    f << '\n';
  }
}

json branch_summary(const Report& r, const BranchResult& b, double to_factor) {
  json bif = json::array();
  for (const auto& x : b.bifurcations)
    bif.push_back({{"type", x.type}, {"value", x.value}, {"factor", x.value / r.p0}, {"frequency_hz", x.frequency_hz},
                   {"located", x.located}});
  json checks = json::array();
  for (const auto& c : b.checks) {
    json cj = {{"value", c.value}, {"factor", c.value / r.p0}, {"status", std::string(to_string(c.status))},
               {"message", c.message}, {"max_relative_difference", c.max_relative_difference},
               {"branch_frequency_hz", c.branch_frequency_hz}, {"integration_frequency_hz", c.integration_frequency_hz},
               {"branch_half_peak_to_peak", by_dof(b.dof_names, c.branch_half_peak_to_peak)},
               {"integration_half_peak_to_peak", by_dof(b.dof_names, c.integration_half_peak_to_peak)}};
    if (c.reduced_half_peak_to_peak) cj["reduced_max_relative_difference"] = c.reduced_max_relative_difference;
    checks.push_back(cj);
  }
  std::size_t stable = 0;
  for (const auto& pt : b.points) stable += pt.stable ? 1 : 0;
  return {{"status", std::string(to_string(b.status))}, {"message", b.message}, {"file", "branch.csv"},
          {"points", b.points.size()}, {"stable_points", stable}, {"harmonics", b.harmonics},
          {"to_factor", to_factor}, {"critical_value", b.critical_value},
          {"max_trivial_error", b.max_trivial_error}, {"bifurcations", bif}, {"checks", checks},
          {"total_s", b.timings_s.count("total_s") ? b.timings_s.at("total_s") : 0.0}};
}

void branch_stage(Report& r) {
  if (!r.hopf.ok() || !r.options.branch) return;
  const bool fast = r.options.fast;
  const double to_factor = fast ? 1.12 : 1.5;
  r.ctx.run("limit-cycle branch", [&]() -> std::pair<Status, std::string> {
    ContinuationOptions o;
    o.parameter = r.bp;
    o.to_factor = to_factor;
    o.check_factors = fast ? std::vector<double>{} : std::vector<double>{r.options.factor};
    o.compare_reduced = !fast;
    if (fast) o.max_points = 60;
    o.progress = [&](const BranchPoint& pt) {
      r.ctx.progress("limit-cycle branch", static_cast<int>(1000 * (pt.value / r.p0 - 1.0) / (to_factor - 1.0)), 1000);
    };
    r.branch = continue_limit_cycle(r.base, o);
    write_branch(r, *r.branch);
    r.summary["branch"] = branch_summary(r, *r.branch, to_factor);
    return {r.branch->status, r.branch->message};
  });
}

/// The reduced chain (and, without a branch, the full HB) at several multiples of p0.
void reduced_chain_stage(Report& r) {
  if (!r.hopf.ok()) return;
  const std::vector<double> factors =
      r.options.fast ? std::vector<double>{1.02, 1.1} : std::vector<double>{1.01, 1.02, 1.05, 1.1, 1.15, 1.2, 1.3};
  r.ctx.run("reduced chain vs mu", [&]() -> std::pair<Status, std::string> {
    std::vector<std::string> header{"factor", r.bp, "variant", "status", "frequency_hz", "invariance_residual"};
    for (const auto& d : r.dofs) header.push_back(column(d.name, d.unit));
    auto f = r.ctx.csv("branch_reduced.csv", header);
    const bool with_hb = !(r.branch && !r.branch->points.empty());
    int done = 0;
    json list = json::array();
    for (double fac : factors) {
      std::vector<std::pair<std::string, LimitCycleOptions>> variants;
      LimitCycleOptions o;
      o.parameter = r.bp;
      o.factor = fac;
      o.hopf = r.hopf;
      o.method = LimitCycleMethod::Reduced;
      variants.emplace_back("reduced_pade", o);
      o.pade.reset();
      variants.emplace_back("reduced_poly", o);
      if (with_hb) {
        LimitCycleOptions h;
        h.parameter = r.bp;
        h.factor = fac;
        h.hopf = r.hopf;
        variants.emplace_back("hb", h);
      }
      for (auto& [name, vo] : variants) {
        const LimitCycleResult c = compute_limit_cycle(r.base, vo);
        f << fac << ',' << c.value << ',' << name << ',' << to_string(c.status) << ',' << c.frequency_hz << ','
          << c.diagnostics.invariance_residual;
        for (std::size_t i = 0; i < r.dofs.size(); ++i)
          f << ',' << (c.ok() ? c.half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan(""));
        f << '\n';
        list.push_back({{"factor", fac}, {"variant", name}, {"status", std::string(to_string(c.status))}});
      }
      r.ctx.progress("reduced chain vs mu", ++done, static_cast<int>(factors.size()));
    }
    r.summary["branch_reduced"] = {{"file", "branch_reduced.csv"}, {"factors", factors}, {"with_hb", with_hb}, {"runs", list}};
    return {Status::Converged, "reduced chain at " + std::to_string(factors.size()) + " multiples of " + r.bp + "0"};
  });
}

// ---------------------------------------------------------------- Figs 11-15, 17-20: join the simulation

/// Time history of the DOFs of Figs 11-12 (xs, xr on the brake; the first two otherwise).
void write_time_history(Report& r, const SimulationResult& sim) {
  std::vector<Eigen::Index> shown;
  for (const char* n : {"xs", "xr"})
    for (std::size_t i = 0; i < r.dofs.size(); ++i)
      if (r.dofs[i].name == n) shown.push_back(static_cast<Eigen::Index>(i));
  if (shown.empty())
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(2, static_cast<Eigen::Index>(r.dofs.size())); ++i)
      shown.push_back(i);
  std::vector<std::string> header{"t_s"};
  for (auto i : shown) header.push_back(column(r.dofs[i].name, r.dofs[i].unit));
  auto f = r.ctx.csv("fig11_12_time_history.csv", header);
  const auto& I = sim.integration;
  for (Eigen::Index k = 0; k < I.sample_times.size(); ++k) {
    f << I.sample_times[k];
    for (auto i : shown) f << ',' << I.sample_states(k, i);
    f << '\n';
  }
}

/// The envelope of the run's reference DOF; returns that DOF's name.
std::string write_envelope(Report& r, const SimulationResult& sim) {
  const Eigen::Index k = sim.integration.reference_component;
  const bool known = k >= 0 && k < static_cast<Eigen::Index>(r.dofs.size());
  const std::string ref = known ? r.dofs[k].name : "reference", unit = known ? r.dofs[k].unit : "-";
  auto f = r.ctx.csv("fig11_12_envelope.csv", {"t_s", column(ref + "_half_peak_to_peak", unit)});
  for (std::size_t i = 0; i < sim.integration.envelope_times_s.size(); ++i)
    f << sim.integration.envelope_times_s[i] << ',' << sim.integration.envelope_amplitude[i] << '\n';
  return ref;
}

/// Amplitude and frequency errors of every method against the two references.
json method_errors(const Report& r, const SimulationResult& sim) {
  json errors = json::object();
  const auto add = [&](const std::string& name, const std::optional<LimitCycleResult>& c) {
    if (!c || !c->ok()) return;
    json e = json::object();
    if (sim.half_peak_to_peak.size()) {
      e["vs_integration"] = amplitude_errors(r.dofs, c->half_peak_to_peak, sim.half_peak_to_peak);
      e["frequency_vs_integration"] = sim.frequency_hz > 0 ? (c->frequency_hz - sim.frequency_hz) / sim.frequency_hz : 0.0;
    }
    if (r.hb && r.hb->ok() && name != "hb") {
      e["vs_hb"] = amplitude_errors(r.dofs, c->half_peak_to_peak, r.hb->half_peak_to_peak);
      e["frequency_vs_hb"] = (c->frequency_hz - r.hb->frequency_hz) / r.hb->frequency_hz;
    }
    errors[name] = e;
  };
  add("hb", r.hb);
  add("reduced_pade", r.pade);
  add("reduced_poly", r.poly);
  add("reduced_pade_h2", r.pade_h2);
  return errors;
}

/// Figs 13-20: every method's half peak-to-peak amplitude of each DOF.
void write_amplitudes(Report& r, const SimulationResult& sim) {
  auto f = r.ctx.csv("fig13_20_amplitudes.csv", {"dof", "unit", "integration", "hb", "reduced_poly", "reduced_pade"});
  const auto val = [](const std::optional<LimitCycleResult>& c, std::size_t i) {
    return c && c->ok() ? c->half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan("");
  };
  for (std::size_t i = 0; i < r.dofs.size(); ++i)
    f << r.dofs[i].name << ',' << r.dofs[i].unit << ','
      << (sim.half_peak_to_peak.size() ? sim.half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan("")) << ','
      << val(r.hb, i) << ',' << val(r.poly, i) << ',' << val(r.pade, i) << '\n';
  r.summary["amplitudes_file"] = "fig13_20_amplitudes.csv";
}

void simulation_stage(Report& r, BackgroundSimulation& background) {
  if (!background.result.valid()) return;
  r.ctx.run("simulate (RK4, Figs 11-12)", [&]() -> std::pair<Status, std::string> {
    // Named members, not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const auto joined = background.result.get();
    const SimulationResult& sim = joined.first;
    const FinePeriod& fine = joined.second;
    json j = {{"status", std::string(to_string(sim.status))}, {"message", sim.message}, {"command", background.command},
              {"method", "rk4"}, {"settled", sim.settled}, {"value", sim.value},
              {"critical_value", sim.critical_value ? json(*sim.critical_value) : json()},
              {"frequency_hz", sim.frequency_hz}, {"t_final_s", sim.integration.t_final_s},
              {"t_end_s", background.options.integration.t_end_s}, {"steps", sim.integration.steps},
              {"wall_s", sim.integration.wall_s}, {"linear_growth_rate_per_s", sim.linear_growth_rate_per_s},
              {"growth_rate_per_s", sim.growth_rate_per_s ? json(*sim.growth_rate_per_s) : json()},
              {"min_contact_stress_pa", sim.min_contact_stress_pa},
              {"static_contact_stress_pa", sim.static_contact_stress_pa}, {"contact_lost", sim.contact_lost}};
    if (sim.half_peak_to_peak.size()) {
      j["half_peak_to_peak"] = by_dof(sim.dof_names, sim.half_peak_to_peak);
      j["mean_offset"] = by_dof(sim.dof_names, sim.mean_offset);
    }
    write_time_history(r, sim);
    j["envelope_dof"] = write_envelope(r, sim);
    j["time_history_file"] = "fig11_12_time_history.csv";
    j["envelope_file"] = "fig11_12_envelope.csv";
    if (fine.t.size()) {
      write_cycle(r.ctx, "cycle_integration.csv", r.dofs, fine.t, fine.q, fine.v);
      j["cycle_file"] = "cycle_integration.csv";
    }
    r.summary["errors"] = method_errors(r, sim);
    write_amplitudes(r, sim);
    r.summary["simulation"] = j;
    return {sim.status, sim.message};
  });
}

// ---------------------------------------------------------------- summary, figures

/// The output directory, created, and the plotting script (checked before any computation).
fs::path prepare(const ReportOptions& options) {
  fs::path script;
  if (options.plot) {
    script = options.script.empty() ? find_report_script() : fs::path(options.script);
    if (!fs::exists(script)) throw EnvironmentError("write_report: no plotting script at '" + script.string() + "'");
    check_report_python(options.python);
  }
  std::error_code ec;
  fs::create_directories(options.directory, ec);
  if (ec || !fs::is_directory(options.directory))
    throw EnvironmentError("write_report: cannot create the directory '" + options.directory + "'");
  return script;
}

/// Write summary.json; the report's status is that of its first stage that did not converge.
ReportResult write_summary(Report& r, Clock::time_point t_start) {
  ReportResult out;
  out.directory = r.options.directory;
  out.stages = r.ctx.stages();
  json stages = json::array();
  for (const auto& s : out.stages) stages.push_back(to_json(s));
  r.summary["stages"] = stages;
  r.summary["data_wall_s"] = seconds_since(t_start);
  r.summary["data_files"] = r.ctx.files();
  const fs::path file = out.directory / "summary.json";
  std::ofstream f(file);
  if (!f) throw EnvironmentError("write_report: cannot write '" + file.string() + "'");
  f << r.summary.dump(1) << '\n';
  out.data_files = r.ctx.files();
  out.data_files.push_back("summary.json");
  out.status = Status::Converged;
  for (const auto& s : out.stages)
    if (s.status != Status::Converged) {
      out.status = s.status;
      out.message = "stage '" + s.name + "' ended " + std::string(to_string(s.status)) + ": " + s.message;
      break;
    }
  return out;
}

/// Run the plotting script on the directory; the figures it drew into `out`.
void draw_figures(Context& ctx, const ReportOptions& options, const fs::path& script, ReportResult& out) {
  ctx.progress("figures (matplotlib)", 0, 1);
  const std::string& dir = options.directory;
  const std::string cmd = "'" + options.python + "' '" + script.string() + "' '" + dir + "'" +
                          (options.quiet ? " --quiet" : "");
  // Whatever the script prints goes to stderr: stdout carries only the caller's output (one JSON object).
  const int rc = std::system((cmd + " 1>&2").c_str());
  ctx.progress("figures (matplotlib)", 1, 1);
  if (rc != 0)
    throw EnvironmentError("the plotting script failed (" + cmd + ", exit status " + std::to_string(rc) +
                           "); the data files are in " + dir);
  for (const auto& e : fs::directory_iterator(options.directory))
    if (e.path().extension() == ".png") out.figures.push_back(e.path().filename().string());
  std::sort(out.figures.begin(), out.figures.end());
}

}  // namespace

ReportResult write_report(const Model& base, const ReportOptions& options) {
  options.validate();
  const auto t_start = Clock::now();
  const fs::path script = prepare(options);
  (void)base.parameter(options.parameter);  // throws std::invalid_argument naming an unknown parameter
  Context ctx(options.directory, options);
  json summary = summary_header(base, options);
  Report r{base, options, ctx, summary, options.parameter, base.dofs(), {}, 0.0, {}, {}, {}, {}, {}};
  hopf_stage(r);
  BackgroundSimulation simulation;
  start_simulation(r, simulation);
  sweep_stage(r);
  map_stages(r);
  cycle_stages(r);
  table1(r);
  pressure_study_stage(r);
  nonlinear_boundary_stage(r);
  branch_stage(r);
  reduced_chain_stage(r);
  simulation_stage(r, simulation);
  ReportResult out = write_summary(r, t_start);
  if (options.plot) draw_figures(ctx, options, script, out);
  if (out.status == Status::Converged)
    out.message = "every stage converged" + std::string(options.plot ? "; figures and index.html drawn" : "");
  out.wall_s = seconds_since(t_start);
  return out;
}

}  // namespace whirl
