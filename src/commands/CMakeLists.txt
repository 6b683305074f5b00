target_sources(whirl PRIVATE commands.cpp)
