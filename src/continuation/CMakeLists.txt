# Sources of this stage are added to the whirl library here.
target_sources(whirl PRIVATE floquet.cpp)       # Floquet multipliers: monodromy and Hill's method
target_sources(whirl PRIVATE continuation.cpp)  # pseudo-arclength continuation of the cycle branch
target_sources(whirl PRIVATE branch_from_hopf.cpp)  # the branch of a model from its Hopf point
target_sources(whirl PRIVATE fold_of_cycles.cpp)  # the fold of cycles in two parameters (extended system)
target_sources(whirl PRIVATE nonlinear_boundary.cpp)  # its model level: from the generalised Hopf point
