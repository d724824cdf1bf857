# Fuzz targets (LLVMFuzzerTestOneInput), one per input format texgraph reads:
#   graph          graph files: parse, validate, compile, bake 8x8, evaluate 3D points
#   atlas_sidecar  the JSON sidecar of a slice atlas (the volume node's atlas input)
#   volume_vdb     whole .vdb files (the volume node's VDB input)
#   image_file     whole image files (the image node's input), compiled and baked 8x8
#   scene          preview scene files (texgraph preview --scene)
#   obj_file       whole .obj files (preview --mesh), loaded, validated, subdivided, displaced
# Every build makes replay_NAME (the target plus a main that feeds it files) and a CTest
# test running it over corpus/NAME: the seed inputs and every regression input fuzzing
# found. With -DTEXGRAPH_FUZZ=ON (clang only) it also makes fuzz_NAME, libFuzzer binaries;
# .ci/run fuzzes each for a bounded time (see docs/reliability.md).
set(fuzz_targets graph atlas_sidecar volume_vdb image_file scene obj_file)
# Seed inputs kept elsewhere in the tree, used beside corpus/NAME.
set(data ${PROJECT_SOURCE_DIR}/python-free-tests/data)
set(seeds_graph ${PROJECT_SOURCE_DIR}/samples ${data}/good ${data}/bad ${data}/volume/noise16.json)
set(seeds_volume_vdb ${data}/volume/noise16.vdb)
set(seeds_image_file ${data}/images)
set(seeds_scene ${PROJECT_SOURCE_DIR}/samples/scenes ${data}/bad_scene)
set(seeds_obj_file ${data}/raster)

foreach(name IN LISTS fuzz_targets)
  # graph_fuzz.cpp is the graph target; volume_fuzz.cpp both volume targets, told apart by
  # TEXGRAPH_FUZZ_VOLUME_KIND (1: atlas sidecar, 2: VDB file); image_fuzz.cpp the image target.
  set(sources volume_fuzz.cpp)
  set(kind 0)
  set(libs texgraph_bake texgraph_nodes)
  if(name STREQUAL "graph")
    set(sources graph_fuzz.cpp)
  elseif(name STREQUAL "image_file")
    set(sources image_fuzz.cpp)
  elseif(name STREQUAL "scene")
    # The scene parser needs only the JSON reader and diagnostics: built here from their
    # sources, so the target does not wait for the node library.
    set(sources scene_fuzz.cpp ${PROJECT_SOURCE_DIR}/lib/raster/scene_file.cpp
                ${PROJECT_SOURCE_DIR}/lib/graph/json.cpp ${PROJECT_SOURCE_DIR}/lib/graph/json_checks.cpp
                ${PROJECT_SOURCE_DIR}/lib/graph/diagnostics.cpp)
    set(libs texgraph_options texgraph_file glm::glm)
  elseif(name STREQUAL "obj_file")
    set(sources obj_fuzz.cpp)
    set(libs texgraph_mesh)
  elseif(name STREQUAL "atlas_sidecar")
    set(kind 1)
  else()
    set(kind 2)
  endif()
  set(variants replay)
  if(TEXGRAPH_FUZZ)
    list(APPEND variants fuzz)
  endif()
  foreach(variant IN LISTS variants)
    set(target ${variant}_${name})
    if(variant STREQUAL "replay")
      add_executable(${target} ${sources} replay_main.cpp)
    else()
      add_executable(${target} ${sources})
      target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    endif()
    target_compile_definitions(${target} PRIVATE TEXGRAPH_FUZZ_VOLUME_KIND=${kind})
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
    target_link_libraries(${target} PRIVATE ${libs})
  endforeach()
  if(TEXGRAPH_BUILD_TESTS)
    add_test(NAME Fuzz.${name}_corpus
             COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${seeds_${name}})
  endif()
endforeach()
