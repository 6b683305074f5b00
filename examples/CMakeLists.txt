# Examples, one idea per file; built in CI so that they keep compiling.
foreach(example hopf_point user_model limit_cycle)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE whirl::whirl whirl_warnings)
endforeach()
