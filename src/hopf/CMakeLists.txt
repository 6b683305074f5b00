target_sources(whirl PRIVATE hopf.cpp sparse_hopf.cpp sparse_lyapunov.cpp map.cpp hopf_curve.cpp)
