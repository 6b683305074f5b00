/// \file sundials.cpp
/// The SUNDIALS drivers of whirl::integrate: ARKODE ERKStep (explicit embedded
/// Runge-Kutta, IntegrationMethod::Adaptive) and CVODE BDF with a dense direct
/// linear solver and the system's analytic Jacobian (IntegrationMethod::Implicit).
/// Both run in one-step mode with a stop time at t_end; the uniform samples come
/// from the integrators' dense output (ERKStepGetDky, CVodeGetDky).

#include <cstdio>  // arkode_butcher.h uses FILE without including it
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sundials_detail.hpp"

namespace whirl::detail {

namespace {

/// What the C callbacks see through user_data.
struct Callback {
  const FirstOrderSystem* system = nullptr;
  Eigen::Index n = 0;
  long rhs_calls = 0;
  long jacobian_calls = 0;
  std::string last_error;          // the last SUNDIALS error message (error_callback)
  std::exception_ptr exception;    // an exception thrown by the system, rethrown after the call
};

// y' = f(y). A non-finite state or derivative is a recoverable failure: the
// integrator retries with a smaller step (the divergence check then decides).
int rhs_callback(realtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* cb = static_cast<Callback*>(user_data);
  const Eigen::Map<const Eigen::VectorXd> ym(N_VGetArrayPointer(y), cb->n);
  Eigen::Map<Eigen::VectorXd> fm(N_VGetArrayPointer(ydot), cb->n);
  if (!ym.allFinite()) return 1;
  try {
    cb->system->rhs(ym, fm);
  } catch (...) {
    cb->exception = std::current_exception();
    return -1;
  }
  ++cb->rhs_calls;
  return fm.allFinite() ? 0 : 1;
}

// df/dy into the column-major dense SUNMatrix (ldim = n).
int jacobian_callback(realtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user_data, N_Vector,
                      N_Vector, N_Vector) {
  auto* cb = static_cast<Callback*>(user_data);
  const Eigen::Map<const Eigen::VectorXd> ym(N_VGetArrayPointer(y), cb->n);
  Eigen::Map<Eigen::MatrixXd> jm(SUNDenseMatrix_Data(jac), cb->n, cb->n);
  try {
    cb->system->jacobian(ym, jm);
  } catch (...) {
    cb->exception = std::current_exception();
    return -1;
  }
  ++cb->jacobian_calls;
  return jm.allFinite() ? 0 : 1;
}

struct ErkDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

// Dense output of the explicit method: the Hermite interpolant through the last
// three accepted states with their derivatives (nodes t_{n-1}, t_n, t_{n+1}:
// degree 5, local error O(h^6); degree 3 on the first step). It costs one f
// evaluation per step, where ARKODE's Hermite dense output of degree 4-5 costs
// 1-4 per sample (measured) and its Lagrange one loses accuracy when a step
// spans many samples. Newton form on the doubled nodes, updated in place.
class HermiteHistory {
 public:
  explicit HermiteHistory(Eigen::Index n) {
    for (auto& v : y_) v.resize(n);
    for (auto& v : f_) v.resize(n);
    for (auto& v : w_) v.resize(n);
  }
  /// Appends the accepted state (t, y) with f = f(y).
  template <class Y, class F>
  void push(double t, const Y& y, const F& f) {
    head_ = (head_ + 1) % 3;
    t_[head_] = t;
    y_[head_] = y;
    f_[head_] = f;
    count_ = std::min(count_ + 1, 3);
    // doubled nodes, oldest first
    m_ = 2 * count_;
    for (int k = 0; k < count_; ++k) {
      const int slot = (head_ + 3 - (count_ - 1 - k)) % 3;
      z_[2 * k] = z_[2 * k + 1] = t_[slot];
      w_[2 * k] = y_[slot];
      w_[2 * k + 1] = y_[slot];
      slot_[2 * k] = slot_[2 * k + 1] = slot;
    }
    for (int k = 1; k < m_; ++k) {
      for (int i = m_ - 1; i >= k; --i) {
        if (k == 1 && z_[i] == z_[i - 1]) {
          w_[i] = f_[slot_[i]];
        } else {
          w_[i] = (w_[i] - w_[i - 1]) / (z_[i] - z_[i - k]);
        }
      }
    }
  }
  /// The interpolant at t (between the last two nodes) into out.
  template <class Out>
  void evaluate(double t, Out& out) const {
    out = w_[m_ - 1];
    for (int k = m_ - 2; k >= 0; --k) out = w_[k] + (t - z_[k]) * out;
  }

