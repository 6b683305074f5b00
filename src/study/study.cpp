#include "whirl/study.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace whirl {

void StudyOptions::validate() const {
  if (values.empty()) throw std::invalid_argument("StudyOptions::values must list at least one value of " + parameter);
  if (parameter == cycle.parameter)
    throw std::invalid_argument("StudyOptions: the studied parameter must differ from the bifurcation parameter ('" +
                                parameter + "')");
  cycle.validate();
}

StudyResult run_study(const Model& model, const StudyOptions& options) {
  options.validate();
  (void)model.parameter(options.parameter);
  StudyResult out;
  out.parameter = options.parameter;
  out.status = Status::Converged;
  int done = 0;
  const int total = static_cast<int>(options.values.size());
  for (double v : options.values) {
    Model m = model;
    m.set(options.parameter, v);
    StudyPoint p;
    p.value = v;
    HopfOptions ho;
    ho.parameter = options.cycle.parameter;
    p.hopf = find_hopf(m, ho);
    if (!p.hopf.ok()) out.status = p.hopf.status;
    if (p.hopf.ok() && options.limit_cycles) {
      LimitCycleOptions c = options.cycle;
      c.hopf = p.hopf;
      p.cycle = compute_limit_cycle(m, c);
      if (!p.cycle->ok() && out.status == Status::Converged) out.status = p.cycle->status;
      if (options.reduced_too && options.cycle.method != LimitCycleMethod::Reduced &&
          !m.assemble().unilateral_element()) {  // the reduced chain needs a polynomial law
        LimitCycleOptions r = c;
        r.method = LimitCycleMethod::Reduced;
        r.harmonics = 0;
        p.reduced = compute_limit_cycle(m, r);
      }
    }
    out.points.push_back(std::move(p));
    if (options.progress) options.progress(++done, total);
  }
  std::ostringstream os;
  os << "study over " << total << " values of " << options.parameter
     << (out.status == Status::Converged ? "" : ": some points failed (see each point)");
  out.message = os.str();
  return out;
}

std::string StudyResult::report() const {
  std::ostringstream os;
  os << message << '\n';
  if (points.empty()) return os.str();
  const std::string& bp = points.front().hopf.parameter;
  os << "  " << std::setw(12) << parameter << std::setw(14) << bp + "0" << std::setw(14) << "f0 (Hz)";
  const bool cycles = points.front().cycle.has_value();
  std::vector<std::string> shown;
  if (cycles && points.front().cycle->ok())
    for (const char* d : {"xs", "xr", "ths", "thr", "phis"})
      for (const auto& n : points.front().cycle->dof_names)
        if (n == d) shown.push_back(n);
  if (cycles) os << std::setw(14) << "f cycle (Hz)";
  for (const auto& n : shown) os << std::setw(13) << n;
  if (cycles) os << std::setw(15) << "criticality" << std::setw(10) << "margin" << std::setw(10) << "stable";
  os << '\n';
  for (const auto& p : points) {
    os << "  " << std::setw(12) << std::setprecision(6) << p.value;
    if (!p.hopf.ok()) {
      os << "  " << p.hopf.message << '\n';
      continue;
    }
    os << std::setw(14) << std::setprecision(8) << p.hopf.critical_value << std::setw(14) << std::setprecision(6)
       << p.hopf.frequency_hz;
    if (p.cycle && p.cycle->ok()) {
      os << std::setw(14) << p.cycle->frequency_hz;
      for (const auto& n : shown)
        for (std::size_t i = 0; i < p.cycle->dof_names.size(); ++i)
          if (p.cycle->dof_names[i] == n)
            os << std::setw(13) << std::scientific << std::setprecision(4)
               << p.cycle->half_peak_to_peak[static_cast<Eigen::Index>(i)] << std::defaultfloat;
      os << std::setw(15) << p.cycle->criticality << std::setw(10) << std::setprecision(3)
         << p.cycle->diagnostics.contact_margin << std::setw(10)
         << (p.cycle->cycles.empty() || !p.cycle->cycles.front().cycle.floquet_computed
                 ? "-"
                 : (p.cycle->cycles.front().cycle.stable ? "yes" : "no"));
    } else if (p.cycle) {
      os << "  cycle: " << p.cycle->message;
    }
    os << '\n';
  }
  if (cycles)
    os << "  (half peak-to-peak amplitudes of the " << points.front().cycle->variant
       << " cycles; margin: least contact stress over the cycle / static mean stress, < 0 where the discs "
          "separate)\n";
  return os.str();
}

}  // namespace whirl
