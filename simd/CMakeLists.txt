# tessera::simd — numeric kernels (scalar twins now, Highway targets next). Knows nothing of engine/.
add_library(tessera_simd STATIC
  src/tables.cpp
)
add_library(tessera::simd ALIAS tessera_simd)
target_include_directories(tessera_simd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_simd PUBLIC hwy::hwy)
