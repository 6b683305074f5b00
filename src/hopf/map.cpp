#include "whirl/map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "whirl/harmonic_balance.hpp"
#include <thread>

#include "whirl/eigen.hpp"
#include "whirl/sparse_eigen.hpp"

namespace whirl {

void MapOptions::validate() const {
  if (x_parameter == y_parameter)
    throw std::invalid_argument("MapOptions: the two parameters must differ (both are '" + x_parameter + "')");
  if (x_steps < 2 || y_steps < 2) throw std::invalid_argument("MapOptions: x_steps and y_steps must be >= 2");
  if (!(x_from < x_to) || !(y_from < y_to))
    throw std::invalid_argument("MapOptions: ranges must satisfy from < to (x: [" + std::to_string(x_from) + ", " +
                                std::to_string(x_to) + "], y: [" + std::to_string(y_from) + ", " +
                                std::to_string(y_to) + "])");
  if (static_cast<long>(x_steps) * y_steps > kMaxMapPoints)
    throw std::invalid_argument("MapOptions: x_steps * y_steps = " + std::to_string(static_cast<long>(x_steps) * y_steps) +
                                " grid points, expected at most " + std::to_string(kMaxMapPoints));
  if (threads < 0 || threads > kMaxMapThreads)
    throw std::invalid_argument("MapOptions::threads must be in [0, " + std::to_string(kMaxMapThreads) + "], got " +
                                std::to_string(threads));
  if (nonlinear && (harmonics < 1 || harmonics > kMaxHarmonics))
    throw std::invalid_argument("MapOptions::harmonics must be in [1, " + std::to_string(kMaxHarmonics) + "], got " +
                                std::to_string(harmonics));
}

namespace {

/// sigma_max and the frequency of the least stable mode at (x, y), warm-started.
struct Evaluator {
  Model model;
  const MapOptions& o;
  const BandOptions* band;  ///< the sparse path: the band's least stable mode
  std::optional<Eigen::VectorXd> guess;

