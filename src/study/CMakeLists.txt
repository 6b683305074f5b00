target_sources(whirl PRIVATE study.cpp)
