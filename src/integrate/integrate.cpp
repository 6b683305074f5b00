/// \file integrate.cpp
/// whirl::integrate: options, the uniform-sample cycle monitor (envelope per
/// period, settling test, decimated output, final cycle measurement) and the
/// dispatch to the drivers in rk4.cpp and sundials.cpp (docs/method.md section 11).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "integrate_detail.hpp"
#include "whirl/integrate.hpp"

namespace whirl {

namespace {

// Schmitt-trigger hysteresis of the period segmentation, as a fraction of the
// last half peak-to-peak amplitude: large enough that ripple from decaying fast
// modes or higher harmonics does not produce spurious up-crossings, small enough
// that a decaying oscillation still re-arms the trigger every period.
constexpr double kHysteresisFraction = 0.25;
// The reference component (the one whose up-crossings define the periods) is
// replaced only when another monitored component's amplitude exceeds it by 10 %,
// so that nearly equal amplitudes do not make it flip back and forth.
constexpr double kReferenceSwitchRatio = 1.1;
// The transient counts as "growing" (linear regime) while its amplitude is below
// this fraction of the final amplitude: for a cubic saturation r' = p r - r^3 the
// instantaneous rate d ln r / dt = p (1 - (r / r_final)^2) is then within 4 % of p.
constexpr double kGrowthFraction = 0.2;
// Memory ceiling of the full-resolution sample buffer (doubles; 64 MB).
constexpr std::size_t kMaxBufferDoubles = std::size_t{1} << 23;
// The buffer is trimmed every so many samples (amortises the move).
constexpr long kTrimEvery = 4096;
// Upper limit on the number of uniform samples of a run.
constexpr double kMaxSamples = 1e10;
// Automatic divergence bound: this factor times max(1, |y0|_inf).
constexpr double kDivergenceFactor = 1e6;
// Automatic sampling of the SUNDIALS methods: this many samples over the span.
constexpr double kDefaultSamplesPerSpan = 1e5;

// Value at the vertex of the parabola through (-1, a), (0, b), (1, c).
double parabola_vertex_value(double a, double b, double c) {
  const double curvature = 0.5 * (a - 2.0 * b + c);
  const double slope = 0.5 * (c - a);
  if (curvature == 0.0) return b;
  const double x = -slope / (2.0 * curvature);
  if (!(std::abs(x) <= 1.0)) return b;
  return b - slope * slope / (4.0 * curvature);
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

[[noreturn]] void invalid(const std::string& field, double value, const std::string& expected) {
  throw std::invalid_argument("whirl::IntegrationOptions: " + field + " = " + format_double(value) +
                              " is invalid; expected " + expected);
}

}  // namespace

double detail::effective_sample_dt(const IntegrationOptions& o) {
  if (o.sample_dt_s > 0.0) return o.sample_dt_s;
  if (o.method == IntegrationMethod::Rk4) return o.step_s;
  return (o.t_end_s - o.t_start_s) / kDefaultSamplesPerSpan;
}

std::string_view to_string(IntegrationMethod method) noexcept {
  switch (method) {
    case IntegrationMethod::Rk4: return "rk4";
    case IntegrationMethod::Adaptive: return "adaptive";
    case IntegrationMethod::Implicit: return "implicit";
  }
  return "unknown";
}

IntegrationMethod parse_integration_method(std::string_view name) {
  for (auto m : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    if (name == to_string(m)) return m;
  }
  throw std::invalid_argument("whirl::parse_integration_method: unknown method \"" + std::string(name) +
                              "\"; expected one of rk4, adaptive, implicit");
}

std::string_view to_string(AdaptiveTable table) noexcept {
  switch (table) {
    case AdaptiveTable::Verner65: return "verner65";
    case AdaptiveTable::DormandPrince54: return "dopri54";
    case AdaptiveTable::Fehlberg78: return "fehlberg78";
  }
  return "unknown";
}

AdaptiveTable parse_adaptive_table(std::string_view name) {
  for (auto t : {AdaptiveTable::Verner65, AdaptiveTable::DormandPrince54, AdaptiveTable::Fehlberg78}) {
    if (name == to_string(t)) return t;
  }
  throw std::invalid_argument("whirl::parse_adaptive_table: unknown table \"" + std::string(name) +
                              "\"; expected one of verner65, dopri54, fehlberg78");
}

void IntegrationOptions::validate(Eigen::Index dimension) const {
  if (dimension <= 0) invalid("system dimension", static_cast<double>(dimension), "> 0");
  switch (method) {
    case IntegrationMethod::Rk4:
    case IntegrationMethod::Adaptive:
    case IntegrationMethod::Implicit: break;
    default: invalid("method", static_cast<double>(static_cast<int>(method)), "rk4, adaptive or implicit");
  }
  switch (adaptive_table) {
    case AdaptiveTable::Verner65:
    case AdaptiveTable::DormandPrince54:
    case AdaptiveTable::Fehlberg78: break;
    default: invalid("adaptive_table", static_cast<double>(static_cast<int>(adaptive_table)),
                     "verner65, dopri54 or fehlberg78");
  }
  if (!std::isfinite(t_start_s)) invalid("t_start_s", t_start_s, "a finite time");
  if (!std::isfinite(t_end_s) || !(t_end_s > t_start_s))
    invalid("t_end_s", t_end_s, "a finite time > t_start_s = " + format_double(t_start_s));
  if (!std::isfinite(step_s) || step_s < 0.0) invalid("step_s", step_s, ">= 0 (0 = sample_dt_s)");
  if (!std::isfinite(sample_dt_s) || sample_dt_s < 0.0) invalid("sample_dt_s", sample_dt_s, ">= 0 (0 = automatic)");
  if (method == IntegrationMethod::Rk4 && step_s == 0.0 && sample_dt_s == 0.0)
    invalid("step_s", step_s, "> 0 for rk4 (or a sample_dt_s > 0 to use as the step)");
  const double span = t_end_s - t_start_s;
  const double dt = detail::effective_sample_dt(*this);
  if (span / dt > kMaxSamples)
    invalid("sample_dt_s", dt, "at most " + format_double(kMaxSamples) + " samples over the span " + format_double(span) + " s");
  if (method == IntegrationMethod::Rk4 && step_s > 0.0 && span / step_s > kMaxSamples)
    invalid("step_s", step_s, "at most " + format_double(kMaxSamples) + " steps over the span");
  if (!(rtol > 0.0) || !std::isfinite(rtol)) invalid("rtol", rtol, "> 0");
  if (!(atol >= 0.0) || !std::isfinite(atol)) invalid("atol", atol, ">= 0");
  if (!(initial_step_s >= 0.0) || !std::isfinite(initial_step_s)) invalid("initial_step_s", initial_step_s, ">= 0");
  if (!(max_step_s >= 0.0) || !std::isfinite(max_step_s)) invalid("max_step_s", max_step_s, ">= 0 (0 = none)");
  if (max_steps <= 0) invalid("max_steps", static_cast<double>(max_steps), "> 0");
  for (std::size_t i = 0; i < monitor.size(); ++i) {
    if (monitor[i] < 0 || monitor[i] >= dimension)
      invalid("monitor[" + std::to_string(i) + "]", static_cast<double>(monitor[i]),
              "a component index in [0, " + std::to_string(dimension) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (monitor[j] == monitor[i])
        invalid("monitor[" + std::to_string(i) + "]", static_cast<double>(monitor[i]), "no repeated index");
  }
  if (!(settle_tolerance > 0.0) || !std::isfinite(settle_tolerance))
    invalid("settle_tolerance", settle_tolerance, "> 0 (relative)");
  if (settle_periods < 2) invalid("settle_periods", settle_periods, ">= 2");
  if (!(amplitude_floor >= 0.0 && amplitude_floor < 1.0))
    invalid("amplitude_floor", amplitude_floor, "in [0, 1) (relative to the largest monitored amplitude)");
  if (!(amplitude_floor_abs >= 0.0) || !std::isfinite(amplitude_floor_abs))
    invalid("amplitude_floor_abs", amplitude_floor_abs, ">= 0");
  if (measure_periods < 1) invalid("measure_periods", measure_periods, ">= 1");
  if (max_output_points < 0 || max_output_points == 1)
    invalid("max_output_points", static_cast<double>(max_output_points), "0 (none) or >= 2");
  if (!(divergence_bound >= 0.0)) invalid("divergence_bound", divergence_bound, ">= 0 (0 = automatic)");
  if (!(progress_interval_s >= 0.0) || !std::isfinite(progress_interval_s))
    invalid("progress_interval_s", progress_interval_s, ">= 0");
}

// ---------------------------------------------------------------------------
// CycleMonitor
// ---------------------------------------------------------------------------
namespace detail {

CycleMonitor::CycleMonitor(const IntegrationOptions& options, Eigen::Index dimension, double sample_dt_s)
    : options_(options), n_(dimension), dt_(sample_dt_s), t_start_(options.t_start_s) {
  k_last_ = static_cast<long>(std::floor((options.t_end_s - options.t_start_s) / dt_ * (1.0 + 1e-12)));
  next_time_ = t_start_;
  if (options.monitor.empty()) {
    tracks_.resize(static_cast<std::size_t>(n_));
    for (Eigen::Index i = 0; i < n_; ++i) tracks_[static_cast<std::size_t>(i)].index = i;
  } else {
    tracks_.resize(options.monitor.size());
    for (std::size_t i = 0; i < options.monitor.size(); ++i) tracks_[i].index = options.monitor[i];
  }
  if (options.max_output_points > 0) {
    const auto cap = static_cast<std::size_t>(std::min<long>(options.max_output_points, k_last_ + 1));
    out_t_.reserve(cap);
    out_y_.reserve(cap * static_cast<std::size_t>(n_));
  }
}

void CycleMonitor::open_reference_period(double t_cross, const double* y) {
  period_open_ = true;
  period_start_ = t_cross;
  for (auto& tr : tracks_) tr.seg_max = tr.seg_min = y[tr.index];
}

void CycleMonitor::close_reference_period(double t_cross) {
  period_start_s_.push_back(period_start_);
  period_end_s_.push_back(t_cross);
  for (const auto& tr : tracks_) period_amplitudes_.push_back(0.5 * (tr.seg_max - tr.seg_min));
  const std::size_t count = period_start_s_.size();
  if (count >= 2) {
    const std::size_t m = tracks_.size();
    const double a = period_amplitudes_[(count - 1) * m + reference_];
    const double b = period_amplitudes_[(count - 2) * m + reference_];
    last_relative_change_ = a > 0.0 ? (a - b) / a : 0.0;
  }
  if (!settled_ && settle_test()) settled_ = true;
}

bool CycleMonitor::settle_test() {
  const std::size_t count = period_start_s_.size();
  const auto periods = static_cast<std::size_t>(options_.settle_periods);
  if (count < periods + 1) return false;
  const std::size_t m = tracks_.size();
  const double* last = &period_amplitudes_[(count - 1) * m];
  double largest = 0.0;
  for (std::size_t i = 0; i < m; ++i) largest = std::max(largest, last[i]);
  if (!(largest > 0.0)) return false;
  const double floor = std::max(options_.amplitude_floor * largest, options_.amplitude_floor_abs);
  const double tol = options_.settle_tolerance;
  bool any_active = false;
  for (std::size_t i = 0; i < m; ++i) {
    const double a = last[i];
    if (!(a > floor)) continue;
    any_active = true;
    double d_first = 0.0, d_last = 0.0;
    bool all_positive = true, all_negative = true;
    for (std::size_t j = count - periods; j < count; ++j) {
      const double d = period_amplitudes_[j * m + i] - period_amplitudes_[(j - 1) * m + i];
      if (!(std::abs(d) < tol * a)) return false;
      if (j == count - periods) d_first = d;
      d_last = d;
      all_positive = all_positive && d > 0.0;
      all_negative = all_negative && d < 0.0;
    }
    // A monotone, geometrically shrinking drift a_k = a_inf - c q^k still has
    // |d_last| q / (1 - q) to go: near a Hopf point q is close to 1 and the
    // per-period test alone would stop far from the cycle.
    if (all_positive || all_negative) {
      const double q = std::pow(std::abs(d_last) / std::abs(d_first), 1.0 / static_cast<double>(periods - 1));
      const double remaining =
          q < 1.0 ? std::abs(d_last) * q / (1.0 - q) : std::abs(d_last) * static_cast<double>(periods);
      if (!(remaining < tol * a)) return false;
    }
  }
  return any_active;
}

void CycleMonitor::trim_buffer() {
  const auto n = static_cast<std::size_t>(n_);
  const long rows = static_cast<long>(buffer_.size() / n);
  long keep_from = buffer_first_k_;
  const auto needed = static_cast<std::size_t>(options_.measure_periods + 2);
  if (period_start_s_.size() >= needed) {
    const double t_keep = period_start_s_[period_start_s_.size() - needed];
    keep_from = std::max(keep_from, static_cast<long>(std::floor((t_keep - t_start_) / dt_)) - 2);
  }
  const long max_rows = static_cast<long>(kMaxBufferDoubles / n);
  const bool over_cap = rows > max_rows;
  if (over_cap) keep_from = std::max(keep_from, buffer_first_k_ + rows - max_rows / 2);
  const long drop = std::min(keep_from - buffer_first_k_, rows);
  if (drop > 0 && (over_cap || drop > rows / 2)) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(drop) * n));
    buffer_first_k_ += drop;
  }
}

SampleAction CycleMonitor::push(const double* y) {
  const double t = next_time_;
  const auto n = static_cast<std::size_t>(n_);
  buffer_.insert(buffer_.end(), y, y + n);

  if (options_.max_output_points > 0 && k_ % out_stride_ == 0) {
    if (static_cast<Eigen::Index>(out_t_.size()) >= options_.max_output_points) {
      // Keep every other stored sample: the output stays uniform with twice the stride.
      std::size_t kept = 0;
      for (std::size_t p = 0; p < out_t_.size(); p += 2, ++kept) {
        out_t_[kept] = out_t_[p];
        std::copy_n(out_y_.begin() + static_cast<std::ptrdiff_t>(p * n), n,
                    out_y_.begin() + static_cast<std::ptrdiff_t>(kept * n));
      }
      out_t_.resize(kept);
      out_y_.resize(kept * n);
      out_stride_ *= 2;
    }
    if (k_ % out_stride_ == 0) {
      out_t_.push_back(t);
      out_y_.insert(out_y_.end(), y, y + n);
    }
  }

  bool settled_now = false;
  if (k_ >= 2) {
    // Local extremes at the previous sample, refined by the parabola through the
    // three samples around it, belong to the current reference period.
    for (auto& tr : tracks_) {
      const double v = y[tr.index];
      if (tr.v1 > tr.v2 && tr.v1 >= v) tr.seg_max = std::max(tr.seg_max, parabola_vertex_value(tr.v2, tr.v1, v));
      if (tr.v1 < tr.v2 && tr.v1 <= v) tr.seg_min = std::min(tr.seg_min, parabola_vertex_value(tr.v2, tr.v1, v));
    }
  }
  if (k_ == 0) {
    for (auto& tr : tracks_) {
      const double v = y[tr.index];
      tr.v1 = tr.v2 = v;
      tr.own_max = tr.own_min = tr.center = v;
      tr.seg_max = tr.seg_min = v;
    }
  } else {
    // Up-crossings of each component's own running centre (a Schmitt trigger).
    for (std::size_t j = 0; j < tracks_.size(); ++j) {
      auto& tr = tracks_[j];
      const double v = y[tr.index];
      tr.own_max = std::max(tr.own_max, v);
      tr.own_min = std::min(tr.own_min, v);
      if (!tr.crossed_once) {
        tr.center = 0.5 * (tr.own_max + tr.own_min);
        tr.hysteresis = kHysteresisFraction * 0.5 * (tr.own_max - tr.own_min);
      }
      if (!tr.armed && v < tr.center - tr.hysteresis) tr.armed = true;
      if (tr.armed && tr.v1 < tr.center && v >= tr.center) {
        const double t_cross = t - dt_ + dt_ * (tr.center - tr.v1) / (v - tr.v1);
        tr.crossed_once = true;
        tr.own_amplitude = 0.5 * (tr.own_max - tr.own_min);
        tr.center = 0.5 * (tr.own_max + tr.own_min);
        tr.hysteresis = kHysteresisFraction * tr.own_amplitude;
        tr.own_max = tr.own_min = v;
        tr.armed = false;
        if (j == reference_) {
          if (period_open_) {
            close_reference_period(t_cross);
            settled_now = settled_;
          }
          open_reference_period(t_cross, y);
        } else if (tr.own_amplitude > kReferenceSwitchRatio * tracks_[reference_].own_amplitude) {
          reference_ = j;
          period_start_s_.clear();
          period_end_s_.clear();
          period_amplitudes_.clear();
          last_relative_change_ = 0.0;
          open_reference_period(t_cross, y);
        }
      }
    }
  }
  for (auto& tr : tracks_) {
    const double v = y[tr.index];
    tr.seg_max = std::max(tr.seg_max, v);
    tr.seg_min = std::min(tr.seg_min, v);
    tr.v2 = tr.v1;
    tr.v1 = v;
  }

  ++k_;
  next_time_ = std::min(t_start_ + static_cast<double>(k_) * dt_, options_.t_end_s);
  if (k_ % kTrimEvery == 0) trim_buffer();
  return settled_now && options_.stop_when_settled ? SampleAction::Settled : SampleAction::Continue;
}

namespace {

/// Log-linear least squares on the envelope a(t) over its growing phase (see the header):
/// from after an initial decay to where it reaches kGrowthFraction of its final value.
std::optional<double> envelope_growth_rate(const std::vector<double>& a, const std::vector<double>& tk) {
  const std::size_t count = a.size();
  if (count < 4) return std::nullopt;
  const double a_final = a.back();
  std::size_t k0 = 1, k1 = 0;
  if (a_final > a[1]) {
    for (std::size_t k = 1; k < count; ++k)
      if (a[k] <= kGrowthFraction * a_final) k1 = k;
    // skip an initial decay (fast modes dying out) before the growth
    for (std::size_t k = 1; k <= k1; ++k)
      if (a[k] < a[k0]) k0 = k;
  } else {
    k1 = count - 1;
  }
  if (k1 < k0 + 2) return std::nullopt;
  double st = 0, sl = 0, stt = 0, stl = 0;
  std::size_t used = 0;
  for (std::size_t k = k0; k <= k1; ++k) {
    if (!(a[k] > 0.0)) continue;
    const double l = std::log(a[k]);
    st += tk[k];
    sl += l;
    stt += tk[k] * tk[k];
    stl += tk[k] * l;
    ++used;
  }
  const double nn = static_cast<double>(used);
  const double den = nn * stt - st * st;
  if (used >= 3 && den > 0.0) return (nn * stl - st * sl) / den;
  return std::nullopt;
}

/// The full-resolution buffer of the last samples: `rows` rows of n values from t0, dt apart.
struct SampleBuffer {
  const std::vector<double>& data;
  std::size_t n;
  long rows;
  double t0, dt;