  std::pair<double, double> operator()(double x, double y) {
    model.set(o.x_parameter, x);
    model.set(o.y_parameter, y);
    if (band) {
      const StabilityResult st = analyse_stability_sparse(model, *band, &guess);
      if (st.status != Status::Converged || st.modes.empty()) throw std::runtime_error(st.message);
      const Mode& m = st.modes[st.least_stable];
      return {m.real_part, m.frequency_hz};
    }
    const OperatingPoint op = linearise(model, guess);
    guess = op.equilibrium.q;
    const EigenDecomposition es = eigen_decompose(op.state_matrix, false);
    Eigen::Index k = 0;
    const double s = es.values.real().maxCoeff(&k);
    return {s, std::abs(es.values[k].imag()) / (2.0 * std::numbers::pi)};
  }
};

/// Pseudo-arclength continuation of sigma_max(x, y) = 0 in scaled coordinates
/// (u, v) = ((x - x_from) / (x_to - x_from), (y - y_from) / (y_to - y_from)).
std::vector<BoundaryPoint> trace(Evaluator& ev, const MapOptions& o, double u0, double v0, double du, double dv) {
  const double X = o.x_to - o.x_from, Y = o.y_to - o.y_from;
  auto f = [&](double u, double v) { return ev(o.x_from + u * X, o.y_from + v * Y); };
  const double h = 1e-6;
  auto gradient = [&](double u, double v) {
    const double fu = (f(u + h, v).first - f(u - h, v).first) / (2 * h);
    const double fv = (f(u, v + h).first - f(u, v - h).first) / (2 * h);
    return std::pair{fu, fv};
  };
  // Newton onto the curve along the gradient from (u, v).
  auto correct = [&](double& u, double& v) {
    for (int it = 0; it < 20; ++it) {
      const auto [s, freq] = f(u, v);
      const auto [gu, gv] = gradient(u, v);
      const double g2 = gu * gu + gv * gv;
      if (!(g2 > 0)) return false;
      u -= s * gu / g2;
      v -= s * gv / g2;
      if (std::abs(s) <= 1e-9 * std::sqrt(g2)) return true;
    }
    return false;
  };
  std::vector<BoundaryPoint> curve;
  double u = u0, v = v0;
  if (!correct(u, v)) return curve;
  double step = 0.5 / std::max(o.x_steps, o.y_steps);
  auto [gu, gv] = gradient(u, v);
  double tu = -gv, tv = gu;
  if (tu * du + tv * dv < 0) { tu = -tu; tv = -tv; }
  for (int n = 0; n < o.max_curve_points; ++n) {
    curve.push_back({o.x_from + u * X, o.y_from + v * Y, f(u, v).second});
    if (u < 0 || u > 1 || v < 0 || v > 1) break;
    const double tn = std::hypot(tu, tv);
    tu /= tn; tv /= tn;
    double nu = u + step * tu, nv = v + step * tv;
    if (!correct(nu, nv) || std::hypot(nu - u, nv - v) > 3 * step) {
      step *= 0.5;
      if (step < 1e-6) break;
      --n;
      continue;
    }
    auto [g1, g2] = gradient(nu, nv);
    double ntu = -g2, ntv = g1;
    if (ntu * tu + ntv * tv < 0) { ntu = -ntu; ntv = -ntv; }
    u = nu; v = nv; tu = ntu; tv = ntv;
    step = std::min(step * 1.3, 2.0 / std::max(o.x_steps, o.y_steps));
  }
  return curve;
}

StabilityMap map_on(const Model& model, const MapOptions& options, const BandOptions* band) {
  options.validate();
  if (band) band->validate();
  {
    // Both names must be settable base parameters (unknown or derived: std::invalid_argument),
    // checked here because a failing grid point only becomes NaN.
    Model probe = model;
    probe.set(options.x_parameter, model.parameter(options.x_parameter));
    probe.set(options.y_parameter, model.parameter(options.y_parameter));
    // a model without a dense form (an FE model) is refused, not a grid of NaN
    if (band) (void)probe.assemble_sparse();
    else (void)probe.assemble();
  }
  const auto t0 = std::chrono::steady_clock::now();
  StabilityMap out;
  out.x_parameter = options.x_parameter;
  out.y_parameter = options.y_parameter;
  for (int i = 0; i < options.x_steps; ++i)
    out.x.push_back(options.x_from + (options.x_to - options.x_from) * i / (options.x_steps - 1));
  for (int j = 0; j < options.y_steps; ++j)
    out.y.push_back(options.y_from + (options.y_to - options.y_from) * j / (options.y_steps - 1));
  out.max_real_part.resize(options.y_steps, options.x_steps);
  out.frequency_hz.resize(options.y_steps, options.x_steps);

  // Each thread takes every threads-th row: more threads than rows would idle.
  const int threads = std::min(options.y_steps, options.threads > 0 ? options.threads
                                                                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  std::mutex mutex;
  int rows_done = 0, failed = 0;
  auto work = [&](int first) {
    Evaluator ev{model, options, band, {}};
    for (int j = first; j < options.y_steps; j += threads) {
      ev.guess.reset();
      int row_failed = 0;
      for (int i = 0; i < options.x_steps; ++i) {
        try {
          const auto [s, f] = ev(out.x[static_cast<std::size_t>(i)], out.y[static_cast<std::size_t>(j)]);
          out.max_real_part(j, i) = s;
          out.frequency_hz(j, i) = f;
        } catch (const std::exception&) {
          out.max_real_part(j, i) = out.frequency_hz(j, i) = std::numeric_limits<double>::quiet_NaN();
          ev.guess.reset();
          ++row_failed;
        }
      }
      std::lock_guard lock(mutex);
      failed += row_failed;
      ++rows_done;
      if (options.progress) options.progress(rows_done, options.y_steps);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
  for (auto& t : pool) t.join();
  out.failed_points = failed;

  if (options.trace_boundary) {
    // Seed the continuation at sign changes of sigma_max on the grid's rows; skip
    // seeds that lie on a branch already traced.
    Evaluator ev{model, options, band, {}};
    const double X = options.x_to - options.x_from, Y = options.y_to - options.y_from;
    const double near = 1.5 / std::min(options.x_steps, options.y_steps);
    for (int j = 0; j < options.y_steps; ++j)
      for (int i = 0; i + 1 < options.x_steps; ++i) {
        const double a = out.max_real_part(j, i), b = out.max_real_part(j, i + 1);
        if (!(std::isfinite(a) && std::isfinite(b)) || (a > 0) == (b > 0)) continue;
        const double u = (i + a / (a - b)) / (options.x_steps - 1);
        const double v = static_cast<double>(j) / (options.y_steps - 1);
        bool known = false;
        for (const auto& c : out.boundary)
          for (const auto& p : c)
            if (std::hypot((p.x - options.x_from) / X - u, (p.y - options.y_from) / Y - v) < near) known = true;
        if (known) continue;
        try {
          ev.guess.reset();
          auto forward = trace(ev, options, u, v, 0.0, 1.0);
          ev.guess.reset();
          auto backward = trace(ev, options, u, v, 0.0, -1.0);
          std::vector<BoundaryPoint> curve(backward.rbegin(), backward.rend());
          if (!curve.empty() && !forward.empty()) curve.pop_back();  // the shared start point
          curve.insert(curve.end(), forward.begin(), forward.end());
          if (curve.size() >= 2) out.boundary.push_back(std::move(curve));
        } catch (const std::exception&) {
          // the continuation left the region where the equilibrium exists: keep what was traced
        }
      }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.status = Status::Converged;
  std::ostringstream os;
  os << options.x_steps * options.y_steps << " grid points, " << out.boundary.size() << " boundary branch(es)";
  if (failed) os << ", " << failed << (band ? " points without equilibrium or band modes" : " points without equilibrium");
  if (band) os << "; the least stable mode in 0-" << band->max_hz << " Hz (sparse path)";
  out.message = os.str();
  return out;
}

}  // namespace

StabilityMap stability_map(const Model& model, const MapOptions& options) { return map_on(model, options, nullptr); }

StabilityMap stability_map(const Model& model, const MapOptions& options, const BandOptions& band) {
  return map_on(model, options, &band);
}

std::string StabilityMap::report() const {
  std::ostringstream os;
  const Eigen::Index total = max_real_part.size();
  Eigen::Index unstable = 0;
  for (Eigen::Index k = 0; k < total; ++k)
    if (max_real_part.data()[k] > 0) ++unstable;
  os << "stability map over (" << x_parameter << ", " << y_parameter << "): " << message << '\n'
     << "  unstable fraction of the grid: " << 100.0 * static_cast<double>(unstable) / static_cast<double>(total)
     << " %  (" << wall_s << " s, " << static_cast<double>(total) / wall_s << " points/s)\n";
  for (std::size_t b = 0; b < boundary.size(); ++b) {
    const auto& c = boundary[b];
    os << "  boundary branch " << b + 1 << ": " << c.size() << " points from (" << c.front().x << ", " << c.front().y
       << ") to (" << c.back().x << ", " << c.back().y << ")\n";
  }
  return os.str();
}

}  // namespace whirl
