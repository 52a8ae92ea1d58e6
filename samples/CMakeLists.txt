# tessera-render: the command-line renderer (glTF or the built-in scene -> PNG).
add_executable(tessera-render render/main.cpp)
target_link_libraries(tessera-render PRIVATE tessera::engine)
