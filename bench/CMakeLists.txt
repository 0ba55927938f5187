# Benchmarks, not tests: run them with build/bench/pshield_bench (see docs/benchmarks.md).
add_executable(pshield_bench bench_load.cpp bench_pretrain.cpp bench_runtime.cpp bench_verify.cpp)
target_compile_definitions(pshield_bench PRIVATE PSHIELD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(pshield_bench PRIVATE pshield::verify pshield::runtime benchmark::benchmark pshield_warnings)

# The coordination table (docs/benchmarks.md): a plain program, not a
# Google Benchmark, since it reports success and steps rather than times.
add_executable(pshield_coordination coordination.cpp)
target_compile_definitions(pshield_coordination PRIVATE PSHIELD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(pshield_coordination PRIVATE pshield::runtime pshield_warnings)
