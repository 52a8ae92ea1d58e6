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
# writePng read back by libstb's stb_image.
tessera_add_test(image_io_test image_io_test.cpp)
target_link_libraries(image_io_test PRIVATE PkgConfig::STB)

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
# The vertex kernel against the scalar transformVertices: needs the pipeline's internal header.
tessera_add_test(vertex_test vertex_test.cpp)
target_include_directories(vertex_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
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

# ---- Embedding (issue 5): the Renderer API, the C ABI and the shared library. The three
# programs link libtessera.so (tessera::tessera), so they also prove what it exports.
add_executable(renderer_test renderer_test.cpp)
target_link_libraries(renderer_test PRIVATE tessera::tessera GTest::gtest_main)
gtest_discover_tests(renderer_test TEST_PREFIX "renderer_test." DISCOVERY_TIMEOUT 60)

add_executable(c_api_test c_api_test.c)  # C11: tessera.h must compile as C
target_link_libraries(c_api_test PRIVATE tessera::tessera m)
target_compile_options(c_api_test PRIVATE -Wpedantic)
add_test(NAME c_api_test COMMAND c_api_test)

find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME ctypes_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/ctypes_test.py
                                    $<TARGET_FILE:tessera_shared>)
else()
  add_test(NAME ctypes_test COMMAND sh -c "echo 'ctypes_test skipped: python3 not found'; exit 77")
  set_tests_properties(ctypes_test PROPERTIES SKIP_RETURN_CODE 77)
endif()

add_test(NAME shared_exports_test
         COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:tessera_shared> -DNM=${CMAKE_NM}
                 -DHEADER=${PROJECT_SOURCE_DIR}/engine/include/tessera/tessera.h
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckExports.cmake)
