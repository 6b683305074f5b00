#pragma once
/// \file status.hpp
/// The termination status shared by every solver (Ceres/Spectra style: numerical
/// failure is a status the caller must look at; contract violations throw).

#include <stdexcept>
#include <string_view>

namespace whirl {

/// How a solver stopped.
enum class Status {
  Converged,      ///< tolerances met
  MaxIterations,  ///< iteration budget exhausted before the tolerances were met
  Singular,       ///< a linear system was singular or too ill-conditioned to trust
  NotFound,       ///< the requested object (a root, a crossing, a cycle) does not exist in the range
  Diverged,       ///< the iteration or the trajectory left every sensible bound
  InvalidInput,   ///< the caller's data cannot be used (the message says why)
};

/// The environment cannot do what was asked (an output that cannot be written, a missing
/// plotting script or Python package): neither invalid input nor a numerical failure.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "converged", "max-iterations", ... (the spelling used in JSON output).
[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::Converged: return "converged";
    case Status::MaxIterations: return "max-iterations";
    case Status::Singular: return "singular";
    case Status::NotFound: return "not-found";
    case Status::Diverged: return "diverged";
    case Status::InvalidInput: return "invalid-input";
  }
  return "unknown";
}

}  // namespace whirl
