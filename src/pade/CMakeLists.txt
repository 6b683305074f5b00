# Sources of this stage are added to the whirl library here.
target_sources(whirl PRIVATE pade.cpp)
