# tessera::engine — scene model, glTF loader, pipeline stages, the reference renderer, the
# embedding API (renderer.cpp) and the C ABI (c_api.cpp).
add_library(tessera_engine STATIC
  src/camera.cpp
  src/gltf_loader.cpp
  src/image_io.cpp
  src/normals.cpp
  src/tangents.cpp
  src/texcoords.cpp
  src/procedural.cpp
  src/reference_renderer.cpp
  src/render.cpp
  src/fast_renderer.cpp
  src/clip.cpp
  src/setup.cpp
  src/geometry.cpp
  src/texture.cpp
  src/demo_scene.cpp
  src/renderer.cpp
  src/c_api.cpp
)
add_library(tessera::engine ALIAS tessera_engine)
target_include_directories(tessera_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tessera_engine PUBLIC tessera::simd glm::glm
                                     PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB TBB::tbb)

# The version in the headers (tessera/export.h) is the project's version.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/tessera/export.h _tessera_version_lines
     REGEX "^#define TESSERA_VERSION_(MAJOR|MINOR|PATCH) ")
set(_tessera_header_version "")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "TESSERA_VERSION_${_part} ([0-9]+)" _m "${_tessera_version_lines}")
  list(APPEND _tessera_header_version "${CMAKE_MATCH_1}")
endforeach()
string(REPLACE ";" "." _tessera_header_version "${_tessera_header_version}")
if(NOT _tessera_header_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "tessera/export.h says version ${_tessera_header_version}, "
                      "project() says ${PROJECT_VERSION}: update one of them")
endif()

# ---- The packaged libraries: libtessera.so and libtessera.a ------------------------------
# Both are made of the objects of tessera_simd and tessera_engine (compiled once). Every
# object is compiled with hidden visibility: only declarations marked TESSERA_API
# (tessera/export.h) leave the shared library, and the version script also keeps the
# template instantiations of the standard library local. The in-tree targets
# tessera::engine / tessera::simd stay as they were (tests, bench and samples use them).
include(GNUInstallDirs)
set_target_properties(tessera_simd tessera_engine PROPERTIES
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

set(_tessera_objects $<TARGET_OBJECTS:tessera_simd> $<TARGET_OBJECTS:tessera_engine>)
set(_tessera_public_includes
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_tessera_soversion "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")  # 0.x: minors break ABI
else()
  set(_tessera_soversion "${PROJECT_VERSION_MAJOR}")
endif()

add_library(tessera_shared SHARED ${_tessera_objects})
add_library(tessera::tessera ALIAS tessera_shared)
set(_tessera_map ${PROJECT_SOURCE_DIR}/cmake/tessera.map)
set_target_properties(tessera_shared PROPERTIES
  OUTPUT_NAME tessera
  EXPORT_NAME tessera
  LINKER_LANGUAGE CXX
  VERSION ${PROJECT_VERSION}
  SOVERSION ${_tessera_soversion}
  LINK_DEPENDS ${_tessera_map})
target_include_directories(tessera_shared PUBLIC ${_tessera_public_includes})
target_link_libraries(tessera_shared PUBLIC glm::glm
                                     PRIVATE hwy::hwy TBB::tbb TinyGLTF::TinyGLTF PkgConfig::STB)
# --exclude-libs: nothing of the static libraries linked in (libstb.a) is re-exported.
target_link_options(tessera_shared PRIVATE
  -Wl,--version-script=${_tessera_map} -Wl,--exclude-libs,ALL -Wl,--no-undefined)

add_library(tessera_static STATIC ${_tessera_objects})
add_library(tessera::tessera_static ALIAS tessera_static)
set_target_properties(tessera_static PROPERTIES
  OUTPUT_NAME tessera
  EXPORT_NAME tessera_static
  LINKER_LANGUAGE CXX)
target_include_directories(tessera_static PUBLIC ${_tessera_public_includes})
# What libtessera.a needs at link time; installed, stb is Debian's libstb.a by name.
target_link_libraries(tessera_static PUBLIC glm::glm
                                     PRIVATE hwy::hwy TBB::tbb TinyGLTF::TinyGLTF
                                             $<BUILD_INTERFACE:PkgConfig::STB> $<INSTALL_INTERFACE:stb>)
