target_sources(whirl PRIVATE polynomial_system.cpp expand_branch.cpp)
target_sources(whirl PRIVATE centre_manifold.cpp validity.cpp)
target_sources(whirl PRIVATE modal_reduction.cpp)
