target_sources(whirl PRIVATE expression.cpp model.cpp mechanical_system.cpp)
