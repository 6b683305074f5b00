target_sources(whirl PRIVATE equilibrium.cpp heap.cpp)
