# The Python module `whirl` (pybind11), built into build/python/whirl so that
# PYTHONPATH=build/python /usr/bin/python3 -c "import whirl" works. Debian's
# /usr/bin/python3 is the interpreter (its numpy); the python3 first on PATH may be
# another one. Skipped, with a message, when Python's headers or pybind11 are missing.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the whirl module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "whirl: Python module not built (needs python3-dev and pybind11-dev)")
  return()
endif()

set(WHIRL_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "build-tree PYTHONPATH of the whirl module")
# Where `cmake --install` puts the package, relative to the prefix: Debian's
# python3 searches <prefix>/lib/python3.X/dist-packages for the prefixes /usr/local
# (the default) and /usr; for any other prefix, add this directory to PYTHONPATH.
set(WHIRL_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "install directory of the whirl Python package, relative to the prefix")

pybind11_add_module(whirl_python MODULE NO_EXTRAS
  src/module.cpp src/exceptions.cpp src/model.cpp src/results.cpp src/commands.cpp src/convert.cpp)
target_link_libraries(whirl_python PRIVATE whirl::whirl whirl_warnings)
set_target_properties(whirl_python PROPERTIES OUTPUT_NAME _whirl LIBRARY_OUTPUT_DIRECTORY ${WHIRL_PYTHON_DIR}/whirl)

set(WHIRL_PYTHON_SOURCES whirl/__init__.py whirl/_toml.py)
foreach(f ${WHIRL_PYTHON_SOURCES})
  configure_file(${f} ${WHIRL_PYTHON_DIR}/${f} COPYONLY)
endforeach()

install(TARGETS whirl_python LIBRARY DESTINATION ${WHIRL_PYTHON_INSTALL_DIR}/whirl)
install(FILES ${WHIRL_PYTHON_SOURCES} DESTINATION ${WHIRL_PYTHON_INSTALL_DIR}/whirl)
