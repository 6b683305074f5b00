target_sources(whirl PRIVATE json.cpp version.cpp)
# The version comes from project(whirl VERSION ...), not from a committed file.
set_source_files_properties(version.cpp TARGET_DIRECTORY whirl
                            PROPERTIES COMPILE_DEFINITIONS WHIRL_VERSION="${PROJECT_VERSION}")