  [[nodiscard]] double value(long r, Eigen::Index j) const {
    return data[static_cast<std::size_t>(r) * n + static_cast<std::size_t>(j)];
  }
  [[nodiscard]] double time_of(long r) const { return t0 + static_cast<double>(r) * dt; }
  /// Component j at time t, linear between samples.
  [[nodiscard]] double interp(double t, Eigen::Index j) const {
    const double x = (t - t0) / dt;
    const long r = std::clamp(static_cast<long>(std::floor(x)), 0L, rows - 2);
    const double f = x - static_cast<double>(r);
    return value(r, j) * (1.0 - f) + value(r + 1, j) * f;
  }
  [[nodiscard]] long first_row_at_or_after(double t) const {
    return std::clamp(static_cast<long>(std::ceil((t - t0) / dt - 1e-9)), 0L, rows - 1);
  }
  [[nodiscard]] long last_row_at_or_before(double t) const {
    return std::clamp(static_cast<long>(std::floor((t - t0) / dt + 1e-9)), 0L, rows - 1);
  }
  /// The mean of component j over [ta, tb] (trapezoids, the ends interpolated).
  [[nodiscard]] double time_average(Eigen::Index j, double ta, double tb) const {
    const long ra = first_row_at_or_after(ta);
    const long rb = last_row_at_or_before(tb);
    if (ra > rb) return 0.5 * (interp(ta, j) + interp(tb, j));
    double integral = 0.5 * (time_of(ra) - ta) * (interp(ta, j) + value(ra, j)) +
                      0.5 * (tb - time_of(rb)) * (value(rb, j) + interp(tb, j));
    for (long r = ra; r < rb; ++r) integral += 0.5 * dt * (value(r, j) + value(r + 1, j));
    return integral / (tb - ta);
  }
  /// The times component c crosses `level` upwards, re-armed below level - hysteresis.
  [[nodiscard]] std::vector<double> upcrossings(Eigen::Index c, double level, double hysteresis) const {
    std::vector<double> times;
    bool armed = false;
    for (long r = 1; r < rows; ++r) {
      const double v0 = value(r - 1, c), v = value(r, c);
      if (!armed && v < level - hysteresis) armed = true;
      if (armed && v0 < level && v >= level) {
        times.push_back(t0 + (static_cast<double>(r - 1) + (level - v0) / (v - v0)) * dt);
        armed = false;
      }
    }
    return times;
  }
  /// Component j's extremes and mean over rows [ra, rb] (the extremes refined by parabolas).
  [[nodiscard]] ComponentCycle component(Eigen::Index j, long ra, long rb, double ta, double tb) const {
    long r_max = ra, r_min = ra;
    for (long r = ra; r <= rb; ++r) {
      if (value(r, j) > value(r_max, j)) r_max = r;
      if (value(r, j) < value(r_min, j)) r_min = r;
    }
    auto refined = [&](long r) {
      if (r <= 0 || r >= rows - 1) return value(r, j);
      return parabola_vertex_value(value(r - 1, j), value(r, j), value(r + 1, j));
    };
    ComponentCycle cc;
    cc.maximum = std::max(value(r_max, j), refined(r_max));
    cc.minimum = std::min(value(r_min, j), refined(r_min));
    cc.mean = time_average(j, ta, tb);
    cc.half_peak_to_peak = 0.5 * (cc.maximum - cc.minimum);
    return cc;
  }
};

}  // namespace

void CycleMonitor::finish(IntegrationResult& result) const {
  // Decimated output.
  const auto points = static_cast<Eigen::Index>(out_t_.size());
  result.sample_times = Eigen::Map<const Eigen::VectorXd>(out_t_.data(), points);
  result.sample_states =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out_y_.data(), points, n_);

