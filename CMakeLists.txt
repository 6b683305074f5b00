cmake_minimum_required(VERSION 3.20)
project(whirl VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Non-linear stability analysis of friction-induced vibration")

include(GNUInstallDirs)

option(WHIRL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WHIRL_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(WHIRL_BUILD_EXAMPLES "Build the examples" ON)
option(WHIRL_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(WHIRL_FUZZ "Build the libFuzzer target of the model reader (clang; scripts/fuzz.sh)" OFF)
option(WHIRL_BUILD_PYTHON "Build the Python module when Python3 (Development) and pybind11 are found" ON)
option(WHIRL_NATIVE "Tune the code for this machine's processor (-march=native); OFF for a binary that runs on any x86-64" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SUNDIALS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Threads REQUIRED)
# Finite-element models (docs/fe-models.md): shift-invert Arnoldi (Spectra, header-only) and
# sparse LU and Cholesky (UMFPACK and CHOLMOD of SuiteSparse 5, which has no CMake config:
# found by path).
find_package(Spectra CONFIG REQUIRED)
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
# LAPACK's dgeev for the dense eigenvalue problems (src/eigen/eigen.cpp): Debian's
# liblapack-dev, which OpenBLAS's LAPACK replaces at run time.
find_package(LAPACK REQUIRED)

# -march=native lets Eigen's dense kernels (the harmonic balance's LUs and products) use the
# processor's vector width and fused multiply-add: the FE brake's reduced cycle takes 16 s
# instead of 25 s at 9449 DOFs (docs/fe-scaling.md). It is a global flag on purpose: Eigen's
# alignment and inline kernels depend on it, so every translation unit that shares Eigen
# types (library, tests, Python module, benchmarks) must be compiled alike.
if(WHIRL_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native WHIRL_HAS_MARCH_NATIVE)
  if(WHIRL_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

# Warnings and sanitizers live on an interface target, never as global flags.
add_library(whirl_warnings INTERFACE)
target_compile_options(whirl_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wconversion -Wno-sign-conversion>)
if(WHIRL_NATIVE AND WHIRL_HAS_MARCH_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports thousands of false maybe-uninitialized warnings inside its own AVX-512
  # intrinsics as inlined into Eigen's kernels (avx512fintrin.h, _mm512_insertf64x4).
  target_compile_options(whirl_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(WHIRL_SANITIZE)
  target_compile_options(whirl_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(whirl_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(WHIRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WHIRL_FUZZ needs clang (CXX=clang++)")
  endif()
  # Coverage instrumentation everywhere; only the fuzz target links libFuzzer's main.
  target_compile_options(whirl_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(whirl_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(apps)
if(WHIRL_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(WHIRL_BUILD_TESTS OR WHIRL_FUZZ)
  enable_testing()
endif()
if(WHIRL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(WHIRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(WHIRL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(WHIRL_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installable, exported package: find_package(whirl) gives whirl::whirl.
install(DIRECTORY include/whirl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/whirl/models FILES_MATCHING PATTERN "*.toml")
install(TARGETS whirl whirl_warnings EXPORT whirlTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT whirlTargets NAMESPACE whirl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/whirl)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/whirlConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/whirlConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/whirl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/whirlConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/whirlConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/whirlConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/whirl)
