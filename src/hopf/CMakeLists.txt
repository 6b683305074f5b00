target_sources(whirl PRIVATE hopf.cpp map.cpp hopf_curve.cpp)
