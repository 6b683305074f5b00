target_sources(whirl PRIVATE expression.cpp matrix_files.cpp model.cpp mechanical_system.cpp)
