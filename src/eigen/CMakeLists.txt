target_sources(whirl PRIVATE eigen.cpp sparse_eigen.cpp)
