// The reduced chain's cycle judged against the validity of its centre manifold.

#include <sstream>

#include "whirl/limit_cycle.hpp"

namespace whirl {

LimitCycleResult check_manifold_validity(LimitCycleResult r) {
  const double residual = r.diagnostics.invariance_residual;
  if (r.method != LimitCycleMethod::Reduced || !r.ok() || !(residual > kManifoldValidityLimit)) return r;
  std::ostringstream os;
  os << "outside the centre manifold's validity: relative invariance residual " << residual << " on the cycle (limit "
     << kManifoldValidityLimit << "), its amplitudes have no meaning; use a lower --order or --method hb";
  r.status = Status::Diverged;
  r.message = os.str();
  return r;
}

}  // namespace whirl
