# Sources of this stage are added to the whirl library here.
target_sources(whirl PRIVATE harmonic_balance.cpp newton_matrix.cpp)
target_sources(whirl PRIVATE limit_cycle.cpp)  # reduced chain and full-system HB on models (lead)
