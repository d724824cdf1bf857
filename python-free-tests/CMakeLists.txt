# GoogleTest suites, mirroring the source tree. One binary; ctest sees every TEST.
add_executable(texgraph_tests
  test_util.cpp
  noise/perlin_test.cpp
  noise/simplex_test.cpp
  noise/value_test.cpp
  noise/cellular_test.cpp
  noise/bomb_test.cpp
  graph/json_test.cpp
  graph/eval_test.cpp
  graph/node_type_test.cpp
  graph/mutation_test.cpp
  nodes/conformance_test.cpp
  nodes/fractal_test.cpp
  nodes/lattice_lines_test.cpp
  nodes/solid_test.cpp
  nodes/pattern_test.cpp
  nodes/color_test.cpp
  nodes/bombing_test.cpp
  bake/bake_test.cpp
  bake/soak_test.cpp
  bake/material_test.cpp
  bake/material_docs_test.cpp
  bake/bake_fields_test.cpp
  bake/bake_plan_test.cpp
  bake/bake_job_test.cpp
  bake/profile_dds_test.cpp
  bake/node_outputs_test.cpp
  image/image_io_test.cpp
  image/allocation_guard_test.cpp
  image/output_file_test.cpp
  mip/mip_test.cpp
  mip/mip_stream_test.cpp
  mip/mip_cli_test.cpp
  mip/dds_bc_test.cpp
  mip/bc7_test.cpp
  volume/vdb_test.cpp
  volume/atlas_test.cpp
  parallel/parallel_test.cpp
  mesh/mesh_test.cpp
  raster/raster_test.cpp
  raster/fragment_test.cpp
  raster/pbr_test.cpp
  raster/preview_cli_test.cpp
  raster/golden_test.cpp
  raster/scene_file_test.cpp
  nodes/volume_node_test.cpp
  nodes/image_node_test.cpp
  nodes/surface_test.cpp
  nodes/raster_test.cpp
  nodes/raster_warp_test.cpp
  nodes/flood_fill_test.cpp
  nodes/surface_raster_test.cpp
  nodes/raster_volume_test.cpp
  # validation rules and the command line (tests of the CLI run build/texgraph)
  graph/validate_test.cpp
  graph/material_test.cpp
  graph/parameters_test.cpp
  graph/subgraph_test.cpp
  cli/cli_test.cpp
  cli/docs_test.cpp
  cli/material_cli_test.cpp
  cli/material_docs_cli_test.cpp
  cli/set_flag_test.cpp
  cli/batch_test.cpp
  cli/batch_resume_test.cpp
  cli/assemble_stream_test.cpp
  cli/write_fault_test.cpp
  cli/info_test.cpp
  cli/summary_test.cpp
  cli/io_module_test.cpp
  cli/watch_test.cpp
)
# OpenImageIO and OpenVDB directly too: tests check written textures with OpenImageIO's
# TextureSystem and written volumes with OpenVDB.
target_link_libraries(texgraph_tests PRIVATE texgraph_bake texgraph_nodes texgraph_raster GTest::gtest GTest::gtest_main
                      OpenImageIO::OpenImageIO OpenVDB::openvdb nlohmann_json::nlohmann_json)
