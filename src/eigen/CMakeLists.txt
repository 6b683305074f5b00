target_sources(whirl PRIVATE dense_lu.cpp eigen.cpp sparse_eigen.cpp)