 private:
  std::array<double, 3> t_{};
  std::array<Eigen::VectorXd, 3> y_, f_;
  std::array<Eigen::VectorXd, 6> w_;
  std::array<double, 6> z_{};
  std::array<int, 6> slot_{};
  int head_ = 2, count_ = 0, m_ = 0;
};

struct TableDeleter {
  void operator()(ARKodeButcherTable b) const { ARKodeButcherTable_Free(b); }
};
using TablePtr = std::unique_ptr<std::remove_pointer_t<ARKodeButcherTable>, TableDeleter>;

// SUNDIALS <= 6.6.2 (Debian ships 6.4.1) treats every explicit table with
// c_s = 1 as first-same-as-last and reuses the last stage's f as f(y_{n+1})
// (llnl/sundials issue #311, fixed in 6.7.0 by PR #324). Verner 8(5)6 and
// Fehlberg 13(7)8 have c_s = 1 without being FSAL: the step then drops to order
// ~3 (measured with a fixed step on x'' = -x). We append the stage
// Y_{s+1} = y_n + h sum_j b_j F_j (row b, c = 1, weights 0): the table becomes
// genuinely FSAL, the reuse correct, and the cost per step unchanged (s + 1
// evaluations, as for the original method with f(y_{n+1}) recomputed).
TablePtr load_erk_table(ARKODE_ERKTableID id) {
  TablePtr table(ARKodeButcherTable_LoadERK(id));
  if (!table) throw std::runtime_error("whirl::integrate: ARKodeButcherTable_LoadERK failed");
  const int s = table->stages;
  bool last_row_is_b = true;
  for (int j = 0; j < s; ++j) last_row_is_b = last_row_is_b && table->A[s - 1][j] == table->b[j];
  if (table->c[s - 1] != 1.0 || last_row_is_b) return table;
  const int t = s + 1;
  std::vector<realtype> c(static_cast<std::size_t>(t)), a(static_cast<std::size_t>(t * t), 0.0),
      b(static_cast<std::size_t>(t), 0.0), d(static_cast<std::size_t>(t), 0.0);
  for (int i = 0; i < s; ++i) {
    c[static_cast<std::size_t>(i)] = table->c[i];
    b[static_cast<std::size_t>(i)] = table->b[i];
    d[static_cast<std::size_t>(i)] = table->d[i];
    for (int j = 0; j < s; ++j) a[static_cast<std::size_t>(i * t + j)] = table->A[i][j];
    a[static_cast<std::size_t>(s * t + i)] = table->b[i];
  }
  c[static_cast<std::size_t>(s)] = 1.0;
  TablePtr fsal(ARKodeButcherTable_Create(t, table->q, table->p, c.data(), a.data(), b.data(), d.data()));
  if (!fsal) throw std::runtime_error("whirl::integrate: ARKodeButcherTable_Create failed");
  return fsal;
}

}  // namespace

void run_erk(const FirstOrderSystem& system, const Eigen::VectorXd& y0, Run& run) {
  const IntegrationOptions& o = run.options;
  Callback cb;
  cb.system = &system;
  cb.n = y0.size();
  ContextPtr ctx = make_context();
  VectorPtr y = make_vector(y0, ctx.get());
  VectorPtr sample = make_vector(y0, ctx.get());
  std::unique_ptr<void, ErkDeleter> mem(ERKStepCreate(rhs_callback, o.t_start_s, y.get(), ctx.get()));
  if (!mem) throw std::runtime_error("whirl::integrate: ERKStepCreate failed");
  void* m = mem.get();
  require(ERKStepSetUserData(m, &cb), "ERKStepSetUserData");
  require(ERKStepSetErrHandlerFn(m, error_callback, &cb.last_error), "ERKStepSetErrHandlerFn");
  ARKODE_ERKTableID table = ARKODE_VERNER_8_5_6;
  switch (o.adaptive_table) {
    case AdaptiveTable::Verner65: table = ARKODE_VERNER_8_5_6; break;
    case AdaptiveTable::DormandPrince54: table = ARKODE_DORMAND_PRINCE_7_4_5; break;
    case AdaptiveTable::Fehlberg78: table = ARKODE_FEHLBERG_13_7_8; break;
  }
  const TablePtr butcher = load_erk_table(table);
  require(ERKStepSetTable(m, butcher.get()), "ERKStepSetTable");
  require(ERKStepSStolerances(m, o.rtol, o.atol), "ERKStepSStolerances");
  // The samples come from HermiteHistory, never from ERKStepGetDky; ARKODE's
  // Lagrange module is the cheapest to keep updated (it stores y only; degree 1
  // keeps one vector).
  require(ERKStepSetInterpolantType(m, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType");
  require(ERKStepSetInterpolantDegree(m, 1), "ERKStepSetInterpolantDegree");
  require(ERKStepSetStopTime(m, o.t_end_s), "ERKStepSetStopTime");
  require(ERKStepSetMaxNumSteps(m, o.max_steps), "ERKStepSetMaxNumSteps");
  if (o.initial_step_s > 0.0) require(ERKStepSetInitStep(m, o.initial_step_s), "ERKStepSetInitStep");
  if (o.max_step_s > 0.0) require(ERKStepSetMaxStep(m, o.max_step_s), "ERKStepSetMaxStep");

  HermiteHistory history(cb.n);
  Eigen::VectorXd f(cb.n);
  const Eigen::Map<const Eigen::VectorXd> ym(N_VGetArrayPointer(y.get()), cb.n);
  Eigen::Map<Eigen::VectorXd> sm(N_VGetArrayPointer(sample.get()), cb.n);
  system.rhs(y0, f);
  ++cb.rhs_calls;
  history.push(o.t_start_s, y0, f);
  drive(
      run, cb.exception, N_VGetArrayPointer(y.get()), N_VGetArrayPointer(sample.get()),
      [&](double& t) {
        realtype tret = t;
        const int flag = ERKStepEvolve(m, o.t_end_s, y.get(), &tret, ARK_ONE_STEP);
        t = tret;
        if (flag < 0 && !cb.exception) {
          fail(run, cb.last_error, failure_status(flag, 0, 0, ARK_TOO_MUCH_WORK), "ARKODE ERKStep", t, flag,
               flag_name(ERKStepGetReturnFlagName(flag)));
        } else if (flag >= 0 && ym.allFinite()) {
          system.rhs(ym, f);
          ++cb.rhs_calls;
          history.push(t, ym, f);
        }
        return flag;
      },
      [&](double ts) -> const double* {
        history.evaluate(ts, sm);
        return sm.data();
      });
  run.rhs_evaluations += cb.rhs_calls;
}

void run_cvode(const FirstOrderSystem& system, const Eigen::VectorXd& y0, Run& run) {
  const IntegrationOptions& o = run.options;
  Callback cb;
  cb.system = &system;
  cb.n = y0.size();
  const auto n = static_cast<sunindextype>(y0.size());
  ContextPtr ctx = make_context();
  VectorPtr y = make_vector(y0, ctx.get());
  VectorPtr sample = make_vector(y0, ctx.get());
  std::unique_ptr<void, CvodeDeleter> mem(CVodeCreate(CV_BDF, ctx.get()));
  if (!mem) throw std::runtime_error("whirl::integrate: CVodeCreate failed");
  void* m = mem.get();
  require(CVodeInit(m, rhs_callback, o.t_start_s, y.get()), "CVodeInit");
  require(CVodeSetUserData(m, &cb), "CVodeSetUserData");
  require(CVodeSetErrHandlerFn(m, error_callback, &cb.last_error), "CVodeSetErrHandlerFn");
  require(CVodeSStolerances(m, o.rtol, o.atol), "CVodeSStolerances");
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> a(SUNDenseMatrix(n, n, ctx.get()));
  if (!a) throw std::runtime_error("whirl::integrate: SUNDenseMatrix failed");
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> ls(SUNLinSol_Dense(y.get(), a.get(), ctx.get()));
  if (!ls) throw std::runtime_error("whirl::integrate: SUNLinSol_Dense failed");
  require(CVodeSetLinearSolver(m, ls.get(), a.get()), "CVodeSetLinearSolver");
  require(CVodeSetJacFn(m, jacobian_callback), "CVodeSetJacFn");
  require(CVodeSetStopTime(m, o.t_end_s), "CVodeSetStopTime");
  require(CVodeSetMaxNumSteps(m, o.max_steps), "CVodeSetMaxNumSteps");
  if (o.initial_step_s > 0.0) require(CVodeSetInitStep(m, o.initial_step_s), "CVodeSetInitStep");
  if (o.max_step_s > 0.0) require(CVodeSetMaxStep(m, o.max_step_s), "CVodeSetMaxStep");

  drive(
      run, cb.exception, N_VGetArrayPointer(y.get()), N_VGetArrayPointer(sample.get()),
      [&](double& t) {
        realtype tret = t;
        const int flag = CVode(m, o.t_end_s, y.get(), &tret, CV_ONE_STEP);
        t = tret;
        if (flag < 0 && !cb.exception)
          fail(run, cb.last_error, failure_status(flag, CV_LSETUP_FAIL, CV_LSOLVE_FAIL, CV_TOO_MUCH_WORK), "CVODE BDF", t,
               flag, flag_name(CVodeGetReturnFlagName(flag)));
        return flag;
      },
      [&](double ts) -> const double* {
        const int flag = CVodeGetDky(m, ts, 0, sample.get());
        if (flag < 0) {
          fail(run, cb.last_error, Status::Diverged, "CVodeGetDky", ts, flag, flag_name(CVodeGetReturnFlagName(flag)));
          return nullptr;
        }
        return N_VGetArrayPointer(sample.get());
      });
  run.rhs_evaluations += cb.rhs_calls;
  run.jacobian_evaluations += cb.jacobian_calls;
}

}  // namespace whirl::detail
