cmake_minimum_required(VERSION 3.22)
project(tessera VERSION 0.1.0 LANGUAGES C CXX)

# tessera: a SIMD, binned, tile-based software rasterizer whose frames are byte-identical
# on every instruction set and thread count. See README.md.

option(TESSERA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TESSERA_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(TESSERA_BUILD_SAMPLES "Build tessera-render and the samples" ON)
set(TESSERA_SANITIZE "" CACHE STRING "Build with -fsanitize=<value>, e.g. address,undefined or thread")
set(TESSERA_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "The team's shared/ folder (test assets, llvmpipe peer); tests skip what is absent")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)  # the C ABI's test and sample are C11
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The numeric contract (DESIGN.md): no contraction into FMA, no fast-math, no -march baseline,
# in every translation unit, so the scalar reference and every SIMD target round identically.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
add_compile_definitions(HWY_COMPILE_ALL_ATTAINABLE HWY_WANT_AVX3_DL)
string(REGEX MATCH "-march=" _tessera_march "${CMAKE_CXX_FLAGS} ${CMAKE_C_FLAGS}")
if(_tessera_march)
  message(FATAL_ERROR "tessera must not be built with -march: it breaks bit-exactness (DESIGN.md)")
endif()
if(TESSERA_SANITIZE)
  add_compile_options(-fsanitize=${TESSERA_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TESSERA_SANITIZE})
endif()

find_package(hwy REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(simd)
add_subdirectory(engine)
include(cmake/TesseraInstall.cmake)  # cmake --install: libraries, headers, CMake package, tessera.pc

if(TESSERA_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(TESSERA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TESSERA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
