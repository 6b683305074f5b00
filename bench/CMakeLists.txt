# Benchmarks: never run as tests. Each reports ratios against a baseline measured
# in the same process, because these machines are noisy.
find_package(benchmark REQUIRED)

function(whirl_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE whirl::whirl whirl_warnings benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE WHIRL_BENCH_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
endfunction()

whirl_add_bench(bench_linear bench_linear.cpp)
whirl_add_bench(bench_limit_cycle bench_limit_cycle.cpp)
whirl_add_bench(bench_branch bench_branch.cpp)
whirl_add_bench(bench_dense bench_dense.cpp)
