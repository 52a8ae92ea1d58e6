# Google Benchmark suite: kernels per target against their scalar twins, and whole frames,
# reference vs fast on every instruction set. Every benchmark reports CPU, target, threads.
add_executable(tessera-bench tessera_bench.cpp kernels_bench.cpp)
target_link_libraries(tessera-bench PRIVATE tessera::engine benchmark::benchmark)
# Kernel/vertex calls the engine's transformVertices (its internal header).
target_include_directories(tessera-bench PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_compile_definitions(tessera-bench PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")

# Measurement targets, not part of `all` (they take minutes; run them on a quiet machine).
# Results go to <build>/bench-results; copy what is worth keeping to bench/results/.
#   bench-frames   tessera-bench's default set           -> frames.json
#   compare-peer   tessera vs llvmpipe, 1920x1080, 2 thr  -> compare.json (+ images in compare/)
#   bench-report   REPORT.md and PNG charts from whichever of the two exist
set(TESSERA_BENCH_RESULTS "${CMAKE_BINARY_DIR}/bench-results")
# The report needs matplotlib: Debian's python3-matplotlib lives in the system interpreter.
set(TESSERA_REPORT_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with matplotlib, for bench-report")
add_custom_target(bench-frames
  COMMAND ${CMAKE_COMMAND} -E make_directory "${TESSERA_BENCH_RESULTS}"
  COMMAND tessera-bench "--benchmark_out=${TESSERA_BENCH_RESULTS}/frames.json" --benchmark_out_format=json
  DEPENDS tessera-bench USES_TERMINAL VERBATIM)
if(TESSERA_BUILD_SAMPLES)
  add_custom_target(compare-peer
    COMMAND python3 "${PROJECT_SOURCE_DIR}/tools/compare-peer.py" --tessera-render $<TARGET_FILE:tessera-render>
            --shared "${TESSERA_SHARED_DIR}" --out-dir "${TESSERA_BENCH_RESULTS}/compare"
            --json "${TESSERA_BENCH_RESULTS}/compare.json"
    USES_TERMINAL VERBATIM)
  add_dependencies(compare-peer tessera-render)
endif()
add_custom_target(bench-report
  COMMAND "${TESSERA_REPORT_PYTHON}" "${PROJECT_SOURCE_DIR}/tools/bench-report.py" --if-exists
          --out-dir "${TESSERA_BENCH_RESULTS}" "${TESSERA_BENCH_RESULTS}/compare.json"
          "${TESSERA_BENCH_RESULTS}/frames.json"
  USES_TERMINAL VERBATIM)
