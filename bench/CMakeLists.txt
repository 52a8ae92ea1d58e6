# Google Benchmark suites. Every benchmark reports the CPU, target and thread count.
add_executable(tessera-bench frame_bench.cpp)
target_link_libraries(tessera-bench PRIVATE tessera::engine benchmark::benchmark)
target_compile_definitions(tessera-bench PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
