# `cmake --install build [--prefix P]`: the texgraph command, the static libraries, their
# headers and a CMake package, so that another project can
#   find_package(texgraph CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE texgraph::texgraph)
# (docs/library.md). `cpack -G DEB` in the build folder packs the same files as a .deb.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(texgraph_libraries texgraph_options texgraph_noise texgraph_file texgraph_graph texgraph_nodes texgraph_image texgraph_mip
    texgraph_volume texgraph_bake texgraph_mesh texgraph_raster)
# texgraph::texgraph: every layer at once.
add_library(texgraph_library INTERFACE)
target_link_libraries(texgraph_library INTERFACE texgraph_bake texgraph_nodes texgraph_raster)
set_target_properties(texgraph_library PROPERTIES EXPORT_NAME texgraph)

if(TARGET texgraph)
  install(TARGETS texgraph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# The command's image and volume I/O module (cli/io_module.hpp), where the command looks for it.
if(TARGET texgraph_io_module)
  install(TARGETS texgraph_io_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/texgraph)
endif()
install(TARGETS ${texgraph_libraries} texgraph_library EXPORT texgraphTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Headers keep their layout: include/texgraph/graph/program.hpp, include/texgraph/noise/...
# (lib/texgraph.hpp becomes <texgraph/texgraph.hpp>.)
install(DIRECTORY lib/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/texgraph FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY noise/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/texgraph/noise FILES_MATCHING PATTERN "*.hpp")
install(EXPORT texgraphTargets NAMESPACE texgraph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texgraph)
configure_package_config_file(cmake/texgraphConfig.cmake.in ${PROJECT_BINARY_DIR}/texgraphConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texgraph)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/texgraphConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/texgraphConfig.cmake ${PROJECT_BINARY_DIR}/texgraphConfigVersion.cmake
              cmake/dependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texgraph)

# A Debian package of the install: `texgraph` on PATH for farm nodes (samples/batch/ scripts
# call plain `texgraph`), with the Debian packages of the libraries it links as dependencies.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME texgraph)
set(CPACK_PACKAGE_VENDOR texgraph)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Procedural texture synthesis from node graphs")
set(CPACK_PACKAGE_CONTACT "texgraph developers <texgraph@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
# dpkg-shlibdeps finds the shared libraries' packages (libopenimageio2.4, libopenvdb10.0, ...).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