target_include_directories(texgraph_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The watch test's HTTP client (cli/CMakeLists.txt finds cpp-httplib).
target_link_libraries(texgraph_tests PRIVATE PkgConfig::HTTPLIB)
if(TEXGRAPH_IO_MODULE)
  set_source_files_properties(cli/io_module_test.cpp PROPERTIES COMPILE_DEFINITIONS TEXGRAPH_IO_MODULE)
endif()
# The checkout's absolute paths go to test_util.cpp only (test::source_dir(),
# test::texgraph_binary()): every other test file then compiles the same in any folder, so
# ccache shares it between clones.
# An independent decoder of BCn/BPTC blocks for the tests (clients/gl_decode.cpp): Mesa's
# OpenGL through surfaceless EGL (Debian's libegl-dev, libgl-dev, libegl-mesa0 and
# libgl1-mesa-dri, which setup.sh installs). Without them the tests that need it skip, unless
# TEXGRAPH_REQUIRE_GL_DECODER=1 (as CI sets) makes them fail.
find_package(OpenGL COMPONENTS OpenGL EGL)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  # Not sanitized (no texgraph_options): Mesa's own allocations are not the tests' business.
  add_executable(texgraph_gl_decode clients/gl_decode.cpp)
  target_compile_features(texgraph_gl_decode PRIVATE cxx_std_20)
  target_compile_options(texgraph_gl_decode PRIVATE -Wall -Wextra $<$<BOOL:${TEXGRAPH_WERROR}>:-Werror>)
  target_link_libraries(texgraph_gl_decode PRIVATE OpenGL::OpenGL OpenGL::EGL)
  set(gl_decode_path "$<TARGET_FILE:texgraph_gl_decode>")
  add_dependencies(texgraph_tests texgraph_gl_decode)
else()
  message(STATUS "OpenGL/EGL not found: the tests that decode BC7 with Mesa skip")
  set(gl_decode_path "")
endif()
set_source_files_properties(test_util.cpp PROPERTIES COMPILE_DEFINITIONS
  "TEXGRAPH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";TEXGRAPH_BINARY=\"$<TARGET_FILE:texgraph>\";TEXGRAPH_GL_DECODE=\"${gl_decode_path}\"")
add_dependencies(texgraph_tests texgraph)
# One CTest test per suite (see cmake/list_gtest_suites.cmake), listed after each build.
set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/texgraph_tests_suites.cmake)
add_custom_command(TARGET texgraph_tests POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:texgraph_tests> -DOUT=${suites_file}
          -P ${PROJECT_SOURCE_DIR}/cmake/list_gtest_suites.cmake
  BYPRODUCTS ${suites_file}
  COMMENT "Listing test suites for CTest")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${suites_file})

# Material documents opened by real clients (clients/gltf_clients.sh): the Khronos
# glTF-Validator and Blender's glTF importer. Skipped (exit 77) only where the client is not
# installed; each run is bounded by a timeout in the script.
foreach(client validator blender threejs)
  add_test(NAME GltfClients.${client}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/gltf_clients.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${client})
  set_tests_properties(GltfClients.${client} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
# KTX2 files read by the ktx-parse package (clients/ktx2_clients.sh); skipped (77) only where
# node or ktx-parse is not installed (.ci/run installs it into build/npm).
add_test(NAME Ktx2Clients.ktx_parse COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clients/ktx2_clients.sh ${PROJECT_BINARY_DIR}
                                            ${PROJECT_SOURCE_DIR})
set_tests_properties(Ktx2Clients.ktx_parse PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# texgraph watch's page in a real browser (headless chromium driven by playwright-core from npm;
# skipped where either is not installed).
add_test(NAME WatchBrowser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/watch_browser_test.sh $<TARGET_FILE:texgraph>
                                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(WatchBrowser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 150)

add_subdirectory(fuzz)

if(TEXGRAPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# texgraph installed as a library and packed as a .deb (install_test.sh): plain builds only,
# since a program linking a sanitizer build's libraries would need the sanitizer's runtime.
if(NOT TEXGRAPH_SANITIZE AND NOT TEXGRAPH_TSAN)
  add_test(NAME Install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                                ${PROJECT_SOURCE_DIR})
  # samples/batch/slurm.sbatch on a one-node Slurm cluster started for the test (slurm_test.sh):
  # skipped (77) where it cannot run Slurm; `timeout` stops it, cleaning up, within minutes.
  add_test(NAME SlurmCluster COMMAND timeout 400 bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh
                                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(SlurmCluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 420 RUN_SERIAL TRUE)
endif()
