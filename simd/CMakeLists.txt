# tessera::simd — numeric kernels: scalar twins (include/tessera/simd/*.h) and their Highway
# versions (src/*-inl.h), compiled for every attainable target in src/kernels.cc.
# Knows nothing of engine/.
add_library(tessera_simd STATIC
  src/kernels.cc
  src/tables.cpp
  src/twins.cpp
)
add_library(tessera::simd ALIAS tessera_simd)
target_include_directories(tessera_simd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tessera_simd PUBLIC hwy::hwy)
