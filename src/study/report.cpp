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

/// The fold-of-cycles stage (fig23): the Hopf curve of bp along P with its first
/// Lyapunov coefficient, the generalised Hopf point and the fold of cycles past it.
void nonlinear_boundary_stage(Context& ctx, json& summary, const Model& base, const std::string& bp) {
  ctx.run("fold of cycles (" + bp + ", P)", [&]() -> std::pair<Status, std::string> {
    FoldOfCyclesOptions o;
    o.parameter = bp;
    o.along = "P";
    o.from = 5e5;
    o.to = 3e6;
    o.progress = [&](double q, double) {
      ctx.progress("fold of cycles (" + bp + ", P)", static_cast<int>(1000 * (q - o.from) / (o.to - o.from)), 1000);
    };
    const FoldOfCyclesResult r = fold_of_cycles(base, o);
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
    summary["fold_of_cycles"] = {{"status", std::string(to_string(r.status))}, {"message", r.message},
                                 {"hopf_curve_file", "fig23_hopf_curve.csv"}, {"file", "fig23_fold_of_cycles.csv"},
                                 {"generalized_hopf", gh}, {"harmonics", r.harmonics},
                                 {"command", ctx.command({"map", "--json", "--x", bp, "--y", "P", "--y-from", "5e5",
                                                          "--y-to", "3e6", "--nonlinear"})}};
    // No fold because the Hopf point is supercritical throughout is a result, not a failure.
    return {r.status == Status::NotFound && r.points.empty() ? Status::Converged : r.status, r.message};
  });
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

ReportResult write_report(const Model& base, const ReportOptions& options) {
  options.validate();
  const auto t_start = Clock::now();
  const fs::path dir = options.directory;
  fs::path script;
  if (options.plot) {
    script = options.script.empty() ? find_report_script() : fs::path(options.script);
    if (!fs::exists(script)) throw EnvironmentError("write_report: no plotting script at '" + script.string() + "'");
    check_report_python(options.python);
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw EnvironmentError("write_report: cannot create the directory '" + dir.string() + "'");

  const bool fast = options.fast;
  const std::string& bp = options.parameter;
  (void)base.parameter(bp);  // throws std::invalid_argument naming an unknown parameter
  Context ctx(dir, options);
  const std::vector<Dof> dofs = base.dofs();
  std::vector<std::string> dof_names;
  for (const auto& d : dofs) dof_names.push_back(d.name);
  const auto has = [&](const std::string& p) { return base.has_parameter(p); };

  json summary;
  summary["model"] = base.name();
  summary["whirl"] = provenance(base);
  summary["model_description"] = base.description();
  summary["fast"] = fast;
  {
    const std::time_t now = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    summary["generated"] = buf;
  }
  summary["parameter"] = bp;
  summary["factor"] = options.factor;
  json params = json::object();
  for (const auto& p : base.parameters())
    if (!p.derived) params[p.name] = {{"value", p.value}, {"unit", p.unit}, {"description", p.description}};
  summary["parameters"] = params;
  json dofs_j = json::array();
  for (const auto& d : dofs) dofs_j.push_back({{"name", d.name}, {"unit", d.unit}, {"description", d.description}});
  summary["dofs"] = dofs_j;
  // The paper's published values, for the page to show beside whirl's (never used in a computation).
  summary["paper"] = {
      {"mu0", 0.41},
      {"frequency_hz", 480.0},
      {"table2", json::array({{{"P_bar", 10}, {"mu0", 0.41}}, {{"P_bar", 15}, {"mu0", 0.33}}, {{"P_bar", 20}, {"mu0", 0.47}}})},
      {"table1",
       {{"H1", json::array({json::array({-0.0005, -0.0004}), json::array({0.4918, -0.4924}), json::array({0.4923, 0.4916}),
                            json::array({0.0, 0.0}), json::array({0.0, 0.0})})},
        {"H2", json::array({json::array({-0.0005, -0.0004}), json::array({0.4927, -0.4933}), json::array({0.4932, 0.4925}),
                            json::array({0.0001, 0.0}), json::array({0.0, 0.0001})})}}}};

  // ---------------------------------------------------------------- Hopf point
  HopfResult hopf;
  ctx.run("hopf", [&] {
    HopfOptions ho;
    ho.parameter = bp;
    hopf = find_hopf(base, ho);
    summary["hopf"] = summary_json(hopf);
    summary["hopf"]["command"] = ctx.command({"hopf", "--json", "--parameter", bp});
    return std::pair{hopf.status, hopf.message};
  });
  const double p0 = hopf.ok() ? hopf.critical_value : 0.0;

  // ---------------------------------------------------------------- Figs 11-12 (background)
  // The RK4 run is the longest single computation and touches no shared state
  // (no FFTW plans): it runs on the second core while the main thread does the rest.
  SimulationOptions so;
  so.factor = options.factor;
  so.parameter = bp;
  so.integration.method = IntegrationMethod::Rk4;
  json sim_command = ctx.command({"simulate", "--json", "--parameter", bp, "--mu-factor", num(options.factor), "--method", "rk4"});
  // The paper's run: 14 s (2400 periods of the brake's 171 Hz cycle, which settles
  // after about 6 s), stopped once settled. A model with a slower cycle gets
  // kSimulationPeriods periods instead; an explicit --t-end runs to its end (the
  // CLI's rule, no settling stop), so the recorded command reproduces the run.
  if (hopf.ok() && hopf.frequency_hz > 0.0) {
    const double t_end = kSimulationPeriods / hopf.frequency_hz;
    if (t_end > so.integration.t_end_s) {
      so.integration.t_end_s = t_end;
      so.integration.stop_when_settled = false;
      sim_command.push_back("--t-end");
      sim_command.push_back(num(so.integration.t_end_s));
    }
  }
  std::future<std::pair<SimulationResult, FinePeriod>> sim_future;
  if (hopf.ok()) {
    sim_future = std::async(std::launch::async, [&] {
      SimulationOptions o = so;
      o.integration.progress = [&](double t, double t_end) {
        ctx.progress("simulate (RK4, Figs 11-12)", static_cast<int>(1000 * t / t_end), 1000);
      };
      SimulationResult r = simulate(base, o);
      FinePeriod fine;
      if (r.integration.cycle_measured) {
        Model m = base;
        m.set(bp, r.value);
        fine = last_period(m, r, 512);
      }
      return std::pair{std::move(r), std::move(fine)};
    });
  }

  // ---------------------------------------------------------------- Figs 3-5
  ctx.run("sweep (Figs 3-5)", [&] {
    SweepOptions o;
    o.parameter = bp;
    o.from = 0.0;
    o.to = hopf.ok() ? std::max(0.8, 2.0 * p0) : 0.8;
    o.steps = fast ? 41 : 161;
    o.progress = [&](int done, int total) { ctx.progress("sweep (Figs 3-5)", done, total); };
    const SweepResult r = sweep(base, o);
    json j = {{"status", std::string(to_string(r.status))}, {"message", r.message}, {"file", "fig03_05_sweep.csv"},
              {"from", o.from}, {"to", o.to}, {"steps", o.steps},
              {"command", ctx.command({"sweep", "--json", "--parameter", bp, "--from", num(o.from), "--to", num(o.to),
                                       "--steps", std::to_string(o.steps)})}};
    if (r.status == Status::Converged) {
      const auto [crit, partner] = critical_pair(r);
      auto f = ctx.csv("fig03_05_sweep.csv", {column(bp, base_unit(base, bp)), "branch", "role", "real_part_1_s",
                                              "imag_rad_s", "frequency_hz", "dominant_dofs"});
      for (std::size_t k = 0; k < r.values.size(); ++k)
        for (std::size_t b = 0; b < r.branches(); ++b) {
          const auto l = r.eigenvalues[k][b];
          f << r.values[k] << ',' << b + 1 << ',' << (b == crit ? "critical" : b == partner ? "partner" : "other") << ','
            << l.real() << ',' << l.imag() << ',' << hz(l) << ',' << dof_list(r.branch_dofs[b]) << '\n';
        }
      j.update({{"branches", r.branches()}, {"critical_branch", crit + 1}, {"partner_branch", partner + 1},
                {"critical_dofs", r.branch_dofs[crit]}, {"partner_dofs", r.branch_dofs[partner]},
                {"critical_frequency_first_hz", hz(r.eigenvalues.front()[crit])},
                {"partner_frequency_first_hz", hz(r.eigenvalues.front()[partner])}});
    }
    summary["sweep"] = j;
    return std::pair{r.status, r.message};
  });

  // ---------------------------------------------------------------- Figs 6-10
  struct MapSpec {
    std::string figure, x, y;
  };
  const std::vector<MapSpec> specs{{"fig06", bp, "P"}, {"fig07", bp, "alpha"}, {"fig08", "P", "alpha"},
                                   {"fig09", bp, "K2"}, {"fig10", "P", "K2"}};
  const auto range = [&](const std::string& p) -> std::pair<double, double> {
    const double v = base.parameter(p);
    if (p == bp) return {0.1, hopf.ok() ? std::max(1.0, 2.0 * p0) : 1.0};
    if (p == "P") return {5e5, 2.5e6};  // 5 to 25 bar, about the paper's 10-20 bar
    if (p == "alpha") return {0.0, v > 0 ? 4.0 * v : 0.02};
    return {v > 0 ? 0.0 : 2.0 * v, v > 0 ? 2.0 * v : 0.0};
  };
  summary["maps"] = json::array();
  for (const auto& spec : specs) {
    const std::string stage = "map (" + spec.x + ", " + spec.y + ")";
    if (!has(spec.x) || !has(spec.y)) continue;
    ctx.run(stage, [&]() -> std::pair<Status, std::string> {
      Model m = base;
      json fixed = json::object();
      json command = ctx.command({"map", "--json", "--x", spec.x, "--y", spec.y});
      if (spec.x != bp && spec.y != bp) {
        // Maps without the friction coefficient: at factor * mu0, where the base point is unstable.
        if (!hopf.ok()) return {hopf.status, "no Hopf point to place the map at: " + hopf.message};
        m.set(bp, options.factor * p0);
        fixed[bp] = options.factor * p0;
      }
      MapOptions o;
      o.x_parameter = spec.x;
      o.y_parameter = spec.y;
      std::tie(o.x_from, o.x_to) = range(spec.x);
      std::tie(o.y_from, o.y_to) = range(spec.y);
      o.x_steps = o.y_steps = fast ? 9 : 81;
      o.threads = options.threads;
      o.progress = [&](int done, int total) { ctx.progress(stage, done, total); };
      for (const auto& s : std::vector<std::string>{"--x-from", num(o.x_from), "--x-to", num(o.x_to), "--y-from",
                                                    num(o.y_from), "--y-to", num(o.y_to), "--x-steps",
                                                    std::to_string(o.x_steps), "--y-steps", std::to_string(o.y_steps)})
        command.push_back(s);
      for (auto& [k, v] : fixed.items()) {
        command.push_back("--set");
        command.push_back(k + "=" + num(v.get<double>()));
      }
      const StabilityMap r = stability_map(m, o);
      const std::string xc = column(spec.x, base_unit(base, spec.x)), yc = column(spec.y, base_unit(base, spec.y));
      {
        auto f = ctx.csv(spec.figure + "_map.csv", {xc, yc, "max_real_part_1_s", "frequency_hz", "stable"});
        for (std::size_t jy = 0; jy < r.y.size(); ++jy)
          for (std::size_t ix = 0; ix < r.x.size(); ++ix) {
            const double s = r.max_real_part(static_cast<Eigen::Index>(jy), static_cast<Eigen::Index>(ix));
            f << r.x[ix] << ',' << r.y[jy] << ',' << s << ','
              << r.frequency_hz(static_cast<Eigen::Index>(jy), static_cast<Eigen::Index>(ix)) << ',' << (s < 0 ? 1 : 0)
              << '\n';
          }
      }
      {
        auto f = ctx.csv(spec.figure + "_boundary.csv", {"branch", xc, yc, "frequency_hz"});
        for (std::size_t b = 0; b < r.boundary.size(); ++b)
          for (const auto& p : r.boundary[b]) f << b + 1 << ',' << p.x << ',' << p.y << ',' << p.frequency_hz << '\n';
      }
      // Panel b: eigenvalue loci of the coalescing pair along x at three values of y.
      json loci = json::array();
      {
        auto f = ctx.csv(spec.figure + "_loci.csv", {yc, xc, "role", "real_part_1_s", "frequency_hz"});
        const double ybase = m.parameter(spec.y);
        const double ymid = (ybase >= o.y_from && ybase <= o.y_to) ? ybase : 0.5 * (o.y_from + o.y_to);
        for (double yv : {o.y_from, ymid, o.y_to}) {
          Model ml = m;
          ml.set(spec.y, yv);
          SweepOptions so2;
          so2.parameter = spec.x;
          so2.from = o.x_from;
          so2.to = o.x_to;
          so2.steps = fast ? 15 : 61;
          const SweepResult sr = sweep(ml, so2);
          loci.push_back({{"y", yv}, {"status", std::string(to_string(sr.status))}});
          if (sr.status != Status::Converged) continue;
          const auto [crit, partner] = critical_pair(sr);
          for (std::size_t k = 0; k < sr.values.size(); ++k)
            for (auto [b, role] : {std::pair{crit, "critical"}, std::pair{partner, "partner"}})
              f << yv << ',' << sr.values[k] << ',' << role << ',' << sr.eigenvalues[k][b].real() << ','
                << hz(sr.eigenvalues[k][b]) << '\n';
        }
      }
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
      json j = {{"figure", spec.figure},
                {"status", std::string(to_string(r.status))},
                {"message", r.message},
                {"x", {{"name", spec.x}, {"unit", base_unit(base, spec.x)}, {"from", o.x_from}, {"to", o.x_to},
                       {"steps", o.x_steps}, {"base", m.parameter(spec.x)}}},
                {"y", {{"name", spec.y}, {"unit", base_unit(base, spec.y)}, {"from", o.y_from}, {"to", o.y_to},
                       {"steps", o.y_steps}, {"base", m.parameter(spec.y)}}},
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
                {"wall_s", r.wall_s},
                {"command", command}};
      summary["maps"].push_back(j);
      return {r.status, r.message};
    });
  }

  // ---------------------------------------------------------------- cycles at factor * p0
  const std::string f_text = num(options.factor);
  std::optional<LimitCycleResult> hb, pade, poly, pade_h2;
  const auto cycle_stage = [&](const std::string& name, std::optional<LimitCycleResult>& out, LimitCycleOptions o,
                               std::vector<std::string> extra, const std::string& file) {
    ctx.run(name, [&]() -> std::pair<Status, std::string> {
      o.parameter = bp;
      o.factor = options.factor;
      o.hopf = hopf;
      std::vector<std::string> args{"limit-cycle", "--json", "--parameter", bp, "--mu-factor", f_text};
      args.insert(args.end(), extra.begin(), extra.end());
      out = compute_limit_cycle(base, o);
      summary["cycles"][file] = summary_json(*out);
      summary["cycles"][file]["command"] = ctx.command(args);
      if (out->ok()) {
        write_cycle(ctx, "cycle_" + file + ".csv", dofs, *out);
        summary["cycles"][file]["file"] = "cycle_" + file + ".csv";
      }
      return {out->status, out->message};
    });
  };
  summary["cycles"] = json::object();
  if (hopf.ok()) {
    LimitCycleOptions o;
    o.method = LimitCycleMethod::HarmonicBalance;
    cycle_stage("limit cycle: full HB", hb, o, {}, "hb");
    o.method = LimitCycleMethod::Reduced;
    cycle_stage("limit cycle: m=2 Pade [3/2] H=1", pade, o, {"--method", "reduced"}, "reduced_pade");
    LimitCycleOptions op = o;
    op.pade.reset();
    cycle_stage("limit cycle: m=2 polynomial", poly, op, {"--method", "reduced", "--pade", "none"}, "reduced_poly");
    LimitCycleOptions o2 = o;
    o2.harmonics = 2;
    cycle_stage("limit cycle: m=2 Pade [3/2] H=2", pade_h2, o2, {"--method", "reduced", "--harmonics", "2"},
                "reduced_pade_h2");
  }

  // ---------------------------------------------------------------- Table 1
  if (pade && pade->ok() && pade_h2 && pade_h2->ok()) {
    auto f = ctx.csv("table1.csv", {"harmonics", "vector", "vc1_re", "vc1_im", "vc2_re", "vc2_im"});
    json t = json::object();
    for (const LimitCycleResult* r : {&*pade, &*pade_h2}) {
      json rows = json::array();
      const Eigen::MatrixXd& c = r->reduced_coefficients;
      for (Eigen::Index k = 0; k < c.cols(); ++k) {
        // V_k: the k-th coefficient [a0, a1, b1, a2, b2] of vc1 = Re + i Im, and of vc2 = conj(vc1).
        f << r->harmonics << ",V" << k << ',' << c(0, k) << ',' << c(1, k) << ',' << c(0, k) << ',' << -c(1, k) << '\n';
        rows.push_back(json::array({c(0, k), c(1, k)}));
      }
      t["H" + std::to_string(r->harmonics)] = rows;
    }
    t["file"] = "table1.csv";
    summary["table1"] = t;
  }

  // ---------------------------------------------------------------- Figs 21-22, Table 2
  if (has("P") && bp != "P" && !options.pressures.empty()) {
    ctx.run("study over P (Figs 21-22, Table 2)", [&]() -> std::pair<Status, std::string> {
      StudyOptions o;
      o.parameter = "P";
      o.values = options.pressures;
      o.cycle.parameter = bp;
      o.cycle.factor = options.factor;
      o.limit_cycles = true;
      o.reduced_too = true;
      o.progress = [&](int done, int total) { ctx.progress("study over P (Figs 21-22, Table 2)", done, total); };
      std::string values;
      for (double v : o.values) values += (values.empty() ? "" : ",") + num(v);
      const StudyResult r = run_study(base, o);
      json pts = json::array();
      {
        auto t2 = ctx.csv("table2.csv", {"P_Pa", "P_bar", bp + "0", "frequency_hz", "transversality_1_s"});
        for (const auto& p : r.points) {
          if (!p.hopf.ok()) continue;
          t2 << p.value << ',' << p.value / kPaPerBar << ',' << p.hopf.critical_value << ',' << p.hopf.frequency_hz << ','
             << p.hopf.transversality << '\n';
        }
      }
      std::vector<std::string> header{"P_Pa", "method"};
      for (const auto& d : dofs) header.push_back(column(d.name, d.unit));
      auto amp = ctx.csv("fig21_22_amplitudes.csv", header);
      std::vector<std::string> ch{"P_Pa", "method", "t_s"};
      for (const auto& d : dofs) ch.push_back(column(d.name, d.unit));
      for (const auto& d : dofs) ch.push_back(column(d.name + "_dot", unit_per_second(d.unit)));
      auto cyc = ctx.csv("fig21_22_cycles.csv", ch);
      for (const auto& p : r.points) {
        json pj = {{"P_Pa", p.value}, {"hopf_status", std::string(to_string(p.hopf.status))}};
        if (p.hopf.ok())
          pj.update({{"critical_value", p.hopf.critical_value}, {"frequency_hz", p.hopf.frequency_hz},
                     {"command", ctx.command({"hopf", "--json", "--parameter", bp, "--set", "P=" + num(p.value)})}});
        else
          pj["message"] = p.hopf.message;
        std::optional<LimitCycleResult> twin;
        if (!fast && p.cycle) {
          Model at = base;
          at.set("P", p.value);
          LimitCycleOptions uo = o.cycle;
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
          pj["reduced_vs_hb"] = amplitude_errors(dofs, p.reduced->half_peak_to_peak, p.cycle->half_peak_to_peak);
        pts.push_back(pj);
      }
      // A missing cycle above a subcritical Hopf point is a result (no small stable cycle),
      // shown on the page; any other missing Hopf point or cycle fails the stage, so that
      // the index and the summary list it instead of "every stage converged".
      Status status = Status::Converged;
      std::string message = r.message;
      int cycles_missing = 0, cycles_failed = 0;
      for (const auto& p : r.points) {
        if (!p.hopf.ok() && status == Status::Converged) status = p.hopf.status;
        if (!p.cycle || p.cycle->ok()) continue;
        ++cycles_missing;
        if (p.cycle->criticality == "subcritical") continue;
        ++cycles_failed;
        if (status == Status::Converged) status = p.cycle->status;
      }
      if (status == Status::Converged)
        message = "Hopf point at every value of P" +
                  (cycles_missing ? "; no full-HB cycle at " + std::to_string(cycles_missing) +
                                        " of them, a subcritical Hopf point (see each point)"
                                  : std::string());
      else if (cycles_failed)
        message = "no full-HB cycle at " + std::to_string(cycles_failed) + " of " + std::to_string(r.points.size()) +
                  " values of P (see each point); " + r.message;
      summary["study"] = {{"status", std::string(to_string(r.status))}, {"message", r.message}, {"points", pts},
                          {"table2_file", "table2.csv"}, {"amplitudes_file", "fig21_22_amplitudes.csv"},
                          {"cycles_file", "fig21_22_cycles.csv"},
                          {"command", ctx.command({"study", "--json", "--parameter", "P", "--values", values,
                                                   "--bifurcation-parameter", bp, "--mu-factor", f_text})}};
      return {status, message};
    });
  }

  if (has("P") && bp != "P") nonlinear_boundary_stage(ctx, summary, base, bp);

  // ---------------------------------------------------------------- the branch
  const std::vector<double> factors = fast ? std::vector<double>{1.02, 1.1} : std::vector<double>{1.01, 1.02, 1.05, 1.1, 1.15, 1.2, 1.3};
  const double to_factor = fast ? 1.12 : 1.5;
  std::optional<BranchResult> branch;
  if (hopf.ok() && options.branch) {
    ctx.run("limit-cycle branch", [&]() -> std::pair<Status, std::string> {
      ContinuationOptions o;
      o.parameter = bp;
      o.to_factor = to_factor;
      o.check_factors = fast ? std::vector<double>{} : std::vector<double>{options.factor};
      o.compare_reduced = !fast;
      if (fast) o.max_points = 60;
      int count = 0;
      o.progress = [&](const BranchPoint& pt) {
        ctx.progress("limit-cycle branch", static_cast<int>(1000 * (pt.value / p0 - 1.0) / (to_factor - 1.0)), 1000);
        ++count;
      };
      branch = continue_limit_cycle(base, o);
      const BranchResult& b = *branch;
      std::vector<std::string> header{bp, bp + "_over_" + bp + "0", "frequency_hz", "stable", "max_nontrivial_floquet_modulus"};
      for (const auto& d : dofs) header.push_back(column(d.name, d.unit));
      auto f = ctx.csv("branch.csv", header);
      for (const auto& pt : b.points) {
        double mmax = 0.0;
        for (Eigen::Index k = 0; k < pt.floquet_moduli.size(); ++k)
          if (k != pt.trivial_index) mmax = std::max(mmax, pt.floquet_moduli[k]);
        f << pt.value << ',' << pt.value / p0 << ',' << pt.frequency_hz << ',' << (pt.stable ? 1 : 0) << ','
          << (pt.floquet_computed ? mmax : std::nan("")) ;
        for (Eigen::Index i = 0; i < pt.half_peak_to_peak.size(); ++i) f << ',' << pt.half_peak_to_peak[i];
        f << '\n';
      }
      json bif = json::array();
      for (const auto& x : b.bifurcations)
        bif.push_back({{"type", x.type}, {"value", x.value}, {"factor", x.value / p0}, {"frequency_hz", x.frequency_hz},
                       {"located", x.located}});
      json checks = json::array();
      for (const auto& c : b.checks) {
        json cj = {{"value", c.value}, {"factor", c.value / p0}, {"status", std::string(to_string(c.status))},
                   {"message", c.message}, {"max_relative_difference", c.max_relative_difference},
                   {"branch_frequency_hz", c.branch_frequency_hz}, {"integration_frequency_hz", c.integration_frequency_hz},
                   {"branch_half_peak_to_peak", by_dof(b.dof_names, c.branch_half_peak_to_peak)},
                   {"integration_half_peak_to_peak", by_dof(b.dof_names, c.integration_half_peak_to_peak)}};
        if (c.reduced_half_peak_to_peak) cj["reduced_max_relative_difference"] = c.reduced_max_relative_difference;
        checks.push_back(cj);
      }
      std::size_t stable = 0;
      for (const auto& pt : b.points) stable += pt.stable ? 1 : 0;
      summary["branch"] = {{"status", std::string(to_string(b.status))}, {"message", b.message}, {"file", "branch.csv"},
                           {"points", b.points.size()}, {"stable_points", stable}, {"harmonics", b.harmonics},
                           {"to_factor", to_factor}, {"critical_value", b.critical_value},
                           {"max_trivial_error", b.max_trivial_error}, {"bifurcations", bif}, {"checks", checks},
                           {"total_s", b.timings_s.count("total_s") ? b.timings_s.at("total_s") : 0.0}};
      return {b.status, b.message};
    });
  }
  if (hopf.ok()) {
    // The reduced chain (and, without a branch, the full HB) at several multiples of p0.
    ctx.run("reduced chain vs mu", [&]() -> std::pair<Status, std::string> {
      std::vector<std::string> header{"factor", bp, "variant", "status", "frequency_hz", "invariance_residual"};
      for (const auto& d : dofs) header.push_back(column(d.name, d.unit));
      auto f = ctx.csv("branch_reduced.csv", header);
      const bool with_hb = !(branch && !branch->points.empty());
      int done = 0;
      const int total = static_cast<int>(factors.size());
      json list = json::array();
      for (double fac : factors) {
        std::vector<std::pair<std::string, LimitCycleOptions>> variants;
        LimitCycleOptions o;
        o.parameter = bp;
        o.factor = fac;
        o.hopf = hopf;
        o.method = LimitCycleMethod::Reduced;
        variants.emplace_back("reduced_pade", o);
        o.pade.reset();
        variants.emplace_back("reduced_poly", o);
        if (with_hb) {
          LimitCycleOptions h;
          h.parameter = bp;
          h.factor = fac;
          h.hopf = hopf;
          variants.emplace_back("hb", h);
        }
        for (auto& [name, vo] : variants) {
          const LimitCycleResult r = compute_limit_cycle(base, vo);
          f << fac << ',' << r.value << ',' << name << ',' << to_string(r.status) << ',' << r.frequency_hz << ','
            << r.diagnostics.invariance_residual;
          for (std::size_t i = 0; i < dofs.size(); ++i)
            f << ',' << (r.ok() ? r.half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan(""));
          f << '\n';
          list.push_back({{"factor", fac}, {"variant", name}, {"status", std::string(to_string(r.status))}});
        }
        ctx.progress("reduced chain vs mu", ++done, total);
      }
      summary["branch_reduced"] = {{"file", "branch_reduced.csv"}, {"factors", factors}, {"with_hb", with_hb}, {"runs", list}};
      return {Status::Converged, "reduced chain at " + std::to_string(factors.size()) + " multiples of " + bp + "0"};
    });
  }

  // ---------------------------------------------------------------- Figs 11-15, 17-20: join the simulation
  if (sim_future.valid()) {
    ctx.run("simulate (RK4, Figs 11-12)", [&]() -> std::pair<Status, std::string> {
      // Named members, not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
      const auto joined = sim_future.get();
      const SimulationResult& sim = joined.first;
      const FinePeriod& fine = joined.second;
      json j = {{"status", std::string(to_string(sim.status))}, {"message", sim.message}, {"command", sim_command},
                {"method", "rk4"}, {"settled", sim.settled}, {"value", sim.value},
                {"critical_value", sim.critical_value ? json(*sim.critical_value) : json()},
                {"frequency_hz", sim.frequency_hz}, {"t_final_s", sim.integration.t_final_s},
                {"t_end_s", so.integration.t_end_s}, {"steps", sim.integration.steps},
                {"wall_s", sim.integration.wall_s}, {"linear_growth_rate_per_s", sim.linear_growth_rate_per_s},
                {"growth_rate_per_s", sim.growth_rate_per_s ? json(*sim.growth_rate_per_s) : json()},
                {"min_contact_stress_pa", sim.min_contact_stress_pa},
                {"static_contact_stress_pa", sim.static_contact_stress_pa}, {"contact_lost", sim.contact_lost}};
      if (sim.half_peak_to_peak.size()) {
        j["half_peak_to_peak"] = by_dof(sim.dof_names, sim.half_peak_to_peak);
        j["mean_offset"] = by_dof(sim.dof_names, sim.mean_offset);
      }
      // Time history of the DOFs of Figs 11-12 (xs, xr on the brake; the first two otherwise).
      std::vector<Eigen::Index> shown;
      for (const char* n : {"xs", "xr"})
        for (std::size_t i = 0; i < dof_names.size(); ++i)
          if (dof_names[i] == n) shown.push_back(static_cast<Eigen::Index>(i));
      if (shown.empty())
        for (Eigen::Index i = 0; i < std::min<Eigen::Index>(2, static_cast<Eigen::Index>(dofs.size())); ++i) shown.push_back(i);
      {
        std::vector<std::string> header{"t_s"};
        for (auto i : shown) header.push_back(column(dofs[i].name, dofs[i].unit));
        auto f = ctx.csv("fig11_12_time_history.csv", header);
        const auto& I = sim.integration;
        for (Eigen::Index k = 0; k < I.sample_times.size(); ++k) {
          f << I.sample_times[k];
          for (auto i : shown) f << ',' << I.sample_states(k, i);
          f << '\n';
        }
      }
      {
        const std::string ref = sim.integration.reference_component >= 0 &&
                                        sim.integration.reference_component < static_cast<Eigen::Index>(dofs.size())
                                    ? dofs[sim.integration.reference_component].name
                                    : "reference";
        const std::string unit = sim.integration.reference_component >= 0 &&
                                         sim.integration.reference_component < static_cast<Eigen::Index>(dofs.size())
                                     ? dofs[sim.integration.reference_component].unit
                                     : "-";
        auto f = ctx.csv("fig11_12_envelope.csv", {"t_s", column(ref + "_half_peak_to_peak", unit)});
        for (std::size_t k = 0; k < sim.integration.envelope_times_s.size(); ++k)
          f << sim.integration.envelope_times_s[k] << ',' << sim.integration.envelope_amplitude[k] << '\n';
        j["envelope_dof"] = ref;
      }
      j["time_history_file"] = "fig11_12_time_history.csv";
      j["envelope_file"] = "fig11_12_envelope.csv";
      if (fine.t.size()) {
        write_cycle(ctx, "cycle_integration.csv", dofs, fine.t, fine.q, fine.v);
        j["cycle_file"] = "cycle_integration.csv";
      }
      // Amplitude errors of every method against the two references.
      json errors = json::object();
      const auto add_errors = [&](const std::string& name, const std::optional<LimitCycleResult>& c) {
        if (!c || !c->ok()) return;
        json e = json::object();
        if (sim.half_peak_to_peak.size()) {
          e["vs_integration"] = amplitude_errors(dofs, c->half_peak_to_peak, sim.half_peak_to_peak);
          e["frequency_vs_integration"] = sim.frequency_hz > 0 ? (c->frequency_hz - sim.frequency_hz) / sim.frequency_hz : 0.0;
        }
        if (hb && hb->ok() && name != "hb") {
          e["vs_hb"] = amplitude_errors(dofs, c->half_peak_to_peak, hb->half_peak_to_peak);
          e["frequency_vs_hb"] = (c->frequency_hz - hb->frequency_hz) / hb->frequency_hz;
        }
        errors[name] = e;
      };
      add_errors("hb", hb);
      add_errors("reduced_pade", pade);
      add_errors("reduced_poly", poly);
      add_errors("reduced_pade_h2", pade_h2);
      summary["errors"] = errors;
      {
        std::vector<std::string> header{"dof", "unit", "integration", "hb", "reduced_poly", "reduced_pade"};
        auto f = ctx.csv("fig13_20_amplitudes.csv", header);
        const auto val = [](const std::optional<LimitCycleResult>& c, std::size_t i) {
          return c && c->ok() ? c->half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan("");
        };
        for (std::size_t i = 0; i < dofs.size(); ++i)
          f << dofs[i].name << ',' << dofs[i].unit << ','
            << (sim.half_peak_to_peak.size() ? sim.half_peak_to_peak[static_cast<Eigen::Index>(i)] : std::nan("")) << ','
            << val(hb, i) << ',' << val(poly, i) << ',' << val(pade, i) << '\n';
        summary["amplitudes_file"] = "fig13_20_amplitudes.csv";
      }
      summary["simulation"] = j;
      return {sim.status, sim.message};
    });
  }

  // ---------------------------------------------------------------- summary, figures
  ReportResult out;
  out.directory = dir;
  out.stages = ctx.stages();
  json stages = json::array();
  for (const auto& s : out.stages) stages.push_back(to_json(s));
  summary["stages"] = stages;
  summary["data_wall_s"] = seconds_since(t_start);
  summary["data_files"] = ctx.files();
  {
    std::ofstream f(dir / "summary.json");
    if (!f) throw EnvironmentError("write_report: cannot write '" + (dir / "summary.json").string() + "'");
    f << summary.dump(1) << '\n';
  }
  out.data_files = ctx.files();
  out.data_files.push_back("summary.json");
  out.status = Status::Converged;
  for (const auto& s : out.stages)
    if (s.status != Status::Converged) {
      out.status = s.status;
      out.message = "stage '" + s.name + "' ended " + std::string(to_string(s.status)) + ": " + s.message;
      break;
    }
  if (options.plot) {
    ctx.progress("figures (matplotlib)", 0, 1);
    const std::string cmd = "'" + options.python + "' '" + script.string() + "' '" + dir.string() + "'" +
                            (options.quiet ? " --quiet" : "");
    // Whatever the script prints goes to stderr: stdout carries only the caller's output (one JSON object).
    const int rc = std::system((cmd + " 1>&2").c_str());
    ctx.progress("figures (matplotlib)", 1, 1);
    if (rc != 0)
      throw EnvironmentError("the plotting script failed (" + cmd + ", exit status " + std::to_string(rc) +
                             "); the data files are in " + dir.string());
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") out.figures.push_back(e.path().filename().string());
    std::sort(out.figures.begin(), out.figures.end());
  }
  if (out.status == Status::Converged)
    out.message = "every stage converged" + std::string(options.plot ? "; figures and index.html drawn" : "");
  out.wall_s = seconds_since(t_start);
  return out;
}

}  // namespace whirl
