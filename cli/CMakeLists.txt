add_executable(texgraph
  main.cpp
  common.cpp
  cmd_bake.cpp
  cmd_batch.cpp
  batch_resume.cpp
  cmd_report.cpp
  manifest.cpp
  graph_cache.cpp
  report.cpp
  cmd_validate.cpp
  cmd_info.cpp
  cmd_nodes.cpp
  cmd_mip.cpp
  cmd_assemble.cpp
  cmd_preview.cpp
  cmd_watch.cpp
  watch_session.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/watch_page.cpp
  io_module.cpp
)
# The one place the version is written: CMakeLists.txt's project().
target_compile_definitions(texgraph PRIVATE TEXGRAPH_VERSION="${PROJECT_VERSION}")
target_link_libraries(texgraph PRIVATE texgraph_bake texgraph_nodes texgraph_raster texgraph_file CLI11::CLI11 nlohmann_json::nlohmann_json)

# texgraph watch: Debian's cpp-httplib (its library is built with OpenSSL, zlib and brotli, so
# its header needs their definitions: pkg-config gives them), and the page of cli/watch/
# embedded into the binary at build time.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
target_link_libraries(texgraph PRIVATE PkgConfig::HTTPLIB)
target_include_directories(texgraph PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(watch_page_files ${CMAKE_CURRENT_SOURCE_DIR}/watch/index.html ${CMAKE_CURRENT_SOURCE_DIR}/watch/app.js
                     ${CMAKE_CURRENT_SOURCE_DIR}/watch/style.css)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/watch_page.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/watch -DOUT=${CMAKE_CURRENT_BINARY_DIR}/watch_page.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${watch_page_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the watch page")
# The binary lands at build/texgraph, as README.md says.
set_target_properties(texgraph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Image and volume I/O (OpenImageIO, OpenVDB and the ~250 libraries they load) as a module
# the command loads on first use (io_module.hpp): build/texgraph-io.so beside build/texgraph,
# installed as lib/texgraph/texgraph-io.so. The command defines image_io_backend() and
# vdb_backend() itself (io_module.cpp), so the objects of image_io.cpp and vdb.cpp in
# texgraph_image and texgraph_volume are never pulled into it, and --as-needed drops the
# libraries nothing references. It exports texgraph's own symbols (host_exports.list) for the
# module to use.
if(TEXGRAPH_IO_MODULE)
  include(GNUInstallDirs)
  add_library(texgraph_io_module MODULE io_module_entry.cpp $<TARGET_OBJECTS:texgraph_image_oiio>
                                        $<TARGET_OBJECTS:texgraph_volume_openvdb>)
  # Not texgraph_image or the other layers: their code (the temporary-file registry, the
  # allocation guard's operator new) must be the command's one copy, resolved when loaded.
  target_link_libraries(texgraph_io_module PRIVATE texgraph_options OpenImageIO::OpenImageIO OpenVDB::openvdb
                        TBB::tbb)
  set_target_properties(texgraph_io_module PROPERTIES PREFIX "" OUTPUT_NAME texgraph-io
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  file(RELATIVE_PATH installed_module /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR}/texgraph/texgraph-io.so)
  target_compile_definitions(texgraph PRIVATE TEXGRAPH_IO_MODULE TEXGRAPH_IO_MODULE_INSTALLED="${installed_module}")
  target_link_options(texgraph PRIVATE -Wl,--as-needed -Wl,--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/host_exports.list)
  set_property(TARGET texgraph APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host_exports.list)
  add_dependencies(texgraph texgraph_io_module)
endif()