  // Envelope of the reference component.
  const std::size_t m = tracks_.size();
  const std::size_t count = period_start_s_.size();
  result.reference_component = tracks_[reference_].index;
  result.envelope_times_s.resize(count);
  result.envelope_amplitude.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    result.envelope_times_s[k] = 0.5 * (period_start_s_[k] + period_end_s_[k]);
    result.envelope_amplitude[k] = period_amplitudes_[k * m + reference_];
  }
  result.last_relative_change = last_relative_change_;
  result.settled = settled_;
  result.growth_rate_per_s = envelope_growth_rate(result.envelope_amplitude, result.envelope_times_s);
  measure_cycle(result);
}

void CycleMonitor::measure_cycle(IntegrationResult& result) const {
  result.cycle_measured = false;
  result.measured_periods = 0;
  result.period_s = 0.0;
  result.frequency_hz = 0.0;
  result.components.clear();
  const auto n = static_cast<std::size_t>(n_);
  const SampleBuffer buffer{buffer_, n, static_cast<long>(buffer_.size() / n),
                            t_start_ + static_cast<double>(buffer_first_k_) * dt_, dt_};
  if (buffer.rows < 3) return;
  const Track& ref = tracks_[reference_];
  const Eigen::Index c = ref.index;
  const double hysteresis = kHysteresisFraction * ref.own_amplitude;
  if (!ref.crossed_once || !(ref.own_amplitude > 0.0)) return;
  std::vector<double> crossings = buffer.upcrossings(c, ref.center, hysteresis);
  if (crossings.size() < 2) return;
  auto window = [&](const std::vector<double>& x, double& ta, double& tb) {
    const std::size_t periods = std::min<std::size_t>(static_cast<std::size_t>(options_.measure_periods), x.size() - 1);
    tb = x.back();
    ta = x[x.size() - 1 - periods];
    return static_cast<int>(periods);
  };
  double ta = 0, tb = 0;
  int periods = window(crossings, ta, tb);
  // The up-crossings of the mean over whole periods, iterated once from the centre.
  const std::vector<double> crossings_mean = buffer.upcrossings(c, buffer.time_average(c, ta, tb), hysteresis);
  if (crossings_mean.size() >= 2) periods = window(crossings_mean, ta, tb);
  if (!(tb > ta)) return;

  result.cycle_measured = true;
  result.measured_periods = periods;
  result.period_s = (tb - ta) / periods;
  result.frequency_hz = 1.0 / result.period_s;
  const long ra = buffer.first_row_at_or_after(ta), rb = buffer.last_row_at_or_before(tb);
  for (Eigen::Index j = 0; j < n_; ++j) result.components.push_back(buffer.component(j, ra, rb, ta, tb));
}

