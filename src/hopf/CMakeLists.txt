target_sources(whirl PRIVATE hopf.cpp map.cpp)
