/// \file sparse_integrate.cpp
/// whirl::integrate_sparse: IDA (variable-order BDF) on the residual form of the sparse
/// model, with the CSC Jacobian [[cj I, -I], [K_t(q), cj M + C]] factorised by KLU
/// (docs/fe-models.md "Sparse time integration"). The run frame, the monitor and the
/// step-and-sample loop are those of integrate (integrate_detail.hpp, sundials_detail.hpp).

#include "whirl/sparse_integrate.hpp"

#include <ida/ida.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sundials_detail.hpp"

namespace whirl {

namespace {

using Pattern = Eigen::SparseMatrix<double, Eigen::ColMajor, sunindextype>;
using Map = Eigen::Map<Eigen::VectorXd>;
using ConstMap = Eigen::Map<const Eigen::VectorXd>;

/// What the C callbacks see through user_data.
struct Problem {
  const SparseSystem* system = nullptr;
  Eigen::Index n = 0;  // DOFs; the state has 2 n entries
  Pattern pattern;     // the fixed structure of the Jacobian (KLU refactorises on it)
  long residuals = 0;
  long jacobians = 0;
  std::string last_error;
  std::exception_ptr exception;
};

// The structure of [[cj I, -I], [K_t, cj M + C]] for every q: K_t's nonzeros are those
// of K and of the force elements' b a^T, whatever their values at q.
Pattern jacobian_pattern(const SparseSystem& s) {
  const Eigen::Index n = s.size();
  std::vector<Eigen::Triplet<double, sunindextype>> t;
  auto add = [&](Eigen::Index i, Eigen::Index j) { t.emplace_back(i, j, 1.0); };
  for (Eigen::Index j = 0; j < n; ++j) {
    add(j, j);
    add(j, n + j);
  }
  for (const SparseMatrix* m : {&s.stiffness, &s.mass, &s.damping}) {
    const Eigen::Index shift = m == &s.stiffness ? 0 : n;
    for (Eigen::Index j = 0; j < n; ++j)
      for (SparseMatrix::InnerIterator it(*m, j); it; ++it) add(n + it.row(), shift + j);
  }
  for (const auto& el : s.elements)
    for (const auto& p : el.points)
      for (const auto& [i, bv] : p.b)
        for (const auto& [j, av] : p.a) add(n + i, j);
  Pattern pattern(2 * n, 2 * n);
  pattern.setFromTriplets(t.begin(), t.end());
  pattern.makeCompressed();
  return pattern;
}

// F(t, y, y') = [q' - v; M v' + C v + K q - F - f_nl(q)]. Non-finite values are a
// recoverable failure: IDA retries with a smaller step (the divergence check decides).
int residual(realtype /*t*/, N_Vector yy, N_Vector yp, N_Vector rr, void* user_data) {
  auto* p = static_cast<Problem*>(user_data);
  const Eigen::Index n = p->n;
  const ConstMap y(N_VGetArrayPointer(yy), 2 * n), yd(N_VGetArrayPointer(yp), 2 * n);
  Map r(N_VGetArrayPointer(rr), 2 * n);
  if (!y.allFinite() || !yd.allFinite()) return 1;
  try {
    r.head(n) = yd.head(n) - y.tail(n);
    r.tail(n) = p->system->mass * yd.tail(n) + p->system->damping * y.tail(n) +
                p->system->static_residual(y.head(n));
  } catch (...) {
    p->exception = std::current_exception();
    return -1;
  }
  ++p->residuals;
  return r.allFinite() ? 0 : 1;
}

// dF/dy + cj dF/dy' into the CSC matrix, on the fixed pattern (IDA zeroes the whole
// matrix, structure included, before each call).
void fill_jacobian(const Problem& p, double cj, const Eigen::VectorXd& q, SUNMatrix jac) {
  const Eigen::Index n = p.n;
  sunindextype* ptr = SUNSparseMatrix_IndexPointers(jac);
  sunindextype* rows = SUNSparseMatrix_IndexValues(jac);
  double* data = SUNSparseMatrix_Data(jac);
  std::copy_n(p.pattern.outerIndexPtr(), 2 * n + 1, ptr);
  std::copy_n(p.pattern.innerIndexPtr(), p.pattern.nonZeros(), rows);
  std::fill_n(data, p.pattern.nonZeros(), 0.0);
  auto add = [&](Eigen::Index col, Eigen::Index row, double v) {
    sunindextype* first = rows + ptr[col];
    sunindextype* last = rows + ptr[col + 1];
    sunindextype* at = std::lower_bound(first, last, static_cast<sunindextype>(row));
    if (at == last || *at != row) throw std::logic_error("whirl::integrate_sparse: Jacobian entry outside its pattern");
    data[at - rows] += v;
  };
  const SparseMatrix kt = p.system->tangent_stiffness(q);
  const SparseMatrix mc = cj * p.system->mass + p.system->damping;
  for (Eigen::Index j = 0; j < n; ++j) {
    add(j, j, cj);
    add(n + j, j, -1.0);
    for (SparseMatrix::InnerIterator it(kt, j); it; ++it) add(j, n + it.row(), it.value());
    for (SparseMatrix::InnerIterator it(mc, j); it; ++it) add(n + j, n + it.row(), it.value());
  }
}

int jacobian(realtype /*t*/, realtype cj, N_Vector yy, N_Vector /*yp*/, N_Vector /*rr*/, SUNMatrix jac,
             void* user_data, N_Vector, N_Vector, N_Vector) {
  auto* p = static_cast<Problem*>(user_data);
  try {
    fill_jacobian(*p, cj, ConstMap(N_VGetArrayPointer(yy), p->n), jac);
  } catch (...) {
    p->exception = std::current_exception();
    return -1;
  }
  ++p->jacobians;
  return ConstMap(SUNSparseMatrix_Data(jac), SUNSparseMatrix_NNZ(jac)).allFinite() ? 0 : 1;
}

// y'(t_start) consistent with y0: (v, M^-1 (F + f_nl(q) - C v - K q)). On failure (M
// not positive definite, forces at y0 not finite) stops the run and returns false.
bool consistent_derivative(const SparseSystem& s, const Eigen::VectorXd& y0, Eigen::VectorXd& yp0, detail::Run& run) {
  const Eigen::Index n = s.size();
  const Eigen::SimplicialLDLT<SparseMatrix> ldlt(s.mass);
  run.stopped = ldlt.info() != Eigen::Success;
  if (run.stopped) {
    run.status = Status::Singular;
    run.message = "the mass matrix is not positive definite (sparse LDL^T failed): no initial acceleration";
    return false;
  }
  yp0.resize(2 * n);
  yp0.head(n) = y0.tail(n);
  yp0.tail(n) = ldlt.solve(-(s.static_residual(y0.head(n)) + s.damping * y0.tail(n)));
  return run.check_finite(run.options.t_start_s, yp0.data(), "y'(t_start)");
}

struct IdaDeleter {
  void operator()(void* mem) const { IDAFree(&mem); }
};

// IDA with KLU from y0 until the monitor is exhausted or the run stops.
void run_ida(const SparseSystem& system, const Eigen::VectorXd& y0, const SparseIntegrationOptions& so,
             detail::Run& run) {
  using namespace detail;
  const IntegrationOptions& o = so.integration;
  Problem p;
  p.system = &system;
  p.n = system.size();
  Eigen::VectorXd yp0;
  if (!consistent_derivative(system, y0, yp0, run)) return;
  p.pattern = jacobian_pattern(system);
  const double omega = so.velocity_scale_per_s > 0.0 ? so.velocity_scale_per_s
                                                    : 2.0 * std::numbers::pi / (200.0 * effective_sample_dt(o));
  Eigen::VectorXd atol(2 * p.n);
  atol << Eigen::VectorXd::Constant(p.n, o.atol), Eigen::VectorXd::Constant(p.n, o.atol * omega);

  ContextPtr ctx = make_context();
  VectorPtr y = make_vector(y0, ctx.get()), yp = make_vector(yp0, ctx.get());
  VectorPtr sample = make_vector(y0, ctx.get()), tolerances = make_vector(atol, ctx.get());
  std::unique_ptr<void, IdaDeleter> mem(IDACreate(ctx.get()));
  if (!mem) throw std::runtime_error("whirl::integrate_sparse: IDACreate failed");
  void* m = mem.get();
  require(IDAInit(m, residual, o.t_start_s, y.get(), yp.get()), "IDAInit");
  require(IDASetUserData(m, &p), "IDASetUserData");
  require(IDASetErrHandlerFn(m, error_callback, &p.last_error), "IDASetErrHandlerFn");
  require(IDASVtolerances(m, o.rtol, tolerances.get()), "IDASVtolerances");
  const auto size = static_cast<sunindextype>(2 * p.n);
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> a(
      SUNSparseMatrix(size, size, p.pattern.nonZeros(), CSC_MAT, ctx.get()));
  if (!a) throw std::runtime_error("whirl::integrate_sparse: SUNSparseMatrix failed");
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> ls(SUNLinSol_KLU(y.get(), a.get(), ctx.get()));
  if (!ls) throw std::runtime_error("whirl::integrate_sparse: SUNLinSol_KLU failed");
  require(IDASetLinearSolver(m, ls.get(), a.get()), "IDASetLinearSolver");
  require(IDASetJacFn(m, jacobian), "IDASetJacFn");
  require(IDASetStopTime(m, o.t_end_s), "IDASetStopTime");
  require(IDASetMaxNumSteps(m, o.max_steps), "IDASetMaxNumSteps");
  if (o.initial_step_s > 0.0) require(IDASetInitStep(m, o.initial_step_s), "IDASetInitStep");
  if (o.max_step_s > 0.0) require(IDASetMaxStep(m, o.max_step_s), "IDASetMaxStep");

  Eigen::VectorXd recorded(static_cast<Eigen::Index>(so.dofs.size()));
  const ConstMap full(N_VGetArrayPointer(sample.get()), 2 * p.n);
  drive(
      run, p.exception, N_VGetArrayPointer(y.get()), full.data(),
      [&](double& t) {
        realtype tret = t;
        const int flag = IDASolve(m, o.t_end_s, &tret, y.get(), yp.get(), IDA_ONE_STEP);
        t = tret;
        if (flag < 0 && !p.exception)
          fail(run, p.last_error, failure_status(flag, IDA_LSETUP_FAIL, IDA_LSOLVE_FAIL, IDA_TOO_MUCH_WORK), "IDA BDF",
               t, flag, flag_name(IDAGetReturnFlagName(flag)));
        return flag;
      },
      [&](double ts) -> const double* {
        const int flag = IDAGetDky(m, ts, 0, sample.get());
        if (flag < 0) {
          fail(run, p.last_error, Status::Diverged, "IDAGetDky", ts, flag, flag_name(IDAGetReturnFlagName(flag)));
          return nullptr;
        }
        recorded = full(so.dofs);
        return recorded.data();
      });
  run.rhs_evaluations += p.residuals;
  run.jacobian_evaluations += p.jacobians;
}

}  // namespace

void SparseIntegrationOptions::validate(Eigen::Index dofs_count) const {
  if (dofs.empty()) throw std::invalid_argument("whirl::SparseIntegrationOptions: dofs is empty; record at least one DOF");
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    if (dofs[k] < 0 || dofs[k] >= dofs_count)
      throw std::invalid_argument("whirl::SparseIntegrationOptions: dofs[" + std::to_string(k) + "] = " +
                                  std::to_string(dofs[k]) + " is not a DOF index in [0, " + std::to_string(dofs_count) +
                                  ")");
    if (std::find(dofs.begin(), dofs.begin() + static_cast<std::ptrdiff_t>(k), dofs[k]) !=
        dofs.begin() + static_cast<std::ptrdiff_t>(k))
      throw std::invalid_argument("whirl::SparseIntegrationOptions: dofs[" + std::to_string(k) + "] = " +
                                  std::to_string(dofs[k]) + " is repeated");
  }
  if (!(velocity_scale_per_s >= 0.0) || !std::isfinite(velocity_scale_per_s))
    throw std::invalid_argument("whirl::SparseIntegrationOptions: velocity_scale_per_s = " +
                                std::to_string(velocity_scale_per_s) + " is invalid; expected >= 0 (0 = automatic)");
  integration.validate(static_cast<Eigen::Index>(dofs.size()));
}

IntegrationResult integrate_sparse(const SparseSystem& system, const Eigen::VectorXd& y0,
                                   const SparseIntegrationOptions& options) {
  const Eigen::Index n = system.size();
  options.validate(n);
  if (y0.size() != 2 * n)
    throw std::invalid_argument("whirl::integrate_sparse: y0 has " + std::to_string(y0.size()) + " entries, the state (q, v) of " +
                                std::to_string(n) + " DOFs has " + std::to_string(2 * n));
  IntegrationOptions io = options.integration;
  io.method = IntegrationMethod::Implicit;
  const Eigen::VectorXd first = y0(options.dofs);
  return detail::run_integration(io, y0, first, [&](detail::Run& run) { run_ida(system, y0, options, run); });
}

}  // namespace whirl