// ---------------------------------------------------------------------------
// Run
// ---------------------------------------------------------------------------

Run::Run(const IntegrationOptions& opts, Eigen::Index dimension, double sample_dt_s, double divergence_bound,
         Eigen::Index monitor_dimension)
    : options(opts),
      monitor(opts, monitor_dimension, sample_dt_s),
      n(dimension),
      bound(divergence_bound),
      t_good(opts.t_start_s),
      y_good(dimension),
      last_progress_(std::chrono::steady_clock::now()) {}

bool Run::check(double t, const double* y, const char* what, bool bounded) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = y[i];
    if (!std::isfinite(v) || (bounded && std::abs(v) > bound)) {
      status = Status::Diverged;
      stopped = true;
      std::ostringstream os;
      os.precision(9);
      if (!std::isfinite(v)) {
        os << "non-finite " << what << "[" << i << "] = " << v;
      } else {
        os << "|" << what << "[" << i << "]| = " << std::abs(v) << " exceeds divergence_bound " << bound;
      }
      os << " at t = " << t << " s (last good state at t = " << t_good << " s)";
      message = os.str();
      return false;
    }
  }
  return true;
}

bool Run::accept_step(double t, const double* y) {
  t_good = t;
  y_good = Eigen::Map<const Eigen::VectorXd>(y, n);
  if (steps >= options.max_steps && t < options.t_end_s) {
    status = Status::MaxIterations;
    stopped = true;
    message = "step budget max_steps = " + std::to_string(options.max_steps) + " exhausted at t = " +
              format_double(t) + " s of t_end_s = " + format_double(options.t_end_s) + " s";
    return false;
  }
  // A collapsed step size (a violent transient on a stiff contact, e.g. a huge initial
  // perturbation) would exhaust max_steps only after hours: stop as soon as the mean step
  // so far, over enough steps to smooth the start, projects the run beyond the budget.
  constexpr long kProjectionSteps = 10'000;
  const double elapsed = t - options.t_start_s;
  if (steps >= kProjectionSteps && elapsed > 0.0 && t < options.t_end_s) {
    const double projected = static_cast<double>(steps) * (options.t_end_s - options.t_start_s) / elapsed;
    if (projected > static_cast<double>(options.max_steps)) {
      status = Status::MaxIterations;
      stopped = true;
      message = "the step budget would run out: " + std::to_string(steps) + " steps reached only t = " +
                format_double(t) + " s, a pace that needs about " + format_double(projected) +
                " steps to t_end_s = " + format_double(options.t_end_s) + " s (max_steps = " +
                std::to_string(options.max_steps) +
                "): the step size collapsed, or t_end_s is long for the model's time scale";
      return false;
    }
  }
  if (options.progress) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_progress_).count() >= options.progress_interval_s) {
      last_progress_ = now;
      options.progress(t, options.t_end_s);
    }
  }
  return true;
}

