target_sources(whirl PRIVATE eigen.cpp)
