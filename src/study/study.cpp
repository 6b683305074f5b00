#include "whirl/study.hpp"

#include <cmath>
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

namespace {

/// The cycles of a point whose Hopf point on `m` (the model, or an FE model's reduction) is found.
void add_cycles(StudyPoint& p, const Model& m, const StudyOptions& options) {
  LimitCycleOptions c = options.cycle;
  c.hopf = p.hopf;
  p.cycle = compute_limit_cycle(m, c);
  if (options.reduced_too && options.cycle.method != LimitCycleMethod::Reduced &&
      !m.assemble().unilateral_element()) {  // the reduced chain needs a polynomial law
    LimitCycleOptions r = c;
    r.method = LimitCycleMethod::Reduced;
    r.harmonics = 0;
    p.reduced = compute_limit_cycle(m, r);
  }
}

StudyPoint lumped_point(const Model& m, const StudyOptions& options) {
  StudyPoint p;
  HopfOptions ho;
  ho.parameter = options.cycle.parameter;
  p.hopf = find_hopf(m, ho);
  if (p.hopf.ok() && options.limit_cycles) add_cycles(p, m, options);
  return p;
}

/// An FE model: the reduction made at this value and its Hopf point, the full model's sparse
/// Hopf point (which reports its failures as a status), then the reduction's cycles with the
/// amplitudes mapped to the full DOFs.
StudyPoint fe_point(const Model& m, const StudyOptions& options) {
  StudyPoint p;
  HopfOptions ho;
  ho.parameter = options.cycle.parameter;
  if (options.fe.reduced_hopf_in_band) ho.max_hz = options.fe.band.max_hz;
  std::optional<ReducedHopf> r;
  try {  // first: a model that cannot be reduced is invalid input (std::invalid_argument, not caught)
    r = reduce_with_hopf(m, options.fe.reduction, ho);
  } catch (const std::runtime_error& e) {  // no equilibrium or no modes at this value: the point fails
    p.hopf.status = Status::NotFound;
    p.hopf.parameter = ho.parameter;
    p.hopf.message = e.what();
  }
  if (options.fe.full_hopf) {
    HopfOptions full = ho;
    full.max_hz.reset();
    p.full_hopf = find_hopf(m, full, options.fe.band);
  }
  if (!r) return p;
  p.hopf = r->hopf;
  p.coordinates = r->reduction.size();
  p.reduced_model = r->reduction.model;
  if (!p.hopf.ok() || !options.limit_cycles) return p;
  add_cycles(p, r->reduction.model, options);
  if (p.cycle->ok()) p.full_cycle_amplitudes = full_half_peak_to_peak(r->reduction, p.cycle->displacements);
  if (p.reduced && p.reduced->ok())
    p.full_reduced_amplitudes = full_half_peak_to_peak(r->reduction, p.reduced->displacements);
  return p;
}

}  // namespace

std::pair<std::string, Status> StudyPoint::first_failure() const {
  if (full_hopf && !full_hopf->ok()) return {"full-hopf", full_hopf->status};
  if (!hopf.ok()) return {"hopf", hopf.status};
  if (cycle && !cycle->ok()) return {"cycle", cycle->status};
  if (reduced && !reduced->ok()) return {"reduced", reduced->status};
  return {"", Status::Converged};
}

StudyResult run_study(const Model& model, const StudyOptions& options) {
  options.validate();
  (void)model.parameter(options.parameter);
  StudyResult out;
  out.parameter = options.parameter;
  out.status = Status::Converged;
  out.fe = options.fe.enabled.value_or(model.has_matrices());
  if (out.fe)
    for (const auto& d : model.dofs()) out.dof_names.push_back(d.name);
  else
    out.dof_names = model.assemble().dof_names();
  int done = 0;
  const int total = static_cast<int>(options.values.size());
  for (double v : options.values) {
    Model m = model;
    m.set(options.parameter, v);
    StudyPoint p = out.fe ? fe_point(m, options) : lumped_point(m, options);
    p.value = v;
    // The paper's chain beside a cycle is a comparison: its failure is the point's, not the study's.
    if (const auto [stage, status] = p.first_failure(); out.status == Status::Converged && stage != "reduced")
      out.status = status;
    out.points.push_back(std::move(p));
    if (options.progress) options.progress(++done, total);
  }
  std::ostringstream os;
  os << "study over " << total << " values of " << options.parameter
     << (out.fe ? " (FE model: the Hopf points and cycles of its reduction at each value; docs/fe-models.md)" : "")
     << (out.status == Status::Converged ? "" : ": some points failed (see each point)");
  out.message = os.str();
  return out;
}

