# tessera::engine — scene model, glTF loader, pipeline stages, the reference renderer.
add_library(tessera_engine STATIC
  src/camera.cpp
  src/gltf_loader.cpp
  src/image_io.cpp
  src/normals.cpp
  src/procedural.cpp
  src/reference_renderer.cpp
  src/render.cpp
  src/fast_renderer.cpp
  src/clip.cpp
  src/setup.cpp
  src/geometry.cpp
  src/texture.cpp
  src/demo_scene.cpp
)
add_library(tessera::engine ALIAS tessera_engine)
target_include_directories(tessera_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tessera_engine PUBLIC tessera::simd glm::glm
                                     PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB TBB::tbb)
