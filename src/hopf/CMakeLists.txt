target_sources(whirl PRIVATE hopf.cpp sparse_hopf.cpp map.cpp hopf_curve.cpp)
