# `cmake --install <build> [--prefix <dir>]`: the public headers, libtessera.so and
# libtessera.a, the CMake package (find_package(tessera CONFIG) -> tessera::tessera) with its
# version file, and the pkg-config file tessera.pc. Relocatable: both the CMake package and
# tessera.pc find the prefix relative to where they are installed.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TESSERA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/tessera
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
# The public headers include no tessera/simd header; should one ever do, install it too.
file(GLOB _tessera_public_headers ${PROJECT_SOURCE_DIR}/engine/include/tessera/*.h)
foreach(_h ${_tessera_public_headers})
  file(STRINGS ${_h} _simd_includes REGEX "#include [<\"]tessera/simd/")
  if(_simd_includes)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/simd/include/tessera/simd
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tessera FILES_MATCHING PATTERN "*.h")
    break()
  endif()
endforeach()

install(TARGETS tessera_shared tessera_static EXPORT tesseraTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tesseraTargets NAMESPACE tessera:: DESTINATION ${TESSERA_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tesseraConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/tesseraConfig.cmake
                              INSTALL_DESTINATION ${TESSERA_CMAKE_DIR})
# 0.x: a minor release may change the API, so only the same minor version is compatible.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_tessera_compat SameMinorVersion)
else()
  set(_tessera_compat SameMajorVersion)
endif()
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tesseraConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY ${_tessera_compat})
install(FILES ${PROJECT_BINARY_DIR}/tesseraConfig.cmake ${PROJECT_BINARY_DIR}/tesseraConfigVersion.cmake
        DESTINATION ${TESSERA_CMAKE_DIR})

file(RELATIVE_PATH TESSERA_PC_PREFIX_FROM_PCDIR
     ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" TESSERA_PC_PREFIX_FROM_PCDIR "${TESSERA_PC_PREFIX_FROM_PCDIR}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/tessera.pc.in ${PROJECT_BINARY_DIR}/tessera.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tessera.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
