# texgraph's library: graph, nodes, images, bakes. lib/ never prints and never exits.

# Bounded file reading, below every library that reads files.
add_library(texgraph_file STATIC file/read_file.cpp)
target_link_libraries(texgraph_file PUBLIC texgraph_options)

add_library(texgraph_graph STATIC
  graph/diagnostics.cpp
  graph/json.cpp
  graph/json_checks.cpp
  graph/node_type.cpp
  graph/eval.cpp
  graph/program.cpp
  graph/compiler.cpp
  graph/compile_header.cpp
  graph/compile_parameters.cpp
  graph/compile_fields.cpp
  graph/compile_outputs.cpp
  graph/analysis.cpp
  graph/fold.cpp
  graph/compile_stages.cpp
  graph/stage.cpp
  parallel/uninit.cpp
  graph/graph_input.cpp
  graph/material.cpp
  graph/parameters.cpp
  graph/subgraph.cpp
  graph/interface.cpp
)
target_link_libraries(texgraph_graph PUBLIC texgraph_options texgraph_noise PRIVATE texgraph_file TBB::tbb)

# The node families (lib/nodes), above the graph library: the graph knows node types only
# through the registry it is given. The image family reads files through texgraph_volume
# (and its texgraph_image).
add_library(texgraph_nodes STATIC
  nodes/nodes.cpp
  nodes/noise.cpp
  nodes/fractal.cpp
  nodes/math.cpp
  nodes/color.cpp
  nodes/coords.cpp
  nodes/solid.cpp
  nodes/image.cpp
  nodes/surface.cpp
  nodes/surface_raster.cpp
  nodes/pattern.cpp
  nodes/bombing.cpp
  nodes/raster.cpp
  nodes/raster_warp.cpp
  nodes/raster_flood.cpp
)
target_link_libraries(texgraph_nodes PUBLIC texgraph_graph PRIVATE texgraph_volume)

# image_io.cpp (OpenImageIO) and vdb.cpp (OpenVDB) are object libraries of their own: their
# objects go into texgraph_image and texgraph_volume, and into the texgraph command's module
# (cli/io_module.hpp), position-independent for it.
add_library(texgraph_image_oiio OBJECT image/image_io.cpp)
target_link_libraries(texgraph_image_oiio PRIVATE texgraph_options OpenImageIO::OpenImageIO)

add_library(texgraph_image STATIC
  image/color_space.cpp
  image/image_files.cpp
  image/output_file.cpp
  image/pixel_format.cpp
  image/allocation_guard.cpp
  $<TARGET_OBJECTS:texgraph_image_oiio>
)
target_link_libraries(texgraph_image PUBLIC texgraph_options PRIVATE OpenImageIO::OpenImageIO)

add_library(texgraph_mip STATIC
  mip/mip_pyramid.cpp
  mip/dds.cpp
  mip/bc7.cpp
  mip/ktx2.cpp
  mip/mip_io.cpp
)
target_link_libraries(texgraph_mip PUBLIC texgraph_image TBB::tbb PRIVATE Imath::Imath squish::squish)

# Volumes: VDB files (vdb.cpp is the only file that includes OpenVDB), atlases, stacks.
add_library(texgraph_volume_openvdb OBJECT volume/vdb.cpp)
target_link_libraries(texgraph_volume_openvdb PRIVATE texgraph_options OpenVDB::openvdb TBB::tbb)
add_library(texgraph_volume STATIC
  volume/vdb_files.cpp
  volume/atlas.cpp
  volume/volume_file.cpp
  $<TARGET_OBJECTS:texgraph_volume_openvdb>
)
# OpenVDB's readers (header code, compiled here) load bools and enums straight from the file,
# so a corrupt file is undefined behaviour inside OpenVDB that texgraph cannot prevent
# (found by fuzz_volume_vdb: corpus/volume_vdb/invalid_bool.vdb). The sanitizers skip those
# two checks in this file only; allocation sizes are bounded (allocation_guard.hpp).
if(TEXGRAPH_SANITIZE)
  set_source_files_properties(volume/vdb.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=bool;-fno-sanitize=enum")
endif()
if(TEXGRAPH_IO_MODULE)
  set_target_properties(texgraph_image_oiio texgraph_volume_openvdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
target_link_libraries(texgraph_volume PUBLIC texgraph_image
                      PRIVATE texgraph_file OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)

add_library(texgraph_bake STATIC
  bake/bake.cpp
  bake/bake_fields.cpp
  bake/bake_checks.cpp
  bake/bake_job.cpp
  bake/node_outputs.cpp
  bake/volume_job.cpp
  bake/mip_job.cpp
  bake/bake_plan.cpp
  bake/material.cpp
  bake/material_docs.cpp
  bake/size_text.cpp
)
# material_docs.cpp puts lib/mesh's preview sphere and plane into glTF files.
target_link_libraries(texgraph_bake PUBLIC texgraph_graph texgraph_image texgraph_mip texgraph_volume TBB::tbb
                      nlohmann_json::nlohmann_json PRIVATE texgraph_nodes texgraph_file texgraph_mesh)
# Volume files' texgraph:version metadata.
target_compile_definitions(texgraph_bake PRIVATE TEXGRAPH_VERSION="${PROJECT_VERSION}")

# Meshes (lib/mesh) and the preview rasterizer (lib/raster).
find_package(tinyobjloader CONFIG REQUIRED)
add_library(texgraph_mesh STATIC mesh/mesh.cpp)
target_link_libraries(texgraph_mesh PUBLIC texgraph_options glm::glm PRIVATE texgraph_file)
# The sanitizer and fuzz builds compile tinyobjloader's parser from its header, instrumented
# (its own warnings off); the others link Debian's library.
if(TEXGRAPH_SANITIZE)
  target_sources(texgraph_mesh PRIVATE mesh/tiny_obj_loader_impl.cpp)
  set_source_files_properties(mesh/tiny_obj_loader_impl.cpp PROPERTIES COMPILE_OPTIONS "-w")
else()
  target_link_libraries(texgraph_mesh PRIVATE tinyobjloader::tinyobjloader)
endif()
add_library(texgraph_raster STATIC
  raster/camera.cpp
  raster/raster.cpp
  raster/sampler.cpp
  raster/envmap.cpp
  raster/pbr.cpp
  raster/shadow.cpp
  raster/render.cpp
  raster/fragment_simd.cpp
  raster/scene_file.cpp
)
target_link_libraries(texgraph_raster PUBLIC texgraph_mesh texgraph_mip texgraph_graph glm::glm TBB::tbb
                      PRIVATE texgraph_file hwy::hwy)
# The vector fragment stage gives the same bits on every instruction set: no fused
# multiply-adds. AVX3_DL is opt-in in Highway, as for the noise kernels.
set_source_files_properties(raster/fragment_simd.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_compile_definitions(texgraph_raster PRIVATE HWY_WANT_AVX3_DL)
