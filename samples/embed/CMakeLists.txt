# A standalone consumer of an installed tessera — not part of the tessera build:
#
#   cmake --install <tessera-build> --prefix /opt/tessera
#   cmake -S samples/embed -B build-embed -DCMAKE_PREFIX_PATH=/opt/tessera
#   cmake --build build-embed && build-embed/tessera-embed-cpp && build-embed/tessera-embed-c
#
# -DEMBED_STATIC=ON links libtessera.a (tessera::tessera_static) instead of libtessera.so.
cmake_minimum_required(VERSION 3.22)
project(tessera_embed LANGUAGES C CXX)

option(EMBED_STATIC "link the static libtessera.a instead of libtessera.so" OFF)
find_package(tessera 0.1 CONFIG REQUIRED)
if(EMBED_STATIC)
  set(TESSERA_LIB tessera::tessera_static)
else()
  set(TESSERA_LIB tessera::tessera)
endif()

add_executable(tessera-embed-cpp embed.cpp)
target_compile_features(tessera-embed-cpp PRIVATE cxx_std_17)
target_link_libraries(tessera-embed-cpp PRIVATE ${TESSERA_LIB})

add_executable(tessera-embed-c embed.c)
set_target_properties(tessera-embed-c PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(tessera-embed-c PRIVATE ${TESSERA_LIB})
