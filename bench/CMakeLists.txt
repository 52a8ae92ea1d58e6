# Google Benchmark suite: kernels per target against their scalar twins, and whole frames,
# reference vs fast on every instruction set. Every benchmark reports CPU, target, threads.
add_executable(tessera-bench tessera_bench.cpp)
target_link_libraries(tessera-bench PRIVATE tessera::engine benchmark::benchmark)
target_compile_definitions(tessera-bench PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
