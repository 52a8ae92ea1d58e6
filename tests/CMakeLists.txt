# GoogleTest suites, run through ctest. Tests that need ../shared skip with a message when it
# is absent. Label "long": the exhaustive sweeps (run in CI in full, skipped in quick loops
# with `ctest -LE long`).
include(GoogleTest)

function(tessera_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tessera::engine GTest::gtest_main TinyGLTF::TinyGLTF)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60)
endfunction()

tessera_add_test(loader_test loader_test.cpp)
tessera_add_test(raster_test raster_test.cpp)
tessera_add_test(shading_test shading_test.cpp)
tessera_add_test(texture_test texture_test.cpp)
tessera_add_test(golden_test golden_test.cpp)

if(TARGET tessera-render)
  add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tessera-render>)
endif()

# Kernels vs scalar twins on every target; fast path vs reference, frame by frame. The long
# variant of the frame tests (the full cross products, more random seeds) carries label "long".
function(tessera_add_long_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tessera::engine GTest::gtest_main TinyGLTF::TinyGLTF)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)
endfunction()

tessera_add_test(simd_kernel_test simd_kernel_test.cpp)
tessera_add_test(fast_path_test fast_path_test.cpp)
tessera_add_long_test(fast_path_long_test fast_path_test.cpp)
target_compile_definitions(fast_path_long_test PRIVATE TESSERA_FAST_PATH_LONG=1)

# tessera-viewer's first frames against tessera-render, under a virtual X server. Needs SDL2
# (the viewer is built only with it), xvfb-run and xauth: `tools/install-deps.sh viewer`.
find_program(TESSERA_XVFB_RUN xvfb-run)
find_program(TESSERA_XAUTH xauth)
if(TARGET tessera-viewer AND TARGET tessera-render AND TESSERA_XVFB_RUN AND TESSERA_XAUTH)
  add_test(NAME viewer_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh
           $<TARGET_FILE:tessera-viewer> $<TARGET_FILE:tessera-render> ${TESSERA_SHARED_DIR})
else()
  set(_tessera_viewer_skip "viewer_test skipped: needs tessera-viewer (SDL2), xvfb-run and xauth (tools/install-deps.sh viewer)")
  message(STATUS "${_tessera_viewer_skip}")
  add_test(NAME viewer_test COMMAND sh -c "echo '${_tessera_viewer_skip}'; exit 77")
  set_tests_properties(viewer_test PROPERTIES SKIP_RETURN_CODE 77)
endif()
