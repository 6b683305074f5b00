# The library, in the order of the method: model -> equilibrium -> eigen -> hopf
# -> reduction -> pade -> harmonic balance, with time integration as the reference
# and continuation / studies on top, and the commands on either linear path (the
# CLI's and the Python module's) last. Each stage adds its own sources.
add_library(whirl)
add_library(whirl::whirl ALIAS whirl)
target_compile_features(whirl PUBLIC cxx_std_20)
target_include_directories(whirl PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(whirl
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE whirl_warnings tomlplusplus::tomlplusplus PkgConfig::FFTW3
          SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial
          SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
          SUNDIALS::ida SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu Threads::Threads
          $<BUILD_INTERFACE:Spectra::Spectra> ${UMFPACK_LIBRARY} ${CHOLMOD_LIBRARY} ${LAPACK_LIBRARIES})
# ${PROJECT_SOURCE_DIR}/src: the stages' internal headers shared between them (equilibrium/sparse_lu.hpp).
target_include_directories(whirl PRIVATE ${UMFPACK_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(whirl PRIVATE
  WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WHIRL_BINARY_DIR="${PROJECT_BINARY_DIR}"
  WHIRL_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/whirl")
set_target_properties(whirl PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(model)
add_subdirectory(equilibrium)
add_subdirectory(eigen)
add_subdirectory(hopf)
add_subdirectory(reduction)
add_subdirectory(pade)
add_subdirectory(harmonic_balance)
add_subdirectory(integrate)
add_subdirectory(continuation)
add_subdirectory(study)
add_subdirectory(commands)
add_subdirectory(output)