namespace {

/// The DOFs whose amplitudes the text report shows: the paper's five, where the model has them.
std::vector<std::string> shown_dofs(const StudyResult& r) {
  std::vector<std::string> shown;
  if (r.fe || r.points.empty() || !r.points.front().cycle || !r.points.front().cycle->ok()) return shown;
  for (const char* d : {"xs", "xr", "ths", "thr", "phis"})
    for (const auto& n : r.points.front().cycle->dof_names)
      if (n == d) shown.push_back(n);
  return shown;
}

/// One point's cycle columns: the shown DOFs' amplitudes, or (FE) the largest full-DOF one and its DOF.
void cycle_columns(std::ostream& os, const StudyResult& r, const StudyPoint& p, const std::vector<std::string>& shown) {
  const LimitCycleResult& c = *p.cycle;
  os << std::setw(14) << c.frequency_hz << std::scientific << std::setprecision(4);
  for (const auto& n : shown)
    for (std::size_t i = 0; i < c.dof_names.size(); ++i)
      if (c.dof_names[i] == n) os << std::setw(13) << c.half_peak_to_peak[static_cast<Eigen::Index>(i)];
  if (r.fe) {
    Eigen::Index i = 0;
    const double largest = p.full_cycle_amplitudes.maxCoeff(&i);
    os << std::setw(13) << largest << std::setw(10) << r.dof_names[static_cast<std::size_t>(i)];
  }
  os << std::defaultfloat << std::setw(15) << c.criticality << std::setw(10) << std::setprecision(3)
     << c.diagnostics.contact_margin << std::setw(10)
     << (c.cycles.empty() || !c.cycles.front().cycle.floquet_computed ? "-"
                                                                      : (c.cycles.front().cycle.stable ? "yes" : "no"));
}

/// FE: the full model's Hopf point and the reduction's relative error against it, "other mode"
/// when the two crossings' frequencies differ by more than 2 % (not the same mode).
void full_hopf_columns(std::ostream& os, const StudyPoint& p) {
  if (!p.full_hopf || !p.full_hopf->ok()) {
    os << std::setw(14) << "-" << std::setw(14) << "-" << std::setw(12) << "-" << std::setw(15) << "-";
    return;
  }
  const HopfResult& full = *p.full_hopf;
  os << std::setw(14) << std::setprecision(8) << full.critical_value << std::setw(14) << std::setprecision(6)
     << full.frequency_hz << std::setw(12);
  if (std::abs(p.hopf.frequency_hz - full.frequency_hz) > 0.02 * full.frequency_hz)
    os << "other mode";
  else
    os << std::setprecision(2) << std::scientific << (p.hopf.critical_value - full.critical_value) / full.critical_value
       << std::defaultfloat;
  os << std::setw(15) << (full.lyapunov ? (full.lyapunov->supercritical ? "supercritical" : "subcritical") : "-");
}

/// The variant of the first converged cycle ("hb", "reduced"), for the footnote.
std::string cycle_variant(const StudyResult& r) {
  for (const auto& p : r.points)
    if (p.cycle && p.cycle->ok()) return p.cycle->variant;
  return "";
}

}  // namespace

std::string StudyResult::report() const {
  std::ostringstream os;
  os << message << '\n';
  if (points.empty()) return os.str();
  const std::string& bp = points.front().hopf.parameter;
  const bool cycles = points.front().cycle.has_value();
  const std::vector<std::string> shown = shown_dofs(*this);
  os << "  " << std::setw(12) << parameter << std::setw(14) << bp + "0" << std::setw(14) << "f0 (Hz)";
  if (fe)
    os << std::setw(14) << bp + "0 full" << std::setw(14) << "f0 full" << std::setw(12) << "error" << std::setw(15)
       << "full crit.";
  if (cycles) os << std::setw(14) << "f cycle (Hz)";
  for (const auto& n : shown) os << std::setw(13) << n;
  if (cycles && fe) os << std::setw(13) << "largest (m)" << std::setw(10) << "at DOF";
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
    if (fe) full_hopf_columns(os, p);
    if (p.cycle && p.cycle->ok())
      cycle_columns(os, *this, p, shown);
    else if (p.cycle)
      os << "  cycle: " << p.cycle->message;
    if (p.full_hopf && !p.full_hopf->ok()) os << "  full model: " << p.full_hopf->message;
    os << '\n';
  }
  if (fe)
    os << "  (" << bp << "0, f0 and the cycles: the reduction's; " << bp
       << "0 full, f0 full: the full model's own Hopf point (sparse path, its band); error: the reduction's "
       << bp << "0 relative to it, or 'other mode' where the two crossings are not the same mode; full crit.: "
       << "the full model's normal form there, docs/fe-models.md)\n";
  if (cycles)
    os << "  (half peak-to-peak amplitudes of the " << cycle_variant(*this) << " cycles" << (fe ? ", largest over the full DOFs" : "")
       << "; margin: least contact stress over the cycle / static mean stress, < 0 where the discs "
          "separate)\n";
  return os.str();
}

}  // namespace whirl