void Run::settle_at(double t, const double* y) {
  stopped = true;
  status = Status::Converged;
  t_good = t;
  y_good = Eigen::Map<const Eigen::VectorXd>(y, n);
}

}  // namespace detail

// ---------------------------------------------------------------------------
// integrate
// ---------------------------------------------------------------------------

IntegrationResult detail::run_integration(const IntegrationOptions& options, const Eigen::VectorXd& y0,
                                          const Eigen::VectorXd& first_sample,
                                          const std::function<void(detail::Run&)>& driver) {
  const auto wall_start = std::chrono::steady_clock::now();
  IntegrationResult result;
  result.method = options.method;
  result.t_final_s = options.t_start_s;
  if (!y0.allFinite()) {
    result.status = Status::InvalidInput;
    result.message = "y0 has a non-finite entry";
    return result;
  }
  const double bound = options.divergence_bound > 0.0
                           ? options.divergence_bound
                           : kDivergenceFactor * std::max(1.0, y0.cwiseAbs().maxCoeff());
  if (y0.cwiseAbs().maxCoeff() > bound) {
    result.status = Status::InvalidInput;
    result.message = "|y0|_inf = " + format_double(y0.cwiseAbs().maxCoeff()) + " exceeds divergence_bound " +
                     format_double(bound);
    result.final_state = y0;
    return result;
  }

  detail::Run run(options, y0.size(), detail::effective_sample_dt(options), bound, first_sample.size());
  run.y_good = y0;
  run.monitor.push(first_sample.data());
  if (options.progress) options.progress(options.t_start_s, options.t_end_s);
  driver(run);
  result.t_final_s = run.t_good;
  result.final_state = run.y_good;
  result.steps = run.steps;
  result.rhs_evaluations = run.rhs_evaluations;
  result.jacobian_evaluations = run.jacobian_evaluations;
  run.monitor.finish(result);

  std::ostringstream os;
  os.precision(6);
  if (run.stopped) {
    result.status = run.status;
    if (run.status == Status::Converged) {
      os << "settled at t = " << result.t_final_s << " s after " << result.envelope_amplitude.size()
         << " periods (reference y[" << result.reference_component << "], last relative amplitude change "
         << result.last_relative_change << ", settle_tolerance " << options.settle_tolerance << ")";
      result.message = os.str();
    } else {
      result.message = run.message;
    }
  } else if (!options.stop_when_settled) {
    result.status = Status::Converged;
    os << "reached t_end_s = " << options.t_end_s << " s" << (result.settled ? " (the cycle settled)" : " (not settled)");
    result.message = os.str();
  } else {
    const auto& a = result.envelope_amplitude;
    const double tol = options.settle_tolerance;
    const bool decaying = a.size() >= 3 && a[a.size() - 1] < (1.0 - tol) * a[a.size() - 2] &&
                          a[a.size() - 2] < (1.0 - tol) * a[a.size() - 3];
    if (a.empty()) {
      result.status = Status::NotFound;
      os << "no oscillation detected on the monitored components up to t_end_s = " << options.t_end_s << " s";
    } else if (decaying) {
      result.status = Status::NotFound;
      os << "the oscillation is decaying at t_end_s = " << options.t_end_s << " s (relative amplitude change "
         << result.last_relative_change << " per period): no limit cycle";
    } else {
      result.status = Status::MaxIterations;
      os << "t_end_s = " << options.t_end_s << " s reached before the cycle settled (last relative amplitude change "
         << result.last_relative_change << " per period over " << a.size() << " periods; settle_tolerance " << tol
         << ")";
    }
    result.message = os.str();
  }
  if (options.progress) options.progress(result.t_final_s, options.t_end_s);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

IntegrationResult integrate(const FirstOrderSystem& system, const Eigen::VectorXd& y0,
                            const IntegrationOptions& options) {
  const Eigen::Index n = system.dimension();
  options.validate(n);
  if (y0.size() != n)
    throw std::invalid_argument("whirl::integrate: y0 has " + std::to_string(y0.size()) +
                                " entries but the system has dimension " + std::to_string(n));
  return detail::run_integration(options, y0, y0, [&](detail::Run& run) {
    switch (options.method) {
      case IntegrationMethod::Rk4:
        detail::run_rk4(system, y0, options.step_s > 0.0 ? options.step_s : detail::effective_sample_dt(options), run);
        break;
      case IntegrationMethod::Adaptive: detail::run_erk(system, y0, run); break;
      case IntegrationMethod::Implicit: detail::run_cvode(system, y0, run); break;
    }
  });
}

std::string IntegrationResult::report() const {
  std::ostringstream os;
  os.precision(6);
  os << "integrate (" << to_string(method) << "): " << to_string(status) << " - " << message << "\n";
  os << "  t_final " << t_final_s << " s, steps " << steps << ", rhs evaluations " << rhs_evaluations;
  if (jacobian_evaluations > 0) os << ", jacobians " << jacobian_evaluations;
  os << ", wall " << wall_s << " s\n";
  if (cycle_measured) {
    const auto& r = components[static_cast<std::size_t>(reference_component)];
    os << "  cycle over " << measured_periods << " periods: period " << period_s << " s (" << frequency_hz
       << " Hz); y[" << reference_component << "] half peak-to-peak " << r.half_peak_to_peak << ", mean " << r.mean
       << "\n";
  } else {
    os << "  no whole period measured\n";
  }
  if (growth_rate_per_s) os << "  transient growth rate " << *growth_rate_per_s << " 1/s\n";
  return os.str();
}

}  // namespace whirl
