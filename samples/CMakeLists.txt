# tessera-render: the command-line renderer (glTF or the built-in scene -> PNG).
add_executable(tessera-render render/main.cpp)
target_link_libraries(tessera-render PRIVATE tessera::engine)

# tessera-viewer: an interactive SDL2 window, built only when SDL2 is there (libsdl2-dev;
# `tools/install-deps.sh viewer` installs it).
find_package(SDL2 CONFIG QUIET)
if(TARGET SDL2::SDL2)
  set(_tessera_sdl2 SDL2::SDL2)
else()
  pkg_check_modules(SDL2 QUIET IMPORTED_TARGET sdl2)
  if(SDL2_FOUND)
    set(_tessera_sdl2 PkgConfig::SDL2)
  endif()
endif()
if(_tessera_sdl2)
  add_executable(tessera-viewer viewer/main.cpp)
  target_link_libraries(tessera-viewer PRIVATE tessera::engine ${_tessera_sdl2})
else()
  message(STATUS "tessera-viewer: not built, SDL2 not found (apt-get install libsdl2-dev)")
endif()
