#pragma once
/// \file sundials_detail.hpp
/// What the SUNDIALS drivers share (ARKODE and CVODE in sundials.cpp, IDA in
/// sparse_integrate.cpp): owning handles, setup checks, failure reporting and the
/// step-and-sample loop.

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "integrate_detail.hpp"

namespace whirl::detail {

/// SUNDIALS error handler; eh_data is the std::string that keeps the last error message.
inline void error_callback(int error_code, const char* module, const char* function, char* msg, void* eh_data) {
  if (error_code >= 0) return;  // warnings are not failures
  *static_cast<std::string*>(eh_data) =
      std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
struct MatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};

inline ContextPtr make_context() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
    throw std::runtime_error("whirl::integrate: SUNContext_Create failed");
  return ContextPtr(ctx);
}

inline VectorPtr make_vector(const Eigen::VectorXd& values, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(static_cast<sunindextype>(values.size()), ctx);
  if (v == nullptr) throw std::runtime_error("whirl::integrate: N_VNew_Serial failed");
  // Fused kernels (one loop for a linear combination of the stage vectors instead of
  // one call per vector): the vector operations, not the right-hand side, dominate
  // the cost of a step on models of a few tens of states.
  N_VEnableFusedOps_Serial(v, SUNTRUE);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(v), values.size()) = values;
  return VectorPtr(v);
}

// A SUNDIALS setup call must not fail with valid options; if it does it is a bug.
inline void require(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("whirl::integrate: ") + call + " failed with flag " + std::to_string(flag));
}

inline std::string flag_name(char* name) {
  std::string s = name ? name : "unknown flag";
  std::free(name);  // the *GetReturnFlagName functions return malloc'ed strings
  return s;
}

// Status of a failed integrator call: a failed linear solve is Singular, the
// rest (error-test or Newton failures, step size collapsing onto t) mean the
// trajectory cannot be followed any further.
inline Status failure_status(int flag, int lsetup_fail, int lsolve_fail, int too_much_work) {
  if (flag == lsetup_fail || flag == lsolve_fail) return Status::Singular;
  if (flag == too_much_work) return Status::MaxIterations;
  return Status::Diverged;
}

inline void fail(Run& run, const std::string& last_error, Status status, const char* integrator, double t, int flag,
          const std::string& name) {
  run.status = status;
  run.stopped = true;
  std::ostringstream os;
  os.precision(9);
  os << integrator << " failed at t = " << t << " s with " << name << " (flag " << flag << ")";
  if (!last_error.empty()) os << ": " << last_error;
  run.message = os.str();
}

// The loop shared by the integrators: one internal step, the divergence check of
// the state y, the samples inside the step, the step bookkeeping. dense(ts) puts the
// state at ts into `full` and returns the monitored sample (nullptr on failure).
template <class Step, class Dense>
void drive(Run& run, const std::exception_ptr& exception, const double* yd, const double* full, Step&& step,
           Dense&& dense) {
  const double t_end = run.options.t_end_s;
  while (!run.stopped) {
    double t = run.t_good;
    const int flag = step(t);
    if (exception) std::rethrow_exception(exception);
    if (flag < 0) return;  // step() reported the failure
    ++run.steps;
    if (!run.check_state(t, yd, "y")) return;
    while (!run.monitor.exhausted() && run.monitor.next_time() <= t) {
      const double ts = run.monitor.next_time();
      const double* sample = dense(ts);
      if (exception) std::rethrow_exception(exception);
      if (sample == nullptr) return;
      if (run.monitor.push(sample) == SampleAction::Settled) {
        run.settle_at(ts, full);
        return;
      }
    }
    if (!run.accept_step(t, yd)) return;
    if (t >= t_end) return;
  }
}

}  // namespace whirl::detail
